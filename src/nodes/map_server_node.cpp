// Standalone map server: `rosrun rl2 map_server maps/corridor.yaml` (as map_server), or
// with the ~yaml_filename parameter. Exits 1 with a clear message on a bad map.
#include <ros/ros.h>

#include <iostream>

#include <string>

#include "rl2/ros/map_publisher.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "map_server");
  std::vector<std::string> args;
  ros::removeROSArgs(argc, argv, args);
  const std::string yaml = args.size() > 1 ? args[1] : "";
  ros::NodeHandle nh, pnh("~");  // held here: the node shuts down with its last NodeHandle, and a fatal error must still reach /rosout
  try {
    rl2::ros_glue::MapPublisher server(nh, pnh, yaml);
    ros::spin();
  } catch (const std::exception& e) {
    // Also to stderr directly: rosconsole may not flush before the process exits.
    std::cerr << "[FATAL] map_server: " << e.what() << std::endl;
    ROS_FATAL("map_server: %s", e.what());
    ros::shutdown();
    return 1;
  }
  return 0;
}
