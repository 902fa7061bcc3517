// Nodelet rl2/ScanSimulator: rl2::ros_glue::ScanSimulator in the shared nodelet shape.
#include <pluginlib/class_list_macros.hpp>

#include "rl2/ros/glue_nodelet.h"
#include "rl2/ros/scan_simulator.h"

namespace rl2 {
using ScanSimulatorNodelet = GlueNodelet<ros_glue::ScanSimulator>;
}  // namespace rl2

PLUGINLIB_EXPORT_CLASS(rl2::ScanSimulatorNodelet, nodelet::Nodelet)
