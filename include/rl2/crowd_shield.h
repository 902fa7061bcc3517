/// @file crowd_shield.h
/// @brief A crowd-prediction shield under the RL actor (ROS-free): the actor's command stands
/// unless, rolled forward among the people the lidar shows, it would touch someone; then the
/// best of a small set of reachable commands goes out instead.
///
/// Each control cycle the scan goes to a PeopleTracker (people_tracker.h: scan points the
/// static map does not explain, grouped into bodies, tracked for their velocity). The actor's
/// command, held for `horizon` seconds, is rolled forward with a CrowdPredictor
/// (crowd_prediction.h): the tracked people within `people_radius` react to the robot and to
/// each other with the crowd's social force (minding the robot `robot_regard` times as much as
/// the crowd model says) and, by `intent`, walk on as they walk, speed up
/// along their heading to at least `route_prior.preferred_speed`, or follow a known route
/// (with `heading_spread`, also with every heading turned by +- that angle: each step's gap is
/// the least of the three rollouts). If
/// the command's least predicted gap is above `margin` it goes out unchanged; otherwise every
/// command of a v_samples x w_samples grid reachable within `window` seconds is rolled the same
/// way and ranked (rankRollouts): those that touch nothing first, by progress toward the
/// sub-goal plus clearance_weight x their least gap (counted up to clearance_margin); those that
/// do below, a later contact above an earlier one (and, with shallow_contact_first, at the same
/// step a shallower one above a deeper one). The best goes out.
///
/// The ROS LocalPlanner nodelet (~crowd_shield) and rl2.nav.crowd_shield.CrowdShield (the
/// in-process benchmark) both drive this class.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "rl2/crowd.h"
#include "rl2/crowd_prediction.h"
#include "rl2/diff_drive.h"
#include "rl2/occupancy_grid.h"
#include "rl2/people_tracker.h"
#include "rl2/pose2d.h"

namespace rl2 {

/// Where the shield assumes a tracked person goes.
enum class PersonIntent {
  kHeading = 0,  ///< on along its heading at its speed (standing people stand)
  kSpeed = 1,    ///< on along its heading at max(its speed, route_prior.preferred_speed)
  kRoutes = 2,   ///< a known route (setRoutes) when it walks along one (RoutePrior), else on as it walks
};

/// Parses "heading" / "speed" / "routes"; throws std::invalid_argument for anything else.
PersonIntent personIntentFrom(const std::string& name);
const char* personIntentName(PersonIntent intent);

/// The candidate commands and how they are ranked.
struct ShieldRanking {
  double window = 0.3;            ///< [s] candidates: commands reachable from the measured (v, w) in this time
  int v_samples = 5;              ///< speeds in the window (>= 1)
  int w_samples = 7;              ///< turn rates in the window (>= 1)
  double max_v = 1.0;             ///< [m/s] candidates' speed range is [0, max_v] (the actor's limits)
  double max_w = 1.0;             ///< [rad/s] and turn rate range [-max_w, max_w]
  double acc_v = 1.0;             ///< [m/s^2] the robot's accelerations, for the window
  double acc_w = 3.0;             ///< [rad/s^2]
  double clearance_margin = 0.5;  ///< [m] clearance counts in the score up to this
  double clearance_weight = 4.0;  ///< score per metre of clearance
  /// Among rollouts that first touch someone at the same step, the shallower contact (the
  /// larger least gap) ranks higher; false (the default): they tie, and the first, the actor's
  /// own command, wins. Off by default: on 700 paired corridor episodes it changed nothing
  /// beyond noise (README, "Crowd shield: same-step contacts").
  bool shallow_contact_first = false;
  /// Passive safety (Fraichard's: if a contact happens, the robot is not the one moving into
  /// it): only the contacts the robot's own move makes (rolloutClearance's `pushed`) count as
  /// contacts in the ranking; a rollout in which people walk into a robot that brakes, stands
  /// or moves out of their way ranks among those that touch nothing, its negative least gap
  /// counted in its clearance. The candidates then also include braking to a stop (v = 0 at
  /// each of the window's turn rates). false (the default): every predicted contact counts.
  bool passive_safety = false;
  void validate() const;          ///< throws std::invalid_argument naming the bad field
};

struct CrowdShieldSettings {
  /// [s] how far commands are rolled forward (in steps of the predictor's dt). 2 s, chosen on
  /// validation seeds (docs/studies/shield_horizon.md): among recorded people, who do not mind
  /// the robot, it raised rl2's success on all six ETH/UCY replays (434 -> 488 of 600) and cut its
  /// robot-at-fault contacts (63 -> 40); among simulated people it cost the corridor (randomized
  /// 74 -> 62 of 160; the default crowd 179 -> 167 of 200, measured after the choice). 1 s before.
  double horizon = 2.0;
  /// [s] the actor's command is judged by its least predicted gap over its first veto_horizon
  /// seconds only (a contact later does not veto it); the replacement is still ranked over the
  /// whole horizon. 0 (the default): the whole horizon. At most horizon.
  double veto_horizon = 0.0;
  double margin = 0.0;            ///< [m] the actor's command stands while its least predicted gap exceeds this
  /// [m/s] every predicted gap to a person is cut by this per second ahead (each person's body
  /// grown by it: a prediction's error grows with time; the walls' gaps stay as they are), for
  /// the veto and the ranking alike. A preference, not a wall: when no candidate keeps clear of
  /// the grown people, the shield decides as without it (the actor's command stands if it
  /// touches no one as predicted, else the best as predicted). 0 (the default): as predicted.
  double spread_rate = 0.0;
  double people_radius = 6.0;     ///< [m] tracked people farther than this from the robot take no part
  /// How much the predicted people mind the robot, as a fraction of the crowd model's
  /// robot_weight: 1 as the model says, 0 (the default) not at all (they walk on as if it were not
  /// there). Chosen on validation seeds (docs/studies/replay_benchmark.md): among recorded people
  /// who do not mind the robot 0 raised rl2's success on all six ETH/UCY replays (by 5-15 points)
  /// and halved its robot-at-fault contacts; in the simulator's own crowd, which does mind it, it
  /// changed nothing measurable (corridor 86 vs 85 % over 200 seeds). 0.5, chosen before on the
  /// table's own seeds, assumed people give way; a robot must not count on it.
  double robot_regard = 0.0;
  /// [rad] the people's headings are also tried turned by +- this (all of them together, their
  /// intents too); a rollout's gap each step is the least over the three (three times the
  /// prediction's work); 0 (the default): only as tracked.
  double heading_spread = 0.0;
  /// Whether the predicted people push and avoid each other with the crowd model's forces
  /// (CrowdSettings::people_interact); false (the default): each walks on minding only the robot
  /// and the walls (constant velocity among themselves). With intent kHeading that predicts
  /// recorded people 1.2 s ahead better than the crowd model (and than kSpeed) on all six ETH/UCY
  /// scenes, and lost nothing in simulated crowds on validation seeds
  /// (docs/studies/predictor_real_people.md); true and kSpeed: the simulator's own crowd.
  bool people_interact = false;
  PersonIntent intent = PersonIntent::kHeading;
  RoutePrior route_prior;         ///< intents kSpeed (its preferred_speed) and kRoutes
  ShieldRanking ranking;
  PeopleTrackerSettings tracker;
  void validate() const;          ///< throws std::invalid_argument naming the bad field
};

/// One cycle's outcome.
struct ShieldDecision {
  double v = 0.0, w = 0.0;  ///< the command that goes out
  bool vetoed = false;      ///< the actor's command was replaced
  double gap = 0.0;         ///< [m] the actor's command's least predicted gap (with spread_rate, cut by it)
};

/// v_samples x w_samples commands (v outer, w inner) reachable from (v0, w0) within
/// `window` seconds, clipped to [0, max_v] x [-max_w, max_w] (a measured velocity beyond a
/// limit gives commands at the limit), then with passive_safety w_samples braking ones
/// (v = 0 at the same turn rates); row-major [n, 2].
std::vector<double> candidateCommands(const ShieldRanking& r, double v0, double w0);

/// Scores of rollouts (clearance [n, steps] row-major, end points ex, ey [n]) from `pose`
/// toward `goal`: progress toward it plus clearance_weight x the least gap (up to
/// clearance_margin) for those with no contact; those with one score -1000 + the step of
/// their first contact (+ 0.5 x max(least gap, -1 m) with shallow_contact_first, which orders
/// same-step contacts and never outranks a later one). A contact is a gap <= 0, or with
/// passive_safety a step the robot pushed into (`pushed` [n, steps], rolloutClearance's; then
/// required: std::invalid_argument without it).
std::vector<double> rankRollouts(const ShieldRanking& r, const Pose2D& pose, double goal_x, double goal_y,
                                 const double* clearance, int n, int steps, const double* ex, const double* ey,
                                 const unsigned char* pushed = nullptr);

class CrowdShield {
 public:
  /// The crowd model and robot kinematics assumed (the simulator's by default) and the
  /// prediction step dt [s]. Throws std::invalid_argument for a null map or bad settings.
  CrowdShield(std::shared_ptr<const OccupancyGrid> grid, const CrowdShieldSettings& settings,
              const CrowdSettings& crowd, const DiffDriveSettings& robot, double dt);

  /// Forgets every track (the cycle counters stay).
  void reset();

  /// The scene's pedestrian routes; only intent kRoutes uses them. Throws
  /// std::invalid_argument for an invalid flow.
  void setRoutes(std::vector<Flow> flows);

  /// One scan at time t [s] from the robot's pose estimate (map frame); see PeopleTracker::update.
  /// `pose` is the scan's origin (the lidar's pose). A filter call for the same t moves the
  /// robot by the tracker's alignment of that pose to the map (PeopleTracker::alignedPose), so
  /// that it stands where the scan says among the people and walls.
  void observe(double t, const Pose2D& pose, const float* ranges, size_t n, double angle_min, double angle_increment,
               double range_min, double range_max);

  /// The tracked people within people_radius of `pose` at time t, as the prediction takes
  /// them (an intent by `intent`).
  std::vector<Pedestrian> people(double t, const Pose2D& pose) const;

  /// The shield on the actor's command (v_cmd, w_cmd) with the robot at `robot` (map-frame
  /// pose estimate, measured v, w) and sub-goal (goal_x, goal_y) in the map frame, among the
  /// tracked people at time t. Throws std::invalid_argument on non-finite input.
  ShieldDecision filter(double t, const RobotState& robot, double goal_x, double goal_y, double v_cmd, double w_cmd);
  /// Where filter(t, ...) puts a robot given at `pose`: moved by the tracker's alignment of
  /// the scan observed at t to the map (unchanged when no scan was observed at t).
  Pose2D alignedRobot(double t, const Pose2D& pose) const;
  /// The same among `people` given as the prediction takes them (e.g. an evaluation's
  /// privileged ones), not the tracker's.
  ShieldDecision filterAmong(const std::vector<Pedestrian>& people, const RobotState& robot, double goal_x,
                             double goal_y, double v_cmd, double w_cmd);

  const PeopleTracker& tracker() const { return tracker_; }
  const CrowdPredictor& predictor() const { return predictor_; }
  const CrowdShieldSettings& settings() const { return s_; }
  int steps() const { return steps_; }
  int vetoSteps() const { return veto_steps_; }  ///< of them, those the actor's command is judged over
  int64_t cycles() const { return cycles_; }  ///< filter calls so far
  int64_t vetoes() const { return vetoes_; }  ///< of them, those that replaced the actor's command

 private:
  CrowdShieldSettings s_;
  PeopleTracker tracker_;
  CrowdPredictor predictor_;
  int steps_;
  int veto_steps_;
  double dt_;  ///< [s] the prediction's step
  int64_t cycles_ = 0, vetoes_ = 0;
  double observed_t_ = -1e300;  ///< the last scan's time and pose estimate
  Pose2D observed_;
};

}  // namespace rl2
