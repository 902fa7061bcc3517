#include "rl2/scan_guard.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rl2 {

void ScanGuardSettings::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string("scan guard: ") + name + " must be positive");
  };
  positive(radius, "radius");
  positive(acc_v, "acc_v");
  positive(period, "period");
  positive(step, "step");
  if (!(margin >= 0.0) || !std::isfinite(margin)) throw std::invalid_argument("scan guard: margin must be >= 0");
  if (scales.empty()) throw std::invalid_argument("scan guard: scales must not be empty");
  for (double f : scales) {
    if (!(f > 0.0 && f <= 1.0)) throw std::invalid_argument("scan guard: scales must be in (0, 1]");
  }
}

ScanGuard::ScanGuard(const ScanGuardSettings& settings) : s_(settings) { s_.validate(); }

bool ScanGuard::safe(double v, double w, double v_now, const std::vector<double>& points) const {
  const double v1 = std::max(0.0, std::min(std::max(v, v_now - s_.acc_v * s_.period), v_now + s_.acc_v * s_.period));
  const double dist = 0.5 * (std::max(v_now, 0.0) + v1) * s_.period + v1 * v1 / (2.0 * s_.acc_v);
  const size_t n = points.size() / 2;
  if (dist <= 1e-6 || n == 0) return true;
  const int m = static_cast<int>(std::ceil(dist / s_.step));
  const double k = v > 1e-6 ? w / v : 0.0;  // curvature [1/m] of the commanded arc
  std::vector<double> ax(m), ay(m);
  for (int i = 0; i < m; ++i) {
    const double d = i == m - 1 ? dist : (i + 1) * s_.step;
    if (std::fabs(k) < 1e-6) {
      ax[i] = d;
      ay[i] = 0.0;
    } else {
      ax[i] = std::sin(k * d) / k;
      ay[i] = (1.0 - std::cos(k * d)) / k;
    }
  }
  const double lim = s_.radius + s_.margin;
  const double reach = std::hypot(ax[m - 1], ay[m - 1]) + lim;  // only points the arc can reach
  for (size_t j = 0; j < n; ++j) {
    const double px = points[2 * j], py = points[2 * j + 1];
    const double d0 = std::hypot(px, py);
    if (!(d0 < reach)) continue;
    for (int i = 0; i < m; ++i) {
      const double d = std::hypot(ax[i] - px, ay[i] - py);
      if (d < lim && d < d0 - 1e-3) return false;
    }
  }
  return true;
}

ScanGuardResult ScanGuard::filter(double v, double w, double v_now, const float* ranges, const double* angles,
                                  size_t n) const {
  if (!std::isfinite(v) || !std::isfinite(w) || !std::isfinite(v_now)) {
    throw std::invalid_argument("scan guard: non-finite command or velocity");
  }
  if (v <= 0.0) return ScanGuardResult{v, w, 1.0};
  std::vector<double> pts;
  pts.reserve(2 * n);
  for (size_t i = 0; i < n; ++i) {
    const double r = ranges[i];
    if (!std::isfinite(r) || !(r > 0.0)) continue;
    pts.push_back(r * std::cos(angles[i]));
    pts.push_back(r * std::sin(angles[i]));
  }
  for (double f : s_.scales) {
    if (safe(f * v, w, v_now, pts)) return ScanGuardResult{f * v, w, f};
  }
  return ScanGuardResult{0.0, w, 0.0};
}

}  // namespace rl2
