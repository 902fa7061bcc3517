#include "rl2/odometry.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rl2 {

void OdometrySettings::validate() const {
  for (const auto& [name, v] : {std::pair<const char*, double>{"alpha1", alpha1}, {"alpha2", alpha2},
                                {"alpha3", alpha3}, {"alpha4", alpha4}, {"slip_rate", slip_rate},
                                {"slip_duration", slip_duration}}) {
    if (!(v >= 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string("odometry: ") + name + " must be >= 0");
  }
  if (!(slip_fraction >= 0.0 && slip_fraction <= 1.0)) throw std::invalid_argument("odometry: slip_fraction must be in [0, 1]");
}

void Odometry::addMotion(const Pose2D& from, const Pose2D& to, Rng& rng) {
  const double dx = to.x - from.x, dy = to.y - from.y;
  const double trans = std::hypot(dx, dy);
  // Rotation before and after the straight segment; a pure rotation has rot1 = 0.
  const double rot1 = trans < 1e-6 ? 0.0 : normalizeAngle(std::atan2(dy, dx) - from.yaw);
  const double rot2 = normalizeAngle(to.yaw - from.yaw - rot1);
  // Treat driving backwards as forward with a reversed heading, as AMCL does.
  const double r1 = std::min(std::fabs(rot1), std::fabs(normalizeAngle(rot1 - M_PI)));
  const double r2 = std::min(std::fabs(rot2), std::fabs(normalizeAngle(rot2 - M_PI)));
  auto sd = [](double var) { return std::sqrt(std::max(var, 0.0)); };
  const double n_rot1 = rot1 - sd(s_.alpha1 * r1 * r1 + s_.alpha2 * trans * trans) * rng.normal();
  const double n_trans = trans - sd(s_.alpha3 * trans * trans + s_.alpha4 * (r1 * r1 + r2 * r2)) * rng.normal();
  const double n_rot2 = rot2 - sd(s_.alpha1 * r2 * r2 + s_.alpha2 * trans * trans) * rng.normal();
  // The odometry frame moves by the noisy increments, expressed in its own heading.
  pose_.x += n_trans * std::cos(pose_.yaw + n_rot1);
  pose_.y += n_trans * std::sin(pose_.yaw + n_rot1);
  pose_.yaw = normalizeAngle(pose_.yaw + n_rot1 + n_rot2);
}

double Odometry::slipFactor(double dt, Rng& rng) {
  if (slip_left_ > 0.0) {
    slip_left_ -= dt;
  } else if (s_.slip_rate > 0.0 && rng.uniform() < 1.0 - std::exp(-s_.slip_rate * dt)) {
    slip_left_ = s_.slip_duration;
  }
  return slip_left_ > 0.0 ? 1.0 - s_.slip_fraction : 1.0;
}

}  // namespace rl2
