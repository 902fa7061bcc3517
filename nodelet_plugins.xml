<library path="lib/librl2_nodelets">
  <class name="rl2/MapPublisher" type="rl2::MapPublisherNodelet" base_class_type="nodelet::Nodelet">
    <description>Serves a map_server-format map (YAML + image) as a latched nav_msgs/OccupancyGrid on map, plus map_metadata and the static_map service.</description>
  </class>
</library>
