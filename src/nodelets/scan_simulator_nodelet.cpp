// Nodelet rl2/ScanSimulator: a few lines around rl2::ros_glue::ScanSimulator.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "rl2/ros/scan_simulator.h"

namespace rl2 {

class ScanSimulatorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      impl_ = std::make_unique<ros_glue::ScanSimulator>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("%s: not simulating scans: %s", getName().c_str(), e.what());
    }
  }
  std::unique_ptr<ros_glue::ScanSimulator> impl_;
};

}  // namespace rl2

PLUGINLIB_EXPORT_CLASS(rl2::ScanSimulatorNodelet, nodelet::Nodelet)
