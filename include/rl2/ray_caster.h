/// @file ray_caster.h
/// @brief Fast batch ray casting of a planar lidar against an occupancy grid and
/// moving circles (pedestrians, other robots).
///
/// Map rays use a skip table built from the exact distance transform: far from
/// obstacles a ray jumps by a distance that provably crosses no obstacle cell; within
/// about one cell of one it walks cell boundaries exactly (Amanatides-Woo). The result is
/// the exact distance at which the ray enters its first obstacle cell, the same as a
/// per-cell traversal, at a fraction of the cost. Circles are intersected exactly, each
/// only with the beams its angular extent covers.
#pragma once

#include <cstdint>
#include <vector>

#include "rl2/distance_field.h"
#include "rl2/occupancy_grid.h"
#include "rl2/pose2d.h"

namespace rl2 {

/// A disc in the plane [m].
struct Circle {
  double x = 0.0;
  double y = 0.0;
  double r = 0.0;
};

/// Angular layout of a scan (REP 103: counter-clockwise, beam i at angle_min + i * inc).
struct ScanGeometry {
  int beams = 360;
  double angle_min = -M_PI;               ///< [rad] first beam, relative to the sensor heading
  double angle_increment = 2.0 * M_PI / 360;  ///< [rad]
  double max_range = 6.0;                 ///< [m] rays are traced this far
  /// True when the beams cover the full circle (then beam indices wrap around).
  bool fullCircle() const { return beams * angle_increment >= 2.0 * M_PI - 1e-9; }
};

/// Instruction set used by castScan: the best the CPU has (kAuto), or a forced lower one
/// (for tests that cover every path, and for benchmark comparisons). Process-wide.
enum class SimdLevel { kAuto = 0, kScalar = 1, kAvx2 = 2, kAvx512 = 3 };
/// Requests a level; returns the level now in effect (a level the CPU lacks falls back).
SimdLevel setSimdLevel(SimdLevel level);
SimdLevel activeSimdLevel();
/// The level last requested with setSimdLevel (kAuto unless forced).
SimdLevel requestedSimdLevel();

class RayCaster {
 public:
  /// Builds the skip table for `grid` (which must outlive the caster). Rays are traced
  /// up to `max_range` metres. Off-map space ends a ray without a hit.
  RayCaster(const OccupancyGrid& grid, double max_range, const ObstaclePolicy& policy = ObstaclePolicy{});

  double maxRange() const { return max_range_; }
  const OccupancyGrid& grid() const { return *grid_; }

  /// Distance [m] from (x, y) along `angle` [rad, world frame] to the first obstacle
  /// cell; +inf when there is none within max_range (or the ray leaves the map);
  /// 0 when (x, y) is inside an obstacle or off the map.
  float cast(double x, double y, double angle) const;

  /// Loop iterations cast(x, y, angle) takes (jumps plus exact boundary steps): a
  /// diagnostic for tests and benchmarks of the walk's cost. A ray crosses at most about
  /// 2 * max_range / resolution cell boundaries, so more steps than that means a crawl.
  long castSteps(double x, double y, double angle) const;

  /// One scan from `pose`: out[i] = cast along pose.yaw + angle_min + i * inc.
  void castScan(const Pose2D& pose, const ScanGeometry& geom, float* out) const;

  /// Scans for n poses: out is n x geom.beams, row-major.
  void castScans(const Pose2D* poses, int n, const ScanGeometry& geom, float* out) const;

  /// Lowers out[i] (a scan from `pose`) to the distance of the nearest circle each beam
  /// hits within geom.max_range; a beam starting inside a circle gets 0.
  static void castCircles(const Pose2D& pose, const ScanGeometry& geom, const Circle* circles, int n,
                          float* out);

  /// Memory of the skip table [bytes].
  size_t memoryBytes() const { return table_.size(); }

 private:
  float castCells(float gx, float gy, float dx, float dy, long* steps) const;
  float castCounted(double x, double y, double angle, long* steps) const;

  const OccupancyGrid* grid_;
  double max_range_;
  float max_range_cells_;
  float inv_res_;
  int stride_;  // table row length (map width + 2 padding cells)
  // 0 = obstacle, 255 = off the map, v in 1..254: a jump of (v - 1) / 2 cells is safe.
  std::vector<uint8_t> table_;
};

}  // namespace rl2
