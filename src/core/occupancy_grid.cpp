#include "rl2/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rl2 {

namespace {

void validateGeometry(int width, int height, double resolution, const Pose2D& origin) {
  if (width <= 0 || height <= 0) {
    std::ostringstream os;
    os << "OccupancyGrid: size must be positive, got " << width << " x " << height;
    throw std::invalid_argument(os.str());
  }
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    std::ostringstream os;
    os << "OccupancyGrid: resolution must be a positive finite number of metres, got "
       << resolution;
    throw std::invalid_argument(os.str());
  }
  if (!origin.isFinite()) throw std::invalid_argument("OccupancyGrid: origin must be finite");
}

}  // namespace

OccupancyGrid::OccupancyGrid(int width, int height, double resolution, const Pose2D& origin,
                             int8_t fill)
    : width_(width), height_(height), resolution_(resolution), origin_(origin) {
  validateGeometry(width, height, resolution, origin);
  if (fill < kUnknown || fill > kOccupied) {
    throw std::invalid_argument("OccupancyGrid: fill value must be in [-1, 100]");
  }
  cos_yaw_ = std::cos(origin.yaw);
  sin_yaw_ = std::sin(origin.yaw);
  data_.assign(static_cast<size_t>(width) * static_cast<size_t>(height), fill);
}

OccupancyGrid::OccupancyGrid(int width, int height, double resolution, const Pose2D& origin,
                             std::vector<int8_t> data)
    : width_(width), height_(height), resolution_(resolution), origin_(origin) {
  validateGeometry(width, height, resolution, origin);
  const size_t expected = static_cast<size_t>(width) * static_cast<size_t>(height);
  if (data.size() != expected) {
    std::ostringstream os;
    os << "OccupancyGrid: data has " << data.size() << " cells, expected " << width << " x "
       << height << " = " << expected;
    throw std::invalid_argument(os.str());
  }
  const auto bad = std::find_if(data.begin(), data.end(),
                                [](int8_t v) { return v < kUnknown || v > kOccupied; });
  if (bad != data.end()) {
    std::ostringstream os;
    os << "OccupancyGrid: cell value " << static_cast<int>(*bad) << " at index "
       << (bad - data.begin()) << " is outside [-1, 100]";
    throw std::invalid_argument(os.str());
  }
  cos_yaw_ = std::cos(origin.yaw);
  sin_yaw_ = std::sin(origin.yaw);
  data_ = std::move(data);
}

void OccupancyGrid::worldToGrid(double wx, double wy, double* gx, double* gy) const {
  const double dx = wx - origin_.x;
  const double dy = wy - origin_.y;
  *gx = cos_yaw_ * dx + sin_yaw_ * dy;
  *gy = -sin_yaw_ * dx + cos_yaw_ * dy;
}

void OccupancyGrid::gridToWorld(double gx, double gy, double* wx, double* wy) const {
  *wx = origin_.x + cos_yaw_ * gx - sin_yaw_ * gy;
  *wy = origin_.y + sin_yaw_ * gx + cos_yaw_ * gy;
}

Cell OccupancyGrid::worldToCell(double wx, double wy) const {
  double gx = 0.0, gy = 0.0;
  worldToGrid(wx, wy, &gx, &gy);
  // Non-finite or huge coordinates map to an out-of-bounds cell instead of overflowing.
  const auto toIndex = [](double v) {
    if (!std::isfinite(v)) return -1;
    v = std::floor(v);
    if (v < -1.0e9 || v > 1.0e9) return -1;
    return static_cast<int>(v);
  };
  return Cell{toIndex(gx / resolution_), toIndex(gy / resolution_)};
}

void OccupancyGrid::cellToWorld(int cx, int cy, double* wx, double* wy) const {
  gridToWorld((cx + 0.5) * resolution_, (cy + 0.5) * resolution_, wx, wy);
}

size_t OccupancyGrid::count(int8_t value) const {
  return static_cast<size_t>(std::count(data_.begin(), data_.end(), value));
}

bool OccupancyGrid::nearestFree(double wx, double wy, double max_r, double* ox, double* oy) const {
  if (!std::isfinite(wx) || !std::isfinite(wy) || !std::isfinite(max_r) || max_r < 0.0) return false;
  const Cell c = worldToCell(wx, wy);
  if (inBounds(c.x, c.y) && at(c.x, c.y) == kFree) {
    *ox = wx;
    *oy = wy;
    return true;
  }
  const long rc = static_cast<long>(std::ceil(max_r / resolution_));
  const long x0 = std::max(0L, c.x - rc), x1 = std::min<long>(width_, c.x + rc + 1);
  const long y0 = std::max(0L, c.y - rc), y1 = std::min<long>(height_, c.y + rc + 1);
  long best = rc * rc + 1, bx = -1, by = -1;
  for (long y = y0; y < y1; ++y) {
    for (long x = x0; x < x1; ++x) {
      if (at(static_cast<int>(x), static_cast<int>(y)) != kFree) continue;
      const long d2 = (x - c.x) * (x - c.x) + (y - c.y) * (y - c.y);
      if (d2 < best) {
        best = d2;
        bx = x;
        by = y;
      }
    }
  }
  if (bx < 0) return false;
  cellToWorld(static_cast<int>(bx), static_cast<int>(by), ox, oy);
  return true;
}

}  // namespace rl2
