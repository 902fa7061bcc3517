/// @file ros_params.h
/// @brief rl2::ParamReader over a node's private parameters: the core's name -> settings maps
/// (rl2/controller_params.h, rl2/localizer_params.h) read ROS parameters through it.
#pragma once

#include <ros/ros.h>

#include <stdexcept>
#include <string>

#include "rl2/param_reader.h"

namespace rl2 {
namespace ros_glue {

class RosParams : public ParamReader {
 public:
  explicit RosParams(const ros::NodeHandle& pnh) : pnh_(pnh) {}
  void get(const std::string& name, double* value) const override { read(name, value, "a number"); }
  void get(const std::string& name, int* value) const override { read(name, value, "an integer"); }
  void get(const std::string& name, bool* value) const override { read(name, value, "true or false"); }
  void get(const std::string& name, std::string* value) const override { read(name, value, "a string"); }
  std::string qualified(const std::string& name) const override { return pnh_.resolveName(name); }

 private:
  template <typename T>
  void read(const std::string& name, T* value, const char* kind) const {
    if (!pnh_.hasParam(name)) return;
    T v{};
    if (!pnh_.getParam(name, v)) throw std::invalid_argument("parameter " + qualified(name) + " must be " + kind);
    *value = v;
  }
  ros::NodeHandle pnh_;
};

}  // namespace ros_glue
}  // namespace rl2
