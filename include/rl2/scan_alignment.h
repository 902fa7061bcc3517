/// @file scan_alignment.h
/// @brief Where the map is relative to the robot, as the latest scan shows it: the pose
/// estimate corrected by fitting the scan's points onto the map's surfaces.
///
/// The static guard checks commands against the map at the localizer's estimate; a few
/// centimetres and degrees off (the particle filter among people, or between its updates),
/// a path the guard believes runs along a pillar's face runs into it. The scan sees that face
/// directly. This fit moves the estimate so that the scan's points lie on the mapped surfaces:
/// Gauss-Newton on their signed distance to the nearest surface (outside positive, inside
/// negative, zero on a cell boundary, where the lidar's rays end), over the points within
/// `max_range` that lie within a gate of a surface (people and clutter do not), the gate
/// shrinking from `gate` to `final_gate`, with the estimate as a prior (its sigma against the
/// lidar's noise) so that a direction the scan cannot see (along a straight corridor) stays
/// where the estimate has it. The fit is
/// used only when enough points agree and the correction stays small: it refines the estimate
/// near the robot, it does not relocalize.
#pragma once

#include <cstddef>
#include <string>

#include "rl2/distance_field.h"
#include "rl2/occupancy_grid.h"
#include "rl2/pose2d.h"

namespace rl2 {

struct ScanAlignmentSettings {
  double max_range = 4.0;    ///< [m] farther points are left out (a heading error moves them most)
  double gate = 0.3;         ///< [m] a point's surface distance at the start of the fit, to count
  double final_gate = 0.12;  ///< [m] ... and at its end (about 2.5 sigma of the simulated lidar's noise)
  int iterations = 8;        ///< Gauss-Newton steps
  int min_points = 40;       ///< fewer points on mapped surfaces: no alignment
  double noise_sigma = 0.05;  ///< [m] the lidar's range noise
  double prior_sigma = 0.05;  ///< [m] the estimate's position uncertainty (the prior's)
  double prior_sigma_yaw = 0.1;  ///< [rad] ... and its heading's
  double max_shift = 0.15;   ///< [m] a larger correction is not trusted
  double max_turn = 0.2;     ///< [rad] ...
  void validate() const;     ///< throws std::invalid_argument naming the bad field
};

struct ScanAlignmentResult {
  bool ok = false;     ///< the fit is trusted (enough points, a small correction)
  Pose2D pose;         ///< the corrected pose (the estimate when !ok)
  int points = 0;      ///< points within the final gate
  double rms = 0.0;    ///< [m] their surface distance after the fit
  std::string why;     ///< when !ok: the reason
};

class ScanAlignment {
 public:
  /// Surfaces are the boundaries between obstacle cells (occupied and unknown) and free ones.
  explicit ScanAlignment(const OccupancyGrid& map, const ScanAlignmentSettings& settings = ScanAlignmentSettings());
  ScanAlignment(const ScanAlignment&) = delete;  // the fields point at the grids
  ScanAlignment& operator=(const ScanAlignment&) = delete;

  /// `estimate` in the map frame; ranges [m] at angles [rad] in the robot frame, from its
  /// centre (NaN, Inf and non-positive: no point). Throws std::invalid_argument for a
  /// non-finite estimate.
  ScanAlignmentResult align(const Pose2D& estimate, const float* ranges, const double* angles, size_t n) const;
  /// [m] Signed distance from a map point to the nearest surface (< 0 inside an obstacle) and
  /// its gradient.
  double surfaceDistance(double x, double y, double* gx, double* gy) const;
  const ScanAlignmentSettings& settings() const { return s_; }

 private:
  OccupancyGrid map_, inverse_;
  DistanceField outside_, inside_;
  ScanAlignmentSettings s_;
};

}  // namespace rl2
