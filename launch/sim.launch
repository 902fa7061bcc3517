<!-- The crowd world through ROS: map server, crowd simulator (clock, odometry, ground
     truth, pedestrians) and the ScanSimulator nodelet (/scan), rviz optional. -->
<launch>
  <arg name="scenario" default="corridor" doc="corridor | supermarket | airport (config/scenarios/), or a scenario file of your own (its map: its 'map' key)"/>
  <!-- the scenario's file, absolute (a relative scenario:=path is the caller's, not ~/.ros), and
       its map: maps/<name>.yaml for the built-in ones, else the nodes read the file's map key -->
  <arg name="scenario_file" default="$(eval scenario if scenario.startswith('/') else (optenv('PWD', '.') + '/' + scenario if scenario.endswith('.yaml') else find('rl2') + '/config/scenarios/' + scenario + '.yaml'))"/>
  <arg name="map_file" default="$(eval '' if scenario.endswith('.yaml') else find('rl2') + '/maps/' + scenario + '.yaml')" doc="the map ('' = the scenario file's own: its map key)"/>
  <arg name="pedestrians" default="100" doc="0 .. 300"/>
  <arg name="seed" default="0"/>
  <arg name="crowd" default="default" doc="crowd variant: default | orca | randomized | orca-randomized | invisible (config/crowds.yaml), or a variant file"/>
  <arg name="real_time_factor" default="1.0" doc="simulated seconds per wall second; 0 = as fast as possible"/>
  <arg name="map_to_odom" default="true" doc="publish an identity map->odom (no localizer running)"/>
  <arg name="initial_pose" default="false" doc="publish the robot's true start pose on /initialpose (for a localizer)"/>
  <arg name="gui" default="false" doc="start rviz"/>
  <arg name="manager" default="rl2_manager"/>
  <arg name="sim_nice" default="0" doc="niceness of the simulator process (crowd_sim), e.g. 10 to let the stack have the CPU first"/>
  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>
  <param name="/use_sim_time" value="true"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
  <node pkg="nodelet" type="nodelet" name="map_server" args="load rl2/MapPublisher $(arg manager)" output="screen">
    <param name="yaml_filename" value="$(arg map_file)"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
  </node>

  <!-- respawn: a killed loader unloads the nodelet from the manager; the respawned one loads it again -->
  <node pkg="nodelet" type="nodelet" name="scan_simulator" args="load rl2/ScanSimulator $(arg manager)" output="screen"
        respawn="true" respawn_delay="0.5">
    <param name="map_file" value="$(arg map_file)"/>
    <param name="scenario_file" value="$(arg scenario_file)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>

  <!-- sim_nice > 0: the simulated world yields the CPU to the navigation stack, as a robot's
       sensors do not compete with its planner for cores (no difference measured on a quiet
       2-core host: docs/studies/latency.md) -->
  <node pkg="rl2" type="crowd_sim" name="crowd_sim" output="screen" required="true"
        launch-prefix="$(eval 'nice -n ' + str(sim_nice) if int(sim_nice) else '')">
    <param name="scenario" value="$(arg scenario_file)"/>
    <param name="pedestrians" value="$(arg pedestrians)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="crowd" value="$(arg crowd)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="publish_map_to_odom" value="$(arg map_to_odom)"/>
    <param name="publish_initial_pose" value="$(arg initial_pose)"/>
  </node>

  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find rl2)/config/rviz/sim.rviz"/>
</launch>
