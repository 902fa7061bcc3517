#include "rl2/odometry.h"

#include "rl2/motion_model.h"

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
  const MotionNoise noise{s_.alpha1, s_.alpha2, s_.alpha3, s_.alpha4};
  sampleMotion(OdometryDelta::between(from, to, noise), rng, &pose_.x, &pose_.y, &pose_.yaw);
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
