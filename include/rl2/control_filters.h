/// @file control_filters.h
/// @brief The command filters of the RL controller (rl2/command_filter.h), each a thin
/// adapter of a ROS-free component, in the order the controller runs them:
/// final approach (rl2/final_approach.h) -> scan guard (rl2/scan_guard.h, off by default)
/// -> crowd shield (rl2/crowd_shield.h, off by default) -> static guard (rl2/static_guard.h).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rl2/command_filter.h"
#include "rl2/crowd_shield.h"
#include "rl2/final_approach.h"
#include "rl2/scan_alignment.h"
#include "rl2/scan_guard.h"
#include "rl2/static_guard.h"

namespace rl2 {

/// Goals closer than the rule's radius: driven onto geometrically (the goal read as the
/// network reads it, float32, so the command does not depend on the caller's precision).
class FinalApproachFilter : public CommandFilter {
 public:
  explicit FinalApproachFilter(const FinalApproachSettings& s) : rule_(s) {}
  const char* name() const override { return "final_approach"; }
  FilterStep apply(const ControlContext& c, double v, double w) override;

 private:
  FinalApproach rule_;
};

/// The stopping-distance check against the latest scan (people included).
class ScanGuardFilter : public CommandFilter {
 public:
  /// only_when_doubtful: it acts only on a ControlInput::localization_doubtful cycle (and
  /// passes every other command on), named "doubtful_scan_guard".
  explicit ScanGuardFilter(const ScanGuardSettings& s, bool only_when_doubtful = false)
      : guard_(s), only_when_doubtful_(only_when_doubtful) {}
  const char* name() const override { return only_when_doubtful_ ? "doubtful_scan_guard" : "scan_guard"; }
  FilterStep apply(const ControlContext& c, double v, double w) override;

 private:
  ScanGuard guard_;
  bool only_when_doubtful_;
};

/// The crowd-prediction shield: people tracked in every scan (observe, from the lidar's
/// pose), the command rolled forward among them. Needs the map (setMap).
class CrowdShieldFilter : public CommandFilter {
 public:
  /// The people a privileged evaluation hands the shield instead of the tracker's: called
  /// with the time, the robot's pose as given and as the scan's alignment to the map puts
  /// it; sets the people (as CrowdPredictor::predict takes them) and the pose to roll from.
  using PeopleSource = std::function<void(double t, const Pose2D& given, const Pose2D& aligned,
                                          std::vector<Pedestrian>* people, Pose2D* pose)>;

  CrowdShieldFilter(const CrowdShieldSettings& s, const CrowdSettings& crowd, const DiffDriveSettings& robot, double dt);
  const char* name() const override { return "crowd_shield"; }
  void setMap(const std::shared_ptr<const OccupancyGrid>& grid) override;
  bool ready(std::string* why) const override;
  void observe(const ControlInput& in) override;
  FilterStep apply(const ControlContext& c, double v, double w) override;
  void reset() override;

  void setRoutes(std::vector<Flow> flows);
  void setPeopleSource(PeopleSource source) { source_ = std::move(source); }
  const CrowdShield* shield() const { return shield_.get(); }

 private:
  CrowdShieldSettings s_;
  CrowdSettings crowd_;
  DiffDriveSettings robot_;
  double dt_;
  std::unique_ptr<CrowdShield> shield_;
  std::vector<Flow> routes_;
  PeopleSource source_;
  double observed_t_ = -1e300;  ///< the last scan the tracker took (a command for another time is not shielded)
  std::string observe_error_;   ///< why the last scan was not tracked ("" if it was)
};

/// The static-map guard (needs the map: setMap), at the pose where the command acts.
class StaticGuardFilter : public CommandFilter {
 public:
  explicit StaticGuardFilter(const StaticGuardSettings& s) : s_(s) { s_.validate(); }
  const char* name() const override { return "static_guard"; }
  void setMap(const std::shared_ptr<const OccupancyGrid>& grid) override;
  bool ready(std::string* why) const override;
  FilterStep apply(const ControlContext& c, double v, double w) override;
  const StaticGuard* guard() const { return guard_.get(); }

 private:
  StaticGuardSettings s_;
  std::unique_ptr<StaticGuard> guard_;
  std::unique_ptr<ScanAlignment> align_;  ///< with s_.scan_alignment
};

}  // namespace rl2
