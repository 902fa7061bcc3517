/// @file scan_guard.h
/// @brief The actor's command checked against the latest scan: the robot must be able to
/// stop along its arc short of every point the lidar sees (people included).
///
/// The check assumes the scan's points stand still (pedestrians move, so this is a floor,
/// not a guarantee) and the robot's limits: over the next control period the speed moves
/// from the measured v toward the command within the acceleration limit, then the robot
/// brakes at that limit along the same arc. The command is unsafe when a point along that
/// stopping arc comes within radius + margin of a scan point *and* closer than it is now
/// (a point already inside the margin behind or beside the robot does not block driving
/// away from it). An unsafe command keeps its turn rate and has its speed scaled down to the
/// largest safe fraction of `scales`; when none is safe, v = 0.
///
/// Off by default (the benchmark's `rl-shield` method): a slower robot in two-way traffic
/// is walked into more (docs/studies, "stopping-distance shield").
#pragma once

#include <cstddef>
#include <vector>

#include "rl2/diff_drive.h"

namespace rl2 {

struct ScanGuardSettings {
  double radius = DiffDriveSettings{}.radius;  ///< [m] robot body radius
  double margin = 0.05;   ///< [m] clearance kept beyond the radius
  double acc_v = 1.0;     ///< [m/s^2] braking (= acceleration) limit
  double period = 0.1;    ///< [s] control period: the command runs this long before braking
  double step = 0.05;     ///< [m] spacing of the checked poses along the arc
  std::vector<double> scales{1.0, 0.75, 0.5, 0.25};  ///< speed fractions tried, largest first (then 0)

  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

struct ScanGuardResult {
  double v = 0.0, w = 0.0;  ///< [m/s, rad/s] the command to send
  double scale = 1.0;       ///< fraction of the commanded speed kept (1: unchanged)
};

class ScanGuard {
 public:
  explicit ScanGuard(const ScanGuardSettings& settings = ScanGuardSettings());

  /// (v, w) commanded, v_now measured; ranges [m] at angles [rad] in the robot frame (NaN,
  /// Inf and non-positive readings: nothing there). Reverse commands (v <= 0) pass. Throws
  /// std::invalid_argument for a non-finite command or velocity.
  ScanGuardResult filter(double v, double w, double v_now, const float* ranges, const double* angles, size_t n) const;
  /// True when the robot can stop short of `points` ([n, 2] robot frame, row-major) along (v, w)'s arc.
  bool safe(double v, double w, double v_now, const std::vector<double>& points) const;
  const ScanGuardSettings& settings() const { return s_; }

 private:
  ScanGuardSettings s_;
};

}  // namespace rl2
