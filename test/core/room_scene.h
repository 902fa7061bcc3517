/// @file room_scene.h
/// @brief Test fixtures shared by the crowd tests: a 20 m x 20 m walled room, people, and a
/// brute-force lidar scan of the room and of circles.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "rl2/crowd.h"
#include "rl2/distance_field.h"
#include "rl2/occupancy_grid.h"
#include "rl2/ray_caster.h"

namespace rl2_test {

using namespace rl2;

inline constexpr double kPi = 3.14159265358979323846;

/// 20 m x 20 m room (walls on the border).
inline std::shared_ptr<const OccupancyGrid> room() {
  auto g = std::make_shared<OccupancyGrid>(400, 400, 0.05, Pose2D{}, OccupancyGrid::kFree);
  for (int i = 0; i < 400; ++i) {
    g->set(i, 0, OccupancyGrid::kOccupied);
    g->set(i, 399, OccupancyGrid::kOccupied);
    g->set(0, i, OccupancyGrid::kOccupied);
    g->set(399, i, OccupancyGrid::kOccupied);
  }
  return g;
}

/// The room with the distance field and ray caster a Crowd refers to.
struct RoomWorld {
  std::shared_ptr<const OccupancyGrid> grid = room();
  DistanceField df{*grid};
  RayCaster caster{*grid, 10.0};
};

inline Pedestrian person(double x, double y, double vx, double vy, double r = 0.25) {
  Pedestrian p;
  p.x = x;
  p.y = y;
  p.vx = vx;
  p.vy = vy;
  p.radius = r;
  return p;
}

/// A scan from (rx, ry, yaw) of the room's walls and of circles (x, y, r), by brute force:
/// the nearest intersection of each beam with the circles, else with the room's inner wall
/// faces (x, y in [0.05, 19.95]); every reading is clipped at range_max.
inline std::vector<float> scanOf(double rx, double ry, double yaw, const std::vector<Pedestrian>& circles, int beams,
                          double range_max) {
  std::vector<float> out(static_cast<size_t>(beams));
  for (int i = 0; i < beams; ++i) {
    const double a = yaw - kPi + (i + 0.5) * 2 * kPi / beams, dx = std::cos(a), dy = std::sin(a);
    double best = 1e9;
    const double lo = 0.05, hi = 19.95;  // the room's inner faces
    if (dx > 1e-12) best = std::min(best, (hi - rx) / dx);
    if (dx < -1e-12) best = std::min(best, (lo - rx) / dx);
    if (dy > 1e-12) best = std::min(best, (hi - ry) / dy);
    if (dy < -1e-12) best = std::min(best, (lo - ry) / dy);
    for (const Pedestrian& c : circles) {
      const double fx = rx - c.x, fy = ry - c.y, b = fx * dx + fy * dy, q = fx * fx + fy * fy - c.radius * c.radius;
      const double disc = b * b - q;
      if (disc < 0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0) best = std::min(best, t);
    }
    out[i] = static_cast<float>(std::min(best, range_max));
  }
  return out;
}

}  // namespace rl2_test
