// Nodelet rl2/MapPublisher: a few lines around rl2::ros_glue::MapPublisher.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "rl2/ros/map_publisher.h"

namespace rl2 {

class MapPublisherNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      impl_ = std::make_unique<ros_glue::MapPublisher>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      // Keep the manager (and its other nodelets) alive; say clearly why nothing is served.
      NODELET_FATAL("%s: not serving a map: %s", getName().c_str(), e.what());
    }
  }
  std::unique_ptr<ros_glue::MapPublisher> impl_;
};

}  // namespace rl2

PLUGINLIB_EXPORT_CLASS(rl2::MapPublisherNodelet, nodelet::Nodelet)
