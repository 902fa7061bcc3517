/// @file ray_reference.h
/// @brief Simple reference ray casters, for tests and for the benchmark's ratios.
/// Deliberately plain: correctness by inspection, not speed.
#pragma once

#include "rl2/distance_field.h"
#include "rl2/occupancy_grid.h"

namespace rl2 {
namespace reference {

/// Per-cell traversal (Amanatides & Woo): visits every cell the ray crosses and returns
/// the distance [m] at which it enters the first obstacle cell; +inf when there is none
/// within max_range or the ray leaves the map; 0 when it starts in an obstacle or off the map.
float castPerCell(const OccupancyGrid& grid, const ObstaclePolicy& policy, double x, double y,
                  double angle, double max_range);

/// The plain distance-field ray marcher: step by the distance field value until it is
/// below half a cell. Approximate (stops up to half a cell early); a speed baseline.
float castMarcher(const DistanceField& df, double x, double y, double angle, double max_range);

}  // namespace reference
}  // namespace rl2
