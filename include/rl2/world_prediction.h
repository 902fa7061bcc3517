/// @file world_prediction.h
/// @brief What-if rollouts of a World: how close one robot would come to people and walls
/// under candidate command sequences, with the crowd reacting to it as the World's own
/// social-force model would (privileged: for reference planners and analysis, not for a
/// robot, which cannot see the simulator's state).
#pragma once

#include "rl2/world.h"

namespace rl2 {

/// Rolls `n_candidates` command sequences of `steps` World steps each from the World's
/// current state, each on its own copy of the crowd, with robot `robot` driven through the
/// World's kinematics (sanitized commands, acceleration limits, no wheel slip) and the other
/// robots held where they are. A move that deepens the least gap below zero is refused (its turn kept), as World::step
/// refuses a move into contact.
///   cmds:      [n_candidates, steps, 2] (v [m/s], w [rad/s]) per step
///   clearance: out [n_candidates, steps] the least gap [m] between the robot's disc and any
///              person's or the static map in each step: after the robot's move (the attempted
///              one, when refused) and after the people's (<= 0: contact, as World reports it)
///   poses:     out [n_candidates, steps, 3] the robot's pose after each step (may be null)
///   people_radius: > 0: only the people within this distance [m] of the robot now take part
///              (faster; exact while nobody farther away can come within the crowd's interaction
///              cutoff of them or the robot within the rollout); 0: everybody
/// The World itself is not changed. Throws std::invalid_argument on a bad robot index,
/// non-positive sizes or a negative radius.
void predictClearance(const World& world, int robot, const double* cmds, int n_candidates, int steps,
                      double* clearance, double* poses, double people_radius = 0.0);

}  // namespace rl2
