// Bindings: simulation settings, crowd flows and the lockstep World.
#include <memory>

#include "bindings.h"
#include "rl2/world.h"
#include "rl2/world_prediction.h"

namespace {

using rl2::World;
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

template <typename T>
py::array_t<T> matrix(size_t rows, size_t cols) {
  return py::array_t<T>({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)});
}

std::vector<rl2::Pose2D> posesFrom(const DArray& a, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 3) throw py::value_error(std::string(name) + " must be an [N, 3] array");
  auto r = a.unchecked<2>();
  std::vector<rl2::Pose2D> out(static_cast<size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[i] = rl2::Pose2D{r(i, 0), r(i, 1), r(i, 2)};
  return out;
}

void stepWorld(World& w, const DArray& cmds) {
  if (cmds.ndim() != 2 || cmds.shape(0) != w.numRobots() || cmds.shape(1) != 2) {
    throw py::value_error("cmds must be a [" + std::to_string(w.numRobots()) + ", 2] array of (v, w)");
  }
  const double* c = cmds.data();
  py::gil_scoped_release release;
  w.step(c);
}

py::tuple predictClearance(const World& w, int robot, const DArray& cmds, double people_radius) {
  if (cmds.ndim() != 3 || cmds.shape(2) != 2 || cmds.shape(0) < 1 || cmds.shape(1) < 1) {
    throw py::value_error("cmds must be a [C, K, 2] array of (v, w) per candidate and step (C, K >= 1)");
  }
  if (robot < 0 || robot >= w.numRobots()) {
    throw py::value_error("robot " + std::to_string(robot) + " out of range [0, " + std::to_string(w.numRobots()) + ")");
  }
  if (!(people_radius >= 0.0)) throw py::value_error("people_radius must be >= 0 (0: everybody)");
  const int c = static_cast<int>(cmds.shape(0)), k = static_cast<int>(cmds.shape(1));
  auto clear = matrix<double>(c, k);
  py::array_t<double> poses({static_cast<py::ssize_t>(c), static_cast<py::ssize_t>(k), py::ssize_t{3}});
  const double* in = cmds.data();
  double* out_c = clear.mutable_data();
  double* out_p = poses.mutable_data();
  {
    py::gil_scoped_release release;
    rl2::predictClearance(w, robot, in, c, k, out_c, out_p, people_radius);
  }
  return py::make_tuple(clear, poses);
}

}  // namespace

void bindWorld(py::module_& m) {
  py::class_<rl2::LidarSettings>(m, "LidarSettings")
      .def(py::init<>())
      .def_readwrite("beams", &rl2::LidarSettings::beams)
      .def_readwrite("fov", &rl2::LidarSettings::fov)
      .def_readwrite("range_min", &rl2::LidarSettings::range_min)
      .def_readwrite("range_max", &rl2::LidarSettings::range_max)
      .def_readwrite("noise_sigma", &rl2::LidarSettings::noise_sigma)
      .def_property_readonly("angle_min", [](const rl2::LidarSettings& s) { return s.geometry().angle_min; })
      .def_property_readonly("angle_increment", [](const rl2::LidarSettings& s) { return s.geometry().angle_increment; });

  py::class_<rl2::CrowdSettings>(m, "CrowdSettings")
      .def(py::init<>())
#define RL2_FIELD(name) .def_readwrite(#name, &rl2::CrowdSettings::name)
      .def_property("model", [](const rl2::CrowdSettings& s) { return std::string(rl2::crowdModelName(s.model)); },
                    [](rl2::CrowdSettings& s, const std::string& name) {
                      valueErrors([&] { s.model = rl2::crowdModelFrom(name); });
                    },
                    "social_force | orca (rl2/crowd.h CrowdModel)")
      RL2_FIELD(orca_time_horizon) RL2_FIELD(orca_obstacle_horizon) RL2_FIELD(orca_margin) RL2_FIELD(orca_max_neighbors) RL2_FIELD(orca_range)
      RL2_FIELD(tau) RL2_FIELD(speed_min) RL2_FIELD(speed_max) RL2_FIELD(radius_min) RL2_FIELD(radius_max)
      RL2_FIELD(max_speed_factor) RL2_FIELD(ped_strength) RL2_FIELD(ped_range) RL2_FIELD(anisotropy)
      RL2_FIELD(wall_strength) RL2_FIELD(wall_range) RL2_FIELD(robot_strength) RL2_FIELD(robot_range)
      RL2_FIELD(robot_weight) RL2_FIELD(robot_anticipation) RL2_FIELD(body_stiffness) RL2_FIELD(patience) RL2_FIELD(patience_spread) RL2_FIELD(stuck_speed)
      RL2_FIELD(give_way_time) RL2_FIELD(give_way_speed) RL2_FIELD(give_way_reach) RL2_FIELD(people_interact) RL2_FIELD(cutoff) RL2_FIELD(waypoint_tolerance)
      RL2_FIELD(field_cell) RL2_FIELD(field_clearance) RL2_FIELD(respawn_clearance);
#undef RL2_FIELD

  py::class_<rl2::DiffDriveSettings>(m, "DiffDriveSettings")
      .def(py::init<>())
      .def_readwrite("radius", &rl2::DiffDriveSettings::radius)
      .def_readwrite("v_max", &rl2::DiffDriveSettings::v_max)
      .def_readwrite("v_min", &rl2::DiffDriveSettings::v_min)
      .def_readwrite("w_max", &rl2::DiffDriveSettings::w_max)
      .def_readwrite("acc_v", &rl2::DiffDriveSettings::acc_v)
      .def_readwrite("acc_w", &rl2::DiffDriveSettings::acc_w);

  py::class_<rl2::OdometrySettings>(m, "OdometrySettings")
      .def(py::init<>())
      .def_readwrite("alpha1", &rl2::OdometrySettings::alpha1)
      .def_readwrite("alpha2", &rl2::OdometrySettings::alpha2)
      .def_readwrite("alpha3", &rl2::OdometrySettings::alpha3)
      .def_readwrite("alpha4", &rl2::OdometrySettings::alpha4)
      .def_readwrite("slip_rate", &rl2::OdometrySettings::slip_rate)
      .def_readwrite("slip_duration", &rl2::OdometrySettings::slip_duration)
      .def_readwrite("slip_fraction", &rl2::OdometrySettings::slip_fraction);

  py::class_<rl2::WorldSettings>(m, "WorldSettings")
      .def(py::init<>())
      .def_readwrite("dt", &rl2::WorldSettings::dt)
      .def_readwrite("lidar", &rl2::WorldSettings::lidar)
      .def_readwrite("crowd", &rl2::WorldSettings::crowd)
      .def_readwrite("robot", &rl2::WorldSettings::robot)
      .def_readwrite("odometry", &rl2::WorldSettings::odometry)
      .def("validate", [](const rl2::WorldSettings& s) { valueErrors([&] { s.validate(); }); });

  py::enum_<rl2::FlowMode>(m, "FlowMode")
      .value("LOOP", rl2::FlowMode::kLoop)
      .value("PINGPONG", rl2::FlowMode::kPingPong)
      .value("RESPAWN", rl2::FlowMode::kRespawn);

  py::class_<rl2::Flow>(m, "Flow")
      .def(py::init([](DArray waypoints, double spread, double weight, rl2::FlowMode mode, std::string name) {
             if (waypoints.ndim() != 2 || waypoints.shape(1) != 2 || waypoints.shape(0) < 2) {
               throw py::value_error("flow '" + name + "': waypoints must be an [N >= 2, 2] array");
             }
             rl2::Flow f;
             f.waypoints.assign(waypoints.data(), waypoints.data() + waypoints.size());
             f.spread = spread;
             f.weight = weight;
             f.mode = mode;
             f.name = std::move(name);
             return f;
           }),
           py::arg("waypoints"), py::arg("spread") = 1.0, py::arg("weight") = 1.0,
           py::arg("mode") = rl2::FlowMode::kPingPong, py::arg("name") = "")
      .def_readonly("name", &rl2::Flow::name)
      .def_readonly("spread", &rl2::Flow::spread)
      .def_readonly("weight", &rl2::Flow::weight)
      .def_readonly("mode", &rl2::Flow::mode);

  py::class_<rl2::RecordedTrack>(m, "RecordedTrack", "One recorded person (rl2/crowd_replay.h)")
      .def(py::init([](uint32_t id, double t0, double dt, const DArray& xy, double radius) {
             if (xy.ndim() != 2 || xy.shape(1) != 2 || xy.shape(0) < 1)
               throw py::value_error("recorded track " + std::to_string(id) + ": xy must be an [N, 2] array (N >= 1)");
             rl2::RecordedTrack t;
             t.id = id;
             t.t0 = t0;
             t.dt = dt;
             t.xy.assign(xy.data(), xy.data() + xy.size());
             t.radius = radius;
             valueErrors([&] { t.validate(); });
             return t;
           }),
           py::arg("id"), py::arg("t0"), py::arg("dt"), py::arg("xy"), py::arg("radius") = 0.25,
           "id, first time t0 [s], dt [s] between positions, xy [N, 2] [m], body radius [m]")
      .def_readonly("id", &rl2::RecordedTrack::id)
      .def_readonly("t0", &rl2::RecordedTrack::t0)
      .def_readonly("dt", &rl2::RecordedTrack::dt)
      .def_readonly("radius", &rl2::RecordedTrack::radius)
      .def_property_readonly("t_end", &rl2::RecordedTrack::tEnd)
      .def("at", [](const rl2::RecordedTrack& t, double time) {
             double x, y;
             t.at(time, &x, &y);
             return py::make_tuple(x, y);
           }, py::arg("t"), "(x, y) [m] at time t [s] (clamped to the track), interpolated");

  py::class_<World>(m, "World", "Lockstep crowd world: pedestrians, robots, odometry, lidar")
      .def(py::init([](const rl2::OccupancyGrid& grid, const rl2::WorldSettings& settings, std::vector<rl2::Flow> flows,
                       int pedestrians, DArray robot_starts, uint64_t seed) {
             auto g = std::make_shared<const rl2::OccupancyGrid>(grid);
             const auto starts = posesFrom(robot_starts, "robot_starts");
             std::unique_ptr<World> w;
             valueErrors([&] {
               py::gil_scoped_release release;
               w = std::make_unique<World>(g, settings, std::move(flows), pedestrians, starts, seed);
             });
             return w;
           }),
           py::arg("grid"), py::arg("settings"), py::arg("flows"), py::arg("pedestrians"), py::arg("robot_starts"),
           py::arg("seed") = 0)
      .def("step", &stepWorld, py::arg("cmds"), "Advance one dt with [R, 2] commands (v [m/s], w [rad/s])")
      .def("set_recording",
           [](World& w, const std::vector<rl2::RecordedTrack>& tracks, const std::string& mode, double start_time) {
             valueErrors([&] {
               w.setRecording(std::make_shared<const std::vector<rl2::RecordedTrack>>(tracks), rl2::replayModeFrom(mode),
                              start_time);
             });
           },
           py::arg("tracks"), py::arg("mode"), py::arg("start_time"),
           "recorded people instead of the simulated ones ([RecordedTrack], mode replay | reactive, the recording's "
           "time [s] to start at; rl2/crowd_replay.h)")
      .def_property_readonly("replay_clock",
                             [](const World& w) -> py::object {
                               if (!w.crowd().replaying()) return py::none();
                               return py::float_(w.crowd().replayClock());
                             },
                             "[s] the recording's clock (None: simulated people)")
      .def_property_readonly("tracks_to_come", [](const World& w) { return w.crowd().tracksToCome(); },
                             "recorded people not yet in the scene (not begun, or waiting for a free spot)")
      .def("reset_robot",
           [](World& w, int i, DArray pose) {
             if (pose.size() != 3) throw py::value_error("pose must be (x, y, yaw)");
             const double* p = pose.data();
             valueErrors([&] { w.resetRobot(i, rl2::Pose2D{p[0], p[1], p[2]}); });
           },
           py::arg("robot"), py::arg("pose"))
      .def("predict_clearance", &predictClearance, py::arg("robot"), py::arg("cmds"), py::arg("people_radius") = 0.0,
           "What-if rollouts (privileged; rl2/world_prediction.h): cmds [C, K, 2] (v, w) per candidate and "
           "step, each rolled on its own copy of the crowd, which reacts to the robot; returns (clearance [C, K]: "
           "least gap [m] to people and the map in each step, <= 0 is contact; poses [C, K, 3]). people_radius > 0: "
           "only the people that close to the robot take part (faster). The World is not changed.")
      .def("hits_wall", &World::hitsWall, py::arg("x"), py::arg("y"), py::arg("radius"))
      .def_property_readonly("num_robots", &World::numRobots)
      .def_property_readonly("time", &World::time)
      .def_property_readonly("steps", &World::steps)
      .def_property_readonly("settings", &World::settings)
      .def_property_readonly("rejected_commands", &World::rejectedCommands)
      .def_property_readonly("clamped_commands", &World::clampedCommands)
      .def_property_readonly("memory_bytes", &World::memoryBytes)
      .def_property_readonly("ray_caster", &World::rayCaster, py::return_value_policy::reference_internal)
      .def_property_readonly("distance_field", &World::distanceField, py::return_value_policy::reference_internal)
      .def_property_readonly("scans", [](const World& w) {
        const int beams = w.settings().lidar.beams;
        auto a = matrix<float>(w.numRobots(), beams);
        std::copy(w.scans().begin(), w.scans().end(), a.mutable_data());
        return a;
      }, "[R, beams] float32 readings (REP 117: +inf beyond range_max, -inf below range_min)")
      .def_property_readonly("true_poses", [](const World& w) {
        auto a = matrix<double>(w.numRobots(), 3);
        auto o = a.mutable_unchecked<2>();
        for (int i = 0; i < w.numRobots(); ++i) {
          o(i, 0) = w.robot(i).pose.x;
          o(i, 1) = w.robot(i).pose.y;
          o(i, 2) = w.robot(i).pose.yaw;
        }
        return a;
      }, "[R, 3] ground-truth poses in the map frame")
      .def_property_readonly("velocities", [](const World& w) {
        auto a = matrix<double>(w.numRobots(), 2);
        auto o = a.mutable_unchecked<2>();
        for (int i = 0; i < w.numRobots(); ++i) {
          o(i, 0) = w.robot(i).v;
          o(i, 1) = w.robot(i).w;
        }
        return a;
      }, "[R, 2] true (v, w)")
      .def_property_readonly("odom_poses", [](const World& w) {
        auto a = matrix<double>(w.numRobots(), 3);
        auto o = a.mutable_unchecked<2>();
        for (int i = 0; i < w.numRobots(); ++i) {
          o(i, 0) = w.odometry(i).pose().x;
          o(i, 1) = w.odometry(i).pose().y;
          o(i, 2) = w.odometry(i).pose().yaw;
        }
        return a;
      }, "[R, 3] odometry poses in the odom frame (noisy, drifting)")
      .def_property_readonly("odom_twists", [](const World& w) {
        auto a = matrix<double>(w.numRobots(), 2);
        auto o = a.mutable_unchecked<2>();
        for (int i = 0; i < w.numRobots(); ++i) {
          o(i, 0) = w.odomV(i);
          o(i, 1) = w.odomW(i);
        }
        return a;
      }, "[R, 2] (v, w) measured by odometry over the last step")
      .def_property_readonly("slipping", [](const World& w) {
        auto a = vector1d<bool>(w.numRobots());
        for (int i = 0; i < w.numRobots(); ++i) a.mutable_data()[i] = w.slipping(i);
        return a;
      })
      .def_property_readonly("pedestrians", [](const World& w) {
        const auto& ps = w.crowd().pedestrians();
        auto a = matrix<double>(ps.size(), 7);
        auto o = a.mutable_unchecked<2>();
        for (size_t i = 0; i < ps.size(); ++i) {
          const auto& p = ps[i];
          o(i, 0) = p.x; o(i, 1) = p.y; o(i, 2) = p.vx; o(i, 3) = p.vy; o(i, 4) = p.radius;
          o(i, 5) = p.id; o(i, 6) = p.flow;
        }
        return a;
      }, "[P, 7] pedestrians: x, y, vx, vy, radius, id, flow")
      .def_property_readonly("pedestrian_intents", [](const World& w) {
        const auto& ps = w.crowd().pedestrians();
        auto a = matrix<double>(ps.size(), 3);
        auto o = a.mutable_unchecked<2>();
        for (size_t i = 0; i < ps.size(); ++i) {
          double ex, ey;
          w.crowd().desiredDirection(ps[i], &ex, &ey);
          o(i, 0) = ps[i].v0; o(i, 1) = ex; o(i, 2) = ey;
        }
        return a;
      }, "[P, 3] what each pedestrian wants (privileged; rows as in pedestrians): preferred speed v0 "
         "[m/s] and the unit direction it heads for now (hx, hy)")
      .def_property_readonly("collisions", [](const World& w) {
        py::list out;
        static const char* kinds[] = {"wall", "pedestrian", "robot"};
        for (const auto& c : w.collisions()) {
          py::dict d;
          d["robot"] = c.robot;
          d["kind"] = kinds[c.kind];
          d["other"] = c.other;
          d["x"] = c.x;
          d["y"] = c.y;
          d["by_robot"] = c.by_robot;
          out.append(d);
        }
        return out;
      }, "collisions of the last step: dicts with robot, kind (wall|pedestrian|robot), other, x, y, by_robot "
         "(False when a pedestrian walked into the robot)");

  py::class_<rl2::NavigationField>(m, "NavigationField", "Geodesic distance / direction to a goal region")
      .def(py::init([](const rl2::DistanceField& df, double x, double y, double radius, double clearance, double cell,
                       bool directions) {
             std::unique_ptr<rl2::NavigationField> f;
             py::gil_scoped_release release;
             valueErrors([&] {
               f = std::make_unique<rl2::NavigationField>(df, x, y, radius, clearance, cell, directions);
             });
             return f;
           }),
           py::arg("distance_field"), py::arg("x"), py::arg("y"), py::arg("radius"), py::arg("clearance"),
           py::arg("cell") = 0.2, py::arg("directions") = true, py::keep_alive<1, 2>(),
           "directions=False: distances only (the pedestrians' walking directions are not computed; ~40 % less time)")
      .def("distance", &rl2::NavigationField::distance, py::arg("x"), py::arg("y"));

  m.def("step_worlds",
        [](std::vector<World*> worlds, std::vector<DArray> cmds) {
          if (worlds.size() != cmds.size()) throw py::value_error("one cmds array per world");
          for (size_t k = 0; k < worlds.size(); ++k) {
            if (cmds[k].ndim() != 2 || cmds[k].shape(0) != worlds[k]->numRobots() || cmds[k].shape(1) != 2) {
              throw py::value_error("cmds[" + std::to_string(k) + "] has the wrong shape");
            }
          }
          py::gil_scoped_release release;
          for (size_t k = 0; k < worlds.size(); ++k) worlds[k]->step(cmds[k].data());
        },
        py::arg("worlds"), py::arg("cmds"), "Step many worlds in one call (no Python between them)");
}
