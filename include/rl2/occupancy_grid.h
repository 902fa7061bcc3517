/// @file occupancy_grid.h
/// @brief A 2D occupancy grid with the nav_msgs/OccupancyGrid layout and values.
///
/// Cells are stored row-major with row 0 at the *bottom* of the map (lowest y in the
/// grid frame), exactly as nav_msgs/OccupancyGrid: index = cy * width + cx. Values are
/// 0 (free), 100 (occupied), -1 (unknown), or 1..99 for intermediate occupancy.
/// The grid frame is placed in the world by `origin` (pose of the lower-left corner of
/// cell (0, 0)); a non-zero origin yaw rotates the grid about that corner.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rl2/pose2d.h"

namespace rl2 {

/// Integer cell coordinates; (0, 0) is the lower-left cell.
struct Cell {
  int x = 0;
  int y = 0;
};

class OccupancyGrid {
 public:
  static constexpr int8_t kFree = 0;
  static constexpr int8_t kOccupied = 100;
  static constexpr int8_t kUnknown = -1;

  OccupancyGrid() = default;

  /// Creates a grid of `width` x `height` cells of `resolution` metres, filled with
  /// `fill`. Throws std::invalid_argument on non-positive sizes or resolution.
  OccupancyGrid(int width, int height, double resolution, const Pose2D& origin = Pose2D{},
                int8_t fill = kUnknown);

  /// Creates a grid from existing cell data (row-major, row 0 at the bottom).
  /// Throws std::invalid_argument when data.size() != width * height or a value is
  /// outside [-1, 100].
  OccupancyGrid(int width, int height, double resolution, const Pose2D& origin,
                std::vector<int8_t> data);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Pose2D& origin() const { return origin_; }
  bool empty() const { return data_.empty(); }

  /// Width and height of the map in metres.
  double widthMetres() const { return width_ * resolution_; }
  double heightMetres() const { return height_ * resolution_; }

  const std::vector<int8_t>& data() const { return data_; }
  std::vector<int8_t>& data() { return data_; }

  bool inBounds(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width_ && cy < height_; }
  int index(int cx, int cy) const { return cy * width_ + cx; }

  /// Cell value; the caller guarantees inBounds(cx, cy).
  int8_t at(int cx, int cy) const { return data_[static_cast<size_t>(index(cx, cy))]; }
  void set(int cx, int cy, int8_t v) { data_[static_cast<size_t>(index(cx, cy))] = v; }

  /// Cell value, or `outside` for cells off the map.
  int8_t valueOr(int cx, int cy, int8_t outside) const {
    return inBounds(cx, cy) ? at(cx, cy) : outside;
  }

  /// World point [m] -> coordinates in the grid frame [m] (origin corner at 0, 0).
  void worldToGrid(double wx, double wy, double* gx, double* gy) const;
  /// Grid-frame point [m] -> world point [m].
  void gridToWorld(double gx, double gy, double* wx, double* wy) const;

  /// World point -> the cell that contains it (may be out of bounds; check inBounds).
  /// Non-finite or absurdly large points give an out-of-bounds cell.
  Cell worldToCell(double wx, double wy) const;
  /// Centre of a cell in world coordinates [m].
  void cellToWorld(int cx, int cy, double* wx, double* wy) const;

  /// Number of cells with the given value.
  size_t count(int8_t value) const;

  /// Where a pose that may have drifted into an obstacle or unknown space (an odometry
  /// prediction through a wall, a careless initial pose) can be put: the point itself when
  /// its cell is known free, else the centre of the nearest known-free cell (cell-centre
  /// distance, first in row-major order on ties) within max_r [m]. False when there is
  /// none or the point is not finite.
  bool nearestFree(double wx, double wy, double max_r, double* ox, double* oy) const;

 private:
  int width_ = 0;
  int height_ = 0;
  double resolution_ = 0.0;
  Pose2D origin_{};
  double cos_yaw_ = 1.0;
  double sin_yaw_ = 0.0;
  std::vector<int8_t> data_;
};

}  // namespace rl2
