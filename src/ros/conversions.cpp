#include "rl2/ros/conversions.h"

#include <tf2/LinearMath/Quaternion.h>

#include <stdexcept>

namespace rl2 {
namespace ros_glue {

nav_msgs::MapMetaData toMapMetaData(const OccupancyGrid& grid) {
  nav_msgs::MapMetaData info;
  info.resolution = static_cast<float>(grid.resolution());
  info.width = static_cast<uint32_t>(grid.width());
  info.height = static_cast<uint32_t>(grid.height());
  info.origin.position.x = grid.origin().x;
  info.origin.position.y = grid.origin().y;
  info.origin.position.z = 0.0;
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, grid.origin().yaw);
  info.origin.orientation.x = q.x();
  info.origin.orientation.y = q.y();
  info.origin.orientation.z = q.z();
  info.origin.orientation.w = q.w();
  return info;
}

nav_msgs::OccupancyGrid toMessage(const OccupancyGrid& grid, const std::string& frame_id) {
  nav_msgs::OccupancyGrid msg;
  msg.header.frame_id = frame_id;
  msg.info = toMapMetaData(grid);
  msg.data.assign(grid.data().begin(), grid.data().end());
  return msg;
}

OccupancyGrid fromMessage(const nav_msgs::OccupancyGrid& msg) {
  const auto& q = msg.info.origin.orientation;
  const double yaw = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
  const Pose2D origin{msg.info.origin.position.x, msg.info.origin.position.y, yaw};
  std::vector<int8_t> data(msg.data.begin(), msg.data.end());
  return OccupancyGrid(static_cast<int>(msg.info.width), static_cast<int>(msg.info.height),
                       msg.info.resolution, origin, std::move(data));
}

}  // namespace ros_glue
}  // namespace rl2
