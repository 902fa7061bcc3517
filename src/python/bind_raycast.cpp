// Bindings: distance field, ray caster (batch), lidar noise, reference casters.
#include <cmath>
#include <limits>

#include "bindings.h"
#include "rl2/distance_field.h"
#include "rl2/lidar.h"
#include "rl2/ray_caster.h"
#include "rl2/ray_reference.h"

namespace {

using rl2::Circle;
using rl2::OccupancyGrid;
using rl2::Pose2D;
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

void requireShape(const DArray& a, int cols, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != cols) {
    throw py::value_error(std::string(name) + " must be an [N, " + std::to_string(cols) + "] array");
  }
}

std::vector<Circle> toCircles(const py::object& obj) {
  std::vector<Circle> out;
  if (obj.is_none()) return out;
  DArray a = obj.cast<DArray>();
  if (a.size() == 0) return out;
  requireShape(a, 3, "circles");
  auto c = a.unchecked<2>();
  out.resize(static_cast<size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[i] = Circle{c(i, 0), c(i, 1), c(i, 2)};
  return out;
}

rl2::ScanGeometry geometry(int beams, double angle_min, double angle_increment, double max_range) {
  if (beams < 1) throw py::value_error("beams must be >= 1");
  if (!(angle_increment > 0.0) || !std::isfinite(angle_min)) throw py::value_error("bad scan angles");
  rl2::ScanGeometry g;
  g.beams = beams;
  g.angle_min = angle_min;
  g.angle_increment = angle_increment;
  g.max_range = max_range;
  return g;
}

template <typename F>
py::array_t<float> perRay(const DArray& rays, F&& f) {
  requireShape(rays, 3, "rays (x, y, angle)");
  const py::ssize_t n = rays.shape(0);
  auto out = vector1d<float>(n);
  auto r = rays.unchecked<2>();
  float* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) o[i] = f(r(i, 0), r(i, 1), r(i, 2));
  }
  return out;
}

}  // namespace

void bindRayCaster(py::module_& m) {
  py::class_<rl2::DistanceField>(m, "DistanceField",
                                 "Exact Euclidean distance [m] from each cell centre to the nearest obstacle cell")
      .def(py::init([](const OccupancyGrid& g, int occupied_threshold, bool unknown_is_obstacle) {
             return rl2::DistanceField(g, rl2::ObstaclePolicy{occupied_threshold, unknown_is_obstacle});
           }),
           py::arg("grid"), py::arg("occupied_threshold") = 65, py::arg("unknown_is_obstacle") = true,
           py::keep_alive<1, 2>())
      .def_property_readonly("data", [](const rl2::DistanceField& df) {
        py::array_t<float> a({df.height(), df.width()});
        std::copy(df.data().begin(), df.data().end(), a.mutable_data());
        return a;
      })
      .def("at", [](const rl2::DistanceField& df, DArray xy) {
        requireShape(xy, 2, "points");
        auto out = vector1d<float>(xy.shape(0));
        auto p = xy.unchecked<2>();
        for (py::ssize_t i = 0; i < xy.shape(0); ++i) out.mutable_data()[i] = df.at(p(i, 0), p(i, 1));
        return out;
      }, py::arg("points"), "[N, 2] world points -> [N] distances [m] (0 off the map)");

  py::class_<rl2::RayCaster>(m, "RayCaster", "Batch lidar ray casting against a grid and circles")
      .def(py::init([](const OccupancyGrid& g, double max_range, int occupied_threshold, bool unknown_is_obstacle) {
             try {
               return std::make_unique<rl2::RayCaster>(g, max_range,
                                                       rl2::ObstaclePolicy{occupied_threshold, unknown_is_obstacle});
             } catch (const std::invalid_argument& e) {
               throw py::value_error(e.what());
             }
           }),
           py::arg("grid"), py::arg("max_range") = 6.0, py::arg("occupied_threshold") = 65,
           py::arg("unknown_is_obstacle") = true, py::keep_alive<1, 2>())
      .def_property_readonly("max_range", &rl2::RayCaster::maxRange)
      .def_property_readonly("memory_bytes", &rl2::RayCaster::memoryBytes)
      .def("cast_rays", [](const rl2::RayCaster& rc, DArray rays) {
             return perRay(rays, [&](double x, double y, double a) { return rc.cast(x, y, a); });
           }, py::arg("rays"),
           "[N, 3] (x, y, angle) -> [N] distances [m] to the first obstacle cell; +inf = none in range")
      .def("cast_scans",
           [](const rl2::RayCaster& rc, DArray poses, int beams, double angle_min, double angle_increment,
              py::object circles) {
             requireShape(poses, 3, "poses (x, y, yaw)");
             const auto geom = geometry(beams, angle_min, angle_increment, rc.maxRange());
             const std::vector<Circle> cs = toCircles(circles);
             const py::ssize_t n = poses.shape(0);
             py::array_t<float> out({n, static_cast<py::ssize_t>(beams)});
             auto p = poses.unchecked<2>();
             float* o = out.mutable_data();
             std::vector<Pose2D> ps(static_cast<size_t>(n));
             for (py::ssize_t i = 0; i < n; ++i) ps[i] = Pose2D{p(i, 0), p(i, 1), p(i, 2)};
             {
               py::gil_scoped_release release;
               for (py::ssize_t i = 0; i < n; ++i) {
                 float* row = o + i * beams;
                 rc.castScan(ps[i], geom, row);
                 if (!cs.empty()) rl2::RayCaster::castCircles(ps[i], geom, cs.data(), static_cast<int>(cs.size()), row);
               }
             }
             return out;
           },
           py::arg("poses"), py::arg("beams") = 360, py::arg("angle_min") = -M_PI,
           py::arg("angle_increment") = 2.0 * M_PI / 360.0, py::arg("circles") = py::none(),
           "[N, 3] poses -> [N, beams] true ranges [m] (no noise; +inf = no hit in range), "
           "against the map and optional [M, 3] circles (x, y, r)");

  m.def("set_simd_level",
        [](const std::string& name) {
          rl2::SimdLevel want;
          if (name == "auto") want = rl2::SimdLevel::kAuto;
          else if (name == "scalar") want = rl2::SimdLevel::kScalar;
          else if (name == "avx2") want = rl2::SimdLevel::kAvx2;
          else if (name == "avx512") want = rl2::SimdLevel::kAvx512;
          else throw py::value_error("simd level must be auto, scalar, avx2 or avx512");
          static const char* names[] = {"auto", "scalar", "avx2", "avx512"};
          return std::string(names[static_cast<int>(rl2::setSimdLevel(want))]);
        },
        py::arg("level"), "Force the scan kernel's instruction set (process-wide); returns the one in effect");

  m.def("reference_cast_per_cell",
        [](const OccupancyGrid& g, DArray rays, double max_range) {
          const rl2::ObstaclePolicy policy;
          return perRay(rays, [&](double x, double y, double a) {
            return rl2::reference::castPerCell(g, policy, x, y, a, max_range);
          });
        },
        py::arg("grid"), py::arg("rays"), py::arg("max_range") = 6.0,
        "Reference per-cell traversal (Amanatides-Woo), for tests and benchmark ratios");
  py::class_<rl2::reference::PlainMarcher>(m, "PlainMarcher",
                                            "Plain distance-field ray marcher (approximate), the speed baseline")
      .def(py::init<const rl2::DistanceField&, double>(), py::arg("distance_field"), py::arg("max_range") = 6.0,
           py::keep_alive<1, 2>())
      .def("cast_rays", [](const rl2::reference::PlainMarcher& pm, DArray rays) {
             return perRay(rays, [&](double x, double y, double a) { return pm.cast(x, y, a); });
           }, py::arg("rays"), "[N, 3] (x, y, angle) -> [N] distances [m]");
}
