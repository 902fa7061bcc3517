<!-- Serves maps/<scenario>.yaml on /map (latched) through the rl2/MapPublisher nodelet. -->
<launch>
  <arg name="scenario" default="corridor" doc="corridor | supermarket | airport"/>
  <arg name="map_file" default="$(find rl2)/maps/$(arg scenario).yaml" doc="any map_server YAML"/>
  <arg name="manager" default="rl2_manager" doc="nodelet manager to load into"/>
  <arg name="start_manager" default="true"/>
  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>

  <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="nodelet" type="nodelet" name="map_server" args="load rl2/MapPublisher $(arg manager)" output="screen">
    <param name="yaml_filename" value="$(arg map_file)"/>
  </node>
</launch>
