// Bindings: the RL controller (rl2/controller.h), the one scan -> command chain that the
// LocalPlanner nodelet runs in ROS; rl2.nav.rl_planner.RlLocalPlanner drives it in-process.
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "bindings.h"
#include "rl2/controller.h"
#include "rl2/controller_params.h"
#include "rl2/costmap_params.h"
#include "rl2/localizer_params.h"
#include "rl2/scan_guard.h"

namespace {

using FArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// One call's input; `ranges` must outlive its use.
rl2::ControlInput inputFrom(double t, const py::sequence& pose, double v, double w, const FArray& ranges,
                            double angle_min, double angle_increment, double range_min, double range_max,
                            const std::optional<py::sequence>& lidar, double latency) {
  if (ranges.ndim() != 1) throw py::value_error("ranges must be a 1-D array");
  rl2::ControlInput in;
  in.t = t;
  in.pose = poseFrom(pose);
  in.lidar = lidar ? poseFrom(*lidar, "lidar") : in.pose;
  in.v = v;
  in.w = w;
  in.latency = latency;
  in.scan.ranges = ranges.data();
  in.scan.n = static_cast<size_t>(ranges.size());
  in.scan.angle_min = angle_min;
  in.scan.angle_increment = angle_increment;
  in.scan.range_min = range_min;
  in.scan.range_max = range_max;
  return in;
}

py::tuple poseTuple(const rl2::Pose2D& p) { return py::make_tuple(p.x, p.y, p.yaw); }

template <typename Fn>
auto controlErrors(Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  } catch (const std::logic_error& e) {
    throw std::runtime_error(e.what());  // RuntimeError: no scan yet
  }
}

/// Parameters from a Python dict (the nodelet's private parameters as rospy.get_param gives them).
class DictReader : public rl2::ParamReader {
 public:
  explicit DictReader(py::dict d) : d_(std::move(d)) {}
  void get(const std::string& name, double* value) const override {
    if (!d_.contains(name)) return;
    const py::handle v = d_[py::str(name)];
    if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v))) {
      throw py::value_error("parameter " + name + " must be a number");
    }
    *value = v.cast<double>();
  }
  void get(const std::string& name, int* value) const override {
    if (!d_.contains(name)) return;
    const py::handle v = d_[py::str(name)];
    if (py::isinstance<py::float_>(v)) {  // 500.0 from a command line is 500
      const double x = v.cast<double>();
      if (x != std::floor(x) || std::fabs(x) > 2e9) throw py::value_error("parameter " + name + " must be an integer");
      *value = static_cast<int>(x);
      return;
    }
    if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v)) {
      throw py::value_error("parameter " + name + " must be an integer");
    }
    *value = v.cast<int>();
  }
  void get(const std::string& name, bool* value) const override {
    if (!d_.contains(name)) return;
    const py::handle v = d_[py::str(name)];
    if (!py::isinstance<py::bool_>(v)) throw py::value_error("parameter " + name + " must be true or false");
    *value = v.cast<bool>();
  }
  void get(const std::string& name, std::string* value) const override {
    if (!d_.contains(name)) return;
    const py::handle v = d_[py::str(name)];
    if (!py::isinstance<py::str>(v)) throw py::value_error("parameter " + name + " must be a string");
    *value = v.cast<std::string>();
  }

 private:
  py::dict d_;
};

}  // namespace

void bindControl(py::module_& m) {
  py::class_<rl2::ScanGuardSettings>(m, "ScanGuardSettings")
      .def(py::init<>())
      .def_readwrite("radius", &rl2::ScanGuardSettings::radius)
      .def_readwrite("margin", &rl2::ScanGuardSettings::margin)
      .def_readwrite("acc_v", &rl2::ScanGuardSettings::acc_v)
      .def_readwrite("period", &rl2::ScanGuardSettings::period)
      .def_readwrite("step", &rl2::ScanGuardSettings::step)
      .def_readwrite("scales", &rl2::ScanGuardSettings::scales)
      .def("validate", [](const rl2::ScanGuardSettings& s) { valueErrors([&] { s.validate(); }); });

  py::class_<rl2::ScanGuard>(m, "ScanGuard", "stop short of every scan point (rl2/scan_guard.h)")
      .def(py::init([](const rl2::ScanGuardSettings& s) { return valueErrors([&] { return rl2::ScanGuard(s); }); }),
           py::arg("settings") = rl2::ScanGuardSettings{})
      .def(
          "filter",
          [](const rl2::ScanGuard& g, double v, double w, double v_now, const FArray& ranges, const DArray& angles) {
            if (ranges.ndim() != 1 || angles.ndim() != 1 || ranges.size() != angles.size()) {
              throw py::value_error("scan guard: " + std::to_string(ranges.size()) + " ranges but " +
                                    std::to_string(angles.size()) + " angles (both 1-D)");
            }
            const auto r = valueErrors(
                [&] { return g.filter(v, w, v_now, ranges.data(), angles.data(), static_cast<size_t>(ranges.size())); });
            return py::make_tuple(r.v, r.w, r.scale);
          },
          py::arg("v"), py::arg("w"), py::arg("v_now"), py::arg("ranges"), py::arg("angles"),
          "(v, w) commanded, measured v, ranges [m] at robot-frame angles [rad] -> (v, w, speed fraction kept)")
      .def_property_readonly("settings", &rl2::ScanGuard::settings);

  py::class_<rl2::ControllerSettings>(m, "ControllerSettings", "rl2/controller.h")
      .def(py::init<>())
      .def_readwrite("robot", &rl2::ControllerSettings::robot)
      .def_readwrite("static_guard", &rl2::ControllerSettings::static_guard)
      .def_readwrite("guard", &rl2::ControllerSettings::guard)
      .def_readwrite("scan_guard", &rl2::ControllerSettings::scan_guard)
      .def_readwrite("doubtful_scan_guard", &rl2::ControllerSettings::doubtful_scan_guard,
                     "on a doubted pose, stop short of every scan point too")
      .def_readwrite("scan", &rl2::ControllerSettings::scan)
      .def_readwrite("crowd_shield", &rl2::ControllerSettings::crowd_shield)
      .def_readwrite("shield", &rl2::ControllerSettings::shield)
      .def_readwrite("crowd", &rl2::ControllerSettings::crowd)
      .def_readwrite("shield_step", &rl2::ControllerSettings::shield_step)
      .def_readwrite("max_latency", &rl2::ControllerSettings::max_latency)
      .def_readwrite("unseen_from_map", &rl2::ControllerSettings::unseen_from_map)
      .def_readwrite("rear_half_angle", &rl2::ControllerSettings::rear_half_angle)
      .def("validate", [](const rl2::ControllerSettings& s) { valueErrors([&] { s.validate(); }); });

  py::class_<rl2::FilterStep>(m, "FilterStep")
      .def_readonly("v", &rl2::FilterStep::v)
      .def_readonly("w", &rl2::FilterStep::w)
      .def_readonly("changed", &rl2::FilterStep::changed)
      .def_readonly("note", &rl2::FilterStep::note)
      .def_readonly("value", &rl2::FilterStep::value);

  py::class_<rl2::ControlOutput>(m, "ControlOutput")
      .def_readonly("v", &rl2::ControlOutput::v)
      .def_readonly("w", &rl2::ControlOutput::w)
      .def_readonly("actor_v", &rl2::ControlOutput::actor_v)
      .def_readonly("actor_w", &rl2::ControlOutput::actor_w)
      .def_readonly("limited", &rl2::ControlOutput::limited)
      .def_readonly("blind_reverse", &rl2::ControlOutput::blind_reverse)
      .def_property_readonly("steps",
                             [](const rl2::ControlOutput& o) {
                               py::dict d;  // filter name -> its step, in the filters' order
                               for (const auto& s : o.steps) d[py::str(s.filter)] = s.step;
                               return d;
                             })
      .def_property_readonly("note", [](const rl2::ControlOutput& o) {
        std::string out;  // what changed the command, "" when the actor's went out as it was
        for (const auto& s : o.steps) {
          if (s.step.changed) out += (out.empty() ? "" : "; ") + s.step.note;
        }
        return out;
      });

  py::class_<rl2::Controller>(m, "Controller",
                              "the RL controller: scan -> actor -> command filters -> command (rl2/controller.h)")
      .def(py::init([](std::shared_ptr<rl2::RlPlanner> planner, const rl2::ControllerSettings& s) {
             return valueErrors([&] { return std::make_unique<rl2::Controller>(std::move(planner), s); });
           }),
           py::arg("planner"), py::arg("settings") = rl2::ControllerSettings{},
           "planner: an RlPlanner, shared (its scan history is the controller's)")
      .def(
          "set_map",
          [](rl2::Controller& c, const rl2::OccupancyGrid& grid) {
            valueErrors([&] { c.setMap(std::make_shared<const rl2::OccupancyGrid>(grid)); });
          },
          py::arg("grid"))
      .def(
          "set_routes",
          [](rl2::Controller& c, std::vector<rl2::Flow> flows) { valueErrors([&] { c.setRoutes(std::move(flows)); }); },
          py::arg("flows"))
      .def(
          "set_people_source",
          [](rl2::Controller& c, py::object fn) {
            if (fn.is_none()) {
              c.setPeopleSource(nullptr);
              return;
            }
            c.setPeopleSource([fn](double t, const rl2::Pose2D& given, const rl2::Pose2D& aligned,
                                   std::vector<rl2::Pedestrian>* people, rl2::Pose2D* pose) {
              py::gil_scoped_acquire gil;
              const py::tuple r = fn(t, poseTuple(given), poseTuple(aligned));
              if (r.size() != 2) throw py::value_error("people source must return (people, pose)");
              *people = peopleFrom(r[0].cast<DArray>());
              *pose = poseFrom(r[1].cast<py::sequence>(), "people source pose");
            });
          },
          py::arg("source"),
          "source(t, given pose, aligned pose) -> (people [P, 5|7], pose to roll from): a privileged evaluation's "
          "people for the crowd shield instead of the tracker's (None: the tracker's)")
      .def("reset", &rl2::Controller::reset)
      .def(
          "observe",
          [](rl2::Controller& c, double t, const py::sequence& pose, double v, double w, const FArray& ranges,
             double angle_min, double angle_increment, double range_min, double range_max,
             std::optional<py::sequence> lidar, double latency) {
            const auto in = inputFrom(t, pose, v, w, ranges, angle_min, angle_increment, range_min, range_max, lidar,
                                      latency);
            controlErrors([&] {
              c.observe(in);
              return 0;
            });
          },
          py::arg("t"), py::arg("pose"), py::arg("v"), py::arg("w"), py::arg("ranges"), py::arg("angle_min"),
          py::arg("angle_increment"), py::arg("range_min") = 0.0,
          py::arg("range_max") = std::numeric_limits<double>::infinity(), py::arg("lidar") = py::none(),
          py::arg("latency") = 0.0, "one scan into the actor's history and every filter (no command)")
      .def(
          "compute",
          [](rl2::Controller& c, double t, const py::sequence& pose, double v, double w, const py::sequence& goal,
             const FArray& ranges, double angle_min, double angle_increment, double range_min, double range_max,
             std::optional<py::sequence> lidar, double latency, std::optional<std::pair<double, double>> actor,
             bool observe, bool localization_doubtful) {
            if (py::len(goal) != 2) throw py::value_error("goal must be (x, y)");
            auto in = inputFrom(t, pose, v, w, ranges, angle_min, angle_increment, range_min, range_max, lidar, latency);
            in.goal_x = goal[0].cast<double>();
            in.goal_y = goal[1].cast<double>();
            in.localization_doubtful = localization_doubtful;
            py::gil_scoped_release release;
            return controlErrors([&] {
              if (observe) c.observe(in);
              return c.command(in, actor ? &*actor : nullptr);
            });
          },
          py::arg("t"), py::arg("pose"), py::arg("v"), py::arg("w"), py::arg("goal"), py::arg("ranges"),
          py::arg("angle_min"), py::arg("angle_increment"), py::arg("range_min") = 0.0,
          py::arg("range_max") = std::numeric_limits<double>::infinity(), py::arg("lidar") = py::none(),
          py::arg("latency") = 0.0, py::arg("actor") = py::none(), py::arg("observe") = true,
          py::arg("localization_doubtful") = false,
          "one scan at time t [s]: pose (map frame) and lidar pose at t (default: the pose), odometry (v, w), "
          "sub-goal (map frame), latency [s] until the command acts, actor: the actor's (v, w) when it comes "
          "from elsewhere (None: the network's mean); observe=False: the scan was observed already; "
          "localization_doubtful: the navigator drives on a doubted pose -> ControlOutput")
      .def_property_readonly("not_ready", &rl2::Controller::notReady, "why filters cannot act yet ('' if all can)")
      .def_property_readonly("seen", [](const rl2::Controller& c) {
             return py::array_t<uint8_t>(static_cast<py::ssize_t>(c.seen().size()), c.seen().data());
           }, "the latest scan's coverage of the training layout's bearings (1: seen)")
      .def_property_readonly("rear_unseen", &rl2::Controller::rearUnseen,
                             "the latest scan does not cover the rear: no reversing")
      .def_property_readonly("planner", &rl2::Controller::sharedPlanner)
      .def_property_readonly("settings", &rl2::Controller::settings, "the settings the filters run with")
      .def_property_readonly("filter_names",
                             [](const rl2::Controller& c) {
                               py::list out;
                               for (const auto& f : c.filters()) out.append(py::str(f->name()));
                               return out;
                             })
      .def_property_readonly(
          "crowd_shield", [](const rl2::Controller& c) { return c.crowdShield(); }, py::return_value_policy::reference_internal,
          "the crowd shield (None when off or before the map)")
      .def_property_readonly(
          "static_guard", [](const rl2::Controller& c) { return c.staticGuard(); },
          py::return_value_policy::reference_internal, "the static guard (None when off or before the map)");

  m.def(
      "controller_params",
      [](const py::dict& params) {
        const rl2::ControllerParams p = valueErrors([&] { return rl2::controllerParams(DictReader(params)); });
        return py::make_tuple(p.settings, p.final_approach);
      },
      py::arg("params"),
      "the LocalPlanner nodelet's parameters (a dict: name -> value) -> (ControllerSettings, final_approach), "
      "as the nodelet reads them (rl2/controller_params.h); names not given keep their defaults");
  m.attr("CONTROLLER_PARAM_NAMES") = rl2::controllerParamNames();
  m.def(
      "localizer_params",
      [](const py::dict& params) { return valueErrors([&] { return rl2::localizerParams(DictReader(params)); }); },
      py::arg("params"),
      "amcl-named localizer parameters (a dict) -> ParticleFilterSettings, as the Localizer nodelet reads them "
      "(rl2/localizer_params.h); names not given keep their defaults");
  m.attr("LOCALIZER_PARAM_NAMES") = rl2::localizerParamNames();
  py::class_<rl2::CostmapServerSettings>(m, "CostmapServerSettings", "the Costmap nodelet's settings (rl2/costmap_params.h)")
      .def(py::init<>())
      .def_readwrite("costmap", &rl2::CostmapServerSettings::costmap)
      .def_readwrite("local_costmap", &rl2::CostmapServerSettings::local_costmap)
      .def_readwrite("planner", &rl2::CostmapServerSettings::planner)
      .def_readwrite("local_window", &rl2::CostmapServerSettings::local_window)
      .def_readwrite("publish_frequency", &rl2::CostmapServerSettings::publish_frequency)
      .def_readwrite("global_frame", &rl2::CostmapServerSettings::global_frame);
  m.def(
      "costmap_server_params",
      [](const py::dict& params) { return valueErrors([&] { return rl2::costmapServerParams(DictReader(params)); }); },
      py::arg("params"),
      "the Costmap nodelet's parameters (a dict with flat names: 'costmap/inflation_radius', 'local_window', ...) -> "
      "CostmapServerSettings, as the nodelet reads them (rl2/costmap_params.h); names not given keep their defaults");
  m.attr("COSTMAP_SERVER_PARAM_NAMES") = rl2::costmapServerParamNames();

  m.def(
      "effective_controller_settings",
      [](const rl2::ControllerSettings& s, const rl2::PolicyNetworkSettings& actor) {
        return rl2::effectiveSettings(s, actor);
      },
      py::arg("settings"), py::arg("actor"), "the settings as a Controller runs them (robot limits in every filter)");
}
