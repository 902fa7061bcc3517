// Nodelet rl2/Costmap: a few lines around rl2::ros_glue::CostmapServer.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "rl2/ros/costmap_server.h"

namespace rl2 {

class CostmapNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      impl_ = std::make_unique<ros_glue::CostmapServer>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("%s: no costmap: %s", getName().c_str(), e.what());
    }
  }
  std::unique_ptr<ros_glue::CostmapServer> impl_;
};

}  // namespace rl2

PLUGINLIB_EXPORT_CLASS(rl2::CostmapNodelet, nodelet::Nodelet)
