// Nodelet rl2/Localizer: a few lines around rl2::ros_glue::Localizer.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "rl2/ros/localizer.h"

namespace rl2 {

class LocalizerNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      impl_ = std::make_unique<ros_glue::Localizer>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("%s: not localizing: %s", getName().c_str(), e.what());
    }
  }
  std::unique_ptr<ros_glue::Localizer> impl_;
};

}  // namespace rl2

PLUGINLIB_EXPORT_CLASS(rl2::LocalizerNodelet, nodelet::Nodelet)
