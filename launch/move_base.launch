<!-- rl2's move_base equivalent: the navigator node (action server move_base,
     /move_base_simple/goal) and the Costmap nodelet that owns the costmaps and the global
     planner, both configured by one file (config/navigation.yaml: only what differs from
     the defaults). -->
<launch>
  <arg name="planner" default="dwa" doc="dwa | rl (the RL actor: the LocalPlanner nodelet)"/>
  <arg name="model" default="$(find rl2)/models/ppo/model.safetensors" doc="RL policy for planner:=rl (the safetensors export of a .pt checkpoint: python -m rl2.learn.policy --export)"/>
  <arg name="recovery" default="rotate" doc="rotate | rl2 (needs planner:=rl: the critic) | none"/>
  <arg name="crowd_shield" default="true" doc="planner:=rl: the actor's commands through the crowd-prediction shield (rl2/crowd_shield.h); nav.launch / robot.launch set it false for method:=rl (the paper's RL: the actor alone)"/>
  <arg name="map_file" default="" doc="map YAML for the recovery-point cache (empty: computed from /map)"/>
  <arg name="manager" default="rl2_manager" doc="nodelet manager for the costmap and local planner nodelets"/>
  <arg name="config" default="$(find rl2)/config/navigation.yaml" doc="the navigation settings (navigator, costmap/, global_planner/, dwa/)"/>
  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>
  <!-- The costmaps' one owner (rl2/ros/costmap_server.h): the global costmap (+ _updates) and
       the local window for rviz, the local window's exact costs for the navigator's DWA, the
       global plans (/costmap/plan for the navigator, /costmap/make_plan as move_base's). -->
  <node pkg="nodelet" type="nodelet" name="costmap" args="load rl2/Costmap $(arg manager)" output="screen">
    <rosparam file="$(arg config)" command="load"/>
  </node>
  <node pkg="rl2" type="navigator" name="move_base" output="screen" respawn="true">
    <rosparam file="$(arg config)" command="load"/>
    <param name="planner" value="$(arg planner)"/>
    <param name="recovery" value="$(arg recovery)"/>
  </node>
  <!-- planner:=rl: the actor drives /cmd_vel toward the navigator's sub-goal (rl2/LocalGoal on
       /move_base/local_goal: FOLLOW a target, or STOP); its critic
       scores candidate goals on /local_planner/score_goals. A nodelet in the manager that
       also runs the scan simulator: the scan reaches it without serialization. -->
  <node if="$(eval planner == 'rl')" pkg="nodelet" type="nodelet" name="local_planner"
        args="load rl2/LocalPlanner $(arg manager)" output="screen" respawn="true">
    <rosparam file="$(find rl2)/config/local_planner.yaml" command="load"/>
    <param name="model" value="$(arg model)"/>
    <!-- lidar-tracked people rolled 1 s forward with the crowd model: commands that would
         touch someone are replaced (~tracked_people, ~crowd_shield_veto for rviz / rqt) -->
    <param name="crowd_shield" value="$(arg crowd_shield)"/>
    <remap from="subgoal" to="move_base/local_goal"/>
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
