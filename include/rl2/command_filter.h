/// @file command_filter.h
/// @brief One control cycle's input and the interface of the filters a command passes
/// between the actor and the robot (rl2/controller.h runs them in order).
///
/// A filter sees every scan (observe: a people tracker must, whether or not a command is
/// wanted) and, when a command is, gets the command so far and returns the one that goes
/// on. The controller builds the filters from ControllerSettings; the ones that exist are
/// in rl2/control_filters.h (final approach, scan guard, crowd shield, static guard).
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <string>

#include "rl2/occupancy_grid.h"
#include "rl2/pose2d.h"

namespace rl2 {

/// A laser scan as the controller reads it (REP 117 ranges; any field of view and order).
struct ScanView {
  const float* ranges = nullptr;  ///< [m]
  size_t n = 0;
  double angle_min = 0.0;         ///< [rad] in the scan's frame
  double angle_increment = 0.0;   ///< [rad]
  double range_min = 0.0;         ///< [m] the sensor's limits
  double range_max = std::numeric_limits<double>::infinity();
};

/// What the controller is given each scan: the same from ROS (tf at the scan's stamp, the
/// odometry's twist) and from the in-process benchmark (the localizer's pose, the World's
/// odometry).
struct ControlInput {
  double t = 0.0;                 ///< [s] the scan's stamp
  Pose2D pose;                    ///< the robot's base in the map frame at t (the pose estimate)
  Pose2D lidar;                   ///< the scan's origin in the map frame at t
  double v = 0.0, w = 0.0;        ///< [m/s, rad/s] the measured (odometry) twist
  double goal_x = 0.0, goal_y = 0.0;  ///< [m] the sub-goal in the map frame
  double latency = 0.0;           ///< [s] from t until the command acts (0 in lockstep)
  /// The navigator drives on a pose the mode switcher doubts ((RL)^2 recovery): the map-based
  /// filters may check commands against walls that are not where the estimate puts them.
  bool localization_doubtful = false;
  ScanView scan;
};

/// What a filter gets besides the command.
struct ControlContext {
  const ControlInput& in;
  double goal_x, goal_y;          ///< [m] the sub-goal in the robot frame at in.pose (as the actor saw it)
  Pose2D acting;                  ///< where the command starts to act: in.pose driven on for in.latency
  const float* ranges;            ///< the latest scan in the actor's training layout (360 beams from -pi)
  const double* angles;           ///< their bearings [rad] in the robot frame
  size_t beams;
  /// [m/s] the fastest the robot may be moving forward now: the measured v, or the speed its
  /// last command implies (reached within the robot's acceleration limit), whichever is more.
  /// An odometry twist is noisy (in the simulator 0.2 m/s per cycle): a stopping distance from
  /// it alone can be short by a decimetre.
  double v_bound;
};

/// What one filter made of the command.
struct FilterStep {
  double v = 0.0, w = 0.0;        ///< the command it passed on
  bool changed = false;           ///< it differs from the one it got
  std::string note;               ///< why ("" when unchanged)
  double value = 0.0;             ///< a filter's own figure (crowd shield: predicted gap [m]; guards: speed kept)
};

class CommandFilter {
 public:
  virtual ~CommandFilter() = default;
  virtual const char* name() const = 0;
  /// The static map (map-based filters build their fields here); may throw std::invalid_argument.
  virtual void setMap(const std::shared_ptr<const OccupancyGrid>&) {}
  /// Whether the filter can act (false with the reason, e.g. "waiting for a map": it then passes commands on).
  virtual bool ready(std::string* /*why*/) const { return true; }
  /// Every scan, before any command (with or without a goal).
  virtual void observe(const ControlInput&) {}
  /// The command so far -> the one that goes on.
  virtual FilterStep apply(const ControlContext& c, double v, double w) = 0;
  /// Forgets what was observed (a new episode, time going back).
  virtual void reset() {}
};

}  // namespace rl2
