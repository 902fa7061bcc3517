#include "rl2/navigation_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>

namespace rl2 {

NavigationField::NavigationField(const DistanceField& df, double goal_x, double goal_y, double goal_radius,
                                 double clearance, double cell_size, bool directions)
    : grid_(&df.grid()), cell_(cell_size), gx_(goal_x), gy_(goal_y), radius_(goal_radius) {
  if (!(cell_size > 0.0)) throw std::invalid_argument("NavigationField: cell_size must be positive");
  const OccupancyGrid& g = *grid_;
  w_ = static_cast<int>(std::ceil(g.widthMetres() / cell_));
  h_ = static_cast<int>(std::ceil(g.heightMetres() / cell_));
  const size_t n = static_cast<size_t>(w_) * h_;
  const float inf = std::numeric_limits<float>::infinity();
  dist_.assign(n, inf);

  // Free coarse cells: clearance measured at the coarse cell centre.
  std::vector<uint8_t> free(n, 0);
  auto centre = [&](int cx, int cy, double* x, double* y) { g.gridToWorld((cx + 0.5) * cell_, (cy + 0.5) * cell_, x, y); };
  for (int cy = 0; cy < h_; ++cy)
    for (int cx = 0; cx < w_; ++cx) {
      double x, y;
      centre(cx, cy, &x, &y);
      free[static_cast<size_t>(cy) * w_ + cx] = df.at(x, y) >= clearance;
    }

  const double seed_radius = std::max(goal_radius, 0.75 * cell_);
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (int cy = 0; cy < h_; ++cy)
    for (int cx = 0; cx < w_; ++cx) {
      const int i = cy * w_ + cx;
      if (!free[i]) continue;
      double x, y;
      centre(cx, cy, &x, &y);
      // (the box test only skips hypot where it cannot pass: |dx|, |dy| <= hypot)
      if (std::abs(x - goal_x) <= seed_radius && std::abs(y - goal_y) <= seed_radius &&
          std::hypot(x - goal_x, y - goal_y) <= seed_radius) {
        dist_[i] = 0.0f;
        open.emplace(0.0f, i);
      }
    }
  if (open.empty()) {
    throw std::invalid_argument("NavigationField: goal (" + std::to_string(goal_x) + ", " + std::to_string(goal_y) +
                                ") has no free space within its radius");
  }
  // Fast marching (Sethian 1996, first order): each cell's arrival time of a unit-speed front
  // from the seeds, from the upwind quadratic over its accepted 4-neighbours. Unlike an
  // 8-connected Dijkstra, whose path lengths are exact only along the 8 grid directions (a
  // far goal then draws people toward the rows it reaches without an off-axis step, and the
  // window below sends them there at 26.6 deg), a planar front is solved exactly at any angle:
  // in a straight corridor toward a far goal the distance does not change across it.
  std::vector<uint8_t> accepted(n, 0);
  const double h = cell_;
  auto known = [&](int cx, int cy) {
    if (cx < 0 || cy < 0 || cx >= w_ || cy >= h_) return std::numeric_limits<double>::infinity();
    const int j = cy * w_ + cx;
    return accepted[j] ? static_cast<double>(dist_[j]) : std::numeric_limits<double>::infinity();
  };
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (accepted[i] || d > dist_[i]) continue;
    accepted[i] = 1;
    const int cx = i % w_, cy = i / w_;
    static const int kNx[4] = {1, -1, 0, 0}, kNy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = cx + kNx[k], ny = cy + kNy[k];
      if (nx < 0 || ny < 0 || nx >= w_ || ny >= h_) continue;
      const int j = ny * w_ + nx;
      if (!free[j] || accepted[j]) continue;
      const double a = std::min(known(nx - 1, ny), known(nx + 1, ny));
      const double b = std::min(known(nx, ny - 1), known(nx, ny + 1));
      const double lo = std::min(a, b), hi = std::max(a, b);
      const double t = hi - lo >= h ? lo + h : 0.5 * (lo + hi + std::sqrt(2.0 * h * h - (hi - lo) * (hi - lo)));
      if (t < dist_[j]) {
        dist_[j] = static_cast<float>(t);
        open.emplace(static_cast<float>(t), j);
      }
    }
  }
  if (!directions) return;
  dir_.assign(2 * n, 0.0f);
  // Directions: steepest descent over the 5x5 window (16 distinct headings). The window's
  // offsets, their lengths and the origin's rotation are computed once, not per cell.
  struct Offset {
    int ox, oy;
    double ux, uy, run;  // unit vector and length [m]
  };
  std::vector<Offset> window;
  for (int oy = -2; oy <= 2; ++oy)
    for (int ox = -2; ox <= 2; ++ox) {
      if (ox == 0 && oy == 0) continue;
      const double l = std::hypot(ox, oy);
      window.push_back({ox, oy, ox / l, oy / l, l * cell_});
    }
  const double c = std::cos(g.origin().yaw), s = std::sin(g.origin().yaw);
  for (int cy = 0; cy < h_; ++cy)
    for (int cx = 0; cx < w_; ++cx) {
      const int i = cy * w_ + cx;
      if (!std::isfinite(dist_[i])) continue;
      double best = 0.0, bx = 0.0, by = 0.0;
      for (const Offset& o : window) {
        const int nx = cx + o.ox, ny = cy + o.oy;
        if (nx < 0 || ny < 0 || nx >= w_ || ny >= h_) continue;
        const float dn = dist_[ny * w_ + nx];
        if (!std::isfinite(dn)) continue;
        const double slope = (dist_[i] - dn) / o.run;
        if (slope > best + 1e-9) {
          best = slope;
          bx = o.ux;
          by = o.uy;
        }
      }
      if (dist_[i] == 0.0f) {  // inside the goal region: head for the goal point itself
        double x, y;
        centre(cx, cy, &x, &y);
        const double ex = goal_x - x, ey = goal_y - y, l = std::hypot(ex, ey);
        if (l > 1e-9) {
          bx = ex / l;
          by = ey / l;
        }
      }
      // Grid frame -> world frame.
      dir_[2 * i] = static_cast<float>(c * bx - s * by);
      dir_[2 * i + 1] = static_cast<float>(s * bx + c * by);
    }
}

int NavigationField::index(double x, double y) const {
  double px, py;
  grid_->worldToGrid(x, y, &px, &py);
  const double fx = px / cell_, fy = py / cell_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < w_ && fy < h_)) return -1;
  return static_cast<int>(fy) * w_ + static_cast<int>(fx);
}

float NavigationField::distance(double x, double y) const {
  const int i = index(x, y);
  return i < 0 ? std::numeric_limits<float>::infinity() : dist_[i];
}

bool NavigationField::reachable(double x, double y) const { return std::isfinite(distance(x, y)); }

bool NavigationField::direction(double x, double y, double* ux, double* uy) const {
  const int i = index(x, y);
  if (i < 0 || dir_.empty() || !std::isfinite(dist_[i])) return false;
  const float dx = dir_[2 * i], dy = dir_[2 * i + 1];
  if (dx == 0.0f && dy == 0.0f) return false;
  *ux = dx;
  *uy = dy;
  return true;
}

}  // namespace rl2
