/// @file navigation_field.h
/// @brief Geodesic "which way to the goal" field on a coarse grid, for pedestrians.
///
/// Fast marching (first order, 4-neighbour upwind: the eikonal equation |grad T| = 1) from
/// every free coarse cell within `goal_radius` of the goal over the cells with at least
/// `clearance` to obstacles; each cell stores its geodesic distance and a unit direction
/// toward the goal (toward the neighbour in its 5x5 window with the steepest descent).
/// Pedestrians use it as their desired direction, so routes go around shelves and counters,
/// not into them, and in open stretches they walk straight at the goal (an 8-connected
/// Dijkstra's distances, exact only along the 8 grid directions, bent their headings to
/// 26.6 deg off a corridor's axis).
#pragma once

#include <vector>

#include "rl2/distance_field.h"

namespace rl2 {

class NavigationField {
 public:
  /// `cell_size` [m] of the coarse grid (a multiple of the map resolution works best).
  /// `directions` false: distances only (a robot's progress measure); direction() then
  /// always answers false.
  NavigationField(const DistanceField& df, double goal_x, double goal_y, double goal_radius,
                  double clearance, double cell_size = 0.2, bool directions = true);

  /// Geodesic distance [m] to the goal region; +inf when unreachable or off the map.
  float distance(double x, double y) const;
  /// Unit direction toward the goal; false (and no change) when there is none here.
  bool direction(double x, double y, double* ux, double* uy) const;
  bool reachable(double x, double y) const;

  double goalX() const { return gx_; }
  double goalY() const { return gy_; }
  double goalRadius() const { return radius_; }
  bool hasDirections() const { return !dir_.empty(); }
  size_t memoryBytes() const { return dist_.size() * sizeof(float) + dir_.size() * sizeof(float); }

 private:
  int index(double x, double y) const;  // -1 off the coarse grid

  const OccupancyGrid* grid_;
  double cell_;
  int w_ = 0, h_ = 0;
  double gx_, gy_, radius_;
  std::vector<float> dist_;
  std::vector<float> dir_;  // 2 per cell (empty: distances only)
};

}  // namespace rl2
