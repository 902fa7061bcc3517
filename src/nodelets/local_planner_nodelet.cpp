// Nodelet rl2/LocalPlanner: rl2::ros_glue::LocalPlanner in the shared nodelet shape.
#include <pluginlib/class_list_macros.hpp>

#include "rl2/ros/glue_nodelet.h"
#include "rl2/ros/local_planner.h"

namespace rl2 {
using LocalPlannerNodelet = GlueNodelet<ros_glue::LocalPlanner>;
}  // namespace rl2

PLUGINLIB_EXPORT_CLASS(rl2::LocalPlannerNodelet, nodelet::Nodelet)
