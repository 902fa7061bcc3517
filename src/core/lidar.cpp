#include "rl2/lidar.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace rl2 {

void LidarSettings::validate() const {
  if (beams < 1 || beams > 100000) throw std::invalid_argument("lidar: beams must be in [1, 100000]");
  if (!(fov > 0.0) || fov > 2.0 * M_PI + 1e-9) throw std::invalid_argument("lidar: fov must be in (0, 2*pi]");
  if (!(range_min >= 0.0) || !(range_max > range_min) || !std::isfinite(range_max)) {
    throw std::invalid_argument("lidar: need 0 <= range_min < range_max < inf");
  }
  if (!(noise_sigma >= 0.0) || !std::isfinite(noise_sigma)) {
    throw std::invalid_argument("lidar: noise_sigma must be >= 0");
  }
}

ScanGeometry LidarSettings::geometry() const {
  ScanGeometry g;
  g.beams = beams;
  const bool full = fov >= 2.0 * M_PI - 1e-9;
  // A full circle has no duplicated end beam: inc = fov / beams, angle_min = -pi.
  g.angle_increment = full ? fov / beams : (beams > 1 ? fov / (beams - 1) : 0.0);
  g.angle_min = -fov / 2.0;
  g.max_range = range_max;
  return g;
}

void applyLidarNoise(const LidarSettings& s, Rng& rng, float* ranges, int n) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const float rmin = static_cast<float>(s.range_min), rmax = static_cast<float>(s.range_max);
  for (int i = 0; i < n; ++i) {
    float r = ranges[i];
    if (!std::isfinite(r)) {
      ranges[i] = kInf;
      continue;
    }
    if (s.noise_sigma > 0.0) r += static_cast<float>(s.noise_sigma * rng.normal());
    ranges[i] = r > rmax ? kInf : (r < rmin ? -kInf : r);
  }
}

}  // namespace rl2
