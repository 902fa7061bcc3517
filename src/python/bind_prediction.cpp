// Bindings: people tracking from the lidar and crowd prediction from what was tracked.
#include <memory>

#include "bindings.h"
#include "rl2/crowd_prediction.h"
#include "rl2/crowd_shield.h"
#include "rl2/people_tracker.h"
#include "rl2/world.h"

namespace {

using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using FArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/// Checks a scan's ranges (1-D) and pose, then calls fn(pose, ranges, n) with the core's bad-input
/// errors as ValueError: the tracker's update and the shield's observe.
template <typename Fn>
void withScan(const py::sequence& pose, const FArray& ranges, Fn&& fn) {
  if (ranges.ndim() != 1) throw py::value_error("ranges must be a 1-D array");
  const rl2::Pose2D p = poseFrom(pose);
  valueErrors([&] { fn(p, ranges.data(), static_cast<size_t>(ranges.size())); });
}

py::tuple predict(const rl2::CrowdPredictor& cp, const py::sequence& pose, double v, double w, const DArray& people,
                  const DArray& cmds) {
  if (cmds.ndim() != 3 || cmds.shape(2) != 2 || cmds.shape(0) < 1 || cmds.shape(1) < 1) {
    throw py::value_error("cmds must be a [C, K, 2] array of (v, w) per candidate and step (C, K >= 1)");
  }
  rl2::RobotState st;
  st.pose = poseFrom(pose);
  st.v = v;
  st.w = w;
  const auto ppl = peopleFrom(people);
  const int c = static_cast<int>(cmds.shape(0)), k = static_cast<int>(cmds.shape(1));
  py::array_t<double> clear({static_cast<py::ssize_t>(c), static_cast<py::ssize_t>(k)});
  py::array_t<double> poses({static_cast<py::ssize_t>(c), static_cast<py::ssize_t>(k), py::ssize_t{3}});
  const double* in = cmds.data();
  double* oc = clear.mutable_data();
  double* op = poses.mutable_data();
  valueErrors([&] {
    py::gil_scoped_release release;
    cp.predict(st, ppl, in, c, k, oc, op);
  });
  return py::make_tuple(clear, poses);
}

py::array_t<double> tracksArray(const rl2::PeopleTracker& t) {
  const auto& tr = t.tracks();
  py::array_t<double> out({static_cast<py::ssize_t>(tr.size()), py::ssize_t{7}});
  auto o = out.mutable_unchecked<2>();
  for (size_t i = 0; i < tr.size(); ++i) {
    o(i, 0) = tr[i].id;
    o(i, 1) = tr[i].x;
    o(i, 2) = tr[i].y;
    o(i, 3) = tr[i].vx;
    o(i, 4) = tr[i].vy;
    o(i, 5) = tr[i].stamp;
    o(i, 6) = tr[i].hits;
  }
  return out;
}

py::array_t<double> peopleArray(const rl2::PeopleTracker& t, double at) {
  const auto ppl = t.people(at);
  py::array_t<double> out({static_cast<py::ssize_t>(ppl.size()), py::ssize_t{5}});
  auto o = out.mutable_unchecked<2>();
  for (size_t i = 0; i < ppl.size(); ++i) {
    o(i, 0) = ppl[i].x;
    o(i, 1) = ppl[i].y;
    o(i, 2) = ppl[i].vx;
    o(i, 3) = ppl[i].vy;
    o(i, 4) = ppl[i].radius;
  }
  return out;
}

py::array_t<double> pedestriansArray(const std::vector<rl2::Pedestrian>& ppl) {
  // (x, y, vx, vy, radius, ivx, ivy): the intended velocity is 0 for people with none
  py::array_t<double> out({static_cast<py::ssize_t>(ppl.size()), py::ssize_t{7}});
  auto o = out.mutable_unchecked<2>();
  for (size_t i = 0; i < ppl.size(); ++i) {
    const auto& p = ppl[i];
    const bool intent = p.v0 > 0.0;
    o(i, 0) = p.x;
    o(i, 1) = p.y;
    o(i, 2) = p.vx;
    o(i, 3) = p.vy;
    o(i, 4) = p.radius;
    o(i, 5) = intent ? p.hx * p.v0 : 0.0;
    o(i, 6) = intent ? p.hy * p.v0 : 0.0;
  }
  return out;
}

rl2::RobotState robotFrom(const py::sequence& pose, double v, double w) {
  rl2::RobotState st;
  st.pose = poseFrom(pose);
  st.v = v;
  st.w = w;
  return st;
}

std::pair<double, double> goalFrom(const py::sequence& g) {
  if (py::len(g) != 2) throw py::value_error("subgoal must be (x, y)");
  return {g[0].cast<double>(), g[1].cast<double>()};
}

py::tuple decisionTuple(const rl2::ShieldDecision& d) { return py::make_tuple(d.v, d.w, d.vetoed, d.gap); }

}  // namespace

std::vector<rl2::Pedestrian> peopleFrom(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 2 || (a.shape(1) != 5 && a.shape(1) != 7))
    throw py::value_error("people must be a [P, 5] array of (x, y, vx, vy, radius) or [P, 7] with an intended "
                          "velocity (ivx, ivy)");
  auto r = a.unchecked<2>();
  std::vector<rl2::Pedestrian> out(static_cast<size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    out[i].x = r(i, 0);
    out[i].y = r(i, 1);
    out[i].vx = r(i, 2);
    out[i].vy = r(i, 3);
    out[i].radius = r(i, 4);
    out[i].v0 = 0.0;  // no intent: walks on as walking
    if (a.shape(1) == 7) {
      out[i].hx = r(i, 5);
      out[i].hy = r(i, 6);
      out[i].v0 = std::hypot(r(i, 5), r(i, 6));
    }
  }
  return out;
}

void bindPrediction(py::module_& m) {
  py::class_<rl2::RoutePrior>(m, "RoutePrior",
                              "How people without an intent of their own are matched to known routes "
                              "(rl2/crowd_prediction.h)")
      .def(py::init<>())
      .def_readwrite("min_speed", &rl2::RoutePrior::min_speed, "[m/s] slower people walk on as they walk")
      .def_readwrite("max_angle", &rl2::RoutePrior::max_angle, "[rad] largest angle between heading and route")
      .def_readwrite("preferred_speed", &rl2::RoutePrior::preferred_speed,
                     "[m/s] people on a route speed up to at least this")
      .def("validate", [](const rl2::RoutePrior& s) { valueErrors([&] { s.validate(); }); });

  py::class_<rl2::CrowdPredictor>(m, "CrowdPredictor",
                                  "What-if rollouts among people the robot tracked (rl2/crowd_prediction.h)")
      .def(py::init([](const rl2::OccupancyGrid& grid, const rl2::WorldSettings& settings) {
             std::unique_ptr<rl2::CrowdPredictor> p;
             valueErrors([&] {
               p = std::make_unique<rl2::CrowdPredictor>(std::make_shared<const rl2::OccupancyGrid>(grid), settings.crowd,
                                                         settings.robot, settings.dt);
             });
             return p;
           }),
           py::arg("grid"), py::arg("settings"))
      .def("predict", &predict, py::arg("pose"), py::arg("v"), py::arg("w"), py::arg("people"), py::arg("cmds"),
           "pose (x, y, yaw), the robot's (v, w), people [P, 5] (x, y, vx, vy, radius; each walks on as it was "
           "walking), cmds [C, K, 2] -> (clearance [C, K]: least gap [m] to people and the map each step, <= 0 "
           "is contact; poses [C, K, 3])")
      .def("predict_people",
           [](const rl2::CrowdPredictor& cp, const DArray& people, int steps) {
             const auto ppl = peopleFrom(people);
             if (steps < 1) throw py::value_error("steps must be >= 1");
             py::array_t<double> out({static_cast<py::ssize_t>(steps), static_cast<py::ssize_t>(ppl.size()), py::ssize_t{2}});
             double* o = out.mutable_data();
             valueErrors([&] {
               py::gil_scoped_release release;
               cp.predictPeople(ppl, steps, o);
             });
             return out;
           },
           py::arg("people"), py::arg("steps"),
           "people [P, 5] or [P, 7] as predict() takes them, rolled forward `steps` steps of dt with no robot "
           "among them -> positions [steps, P, 2]")
      .def("set_routes",
           [](rl2::CrowdPredictor& cp, std::vector<rl2::Flow> flows, const rl2::RoutePrior& prior) {
             valueErrors([&] { cp.setRoutes(std::move(flows), prior); });
           },
           py::arg("flows"), py::arg("prior") = rl2::RoutePrior{},
           "known routes ([Flow], a scene's pedestrian flows; []: none): from now on a person given without an "
           "intent who walks along one is predicted to walk it (see RoutePrior)")
      .def("routes_of",
           [](const rl2::CrowdPredictor& cp, const DArray& people) {
             const auto ppl = cp.withIntent(peopleFrom(people));
             py::array_t<double> out({static_cast<py::ssize_t>(ppl.size()), py::ssize_t{3}});
             auto o = out.mutable_unchecked<2>();
             for (size_t i = 0; i < ppl.size(); ++i) {
               o(i, 0) = ppl[i].flow;
               o(i, 1) = ppl[i].flow == rl2::Pedestrian::kNoFlow ? -1 : ppl[i].target;
               o(i, 2) = ppl[i].flow == rl2::Pedestrian::kNoFlow ? 0.0 : ppl[i].v0;
             }
             return out;
           },
           py::arg("people"),
           "people as predict() takes them -> [P, 3] (flow, target waypoint, assumed speed [m/s]); flow -1: no route")
      .def_property_readonly("dt", &rl2::CrowdPredictor::dt);

  py::class_<rl2::PeopleTrackerSettings>(m, "PeopleTrackerSettings")
      .def(py::init<>())
      .def_readwrite("static_margin", &rl2::PeopleTrackerSettings::static_margin)
      .def_readwrite("segment_gap", &rl2::PeopleTrackerSettings::segment_gap)
      .def_readwrite("max_width", &rl2::PeopleTrackerSettings::max_width)
      .def_readwrite("min_points", &rl2::PeopleTrackerSettings::min_points)
      .def_readwrite("radius", &rl2::PeopleTrackerSettings::radius)
      .def_readwrite("gate", &rl2::PeopleTrackerSettings::gate)
      .def_readwrite("alpha", &rl2::PeopleTrackerSettings::alpha)
      .def_readwrite("beta", &rl2::PeopleTrackerSettings::beta)
      .def_readwrite("max_speed", &rl2::PeopleTrackerSettings::max_speed)
      .def_readwrite("coast", &rl2::PeopleTrackerSettings::coast)
      .def_readwrite("align_yaw", &rl2::PeopleTrackerSettings::align_yaw, "[rad] largest heading correction")
      .def_readwrite("align_xy", &rl2::PeopleTrackerSettings::align_xy, "[m] largest position correction per axis")
      .def_readwrite("align_iterations", &rl2::PeopleTrackerSettings::align_iterations,
                     "Gauss-Newton steps of the scan-to-map alignment (0: off)")
      .def_readwrite("align_points", &rl2::PeopleTrackerSettings::align_points, "beams that take part")
      .def_readwrite("fit_bodies", &rl2::PeopleTrackerSettings::fit_bodies,
                     "bodies by a fixed-radius circle fit of each segment (rl2::fitBodies)")
      .def_readwrite("body_span", &rl2::PeopleTrackerSettings::body_span, "[m] one body's points lie within this")
      .def_readwrite("split_cost", &rl2::PeopleTrackerSettings::split_cost, "a body more costs this many squared range_sigma")
      .def_readwrite("range_sigma", &rl2::PeopleTrackerSettings::range_sigma, "[m] the lidar's range noise")
      .def("validate", [](const rl2::PeopleTrackerSettings& s) { valueErrors([&] { s.validate(); }); });

  py::class_<rl2::PeopleTracker>(m, "PeopleTracker", "People from the lidar and the static map (rl2/people_tracker.h)")
      .def(py::init([](const rl2::OccupancyGrid& grid, const rl2::PeopleTrackerSettings& s) {
             std::unique_ptr<rl2::PeopleTracker> t;
             valueErrors([&] { t = std::make_unique<rl2::PeopleTracker>(std::make_shared<const rl2::OccupancyGrid>(grid), s); });
             return t;
           }),
           py::arg("grid"), py::arg("settings") = rl2::PeopleTrackerSettings{})
      .def("reset", &rl2::PeopleTracker::reset)
      .def("update",
           [](rl2::PeopleTracker& t, double stamp, const py::sequence& pose, const FArray& ranges, double angle_min,
              double angle_increment, double range_min, double range_max) {
             withScan(pose, ranges, [&](const rl2::Pose2D& p, const float* r, size_t n) {
               t.update(stamp, p, r, n, angle_min, angle_increment, range_min, range_max);
             });
           },
           py::arg("t"), py::arg("pose"), py::arg("ranges"), py::arg("angle_min"), py::arg("angle_increment"),
           py::arg("range_min"), py::arg("range_max"))
      .def_property_readonly("tracks", &tracksArray, "[T, 7]: id, x, y, vx, vy, stamp, hits")
      .def("people", &peopleArray, py::arg("t"), "[P, 5] (x, y, vx, vy, radius) extrapolated to time t")
      .def_property_readonly("aligned_pose",
                             [](const rl2::PeopleTracker& t) {
                               const auto& p = t.alignedPose();
                               return py::make_tuple(p.x, p.y, p.yaw);
                             },
                             "the last scan's pose (x, y, yaw) after the alignment to the map")
      .def_property_readonly("detections", [](const rl2::PeopleTracker& t) {
        const auto& d = t.detections();
        py::array_t<double> out({static_cast<py::ssize_t>(d.size() / 2), py::ssize_t{2}});
        std::copy(d.begin(), d.end(), out.mutable_data());
        return out;
      });

  py::enum_<rl2::PersonIntent>(m, "PersonIntent", "Where the crowd shield assumes a tracked person goes")
      .value("HEADING", rl2::PersonIntent::kHeading)
      .value("SPEED", rl2::PersonIntent::kSpeed)
      .value("ROUTES", rl2::PersonIntent::kRoutes);
  m.def("person_intent", [](const std::string& name) { return valueErrors([&] { return rl2::personIntentFrom(name); }); },
        py::arg("name"), "\"heading\" / \"speed\" / \"routes\" -> PersonIntent");

  py::class_<rl2::ShieldRanking>(m, "ShieldRanking",
                                 "The crowd shield's candidate commands and their ranking (rl2/crowd_shield.h)")
      .def(py::init<>())
      .def_readwrite("window", &rl2::ShieldRanking::window, "[s] commands reachable in this time")
      .def_readwrite("v_samples", &rl2::ShieldRanking::v_samples)
      .def_readwrite("w_samples", &rl2::ShieldRanking::w_samples)
      .def_readwrite("max_v", &rl2::ShieldRanking::max_v, "[m/s]")
      .def_readwrite("max_w", &rl2::ShieldRanking::max_w, "[rad/s]")
      .def_readwrite("acc_v", &rl2::ShieldRanking::acc_v, "[m/s^2]")
      .def_readwrite("acc_w", &rl2::ShieldRanking::acc_w, "[rad/s^2]")
      .def_readwrite("clearance_margin", &rl2::ShieldRanking::clearance_margin, "[m] clearance counts up to this")
      .def_readwrite("clearance_weight", &rl2::ShieldRanking::clearance_weight, "score per metre of clearance")
      .def_readwrite("shallow_contact_first", &rl2::ShieldRanking::shallow_contact_first,
                     "rollouts first touching someone at the same step: the shallower contact ranks higher")
      .def_readwrite("passive_safety", &rl2::ShieldRanking::passive_safety,
                     "only contacts the robot's own move makes count; braking candidates added")
      .def("validate", [](const rl2::ShieldRanking& s) { valueErrors([&] { s.validate(); }); });

  m.def("candidate_commands",
        [](const rl2::ShieldRanking& r, double v0, double w0) {
          const auto c = valueErrors([&] { return rl2::candidateCommands(r, v0, w0); });
          py::array_t<double> out({static_cast<py::ssize_t>(c.size() / 2), py::ssize_t{2}});
          std::copy(c.begin(), c.end(), out.mutable_data());
          return out;
        },
        py::arg("ranking"), py::arg("v0"), py::arg("w0"),
        "[v_samples * w_samples, 2] commands (v outer, w inner) reachable from (v0, w0) within ranking.window");
  m.def("rank_rollouts",
        [](const rl2::ShieldRanking& r, const py::sequence& pose, const py::sequence& goal, const DArray& clear,
           const DArray& ex, const DArray& ey) {
          if (clear.ndim() != 2 || clear.shape(0) < 1 || clear.shape(1) < 1)
            throw py::value_error("clearance must be a [C, K] array (C, K >= 1)");
          const py::ssize_t n = clear.shape(0);
          if (ex.ndim() != 1 || ey.ndim() != 1 || ex.shape(0) != n || ey.shape(0) != n)
            throw py::value_error("ex and ey must be [C] arrays, one end point per rollout");
          const auto g = goalFrom(goal);
          const auto sc = rl2::rankRollouts(r, poseFrom(pose), g.first, g.second, clear.data(), static_cast<int>(n),
                                            static_cast<int>(clear.shape(1)), ex.data(), ey.data());
          auto out = vector1d<double>(n);
          std::copy(sc.begin(), sc.end(), out.mutable_data());
          return out;
        },
        py::arg("ranking"), py::arg("pose"), py::arg("subgoal"), py::arg("clearance"), py::arg("ex"), py::arg("ey"),
        "scores [C] of rollouts (clearance [C, K], end points ex, ey [C]): progress toward the sub-goal plus "
        "clearance_weight x least gap (up to clearance_margin), or -1000 + the step of the first contact");

  py::class_<rl2::CrowdShieldSettings>(m, "CrowdShieldSettings", "rl2/crowd_shield.h")
      .def(py::init<>())
      .def_readwrite("horizon", &rl2::CrowdShieldSettings::horizon, "[s] how far commands are rolled forward")
      .def_readwrite("veto_horizon", &rl2::CrowdShieldSettings::veto_horizon,
                     "[s] the actor's command is judged over its first this-many seconds (0: the whole horizon)")
      .def_readwrite("margin", &rl2::CrowdShieldSettings::margin,
                     "[m] the actor's command stands while its least predicted gap exceeds this")
      .def_readwrite("spread_rate", &rl2::CrowdShieldSettings::spread_rate,
                     "[m/s] every predicted gap cut by this per second ahead (0: as predicted)")
      .def_readwrite("people_radius", &rl2::CrowdShieldSettings::people_radius, "[m] farther people take no part")
      .def_readwrite("robot_regard", &rl2::CrowdShieldSettings::robot_regard,
                     "how much the predicted people mind the robot, x the crowd model's robot_weight (0..1)")
      .def_readwrite("people_interact", &rl2::CrowdShieldSettings::people_interact,
                     "the predicted people push and avoid each other (false: constant velocity among themselves)")
      .def_readwrite("heading_spread", &rl2::CrowdShieldSettings::heading_spread,
                     "[rad] the people's headings also tried turned by +- this (least gap over the three)")
      .def_readwrite("intent", &rl2::CrowdShieldSettings::intent)
      .def_readwrite("route_prior", &rl2::CrowdShieldSettings::route_prior)
      .def_readwrite("ranking", &rl2::CrowdShieldSettings::ranking)
      .def_readwrite("tracker", &rl2::CrowdShieldSettings::tracker)
      .def("validate", [](const rl2::CrowdShieldSettings& s) { valueErrors([&] { s.validate(); }); });

  py::class_<rl2::CrowdShield>(m, "CrowdShield",
                               "The crowd-prediction shield under the RL actor (rl2/crowd_shield.h)")
      .def(py::init([](const rl2::OccupancyGrid& grid, const rl2::CrowdShieldSettings& s,
                       const rl2::WorldSettings& world) {
             std::unique_ptr<rl2::CrowdShield> p;
             valueErrors([&] {
               p = std::make_unique<rl2::CrowdShield>(std::make_shared<const rl2::OccupancyGrid>(grid), s, world.crowd,
                                                      world.robot, world.dt);
             });
             return p;
           }),
           py::arg("grid"), py::arg("settings") = rl2::CrowdShieldSettings{}, py::arg("world") = rl2::WorldSettings{},
           "world: the crowd model, robot kinematics and step assumed (the simulator's by default)")
      .def("reset", &rl2::CrowdShield::reset)
      .def("set_routes",
           [](rl2::CrowdShield& c, std::vector<rl2::Flow> flows) { valueErrors([&] { c.setRoutes(std::move(flows)); }); },
           py::arg("flows"), "the scene's pedestrian routes (intent ROUTES only)")
      .def("observe",
           [](rl2::CrowdShield& c, double t, const py::sequence& pose, const FArray& ranges, double angle_min,
              double angle_increment, double range_min, double range_max) {
             withScan(pose, ranges, [&](const rl2::Pose2D& p, const float* r, size_t n) {
               c.observe(t, p, r, n, angle_min, angle_increment, range_min, range_max);
             });
           },
           py::arg("t"), py::arg("pose"), py::arg("ranges"), py::arg("angle_min"), py::arg("angle_increment"),
           py::arg("range_min"), py::arg("range_max"), "one scan at time t from the pose estimate (map frame)")
      .def("people",
           [](const rl2::CrowdShield& c, double t, const py::sequence& pose) {
             return pedestriansArray(c.people(t, poseFrom(pose)));
           },
           py::arg("t"), py::arg("pose"),
           "[P, 7] the tracked people within people_radius as predicted: x, y, vx, vy, radius, intended velocity "
           "(0, 0: none)")
      .def("filter",
           [](rl2::CrowdShield& c, double t, const py::sequence& pose, double v, double w, const py::sequence& goal,
              double v_cmd, double w_cmd) {
             const auto st = robotFrom(pose, v, w);
             const auto g = goalFrom(goal);
             return decisionTuple(valueErrors([&] { return c.filter(t, st, g.first, g.second, v_cmd, w_cmd); }));
           },
           py::arg("t"), py::arg("pose"), py::arg("v"), py::arg("w"), py::arg("subgoal"), py::arg("v_cmd"),
           py::arg("w_cmd"),
           "the actor's (v_cmd, w_cmd) with the robot at pose (map frame), measured (v, w), among the tracked "
           "people at time t -> (v, w, vetoed, the actor's command's least predicted gap [m])")
      .def("filter_among",
           [](rl2::CrowdShield& c, const DArray& people, const py::sequence& pose, double v, double w,
              const py::sequence& goal, double v_cmd, double w_cmd) {
             const auto ppl = peopleFrom(people);
             const auto st = robotFrom(pose, v, w);
             const auto g = goalFrom(goal);
             return decisionTuple(valueErrors([&] { return c.filterAmong(ppl, st, g.first, g.second, v_cmd, w_cmd); }));
           },
           py::arg("people"), py::arg("pose"), py::arg("v"), py::arg("w"), py::arg("subgoal"), py::arg("v_cmd"),
           py::arg("w_cmd"), "filter among the given people ([P, 5] or [P, 7] as CrowdPredictor.predict takes them)")
      .def_property_readonly("tracker", &rl2::CrowdShield::tracker, py::return_value_policy::reference_internal)
      .def_property_readonly("predictor", &rl2::CrowdShield::predictor, py::return_value_policy::reference_internal)
      .def_property_readonly("settings", &rl2::CrowdShield::settings)
      .def_property_readonly("steps", &rl2::CrowdShield::steps, "prediction steps per rollout")
      .def_property_readonly("cycles", &rl2::CrowdShield::cycles)
      .def_property_readonly("vetoes", &rl2::CrowdShield::vetoes);
}
