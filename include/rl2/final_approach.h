/// @file final_approach.h
/// @brief The RL actor's last metre and a half: a geometric rule for goals close by.
///
/// Sub-goals are normally 3 m ahead on the path (the navigator's subgoal_lookahead), which
/// is what the actor was trained on. Only the end of the path (the goal, or a recovery
/// point) comes closer, and there the trained actor has a blind spot: a goal beside or
/// behind it at under a metre (after passing it 0.5-1 m aside) makes it creep forward at
/// ~0.05 m/s without turning - "frozen" 0.6-1 m from the goal in an empty supermarket (4 of
/// 10 episodes with 0 pedestrians: `python -m rl2.eval.bench --methods rl --scenarios
/// supermarket --pedestrians 0 --episodes 10`), or orbiting it until a recovery turns it.
///
/// Within `radius` of the goal (robot frame):
/// - a goal more than `turn_bearing` off the heading is turned to in place at `turn_rate`
///   (driving on would only carry the robot past it);
/// - otherwise the actor's speed is kept (it still slows for what it sees), capped so the
///   goal lies on an arc the robot can turn (v <= arc_margin * w_max * R, R = d^2 / (2|y|):
///   the circle through the robot, tangent to its heading, through the goal), and the turn
///   rate is that arc's (w = v * 2 y / d^2): the robot drives onto the goal, not past it.
#pragma once

#include <utility>

namespace rl2 {

struct FinalApproachSettings {
  double radius = 1.5;        ///< [m] the rule acts on goals closer than this (half the 3 m sub-goal lookahead)
  double turn_bearing = 1.0;  ///< [rad] goals further off the heading are turned to in place
  double turn_rate = 1.0;     ///< [rad/s] rate of that turn
  double w_max = 1.0;         ///< [rad/s] the robot's (the actor's) turn-rate limit
  double arc_margin = 0.8;    ///< the speed cap uses this fraction of w_max

  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

class FinalApproach {
 public:
  explicit FinalApproach(const FinalApproachSettings& settings = FinalApproachSettings());
  const FinalApproachSettings& settings() const { return s_; }

  /// The actor's (v, w) [m/s, rad/s] and the goal (x, y) in the robot frame [m] -> the command.
  std::pair<double, double> filter(double v, double w, double goal_x, double goal_y) const;

 private:
  FinalApproachSettings s_;
};

}  // namespace rl2
