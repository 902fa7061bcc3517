<!-- rl2's move_base equivalent: the navigator node (action server move_base,
     /move_base_simple/goal) and the Costmap nodelet that owns the costmaps and the global
     planner, both configured by one file (config/navigation.yaml: only what differs from
     the defaults). Every planner here publishes on cmd_vel_raw; the CmdLimiter nodelet alone
     publishes cmd_vel, within the robot's limits (the max_vel_x .. acc_lim_theta args, one
     place for every node that uses them). -->
<launch>
  <arg name="planner" default="dwa" doc="dwa | rl (the RL actor: the LocalPlanner nodelet) | rl_torch (torch_model's actor: scripts/rl_torch_planner)"/>
  <arg name="torch_model" default="" doc="planner:=rl_torch: a TorchScript actor (python -m rl2.learn.policy --export M.pt --torchscript)"/>
  <arg name="model" default="$(find rl2)/models/ppo/model.safetensors" doc="RL policy for planner:=rl (the safetensors export of a .pt checkpoint: python -m rl2.learn.policy --export)"/>
  <arg name="recovery" default="rotate" doc="rotate | rl2 (needs planner:=rl: the critic) | none"/>
  <arg name="crowd_shield" default="true" doc="planner:=rl: the actor's commands through the crowd-prediction shield (rl2/crowd_shield.h); nav.launch / robot.launch set it false for method:=rl (the paper's RL: the actor alone)"/>
  <arg name="map_file" default="" doc="map YAML for the recovery-point cache (empty: scenario_file's map, else computed from /map)"/>
  <arg name="scenario_file" default="" doc="a scenario file whose map (its map key) is the recovery points' (with map_file empty)"/>
  <arg name="manager" default="rl2_manager" doc="nodelet manager for the costmap and local planner nodelets"/>
  <arg name="config" default="$(find rl2)/config/navigation.yaml" doc="the navigation settings (navigator, costmap/, global_planner/, dwa/)"/>
  <!-- The robot's limits, for the command limiter, the RL controller and the DWA (dwa/ of the
       config otherwise); '' = the robot's defaults, rl2::DiffDriveSettings (include/rl2/diff_drive.h) -->
  <arg name="max_vel_x" default="" doc="[m/s] forward speed limit ('' = the robot's default)"/>
  <arg name="min_vel_x" default="" doc="[m/s] reverse speed limit, &lt;= 0 ('' = the robot's default; the DWA keeps its own, no reversing)"/>
  <arg name="max_vel_theta" default="" doc="[rad/s] turn rate limit, both ways ('' = the robot's default)"/>
  <arg name="acc_lim_x" default="" doc="[m/s^2] linear acceleration limit ('' = the robot's default)"/>
  <arg name="acc_lim_theta" default="" doc="[rad/s^2] angular acceleration limit ('' = the robot's default)"/>
  <arg name="robot_radius" default="" doc="[m] the robot's radius: costmap/inscribed_radius of both costmaps and the RL controller's ('' = 0.18, rl2::DiffDriveSettings)"/>
  <arg name="base_frame" default="base_footprint" doc="the robot's base frame (rl2/frames.h)"/>
  <arg name="costmap_sources" default="" doc="a YAML of costmap_2d observation sources (lasers, point clouds: config/costmap_sources_example.yaml); '' = the laser on scan alone"/>
  <arg name="odom_frame" default="odom" doc="the odometry frame"/>
  <arg name="realtime_priority" default="" doc="SCHED_FIFO priority of the local planner's and the command limiter's threads, 0 = normal scheduling ('' = 10, rl2/ros/control_spinner.h; needs CAP_SYS_NICE or an rtprio limit, else a warning and normal)"/>
  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>
  <!-- The costmaps' one owner (rl2/ros/costmap_server.h): the global costmap (+ _updates) and
       the local window for rviz, the local window's exact costs for the navigator's DWA, the
       global plans (/costmap/plan for the navigator, /costmap/make_plan as move_base's). -->
  <node pkg="nodelet" type="nodelet" name="costmap" args="load rl2/Costmap $(arg manager)" output="screen">
    <rosparam file="$(arg config)" command="load"/>
    <param if="$(eval robot_radius != '')" name="costmap/inscribed_radius" type="double" value="$(arg robot_radius)"/>
    <rosparam if="$(eval costmap_sources != '')" file="$(arg costmap_sources)" command="load"/>
  </node>
  <node pkg="rl2" type="navigator" name="move_base" output="screen" respawn="true">
    <rosparam file="$(arg config)" command="load"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param if="$(eval robot_radius != '')" name="costmap/inscribed_radius" type="double" value="$(arg robot_radius)"/>
    <param name="planner" value="$(arg planner)"/>
    <param name="recovery" value="$(arg recovery)"/>
    <param if="$(eval max_vel_x != '')" name="dwa/max_vel_x" type="double" value="$(arg max_vel_x)"/>
    <param if="$(eval max_vel_theta != '')" name="dwa/max_vel_theta" type="double" value="$(arg max_vel_theta)"/>
    <param if="$(eval max_vel_theta != '')" name="dwa/min_vel_theta" type="double" value="$(eval -float(max_vel_theta))"/>
    <param if="$(eval acc_lim_x != '')" name="dwa/acc_lim_x" type="double" value="$(arg acc_lim_x)"/>
    <param if="$(eval acc_lim_theta != '')" name="dwa/acc_lim_theta" type="double" value="$(arg acc_lim_theta)"/>
    <remap from="cmd_vel" to="cmd_vel_raw"/>
  </node>
  <!-- planner:=rl: the actor drives /cmd_vel toward the navigator's sub-goal (rl2/LocalGoal on
       /move_base/local_goal: FOLLOW a target, or STOP); its critic
       scores candidate goals on /local_planner/score_goals. A nodelet in the manager that
       also runs the scan simulator: the scan reaches it without serialization. -->
  <node if="$(eval planner == 'rl')" pkg="nodelet" type="nodelet" name="local_planner"
        args="load rl2/LocalPlanner $(arg manager)" output="screen" respawn="true">
    <rosparam file="$(find rl2)/config/local_planner.yaml" command="load"/>
    <param name="model" value="$(arg model)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param if="$(eval robot_radius != '')" name="robot_radius" type="double" value="$(arg robot_radius)"/>
    <!-- lidar-tracked people rolled 1 s forward with the crowd model: commands that would
         touch someone are replaced (~tracked_people, ~crowd_shield_veto for rviz / rqt) -->
    <param name="crowd_shield" value="$(arg crowd_shield)"/>
    <param if="$(eval max_vel_x != '')" name="max_vel_x" type="double" value="$(arg max_vel_x)"/>
    <param if="$(eval min_vel_x != '')" name="min_vel_x" type="double" value="$(arg min_vel_x)"/>
    <param if="$(eval max_vel_theta != '')" name="max_vel_theta" type="double" value="$(arg max_vel_theta)"/>
    <param if="$(eval acc_lim_x != '')" name="acc_lim_x" type="double" value="$(arg acc_lim_x)"/>
    <param if="$(eval acc_lim_theta != '')" name="acc_lim_theta" type="double" value="$(arg acc_lim_theta)"/>
    <param if="$(eval realtime_priority != '')" name="realtime_priority" type="int" value="$(arg realtime_priority)"/>
    <remap from="subgoal" to="move_base/local_goal"/>
    <remap from="cmd_vel" to="cmd_vel_raw"/>
  </node>
  <!-- planner:=rl_torch: a TorchScript actor of the user's own through the same controller
       (rospy; the same topics, ~cmd_stamped and ~score_goals as the nodelet) -->
  <node if="$(eval planner == 'rl_torch')" pkg="rl2" type="rl_torch_planner" name="local_planner" output="screen"
        respawn="true">
    <rosparam file="$(find rl2)/config/local_planner.yaml" command="load"/>
    <param name="model" value="$(arg torch_model)"/>
    <param name="layout_model" value="$(arg model)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="crowd_shield" value="$(arg crowd_shield)"/>
    <param if="$(eval robot_radius != '')" name="robot_radius" type="double" value="$(arg robot_radius)"/>
    <param if="$(eval max_vel_x != '')" name="max_vel_x" type="double" value="$(arg max_vel_x)"/>
    <param if="$(eval min_vel_x != '')" name="min_vel_x" type="double" value="$(arg min_vel_x)"/>
    <param if="$(eval max_vel_theta != '')" name="max_vel_theta" type="double" value="$(arg max_vel_theta)"/>
    <param if="$(eval acc_lim_x != '')" name="acc_lim_x" type="double" value="$(arg acc_lim_x)"/>
    <param if="$(eval acc_lim_theta != '')" name="acc_lim_theta" type="double" value="$(arg acc_lim_theta)"/>
    <remap from="subgoal" to="move_base/local_goal"/>
    <remap from="cmd_vel" to="cmd_vel_raw"/>
  </node>
  <!-- The graph's one publisher of cmd_vel (rl2/ros/cmd_limiter.h): each command of the
       navigator and the local planner answered at once, clamped to the velocity limits and
       rate-limited to the acceleration limits; a stop's ramp finished on its own; a stop when
       the planners go quiet while moving. In the local planner's manager: its commands arrive
       without serialization. With planner:=rl its ~cmd_stamped gives each command with the
       stamp of the scan it answers (measure_latency: scan -> cmd_vel through the limiter). -->
  <node pkg="nodelet" type="nodelet" name="cmd_limiter" args="load rl2/CmdLimiter $(arg manager)" output="screen" respawn="true">
    <param if="$(eval max_vel_x != '')" name="max_vel_x" type="double" value="$(arg max_vel_x)"/>
    <param if="$(eval min_vel_x != '')" name="min_vel_x" type="double" value="$(arg min_vel_x)"/>
    <param if="$(eval max_vel_theta != '')" name="max_vel_theta" type="double" value="$(arg max_vel_theta)"/>
    <param if="$(eval acc_lim_x != '')" name="acc_lim_x" type="double" value="$(arg acc_lim_x)"/>
    <param if="$(eval acc_lim_theta != '')" name="acc_lim_theta" type="double" value="$(arg acc_lim_theta)"/>
    <param if="$(eval planner in ('rl', 'rl_torch'))" name="stamped_input" value="local_planner/cmd_stamped"/>
    <param if="$(eval realtime_priority != '')" name="realtime_priority" type="int" value="$(arg realtime_priority)"/>
  </node>
  <!-- recovery:=rl2: the mode switcher (normal <-> recovery, restarts the localizer) and the
       critic-based recovery-point selector. -->
  <group if="$(eval recovery == 'rl2')">
    <node pkg="rl2" type="mode_switcher" name="mode_switcher" output="screen" respawn="true">
      <param name="base_frame" value="$(arg base_frame)"/>
    </node>
    <node pkg="rl2" type="recovery_selector" name="recovery_selector" output="screen" respawn="true">
      <param name="map_file" value="$(arg map_file)"/>
      <param name="scenario_file" value="$(arg scenario_file)"/>
    </node>
  </group>
</launch>
