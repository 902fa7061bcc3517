/// @file dwa.h
/// @brief Dynamic Window Approach local planner with dwa_local_planner's semantics and
/// parameter names: sample (v, w) in the window reachable within one control period,
/// forward-simulate each for sim_time, drop trajectories that hit lethal or inscribed
/// cells, and score the rest by path distance, goal distance and obstacle cost (the
/// first two from distance maps grown over the local costmap from the global path and
/// from the local goal, as base_local_planner's MapGrid), plus dwa's alignment critics
/// at forward_point_distance; oscillation suppression as dwa's OscillationCostFunction; the
/// footprint scaled with speed as base_local_planner's ObstacleCostFunction (above scaling_speed
/// it grows linearly to 1 + max_scaling_factor at max_vel_x: a trajectory is refused where a cell
/// is closer to a lethal one than the scaled padded radius, read back from the inflation cost).
#pragma once

#include <string>
#include <vector>

#include "rl2/costmap.h"
#include "rl2/pose2d.h"

namespace rl2 {

struct DwaSettings {
  double max_vel_x = 0.55;          ///< [m/s]
  double min_vel_x = 0.0;           ///< [m/s]
  double max_vel_theta = 1.0;       ///< [rad/s] (max_rot_vel)
  double min_vel_theta = -1.0;      ///< [rad/s]
  double acc_lim_x = 2.5;           ///< [m/s^2]
  double acc_lim_theta = 3.2;       ///< [rad/s^2]
  double sim_time = 1.7;            ///< [s]
  double sim_granularity = 0.025;   ///< [m] step between checked points
  int vx_samples = 6;               ///< (dwa default 3)
  int vth_samples = 20;
  double controller_frequency = 20.0;  ///< [Hz] window = acc * 1 / frequency
  double path_distance_bias = 32.0;
  double goal_distance_bias = 24.0;
  double occdist_scale = 0.01;
  double forward_point_distance = 0.325;  ///< [m]
  double oscillation_reset_dist = 0.05;   ///< [m]
  double oscillation_reset_angle = 0.2;   ///< [rad]
  double scaling_speed = 0.25;      ///< [m/s] above this the footprint grows with speed
  double max_scaling_factor = 0.2;  ///< footprint scale at max_vel_x = 1 + this
  double xy_goal_tolerance = 0.1;   ///< [m]
  void validate() const;
};

struct DwaResult {
  bool ok = false;          ///< a valid trajectory was found
  double v = 0.0, w = 0.0;  ///< command [m/s, rad/s] (0 when !ok)
  double cost = 0.0;
  int valid = 0, evaluated = 0;
  std::string error;
};

class DwaPlanner {
 public:
  explicit DwaPlanner(const DwaSettings& s = DwaSettings{});
  /// Sets the global path (x, y interleaved, map frame) to follow.
  void setPlan(const std::vector<double>& path);
  /// One control cycle from `pose` with current velocity (v, w) on the local costmap.
  DwaResult computeVelocity(const Costmap& local, const Pose2D& pose, double v, double w);
  const DwaSettings& settings() const { return s_; }

 private:
  void buildMaps(const Costmap& cm);
  double score(const Costmap& cm, const Pose2D& pose, double v, double w, bool* valid) const;
  /// The least cost that blocks a trajectory at speed v: a cell within the speed-scaled
  /// padded radius of a lethal cell (kInscribed at and below scaling_speed).
  uint8_t blockingCost(const Costmap& cm, double v) const;
  /// [m] from (x, y) to the nearest lethal cell's centre, at most the padded radius + a cell.
  double lethalClearance(const Costmap& cm, double x, double y) const;
  /// [m] how far the clearance of an escape from the inscribed zone may dip below the most it
  /// reached (the nearest cell centre changes as the robot moves along an obstacle)
  static constexpr double kClearanceSlack = 0.005;

  DwaSettings s_;
  std::vector<double> plan_;
  std::vector<float> path_dist_, goal_dist_;  // cells, over the local costmap
  std::vector<int> queue_;
  int w_ = 0, h_ = 0;
  double forward_point_ = 0.325;
  bool final_approach_ = false;
  // Oscillation suppression state.
  int last_w_sign_ = 0;
  bool flip_blocked_ = false;
  double osc_x_ = 0.0, osc_y_ = 0.0, osc_yaw_ = 0.0;
};

}  // namespace rl2
