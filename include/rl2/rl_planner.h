/// @file rl_planner.h
/// @brief The RL local planner at run time (ROS-free): the last `frames` scans (every
/// `frame_stride`-th of the recent ones), the trained
/// actor's mean command toward a goal through the final-approach rule, and critic scores of
/// candidate goals. The ROS LocalPlanner nodelet and rl2.learn.rl_policy.RlPolicy (the in-process
/// benchmark) both drive this class.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "rl2/final_approach.h"
#include "rl2/policy_network.h"

namespace rl2 {

struct RlPlannerSettings {
  PolicyNetworkSettings network;       ///< the trained network's layout and limits
  double max_range = 6.0;              ///< [m] readings are clipped here (the training lidar's range)
  int frame_stride = 1;                ///< the stacked frames are scans t, t-s, ..., t-(frames-1)s
                                       ///< (s = this; 1 = consecutive scans, Long et al.)
  bool final_approach = true;          ///< drive onto goals closer than final.radius geometrically
  FinalApproachSettings final;         ///< (its w_max is the network's)

  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

class RlPlanner {
 public:
  RlPlanner(const RlPlannerSettings& settings, const WeightMap& weights);

  /// A policy exported by rl2.learn.policy.export_safetensors: the weights and, in its metadata,
  /// the network configuration. Throws std::runtime_error naming the file when it is
  /// missing, corrupt or not an rl2 policy.
  static RlPlanner fromFile(const std::string& path, bool final_approach = true);

  const RlPlannerSettings& settings() const { return s_; }

  /// Forgets the scan history.
  void reset();

  /// Adds one scan (REP 117 ranges [m], any start angle and increment: resampled to the
  /// training layout). Throws std::invalid_argument("bad scan: ...") for an unusable one
  /// (see scanProblem), which is not added.
  void pushScan(const float* ranges, size_t n, double angle_min, double angle_increment);
  /// Adds one scan already in the training layout (settings().network.beams readings [m] at
  /// -pi + 2 pi i / beams in the robot frame: rl2::toBaseLayout); std::invalid_argument for
  /// another size.
  void pushLayout(std::vector<float> layout);
  bool hasScan() const { return have_scan_; }

  /// Goal (x, y) [m] in the robot frame and the measured (v, w) -> command (v, w): the
  /// actor's mean, then the final-approach rule (when on). Throws std::logic_error before
  /// the first scan, std::invalid_argument on non-finite input.
  std::pair<double, double> act(double goal_x, double goal_y, double v, double w);

  /// The actor's mean alone (no final-approach rule).
  std::pair<double, double> actorMean(double goal_x, double goal_y, double v, double w);

  /// [K, 2] goals [m] in the robot frame -> [K] critic values for the latest observation.
  Eigen::VectorXf scoreGoals(const PolicyNetwork::RowMatrix& goals, double v, double w);

  /// frames x beams in [0, 1], oldest first: the network's input (every frame_stride-th scan)
  const std::vector<float>& frames() const { return frames_; }
  const std::vector<float>& ranges() const { return ranges_; }  ///< the latest scan [m], training layout
  /// The actor-critic (a copy can score goals on another thread, from a copy of frames()).
  const PolicyNetwork& network() const { return net_; }

 private:
  void requireScan() const;

  RlPlannerSettings s_;
  PolicyNetwork net_;
  FinalApproach final_;
  std::vector<float> history_;  ///< the last (frames - 1) * frame_stride + 1 scans, oldest first
  std::vector<float> frames_, ranges_;
  bool have_scan_ = false;
};

}  // namespace rl2
