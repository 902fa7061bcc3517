/// @file map_publisher.h
/// @brief map_server equivalent: serves a map_server-format map as a latched
/// nav_msgs/OccupancyGrid on `map`, its metadata on `map_metadata`, and the
/// nav_msgs/GetMap service `static_map`.
///
/// Parameters (private): ~yaml_filename (string, required unless passed to the
/// constructor), ~frame_id (string, default "map").
#pragma once

#include <nav_msgs/GetMap.h>
#include <ros/ros.h>

#include <string>

namespace rl2 {
namespace ros_glue {

class MapPublisher {
 public:
  /// Loads the map and starts publishing. `yaml_override` (if non-empty) takes the
  /// place of ~yaml_filename. Throws rl2::MapLoadError or std::invalid_argument with a
  /// message that names the file and the problem.
  MapPublisher(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& yaml_override = "");

 private:
  bool onGetMap(nav_msgs::GetMap::Request& req, nav_msgs::GetMap::Response& res);

  nav_msgs::GetMap::Response map_resp_;
  ros::Publisher map_pub_;
  ros::Publisher meta_pub_;
  ros::ServiceServer service_;
};

}  // namespace ros_glue
}  // namespace rl2
