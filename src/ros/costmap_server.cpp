#include "rl2/ros/costmap_server.h"

#include <geometry_msgs/PoseStamped.h>
#include <map_msgs/OccupancyGridUpdate.h>
#include <tf2/utils.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "rl2/CostmapCosts.h"
#include "rl2/scan_input.h"
#include "rl2/ros/conversions.h"
#include "rl2/ros/frame_id.h"
#include "rl2/ros/ros_params.h"
#include "rl2/ros/tf_wait.h"

namespace rl2 {
namespace ros_glue {
namespace {

/// The sections' keys must be names the nodelet knows (a typo would silently keep a default).
void rejectUnknown(const ros::NodeHandle& pnh, const std::string& section) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(section, v)) return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    throw std::invalid_argument("parameter " + pnh.resolveName(section) + " must be a dictionary");
  }
  const auto& names = costmapServerParamNames();
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string name = section + "/" + it->first;
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      throw std::invalid_argument("parameter " + pnh.resolveName(name) + " is not a costmap parameter");
    }
  }
}

}  // namespace

CostmapServer::CostmapServer(ros::NodeHandle nh, ros::NodeHandle pnh) : tf_listener_(tf_buffer_) {
  for (const char* old : {"inflation_radius", "inscribed_radius", "cost_scaling_factor", "use_dijkstra"}) {
    if (pnh.hasParam(old)) {
      throw std::invalid_argument("parameter " + pnh.resolveName(old) + " is read from " +
                                  pnh.resolveName(std::string(old) == "use_dijkstra" ? "global_planner/" : "costmap/") +
                                  old + " (config/navigation.yaml)");
    }
  }
  rejectUnknown(pnh, "costmap");
  rejectUnknown(pnh, "global_planner");
  s_ = costmapServerParams(RosParams(pnh));  // throws std::invalid_argument naming the parameter
  planner_ = std::make_unique<GlobalPlanner>(s_.planner);

  ros::AdvertiseOptions global_opts = ros::AdvertiseOptions::create<nav_msgs::OccupancyGrid>(
      "global_costmap", 1, [this](const ros::SingleSubscriberPublisher& pub) { onGlobalConnect(pub); }, ros::SubscriberStatusCallback(),
      ros::VoidConstPtr(), nullptr);
  // not latched: a latched copy would be the costmap of the map's arrival; the connect
  // callback sends each new subscriber the costmap as it is now instead
  global_opts.latch = false;
  global_pub_ = pnh.advertise(global_opts);
  global_updates_pub_ = pnh.advertise<map_msgs::OccupancyGridUpdate>("global_costmap_updates", 10);
  local_pub_ = pnh.advertise<nav_msgs::OccupancyGrid>("local_costmap", 1);
  local_costs_pub_ = pnh.advertise<rl2::CostmapCosts>("local_costmap_costs", 1);
  map_sub_ = nh.subscribe("map", 1, &CostmapServer::onMap, this);
  started_ = ros::WallTime::now();
  for (const ObservationSourceSettings& src : observationSources(pnh, s_.costmap)) sources_.emplace_back(src);
  if (sources_.empty()) {
    scan_sub_ = nh.subscribe("scan", 2, &CostmapServer::onScan, this, ros::TransportHints().tcpNoDelay());
  }
  for (size_t k = 0; k < sources_.size(); ++k) {
    const ObservationSourceSettings& src = sources_[k].settings();
    if (src.isCloud()) {
      source_subs_.push_back(nh.subscribe<sensor_msgs::PointCloud2>(
          src.topic, 2, [this, k](const sensor_msgs::PointCloud2::ConstPtr& m) { onSourceCloud(k, m); }));
    } else {
      source_subs_.push_back(nh.subscribe<sensor_msgs::LaserScan>(
          src.topic, 2, [this, k](const sensor_msgs::LaserScan::ConstPtr& m) { onSourceScan(k, m); },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
    }
    char voxel[48] = "";
    if (src.isCloud()) std::snprintf(voxel, sizeof voxel, ", voxel grid %.3f m", src.voxel_leaf_size);
    ROS_INFO("rl2 costmap: observation source %s: %s on %s, %s%s, heights %.2f .. %.2f m, obstacles to %.1f m, clearing "
             "to %.1f m, persistence %.1f s%s", src.name.c_str(), src.data_type.c_str(), source_subs_.back().getTopic().c_str(),
             src.marking ? "marking" : "", src.clearing ? (src.marking ? " + clearing" : "clearing") : "",
             src.min_obstacle_height, src.max_obstacle_height, src.obstacle_range, src.raytrace_range,
             src.observation_persistence, voxel);
  }
  plan_srv_ = pnh.advertiseService("plan", &CostmapServer::onPlan, this);
  make_plan_srv_ = pnh.advertiseService("make_plan", &CostmapServer::onMakePlan, this);
  if (s_.publish_frequency > 0) timer_ = nh.createTimer(ros::Duration(1.0 / s_.publish_frequency), &CostmapServer::onTimer, this);
  const CostmapSettings& c = s_.costmap;
  ROS_INFO("rl2 costmap: inscribed %.2f m (radius %.2f + padding %.2f), inflation %.2f m (scaling %.1f), obstacles to %.1f m, clearing to %.1f m; "
           "local window %.1f m; %s planner", c.paddedRadius(), c.inscribed_radius, c.footprint_padding, c.inflation_radius, c.cost_scaling_factor,
           c.obstacle_range, c.raytrace_range, s_.local_window, s_.planner.use_astar ? "A*" : "Dijkstra");
}

void CostmapServer::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    auto map = std::make_shared<const OccupancyGrid>(fromMessage(*msg));
    auto global = std::make_unique<Costmap>(*map, s_.costmap);
    auto local = std::make_unique<Costmap>(*map, s_.local_window, s_.local_costmap);
    map_ = std::move(map);  // the costmaps keep a pointer to it: replace all three together
    global_ = std::move(global);
    local_ = std::move(local);
  } catch (const std::exception& e) {
    ROS_ERROR("rl2 costmap: cannot use the map (keeping the one before, if any): %s", e.what());
    return;
  }
  global_->takeChanged();  // the whole costmap goes out now
  global_pub_.publish(toMessage(*global_, msg->header.stamp));
}

void CostmapServer::onGlobalConnect(const ros::SingleSubscriberPublisher& pub) {
  // a late subscriber gets the costmap as it is now, not the latched one from the map's arrival
  std::lock_guard<std::mutex> lock(mutex_);
  if (global_) pub.publish(toMessage(*global_, last_scan_stamp_.isZero() ? ros::Time::now() : last_scan_stamp_));
}

bool CostmapServer::localWanted() const {
  return local_pub_.getNumSubscribers() > 0 || local_costs_pub_.getNumSubscribers() > 0;
}

void CostmapServer::onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!global_) return;
  geometry_msgs::TransformStamped t;
  try {
    const std::string laser = tfFrameId(msg->header.frame_id, "rl2 costmap");
    waitForTransform(tf_buffer_, s_.global_frame, laser, msg->header.stamp, kScanTfWait);  // wall clock: tf_wait.h
    t = tf_buffer_.lookupTransform(s_.global_frame, laser, msg->header.stamp);
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "rl2 costmap: no transform for the scan (%s)", e.what());
    return;
  }
  const Pose2D sensor{t.transform.translation.x, t.transform.translation.y, tf2::getYaw(t.transform.rotation)};
  ScanGeometry g;
  g.beams = static_cast<int>(msg->ranges.size());
  g.angle_min = msg->angle_min;
  g.angle_increment = msg->angle_increment;
  // REP 117: a reading below range_min is invalid, not an obstacle at the laser
  std::vector<float> ranges(msg->ranges.begin(), msg->ranges.end());
  const size_t invalid = sanitizeScan(ranges.data(), ranges.size(), msg->range_min, msg->range_max);
  if (invalid > 0) {
    ROS_INFO_ONCE("rl2 costmap: readings below the scan's range_min are ignored and beyond its range_max read as "
                  "nothing in range (REP 117: %zu of %zu in the first such scan; an old driver's 0 for no echo is "
                  "one)", invalid, ranges.size());
  }
  global_->updateWithScan(sensor, ranges.data(), g);
  last_scan_stamp_ = msg->header.stamp;
  if (!localWanted()) return;  // nothing updated that nobody reads
  local_->recentre(sensor.x, sensor.y);
  local_->updateWithScan(sensor, ranges.data(), g);
  ++local_updates_;
  publishLocalCosts(msg->header.stamp);
}

void CostmapServer::publishLocalCosts(const ros::Time& stamp) {
  if (local_costs_pub_.getNumSubscribers() == 0) return;
  rl2::CostmapCosts m;
  m.header.stamp = stamp;
  m.header.frame_id = s_.global_frame;
  m.info.map_load_time = stamp;
  m.info.resolution = static_cast<float>(local_->resolution());
  m.info.width = local_->width();
  m.info.height = local_->height();
  m.info.origin.position.x = local_->originX();
  m.info.origin.position.y = local_->originY();
  m.info.origin.orientation.w = 1.0;
  m.costs = local_->costs();
  local_costs_pub_.publish(m);
}

bool CostmapServer::sensorTransform(const ObservationSourceSettings& s, const std::string& frame, const ros::Time& stamp,
                                    geometry_msgs::TransformStamped* t) {
  const std::string from = s.sensor_frame.empty() ? tfFrameId(frame, "rl2 costmap") : s.sensor_frame;
  try {
    waitForTransform(tf_buffer_, s_.global_frame, from, stamp, kScanTfWait);  // wall clock: tf_wait.h
    *t = tf_buffer_.lookupTransform(s_.global_frame, from, stamp);
    return true;
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "rl2 costmap: observation source %s: no transform %s -> %s (%s)", s.name.c_str(),
                      from.c_str(), s_.global_frame.c_str(), e.what());
    return false;
  }
}

void CostmapServer::onSourceScan(size_t k, const sensor_msgs::LaserScan::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!global_) return;
  ObservationBuffer& b = sources_[k];
  geometry_msgs::TransformStamped t;
  if (!sensorTransform(b.settings(), msg->header.frame_id, msg->header.stamp, &t)) return;
  std::vector<float> ranges(msg->ranges.begin(), msg->ranges.end());
  sanitizeScan(ranges.data(), ranges.size(), msg->range_min, msg->range_max);  // REP 117
  b.add(msg->header.stamp, scanObservation(*msg, ranges, t, b.settings()));
  window_x_ = t.transform.translation.x;  // the local window follows the lasers
  window_y_ = t.transform.translation.y;
  have_window_ = true;
  applyObservations(msg->header.stamp);
}

void CostmapServer::onSourceCloud(size_t k, const sensor_msgs::PointCloud2::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!global_) return;
  ObservationBuffer& b = sources_[k];
  geometry_msgs::TransformStamped t;
  if (!sensorTransform(b.settings(), msg->header.frame_id, msg->header.stamp, &t)) return;
  try {
    b.add(msg->header.stamp, cloudObservation(*msg, t, b.settings()));
  } catch (const std::invalid_argument& e) {
    ROS_WARN_THROTTLE(5.0, "rl2 costmap: observation source %s: cloud ignored: %s", b.settings().name.c_str(), e.what());
    return;
  }
  if (!have_window_) {
    window_x_ = t.transform.translation.x;
    window_y_ = t.transform.translation.y;
    have_window_ = true;
  }
  applyObservations(msg->header.stamp);
}

void CostmapServer::applyObservations(const ros::Time& stamp) {
  std::vector<CostmapObservation> obs;
  for (const ObservationBuffer& b : sources_) b.current(&obs);
  global_->updateWithObservations(obs);
  last_scan_stamp_ = stamp;
  if (!localWanted()) return;
  local_->recentre(window_x_, window_y_);
  local_->updateWithObservations(obs);
  ++local_updates_;
  publishLocalCosts(stamp);
}

PlanResult CostmapServer::plan(double sx, double sy, double gx, double gy, double tolerance) {
  if (!global_) {
    PlanResult r;
    r.error = "the costmap has no map yet";
    return r;
  }
  return planner_->plan(*global_, sx, sy, gx, gy, tolerance);
}

nav_msgs::Path CostmapServer::toPath(const PlanResult& r) const {
  nav_msgs::Path path;
  path.header.frame_id = s_.global_frame;
  path.header.stamp = ros::Time::now();
  for (size_t i = 0; i + 1 < r.path.size(); i += 2) {
    geometry_msgs::PoseStamped p;
    p.header = path.header;
    p.pose.position.x = r.path[i];
    p.pose.position.y = r.path[i + 1];
    p.pose.orientation.w = 1.0;
    path.poses.push_back(p);
  }
  return path;
}

bool CostmapServer::onPlan(rl2::MakePlan::Request& req, rl2::MakePlan::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  const PlanResult r = plan(req.start.x, req.start.y, req.goal.x, req.goal.y, req.tolerance);
  res.ok = r.ok;
  res.error = r.error;
  res.plan = toPath(r);
  return true;
}

bool CostmapServer::onMakePlan(nav_msgs::GetPlan::Request& req, nav_msgs::GetPlan::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto* p : {&req.start, &req.goal}) {
    if (!p->header.frame_id.empty() && p->header.frame_id != s_.global_frame) {
      ROS_WARN("rl2 costmap: make_plan takes poses in %s, not %s", s_.global_frame.c_str(), p->header.frame_id.c_str());
      res.plan.header.frame_id = s_.global_frame;
      return true;  // empty plan, as move_base's make_plan
    }
  }
  const auto& s = req.start.pose.position;
  const auto& g = req.goal.pose.position;
  const PlanResult r = plan(s.x, s.y, g.x, g.y, req.tolerance > 0 ? req.tolerance : -1.0);
  if (!r.ok) ROS_WARN("rl2 costmap: no plan: %s", r.error.c_str());
  res.plan = toPath(r);  // empty on failure, as move_base's make_plan
  return true;
}

nav_msgs::OccupancyGrid CostmapServer::toMessage(const Costmap& cm, const ros::Time& stamp) const {
  nav_msgs::OccupancyGrid m;
  m.header.stamp = stamp;
  m.header.frame_id = s_.global_frame;
  m.info.resolution = static_cast<float>(cm.resolution());
  m.info.width = cm.width();
  m.info.height = cm.height();
  m.info.origin.position.x = cm.originX();
  m.info.origin.position.y = cm.originY();
  m.info.origin.orientation.w = 1.0;
  const auto occ = cm.toOccupancy();
  m.data.assign(occ.begin(), occ.end());
  return m;
}

void CostmapServer::onTimer(const ros::TimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  const ros::WallTime wall = ros::WallTime::now();
  for (const ObservationBuffer& b : sources_) {  // costmap_2d's expected_update_rate
    const double every = b.settings().expected_update_rate, quiet = b.silence(wall);
    const double since = quiet < 0 ? (wall - started_).toSec() : quiet;
    if (every > 0.0 && since > every) {
      ROS_WARN_THROTTLE(5.0, "rl2 costmap: observation source %s: nothing on %s for %.1f s (expected_update_rate %.1f s)",
                        b.settings().name.c_str(), b.settings().topic.c_str(), since, every);
    }
  }
  if (!global_) return;
  const ros::Time stamp = last_scan_stamp_.isZero() ? ros::Time::now() : last_scan_stamp_;
  if (local_pub_.getNumSubscribers() > 0 && local_updates_ > 0) local_pub_.publish(toMessage(*local_, stamp));
  const CellBox box = global_->takeChanged();
  if (box.empty() || global_updates_pub_.getNumSubscribers() == 0) return;
  map_msgs::OccupancyGridUpdate u;
  u.header.stamp = stamp;
  u.header.frame_id = s_.global_frame;
  u.x = box.x0;
  u.y = box.y0;
  u.width = box.width();
  u.height = box.height();
  u.data.resize(static_cast<size_t>(u.width) * u.height);
  for (int y = 0; y < box.height(); ++y)
    for (int x = 0; x < box.width(); ++x) {
      u.data[static_cast<size_t>(y) * u.width + x] = occupancyOf(global_->cost(box.x0 + x, box.y0 + y));
    }
  global_updates_pub_.publish(u);
}

}  // namespace ros_glue
}  // namespace rl2
