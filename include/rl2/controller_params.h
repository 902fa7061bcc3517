/// @file controller_params.h
/// @brief The RL controller's parameters by name (the LocalPlanner nodelet's ~params), read
/// through any key-value source: ROS's parameter server in the nodelet, a dict in Python
/// (rl2._core.controller_params), so that one function maps names to settings and every
/// default stays in the settings structs.
///
/// Names [unit] -> field: model-independent robot description robot_radius [m],
/// max_vel_x / min_vel_x [m/s], max_vel_theta [rad/s], acc_lim_x [m/s^2], acc_lim_theta
/// [rad/s^2] -> ControllerSettings::robot; final_approach; static_guard, static_guard_margin
/// [m], static_guard_period [s], static_guard_scan_alignment; scan_guard; doubtful_scan_guard; crowd_shield, crowd_shield_horizon [s], crowd_shield_veto_horizon [s],
/// crowd_shield_margin [m], crowd_shield_spread_rate [m/s], crowd_shield_people_radius [m], crowd_shield_robot_regard,
/// crowd_shield_heading_spread [rad], crowd_shield_people_interact, crowd_shield_intent (speed | heading; routes needs the
/// scene's routes, which only the in-process benchmark has, and is refused),
/// crowd_shield_shallow_contact_first, crowd_shield_passive_safety, crowd_shield_fit_bodies, crowd_shield_step [s];
/// max_latency [s]; unseen_from_map, rear_half_angle [rad] (a laser short of 360 degrees).
#pragma once

#include <string>
#include <vector>

#include "rl2/controller.h"
#include "rl2/param_reader.h"

namespace rl2 {

struct ControllerParams {
  ControllerSettings settings;
  bool final_approach = true;  ///< the actor's rule for goals close by (RlPlanner::fromFile)
};

/// The parameters over the settings' defaults. Throws std::invalid_argument naming the
/// parameter for a bad value.
ControllerParams controllerParams(const ParamReader& params);

/// Every name controllerParams reads (for a node to warn about unknown ones, and tests).
const std::vector<std::string>& controllerParamNames();

}  // namespace rl2
