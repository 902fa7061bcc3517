#include "rl2/ros/local_planner.h"

#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <visualization_msgs/MarkerArray.h>
#include <tf2/utils.h>

#include "rl2/controller_params.h"
#include "rl2/frames.h"
#include "rl2/ros/conversions.h"
#include "rl2/ros/frame_id.h"
#include "rl2/ros/ros_params.h"
#include "rl2/ros/tf_wait.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace rl2 {
namespace ros_glue {
namespace {

constexpr double kTfWait = 0.05;  // [s, wall clock] the longest wait for a scan's tf
constexpr double kTfWaitReport = 0.005;  // [s] a wait for a scan's tf longer than this is reported
constexpr double kTfWaitReportPeriod = 30.0;  // [s, wall clock] at most one such report per period

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::shared_ptr<RlPlanner> loadPlanner(const std::string& path, bool final_approach) {
  if (endsWith(path, ".pt") && std::ifstream(path).good()) {
    throw std::runtime_error("model file '" + path + "' is a torch checkpoint; the local planner reads its safetensors "
                             "export: python -m rl2.learn.policy --export " + path);
  }
  return std::make_shared<RlPlanner>(RlPlanner::fromFile(path, final_approach));
}

double positiveParam(ros::NodeHandle& pnh, const std::string& name, double fallback) {
  const double v = pnh.param(name, fallback);
  if (!(std::isfinite(v) && v > 0)) {
    throw std::invalid_argument("parameter " + pnh.resolveName(name) + " must be positive, got " + std::to_string(v));
  }
  return v;
}

}  // namespace

LocalPlanner::LocalPlanner(ros::NodeHandle nh_in, ros::NodeHandle pnh_in) {
  ros::NodeHandle nh(nh_in), pnh(pnh_in), tf_nh(nh_in);
  nh.setCallbackQueue(&queue_);
  pnh.setCallbackQueue(&queue_);
  tf_nh.setCallbackQueue(&tf_queue_);
  model_ = pnh.param<std::string>("model", "");
  if (model_.empty()) throw std::invalid_argument("parameter " + pnh.resolveName("model") + " (policy .safetensors) is not set");
  const ControllerParams params = controllerParams(RosParams(pnh));  // throws std::invalid_argument naming the parameter
  controller_ = std::make_unique<Controller>(loadPlanner(model_, params.final_approach), params.settings);
  critic_ = std::make_unique<PolicyNetwork>(controller_->planner().network());
  base_frame_ = pnh.param<std::string>("base_frame", frames::kBase);
  global_frame_ = pnh.param<std::string>("global_frame", frames::kGlobal);
  subgoal_timeout_ = positiveParam(pnh, "subgoal_timeout", subgoal_timeout_);
  scan_timeout_ = positiveParam(pnh, "scan_timeout", scan_timeout_);
  const std::string record = pnh.param<std::string>("record_inputs", "");
  if (!record.empty()) record_ = std::make_unique<ControlLog>(record);  // throws std::runtime_error naming the file
  last_scan_ = ros::Time(0);

  const ControllerSettings& cs = controller_->settings();
  cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  stamped_pub_ = pnh.advertise<geometry_msgs::TwistStamped>("cmd_stamped", 1);
  const auto hints = ros::TransportHints().tcpNoDelay();
  odom_sub_ = nh.subscribe("odom", 1, &LocalPlanner::onOdom, this, hints);
  subgoal_sub_ = nh.subscribe("subgoal", 1, &LocalPlanner::onSubgoal, this, hints);
  scan_sub_ = nh.subscribe("scan", 1, &LocalPlanner::onScan, this, hints);
  if (cs.crowd_shield) {
    people_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("tracked_people", 1);
    veto_pub_ = pnh.advertise<geometry_msgs::TwistStamped>("crowd_shield_veto", 10);
  }
  if (cs.static_guard || cs.crowd_shield) map_sub_ = nh.subscribe("map", 1, &LocalPlanner::onMap, this);
  score_srv_ = pnh.advertiseService("score_goals", &LocalPlanner::onScore, this);
  // scan watchdog: commands answer scans, so without scans a stop must come from here
  watchdog_ = nh.createTimer(ros::Duration(0.05), &LocalPlanner::onWatchdog, this);
  // two threads: a scan is answered while a critic request or odometry is being handled
  const int priority = pnh.param("realtime_priority", kDefaultRealtimePriority);
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, tf_nh, false);
  tf_spinner_ = std::make_unique<ControlSpinner>(&tf_queue_, 1, "rl2_planner_tf", priority);
  spinner_ = std::make_unique<ControlSpinner>(&queue_, 2, "rl2_planner", priority);
  const auto& s = controller_->planner().settings();
  std::string filters;
  for (const auto& f : controller_->filters()) filters += std::string(filters.empty() ? "" : " -> ") + f->name();
  ROS_INFO("local_planner: RL policy %s (%d beams x %d frames, every %d. scan); filters: %s; limits v [%.2f, %.2f] m/s, "
           "|w| <= %.2f rad/s; threads at %s%s%s", model_.c_str(), s.network.beams, s.network.frames, s.frame_stride,
           filters.empty() ? "none" : filters.c_str(), cs.robot.v_min, cs.robot.v_max, cs.robot.w_max,
           spinner_->describe().c_str(),
           record_ ? "; recording inputs to " : "", record_ ? record_->path().c_str() : "");
}

LocalPlanner::~LocalPlanner() {
  spinner_.reset();
  tf_spinner_.reset();
  std::string links;
  for (const auto& l : tf_late_links_) {
    links += (links.empty() ? "; late: " : ", ") + l.first + " " + std::to_string(l.second);
  }
  ROS_INFO("local_planner: %ld of %ld tf lookups at a scan's stamp waited > %.0f ms for it (longest %.1f ms%s)",
           tf_late_, tf_stamped_lookups_, 1e3 * kTfWaitReport, 1e3 * tf_longest_wait_, links.c_str());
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
}

void LocalPlanner::onSubgoal(const rl2::LocalGoal::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (msg->action == rl2::LocalGoal::STOP) {
    have_subgoal_ = false;
    stop("the navigator ended the goal or drives itself (recovery)");
    return;
  }
  if (msg->action != rl2::LocalGoal::FOLLOW) {
    ROS_WARN_THROTTLE(2.0, "local_planner: sub-goal action %d is neither STOP nor FOLLOW; stopping", msg->action);
    have_subgoal_ = false;
    stop("unknown sub-goal action");
    return;
  }
  if (!std::isfinite(msg->target.x) || !std::isfinite(msg->target.y)) {
    ROS_WARN_THROTTLE(2.0, "local_planner: sub-goal (%g, %g) is not finite; ignored", msg->target.x, msg->target.y);
    return;
  }
  subgoal_.header = msg->header;
  subgoal_.point = msg->target;
  subgoal_doubtful_ = msg->localization_doubtful;
  subgoal_received_ = ros::Time::now();
  have_subgoal_ = true;
}

void LocalPlanner::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  std::shared_ptr<const OccupancyGrid> grid;
  try {
    grid = std::make_shared<const OccupancyGrid>(fromMessage(*msg));
  } catch (const std::exception& e) {
    ROS_ERROR("local_planner: map rejected, the map-based filters keep the map they had (if any): %s", e.what());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    controller_->setMap(grid);
  } catch (const std::exception& e) {
    ROS_ERROR("local_planner: map rejected, the map-based filters keep the map they had (if any): %s", e.what());
    return;
  }
  if (record_) record_->mapSet();
  ROS_INFO("local_planner: map-based filters on a %u x %u map", msg->info.width, msg->info.height);
}

bool LocalPlanner::inputFor(const sensor_msgs::LaserScan& scan, ControlInput* in, std::string* why) {
  // the robot and the scan's origin when the scan was taken: tf at its stamp (a pose a cycle
  // later would put the walls 0.6 m off at 6 m after a tenth of a radian of turn)
  const std::string laser = scan.header.frame_id.empty() ? base_frame_ : tfFrameId(scan.header.frame_id, "local_planner");
  Planar b, l;
  if (!lookup(global_frame_, base_frame_, &b, why, scan.header.stamp)) return false;
  if (laser == base_frame_) {
    l = b;
  } else if (!lookup(global_frame_, laser, &l, why, scan.header.stamp)) {
    return false;
  }
  in->t = scan.header.stamp.toSec();
  in->pose = Pose2D{b.x, b.y, std::atan2(b.s, b.c)};
  in->lidar = Pose2D{l.x, l.y, std::atan2(l.s, l.c)};
  in->v = v_;
  in->w = w_;
  in->latency = std::max(0.0, (ros::Time::now() - scan.header.stamp).toSec());
  in->scan.ranges = scan.ranges.data();
  in->scan.n = scan.ranges.size();
  in->scan.angle_min = scan.angle_min;
  in->scan.angle_increment = scan.angle_increment;
  in->scan.range_min = scan.range_min;
  in->scan.range_max = scan.range_max;
  return true;
}

void LocalPlanner::publishPeople(const ros::Time& stamp) {
  // for rviz: each tracked person a disc (marker id = track id) and its velocity an arrow
  // from the disc's centre to where it will be at the shield's horizon, walking on as it walks
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  const double ahead = controller_->crowdShield()->settings().horizon;  // [s]
  for (const Pedestrian& p : controller_->crowdShield()->tracker().people(stamp.toSec())) {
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
    m.points[1].x = p.x + p.vx * ahead;
    m.points[1].y = p.y + p.vy * ahead;
    m.scale.x = 0.05;  // shaft and head diameters
    m.scale.y = 0.12;
    m.scale.z = 0.0;
    m.color.a = 1.0;
    out.markers.push_back(m);
  }
  people_pub_.publish(out);
}

std::string LocalPlanner::lateLink(const std::string& target, const std::string& source, const ros::Time& at) {
  // up the tree from source (its parents as tf knows them now) to target: the first link
  // without data at `at`
  std::string child = source, parent;
  for (int depth = 0; depth < 16 && child != target; ++depth, child = parent) {
    if (!tf_buffer_._getParent(child, ros::Time(0), parent)) return "no parent of " + child;
    if (!tf_buffer_.canTransform(parent, child, at)) return child + " -> " + parent;
  }
  return "none (every link came in meanwhile)";
}

bool LocalPlanner::lookup(const std::string& target, const std::string& source, Planar* t, std::string* why,
                          const ros::Time& at) {
  // A scan can reach this thread before the tf at its stamp reaches the listener's: wait for
  // it up to 50 ms on the wall clock (rl2/ros/tf_wait.h: tf2's own timeout sleeps on ROS time,
  // the ~100 ms outliers of measure_latency, docs/studies/latency.md).
  std::string missing;  // the link that was late the first time round
  double waited = 0;
  if (!tf_buffer_.canTransform(target, source, at)) {
    missing = lateLink(target, source, at);
    waited = waitForTransform(tf_buffer_, target, source, at, kTfWait);
  }
  if (!at.isZero()) {
    long late, lookups;
    double longest;
    bool report = false;
    {
      std::lock_guard<std::mutex> lock(tf_wait_mutex_);
      ++tf_stamped_lookups_;
      tf_longest_wait_ = std::max(tf_longest_wait_, waited);
      if (waited > kTfWaitReport) {
        ++tf_late_;
        ++tf_late_links_[missing];
        // throttled on the wall clock (ROS_WARN_THROTTLE's sim-time clock hides the first 30 s)
        const ros::WallTime now = ros::WallTime::now();
        report = tf_late_reported_.isZero() || (now - tf_late_reported_).toSec() >= kTfWaitReportPeriod;
        if (report) tf_late_reported_ = now;
      }
      late = tf_late_;
      lookups = tf_stamped_lookups_;
      longest = tf_longest_wait_;
    }
    if (report) {
      ROS_WARN("local_planner: waited %.1f ms for tf %s -> %s at %.3f s (it came after the scan: a late odometry or "
               "localizer transform adds to the command's latency); %ld of %ld such lookups so far, longest %.1f ms "
               "(%s)", 1e3 * waited, source.c_str(), target.c_str(), at.toSec(), late, lookups, 1e3 * longest,
               missing.c_str());
    }
  }
  geometry_msgs::TransformStamped tf;
  try {
    tf = tf_buffer_.lookupTransform(target, source, at);
  } catch (const tf2::TransformException& e) {
    *why = e.what();
    return false;
  }
  const double a = tf2::getYaw(tf.transform.rotation);
  *t = Planar{tf.transform.translation.x, tf.transform.translation.y, std::cos(a), std::sin(a)};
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
    ControlInput in;
    std::string why;
    if (!inputFor(*msg, &in, &why)) {
      ROS_WARN_THROTTLE(2.0, "local_planner: no robot pose in %s at the scan's stamp: %s", global_frame_.c_str(),
                        why.c_str());
      stop("no pose");
      return;
    }
    try {
      controller_->observe(in);
    } catch (const std::invalid_argument& e) {
      ROS_ERROR_THROTTLE(2.0, "local_planner: %s", e.what());
      stop("bad scan");
      return;
    }
    const CrowdShield* crowd = controller_->crowdShield();
    if (crowd && people_pub_.getNumSubscribers() > 0) publishPeople(msg->header.stamp);
    if (!have_subgoal_ || (now - subgoal_received_).toSec() > subgoal_timeout_) {
      if (record_) record_->observed(in);
      stop("no fresh sub-goal");
      return;
    }
    Planar t;
    const std::string& frame = subgoal_.header.frame_id.empty() ? global_frame_ : subgoal_.header.frame_id;
    if (!lookup(global_frame_, frame, &t, &why)) {
      ROS_WARN_THROTTLE(2.0, "local_planner: cannot place the sub-goal in %s: %s", global_frame_.c_str(), why.c_str());
      if (record_) record_->observed(in);
      stop("no transform");
      return;
    }
    in.goal_x = t.x + t.c * subgoal_.point.x - t.s * subgoal_.point.y;
    in.goal_y = t.y + t.s * subgoal_.point.x + t.c * subgoal_.point.y;
    in.localization_doubtful = subgoal_doubtful_;
    ControlOutput out;
    try {
      out = controller_->command(in);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(2.0, "local_planner: %s", e.what());
      if (record_) record_->observed(in);
      stop("controller error");
      return;
    }
    if (record_) record_->commanded(in, out.v, out.w);
    for (const ControlStep& st : out.steps) {
      if (st.step.changed) {
        ROS_DEBUG_THROTTLE(1.0, "local_planner: %s", st.step.note.c_str());
      } else if (!st.step.note.empty()) {
        ROS_WARN_THROTTLE(5.0, "local_planner: %s %s", st.filter.c_str(), st.step.note.c_str());
      }
      if (st.filter == "crowd_shield" && st.step.changed) veto = true;
    }
    if (veto) {
      ROS_INFO_THROTTLE(10.0, "local_planner: crowd shield replaced %ld of %ld commands so far",
                        static_cast<long>(crowd->vetoes()), static_cast<long>(crowd->cycles()));
      // the command as it reached the shield (the actor's, after the filters before it)
      double v = out.actor_v, w = out.actor_w;
      for (const ControlStep& st : out.steps) {
        if (st.filter == "crowd_shield") break;
        v = st.step.v;
        w = st.step.w;
      }
      vetoed.twist.linear.x = v;
      vetoed.twist.angular.z = w;
    }
    if (out.limited) ROS_WARN_THROTTLE(5.0, "local_planner: command limited to the robot's velocity limits");
    cmd.linear.x = out.v;
    cmd.angular.z = out.w;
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
  // the observation under the lock (a copy: a few kB), the rest outside it
  std::vector<float> frames;
  Eigen::Vector2f velocity;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const RlPlanner& planner = controller_->planner();
    if (!planner.hasScan()) {
      ROS_WARN_THROTTLE(2.0, "local_planner: score_goals: no scan received yet; request refused");
      return false;
    }
    frames = planner.frames();
    velocity = Eigen::Vector2f(static_cast<float>(v_), static_cast<float>(w_));
  }
  if (goals.rows() == 0) return true;
  Planar t;
  std::string why;
  if (!lookup(base_frame_, req.header.frame_id.empty() ? global_frame_ : req.header.frame_id, &t, &why)) {
    ROS_WARN_THROTTLE(2.0, "local_planner: score_goals: cannot transform the goals from '%s': %s",
                      req.header.frame_id.c_str(), why.c_str());
    return false;
  }
  for (Eigen::Index i = 0; i < goals.rows(); ++i) {
    const double x = req.goals[i].x, y = req.goals[i].y;
    goals(i, 0) = static_cast<float>(t.x + t.c * x - t.s * y);
    goals(i, 1) = static_cast<float>(t.y + t.s * x + t.c * y);
  }
  if (!goals.allFinite()) {
    ROS_WARN("local_planner: score_goals: a candidate goal is not finite in %s; request refused", base_frame_.c_str());
    return false;
  }
  std::lock_guard<std::mutex> lock(critic_mutex_);
  const Eigen::VectorXf values = critic_->criticValues(frames.data(), goals, velocity);
  res.values.assign(values.data(), values.data() + values.size());
  return true;
}

}  // namespace ros_glue
}  // namespace rl2
