/// @file local_planner.h
/// @brief The RL local planner in ROS: rl2::RlPlanner (the trained actor, the final-approach
/// rule, the critic) on /scan, /odom and the navigator's sub-goal -> /cmd_vel.
///
/// On every scan (10 Hz) the scan joins the actor's history and, while a fresh sub-goal is
/// known, the actor's command toward it is published; when the sub-goal goes stale (the
/// navigator finished, or rotates in recovery) one zero command is published and the planner
/// stays quiet. It runs as the nodelet rl2/LocalPlanner in the simulator's nodelet manager
/// (the scan arrives without serialization: scan -> cmd_vel well under a millisecond of
/// work) or as the node `rosrun rl2 local_planner`.
///
/// Topics: scan (sensor_msgs/LaserScan), odom (nav_msgs/Odometry: measured v, w), subgoal
/// (geometry_msgs/PointStamped in any frame tf knows; NaN x and y = stop now) -> cmd_vel
/// (geometry_msgs/Twist); ~cmd_stamped (geometry_msgs/TwistStamped: the same command stamped
/// with the scan it answers, published while subscribed). Service ~score_goals
/// (rl2/ScoreGoals): critic values of candidate goals for the latest observation.
/// Parameters: ~model (required; the launch files pass models/ppo/model.safetensors, the
/// export of a .pt checkpoint by `python -m rl2.policy --export`), ~base_frame (base_footprint), ~global_frame (map),
/// ~subgoal_timeout [s] (0.5), ~scan_timeout [s] (0.5: without a scan for that long a zero
/// command is published, within 0.05 s), ~final_approach (true: rl2/final_approach.h),
/// ~static_guard (true: every command is checked against the static map on `map`, at the
/// robot's pose from odom through tf global_frame -> odom, rl2/static_guard.h), ~static_guard_margin
/// [m] (0.05), ~static_guard_period [s] (0.2: how long a command runs before it could brake,
/// one control period plus the graph's one-cycle latency), ~robot_radius [m] (0.18). Without a map yet, or without that transform, the
/// actor's command goes out unguarded with a throttled warning. The guard assumes the command
/// acts within ~static_guard_period; the odometry pose is advanced by its age at the measured
/// velocity; a real robot with more scan-to-motor latency needs a longer period or a larger margin.
///
/// ~crowd_shield (false; nav.launch turns it on for method:=rl2): before the static guard, the
/// actor's command goes through rl2::CrowdShield (rl2/crowd_shield.h): people tracked in the
/// scan (against the map on `map`, from the lidar's pose at the scan's stamp through tf, which
/// the tracker aligns to the map), rolled forward with the
/// crowd model; a command that would touch someone within ~crowd_shield_horizon [s] (1.0) is
/// replaced by the best reachable one. ~crowd_shield_margin [m] (0.0), ~crowd_shield_people_radius
/// [m] (6.0), ~crowd_shield_robot_regard (0.5: how much the predicted people mind the robot, x the
/// crowd model's robot_weight), ~crowd_shield_intent (speed | heading | routes: where people are assumed to
/// walk; routes needs a route prior, which only the in-process benchmark has, so the node
/// refuses it), ~crowd_shield_step [s] (0.1: the prediction step), ~acc_lim_x [m/s^2] (1.0) and
/// ~acc_lim_theta [rad/s^2] (3.0: the robot's, for the prediction and the candidates). It
/// publishes ~tracked_people (visualization_msgs/MarkerArray in global_frame while subscribed:
/// namespace tracked_people a disc per track, marker id = track id; tracked_velocity an arrow
/// to where the person will be in 1 s) and, for
/// each replaced command, ~crowd_shield_veto (geometry_msgs/TwistStamped: the actor's command
/// that did not go out, stamped with its scan).
#pragma once

#include <geometry_msgs/PointStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rl2/ScoreGoals.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <mutex>
#include <string>

#include "rl2/crowd_shield.h"
#include "rl2/rl_planner.h"
#include "rl2/static_guard.h"

namespace rl2 {
namespace ros_glue {

class LocalPlanner {
 public:
  /// Throws std::runtime_error naming the model file when it is missing or unusable, and
  /// std::invalid_argument for a bad parameter.
  LocalPlanner(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~LocalPlanner();  ///< stops the callback threads before anything they use goes

 private:
  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg);
  void onSubgoal(const geometry_msgs::PointStamped::ConstPtr& msg);
  void onWatchdog(const ros::TimerEvent&);
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  /// The robot's pose in global_frame now (call with mutex_ held): the latest odometry pose
  /// through tf, driven on at the measured velocity for its age; false (and why) without one.
  bool robotPose(Pose2D* pose, std::string* why);
  /// The static-map guard on (v, w) at `pose` (call with mutex_ held); no-op when off or not ready.
  void guard(const Pose2D* pose, const std::string& no_pose, double* v, double* w);
  /// The crowd shield on (v, w) toward the sub-goal with the robot at `base` when the scan was
  /// taken (call with mutex_ held); true when it replaced them.
  bool shield(const sensor_msgs::LaserScan& scan, const Pose2D& base, double* v, double* w);
  /// The scan into the shield's people tracker, from the lidar's pose at the scan's stamp;
  /// false (and why) without that pose or the robot's (`base`).
  bool observeCrowd(const sensor_msgs::LaserScan& scan, Pose2D* base, std::string* why);
  void publishPeople(const ros::Time& stamp);
  bool onScore(rl2::ScoreGoals::Request& req, rl2::ScoreGoals::Response& res);
  struct Planar {  // a planar transform: p_target = (x, y) + R(yaw) p_source, with c, s = cos, sin(yaw)
    double x = 0, y = 0, c = 1, s = 0;
  };
  /// `frame` -> the robot frame, tf at the latest time; false (and why) if tf cannot.
  bool baseFrom(const std::string& frame, Planar* t, std::string* why);
  /// `source` -> `target` (p_target = t p_source), tf at the latest time; false (and why) if tf cannot.
  bool lookup(const std::string& target, const std::string& source, Planar* t, std::string* why,
              const ros::Time& at = ros::Time(0));
  /// The pose of `frame` in global_frame at time `at` (tf, waiting up to 0.05 s); false (and why) if tf cannot.
  bool poseAt(const std::string& frame, const ros::Time& at, Pose2D* pose, std::string* why);
  void stop(const char* why);  ///< one zero command if driving (call with mutex_ held)

  // The planner's callbacks run on a queue and thread of their own: in a nodelet manager
  // the shared worker threads (2 on a 2-core machine) can be busy for tens of ms with the
  // localizer's and the costmap's scan updates, and a scan must not wait behind them.
  ros::CallbackQueue queue_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  std::mutex mutex_;
  std::unique_ptr<RlPlanner> planner_;
  bool use_guard_ = true;
  StaticGuardSettings guard_settings_;
  std::unique_ptr<StaticGuard> guard_;
  bool use_shield_ = false;
  CrowdShieldSettings shield_settings_;
  CrowdSettings crowd_model_;                  // the people's model the shield assumes
  DiffDriveSettings robot_model_;              // and the robot's kinematics
  double shield_step_ = 0.1;                   // [s] prediction step
  std::unique_ptr<CrowdShield> shield_;
  std::string model_, base_frame_, global_frame_;
  double subgoal_timeout_ = 0.5, scan_timeout_ = 0.5;
  double v_ = 0, w_ = 0;                       // measured velocity
  Pose2D odom_pose_;                           // latest odometry pose (static guard)
  std::string odom_frame_;                     // its frame ("" until the first)
  ros::Time odom_stamp_;
  bool have_subgoal_ = false, driving_ = false;
  geometry_msgs::PointStamped subgoal_;
  ros::Time subgoal_received_, last_scan_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher cmd_pub_, stamped_pub_, people_pub_, veto_pub_;
  ros::Subscriber scan_sub_, odom_sub_, subgoal_sub_, map_sub_;
  ros::ServiceServer score_srv_;
  ros::Timer watchdog_;
};

}  // namespace ros_glue
}  // namespace rl2
