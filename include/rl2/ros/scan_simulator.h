/// @file scan_simulator.h
/// @brief Ray-traces sensor_msgs/LaserScan from rl2/WorldState (ground truth of the
/// simulator) with the core RayCaster: the map, the pedestrians and the other robots.
///
/// Parameters (private, defaults from rl2::LidarSettings): ~map_file (map_server YAML,
/// required), ~robot_index (0), ~frame_id ("base_scan"), ~beams, ~range_min, ~range_max,
/// ~noise_sigma, ~seed (0), ~scan_time [s] (0.1). Subscribes `world_state`, publishes
/// `scan` stamped with the state's time.
#pragma once

#include <ros/ros.h>
#include <rl2/WorldState.h>
#include <sensor_msgs/LaserScan.h>

#include <memory>
#include <string>
#include <vector>

#include "rl2/lidar.h"
#include "rl2/occupancy_grid.h"
#include "rl2/ray_caster.h"
#include "rl2/rng.h"

namespace rl2 {
namespace ros_glue {

class ScanSimulator {
 public:
  /// Throws rl2::MapLoadError / std::invalid_argument with a clear message.
  ScanSimulator(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void onWorldState(const rl2::WorldState::ConstPtr& msg);

  LidarSettings lidar_;
  ScanGeometry geom_;
  std::unique_ptr<OccupancyGrid> grid_;
  std::unique_ptr<RayCaster> caster_;
  Rng rng_;
  int robot_index_ = 0;
  std::string frame_id_;
  double scan_time_ = 0.1;
  std::vector<Circle> circles_;
  sensor_msgs::LaserScan scan_;
  ros::Subscriber sub_;
  ros::Publisher pub_;
};

}  // namespace ros_glue
}  // namespace rl2
