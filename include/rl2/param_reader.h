/// @file param_reader.h
/// @brief A source of named parameters (ROS's parameter server in a node, a dict in Python),
/// so that one core function per component maps the user's names to its settings struct and
/// every default stays in that struct (rl2/controller_params.h, rl2/localizer_params.h).
#pragma once

#include <string>

namespace rl2 {

/// Each get leaves `value` as it is when the name is not set, and throws
/// std::invalid_argument naming the parameter for a value of the wrong type.
class ParamReader {
 public:
  virtual ~ParamReader() = default;
  virtual void get(const std::string& name, double* value) const = 0;
  virtual void get(const std::string& name, int* value) const = 0;
  virtual void get(const std::string& name, bool* value) const = 0;
  virtual void get(const std::string& name, std::string* value) const = 0;
  /// The name as the user sees it in messages (e.g. the node's private namespace + name).
  virtual std::string qualified(const std::string& name) const { return name; }
};

}  // namespace rl2
