#include "rl2/ros/costmap_server.h"

#include <geometry_msgs/PoseStamped.h>
#include <tf2/utils.h>

#include <cmath>

#include "rl2/ros/conversions.h"

namespace rl2 {
namespace ros_glue {

CostmapServer::CostmapServer(ros::NodeHandle nh, ros::NodeHandle pnh) : tf_listener_(tf_buffer_) {
  cs_.inscribed_radius = pnh.param("inscribed_radius", cs_.inscribed_radius);
  cs_.inflation_radius = pnh.param("inflation_radius", cs_.inflation_radius);
  cs_.cost_scaling_factor = pnh.param("cost_scaling_factor", cs_.cost_scaling_factor);
  cs_.obstacle_range = pnh.param("obstacle_range", cs_.obstacle_range);
  cs_.raytrace_range = pnh.param("raytrace_range", cs_.raytrace_range);
  cs_.track_unknown_space = pnh.param("track_unknown_space", cs_.track_unknown_space);
  cs_.validate();
  ps_.use_astar = !pnh.param("use_dijkstra", !ps_.use_astar);
  ps_.neutral_cost = pnh.param("neutral_cost", ps_.neutral_cost);
  ps_.cost_factor = pnh.param("cost_factor", ps_.cost_factor);
  ps_.allow_unknown = pnh.param("allow_unknown", ps_.allow_unknown);
  ps_.default_tolerance = pnh.param("default_tolerance", ps_.default_tolerance);
  planner_ = std::make_unique<GlobalPlanner>(ps_);
  window_ = pnh.param("local_window", window_);
  global_frame_ = pnh.param<std::string>("global_frame", "map");
  const double rate = pnh.param("publish_frequency", 2.0);

  global_pub_ = pnh.advertise<nav_msgs::OccupancyGrid>("global_costmap", 1, true);
  local_pub_ = pnh.advertise<nav_msgs::OccupancyGrid>("local_costmap", 1);
  map_sub_ = nh.subscribe("map", 1, &CostmapServer::onMap, this);
  scan_sub_ = nh.subscribe("scan", 2, &CostmapServer::onScan, this);
  plan_srv_ = pnh.advertiseService("make_plan", &CostmapServer::onMakePlan, this);
  if (rate > 0) timer_ = nh.createTimer(ros::Duration(1.0 / rate), &CostmapServer::onTimer, this);
}

void CostmapServer::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    map_ = std::make_shared<const OccupancyGrid>(fromMessage(*msg));
    global_ = std::make_unique<Costmap>(*map_, cs_);
    local_ = std::make_unique<Costmap>(*map_, window_, cs_);
  } catch (const std::exception& e) {
    ROS_ERROR("rl2 costmap: cannot use the map: %s", e.what());
    return;
  }
  global_pub_.publish(toMessage(*global_, msg->header.stamp));
}

void CostmapServer::onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!global_) return;
  geometry_msgs::TransformStamped t;
  try {
    t = tf_buffer_.lookupTransform(global_frame_, msg->header.frame_id, msg->header.stamp, ros::Duration(0.1));
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "rl2 costmap: no transform for the scan (%s)", e.what());
    return;
  }
  const Pose2D sensor{t.transform.translation.x, t.transform.translation.y, tf2::getYaw(t.transform.rotation)};
  ScanGeometry g;
  g.beams = static_cast<int>(msg->ranges.size());
  g.angle_min = msg->angle_min;
  g.angle_increment = msg->angle_increment;
  local_->recentre(sensor.x, sensor.y);
  local_->updateWithScan(sensor, msg->ranges.data(), g);
  global_->updateWithScan(sensor, msg->ranges.data(), g);
}

bool CostmapServer::onMakePlan(nav_msgs::GetPlan::Request& req, nav_msgs::GetPlan::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.plan.header.frame_id = global_frame_;
  res.plan.header.stamp = ros::Time::now();
  if (!global_) {
    ROS_WARN("rl2 costmap: make_plan before any map");
    return false;
  }
  const auto& s = req.start.pose.position;
  const auto& g = req.goal.pose.position;
  const PlanResult r = planner_->plan(*global_, s.x, s.y, g.x, g.y, req.tolerance > 0 ? req.tolerance : -1.0);
  if (!r.ok) {
    ROS_WARN("rl2 costmap: no plan: %s", r.error.c_str());
    return true;  // empty plan, as move_base's make_plan
  }
  for (size_t i = 0; i + 1 < r.path.size(); i += 2) {
    geometry_msgs::PoseStamped p;
    p.header = res.plan.header;
    p.pose.position.x = r.path[i];
    p.pose.position.y = r.path[i + 1];
    p.pose.orientation.w = 1.0;
    res.plan.poses.push_back(p);
  }
  return true;
}

nav_msgs::OccupancyGrid CostmapServer::toMessage(const Costmap& cm, const ros::Time& stamp) const {
  nav_msgs::OccupancyGrid m;
  m.header.stamp = stamp;
  m.header.frame_id = global_frame_;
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
  if (!global_) return;
  const ros::Time now = ros::Time::now();
  if (local_pub_.getNumSubscribers() > 0) local_pub_.publish(toMessage(*local_, now));
  if (global_pub_.getNumSubscribers() > 0) global_pub_.publish(toMessage(*global_, now));
}

}  // namespace ros_glue
}  // namespace rl2
