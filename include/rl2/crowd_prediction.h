/// @file crowd_prediction.h
/// @brief What-if rollouts of one robot among people who react to it: the least gap to people
/// and walls under candidate command sequences, each on its own copy of a social-force crowd.
///
/// `rolloutClearance` is the loop both users share: World::predictClearance (world_prediction.h,
/// privileged: the simulator's own crowd) and CrowdPredictor (what a robot can do: the people
/// it tracked with its lidar, rl2::PeopleTracker, each walking on as it was walking).
#pragma once

#include <memory>
#include <vector>

#include "rl2/crowd.h"
#include "rl2/diff_drive.h"
#include "rl2/distance_field.h"
#include "rl2/occupancy_grid.h"
#include "rl2/ray_caster.h"

namespace rl2 {

/// Rolls `n_candidates` command sequences of `steps` steps of `dt` each from robot state
/// `start`, each on its own copy of `base`. The robot moves through `robot`'s kinematics
/// (sanitized commands, acceleration limits, no slip); a move that deepens the least gap below
/// zero is refused (its turn kept), as World::step refuses a move into contact. `agents` are
/// the agents the crowd reacts to, agents[self] is this robot (overwritten each step), the
/// others stand still. Walls: the gap is df.at(x, y) - resolution / 2 - radius (World::wallGap).
///   cmds:      [n_candidates, steps, 2] (v [m/s], w [rad/s]) per step
///   clearance: out [n_candidates, steps] the least gap [m] to any person or wall in each step,
///              after the robot's move (the attempted one, when refused) and after the people's
///   poses:     out [n_candidates, steps, 3] (may be null)
///   pushed:    out [n_candidates, steps] (may be null) 1 where the robot's own move that step went
///              into contact, deeper (the refused move: the robot's doing), else 0 (also where people
///              walked into a robot that stood, or it moved out of an overlap)
///   people_clearance: out [n_candidates, steps] (may be null) the same least gap to the people
///              alone (the walls left out; +infinity with nobody there)
void rolloutClearance(const Crowd& base, const DistanceField& df, const DiffDriveSettings& robot, double dt,
                      const RobotState& start, std::vector<Agent> agents, int self, const double* cmds,
                      int n_candidates, int steps, double* clearance, double* poses,
                      unsigned char* pushed = nullptr, double* people_clearance = nullptr);

/// Where the robot assumes people go when it knows the routes they walk (a scene's pedestrian
/// flows, a map prior like the map itself): someone walking at least `min_speed` whose heading
/// is within `max_angle` of a route's direction where it is (Crowd::likeliestRoute) walks that
/// route at max(its speed, `preferred_speed`): people slowed by the crowd speed up again.
struct RoutePrior {
  double min_speed = 0.3;         ///< [m/s] slower people walk on as they walk (no route guessed)
  double max_angle = 0.785;       ///< [rad] largest angle between heading and route
  double preferred_speed = 1.15;  ///< [m/s] the speed people are assumed to want (the crowd's mean)

  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

/// Predicts for a robot that sees people but not their plans: the static map, the crowd model
/// assumed for them (the simulator's CrowdSettings by default) and the robot's kinematics.
class CrowdPredictor {
 public:
  /// Throws std::invalid_argument for invalid settings or dt <= 0.
  CrowdPredictor(std::shared_ptr<const OccupancyGrid> grid, const CrowdSettings& crowd,
                 const DiffDriveSettings& robot, double dt);

  /// people: x, y, vx, vy, radius each (map frame), and an intent (hx, hy at v0 > 0) where one
  /// is known; without one a person walks a known route (setRoutes) or on as it walks. See
  /// rolloutClearance for cmds / clearance / poses / pushed. Throws std::invalid_argument on bad
  /// people, a non-finite robot state or non-positive sizes.
  void predict(const RobotState& robot, const std::vector<Pedestrian>& people, const double* cmds, int n_candidates,
               int steps, double* clearance, double* poses = nullptr, unsigned char* pushed = nullptr,
               double* people_clearance = nullptr) const;

  /// The people alone rolled forward `steps` steps of dt (no robot among them: recorded people,
  /// to score the prediction against what they did), each as predict() would take it.
  ///   positions: out [steps, P, 2] (x, y) [m] after each step, in the order given
  /// Throws std::invalid_argument on bad people or steps <= 0.
  void predictPeople(const std::vector<Pedestrian>& people, int steps, double* positions) const;

  /// Known routes (see RoutePrior): people without an intent of their own are matched to them
  /// from then on. Throws std::invalid_argument for an invalid flow or prior; no flows: none.
  void setRoutes(std::vector<Flow> flows, const RoutePrior& prior);
  /// The people as predict() takes them: their flow, target, direction and v0 as guessed (the
  /// caller's flow fields are ignored; people with no route or intent get kNoFlow).
  std::vector<Pedestrian> withIntent(const std::vector<Pedestrian>& people) const;

  double dt() const { return dt_; }
  const DistanceField& distanceField() const { return df_; }

  // The routes' crowd refers to df_ and caster_: not copyable or movable.
  CrowdPredictor(const CrowdPredictor&) = delete;
  CrowdPredictor& operator=(const CrowdPredictor&) = delete;

 private:
  std::shared_ptr<const OccupancyGrid> grid_;
  DistanceField df_;
  RayCaster caster_;
  CrowdSettings crowd_;
  DiffDriveSettings robot_;
  double dt_;
  std::unique_ptr<const Crowd> routes_;  ///< the known routes' navigation fields (no people); null: none
  RoutePrior prior_;
};

}  // namespace rl2
