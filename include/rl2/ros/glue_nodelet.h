/// @file glue_nodelet.h
/// @brief The one nodelet shape rl2 uses: construct a glue class from (nh, pnh) in
/// onInit; on failure log FATAL with the reason and leave the manager (and its other
/// nodelets) running.
#pragma once

#include <nodelet/nodelet.h>

#include <memory>
#include <string>

namespace rl2 {

template <typename Glue>
class GlueNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      impl_ = std::make_unique<Glue>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("%s: not started: %s", getName().c_str(), e.what());
    }
  }
  std::unique_ptr<Glue> impl_;
};

}  // namespace rl2
