#include "rl2/control_log.h"

#include <stdexcept>

namespace rl2 {

ControlLog::ControlLog(const std::string& path) : path_(path), f_(std::fopen(path.c_str(), "w")) {
  if (f_ == nullptr) throw std::runtime_error("cannot write the control log '" + path + "'");
}

ControlLog::~ControlLog() {
  if (f_ != nullptr) std::fclose(f_);
}

void ControlLog::input(char kind, const ControlInput& in) {
  const ScanView& s = in.scan;
  std::fprintf(f_, "%c %a %a %a %a %a %a %a %a %a %a %a %a %a %a %a %a %zu", kind, in.t, in.pose.x, in.pose.y,
               in.pose.yaw, in.lidar.x, in.lidar.y, in.lidar.yaw, in.v, in.w, in.goal_x, in.goal_y, in.latency,
               s.angle_min, s.angle_increment, s.range_min, s.range_max, s.n);
  for (size_t i = 0; i < s.n; ++i) std::fprintf(f_, " %a", static_cast<double>(s.ranges[i]));
}

void ControlLog::observed(const ControlInput& in) {
  input('O', in);
  std::fputc('\n', f_);
  std::fflush(f_);
}

void ControlLog::commanded(const ControlInput& in, double v, double w) {
  input('C', in);
  std::fprintf(f_, " %a %a %d\n", v, w, in.localization_doubtful ? 1 : 0);
  std::fflush(f_);
}

void ControlLog::mapSet() {
  std::fputs("M\n", f_);
  std::fflush(f_);
}

}  // namespace rl2
