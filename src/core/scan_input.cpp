#include "rl2/scan_input.h"

#include <cmath>
#include <cstdio>
#include <limits>

namespace rl2 {

std::string scanProblem(const float* ranges, size_t n, double angle_min, double angle_increment) {
  if (n == 0) return "no readings";
  if (!std::isfinite(angle_min) || !std::isfinite(angle_increment) || angle_increment == 0) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "angle_min %g, angle_increment %g", angle_min, angle_increment);
    return buf;
  }
  size_t nan = 0;
  for (size_t i = 0; i < n; ++i) nan += std::isnan(ranges[i]) ? 1 : 0;
  const double share = static_cast<double>(nan) / static_cast<double>(n);
  if (share > kMaxInvalidBeams) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.0f%% of %zu readings NaN", 100 * share, n);
    return buf;
  }
  return "";
}

std::vector<float> toTrainingLayout(const float* ranges, size_t n, double angle_min, double angle_increment, int beams) {
  const double step = 2 * M_PI / beams;
  if (n == static_cast<size_t>(beams) && std::abs(angle_min + M_PI) <= 1e-3 && std::abs(angle_increment - step) <= 1e-5) {
    return std::vector<float>(ranges, ranges + n);
  }
  std::vector<float> out(static_cast<size_t>(beams), std::numeric_limits<float>::infinity());
  // beams per full turn of the source scan: indices wrap around it
  const double turn = std::nearbyint(2 * M_PI / std::abs(angle_increment));
  for (int i = 0; i < beams; ++i) {
    const double angle = -M_PI + step * i;
    double idx = std::fmod(std::nearbyint((angle - angle_min) / angle_increment), turn);
    if (idx < 0) idx += turn;  // Python's modulo: the result takes the divisor's sign
    if (idx >= 0 && idx < static_cast<double>(n)) out[i] = ranges[static_cast<size_t>(idx)];
  }
  return out;
}

void normalizeScan(float* r, size_t n, double max_range) {
  const float m = static_cast<float>(max_range);
  for (size_t i = 0; i < n; ++i) {
    float s = r[i];
    if (std::isnan(s) || s > m) s = m;
    if (s < 0) s = 0.0f;
    r[i] = s / m;
  }
}

}  // namespace rl2
