/// @file conversions.h
/// @brief Core types <-> ROS messages. Header-only glue; the core itself never sees ROS.
#pragma once

#include <nav_msgs/MapMetaData.h>
#include <nav_msgs/OccupancyGrid.h>

#include <string>

#include "rl2/occupancy_grid.h"

namespace rl2 {
namespace ros_glue {

nav_msgs::MapMetaData toMapMetaData(const OccupancyGrid& grid);

/// Builds the message; stamp and frame are the caller's.
nav_msgs::OccupancyGrid toMessage(const OccupancyGrid& grid, const std::string& frame_id);

/// Throws std::invalid_argument for an inconsistent message (size mismatch, bad resolution).
OccupancyGrid fromMessage(const nav_msgs::OccupancyGrid& msg);

}  // namespace ros_glue
}  // namespace rl2
