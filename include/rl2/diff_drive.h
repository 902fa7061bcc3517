/// @file diff_drive.h
/// @brief Differential-drive robot kinematics with velocity and acceleration limits
/// (defaults: a Turtlebot2-sized base, radius 0.18 m).
#pragma once

#include "rl2/pose2d.h"

namespace rl2 {

struct DiffDriveSettings {
  double radius = 0.18;       ///< [m] body radius (collision disc)
  double v_max = 1.0;         ///< [m/s] forward speed limit
  double v_min = -0.2;        ///< [m/s] reverse speed limit (<= 0)
  double w_max = 1.5;         ///< [rad/s] turn rate limit (both directions)
  double acc_v = 1.0;         ///< [m/s^2] linear acceleration limit
  double acc_w = 3.0;         ///< [rad/s^2] angular acceleration limit
  void validate() const;      ///< throws std::invalid_argument naming the bad field
};

struct RobotState {
  Pose2D pose;      ///< ground truth [m, rad]
  double v = 0.0;   ///< [m/s] current forward speed
  double w = 0.0;   ///< [rad/s] current turn rate
};

/// Result of applying one velocity command.
struct DriveCommand {
  double v = 0.0, w = 0.0;  ///< the command after sanitizing and clamping
  bool rejected = false;    ///< the command was NaN/Inf and replaced by a stop
  bool clamped = false;     ///< the command exceeded the velocity limits
};

/// Sanitizes a command: non-finite -> stop; outside the limits -> clamped.
DriveCommand sanitizeCommand(const DiffDriveSettings& s, double v_cmd, double w_cmd);

/// Moves the velocities toward (v_cmd, w_cmd) within the acceleration limits over dt.
void accelerate(const DiffDriveSettings& s, double v_cmd, double w_cmd, double dt, RobotState* st);

/// Pose after driving at (v, w) for dt from `p` (exact circular arc).
Pose2D integrateArc(const Pose2D& p, double v, double w, double dt);

}  // namespace rl2
