/// @file lidar.h
/// @brief Planar lidar model: scan geometry, range noise and REP 117 readings.
#pragma once

#include <string>

#include "rl2/ray_caster.h"
#include "rl2/rng.h"

namespace rl2 {

/// Defaults: the paper's sensor (360 beams, 1 deg, 6 m, sigma 0.05 m).
struct LidarSettings {
  int beams = 360;                ///< beams over the field of view
  double fov = 2.0 * M_PI;        ///< [rad] field of view, centred on the heading
  double range_min = 0.1;         ///< [m] closer detections read -inf (REP 117)
  double range_max = 6.0;         ///< [m] farther or missing detections read +inf (REP 117)
  double noise_sigma = 0.05;      ///< [m] standard deviation of Gaussian range noise

  /// Throws std::invalid_argument with the offending field.
  void validate() const;
  ScanGeometry geometry() const;
};

/// Turns true ranges (+inf = no hit) into readings: adds noise, then applies the
/// REP 117 limits (+inf beyond range_max, -inf below range_min).
void applyLidarNoise(const LidarSettings& s, Rng& rng, float* ranges, int n);

}  // namespace rl2
