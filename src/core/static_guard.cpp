#include "rl2/static_guard.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rl2 {

void StaticGuardSettings::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string("static guard: ") + name + " must be positive");
  };
  positive(radius, "radius");
  positive(acc_v, "acc_v");
  positive(period, "period");
  positive(step, "step");
  if (!(margin >= 0.0) || !std::isfinite(margin)) throw std::invalid_argument("static guard: margin must be >= 0");
}

StaticGuard::StaticGuard(const OccupancyGrid& map, const StaticGuardSettings& settings)
    : map_(std::make_shared<const OccupancyGrid>(map)), field_(*map_), s_(settings) {
  s_.validate();
}

// As the World's collision rule (rl2/world.h) measures it, the distance between cell
// centres less half a cell, but interpolated: a step of a centimetre within one cell must
// still count as "closer".
double StaticGuard::clearance(double x, double y) const {
  double gx, gy;
  return field_.interpolate(x, y, &gx, &gy) - 0.5 * field_.resolution() - s_.radius;
}

bool StaticGuard::safe(const Pose2D& pose, double v_now, double v, double w) const {
  const double vn = std::max(v_now, 0.0);
  const double v1 = std::max(0.0, std::clamp(v, vn - s_.acc_v * s_.period, vn + s_.acc_v * s_.period));
  const double dist = 0.5 * (vn + v1) * s_.period + v1 * v1 / (2.0 * s_.acc_v);  // [m] along the arc
  if (dist <= 1e-6) return true;
  const double now = clearance(pose.x, pose.y);
  const double k = v > 1e-6 ? w / v : 0.0;  // curvature [1/m] of the commanded arc
  const int n = static_cast<int>(std::ceil(dist / s_.step));
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  for (int i = 1; i <= n; ++i) {
    const double d = i == n ? dist : i * s_.step;
    double ax = d, ay = 0.0;  // robot frame
    if (std::fabs(k) >= 1e-6) {
      ax = std::sin(k * d) / k;
      ay = (1.0 - std::cos(k * d)) / k;
    }
    const double cl = clearance(pose.x + c * ax - s * ay, pose.y + s * ax + c * ay);
    if (cl < s_.margin && cl < now - 1e-3) return false;
  }
  return true;
}

GuardedCommand StaticGuard::filter(const Pose2D& pose, double v_now, double v, double w) const {
  if (!pose.isFinite() || !std::isfinite(v_now) || !std::isfinite(v) || !std::isfinite(w)) {
    throw std::invalid_argument("static guard: pose, velocity and command must be finite");
  }
  if (v <= 0.0) return GuardedCommand{v, w, 1.0};
  for (const double f : {1.0, 0.75, 0.5, 0.25}) {
    if (safe(pose, v_now, f * v, w)) return GuardedCommand{f * v, w, f};
  }
  return GuardedCommand{0.0, w, 0.0};
}

}  // namespace rl2
