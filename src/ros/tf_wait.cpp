#include "rl2/ros/tf_wait.h"

namespace rl2 {
namespace ros_glue {

double waitForTransform(const tf2_ros::Buffer& buffer, const std::string& target, const std::string& source,
                        const ros::Time& at, double timeout) {
  const ros::WallTime start = ros::WallTime::now(), give_up = start + ros::WallDuration(timeout);
  while (!buffer.canTransform(target, source, at) && ros::WallTime::now() < give_up) {
    ros::WallDuration(0.0005).sleep();
  }
  return (ros::WallTime::now() - start).toSec();
}

}  // namespace ros_glue
}  // namespace rl2
