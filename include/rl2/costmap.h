/// @file costmap.h
/// @brief A costmap with costmap_2d's cost values and layers: static (from the map),
/// obstacle (marked from scans, cleared by ray tracing) and inflation.
///
/// Costs (costmap_2d): 254 lethal, 253 inscribed (within the robot's inscribed radius of a
/// lethal cell), 252 * exp(-cost_scaling_factor * (d - inscribed_radius)) out to
/// inflation_radius, 0 beyond; 255 unknown. The same class serves the global costmap
/// (the whole map) and the rolling local window (moves with the robot). Inflation is
/// recomputed only around what changed, by stamping a precomputed distance kernel.
#pragma once

#include <cstdint>
#include <vector>

#include "rl2/diff_drive.h"
#include "rl2/occupancy_grid.h"
#include "rl2/pose2d.h"
#include "rl2/ray_caster.h"

namespace rl2 {

namespace cost {
constexpr uint8_t kFree = 0;
constexpr uint8_t kInscribed = 253;
constexpr uint8_t kLethal = 254;
constexpr uint8_t kUnknown = 255;
}  // namespace cost

struct CostmapSettings {
  double inscribed_radius = DiffDriveSettings{}.radius;  ///< [m] robot radius (costmap_2d's inscribed radius)
  double inflation_radius = 0.55;    ///< [m] costmap_2d inflation_radius
  double cost_scaling_factor = 10.0; ///< [1/m] costmap_2d cost_scaling_factor
  double obstacle_range = 2.5;       ///< [m] mark obstacles seen closer than this
  double raytrace_range = 3.0;       ///< [m] clear free space along beams up to this
  int lethal_threshold = 65;         ///< map values >= this are lethal
  bool track_unknown_space = false;  ///< keep map unknown as 255 (else free)
  void validate() const;             ///< throws std::invalid_argument naming the bad field
};

/// costmap_2d's inflation cost for a cell at distance d [m] from the nearest lethal cell.
uint8_t inflationCost(double d, const CostmapSettings& s);

class Costmap {
 public:
  /// Global costmap over the whole map (static layer = the map).
  Costmap(const OccupancyGrid& map, const CostmapSettings& s);
  /// Rolling window of size_m x size_m centred on the robot, static layer sampled from
  /// `map` (which must outlive the costmap).
  Costmap(const OccupancyGrid& map, double size_m, const CostmapSettings& s);

  /// Rolling windows: recentres on (x, y) (keeps obstacle marks that stay inside).
  void recentre(double x, double y);
  /// Marks the endpoints of beams shorter than obstacle_range and clears cells along
  /// every beam up to min(range, raytrace_range); +inf readings clear their whole
  /// raytrace_range. Then re-inflates around the changed cells.
  void updateWithScan(const Pose2D& sensor, const float* ranges, const ScanGeometry& geom);
  /// Clears all obstacle marks (e.g. on a costmap reset).
  void clearObstacles();

  int width() const { return w_; }
  int height() const { return h_; }
  double resolution() const { return res_; }
  double originX() const { return ox_; }  ///< world x of the window's lower-left corner
  double originY() const { return oy_; }
  const CostmapSettings& settings() const { return s_; }
  bool worldToCell(double x, double y, int* cx, int* cy) const;
  void cellToWorld(int cx, int cy, double* x, double* y) const;
  uint8_t cost(int cx, int cy) const { return cost_[static_cast<size_t>(cy) * w_ + cx]; }
  /// Cost at a world point (lethal off the costmap).
  uint8_t costAt(double x, double y) const;
  const std::vector<uint8_t>& costs() const { return cost_; }
  /// As a nav_msgs/OccupancyGrid-style array: 0..100 (-1 unknown), costmap_2d's mapping.
  std::vector<int8_t> toOccupancy() const;

 private:
  void buildKernel();
  void sampleStatic();
  void reinflate(int x0, int y0, int x1, int y1);

  const OccupancyGrid* map_;
  CostmapSettings s_;
  bool rolling_;
  int w_, h_;
  double res_, ox_ = 0.0, oy_ = 0.0;
  std::vector<uint8_t> static_;    // lethal / unknown / free from the map
  std::vector<uint8_t> obstacle_;  // 1 = marked by a scan
  std::vector<uint8_t> cost_;      // master
  int kr_ = 0;                     // kernel radius in cells
  std::vector<uint8_t> kernel_;    // (2kr+1)^2 inflation costs by offset
};

}  // namespace rl2
