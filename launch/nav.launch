<!-- rl2's full navigation graph in the simulated crowd:
       crowd_sim (clock, odometry, pedestrians, the robot's start on /initialpose)
       nodelet manager: map server, ScanSimulator, Localizer, Costmap
       navigator (move_base action, /move_base_simple/goal), local_planner (rl / rl2),
       mode_switcher + recovery_selector (rl2), rviz (gui:=true).
     method: baseline = A* (grid) + DWA + rotate in place when lost or stuck;
             rl = A* + the RL actor, no recovery; rl2 = the actor under the crowd shield + (RL)^2 recovery
     (the same combinations as python -m rl2.eval.bench). -->
<launch>
  <arg name="scenario" default="corridor" doc="corridor | supermarket | airport, or a scenario file of your own (with its own map)"/>
  <arg name="scenario_file" default="$(eval scenario if scenario.startswith('/') else (optenv('PWD', '.') + '/' + scenario if scenario.endswith('.yaml') else find('rl2') + '/config/scenarios/' + scenario + '.yaml'))"/>
  <arg name="map_file" default="$(eval '' if scenario.endswith('.yaml') else find('rl2') + '/maps/' + scenario + '.yaml')" doc="the map ('' = the scenario file's own: its map key)"/>
  <arg name="method" default="rl2" doc="baseline | rl | rl2"/>
  <arg name="pedestrians" default="100" doc="0 .. 300"/>
  <arg name="seed" default="0" doc="crowd and start-pose seed"/>
  <arg name="crowd" default="default" doc="crowd variant: default | orca | randomized | orca-randomized | invisible (config/crowds.yaml), or a variant file"/>
  <arg name="gui" default="true" doc="start rviz with config/rviz/nav.rviz"/>
  <arg name="real_time_factor" default="1.0" doc="simulated seconds per wall second (0 = as fast as possible)"/>
  <arg name="model" default="$(find rl2)/models/ppo/model.safetensors" doc="RL policy (rl, rl2)"/>
  <arg name="manager" default="rl2_manager"/>
  <arg name="sim_nice" default="0" doc="niceness of the simulator process (launch/sim.launch), e.g. 10 to let the stack have the CPU first on a loaded host"/>
  <arg name="max_vel_x" default="" doc="[m/s] the robot's limits for every node (launch/move_base.launch); '' = rl2::DiffDriveSettings' default"/>
  <arg name="min_vel_x" default="" doc="[m/s] (&lt;= 0)"/>
  <arg name="max_vel_theta" default="" doc="[rad/s]"/>
  <arg name="acc_lim_x" default="" doc="[m/s^2]"/>
  <arg name="acc_lim_theta" default="" doc="[rad/s^2]"/>
  <arg name="realtime_priority" default="" doc="SCHED_FIFO priority of the local planner's and command limiter's threads, 0 = normal ('' = 10; launch/move_base.launch)"/>
  <arg name="torch_model" default="" doc="a TorchScript actor of your own for method rl / rl2 (scripts/rl_torch_planner); '' = the C++ nodelet with model"/>
  <arg name="planner" value="$(eval 'rl_torch' if torch_model and method != 'baseline' else {'baseline': 'dwa', 'rl': 'rl', 'rl2': 'rl'}[method])"/>
  <arg name="recovery" value="$(eval {'baseline': 'rotate', 'rl': 'none', 'rl2': 'rl2'}[method])"/>
  <arg name="crowd_shield" value="$(eval method == 'rl2')"/>
  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>

  <include file="$(find rl2)/launch/sim.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="pedestrians" value="$(arg pedestrians)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="crowd" value="$(arg crowd)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="map_to_odom" value="false"/>
    <arg name="initial_pose" value="true"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="sim_nice" value="$(arg sim_nice)"/>
  </include>
  <include file="$(find rl2)/launch/localization.launch">
    <arg name="use_initial_pose" value="false"/>
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include file="$(find rl2)/launch/move_base.launch">
    <arg name="planner" value="$(arg planner)"/>
    <arg name="recovery" value="$(arg recovery)"/>
    <arg name="crowd_shield" value="$(arg crowd_shield)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="torch_model" value="$(arg torch_model)"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="max_vel_x" value="$(arg max_vel_x)"/>
    <arg name="min_vel_x" value="$(arg min_vel_x)"/>
    <arg name="max_vel_theta" value="$(arg max_vel_theta)"/>
    <arg name="acc_lim_x" value="$(arg acc_lim_x)"/>
    <arg name="acc_lim_theta" value="$(arg acc_lim_theta)"/>
    <arg name="realtime_priority" value="$(arg realtime_priority)"/>
  </include>
  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find rl2)/config/rviz/nav.rviz"/>
</launch>
