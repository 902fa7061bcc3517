/// @file global_planner.h
/// @brief Grid path planning over costmap costs with global_planner/navfn semantics:
/// Dijkstra or A*, 8-connected, step cost = length * (neutral_cost + cost_factor * cost),
/// lethal and inscribed cells untraversable, goal tolerance, an expansion budget; plus the
/// sub-goal (look-ahead point) handed to the local planner.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "rl2/costmap.h"

namespace rl2 {

struct PlannerSettings {
  bool use_astar = true;          ///< global_planner use_dijkstra = !use_astar
  double neutral_cost = 50.0;     ///< global_planner neutral_cost
  double cost_factor = 3.0;       ///< global_planner cost_factor
  bool allow_unknown = true;      ///< plan through unknown (255) cells
  double default_tolerance = 0.5; ///< [m] move_base's planner goal tolerance
  long max_expansions = 20000000; ///< give up after this many expansions (timeout)
  void validate() const;
};

struct PlanResult {
  bool ok = false;
  std::string error;            ///< why not, when !ok
  std::vector<double> path;     ///< x0, y0, x1, y1, ... [m] from start to goal
  double cost = 0.0;            ///< accumulated cost
  long expansions = 0;
  double goal_x = 0.0, goal_y = 0.0;  ///< the goal actually planned to (within tolerance)
};

class GlobalPlanner {
 public:
  explicit GlobalPlanner(const PlannerSettings& s = PlannerSettings{});
  /// Plans from (sx, sy) to (gx, gy) [m]. A goal in an untraversable cell is moved to
  /// the nearest traversable cell within `tolerance` (< 0: default_tolerance); never
  /// throws: failures come back with ok = false and a reason.
  PlanResult plan(const Costmap& cm, double sx, double sy, double gx, double gy, double tolerance = -1.0);
  const PlannerSettings& settings() const { return s_; }

 private:
  PlannerSettings s_;
  std::vector<float> g_;
  std::vector<int> parent_;
  std::vector<uint32_t> stamp_;
  uint32_t generation_ = 0;
  std::vector<std::pair<uint32_t, int>> buckets_[33];  // radix heap
};

/// The point `lookahead` metres along `path` (x, y interleaved) ahead of the path point
/// nearest to (x, y); the path's last point when it is closer than that.
void lookAhead(const std::vector<double>& path, double x, double y, double lookahead, double* out_x, double* out_y);

}  // namespace rl2
