#include "rl2/ros/local_planner.h"

#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <visualization_msgs/MarkerArray.h>
#include <tf2/utils.h>

#include "rl2/ros/conversions.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace rl2 {
namespace ros_glue {
namespace {

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::unique_ptr<RlPlanner> loadPlanner(const std::string& path, bool final_approach) {
  if (endsWith(path, ".pt") && std::ifstream(path).good()) {
    throw std::runtime_error("model file '" + path + "' is a torch checkpoint; the local planner reads its safetensors "
                             "export: python -m rl2.policy --export " + path);
  }
  return std::make_unique<RlPlanner>(RlPlanner::fromFile(path, final_approach));
}

double positiveParam(ros::NodeHandle& pnh, const std::string& name, double fallback) {
  const double v = pnh.param(name, fallback);
  if (!(std::isfinite(v) && v > 0)) {
    throw std::invalid_argument("parameter " + pnh.resolveName(name) + " must be positive, got " + std::to_string(v));
  }
  return v;
}

}  // namespace

LocalPlanner::LocalPlanner(ros::NodeHandle nh_in, ros::NodeHandle pnh_in) : tf_listener_(tf_buffer_) {
  ros::NodeHandle nh(nh_in), pnh(pnh_in);
  nh.setCallbackQueue(&queue_);
  pnh.setCallbackQueue(&queue_);
  model_ = pnh.param<std::string>("model", "");
  if (model_.empty()) throw std::invalid_argument("parameter " + pnh.resolveName("model") + " (policy .safetensors) is not set");
  planner_ = loadPlanner(model_, pnh.param("final_approach", true));
  base_frame_ = pnh.param<std::string>("base_frame", "base_footprint");
  global_frame_ = pnh.param<std::string>("global_frame", "map");
  subgoal_timeout_ = positiveParam(pnh, "subgoal_timeout", 0.5);
  scan_timeout_ = positiveParam(pnh, "scan_timeout", 0.5);
  use_guard_ = pnh.param("static_guard", true);
  guard_settings_.radius = positiveParam(pnh, "robot_radius", guard_settings_.radius);
  guard_settings_.margin = pnh.param("static_guard_margin", guard_settings_.margin);
  // a command acts a cycle after the scan it answers, and for a cycle: two periods
  guard_settings_.period = positiveParam(pnh, "static_guard_period", 0.2);
  guard_settings_.validate();  // throws std::invalid_argument naming the bad value
  use_shield_ = pnh.param("crowd_shield", false);
  auto& cs = shield_settings_;
  cs.horizon = positiveParam(pnh, "crowd_shield_horizon", cs.horizon);
  cs.margin = pnh.param("crowd_shield_margin", cs.margin);
  cs.people_radius = positiveParam(pnh, "crowd_shield_people_radius", cs.people_radius);
  cs.robot_regard = pnh.param("crowd_shield_robot_regard", cs.robot_regard);  // cs.validate() checks [0, 1]
  cs.ranking.shallow_contact_first = pnh.param("crowd_shield_shallow_contact_first", cs.ranking.shallow_contact_first);
  cs.tracker.fit_bodies = pnh.param("crowd_shield_fit_bodies", cs.tracker.fit_bodies);
  cs.heading_spread = pnh.param("crowd_shield_heading_spread", cs.heading_spread);  // cs.validate(): [0, pi]
  const std::string intent = pnh.param<std::string>("crowd_shield_intent", personIntentName(cs.intent));
  cs.intent = personIntentFrom(intent);  // throws std::invalid_argument for an unknown name
  if (cs.intent == PersonIntent::kRoutes) {
    throw std::invalid_argument("parameter " + pnh.resolveName("crowd_shield_intent") +
                                " = routes needs the scene's pedestrian routes, which the node does not have: use "
                                "speed or heading");
  }
  shield_step_ = positiveParam(pnh, "crowd_shield_step", shield_step_);
  robot_model_.radius = guard_settings_.radius;
  robot_model_.acc_v = positiveParam(pnh, "acc_lim_x", robot_model_.acc_v);
  robot_model_.acc_w = positiveParam(pnh, "acc_lim_theta", robot_model_.acc_w);
  cs.ranking.acc_v = robot_model_.acc_v;  // the candidates: what the robot can reach
  cs.ranking.acc_w = robot_model_.acc_w;
  cs.ranking.max_v = planner_->settings().network.v_max;  // within the actor's limits
  cs.ranking.max_w = planner_->settings().network.w_max;
  robot_model_.validate();
  cs.validate();
  last_scan_ = ros::Time(0);

  cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  stamped_pub_ = pnh.advertise<geometry_msgs::TwistStamped>("cmd_stamped", 1);
  const auto hints = ros::TransportHints().tcpNoDelay();
  odom_sub_ = nh.subscribe("odom", 1, &LocalPlanner::onOdom, this, hints);
  subgoal_sub_ = nh.subscribe("subgoal", 1, &LocalPlanner::onSubgoal, this, hints);
  scan_sub_ = nh.subscribe("scan", 1, &LocalPlanner::onScan, this, hints);
  if (use_shield_) {
    people_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("tracked_people", 1);
    veto_pub_ = pnh.advertise<geometry_msgs::TwistStamped>("crowd_shield_veto", 10);
  }
  if (use_guard_ || use_shield_) map_sub_ = nh.subscribe("map", 1, &LocalPlanner::onMap, this);
  score_srv_ = pnh.advertiseService("score_goals", &LocalPlanner::onScore, this);
  // scan watchdog: commands answer scans, so without scans a stop must come from here
  watchdog_ = nh.createTimer(ros::Duration(0.05), &LocalPlanner::onWatchdog, this);
  // two threads: a scan is answered while a critic request or odometry is being handled
  spinner_ = std::make_unique<ros::AsyncSpinner>(2, &queue_);
  spinner_->start();
  const auto& s = planner_->settings();
  ROS_INFO("local_planner: RL policy %s (%d beams x %d frames, every %d. scan; final approach %s; static guard %s; "
           "crowd shield %s)", model_.c_str(), s.network.beams, s.network.frames, s.frame_stride,
           s.final_approach ? "on" : "off", use_guard_ ? "on" : "off", use_shield_ ? "on" : "off");
}

LocalPlanner::~LocalPlanner() {
  if (spinner_) spinner_->stop();
}

void LocalPlanner::stop(const char* why) {
  if (driving_) {
    cmd_pub_.publish(geometry_msgs::Twist());
    ROS_INFO("local_planner: stopping (%s)", why);
  }
  driving_ = false;
}

void LocalPlanner::onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
  const double v = msg->twist.twist.linear.x, w = msg->twist.twist.angular.z;
  if (!std::isfinite(v) || !std::isfinite(w)) {
    ROS_WARN_THROTTLE(2.0, "local_planner: odometry twist (%g, %g) is not finite; ignored", v, w);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  v_ = v;
  w_ = w;
  const auto& p = msg->pose.pose;
  const Pose2D pose{p.position.x, p.position.y, tf2::getYaw(p.orientation)};
  if (pose.isFinite()) {  // for the static guard: where the robot is, in the odometry frame
    odom_pose_ = pose;
    odom_frame_ = msg->header.frame_id;
    odom_stamp_ = msg->header.stamp;
  }
}

void LocalPlanner::onSubgoal(const geometry_msgs::PointStamped::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (std::isnan(msg->point.x) && std::isnan(msg->point.y)) {  // the navigator's "stop now"
    have_subgoal_ = false;
    stop("the navigator ended the goal or is recovering");
    return;
  }
  if (!std::isfinite(msg->point.x) || !std::isfinite(msg->point.y)) {
    ROS_WARN_THROTTLE(2.0, "local_planner: sub-goal (%g, %g) is not finite; ignored", msg->point.x, msg->point.y);
    return;
  }
  subgoal_ = *msg;
  subgoal_received_ = ros::Time::now();
  have_subgoal_ = true;
}

void LocalPlanner::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  std::unique_ptr<StaticGuard> guard;
  std::unique_ptr<CrowdShield> shield;
  try {
    const auto grid = std::make_shared<const OccupancyGrid>(fromMessage(*msg));
    if (use_guard_) guard = std::make_unique<StaticGuard>(*grid, guard_settings_);
    if (use_shield_) shield = std::make_unique<CrowdShield>(grid, shield_settings_, crowd_model_, robot_model_, shield_step_);
  } catch (const std::exception& e) {
    ROS_ERROR("local_planner: map rejected, static guard and crowd shield off until a usable one arrives: %s", e.what());
    std::lock_guard<std::mutex> lock(mutex_);
    guard_.reset();
    shield_.reset();
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  guard_ = std::move(guard);
  shield_ = std::move(shield);
  ROS_INFO("local_planner: %s%s on a %u x %u map", use_guard_ ? "static guard" : "",
           use_shield_ ? (use_guard_ ? " and crowd shield" : "crowd shield") : "", msg->info.width, msg->info.height);
}

bool LocalPlanner::robotPose(Pose2D* pose, std::string* why) {
  if (odom_frame_.empty()) {
    *why = "no odometry yet";
    return false;
  }
  // The robot's pose in the map: the latest odometry pose, through tf's map -> odom
  // (which changes slowly), and driven on at the measured velocity for the odometry's age.
  Planar t;
  if (!lookup(global_frame_, odom_frame_, &t, why)) {
    *why = "no " + global_frame_ + " -> " + odom_frame_ + " transform: " + *why;
    return false;
  }
  const Pose2D& o = odom_pose_;
  *pose = Pose2D{t.x + t.c * o.x - t.s * o.y, t.y + t.s * o.x + t.c * o.y, o.yaw + std::atan2(t.s, t.c)};
  const double age = std::clamp((ros::Time::now() - odom_stamp_).toSec(), 0.0, 0.5);
  if (age > 0.0 && v_ > 0.0) {
    const double mid = pose->yaw + 0.5 * w_ * age;  // midpoint heading of the arc
    pose->x += v_ * age * std::cos(mid);
    pose->y += v_ * age * std::sin(mid);
    pose->yaw += w_ * age;
  }
  return true;
}

void LocalPlanner::guard(const Pose2D* pose, const std::string& no_pose, double* v, double* w) {
  if (!use_guard_) return;
  if (!guard_) {
    ROS_WARN_THROTTLE(5.0, "local_planner: static guard waiting for a map on %s", map_sub_.getTopic().c_str());
    return;
  }
  if (pose == nullptr) {
    ROS_WARN_THROTTLE(2.0, "local_planner: static guard skipped: %s", no_pose.c_str());
    return;
  }
  const GuardedCommand g = guard_->filter(*pose, v_, *v, *w);
  if (g.scale < 1.0) {
    ROS_DEBUG_THROTTLE(1.0, "local_planner: static guard kept %.0f %% of %.2f m/s", 100 * g.scale, *v);
  }
  *v = g.v;
  *w = g.w;
}

bool LocalPlanner::observeCrowd(const sensor_msgs::LaserScan& scan, Pose2D* base, std::string* why) {
  // the scan's origin and the robot when it was taken: tf at the scan's stamp (the static
  // guard's "now" pose would be up to a cycle later, and a tenth of a radian of turn puts the
  // walls 0.6 m off at 6 m)
  Pose2D lidar;
  const std::string& laser = scan.header.frame_id.empty() ? base_frame_ : scan.header.frame_id;
  if (!poseAt(laser, scan.header.stamp, &lidar, why)) return false;
  if (laser == base_frame_) {
    *base = lidar;
  } else if (!poseAt(base_frame_, scan.header.stamp, base, why)) {
    return false;
  }
  const double t = scan.header.stamp.toSec();
  auto observe = [&] {
    shield_->observe(t, lidar, scan.ranges.data(), scan.ranges.size(), scan.angle_min, scan.angle_increment,
                     scan.range_min, scan.range_max);
  };
  try {
    observe();
  } catch (const std::invalid_argument& e) {
    // time went back (a restarted simulation, a looped bag): start tracking afresh
    ROS_WARN("local_planner: crowd shield: %s; tracks dropped", e.what());
    shield_->reset();
    try {
      observe();
    } catch (const std::invalid_argument& again) {
      *why = std::string("scan not usable: ") + again.what();
      return false;
    }
  }
  return true;
}

bool LocalPlanner::shield(const sensor_msgs::LaserScan& scan, const Pose2D& base, double* v, double* w) {
  Planar t;
  std::string why;
  const std::string& frame = subgoal_.header.frame_id.empty() ? global_frame_ : subgoal_.header.frame_id;
  if (!lookup(global_frame_, frame, &t, &why)) {
    ROS_WARN_THROTTLE(2.0, "local_planner: crowd shield skipped: no %s -> %s transform: %s", global_frame_.c_str(),
                      frame.c_str(), why.c_str());
    return false;
  }
  const double gx = t.x + t.c * subgoal_.point.x - t.s * subgoal_.point.y;
  const double gy = t.y + t.s * subgoal_.point.x + t.c * subgoal_.point.y;
  RobotState robot;
  robot.pose = base;
  robot.v = v_;
  robot.w = w_;
  ShieldDecision d;
  try {
    d = shield_->filter(scan.header.stamp.toSec(), robot, gx, gy, *v, *w);
  } catch (const std::invalid_argument& e) {
    ROS_WARN_THROTTLE(2.0, "local_planner: crowd shield skipped: %s", e.what());
    return false;
  }
  if (!d.vetoed) return false;
  ROS_DEBUG("local_planner: crowd shield: (%.2f, %.2f) -> (%.2f, %.2f), predicted gap %.2f m", *v, *w, d.v, d.w, d.gap);
  ROS_INFO_THROTTLE(10.0, "local_planner: crowd shield replaced %ld of %ld commands so far",
                    static_cast<long>(shield_->vetoes()), static_cast<long>(shield_->cycles()));
  *v = d.v;
  *w = d.w;
  return true;
}

void LocalPlanner::publishPeople(const ros::Time& stamp) {
  // for rviz: each tracked person a disc (marker id = track id) and its velocity an arrow
  // from the disc's centre to where it will be in 1 s
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  for (const Pedestrian& p : shield_->tracker().people(stamp.toSec())) {
    visualization_msgs::Marker m;
    m.header.stamp = stamp;
    m.header.frame_id = global_frame_;
    m.ns = "tracked_people";
    m.id = static_cast<int>(p.id);
    m.type = visualization_msgs::Marker::CYLINDER;
    m.pose.position.x = p.x;
    m.pose.position.y = p.y;
    m.pose.position.z = 0.5;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = 2 * p.radius;
    m.scale.z = 1.0;
    m.color.r = 1.0;
    m.color.g = 0.5;
    m.color.a = 0.6;
    out.markers.push_back(m);
    m.ns = "tracked_velocity";
    m.type = visualization_msgs::Marker::ARROW;
    m.pose = geometry_msgs::Pose();
    m.pose.orientation.w = 1.0;
    m.points.resize(2);
    m.points[0].x = p.x;
    m.points[0].y = p.y;
    m.points[1].x = p.x + p.vx;
    m.points[1].y = p.y + p.vy;
    m.scale.x = 0.05;  // shaft and head diameters
    m.scale.y = 0.12;
    m.scale.z = 0.0;
    m.color.a = 1.0;
    out.markers.push_back(m);
  }
  people_pub_.publish(out);
}

bool LocalPlanner::baseFrom(const std::string& frame, Planar* t, std::string* why) {
  return lookup(base_frame_, frame.empty() ? global_frame_ : frame, t, why);
}

bool LocalPlanner::lookup(const std::string& target, const std::string& source, Planar* t, std::string* why,
                          const ros::Time& at) {
  geometry_msgs::TransformStamped tf;
  try {
    tf = tf_buffer_.lookupTransform(target, source, at, ros::Duration(0.05));
  } catch (const tf2::TransformException& e) {
    *why = e.what();
    return false;
  }
  const double a = tf2::getYaw(tf.transform.rotation);
  *t = Planar{tf.transform.translation.x, tf.transform.translation.y, std::cos(a), std::sin(a)};
  return true;
}

bool LocalPlanner::poseAt(const std::string& frame, const ros::Time& at, Pose2D* pose, std::string* why) {
  Planar t;
  if (!lookup(global_frame_, frame, &t, why, at)) return false;
  *pose = Pose2D{t.x, t.y, std::atan2(t.s, t.c)};
  return true;
}

void LocalPlanner::onWatchdog(const ros::TimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  // >= (less a hair): under sim time the clock moves in 0.1 s steps, and ">" would stop one step late
  const double since = (ros::Time::now() - last_scan_).toSec();
  if (driving_ && since >= scan_timeout_ - 1e-6) {
    ROS_ERROR("local_planner: no scan for %.2f s (> ~scan_timeout %.2f s); stopping the robot", since, scan_timeout_);
    stop("stale scans");
  }
}

void LocalPlanner::onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  geometry_msgs::Twist cmd;
  geometry_msgs::TwistStamped vetoed;  // the actor's command the crowd shield replaced
  bool veto = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time now = ros::Time::now();
    last_scan_ = now;
    try {
      planner_->pushScan(msg->ranges.data(), msg->ranges.size(), msg->angle_min, msg->angle_increment);
    } catch (const std::invalid_argument& e) {
      ROS_ERROR_THROTTLE(2.0, "local_planner: %s", e.what());
      stop("bad scan");
      return;
    }
    // where the robot is now (the static guard's) and was at the scan (the crowd shield's,
    // which tracks people on every scan)
    Pose2D pose, scan_base;
    std::string no_pose, no_scan_pose = "waiting for a map";
    const bool have_pose = use_guard_ && robotPose(&pose, &no_pose);
    const bool observed = shield_ && observeCrowd(*msg, &scan_base, &no_scan_pose);
    if (observed && people_pub_.getNumSubscribers() > 0) publishPeople(msg->header.stamp);
    if (!have_subgoal_ || (now - subgoal_received_).toSec() > subgoal_timeout_) {
      stop("no fresh sub-goal");
      return;
    }
    Planar t;
    std::string why;
    if (!baseFrom(subgoal_.header.frame_id, &t, &why)) {
      ROS_WARN_THROTTLE(2.0, "local_planner: cannot place the sub-goal in %s: %s", base_frame_.c_str(), why.c_str());
      stop("no transform");
      return;
    }
    const double gx = t.x + t.c * subgoal_.point.x - t.s * subgoal_.point.y;
    const double gy = t.y + t.s * subgoal_.point.x + t.c * subgoal_.point.y;
    auto [v, w] = planner_->act(gx, gy, v_, w_);
    if (use_shield_) {
      if (!shield_) {
        ROS_WARN_THROTTLE(5.0, "local_planner: crowd shield waiting for a map on %s", map_sub_.getTopic().c_str());
      } else if (!observed) {
        ROS_WARN_THROTTLE(2.0, "local_planner: crowd shield skipped: %s", no_scan_pose.c_str());
      } else {
        vetoed.twist.linear.x = v;
        vetoed.twist.angular.z = w;
        veto = shield(*msg, scan_base, &v, &w);
      }
    }
    guard(have_pose ? &pose : nullptr, no_pose, &v, &w);
    cmd.linear.x = v;
    cmd.angular.z = w;
    driving_ = true;
  }
  cmd_pub_.publish(cmd);
  if (stamped_pub_.getNumSubscribers() > 0) {
    geometry_msgs::TwistStamped st;
    st.header.stamp = msg->header.stamp;
    st.header.frame_id = base_frame_;
    st.twist = cmd;
    stamped_pub_.publish(st);
  }
  if (veto) {
    vetoed.header.stamp = msg->header.stamp;
    vetoed.header.frame_id = base_frame_;
    veto_pub_.publish(vetoed);
  }
}

bool LocalPlanner::onScore(rl2::ScoreGoals::Request& req, rl2::ScoreGoals::Response& res) {
  PolicyNetwork::RowMatrix goals(static_cast<Eigen::Index>(req.goals.size()), 2);
  for (size_t i = 0; i < req.goals.size(); ++i) {
    if (!std::isfinite(req.goals[i].x) || !std::isfinite(req.goals[i].y)) {
      ROS_WARN("local_planner: score_goals: candidate goal %zu is not finite; request refused", i);
      return false;
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!planner_->hasScan()) {
    ROS_WARN_THROTTLE(2.0, "local_planner: score_goals: no scan received yet; request refused");
    return false;
  }
  if (goals.rows() == 0) return true;
  Planar t;
  std::string why;
  if (!baseFrom(req.header.frame_id, &t, &why)) {
    ROS_WARN_THROTTLE(2.0, "local_planner: score_goals: cannot transform the goals from '%s': %s",
                      req.header.frame_id.c_str(), why.c_str());
    return false;
  }
  for (Eigen::Index i = 0; i < goals.rows(); ++i) {
    const double x = req.goals[i].x, y = req.goals[i].y;
    goals(i, 0) = static_cast<float>(t.x + t.c * x - t.s * y);
    goals(i, 1) = static_cast<float>(t.y + t.s * x + t.c * y);
  }
  const Eigen::VectorXf values = planner_->scoreGoals(goals, v_, w_);
  res.values.assign(values.data(), values.data() + values.size());
  return true;
}

}  // namespace ros_glue
}  // namespace rl2
