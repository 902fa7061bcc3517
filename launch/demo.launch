<!-- rl2's main job. For now: the map of a scenario on /map. Later: the full (RL)^2 demo. -->
<launch>
  <arg name="scenario" default="corridor" doc="corridor | supermarket | airport"/>
  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>
  <include file="$(find rl2)/launch/map_server.launch">
    <arg name="scenario" value="$(arg scenario)"/>
  </include>
</launch>
