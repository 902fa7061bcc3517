// Standalone RL local planner: `rosrun rl2 local_planner _model:=$(rospack find rl2)/models/ppo/model.safetensors`
// (the nodelet rl2/LocalPlanner in a process of its own). Exits 1 with a clear message on a
// missing or unusable model file or a bad parameter.
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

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
    // A model error comes within milliseconds of start-up, before anyone has connected to
    // this node's /rosout: a message published then is lost. Wait (up to 3 s) for the
    // first subscriber (the rosout node), and a little for the others it brings.
    ros::Publisher rosout = nh.advertise<rosgraph_msgs::Log>("/rosout", 10);
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(3.0);
    while (rosout.getNumSubscribers() == 0 && ros::WallTime::now() < give_up) ros::WallDuration(0.02).sleep();
    ros::WallDuration(0.5).sleep();
    ROS_FATAL("local_planner: %s", e.what());
    ros::WallDuration(1.0).sleep();  // let the message reach /rosout before the process goes
    ros::shutdown();
    return 1;
  }
  return 0;
}
