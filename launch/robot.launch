<!-- rl2 on a real robot: no simulator. The robot provides /scan (sensor_msgs/LaserScan),
     /odom (nav_msgs/Odometry), tf odom -> base_footprint -> the scan's frame, and takes
     /cmd_vel; the map comes from map_file. Started here: map server, Localizer and Costmap
     nodelets, navigator (move_base action, /move_base_simple/goal), local planner,
     mode switcher and recovery selector (method:=rl2), rviz (gui:=true). Set the start
     pose with rviz's "2D Pose Estimate" (/initialpose) or the initial_pose_* args.
     The RL actor was trained for a 360-beam, 0.18 m radius robot with v <= 1.0 m/s and
     |w| <= 1.0 rad/s; other scan layouts are resampled by angle. Every command reaches /cmd_vel
     through the CmdLimiter nodelet, within max_vel_x .. acc_lim_theta: set them to the base's
     (defaults: rl2::DiffDriveSettings, a Turtlebot2-sized base). -->
<launch>
  <arg name="map_file" doc="map_server YAML of the robot's environment"/>
  <arg name="method" default="rl2" doc="baseline | rl | rl2"/>
  <arg name="model" default="$(find rl2)/models/ppo/model.safetensors"/>
  <arg name="initial_pose_x" default="0.0"/>
  <arg name="initial_pose_y" default="0.0"/>
  <arg name="initial_pose_a" default="0.0"/>
  <arg name="use_initial_pose" default="false" doc="true: start the localizer at initial_pose_*; false: wait for /initialpose"/>
  <arg name="global_localization" default="false" doc="with use_initial_pose false: start with global localization unless /initialpose comes first"/>
  <arg name="base_frame" default="base_footprint" doc="the robot's base frame (the odometry's child)"/>
  <arg name="odom_frame" default="odom" doc="the odometry frame"/>
  <arg name="scan_topic" default="scan" doc="the planar laser's sensor_msgs/LaserScan topic"/>
  <arg name="odom_topic" default="odom" doc="nav_msgs/Odometry (the measured velocity)"/>
  <arg name="robot_radius" default="" doc="[m] the robot's radius ('' = 0.18: rl2::DiffDriveSettings; the RL actor was trained for 0.18)"/>
  <arg name="costmap_sources" default="" doc="a YAML of costmap observation sources: lasers and point clouds (config/costmap_sources_example.yaml); '' = the laser alone"/>
  <arg name="gui" default="false"/>
  <arg name="manager" default="rl2_manager"/>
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
  <!-- every node below (and in the included files) reads the robot's topics by these names -->
  <remap from="scan" to="$(arg scan_topic)"/>
  <remap from="odom" to="$(arg odom_topic)"/>

  <include file="$(find rl2)/launch/map_server.launch">
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include file="$(find rl2)/launch/localization.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="initial_pose_x" value="$(arg initial_pose_x)"/>
    <arg name="initial_pose_y" value="$(arg initial_pose_y)"/>
    <arg name="initial_pose_a" value="$(arg initial_pose_a)"/>
    <arg name="use_initial_pose" value="$(arg use_initial_pose)"/>
    <arg name="global_localization" value="$(arg global_localization)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
  </include>
  <include file="$(find rl2)/launch/move_base.launch">
    <arg name="planner" value="$(arg planner)"/>
    <arg name="recovery" value="$(arg recovery)"/>
    <arg name="crowd_shield" value="$(arg crowd_shield)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="torch_model" value="$(arg torch_model)"/>
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="max_vel_x" value="$(arg max_vel_x)"/>
    <arg name="min_vel_x" value="$(arg min_vel_x)"/>
    <arg name="max_vel_theta" value="$(arg max_vel_theta)"/>
    <arg name="acc_lim_x" value="$(arg acc_lim_x)"/>
    <arg name="acc_lim_theta" value="$(arg acc_lim_theta)"/>
    <arg name="realtime_priority" value="$(arg realtime_priority)"/>
    <arg name="robot_radius" value="$(arg robot_radius)"/>
    <arg name="costmap_sources" value="$(arg costmap_sources)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
  </include>
  <node if="$(arg gui)" pkg="rviz" type="rviz" name="rviz" args="-d $(find rl2)/config/rviz/nav.rviz"/>
</launch>
