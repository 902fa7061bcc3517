/// @file costmap_server.h
/// @brief ROS glue of the costmap and the global planner: keeps a global costmap (from
/// `map`) and a rolling local one, both updated from `scan` (sensor pose from tf), and
/// publishes them as nav_msgs/OccupancyGrid (costmap_2d's value mapping) on
/// ~global_costmap / ~local_costmap; serves nav_msgs/GetPlan on ~make_plan (as move_base).
/// Parameters (private): costmap_2d names (~inscribed_radius, ~inflation_radius,
/// ~cost_scaling_factor, ~obstacle_range, ~raytrace_range, ~track_unknown_space),
/// global_planner names (~use_dijkstra, ~neutral_cost, ~cost_factor, ~allow_unknown,
/// ~default_tolerance), ~local_window [m] (6), ~publish_frequency [Hz] (2),
/// ~global_frame (map).
#pragma once

#include <nav_msgs/GetPlan.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <mutex>
#include <string>

#include "rl2/costmap.h"
#include "rl2/global_planner.h"

namespace rl2 {
namespace ros_glue {

class CostmapServer {
 public:
  CostmapServer(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  bool onMakePlan(nav_msgs::GetPlan::Request& req, nav_msgs::GetPlan::Response& res);
  void onTimer(const ros::TimerEvent&);
  nav_msgs::OccupancyGrid toMessage(const Costmap& cm, const ros::Time& stamp) const;

  CostmapSettings cs_;
  PlannerSettings ps_;
  double window_ = 6.0;
  std::string global_frame_;
  std::mutex mutex_;
  std::shared_ptr<const OccupancyGrid> map_;
  std::unique_ptr<Costmap> global_, local_;
  std::unique_ptr<GlobalPlanner> planner_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Subscriber map_sub_, scan_sub_;
  ros::Publisher global_pub_, local_pub_;
  ros::ServiceServer plan_srv_;
  ros::Timer timer_;
};

}  // namespace ros_glue
}  // namespace rl2
