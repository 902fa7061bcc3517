// Standalone RL local planner: `rosrun rl2 local_planner _model:=models/ppo/model.safetensors`
// (the nodelet rl2/LocalPlanner in a process of its own). Exits 1 with a clear message on a
// missing or unusable model file or a bad parameter.
#include <ros/ros.h>

#include <iostream>

#include "rl2/ros/local_planner.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "local_planner");
  ros::NodeHandle nh, pnh("~");  // held here: the node shuts down with its last NodeHandle, and a fatal error must still reach /rosout
  try {
    rl2::ros_glue::LocalPlanner planner(nh, pnh);
    ros::waitForShutdown();  // the planner spins its own callback queue
  } catch (const std::exception& e) {
    std::cerr << "[FATAL] local_planner: " << e.what() << std::endl;  // rosconsole may not flush before exit
    ROS_FATAL("local_planner: %s", e.what());
    ros::Duration(1.0).sleep();  // let the message reach /rosout before the process goes
    ros::shutdown();
    return 1;
  }
  return 0;
}
