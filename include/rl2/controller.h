/// @file controller.h
/// @brief The RL local controller, the one chain from a scan to a command that ROS (the
/// LocalPlanner nodelet) and the in-process benchmark, evaluation and training all run:
///
///   scan -> actor (rl2/rl_planner.h: the last scans, the sub-goal, the odometry twist)
///        -> filters (rl2/control_filters.h, in this order: final approach, scan guard,
///           crowd shield, static guard, the scan guard of a doubted pose; each on or off
///           by ControllerSettings)
///        -> the command, within the robot's velocity limits.
///
/// Each scan: observe(in) (the actor's scan history and every filter's observe, e.g. the
/// crowd shield's people tracker), then, when a command is wanted, command(in) (compute()
/// does both). The input is the same from ROS and in-process (rl2/command_filter.h
/// ControlInput): the pose estimate and the lidar's pose at the scan's stamp, the odometry's
/// (v, w), the sub-goal in the map frame, and how long after the scan the command acts.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "rl2/command_filter.h"
#include "rl2/control_filters.h"
#include "rl2/crowd.h"
#include "rl2/diff_drive.h"
#include "rl2/ray_caster.h"
#include "rl2/rl_planner.h"

namespace rl2 {

struct ControllerSettings {
  /// The robot: its radius and acceleration limits are every filter's (the guards' and the
  /// crowd shield's); its velocity limits bound the command that leaves.
  DiffDriveSettings robot;
  bool static_guard = true;       ///< check commands against the static map (needs setMap)
  StaticGuardSettings guard;      ///< (its radius and acc_v are the robot's)
  bool scan_guard = false;        ///< stop short of every scan point (people too); off: docs/studies
  ScanGuardSettings scan;         ///< (its radius and acc_v are the robot's)
  /// On a ControlInput::localization_doubtful cycle, after every other filter, the scan guard
  /// (`scan`): a robot that drives on a doubted pose stops short of what its lidar sees, not
  /// only of the map where the estimate puts it (docs/studies/doubtful_pose_guard.md).
  bool doubtful_scan_guard = true;
  bool crowd_shield = false;      ///< roll the command forward among the tracked people (needs setMap)
  CrowdShieldSettings shield;     ///< (its ranking's limits are the actor's, its accelerations the robot's)
  CrowdSettings crowd;            ///< the people's model the shield assumes (the simulator's)
  double shield_step = 0.1;       ///< [s] the shield's prediction step
  double max_latency = 0.5;       ///< [s] ControlInput::latency is clipped to [0, this]
  /// A laser that does not cover 360 degrees (rl2::toBaseLayout): the bearings it does not
  /// see read the static map, ray cast from the robot's centre (walls and shelves as the
  /// actor was trained to see them; people there stay unseen); false, or before a map: +Inf
  /// (nothing there).
  bool unseen_from_map = true;
  /// [rad] reversing needs the laser to see every bearing within this of straight back;
  /// otherwise the command's speed is kept >= 0 (ControlOutput::blind_reverse)
  double rear_half_angle = M_PI / 3.0;

  void validate() const;          ///< throws std::invalid_argument naming the bad field
};

/// One filter's part in a command.
struct ControlStep {
  std::string filter;
  FilterStep step;
};

struct ControlOutput {
  double v = 0.0, w = 0.0;              ///< [m/s, rad/s] the command
  double actor_v = 0.0, actor_w = 0.0;  ///< what the actor asked for
  std::vector<ControlStep> steps;       ///< each active filter's step, in order
  bool limited = false;                 ///< the robot's velocity limits cut the filters' command
  bool blind_reverse = false;           ///< reversing was cut: the laser does not see behind
};

class Controller {
 public:
  /// Throws std::invalid_argument for bad settings or a null planner.
  Controller(std::shared_ptr<RlPlanner> planner, const ControllerSettings& settings);

  /// The static map for the map-based filters; throws std::invalid_argument for an empty one.
  void setMap(std::shared_ptr<const OccupancyGrid> grid);
  /// The scene's pedestrian routes (the crowd shield's intent "routes" only).
  void setRoutes(std::vector<Flow> flows);
  /// A privileged evaluation's people for the crowd shield (no-op without a shield).
  void setPeopleSource(CrowdShieldFilter::PeopleSource source);
  /// Forgets the scan history and every filter's tracks.
  void reset();

  /// One scan into the actor's history and every filter. Throws std::invalid_argument
  /// ("bad scan: ...") for an unusable scan, which is not taken, or a non-finite pose.
  void observe(const ControlInput& in);
  /// The command for the scan last observed (observe(in) first). `actor`: the actor's
  /// command when it comes from elsewhere (a sampled action, another network); nullptr: the
  /// planner's mean. Throws std::logic_error before any scan, std::invalid_argument on
  /// non-finite input.
  ControlOutput command(const ControlInput& in, const std::pair<double, double>* actor = nullptr);
  /// observe(in) then command(in, actor).
  ControlOutput compute(const ControlInput& in, const std::pair<double, double>* actor = nullptr);

  /// Which filters cannot act yet, and why ("" when all can).
  std::string notReady() const;
  /// The latest scan's coverage of the training layout's bearings (1: the laser saw it).
  const std::vector<uint8_t>& seen() const { return seen_; }
  /// The latest scan does not cover the rear (rear_half_angle): no reversing.
  bool rearUnseen() const { return rear_unseen_; }

  RlPlanner& planner() { return *planner_; }
  const RlPlanner& planner() const { return *planner_; }
  std::shared_ptr<RlPlanner> sharedPlanner() const { return planner_; }
  const ControllerSettings& settings() const { return s_; }
  const std::vector<std::unique_ptr<CommandFilter>>& filters() const { return filters_; }
  /// The crowd shield (nullptr when off or before the map).
  const CrowdShield* crowdShield() const { return crowd_ ? crowd_->shield() : nullptr; }
  const StaticGuard* staticGuard() const { return guard_ ? guard_->guard() : nullptr; }

 private:
  std::shared_ptr<RlPlanner> planner_;
  ControllerSettings s_;
  std::vector<std::unique_ptr<CommandFilter>> filters_;
  CrowdShieldFilter* crowd_ = nullptr;  ///< in filters_ (or null)
  StaticGuardFilter* guard_ = nullptr;  ///< in filters_ (or null)
  std::vector<double> angles_;          ///< the training layout's bearings [rad]
  std::shared_ptr<const OccupancyGrid> grid_;  ///< the static map (setMap)
  std::unique_ptr<RayCaster> caster_;   ///< on grid_, for bearings the laser does not see (made when needed)
  std::vector<uint8_t> seen_;
  std::vector<float> clean_;            ///< the latest scan, REP 117-clean (rl2::sanitizeScan)
  bool rear_unseen_ = false;
  // the last command and the speed bound it was given at (ControlContext::v_bound)
  bool have_last_ = false;
  double last_t_ = 0.0, last_v_ = 0.0, last_bound_ = 0.0;
};

/// The settings a controller's filters actually run with: `s` with the robot's radius and
/// accelerations in every filter and the crowd shield's candidates within `actor`'s limits.
ControllerSettings effectiveSettings(ControllerSettings s, const PolicyNetworkSettings& actor);

}  // namespace rl2
