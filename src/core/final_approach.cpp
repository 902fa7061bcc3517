#include "rl2/final_approach.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rl2 {

void FinalApproachSettings::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0)) {
      throw std::invalid_argument(std::string("final approach: ") + name + " must be positive, got " + std::to_string(v));
    }
  };
  positive(radius, "radius");
  positive(turn_bearing, "turn_bearing");
  positive(turn_rate, "turn_rate");
  positive(w_max, "w_max");
  if (!(arc_margin > 0 && arc_margin <= 1)) {
    throw std::invalid_argument("final approach: arc_margin must be in (0, 1], got " + std::to_string(arc_margin));
  }
  if (turn_rate > w_max) {
    throw std::invalid_argument("final approach: turn_rate " + std::to_string(turn_rate) + " exceeds w_max " +
                                std::to_string(w_max));
  }
}

FinalApproach::FinalApproach(const FinalApproachSettings& settings) : s_(settings) { s_.validate(); }

std::pair<double, double> FinalApproach::filter(double v, double w, double gx, double gy) const {
  const double d2 = gx * gx + gy * gy;
  if (!(d2 < s_.radius * s_.radius)) return {v, w};
  const double bearing = std::atan2(gy, gx);
  if (std::abs(bearing) > s_.turn_bearing) return {0.0, std::copysign(s_.turn_rate, bearing)};
  if (d2 < 1e-12) return {v, w};
  const double curvature = 2.0 * gy / d2;  // [1/m] of the arc through the goal
  v = std::max(0.0, v);
  if (std::abs(curvature) > 1e-9) v = std::min(v, s_.arc_margin * s_.w_max / std::abs(curvature));
  return {v, v * curvature};
}

}  // namespace rl2
