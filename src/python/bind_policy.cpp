// Bindings: inference of the RL planner's actor-critic (rl2.learn.rl_policy.RlPolicy uses it).
#include <algorithm>
#include <iterator>
#include <memory>
#include <string>

#include "bindings.h"
#include "rl2/policy_batch.h"
#include "rl2/policy_network.h"
#include "rl2/rl_planner.h"
#include "rl2/safetensors.h"
#include "rl2/scan_alignment.h"
#include "rl2/scan_input.h"
#include "rl2/static_guard.h"

namespace {

using rl2::PolicyNetwork;
using FArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

rl2::WeightMap weightsFrom(const py::dict& d) {
  rl2::WeightMap w;
  for (const auto& item : d) {
    const std::string name = py::str(item.first);
    const FArray a = py::cast<FArray>(item.second);
    rl2::WeightTensor t;
    for (py::ssize_t i = 0; i < a.ndim(); ++i) t.shape.push_back(static_cast<int>(a.shape(i)));
    t.values.assign(a.data(), a.data() + a.size());
    w.emplace(name, std::move(t));
  }
  return w;
}

const float* scansOf(const PolicyNetwork& net, const FArray& scans) {
  const auto& s = net.settings();
  if (scans.ndim() != 2 || scans.shape(0) != s.frames || scans.shape(1) != s.beams) {
    throw py::value_error("scans must be a [" + std::to_string(s.frames) + ", " + std::to_string(s.beams) +
                          "] array of preprocessed readings in [0, 1]");
  }
  return scans.data();
}

Eigen::Vector2f pairOf(const FArray& a, const char* name) {
  if (a.size() != 2) throw py::value_error(std::string(name) + " must hold 2 values");
  return {a.data()[0], a.data()[1]};
}

/// A contiguous float32 numpy vector holding [begin, end).
template <typename It>
py::array_t<float> floats1d(It begin, It end) {
  auto out = vector1d<float>(static_cast<py::ssize_t>(std::distance(begin, end)));
  std::copy(begin, end, out.mutable_data());
  return out;
}

py::dict tensorsToPython(const rl2::WeightMap& w) {
  py::dict d;
  for (const auto& [name, t] : w) {
    std::vector<py::ssize_t> shape(t.shape.begin(), t.shape.end());
    py::array_t<float> a(shape);
    std::copy(t.values.begin(), t.values.end(), a.mutable_data());
    d[py::str(name)] = a;
  }
  return d;
}

template <typename Fn>
auto runtimeErrors(Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const std::runtime_error& e) {
    throw py::value_error(e.what());
  }
}

}  // namespace

void bindPolicy(py::module_& m) {
  py::class_<rl2::PolicyNetworkSettings>(m, "PolicyNetworkSettings")
      .def(py::init<>())
      .def_readwrite("beams", &rl2::PolicyNetworkSettings::beams)
      .def_readwrite("frames", &rl2::PolicyNetworkSettings::frames)
      .def_readwrite("v_max", &rl2::PolicyNetworkSettings::v_max)
      .def_readwrite("w_max", &rl2::PolicyNetworkSettings::w_max)
      .def_readwrite("goal_scale", &rl2::PolicyNetworkSettings::goal_scale)
      .def_readwrite("goal_clip", &rl2::PolicyNetworkSettings::goal_clip);

  py::class_<PolicyNetwork>(m, "PolicyNetwork",
                            "Actor-critic inference (one observation per call); weights = a torch state dict as numpy arrays")
      .def(py::init([](const rl2::PolicyNetworkSettings& s, const py::dict& weights) {
             return valueErrors([&] { return new PolicyNetwork(s, weightsFrom(weights)); });
           }),
           py::arg("settings"), py::arg("weights"))
      .def(
          "actor_mean",
          [](PolicyNetwork& net, const FArray& scans, const FArray& goal, const FArray& vel) {
            const float* s = scansOf(net, scans);
            const Eigen::Vector2f g = pairOf(goal, "goal"), v = pairOf(vel, "velocity");
            Eigen::Vector2f a;
            {
              py::gil_scoped_release release;
              a = valueErrors([&] { return net.actorMean(s, g, v); });
            }
            return py::make_tuple(a.x(), a.y());
          },
          py::arg("scans"), py::arg("goal"), py::arg("velocity"),
          "scans [frames, beams] in [0, 1], goal (x, y) [m] robot frame, velocity (v, w) -> mean command (v, w)")
      .def(
          "critic_values",
          [](PolicyNetwork& net, const FArray& scans, const FArray& goals, const FArray& vel) {
            const float* s = scansOf(net, scans);
            if (goals.ndim() != 2 || goals.shape(1) != 2) throw py::value_error("goals must be a [K, 2] array");
            const Eigen::Vector2f v = pairOf(vel, "velocity");
            const PolicyNetwork::RowMatrix g =
                Eigen::Map<const PolicyNetwork::RowMatrix>(goals.data(), goals.shape(0), 2);
            Eigen::VectorXf values;
            {
              py::gil_scoped_release release;
              values = valueErrors([&] { return net.criticValues(s, g, v); });
            }
            return floats1d(values.data(), values.data() + values.size());
          },
          py::arg("scans"), py::arg("goals"), py::arg("velocity"),
          "scans [frames, beams], goals [K, 2] [m] robot frame, velocity (v, w) -> [K] critic values");

  py::class_<rl2::PolicyBatch>(m, "PolicyBatch",
                               "Actor-critic on a batch of observations (PPO's rollouts; rl2/policy_batch.h); weights = "
                               "a torch state dict as numpy arrays")
      .def(py::init([](const rl2::PolicyNetworkSettings& s, const py::dict& weights, bool simd) {
             return valueErrors([&] { return new rl2::PolicyBatch(s, weightsFrom(weights), simd); });
           }),
           py::arg("settings"), py::arg("weights"), py::arg("simd") = true)
      .def_property_readonly("vectorized", &rl2::PolicyBatch::vectorized,
                             "whether it runs the AVX2/FMA kernels (asked for and the CPU has them)")
      .def(
          "evaluate",
          [](const rl2::PolicyBatch& net, const FArray& scans, const FArray& goals, const FArray& vel) {
            const auto& s = net.settings();
            if (scans.ndim() != 3 || scans.shape(1) != s.frames || scans.shape(2) != s.beams) {
              throw py::value_error("scans must be an [N, " + std::to_string(s.frames) + ", " + std::to_string(s.beams) +
                                    "] array of preprocessed readings in [0, 1]");
            }
            const py::ssize_t n = scans.shape(0);
            if (goals.ndim() != 2 || goals.shape(0) != n || goals.shape(1) != 2) {
              throw py::value_error("goals must be an [N, 2] array (N = the scans' batch)");
            }
            if (vel.ndim() != 2 || vel.shape(0) != n || vel.shape(1) != 2) {
              throw py::value_error("velocities must be an [N, 2] array (N = the scans' batch)");
            }
            py::array_t<float> means(std::vector<py::ssize_t>{n, 2});
            auto values = vector1d<float>(n);
            float* m_out = means.mutable_data();
            float* v_out = values.mutable_data();
            {
              py::gil_scoped_release release;
              valueErrors([&] {
                net.evaluate(static_cast<int>(n), scans.data(), goals.data(), vel.data(), m_out, v_out);
                return 0;
              });
            }
            return py::make_tuple(means, values);
          },
          py::arg("scans"), py::arg("goals"), py::arg("velocities"),
          "scans [N, frames, beams] in [0, 1], goals [N, 2] [m] robot frame, velocities [N, 2] -> (actor means [N, 2], "
          "critic values [N]); releases the GIL (threads may share one instance)");

  m.def(
      "scan_problem",
      [](const FArray& ranges, double angle_min, double angle_increment) {
        return rl2::scanProblem(ranges.data(), static_cast<size_t>(ranges.size()), angle_min, angle_increment);
      },
      py::arg("ranges"), py::arg("angle_min"), py::arg("angle_increment"),
      "why a scan is unusable for the RL planner ('' if it is fine)");

  m.def(
      "normalize_scans",
      [](const FArray& scans, double max_range) {
        if (!(max_range > 0.0) || !std::isfinite(max_range)) throw py::value_error("max_range must be positive");
        py::array_t<float> out(std::vector<py::ssize_t>(scans.shape(), scans.shape() + scans.ndim()));
        std::copy(scans.data(), scans.data() + scans.size(), out.mutable_data());
        rl2::normalizeScan(out.mutable_data(), static_cast<size_t>(out.size()), max_range);
        return out;
      },
      py::arg("scans"), py::arg("max_range"),
      "[..., beams] raw ranges [m] -> the network's [0, 1] input (NaN / +inf / beyond max_range -> 1, "
      "-inf -> 0), as the run-time planner normalizes them");

  m.def(
      "read_safetensors",
      [](const std::string& path) {
        const rl2::SafetensorsFile f = runtimeErrors([&] { return rl2::readSafetensors(path); });
        return py::make_tuple(tensorsToPython(f.tensors), f.metadata);
      },
      py::arg("path"), "a safetensors file of F32 tensors -> (dict of float32 arrays, metadata dict)");

  py::class_<rl2::FinalApproachSettings>(m, "FinalApproachSettings")
      .def(py::init<>())
      .def_readwrite("radius", &rl2::FinalApproachSettings::radius)
      .def_readwrite("turn_bearing", &rl2::FinalApproachSettings::turn_bearing)
      .def_readwrite("turn_rate", &rl2::FinalApproachSettings::turn_rate)
      .def_readwrite("w_max", &rl2::FinalApproachSettings::w_max)
      .def_readwrite("arc_margin", &rl2::FinalApproachSettings::arc_margin);

  py::class_<rl2::FinalApproach>(m, "FinalApproach", "the RL actor's rule for goals close by (rl2/final_approach.h)")
      .def(py::init([](const rl2::FinalApproachSettings& s) { return valueErrors([&] { return rl2::FinalApproach(s); }); }),
           py::arg("settings") = rl2::FinalApproachSettings())
      .def_property_readonly("settings", &rl2::FinalApproach::settings)
      .def("filter", &rl2::FinalApproach::filter, py::arg("v"), py::arg("w"), py::arg("goal_x"), py::arg("goal_y"),
           "the actor's (v, w) and the goal in the robot frame [m] -> the command (v, w)");

  py::class_<rl2::StaticGuardSettings>(m, "StaticGuardSettings")
      .def(py::init<>())
      .def_readwrite("radius", &rl2::StaticGuardSettings::radius)
      .def_readwrite("margin", &rl2::StaticGuardSettings::margin)
      .def_readwrite("acc_v", &rl2::StaticGuardSettings::acc_v)
      .def_readwrite("period", &rl2::StaticGuardSettings::period)
      .def_readwrite("step", &rl2::StaticGuardSettings::step)
      .def_readwrite("scan_alignment", &rl2::StaticGuardSettings::scan_alignment);

  py::class_<rl2::StaticGuard>(m, "StaticGuard", "the actor's command against the static map (rl2/static_guard.h)")
      .def(py::init([](const rl2::OccupancyGrid& g, const rl2::StaticGuardSettings& s) {
             return valueErrors([&] { return std::make_unique<rl2::StaticGuard>(g, s); });
           }),
           py::arg("map"), py::arg("settings") = rl2::StaticGuardSettings())
      .def_property_readonly("settings", &rl2::StaticGuard::settings)
      .def(
          "filter",
          [](const rl2::StaticGuard& g, py::sequence pose, double v_now, double v, double w) {
            if (py::len(pose) != 3) throw py::value_error("static guard: pose must be (x, y, yaw)");
            const rl2::Pose2D p{pose[0].cast<double>(), pose[1].cast<double>(), pose[2].cast<double>()};
            const rl2::GuardedCommand c = valueErrors([&] { return g.filter(p, v_now, v, w); });
            return py::make_tuple(c.v, c.w, c.scale);
          },
          py::arg("pose"), py::arg("v_now"), py::arg("v"), py::arg("w"),
          "robot pose (x, y, yaw) in the map frame, measured speed, command -> (v, w, kept speed fraction)")
      .def("clearance", &rl2::StaticGuard::clearance, py::arg("x"), py::arg("y"),
           "distance [m] from the robot's body at (x, y) to the map")
      .def("cell_clearance", &rl2::StaticGuard::cellClearance, py::arg("x"), py::arg("y"),
           "the same as the World's contact rule has it (its cell's, not interpolated)");

  py::class_<rl2::ScanAlignment>(m, "ScanAlignment",
                                 "the pose estimate corrected by fitting a scan onto the map (rl2/scan_alignment.h)")
      .def(py::init([](const rl2::OccupancyGrid& g) {
             return valueErrors([&] { return std::make_unique<rl2::ScanAlignment>(g); });
           }),
           py::arg("map"))
      .def(
          "align",
          [](const rl2::ScanAlignment& a, py::sequence pose, py::array_t<float, py::array::c_style | py::array::forcecast> ranges,
             py::array_t<double, py::array::c_style | py::array::forcecast> angles) {
            if (py::len(pose) != 3) throw py::value_error("scan alignment: pose must be (x, y, yaw)");
            if (ranges.ndim() != 1 || angles.ndim() != 1 || ranges.shape(0) != angles.shape(0)) {
              throw py::value_error("scan alignment: ranges and angles must be 1-D and of one length");
            }
            const rl2::Pose2D p{pose[0].cast<double>(), pose[1].cast<double>(), pose[2].cast<double>()};
            const rl2::ScanAlignmentResult r = valueErrors(
                [&] { return a.align(p, ranges.data(), angles.data(), static_cast<size_t>(ranges.shape(0))); });
            py::dict out;
            out["ok"] = r.ok;
            out["pose"] = py::make_tuple(r.pose.x, r.pose.y, r.pose.yaw);
            out["points"] = r.points;
            out["rms"] = r.rms;
            out["why"] = r.why;
            return out;
          },
          py::arg("pose"), py::arg("ranges"), py::arg("angles"),
          "estimate (x, y, yaw), ranges [m] at angles [rad] in the robot frame -> {ok, pose, points, rms, why}");

  py::class_<rl2::RlPlannerSettings>(m, "RlPlannerSettings")
      .def(py::init<>())
      .def_readwrite("network", &rl2::RlPlannerSettings::network)
      .def_readwrite("max_range", &rl2::RlPlannerSettings::max_range)
      .def_readwrite("frame_stride", &rl2::RlPlannerSettings::frame_stride)
      .def_readwrite("final_approach", &rl2::RlPlannerSettings::final_approach)
      .def_readwrite("final", &rl2::RlPlannerSettings::final);

  py::class_<rl2::RlPlanner, std::shared_ptr<rl2::RlPlanner>>(m, "RlPlanner",
                                                           "the RL actor-critic at run time (rl2/rl_planner.h)")
      .def(py::init([](const rl2::RlPlannerSettings& s, const py::dict& weights) {
             return valueErrors([&] { return new rl2::RlPlanner(s, weightsFrom(weights)); });
           }),
           py::arg("settings"), py::arg("weights"))
      .def_static(
          "from_file",
          [](const std::string& path, bool final_approach) {
            return runtimeErrors([&] { return new rl2::RlPlanner(rl2::RlPlanner::fromFile(path, final_approach)); });
          },
          py::arg("path"), py::arg("final_approach") = true)
      .def_property_readonly("settings", &rl2::RlPlanner::settings)
      .def("reset", &rl2::RlPlanner::reset)
      .def_property_readonly("has_scan", &rl2::RlPlanner::hasScan)
      .def(
          "push_scan",
          [](rl2::RlPlanner& p, const FArray& ranges, double angle_min, double angle_increment) {
            valueErrors([&] { p.pushScan(ranges.data(), static_cast<size_t>(ranges.size()), angle_min, angle_increment); });
          },
          py::arg("ranges"), py::arg("angle_min"), py::arg("angle_increment"))
      .def(
          "act",
          [](rl2::RlPlanner& p, double gx, double gy, double v, double w) {
            py::gil_scoped_release release;
            return valueErrors([&] { return p.act(gx, gy, v, w); });
          },
          py::arg("goal_x"), py::arg("goal_y"), py::arg("v"), py::arg("w"))
      .def(
          "actor_mean",
          [](rl2::RlPlanner& p, double gx, double gy, double v, double w) {
            py::gil_scoped_release release;
            return valueErrors([&] { return p.actorMean(gx, gy, v, w); });
          },
          py::arg("goal_x"), py::arg("goal_y"), py::arg("v"), py::arg("w"))
      .def(
          "score_goals",
          [](rl2::RlPlanner& p, const FArray& goals, double v, double w) {
            if (goals.ndim() != 2 || goals.shape(1) != 2) throw py::value_error("goals must be a [K, 2] array");
            const PolicyNetwork::RowMatrix g = Eigen::Map<const PolicyNetwork::RowMatrix>(goals.data(), goals.shape(0), 2);
            Eigen::VectorXf values;
            {
              py::gil_scoped_release release;
              values = valueErrors([&] { return p.scoreGoals(g, v, w); });
            }
            return floats1d(values.data(), values.data() + values.size());
          },
          py::arg("goals"), py::arg("v"), py::arg("w"))
      .def_property_readonly("frames",
                             [](const rl2::RlPlanner& p) {
                               const auto& s = p.settings().network;
                               py::array_t<float> a({s.frames, s.beams});
                               std::copy(p.frames().begin(), p.frames().end(), a.mutable_data());
                               return a;
                             })
      .def_property_readonly("ranges", [](const rl2::RlPlanner& p) { return floats1d(p.ranges().begin(), p.ranges().end()); });
}
