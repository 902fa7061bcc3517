#include "rl2/ros/localizer.h"

#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <std_msgs/Float32.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2/utils.h>
#include <xmlrpcpp/XmlRpcException.h>

#include <algorithm>
#include <cmath>

#include "rl2/frames.h"
#include "rl2/localizer_params.h"
#include "rl2/ros/conversions.h"
#include "rl2/ros/frame_id.h"
#include "rl2/ros/ros_params.h"
#include "rl2/ros/tf_wait.h"

namespace rl2 {
namespace ros_glue {

namespace {

tf2::Transform toTf(const Pose2D& p) {
  tf2::Quaternion q;
  q.setRPY(0, 0, p.yaw);
  return tf2::Transform(q, tf2::Vector3(p.x, p.y, 0.0));
}

Pose2D fromTf(const tf2::Transform& t) {
  return Pose2D{t.getOrigin().x(), t.getOrigin().y(), tf2::getYaw(t.getRotation())};
}

}  // namespace

Localizer::Localizer(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_) {
  settings_ = localizerParams(RosParams(pnh));  // amcl names; throws std::invalid_argument naming the parameter
  ParticleFilterSettings& s = settings_;
  laser_max_range_ = pnh.param("laser_max_range", -1.0);
  laser_min_range_ = pnh.param("laser_min_range", -1.0);
  if (laser_max_range_ > 0) s.laser.range_max = laser_max_range_;
  s.validate();  // throws std::invalid_argument naming the parameter
  global_frame_ = pnh.param<std::string>("global_frame_id", frames::kGlobal);
  odom_frame_ = pnh.param<std::string>("odom_frame_id", frames::kOdom);
  base_frame_ = pnh.param<std::string>("base_frame_id", frames::kBase);
  transform_tolerance_ = pnh.param("transform_tolerance", 0.1);
  tf_broadcast_ = pnh.param("tf_broadcast", true);
  initial_pose_ = Pose2D{pnh.param("initial_pose_x", 0.0), pnh.param("initial_pose_y", 0.0),
                         pnh.param("initial_pose_a", 0.0)};
  initial_cov_[0] = pnh.param("initial_cov_xx", 0.5 * 0.5);
  initial_cov_[4] = pnh.param("initial_cov_yy", 0.5 * 0.5);
  initial_cov_[8] = pnh.param("initial_cov_aa", (M_PI / 12.0) * (M_PI / 12.0));
  if (pnh.param("use_initial_pose", true)) {
    pending_pose_ = std::make_pair(initial_pose_, initial_cov_);
  } else if (pnh.param("start_with_global_localization", false)) {
    // no start pose known (a recording, a robot switched on anywhere): global localization on
    // the first scan with a map, unless /initialpose comes first
    start_global_ = pending_global_ = true;
  }
  // A respawned localizer (same launch session) resumes from the pose its previous
  // instance saved (like amcl writing its estimate back to the parameter server), moved
  // on by the odometry since: saved map pose * saved odom pose^-1 * odom pose now.
  save_pose_rate_ = pnh.param("save_pose_rate", 1.0);
  session_ = pnh.param<std::string>("session", "");
  XmlRpc::XmlRpcValue saved;
  if (!session_.empty() && pnh.getParam("saved_pose", saved) && saved.getType() == XmlRpc::XmlRpcValue::TypeStruct) {
    try {
      if (static_cast<std::string>(saved["session"]) == session_) {
        auto num = [&](const char* k) { return static_cast<double>(saved[k]); };
        Resume r;
        r.pose = Pose2D{num("x"), num("y"), num("a")};
        r.odom = Pose2D{num("odom_x"), num("odom_y"), num("odom_a")};
        r.cov = initial_cov_;
        r.cov[0] = std::max(num("cov_xx"), 0.2 * 0.2);
        r.cov[4] = std::max(num("cov_yy"), 0.2 * 0.2);
        r.cov[8] = std::max(num("cov_aa"), 0.1 * 0.1);
        resume_ = r;
        pending_pose_.reset();
        pending_global_ = false;
        ROS_WARN("rl2 localizer: restarted; resuming from the pose saved by the previous instance (%.2f, %.2f, %.2f) "
                 "and the odometry since", r.pose.x, r.pose.y, r.pose.yaw);
      }
    } catch (const XmlRpc::XmlRpcException& e) {
      ROS_WARN("rl2 localizer: ignoring a malformed ~saved_pose (%s)", e.getMessage().c_str());
    }
  }

  pose_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("amcl_pose", 2, true);
  cloud_pub_ = nh.advertise<geometry_msgs::PoseArray>("particlecloud", 2, true);
  score_pub_ = nh.advertise<std_msgs::Float32>("match_score", 2);
  map_sub_ = nh.subscribe("map", 1, &Localizer::onMap, this);
  scan_sub_ = nh.subscribe("scan", 5, &Localizer::onScan, this, ros::TransportHints().tcpNoDelay());
  pose_sub_ = nh.subscribe("initialpose", 2, &Localizer::onInitialPose, this);
  global_srv_ = nh.advertiseService("global_localization", &Localizer::onGlobalLocalization, this);
  ROS_INFO("rl2 localizer: %d..%d particles, %d beams, frames %s -> %s -> %s; start: %s", s.min_particles,
           s.max_particles, s.laser_max_beams, global_frame_.c_str(), odom_frame_.c_str(), base_frame_.c_str(),
           resume_ ? "the saved pose" : pending_pose_ ? "~initial_pose_*" : pending_global_ ? "global localization"
                                                                                               : "waiting for /initialpose");
}

void Localizer::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    auto grid = std::make_shared<const OccupancyGrid>(fromMessage(*msg));
    pf_ = std::make_unique<ParticleFilter>(grid, settings_);
  } catch (const std::exception& e) {
    ROS_ERROR("rl2 localizer: cannot use the map: %s", e.what());
    return;
  }
  if (have_estimate_) pending_pose_ = std::make_pair(initial_pose_, initial_cov_);  // new map: restart there
  force_update_ = true;
  ROS_INFO("rl2 localizer: map %u x %u at %.3f m", msg->info.width, msg->info.height, msg->info.resolution);
}

void Localizer::applyInitialPose(const Pose2D& requested, const double cov[9]) {
  Pose2D mean = requested;
  const double snap = pf_->settings().initial_pose_snap;
  if (std::isfinite(mean.x) && std::isfinite(mean.y)) {
    // A pose in a wall or unknown space (an odometry prediction through a wall from the mode
    // switcher, a careless click in rviz) would put every particle where no scan fits.
    if (!pf_->grid().nearestFree(requested.x, requested.y, snap, &mean.x, &mean.y)) {
      ROS_ERROR("rl2 localizer: initial pose (%.2f, %.2f) rejected: no known free cell within %.2f m "
                "(initial_pose_snap)", requested.x, requested.y, snap);
      return;
    }
    if (mean.x != requested.x || mean.y != requested.y)
      ROS_WARN("rl2 localizer: initial pose (%.2f, %.2f) is in an obstacle or unknown space; moved to the nearest "
               "free cell (%.2f, %.2f)", requested.x, requested.y, mean.x, mean.y);
  }
  try {
    pf_->setPose(mean, cov);
    pf_->resetOdometry();
    force_update_ = true;
    have_estimate_ = true;
    ROS_INFO("rl2 localizer: initial pose (%.2f, %.2f, %.2f)", mean.x, mean.y, mean.yaw);
  } catch (const std::invalid_argument& e) {
    ROS_ERROR("rl2 localizer: initial pose rejected: %s", e.what());
  }
}

void Localizer::onInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != global_frame_ &&
      msg->header.frame_id != "/" + global_frame_) {
    ROS_ERROR("rl2 localizer: initial pose must be in frame '%s', got '%s'", global_frame_.c_str(),
              msg->header.frame_id.c_str());
    return;
  }
  const auto& p = msg->pose.pose;
  const Pose2D mean{p.position.x, p.position.y, tf2::getYaw(p.orientation)};
  const auto& c = msg->pose.covariance;  // 6x6 over x, y, z, roll, pitch, yaw
  std::array<double, 9> cov = {c[0], c[1], c[5], c[6], c[7], c[11], c[30], c[31], c[35]};
  std::lock_guard<std::mutex> lock(mutex_);
  pending_pose_ = std::make_pair(mean, cov);
  pending_global_ = false;
}

void Localizer::startGlobalLocalization() {
  pf_->globalLocalization();
  pf_->resetOdometry();
  pending_global_ = false;
  force_update_ = true;
  have_estimate_ = true;
}

bool Localizer::onGlobalLocalization(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_pose_.reset();
  pending_global_ = true;  // without a map yet: done on the first scan after it
  if (pf_) {
    startGlobalLocalization();
    publish(ros::Time::now(), true);  // show the spread cloud right away
  }
  ROS_INFO("rl2 localizer: global localization (%d particles over the free space)", settings_.max_particles);
  return true;
}

void Localizer::onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!pf_) {
    ROS_WARN_THROTTLE(5.0, "rl2 localizer: no map received on %s yet", map_sub_.getTopic().c_str());
    return;
  }
  if (pending_pose_) {
    applyInitialPose(pending_pose_->first, pending_pose_->second.data());
    pending_pose_.reset();
  }
  if (pending_global_) startGlobalLocalization();
  // Malformed scans.
  if (msg->ranges.empty() || !(std::abs(msg->angle_increment) > 0.0f) || !std::isfinite(msg->angle_increment) ||
      !std::isfinite(msg->angle_min) ||
      !std::isfinite(msg->angle_max)) {
    ROS_WARN_THROTTLE(5.0, "rl2 localizer: scan with no ranges or invalid angles ignored");
    return;
  }
  const double span = (msg->angle_max - msg->angle_min) / msg->angle_increment;
  const long expected = std::lround(span) + 1;
  if (std::labs(expected - static_cast<long>(msg->ranges.size())) > 1) {
    ROS_WARN_THROTTLE(5.0, "rl2 localizer: scan has %zu ranges but its angles imply %ld; ignored",
                      msg->ranges.size(), expected);
    return;
  }
  // Time going backwards (a simulator reset, a bag loop): start over.
  if (!last_scan_stamp_.isZero() && msg->header.stamp + ros::Duration(0.5) < last_scan_stamp_) {
    ROS_WARN("rl2 localizer: time went backwards (%.3f -> %.3f s); resetting the filter to the initial pose",
             last_scan_stamp_.toSec(), msg->header.stamp.toSec());
    tf_buffer_.clear();
    if (start_global_) {
      startGlobalLocalization();
    } else {
      applyInitialPose(initial_pose_, initial_cov_.data());
    }
    last_scan_stamp_ = msg->header.stamp;
    return;
  }
  last_scan_stamp_ = msg->header.stamp;

  geometry_msgs::TransformStamped odom_base, base_laser;
  try {
    // on the wall clock (rl2/ros/tf_wait.h): tf2's timeout on the simulator's clock stalled
    // this thread 100 ms for an odometry tf a few ms behind the scan
    const std::string laser = tfFrameId(msg->header.frame_id, "rl2 localizer");
    waitForTransform(tf_buffer_, odom_frame_, base_frame_, msg->header.stamp, kScanTfWait);
    odom_base = tf_buffer_.lookupTransform(odom_frame_, base_frame_, msg->header.stamp);
    waitForTransform(tf_buffer_, base_frame_, laser, msg->header.stamp, kScanTfWait);
    base_laser = tf_buffer_.lookupTransform(base_frame_, laser, msg->header.stamp);
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(2.0, "rl2 localizer: no transform for scan at %.3f s (%s); no update", msg->header.stamp.toSec(),
                      e.what());
    return;
  }
  tf2::Transform t_ob, t_bl;
  tf2::fromMsg(odom_base.transform, t_ob);
  tf2::fromMsg(base_laser.transform, t_bl);
  const Pose2D odom = fromTf(t_ob);
  if (resume_) {
    const Pose2D p = fromTf(toTf(resume_->pose) * toTf(resume_->odom).inverse() * t_ob);
    applyInitialPose(p, resume_->cov.data());
    resume_.reset();
  }

  ScanData scan;
  scan.ranges = msg->ranges.data();
  scan.count = static_cast<int>(msg->ranges.size());
  scan.angle_min = msg->angle_min;
  scan.angle_increment = msg->angle_increment;
  scan.range_min = laser_min_range_ > 0 ? laser_min_range_ : msg->range_min;
  scan.range_max = laser_max_range_ > 0 ? laser_max_range_ : msg->range_max;
  scan.laser_in_base = fromTf(t_bl);
  bool updated = false;
  try {
    updated = pf_->update(odom, scan, force_update_);
    force_update_ = false;
  } catch (const std::invalid_argument& e) {
    ROS_WARN_THROTTLE(5.0, "rl2 localizer: scan rejected: %s", e.what());
    return;
  }
  last_odom_ = odom;
  have_estimate_ = true;
  publish(msg->header.stamp, updated);
}

void Localizer::savePose(const PoseEstimate& e) {
  if (!(save_pose_rate_ > 0) || session_.empty()) return;
  const ros::WallTime now = ros::WallTime::now();
  if (!last_save_.isZero() && (now - last_save_).toSec() < 1.0 / save_pose_rate_) return;
  last_save_ = now;
  XmlRpc::XmlRpcValue v;
  v["x"] = e.mean.x;
  v["y"] = e.mean.y;
  v["a"] = e.mean.yaw;
  v["odom_x"] = last_odom_.x;
  v["odom_y"] = last_odom_.y;
  v["odom_a"] = last_odom_.yaw;
  v["cov_xx"] = e.cov[0];
  v["cov_yy"] = e.cov[4];
  v["cov_aa"] = e.cov[8];
  v["session"] = session_;
  pnh_.setParam("saved_pose", v);
}

void Localizer::publish(const ros::Time& stamp, bool updated) {
  const PoseEstimate& e = pf_->estimate();
  if (updated) {
    geometry_msgs::PoseWithCovarianceStamped pose;
    pose.header.stamp = stamp;
    pose.header.frame_id = global_frame_;
    pose.pose.pose.position.x = e.mean.x;
    pose.pose.pose.position.y = e.mean.y;
    tf2::Quaternion q;
    q.setRPY(0, 0, e.mean.yaw);
    pose.pose.pose.orientation.x = q.x();
    pose.pose.pose.orientation.y = q.y();
    pose.pose.pose.orientation.z = q.z();
    pose.pose.pose.orientation.w = q.w();
    const int idx[3] = {0, 1, 5};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) pose.pose.covariance[idx[r] * 6 + idx[c]] = e.cov[r * 3 + c];
    pose_pub_.publish(pose);
    savePose(e);

    geometry_msgs::PoseArray cloud;
    cloud.header = pose.header;
    const auto& p = pf_->particles();
    cloud.poses.resize(pf_->numParticles());
    for (int i = 0; i < pf_->numParticles(); ++i) {
      auto& c = cloud.poses[i];
      c.position.x = p[4 * i];
      c.position.y = p[4 * i + 1];
      tf2::Quaternion qi;
      qi.setRPY(0, 0, p[4 * i + 2]);
      c.orientation.x = qi.x();
      c.orientation.y = qi.y();
      c.orientation.z = qi.z();
      c.orientation.w = qi.w();
    }
    cloud_pub_.publish(cloud);
    std_msgs::Float32 score;
    score.data = static_cast<float>(pf_->matchScore());
    score_pub_.publish(score);
  }
  if (tf_broadcast_ && have_estimate_) {
    // map->odom = map->base * (odom->base)^-1, valid a little into the future (amcl).
    const tf2::Transform map_odom = toTf(e.mean) * toTf(last_odom_).inverse();
    geometry_msgs::TransformStamped t;
    t.header.stamp = stamp + ros::Duration(transform_tolerance_);
    t.header.frame_id = global_frame_;
    t.child_frame_id = odom_frame_;
    t.transform = tf2::toMsg(map_odom);
    tf_broadcaster_.sendTransform(t);
  }
}

}  // namespace ros_glue
}  // namespace rl2
