#include "rl2/controller_params.h"

#include <cmath>
#include <stdexcept>

namespace rl2 {

const std::vector<std::string>& controllerParamNames() {
  static const std::vector<std::string> names{
      "robot_radius", "max_vel_x", "min_vel_x", "max_vel_theta", "acc_lim_x", "acc_lim_theta", "final_approach",
      "static_guard", "static_guard_margin", "static_guard_period", "static_guard_scan_alignment", "scan_guard", "doubtful_scan_guard", "crowd_shield",
      "crowd_shield_horizon", "crowd_shield_veto_horizon", "crowd_shield_margin", "crowd_shield_spread_rate", "crowd_shield_people_radius", "crowd_shield_robot_regard",
      "crowd_shield_heading_spread", "crowd_shield_people_interact", "crowd_shield_intent", "crowd_shield_shallow_contact_first",
      "crowd_shield_passive_safety",
      "crowd_shield_fit_bodies", "crowd_shield_step", "max_latency", "unseen_from_map", "rear_half_angle"};
  return names;
}

ControllerParams controllerParams(const ParamReader& p) {
  ControllerParams out;
  ControllerSettings& s = out.settings;
  auto number = [&](const char* name, double* field) {
    p.get(name, field);
    if (!std::isfinite(*field)) throw std::invalid_argument("parameter " + p.qualified(name) + " must be finite");
  };
  number("robot_radius", &s.robot.radius);
  number("max_vel_x", &s.robot.v_max);
  number("min_vel_x", &s.robot.v_min);
  number("max_vel_theta", &s.robot.w_max);
  number("acc_lim_x", &s.robot.acc_v);
  number("acc_lim_theta", &s.robot.acc_w);
  p.get("final_approach", &out.final_approach);
  p.get("static_guard", &s.static_guard);
  number("static_guard_margin", &s.guard.margin);
  number("static_guard_period", &s.guard.period);
  p.get("static_guard_scan_alignment", &s.guard.scan_alignment);
  p.get("scan_guard", &s.scan_guard);
  p.get("doubtful_scan_guard", &s.doubtful_scan_guard);
  p.get("crowd_shield", &s.crowd_shield);
  CrowdShieldSettings& cs = s.shield;
  number("crowd_shield_horizon", &cs.horizon);
  number("crowd_shield_veto_horizon", &cs.veto_horizon);
  number("crowd_shield_margin", &cs.margin);
  number("crowd_shield_spread_rate", &cs.spread_rate);
  number("crowd_shield_people_radius", &cs.people_radius);
  number("crowd_shield_robot_regard", &cs.robot_regard);
  number("crowd_shield_heading_spread", &cs.heading_spread);
  p.get("crowd_shield_people_interact", &cs.people_interact);
  std::string intent = personIntentName(cs.intent);
  p.get("crowd_shield_intent", &intent);
  try {
    cs.intent = personIntentFrom(intent);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("parameter " + p.qualified("crowd_shield_intent") + ": " + e.what());
  }
  if (cs.intent == PersonIntent::kRoutes) {
    throw std::invalid_argument("parameter " + p.qualified("crowd_shield_intent") +
                                " = routes needs the scene's pedestrian routes, which a robot does not have: use "
                                "speed or heading");
  }
  p.get("crowd_shield_shallow_contact_first", &cs.ranking.shallow_contact_first);
  p.get("crowd_shield_passive_safety", &cs.ranking.passive_safety);
  p.get("crowd_shield_fit_bodies", &cs.tracker.fit_bodies);
  number("crowd_shield_step", &s.shield_step);
  number("max_latency", &s.max_latency);
  p.get("unseen_from_map", &s.unseen_from_map);
  number("rear_half_angle", &s.rear_half_angle);
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("local planner parameters: ") + e.what());
  }
  return out;
}

}  // namespace rl2
