// Bindings: the particle-filter localizer.
#include <memory>

#include "bindings.h"
#include "rl2/particle_filter.h"

namespace {

using rl2::ParticleFilter;
using FArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

rl2::ScanData scanFrom(const FArray& ranges, double angle_min, double angle_increment, double range_min,
                       double range_max, const py::sequence& laser_pose) {
  if (ranges.ndim() != 1) throw py::value_error("ranges must be a 1-D array");
  if (py::len(laser_pose) != 3) throw py::value_error("laser_pose must be (x, y, yaw)");
  rl2::ScanData s;
  s.ranges = ranges.data();
  s.count = static_cast<int>(ranges.shape(0));
  s.angle_min = angle_min;
  s.angle_increment = angle_increment;
  s.range_min = range_min;
  s.range_max = range_max;
  s.laser_in_base = rl2::Pose2D{laser_pose[0].cast<double>(), laser_pose[1].cast<double>(), laser_pose[2].cast<double>()};
  return s;
}

}  // namespace

void bindLocalization(py::module_& m) {
  py::class_<rl2::MotionNoise>(m, "MotionNoise")
      .def(py::init<>())
      .def_readwrite("alpha1", &rl2::MotionNoise::alpha1)
      .def_readwrite("alpha2", &rl2::MotionNoise::alpha2)
      .def_readwrite("alpha3", &rl2::MotionNoise::alpha3)
      .def_readwrite("alpha4", &rl2::MotionNoise::alpha4);
  py::class_<rl2::LaserModelSettings>(m, "LaserModelSettings")
      .def(py::init<>())
      .def_readwrite("z_hit", &rl2::LaserModelSettings::z_hit)
      .def_readwrite("z_rand", &rl2::LaserModelSettings::z_rand)
      .def_readwrite("sigma_hit", &rl2::LaserModelSettings::sigma_hit)
      .def_readwrite("likelihood_max_dist", &rl2::LaserModelSettings::likelihood_max_dist)
      .def_readwrite("range_max", &rl2::LaserModelSettings::range_max);
  py::class_<rl2::ParticleFilterSettings>(m, "ParticleFilterSettings")
      .def(py::init<>())
#define RL2_PF(name) .def_readwrite(#name, &rl2::ParticleFilterSettings::name)
      RL2_PF(min_particles) RL2_PF(max_particles) RL2_PF(kld_err) RL2_PF(kld_z) RL2_PF(update_min_d)
      RL2_PF(update_min_a) RL2_PF(resample_interval) RL2_PF(recovery_alpha_slow) RL2_PF(recovery_alpha_fast) RL2_PF(recovery_per_beam)
      RL2_PF(odom) RL2_PF(laser) RL2_PF(laser_max_beams) RL2_PF(match_distance) RL2_PF(bin_xy) RL2_PF(bin_yaw)
      RL2_PF(global_candidates) RL2_PF(initial_pose_snap) RL2_PF(seed)
      RL2_PF(do_beamskip) RL2_PF(beam_skip_distance) RL2_PF(beam_skip_threshold) RL2_PF(beam_skip_error_threshold)
#undef RL2_PF
      .def("validate", [](const rl2::ParticleFilterSettings& s) { valueErrors([&] { s.validate(); }); });

  py::class_<ParticleFilter>(m, "ParticleFilter", "AMCL-like particle filter localizer")
      .def(py::init([](const rl2::OccupancyGrid& g, const rl2::ParticleFilterSettings& s) {
             auto grid = std::make_shared<const rl2::OccupancyGrid>(g);
             return valueErrors([&] { return std::make_unique<ParticleFilter>(grid, s); });
           }),
           py::arg("grid"), py::arg("settings") = rl2::ParticleFilterSettings())
      .def("set_pose",
           [](ParticleFilter& pf, const py::sequence& mean, DArray cov) {
             if (py::len(mean) != 3) throw py::value_error("mean must be (x, y, yaw)");
             if (cov.size() != 9) throw py::value_error("cov must be a 3x3 array");
             const rl2::Pose2D p{mean[0].cast<double>(), mean[1].cast<double>(), mean[2].cast<double>()};
             valueErrors([&] { pf.setPose(p, cov.data()); });
           },
           py::arg("mean"), py::arg("cov"))
      .def("global_localization", &ParticleFilter::globalLocalization)
      .def("reset_odometry", &ParticleFilter::resetOdometry)
      .def("update",
           [](ParticleFilter& pf, const py::sequence& odom, FArray ranges, double angle_min, double angle_increment,
              double range_min, double range_max, const py::sequence& laser_pose, bool force) {
             if (py::len(odom) != 3) throw py::value_error("odom must be (x, y, yaw)");
             const rl2::Pose2D o{odom[0].cast<double>(), odom[1].cast<double>(), odom[2].cast<double>()};
             const rl2::ScanData s = scanFrom(ranges, angle_min, angle_increment, range_min, range_max, laser_pose);
             return valueErrors([&] {
               py::gil_scoped_release release;
               return pf.update(o, s, force);
             });
           },
           py::arg("odom"), py::arg("ranges"), py::arg("angle_min") = -M_PI,
           py::arg("angle_increment") = 2.0 * M_PI / 360.0, py::arg("range_min") = 0.1, py::arg("range_max") = 6.0,
           py::arg("laser_pose") = py::make_tuple(0.0, 0.0, 0.0), py::arg("force") = false,
           "Motion + sensor update when the odometry moved enough; returns whether it updated")
      .def("sensor_update",
           [](ParticleFilter& pf, FArray ranges, double angle_min, double angle_increment, double range_min,
              double range_max) {
             const rl2::ScanData s = scanFrom(ranges, angle_min, angle_increment, range_min, range_max,
                                              py::make_tuple(0.0, 0.0, 0.0));
             py::gil_scoped_release release;
             pf.sensorUpdate(s);
           },
           py::arg("ranges"), py::arg("angle_min") = -M_PI, py::arg("angle_increment") = 2.0 * M_PI / 360.0,
           py::arg("range_min") = 0.1, py::arg("range_max") = 6.0, "Sensor update only (for benchmarks)")
      .def("likelihoods",
           [](ParticleFilter& pf, DArray poses, FArray ranges, double angle_min, double angle_increment,
              double range_min, double range_max) {
             if (poses.ndim() != 2 || poses.shape(1) != 3) throw py::value_error("poses must be [N, 3]");
             const rl2::ScanData s = scanFrom(ranges, angle_min, angle_increment, range_min, range_max,
                                              py::make_tuple(0.0, 0.0, 0.0));
             auto out = vector1d<double>(poses.shape(0));
             pf.likelihoods(poses.data(), static_cast<int>(poses.shape(0)), s, out.mutable_data());
             return out;
           },
           py::arg("poses"), py::arg("ranges"), py::arg("angle_min") = -M_PI,
           py::arg("angle_increment") = 2.0 * M_PI / 360.0, py::arg("range_min") = 0.1, py::arg("range_max") = 6.0,
           "Likelihood (1 + sum of pz^3 over the selected beams) of arbitrary [N, 3] poses")
      .def_property_readonly("mean", [](const ParticleFilter& pf) {
        const auto& e = pf.estimate().mean;
        return py::make_tuple(e.x, e.y, e.yaw);
      })
      .def_property_readonly("covariance", [](const ParticleFilter& pf) {
        py::array_t<double> a({3, 3});
        std::copy(pf.estimate().cov, pf.estimate().cov + 9, a.mutable_data());
        return a;
      }, "3x3 covariance of (x, y, yaw) of the best cluster")
      .def_property_readonly("cluster_weight", [](const ParticleFilter& pf) { return pf.estimate().weight; })
      .def_property_readonly("clusters", [](const ParticleFilter& pf) { return pf.estimate().clusters; })
      .def_property_readonly("match_score", &ParticleFilter::matchScore)
      .def_property_readonly("num_particles", &ParticleFilter::numParticles)
      .def_property_readonly("updates", &ParticleFilter::updates)
      .def_property_readonly("beams_used", &ParticleFilter::beamsUsed,
                             "beams the last sensor update weighed with")
      .def_property_readonly("beams_skipped", &ParticleFilter::beamsSkipped,
                             "selected beams that beam skipping left out of the last sensor update")
      .def_property_readonly("injection_probability", &ParticleFilter::injectionProbability)
      .def_property_readonly("memory_bytes", &ParticleFilter::memoryBytes)
      .def_property_readonly("particles", [](const ParticleFilter& pf) {
        const auto& p = pf.particles();
        py::array_t<double> a({static_cast<py::ssize_t>(pf.numParticles()), py::ssize_t{4}});
        std::copy(p.begin(), p.end(), a.mutable_data());
        return a;
      }, "[N, 4] x, y, yaw, weight");
}
