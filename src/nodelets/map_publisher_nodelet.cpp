// Nodelet rl2/MapPublisher: rl2::ros_glue::MapPublisher in the shared nodelet shape.
#include <pluginlib/class_list_macros.hpp>

#include "rl2/ros/glue_nodelet.h"
#include "rl2/ros/map_publisher.h"

namespace rl2 {
using MapPublisherNodelet = GlueNodelet<ros_glue::MapPublisher>;
}  // namespace rl2

PLUGINLIB_EXPORT_CLASS(rl2::MapPublisherNodelet, nodelet::Nodelet)
