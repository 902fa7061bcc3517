#include "rl2/ros/tf_wait.h"

namespace rl2 {
namespace ros_glue {

double waitForTransform(const tf2_ros::Buffer& buffer, const std::string& target, const std::string& source,
                        const ros::Time& at, double timeout) {
  // The timeout runs on ROS time, so that under a simulator slower than real time it still
  // spans the tick that brings the transform; the polling runs on the wall clock (tf2's own
  // 10 ms sleeps on ROS time last a whole 0.1 s tick of the simulator's clock), and a clock
  // that stands still (a paused simulator) ends the wait after kStoppedClockWait of wall time.
  const ros::WallTime start = ros::WallTime::now(), wall_cap = start + ros::WallDuration(kStoppedClockWait);
  const ros::Time give_up = ros::Time::now() + ros::Duration(timeout);
  while (!buffer.canTransform(target, source, at) && ros::Time::now() < give_up && ros::WallTime::now() < wall_cap) {
    ros::WallDuration(0.0005).sleep();
  }
  return (ros::WallTime::now() - start).toSec();
}

}  // namespace ros_glue
}  // namespace rl2
