#include "rl2/motion_model.h"

#include <algorithm>
#include <cmath>

namespace rl2 {

OdometryDelta OdometryDelta::between(const Pose2D& from, const Pose2D& to, const MotionNoise& n) {
  OdometryDelta d;
  const double dx = to.x - from.x, dy = to.y - from.y;
  d.trans = std::sqrt(dx * dx + dy * dy);
  d.rot1 = d.trans < 1e-6 ? 0.0 : normalizeAngle(std::atan2(dy, dx) - from.yaw);
  d.rot2 = normalizeAngle(to.yaw - from.yaw - d.rot1);
  const double r1 = std::min(std::fabs(d.rot1), std::fabs(normalizeAngle(d.rot1 - M_PI)));
  const double r2 = std::min(std::fabs(d.rot2), std::fabs(normalizeAngle(d.rot2 - M_PI)));
  auto sd = [](double var) { return std::sqrt(std::max(var, 0.0)); };
  d.sd_rot1 = sd(n.alpha1 * r1 * r1 + n.alpha2 * d.trans * d.trans);
  d.sd_trans = sd(n.alpha3 * d.trans * d.trans + n.alpha4 * (r1 * r1 + r2 * r2));
  d.sd_rot2 = sd(n.alpha1 * r2 * r2 + n.alpha2 * d.trans * d.trans);
  return d;
}

}  // namespace rl2
