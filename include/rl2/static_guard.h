/// @file static_guard.h
/// @brief The RL actor's command checked against the static map: the robot must be able
/// to stop short of every mapped wall, shelf and pillar.
///
/// The actor sees the map only through its scans and, dodging people, now and then grazes
/// a pillar at walking pace (in the corridor, 10 of 100 episodes ended at one of its two
/// pillars; the privileged oracle, which checks its candidates against the map, never
/// did). Like every move_base local planner checks its trajectories against the costmap,
/// this guard checks the actor's: over the next control period the speed moves from the
/// measured v toward the command within the acceleration limit, then the robot brakes at
/// that limit, turning at the command's rate all the while (a base follows a turn rate at
/// once, its speed only within its acceleration). The command is unsafe when a pose on that
/// stopping path has less than `margin` clearance to the map *and* less than the robot has
/// now (driving away from a wall it is already close to, or along it, stays allowed), or when
/// it enters a cell that the World counts as touching (cellClearance; from a touching cell: a
/// deeper one). With a
/// second pose, where the latest scan puts the robot (rl2/scan_alignment.h), the command must be
/// safe from both: an estimate a few centimetres and degrees off makes a slide along a pillar's
/// face that runs into it in truth look parallel. An unsafe command
/// keeps its turn rate and has its speed scaled down to the largest safe fraction of 1, 0.75,
/// 0.5, 0.25; else it becomes a stop with the command's turn, half of it or none, whichever
/// first brakes safely (none safe: the one that keeps the most clearance: braking from speed
/// while turning toward a pillar winds the path into it). People are not the guard's business
/// (they move; the actor handles them), so it reads the map, never the scan, and costs a few
/// dozen distance lookups.
#pragma once

#include <memory>

#include "rl2/diff_drive.h"
#include "rl2/distance_field.h"
#include "rl2/occupancy_grid.h"
#include "rl2/pose2d.h"

namespace rl2 {

struct StaticGuardSettings {
  double radius = DiffDriveSettings{}.radius;  ///< [m] robot body radius
  double margin = 0.05;  ///< [m] clearance kept beyond the radius
  double acc_v = 1.0;    ///< [m/s^2] braking (= acceleration) limit
  double period = 0.1;   ///< [s] control period: the command runs this long before braking
  double step = 0.05;    ///< [m] spacing of the checked poses along the arc
  /// Check each command at the scan-aligned pose as well (rl2/scan_alignment.h; StaticGuardFilter).
  bool scan_alignment = true;

  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

struct GuardedCommand {
  double v = 0.0, w = 0.0;  ///< [m/s, rad/s] the command to send
  double scale = 1.0;       ///< fraction of the commanded speed kept (1: unchanged)
};

class StaticGuard {
 public:
  /// Obstacles are the grid's occupied and unknown cells (rl2::ObstaclePolicy's default).
  StaticGuard(const OccupancyGrid& map, const StaticGuardSettings& settings = StaticGuardSettings());

  /// `pose`: the robot in the map frame; v_now: measured forward speed; (v, w): the command.
  /// Throws std::invalid_argument for non-finite input. Reverse commands (v <= 0) pass.
  GuardedCommand filter(const Pose2D& pose, double v_now, double v, double w) const;
  /// The same, safe only where it is safe from both poses (the estimate and where the scan
  /// puts the robot: rl2/scan_alignment.h); `other` null: `pose` alone.
  GuardedCommand filter(const Pose2D& pose, const Pose2D* other, double v_now, double v, double w) const;
  /// True when the robot can stop short of the map from `pose` under (v, w): slack() >= 0.
  bool safe(const Pose2D& pose, double v_now, double v, double w) const;
  /// [m] On the path the robot takes from `pose` when sent (v, w) for a period and then braking
  /// at acc_v with the same turn rate, the least of (a pose's clearance - the clearance it must
  /// keep): min(margin, now - 1 mm), `now` being the clearance at `pose` (the margin, or inside
  /// it no closer), and of (its cellClearance - min(0, cellClearance at `pose`)): never into a
  /// cell that touches, nor deeper from one that does (< 0: unsafe; +Inf: the robot does not move).
  double slack(const Pose2D& pose, double v_now, double v, double w) const;
  /// Clearance [m] from the robot's body at a point to the map, measured as the World
  /// measures contact (its cell-centre distance, here interpolated, less half a cell, less
  /// the radius; < 0: touching).
  double clearance(double x, double y) const;
  /// Clearance [m] exactly as the World's contact rule has it (rl2::World::wallGap): the distance
  /// from the centre of the cell holding (x, y) to the nearest obstacle cell's centre, less half a
  /// cell, less the radius; a step function, which clearance() interpolates (< 0: touching).
  double cellClearance(double x, double y) const;
  const StaticGuardSettings& settings() const { return s_; }

 private:
  std::shared_ptr<const OccupancyGrid> map_;
  DistanceField field_;
  StaticGuardSettings s_;
};

}  // namespace rl2
