/// @file likelihood_field.h
/// @brief AMCL's likelihood-field laser model on a precomputed grid, with a batch
/// scorer for many particles (scalar, AVX2 and AVX-512 kernels).
///
/// For a beam endpoint at distance d from the nearest occupied cell (capped at
/// likelihood_max_dist), pz = z_hit * exp(-d^2 / (2 sigma_hit^2)) + z_rand / range_max;
/// a particle's likelihood is 1 + sum over beams of pz^3 (AMCL's combination, which
/// tempers overconfident products). The grid stores pz^3 per cell, so a particle-beam
/// costs a rotation, a cell index and one load.
#pragma once

#include <cstdint>
#include <vector>

#include "rl2/distance_field.h"
#include "rl2/occupancy_grid.h"
#include "rl2/pose2d.h"

namespace rl2 {

struct LaserModelSettings {
  double z_hit = 0.95;               ///< laser_z_hit
  double z_rand = 0.05;              ///< laser_z_rand
  double sigma_hit = 0.2;            ///< [m] laser_sigma_hit
  double likelihood_max_dist = 2.0;  ///< [m] laser_likelihood_max_dist
  double range_max = 6.0;            ///< [m] sensor range used in z_rand / range_max
  void validate() const;
};

class LikelihoodField {
 public:
  /// Obstacles are the occupied cells (>= 65); unknown cells are not obstacles (AMCL).
  LikelihoodField(const OccupancyGrid& grid, const LaserModelSettings& s);

  /// Cube of pz at a world point (off-map points get the max-distance value).
  float valueAt(double wx, double wy) const;
  /// Distance [m] to the nearest occupied cell, capped at likelihood_max_dist.
  float distanceAt(double wx, double wy) const;

  /// Likelihood 1 + sum_b pz(endpoint_b)^3 of n particles (x, y, yaw at poses[i * stride],
  /// world frame) for beam endpoints (bx[b], by[b]) in the robot frame [m]. bx and by
  /// must be readable up to the next multiple of 16 beams (padding is ignored). Writes
  /// out[i]. No allocation.
  void score(const double* poses, int stride, int n, const float* bx, const float* by, int beams, double* out) const;
  /// amcl's beam-skipping count: adds to counts[b] how many of the n poses (as in score())
  /// put beam b's endpoint less than `near` [m] from an occupied cell (distanceAt's
  /// distance). Same padding rule as score(); counts needs `beams` entries. No allocation.
  void countNear(const double* poses, int stride, int n, const float* bx, const float* by, int beams, float near,
                 int* counts) const;

  const OccupancyGrid& grid() const { return *grid_; }
  size_t memoryBytes() const { return (lik_.size() + dist_.size()) * sizeof(float); }

 private:
  const OccupancyGrid* grid_;
  LaserModelSettings s_;
  int w_, h_;
  float inv_res_;
  float off_value_;
  std::vector<float> lik_;   // pz^3 per cell
  std::vector<float> dist_;  // capped distance per cell [m]
};

}  // namespace rl2
