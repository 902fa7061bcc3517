<!-- rl2's move_base equivalent: the navigator node (action server move_base,
     /move_base_simple/goal), parameters from config/navigation.yaml. -->
<launch>
  <arg name="planner" default="dwa" doc="dwa | rl (the RL actor: the LocalPlanner nodelet)"/>
  <arg name="model" default="$(find rl2)/models/ppo/model.safetensors" doc="RL policy for planner:=rl (the safetensors export of a .pt checkpoint: python -m rl2.learn.policy --export)"/>
  <arg name="recovery" default="rotate" doc="rotate | rl2 (needs planner:=rl: the critic) | none"/>
  <arg name="crowd_shield" default="true" doc="planner:=rl: the actor's commands through the crowd-prediction shield (rl2/crowd_shield.h); nav.launch / robot.launch set it false for method:=rl (the paper's RL: the actor alone)"/>
  <arg name="map_file" default="" doc="map YAML for the recovery-point cache (empty: computed from /map)"/>
  <arg name="manager" default="rl2_manager" doc="nodelet manager for the costmap and local planner nodelets"/>
  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>
  <!-- Costmaps for rviz and nav_msgs/GetPlan on /costmap/make_plan (the C++ core). -->
  <node pkg="nodelet" type="nodelet" name="costmap" args="load rl2/Costmap $(arg manager)" output="screen"/>
  <node pkg="rl2" type="navigator" name="move_base" output="screen" respawn="true">
    <rosparam file="$(find rl2)/config/navigation.yaml" command="load"/>
    <param name="planner" value="$(arg planner)"/>
    <param name="recovery" value="$(arg recovery)"/>
    <!-- DWA limits = the simulated Turtlebot's (acc 1.0 m/s^2, 3.0 rad/s^2). -->
    <rosparam param="dwa">{acc_lim_x: 1.0, acc_lim_theta: 3.0, max_vel_x: 0.55, max_vel_theta: 1.0, min_vel_theta: -1.0}</rosparam>
  </node>
  <!-- planner:=rl: the actor drives /cmd_vel toward the navigator's sub-goal; its critic
       scores candidate goals on /local_planner/score_goals. A nodelet in the manager that
       also runs the scan simulator: the scan reaches it without serialization. -->
  <node if="$(eval planner == 'rl')" pkg="nodelet" type="nodelet" name="local_planner"
        args="load rl2/LocalPlanner $(arg manager)" output="screen" respawn="true">
    <rosparam file="$(find rl2)/config/local_planner.yaml" command="load"/>
    <param name="model" value="$(arg model)"/>
    <!-- lidar-tracked people rolled 1 s forward with the crowd model: commands that would
         touch someone are replaced (~tracked_people, ~crowd_shield_veto for rviz / rqt) -->
    <param name="crowd_shield" value="$(arg crowd_shield)"/>
    <remap from="subgoal" to="move_base/subgoal"/>
  </node>
  <!-- recovery:=rl2: the mode switcher (normal <-> recovery, restarts the localizer) and the
       critic-based recovery-point selector. -->
  <group if="$(eval recovery == 'rl2')">
    <node pkg="rl2" type="mode_switcher" name="mode_switcher" output="screen" respawn="true"/>
    <node pkg="rl2" type="recovery_selector" name="recovery_selector" output="screen" respawn="true">
      <param name="map_file" value="$(arg map_file)"/>
    </node>
  </group>
</launch>
