// Bindings: inference of the RL planner's actor-critic (rl2.rl_planner.RlPolicy uses it).
#include <string>

#include "bindings.h"
#include "rl2/policy_network.h"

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
            auto out = vector1d<float>(values.size());
            std::copy(values.data(), values.data() + values.size(), out.mutable_data());
            return out;
          },
          py::arg("scans"), py::arg("goals"), py::arg("velocity"),
          "scans [frames, beams], goals [K, 2] [m] robot frame, velocity (v, w) -> [K] critic values");
}
