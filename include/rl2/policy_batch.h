/// @file policy_batch.h
/// @brief The RL planner's actor-critic (the layers and weights of rl2::PolicyNetwork /
/// rl2/policy.py) evaluated on a batch of observations: PPO's rollout collection.
///
/// A rollout evaluates both towers on every robot's observation each step. The
/// arithmetic (2.2 M multiply-adds per observation, two thirds of it in fc1) is the cost,
/// so this class lays the weights out for it: activations position-major, so that a
/// convolution's receptive field is one contiguous row, and every layer transposed for a
/// rows x 32-output-panel kernel that runs on AVX2/FMA units where the CPU has them
/// (checked at run time; portable loops otherwise). Results equal PolicyNetwork's to float
/// rounding (not bit for bit: the run-time planner keeps PolicyNetwork, so benchmark
/// episodes do not depend on this class).
#pragma once

#include <vector>

#include "rl2/policy_network.h"

namespace rl2 {

class PolicyBatch {
 public:
  /// The actor.* and critic.* weights of a state dict (as PolicyNetwork takes them);
  /// throws std::invalid_argument naming a missing or misshapen one. `simd` false: the
  /// portable loops even where the CPU has AVX2/FMA.
  PolicyBatch(const PolicyNetworkSettings& settings, const WeightMap& weights, bool simd = true);

  const PolicyNetworkSettings& settings() const { return settings_; }

  /// n observations: scans [n, frames, beams] in [0, 1], goals [n, 2] [m] robot frame,
  /// velocities [n, 2] (row-major) -> the actor's means [n, 2] and the critic's values [n].
  /// Uses its own buffers: several threads may call it at once. Throws
  /// std::invalid_argument on a non-finite input.
  void evaluate(int n, const float* scans, const float* goals, const float* velocities, float* means,
                float* values) const;

  /// Whether this instance runs the AVX2/FMA kernels (asked for and the CPU has them).
  bool vectorized() const { return simd_; }

 private:
  /// One tower; each weight matrix in panels of 32 outputs ([K][32] slices, contiguous).
  struct Tower {
    std::vector<float> conv1, conv1_bias;  // K = 5 * frames in patch order (tap, frame)
    std::vector<float> conv2, conv2_bias;  // K = 3 * 32 in patch order (tap, channel)
    std::vector<float> fc1, fc1_bias;      // K = n2 * 32 in order (position, channel), 256 outputs
    std::vector<float> fc2, fc2_bias;      // K = 256 + 4, 128 outputs
    std::vector<float> head, head_bias;    // [out][128] as torch's (out is 1 or 2)
    int out = 0;
  };
  Tower loadTower(const std::string& prefix, const WeightMap& weights, int out) const;
  /// inputs [n, 4] normalized (goal, velocity) -> head outputs [n, out].
  std::vector<float> run(const Tower& t, int n, const float* scans, const std::vector<float>& inputs) const;

  PolicyNetworkSettings settings_;
  bool simd_ = false;
  int n1_ = 0, n2_ = 0;
  Tower actor_, critic_;
};

}  // namespace rl2
