/// @file policy_network.h
/// @brief Inference of the RL planner's actor-critic (rl2/policy.py's ActorCritic, after
/// Long et al., ICRA 2018) in plain C++: the same layers, the same weights, one observation
/// per call.
///
/// Training stays in torch (batches of thousands of observations); at run time the planner
/// evaluates one observation every 0.1 s, and there torch's per-operator dispatch and cold
/// caches cost ~2 ms where the arithmetic is ~1 M multiply-adds. This class does the same
/// arithmetic with preallocated buffers: the ROS local planner and the in-process benchmark
/// both call it (through rl2._core), so they run the same implementation.
///
/// Layers of each tower (actor and critic have one each, with their own weights):
/// Conv1d(frames->32, k5, s2) -> ReLU -> Conv1d(32->32, k3, s2) -> ReLU -> flatten
/// (channel-major, as torch) -> FC 256 -> ReLU -> concat(goal / goal_scale clipped to
/// +-goal_clip, v / v_max, w / w_max) -> FC 128 -> ReLU -> head. Actor means:
/// v = v_max * sigmoid(h0), w = w_max * tanh(h1); critic: the scalar h0.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace rl2 {

struct PolicyNetworkSettings {
  int beams = 360;           ///< lidar beams per scan
  int frames = 3;            ///< stacked scans
  double v_max = 1.0;        ///< [m/s] actor's forward speed limit
  double w_max = 1.0;        ///< [rad/s] actor's turn-rate limit
  double goal_scale = 3.0;   ///< [m] goal coordinates are divided by this
  double goal_clip = 3.0;    ///< scaled goal coordinates are clipped to [-goal_clip, goal_clip]

  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

/// A weight tensor: its shape (torch's) and its values, row-major (C order).
struct WeightTensor {
  std::vector<int> shape;
  std::vector<float> values;
};

/// Weights by their torch state-dict names ("actor.conv1.weight", "critic.fc2.bias", ...).
using WeightMap = std::map<std::string, WeightTensor>;

/// The tensor `name` of `weights` with exactly `shape` and finite values; throws
/// std::invalid_argument naming it when it is missing, misshapen or not finite.
const WeightTensor& requireTensor(const WeightMap& weights, const std::string& name, const std::vector<int>& shape);

/// The network's (goal, velocity) inputs as the towers take them (the torch model's
/// normalize_goal / normalize_vel): goal / goal_scale clipped to +-goal_clip, and
/// (v / v_max, w / w_max).
Eigen::Vector2f normalizedGoal(const PolicyNetworkSettings& s, float gx, float gy);
Eigen::Vector2f normalizedVelocity(const PolicyNetworkSettings& s, float v, float w);
/// The actor head's two outputs -> its mean command (v_max * sigmoid(h0), w_max * tanh(h1)).
Eigen::Vector2f actorCommand(const PolicyNetworkSettings& s, float h0, float h1);

/// Lengths after the towers' two strided convolutions (k5 s2, then k3 s2) of `beams` readings.
int convolvedLength1(int beams);
int convolvedLength2(int beams);

class PolicyNetwork {
 public:
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// Takes the actor.* and critic.* weights of a state dict (other entries, such as
  /// log_std, are ignored); throws std::invalid_argument naming a missing or misshapen one.
  PolicyNetwork(const PolicyNetworkSettings& settings, const WeightMap& weights);

  const PolicyNetworkSettings& settings() const { return settings_; }

  /// scans: frames x beams values in [0, 1] (row-major, oldest frame first); goal (x, y)
  /// [m] in the robot frame; velocity (v, w) -> the actor's mean command (v, w).
  Eigen::Vector2f actorMean(const float* scans, const Eigen::Vector2f& goal, const Eigen::Vector2f& velocity);

  /// The critic's value of one observation for each of K goals ([K, 2] robot frame, m):
  /// the convolutional features are computed once.
  Eigen::VectorXf criticValues(const float* scans, const RowMatrix& goals, const Eigen::Vector2f& velocity);

 private:
  struct Conv {
    int in = 0, out = 0, kernel = 0, stride = 0;
    RowMatrix weight;         // out x (in * kernel), torch's [out, in, kernel] flattened
    Eigen::VectorXf bias;
  };
  struct Dense {
    RowMatrix weight;         // out x in
    Eigen::VectorXf bias;
  };
  struct Tower {
    Conv conv1, conv2;
    Dense fc1, fc2, head;
    // preallocated work buffers (one observation at a time: the class is not thread-safe)
    RowMatrix cols1, act1, cols2, act2;
    Eigen::VectorXf feat;
  };

  Tower loadTower(const std::string& prefix, const WeightMap& weights, int out) const;
  void features(Tower& t, const float* scans) const;
  /// [K, 4] normalized (goal, velocity) rows with the tower's features -> [K, out] head outputs.
  RowMatrix heads(const Tower& t, const RowMatrix& goals, const Eigen::Vector2f& velocity) const;

  PolicyNetworkSettings settings_;
  int n1_ = 0, n2_ = 0;  // lengths after conv1 and conv2
  Tower actor_, critic_;
};

}  // namespace rl2
