#include "rl2/static_guard.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

double StaticGuard::cellClearance(double x, double y) const {
  return field_.discGap(x, y, s_.radius);
}

double StaticGuard::slack(const Pose2D& pose, double v_now, double v, double w) const {
  // The motion as the base makes it: over one period the speed moves from the measured one
  // toward the command within the acceleration limit, then it brakes at that limit to a
  // stop; the turn rate is the command's throughout (a base follows a turn rate within a
  // few hundredths of a second, its speed within a second: braking while turning winds the
  // path in, a stop command that keeps its turn does not stop the turn).
  const double vn = std::max(v_now, 0.0);
  const double v1 = std::max(0.0, std::clamp(v, vn - s_.acc_v * s_.period, vn + s_.acc_v * s_.period));
  const double total = s_.period + v1 / s_.acc_v;  // [s] until the robot stands
  const double top = std::max(vn, v1);
  const double inf = std::numeric_limits<double>::infinity();
  if (top * total <= 1e-6) return inf;  // turning on the spot: a round robot sweeps nothing
  const double now = clearance(pose.x, pose.y);
  const int n = static_cast<int>(std::ceil(top * total / s_.step));
  const double dt = total / n;
  auto speed = [&](double t) {
    return t < s_.period ? vn + (v1 - vn) * t / s_.period : std::max(0.0, v1 - s_.acc_v * (t - s_.period));
  };
  // Interpolation noise that does not count as closer: 1 mm, but never below contact, and none
  // once touching (a tolerance there let a robot creep on into a pillar, 1 mm per command).
  constexpr double kTolerance = 1e-3;  // [m]
  const double keep = std::min(s_.margin, now - std::clamp(now, 0.0, kTolerance));
  // The World's own contact rule, which is the cell's and exact (no tolerance): never into a
  // touching cell, and from one already touching never into a deeper one. The interpolated
  // clearance can read up to half a cell more than it (a straight face: a cell that touches
  // starts 0.02 m short of interpolated contact), so "no closer" by interpolation alone let a
  // slide, or a creep within the tolerance, cross into one.
  const double keep_cell = std::min(0.0, cellClearance(pose.x, pose.y));
  double x = pose.x, y = pose.y, yaw = pose.yaw, least = inf;
  for (int i = 0; i < n; ++i) {
    // midpoint rule for the speed, exact heading at the step's middle
    const double t = (i + 0.5) * dt, d = speed(t) * dt, mid = yaw + 0.5 * w * dt;
    x += d * std::cos(mid);
    y += d * std::sin(mid);
    yaw += w * dt;
    least = std::min({least, clearance(x, y) - keep, cellClearance(x, y) - keep_cell});
  }
  return least;
}

bool StaticGuard::safe(const Pose2D& pose, double v_now, double v, double w) const {
  return slack(pose, v_now, v, w) >= 0.0;
}

GuardedCommand StaticGuard::filter(const Pose2D& pose, double v_now, double v, double w) const {
  return filter(pose, nullptr, v_now, v, w);
}

GuardedCommand StaticGuard::filter(const Pose2D& pose, const Pose2D* other, double v_now, double v, double w) const {
  if (!pose.isFinite() || (other && !other->isFinite()) || !std::isfinite(v_now) || !std::isfinite(v) || !std::isfinite(w)) {
    throw std::invalid_argument("static guard: pose, velocity and command must be finite");
  }
  auto least = [&](double cv, double cw) {
    const double a = slack(pose, v_now, cv, cw);
    return other ? std::min(a, slack(*other, v_now, cv, cw)) : a;
  };
  if (v <= 0.0) return GuardedCommand{v, w, 1.0};
  for (const double f : {1.0, 0.75, 0.5, 0.25}) {
    if (least(f * v, w) >= 0.0) return GuardedCommand{f * v, w, f};
  }
  // A stop: braking takes a while, and the robot turns all the way at the turn rate it is
  // given. Keep the command's turn when that braking path is safe, else half of it, else
  // none; when none is safe, the one that keeps the most clearance.
  double best_w = w, best = -std::numeric_limits<double>::infinity();
  for (const double f : {1.0, 0.5, 0.0}) {
    const double l = least(0.0, f * w);
    if (l >= 0.0) return GuardedCommand{0.0, f * w, 0.0};
    if (l > best) best = l, best_w = f * w;
  }
  return GuardedCommand{0.0, best_w, 0.0};
}

}  // namespace rl2
