#include "rl2/distance_field.h"

#include <cmath>
#include <limits>

namespace rl2 {

namespace {

constexpr double kInf = 1e20;

/// 1-D squared distance transform of f (Felzenszwalb & Huttenlocher 2012): d[q] =
/// min_p (q - p)^2 + f[p]. "Infinite" inputs are kInf (finite, so no inf - inf).
void edt1d(const double* f, double* d, int n, int* v, double* z) {
  constexpr double kSentinel = 1e30;  // beyond any parabola intersection
  int k = 0;
  v[0] = 0;
  z[0] = -kSentinel;
  z[1] = kSentinel;
  for (int q = 1; q < n; ++q) {
    double s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * (q - v[k]));
    while (s <= z[k]) {
      --k;
      s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * (q - v[k]));
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kSentinel;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

DistanceField::DistanceField(const OccupancyGrid& grid, const ObstaclePolicy& policy)
    : grid_(&grid),
      width_(grid.width()),
      height_(grid.height()),
      resolution_(grid.resolution()),
      cos_yaw_(std::cos(grid.origin().yaw)),
      sin_yaw_(std::sin(grid.origin().yaw)) {
  const int w = width_, h = height_;
  const int n = std::max(w, h);
  std::vector<double> sq(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) sq[static_cast<size_t>(y) * w + x] = policy.isObstacle(grid.at(x, y)) ? 0.0 : kInf;

  std::vector<double> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  for (int x = 0; x < w; ++x) {  // columns
    for (int y = 0; y < h; ++y) f[y] = sq[static_cast<size_t>(y) * w + x];
    edt1d(f.data(), d.data(), h, v.data(), z.data());
    for (int y = 0; y < h; ++y) sq[static_cast<size_t>(y) * w + x] = d[y];
  }
  for (int y = 0; y < h; ++y) {  // rows
    double* row = &sq[static_cast<size_t>(y) * w];
    std::copy(row, row + w, f.begin());
    edt1d(f.data(), d.data(), w, v.data(), z.data());
    std::copy(d.begin(), d.begin() + w, row);
  }
  dist_.resize(sq.size());
  for (size_t i = 0; i < sq.size(); ++i) {
    dist_[i] = sq[i] >= kInf * 0.5 ? std::numeric_limits<float>::infinity()
                                   : static_cast<float>(std::sqrt(sq[i]) * resolution_);
  }
}

float DistanceField::at(double wx, double wy) const {
  const Cell c = grid_->worldToCell(wx, wy);
  if (!grid_->inBounds(c.x, c.y)) return 0.0f;
  return atCell(c.x, c.y);
}

float DistanceField::interpolate(double wx, double wy, double* gx, double* gy) const {
  double px, py;
  grid_->worldToGrid(wx, wy, &px, &py);
  // Sample positions are cell centres.
  const double fx = px / resolution_ - 0.5, fy = py / resolution_ - 0.5;
  if (!std::isfinite(fx) || !std::isfinite(fy)) {
    *gx = *gy = 0.0;
    return 0.0f;
  }
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= width_ || y0 + 1 >= height_) {
    *gx = *gy = 0.0;
    return at(wx, wy);
  }
  const double ax = fx - x0, ay = fy - y0;
  const double d00 = atCell(x0, y0), d10 = atCell(x0 + 1, y0);
  const double d01 = atCell(x0, y0 + 1), d11 = atCell(x0 + 1, y0 + 1);
  if (!std::isfinite(d00 + d10 + d01 + d11)) {
    *gx = *gy = 0.0;
    return static_cast<float>(std::min(std::min(d00, d10), std::min(d01, d11)));
  }
  const double value = (1 - ay) * ((1 - ax) * d00 + ax * d10) + ay * ((1 - ax) * d01 + ax * d11);
  // Gradient in the grid frame [m/m], rotated into the world frame.
  const double ggx = ((1 - ay) * (d10 - d00) + ay * (d11 - d01)) / resolution_;
  const double ggy = ((1 - ax) * (d01 - d00) + ax * (d11 - d10)) / resolution_;
  *gx = cos_yaw_ * ggx - sin_yaw_ * ggy;
  *gy = sin_yaw_ * ggx + cos_yaw_ * ggy;
  return static_cast<float>(value);
}

}  // namespace rl2
