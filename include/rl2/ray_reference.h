/// @file ray_reference.h
/// @brief Simple reference ray casters, for tests and for the benchmark's ratios.
/// Deliberately plain: correctness by inspection, not speed.
#pragma once

#include "rl2/distance_field.h"
#include "rl2/occupancy_grid.h"

#include <vector>

namespace rl2 {
namespace reference {

/// Per-cell traversal (Amanatides & Woo): visits every cell the ray crosses and returns
/// the distance [m] at which it enters the first obstacle cell; +inf when there is none
/// within max_range or the ray leaves the map; 0 when it starts in an obstacle or off the map.
float castPerCell(const OccupancyGrid& grid, const ObstaclePolicy& policy, double x, double y,
                  double angle, double max_range);

/// The plain distance-field ray marcher, written for speed but without tricks: float
/// distances in cells, step by the distance value until it is below half a cell.
/// Approximate (stops up to half a cell early); the speed baseline of the benchmark.
class PlainMarcher {
 public:
  PlainMarcher(const DistanceField& df, double max_range);
  float cast(double x, double y, double angle) const;

 private:
  const OccupancyGrid* grid_;
  int w_, h_;
  float res_, max_cells_;
  std::vector<float> cells_;  // distance in cells
};

}  // namespace reference
}  // namespace rl2
