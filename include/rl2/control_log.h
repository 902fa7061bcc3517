/// @file control_log.h
/// @brief A record of what a Controller was given and what it answered, one line per scan,
/// every number in hexadecimal floating point (exact): for replaying a ROS run through the
/// binding (the LocalPlanner nodelet's ~record_inputs; test/ros/test_controller_replay.py).
///
/// Line: kind ("O": observed only, "C": observed and commanded, "M": the map was set; an M
/// line holds nothing else), then t, pose (x, y, yaw),
/// lidar (x, y, yaw), v, w, goal_x, goal_y, latency, angle_min, angle_increment, range_min,
/// range_max, the beam count n, the n ranges, and for "C" the command (v, w) and whether the
/// pose was doubted (ControlInput::localization_doubtful, 0 / 1). Read it with
/// rl2.nav.control_log.read (Python).
#pragma once

#include <cstdio>
#include <string>

#include "rl2/command_filter.h"

namespace rl2 {

class ControlLog {
 public:
  /// Opens (truncates) `path`; throws std::runtime_error naming it when it cannot.
  explicit ControlLog(const std::string& path);
  ~ControlLog();
  ControlLog(const ControlLog&) = delete;
  ControlLog& operator=(const ControlLog&) = delete;

  void observed(const ControlInput& in);
  void commanded(const ControlInput& in, double v, double w);
  void mapSet();
  const std::string& path() const { return path_; }

 private:
  void input(char kind, const ControlInput& in);
  std::string path_;
  std::FILE* f_ = nullptr;
};

}  // namespace rl2
