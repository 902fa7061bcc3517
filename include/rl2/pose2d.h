/// @file pose2d.h
/// @brief Planar pose (REP 103: metres, radians, counter-clockwise yaw).
#pragma once

#include <cmath>

namespace rl2 {

/// A pose in the plane: position in metres, heading in radians.
struct Pose2D {
  double x = 0.0;    ///< [m]
  double y = 0.0;    ///< [m]
  double yaw = 0.0;  ///< [rad], counter-clockwise from +x

  bool isFinite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw); }
};

/// Wraps an angle to [-pi, pi).
inline double normalizeAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

}  // namespace rl2
