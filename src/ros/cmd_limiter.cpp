#include "rl2/ros/cmd_limiter.h"

#include "rl2/ros/ros_params.h"

namespace rl2 {
namespace ros_glue {

CmdLimiter::CmdLimiter(ros::NodeHandle nh_in, ros::NodeHandle pnh_in)
    : nh_(nh_in), limiter_(commandLimiterParams(RosParams(pnh_in))) {  // throws naming the parameter
  ros::NodeHandle pnh(pnh_in);
  nh_.setCallbackQueue(&queue_);
  pnh.setCallbackQueue(&queue_);
  stamped_input_ = pnh.param<std::string>("stamped_input", "");
  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
  sent_pub_ = pnh.advertise<geometry_msgs::TwistStamped>("sent", 50);
  if (!stamped_input_.empty()) answers_pub_ = pnh.advertise<geometry_msgs::TwistStamped>("cmd_stamped", 10);
  // both planners publish here (the navigator and the LocalPlanner): a queue for each's latest
  cmd_sub_ = nh_.subscribe("cmd_vel_raw", 10, &CmdLimiter::onCommand, this, ros::TransportHints().tcpNoDelay());
  const CommandLimiterSettings& s = limiter_.settings();
  timer_ = nh_.createTimer(ros::Duration(0.5 / s.frequency), &CmdLimiter::onTimer, this);
  // a thread of its own: a planner's command is answered at once, not after the manager's
  // shared workers are done with scan updates (as the LocalPlanner's queue, rl2/ros/local_planner.h)
  spinner_ = std::make_unique<ControlSpinner>(&queue_, 1, "rl2_limiter",
                                              pnh.param("realtime_priority", kDefaultRealtimePriority));
  ROS_INFO("cmd_limiter: %s -> %s within v [%.2f, %.2f] m/s, |w| <= %.2f rad/s, accelerations %.2f m/s^2, "
           "%.2f rad/s^2 (planners at %.1f Hz; a stop after %.2f s without a command%s; its thread at %s)%s%s",
           cmd_sub_.getTopic().c_str(), cmd_pub_.getTopic().c_str(), s.robot.v_min, s.robot.v_max, s.robot.w_max,
           s.robot.acc_v, s.robot.acc_w, s.frequency, s.cmd_timeout, s.cmd_timeout > 0 ? "" : ": never",
           spinner_->describe().c_str(),
           stamped_input_.empty() ? "" : "; stamps from ", stamped_input_.c_str());
}

CmdLimiter::~CmdLimiter() {
  spinner_.reset();
  ROS_INFO("cmd_limiter: %ld commands: %ld clamped to the velocity limits, %ld non-finite, %ld sent short of their "
           "target by the acceleration limits; %ld of its own, %ld planner timeouts",
           limiter_.commands(), limiter_.clamped(), limiter_.rejected(), limiter_.rateLimited(), limiter_.own(),
           limiter_.timeouts());
}

double CmdLimiter::clock(const ros::Time& now) {
  if (!last_now_.isZero() && now < last_now_) {
    ROS_WARN("cmd_limiter: the clock went back (%.3f s -> %.3f s); starting again from rest", last_now_.toSec(),
             now.toSec());
    limiter_.reset();
    pending_ = early_ = false;
  }
  last_now_ = now;
  return now.toSec();
}

void CmdLimiter::send(const LimitedCommand& c, const ros::Time& now) {
  geometry_msgs::Twist out;
  out.linear.x = c.v;
  out.angular.z = c.w;
  cmd_pub_.publish(out);
  if (sent_pub_.getNumSubscribers() > 0) {
    geometry_msgs::TwistStamped st;
    st.header.stamp = now;
    st.twist = out;
    sent_pub_.publish(st);
  }
}

void CmdLimiter::onCommand(const ros::MessageEvent<const geometry_msgs::Twist>& event) {
  const geometry_msgs::Twist& in = *event.getConstMessage();
  const double v = in.linear.x, w = in.angular.z;
  const ros::Time now = ros::Time::now();
  std::lock_guard<std::mutex> lock(mutex_);
  const LimitedCommand c = limiter_.command(v, w, clock(now));
  const DiffDriveSettings& lim = limiter_.settings().robot;
  if (c.rejected) {
    ROS_WARN_THROTTLE(2.0, "cmd_limiter: %s sent a non-finite command (%g, %g): stopping (%ld so far)",
                      event.getPublisherName().c_str(), v, w, limiter_.rejected());
  } else if (c.clamped) {
    ROS_WARN_THROTTLE(5.0, "cmd_limiter: %s sent (%.2f, %.2f) outside v in [%.2f, %.2f] m/s, |w| <= %.2f rad/s: "
                      "clamped (%ld of %ld commands so far)", event.getPublisherName().c_str(), v, w, lim.v_min,
                      lim.v_max, lim.w_max, limiter_.clamped(), limiter_.commands());
  }
  if (c.rate_limited) {
    ROS_DEBUG_THROTTLE(1.0, "cmd_limiter: (%.2f, %.2f) from %s sent as (%.2f, %.2f) (acceleration limits)", v, w,
                       event.getPublisherName().c_str(), c.v, c.w);
  }
  send(c, now);
  geometry_msgs::Twist sent;
  sent.linear.x = c.v;
  sent.angular.z = c.w;
  if (stamped_sub_.getTopic().empty()) {
    pending_ = early_ = false;
    return;
  }
  // its copy came first (within a planner's period): answered now
  const double period = 1.0 / limiter_.settings().frequency;
  if (early_ && early_copy_.twist.linear.x == v && early_copy_.twist.angular.z == w &&
      early_from_ == event.getPublisherName() && now >= early_at_ && (now - early_at_).toSec() <= period) {
    early_ = pending_ = false;
    answer(early_copy_.header, sent);
    return;
  }
  early_ = false;
  pending_ = true;
  pending_v_ = v;
  pending_w_ = w;
  pending_from_ = event.getPublisherName();
  pending_out_ = sent;
}

void CmdLimiter::answer(const std_msgs::Header& header, const geometry_msgs::Twist& sent) {
  geometry_msgs::TwistStamped a;
  a.header = header;
  a.twist = sent;
  answers_pub_.publish(a);
}

void CmdLimiter::onStamped(const ros::MessageEvent<const geometry_msgs::TwistStamped>& event) {
  const geometry_msgs::TwistStamped& in = *event.getConstMessage();
  std::lock_guard<std::mutex> lock(mutex_);
  // the planner publishes the stamped copy right after the raw command: the copy names the
  // scan that the command just sent answers. In one process (the LocalPlanner in this manager)
  // they are queued in that order; over TCP the copy may come first, and waits for its command.
  if (pending_ && in.twist.linear.x == pending_v_ && in.twist.angular.z == pending_w_ &&
      event.getPublisherName() == pending_from_) {
    pending_ = false;
    answer(in.header, pending_out_);
    return;
  }
  early_ = true;
  early_copy_ = in;
  early_from_ = event.getPublisherName();
  early_at_ = ros::Time::now();
}

void CmdLimiter::onTimer(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!stamped_input_.empty()) {
    const bool wanted = answers_pub_.getNumSubscribers() > 0;
    if (wanted && stamped_sub_.getTopic().empty()) {
      stamped_sub_ = nh_.subscribe(stamped_input_, 10, &CmdLimiter::onStamped, this, ros::TransportHints().tcpNoDelay());
    } else if (!wanted && !stamped_sub_.getTopic().empty()) {
      stamped_sub_.shutdown();
      stamped_sub_ = ros::Subscriber();
      pending_ = early_ = false;
    }
  }
  LimitedCommand c;
  if (!limiter_.update(clock(now), &c)) return;
  if (c.timeout) {
    ROS_WARN_THROTTLE(2.0, "cmd_limiter: no command on %s for %.2f s (~cmd_timeout) while moving: ramping to a stop "
                      "(%ld times so far)", cmd_sub_.getTopic().c_str(), limiter_.settings().cmd_timeout,
                      limiter_.timeouts());
  }
  send(c, now);
}

}  // namespace ros_glue
}  // namespace rl2
