// Bindings: people tracking from the lidar and crowd prediction from what was tracked.
#include <memory>

#include "bindings.h"
#include "rl2/crowd_prediction.h"
#include "rl2/people_tracker.h"
#include "rl2/world.h"

namespace {

using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using FArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

std::vector<rl2::Pedestrian> peopleFrom(const DArray& a) {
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

}  // namespace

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
             if (ranges.ndim() != 1) throw py::value_error("ranges must be a 1-D array");
             const rl2::Pose2D p = poseFrom(pose);
             valueErrors([&] {
               t.update(stamp, p, ranges.data(), static_cast<size_t>(ranges.size()), angle_min, angle_increment,
                        range_min, range_max);
             });
           },
           py::arg("t"), py::arg("pose"), py::arg("ranges"), py::arg("angle_min"), py::arg("angle_increment"),
           py::arg("range_min"), py::arg("range_max"))
      .def_property_readonly("tracks", &tracksArray, "[T, 7]: id, x, y, vx, vy, stamp, hits")
      .def("people", &peopleArray, py::arg("t"), "[P, 5] (x, y, vx, vy, radius) extrapolated to time t")
      .def_property_readonly("detections", [](const rl2::PeopleTracker& t) {
        const auto& d = t.detections();
        py::array_t<double> out({static_cast<py::ssize_t>(d.size() / 2), py::ssize_t{2}});
        std::copy(d.begin(), d.end(), out.mutable_data());
        return out;
      });
}
