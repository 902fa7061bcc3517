/// @file local_planner.h
/// @brief The RL local planner in ROS: rl2::Controller (rl2/controller.h: the trained actor,
/// then the command filters - final approach, crowd shield, static guard) on /scan, /odom and
/// the navigator's sub-goal -> /cmd_vel. The in-process benchmark runs the same Controller
/// through the binding (rl2.nav.rl_planner.RlLocalPlanner).
///
/// On every scan (10 Hz) the controller takes the scan (the actor's history, the crowd
/// shield's people tracker) with the robot's and the lidar's poses in global_frame at the
/// scan's stamp (tf) and the odometry's twist; while a fresh sub-goal is known, its command
/// toward it is published; when the sub-goal goes stale (the navigator finished, or rotates
/// in recovery) one zero command is published and the planner stays quiet. It runs as the
/// nodelet rl2/LocalPlanner in the simulator's nodelet manager (the scan arrives without
/// serialization) or as the node `rosrun rl2 local_planner`.
///
/// Topics: scan (sensor_msgs/LaserScan), odom (nav_msgs/Odometry: measured v, w), subgoal
/// (rl2/LocalGoal from the navigator: FOLLOW a target in any frame tf knows, or STOP now), map
/// (nav_msgs/OccupancyGrid, for the static guard and the crowd shield) -> cmd_vel
/// (geometry_msgs/Twist); ~cmd_stamped (geometry_msgs/TwistStamped: the same command stamped
/// with the scan it answers, published while subscribed). Service ~score_goals
/// (rl2/ScoreGoals): critic values of candidate goals for the latest observation.
/// Parameters: ~model (required; the launch files pass models/ppo/model.safetensors, the
/// export of a .pt checkpoint by `python -m rl2.learn.policy --export`), ~base_frame and
/// ~global_frame (defaults: rl2/frames.h), ~subgoal_timeout [s] (0.5), ~scan_timeout [s] (0.5:
/// without a scan for that long a zero command is published, within 0.05 s), ~record_inputs
/// (a file: every scan's controller input and command, rl2/control_log.h; "" = off), and the
/// controller's parameters (rl2/controller_params.h: robot limits, final_approach,
/// static_guard*, crowd_shield*; defaults in the settings structs). Without a map yet, or
/// without the robot's pose at the scan's stamp, the map-based filters are skipped with a
/// throttled warning. With ~crowd_shield it publishes ~tracked_people
/// (visualization_msgs/MarkerArray in global_frame while subscribed: namespace tracked_people
/// a disc per track, marker id = track id; tracked_velocity an arrow to where the person will
/// be in 1 s) and, for each replaced command, ~crowd_shield_veto (geometry_msgs/TwistStamped:
/// the actor's command that did not go out, stamped with its scan).
#pragma once

#include <geometry_msgs/PointStamped.h>

#include "rl2/LocalGoal.h"
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rl2/ScoreGoals.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "rl2/control_log.h"
#include "rl2/controller.h"
#include "rl2/ros/control_spinner.h"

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
  void onSubgoal(const rl2::LocalGoal::ConstPtr& msg);
  void onWatchdog(const ros::TimerEvent&);
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  /// The controller's input for `scan` (call with mutex_ held): poses at the scan's stamp
  /// through tf (false, and why, without them), the odometry twist, the sub-goal in global_frame.
  bool inputFor(const sensor_msgs::LaserScan& scan, ControlInput* in, std::string* why);
  void publishPeople(const ros::Time& stamp);
  bool onScore(rl2::ScoreGoals::Request& req, rl2::ScoreGoals::Response& res);
  struct Planar {  // a planar transform: p_target = (x, y) + R(yaw) p_source, with c, s = cos, sin(yaw)
    double x = 0, y = 0, c = 1, s = 0;
  };
  /// `source` -> `target` (p_target = t p_source), tf at time `at` (latest: ros::Time(0)),
  /// waiting up to 0.05 s; false (and why) if tf cannot.
  bool lookup(const std::string& target, const std::string& source, Planar* t, std::string* why,
              const ros::Time& at = ros::Time(0));
  /// For a report: the first link on the way from `source` up to `target` that tf has no
  /// data for at `at` (e.g. "base_footprint -> odom").
  std::string lateLink(const std::string& target, const std::string& source, const ros::Time& at);
  void stop(const char* why);  ///< one zero command if driving (call with mutex_ held)

  // The planner's callbacks run on a queue and threads of their own: in a nodelet manager
  // the shared worker threads (2 on a 2-core machine) can be busy for tens of ms with the
  // localizer's and the costmap's scan updates, and a scan must not wait behind them; the
  // threads run at ~realtime_priority where allowed (rl2/ros/control_spinner.h).
  ros::CallbackQueue queue_;
  std::unique_ptr<ControlSpinner> spinner_;
  std::mutex mutex_;
  std::unique_ptr<Controller> controller_;
  // ~score_goals runs on a copy of the network, outside mutex_: a critic batch (and the tf
  // lookup before it) must not hold up the scan being answered on the other thread
  std::mutex critic_mutex_;
  std::unique_ptr<PolicyNetwork> critic_;
  std::unique_ptr<ControlLog> record_;         // ~record_inputs (null: off)
  std::string model_, base_frame_, global_frame_;
  double subgoal_timeout_ = 0.5, scan_timeout_ = 0.5;
  double v_ = 0, w_ = 0;                       // measured velocity
  bool have_subgoal_ = false, driving_ = false;
  geometry_msgs::PointStamped subgoal_;
  bool subgoal_doubtful_ = false;  ///< the sub-goal's LocalGoal::localization_doubtful
  ros::Time subgoal_received_, last_scan_;
  tf2_ros::Buffer tf_buffer_;
  // tf on a queue and a thread of its own at the same priority: the pose at a scan's stamp
  // comes on /tf, and a listener thread at normal priority queued behind the localizer's
  // and the costmap's scan updates kept the scan's command waiting for it (up to tens of
  // ms on 2 cores, docs/studies/latency.md, session 37)
  ros::CallbackQueue tf_queue_;
  // lookups at a scan's stamp, and those that waited > kTfWaitReport for it: logged with the
  // warning and when the planner goes (the figures latency_set prints per run)
  std::mutex tf_wait_mutex_;
  long tf_stamped_lookups_ = 0, tf_late_ = 0;
  double tf_longest_wait_ = 0;  // [s]
  ros::WallTime tf_late_reported_;
  std::map<std::string, long> tf_late_links_;  // lateLink() of each late lookup: how often
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<ControlSpinner> tf_spinner_;
  ros::Publisher cmd_pub_, stamped_pub_, people_pub_, veto_pub_;
  ros::Subscriber scan_sub_, odom_sub_, subgoal_sub_, map_sub_;
  ros::ServiceServer score_srv_;
  ros::Timer watchdog_;
};

}  // namespace ros_glue
}  // namespace rl2
