// Nodelet rl2/Costmap: rl2::ros_glue::CostmapServer in the shared nodelet shape.
#include <pluginlib/class_list_macros.hpp>

#include "rl2/ros/glue_nodelet.h"
#include "rl2/ros/costmap_server.h"

namespace rl2 {
using CostmapNodelet = GlueNodelet<ros_glue::CostmapServer>;
}  // namespace rl2

PLUGINLIB_EXPORT_CLASS(rl2::CostmapNodelet, nodelet::Nodelet)
