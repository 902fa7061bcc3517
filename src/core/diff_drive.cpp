#include "rl2/diff_drive.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rl2 {

void DiffDriveSettings::validate() const {
  auto fail = [](const char* what) { throw std::invalid_argument(std::string("robot: ") + what); };
  if (!(radius > 0.0 && radius < 5.0)) fail("radius must be in (0, 5) m");
  if (!(v_max > 0.0) || !std::isfinite(v_max)) fail("v_max must be positive");
  if (!(v_min <= 0.0) || !std::isfinite(v_min)) fail("v_min must be <= 0");
  if (!(w_max > 0.0) || !std::isfinite(w_max)) fail("w_max must be positive");
  if (!(acc_v > 0.0) || !(acc_w > 0.0)) fail("acceleration limits must be positive");
}

DriveCommand sanitizeCommand(const DiffDriveSettings& s, double v_cmd, double w_cmd) {
  DriveCommand c;
  if (!std::isfinite(v_cmd) || !std::isfinite(w_cmd)) {
    c.rejected = true;
    return c;
  }
  c.v = std::clamp(v_cmd, s.v_min, s.v_max);
  c.w = std::clamp(w_cmd, -s.w_max, s.w_max);
  c.clamped = c.v != v_cmd || c.w != w_cmd;
  return c;
}

void accelerate(const DiffDriveSettings& s, double v_cmd, double w_cmd, double dt, RobotState* st) {
  const double dv = s.acc_v * dt, dw = s.acc_w * dt;
  st->v = std::clamp(v_cmd, st->v - dv, st->v + dv);
  st->w = std::clamp(w_cmd, st->w - dw, st->w + dw);
}

Pose2D integrateArc(const Pose2D& p, double v, double w, double dt) {
  Pose2D q = p;
  const double dth = w * dt;
  if (std::fabs(dth) < 1e-9) {
    q.x += v * dt * std::cos(p.yaw + 0.5 * dth);
    q.y += v * dt * std::sin(p.yaw + 0.5 * dth);
  } else {
    const double r = v / w;
    q.x += r * (std::sin(p.yaw + dth) - std::sin(p.yaw));
    q.y -= r * (std::cos(p.yaw + dth) - std::cos(p.yaw));
  }
  q.yaw = normalizeAngle(p.yaw + dth);
  return q;
}

}  // namespace rl2
