/// @file cmd_limiter.h
/// @brief The navigation graph's output stage in ROS: rl2::CommandLimiter
/// (rl2/command_limiter.h) between the planners and the robot. Every command on cmd_vel_raw
/// (the navigator's DWA, recoveries and stops; the LocalPlanner's actor under its filters)
/// is answered at once on cmd_vel, clamped to the velocity limits and rate-limited to the
/// acceleration limits; a ramp the planners stop feeding (a single stop) is finished by the
/// limiter's own commands, and a planner gone quiet for ~cmd_timeout while moving is
/// answered with a ramp to a stop. It runs as the nodelet rl2/CmdLimiter in the manager of
/// the LocalPlanner (launch/move_base.launch), on a callback queue and thread of its own.
///
/// Topics: cmd_vel_raw (geometry_msgs/Twist) -> cmd_vel (geometry_msgs/Twist);
/// ~sent (geometry_msgs/TwistStamped, while subscribed): every command sent on cmd_vel,
/// stamped with the time it was sent (the clock the ramp counts: sim time in simulation);
/// with ~stamped_input set, ~cmd_stamped (geometry_msgs/TwistStamped, while subscribed): each
/// command sent in answer to a raw command that its planner also published on ~stamped_input
/// stamped with the sensor data it answers (the LocalPlanner's ~cmd_stamped, with the scan's
/// stamp), with that stamp - scan -> cmd_vel latency through the limiter (measure_latency).
/// Parameters: ~max_vel_x, ~min_vel_x [m/s], ~max_vel_theta [rad/s], ~acc_lim_x [m/s^2],
/// ~acc_lim_theta [rad/s^2] (defaults: rl2::DiffDriveSettings, the robot's), ~frequency [Hz]
/// (the planners' command rate, 10), ~cmd_timeout [s] (0.5; 0 = never), ~stamped_input (a
/// topic, "" = none). Clamped and non-finite commands are logged (throttled) with the
/// publisher's name; the counts are logged at shutdown.
#pragma once

#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <memory>
#include <mutex>
#include <string>

#include "rl2/command_limiter.h"
#include "rl2/ros/control_spinner.h"

namespace rl2 {
namespace ros_glue {

class CmdLimiter {
 public:
  /// Throws std::invalid_argument naming a bad parameter.
  CmdLimiter(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~CmdLimiter();  ///< stops the callback thread; logs the counts

 private:
  void onCommand(const ros::MessageEvent<const geometry_msgs::Twist>& event);
  void onStamped(const ros::MessageEvent<const geometry_msgs::TwistStamped>& event);
  /// The limiter's own commands (CommandLimiter::update); (un)subscribes ~stamped_input as
  /// ~cmd_stamped gains or loses its subscribers.
  void onTimer(const ros::TimerEvent&);
  /// Publishes `c` (call with mutex_ held; publishing to in-process subscribers only queues).
  void send(const LimitedCommand& c, const ros::Time& now);
  /// The ROS time for the limiter; resets it when the clock went back (a restarted simulation).
  double clock(const ros::Time& now);

  ros::NodeHandle nh_;
  ros::CallbackQueue queue_;
  std::unique_ptr<ControlSpinner> spinner_;  // at ~realtime_priority where allowed (rl2/ros/control_spinner.h)
  std::mutex mutex_;
  CommandLimiter limiter_;
  std::string stamped_input_;
  ros::Time last_now_;
  /// Answers on ~cmd_stamped (call with mutex_ held).
  void answer(const std_msgs::Header& header, const geometry_msgs::Twist& sent);

  // the latest raw command answered, for pairing with its stamped copy on ~stamped_input
  bool pending_ = false;
  double pending_v_ = 0, pending_w_ = 0;
  std::string pending_from_;
  geometry_msgs::Twist pending_out_;
  // a stamped copy that came before its raw command (they travel on two connections: over
  // TCP either may arrive first), paired with the next raw command if that is its value
  bool early_ = false;
  geometry_msgs::TwistStamped early_copy_;
  std::string early_from_;
  ros::Time early_at_;
  ros::Publisher cmd_pub_, sent_pub_, answers_pub_;
  ros::Subscriber cmd_sub_, stamped_sub_;
  ros::Timer timer_;
};

}  // namespace ros_glue
}  // namespace rl2
