#include "rl2/ray_reference.h"

#include <cmath>
#include <limits>

namespace rl2 {
namespace reference {

float castPerCell(const OccupancyGrid& grid, const ObstaclePolicy& policy, double x, double y,
                  double angle, double max_range) {
  const double res = grid.resolution();
  double gx, gy;
  grid.worldToGrid(x, y, &gx, &gy);
  gx /= res;
  gy /= res;
  const double a = angle - grid.origin().yaw;
  const double dx = std::cos(a), dy = std::sin(a);
  int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
  if (!grid.inBounds(ix, iy) || policy.isObstacle(grid.at(ix, iy))) return 0.0f;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  // Ray parameter (cells) of the next vertical / horizontal boundary, and per-cell steps.
  double tmax_x = dx != 0 ? ((sx > 0 ? ix + 1 - gx : gx - ix) / std::fabs(dx)) : inf;
  double tmax_y = dy != 0 ? ((sy > 0 ? iy + 1 - gy : gy - iy) / std::fabs(dy)) : inf;
  const double tdx = dx != 0 ? 1.0 / std::fabs(dx) : inf;
  const double tdy = dy != 0 ? 1.0 / std::fabs(dy) : inf;
  const double tmax = max_range / res;
  while (true) {
    double t;
    if (tmax_x < tmax_y) {
      t = tmax_x;
      ix += sx;
      tmax_x += tdx;
    } else {
      t = tmax_y;
      iy += sy;
      tmax_y += tdy;
    }
    if (t >= tmax) return std::numeric_limits<float>::infinity();
    if (!grid.inBounds(ix, iy)) return std::numeric_limits<float>::infinity();
    if (policy.isObstacle(grid.at(ix, iy))) return static_cast<float>(t * res);
  }
}

PlainMarcher::PlainMarcher(const DistanceField& df, double max_range)
    : grid_(&df.grid()),
      w_(df.width()),
      h_(df.height()),
      res_(static_cast<float>(df.resolution())),
      max_cells_(static_cast<float>(max_range / df.resolution())) {
  cells_.resize(df.data().size());
  for (size_t i = 0; i < cells_.size(); ++i) cells_[i] = std::min(df.data()[i] / res_, 1e6f);
}

float PlainMarcher::cast(double x, double y, double angle) const {
  double px, py;
  grid_->worldToGrid(x, y, &px, &py);
  const float gx = static_cast<float>(px) / res_, gy = static_cast<float>(py) / res_;
  const float a = static_cast<float>(angle - grid_->origin().yaw);
  const float dx = std::cos(a), dy = std::sin(a);
  float t = 0.0f;
  while (t < max_cells_) {
    const float fx = gx + t * dx, fy = gy + t * dy;
    if (!(fx >= 0.0f && fy >= 0.0f && fx < w_ && fy < h_)) return std::numeric_limits<float>::infinity();
    const float d = cells_[static_cast<size_t>(static_cast<int>(fy)) * w_ + static_cast<int>(fx)];
    if (d < 0.5f) return t * res_;
    t += d;
  }
  return std::numeric_limits<float>::infinity();
}

}  // namespace reference
}  // namespace rl2
