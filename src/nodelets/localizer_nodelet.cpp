// Nodelet rl2/Localizer: rl2::ros_glue::Localizer in the shared nodelet shape.
#include <pluginlib/class_list_macros.hpp>

#include "rl2/ros/glue_nodelet.h"
#include "rl2/ros/localizer.h"

namespace rl2 {
using LocalizerNodelet = GlueNodelet<ros_glue::Localizer>;
}  // namespace rl2

PLUGINLIB_EXPORT_CLASS(rl2::LocalizerNodelet, nodelet::Nodelet)
