/// @file distance_field.h
/// @brief Exact Euclidean distance transform of an occupancy grid.
///
/// For every cell, the distance [m] from its centre to the centre of the nearest
/// obstacle cell (0 inside obstacles). Used for wall repulsion of pedestrians, robot
/// collision checks, the ray caster's skip table and (later) the likelihood-field
/// laser model.
#pragma once

#include <vector>

#include "rl2/occupancy_grid.h"

namespace rl2 {

/// Which cells count as obstacles.
struct ObstaclePolicy {
  int occupied_threshold = 65;     ///< cells with value >= this are obstacles
  bool unknown_is_obstacle = true;  ///< -1 cells are obstacles (the simulator's view)
  bool isObstacle(int8_t v) const {
    return v < 0 ? unknown_is_obstacle : v >= occupied_threshold;
  }
};

class DistanceField {
 public:
  DistanceField() = default;
  /// Computes the transform (Felzenszwalb & Huttenlocher, O(cells)). Cells off the
  /// map are not obstacles; a grid with no obstacle gets +inf everywhere.
  explicit DistanceField(const OccupancyGrid& grid, const ObstaclePolicy& policy = ObstaclePolicy{});

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }

  /// Distance [m] at a cell; the caller guarantees the cell is on the map.
  float atCell(int cx, int cy) const { return dist_[static_cast<size_t>(cy) * width_ + cx]; }
  /// Distance [m] at a world point: the value of its cell, 0 off the map (off-map
  /// space is treated as blocked for collision purposes).
  float at(double wx, double wy) const;
  /// Bilinearly interpolated distance [m] and its gradient (unit-less, points away from
  /// the nearest obstacle) at a world point; 0 and (0, 0) off the map.
  float interpolate(double wx, double wy, double* gx, double* gy) const;
  /// [m] Gap between a disc of radius r at a world point and the nearest obstacle cell, as the
  /// World counts contact: at() less half a cell less r (< 0: overlap; a step function).
  double discGap(double wx, double wy, double r) const { return at(wx, wy) - 0.5 * resolution_ - r; }

  bool isObstacleCell(int cx, int cy) const { return atCell(cx, cy) <= 0.0f; }
  const std::vector<float>& data() const { return dist_; }
  const OccupancyGrid& grid() const { return *grid_; }

 private:
  const OccupancyGrid* grid_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  double resolution_ = 0.0;
  double cos_yaw_ = 1.0, sin_yaw_ = 0.0;
  std::vector<float> dist_;
};

}  // namespace rl2
