// PolicyNetwork against a direct, loop-by-loop evaluation of the same layers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "rl2/policy_batch.h"
#include "rl2/policy_network.h"

namespace {

using rl2::PolicyNetwork;
using rl2::PolicyNetworkSettings;
using rl2::WeightMap;
using rl2::WeightTensor;

WeightTensor randomTensor(std::vector<int> shape, std::mt19937& rng, float scale) {
  std::normal_distribution<float> n(0.0f, scale);
  WeightTensor t;
  t.shape = shape;
  size_t count = 1;
  for (int d : shape) count *= static_cast<size_t>(d);
  t.values.resize(count);
  for (float& v : t.values) v = n(rng);
  return t;
}

int convLength(int n, int k, int s) { return (n - k) / s + 1; }

WeightMap randomWeights(const PolicyNetworkSettings& s, std::mt19937& rng) {
  const int n2 = convLength(convLength(s.beams, 5, 2), 3, 2);
  WeightMap w;
  for (const char* p : {"actor.", "critic."}) {
    const std::string t(p);
    const int out = t == "actor." ? 2 : 1;
    w[t + "conv1.weight"] = randomTensor({32, s.frames, 5}, rng, 0.3f);
    w[t + "conv1.bias"] = randomTensor({32}, rng, 0.1f);
    w[t + "conv2.weight"] = randomTensor({32, 32, 3}, rng, 0.1f);
    w[t + "conv2.bias"] = randomTensor({32}, rng, 0.1f);
    w[t + "fc1.weight"] = randomTensor({256, 32 * n2}, rng, 0.02f);
    w[t + "fc1.bias"] = randomTensor({256}, rng, 0.1f);
    w[t + "fc2.weight"] = randomTensor({128, 260}, rng, 0.06f);
    w[t + "fc2.bias"] = randomTensor({128}, rng, 0.1f);
    w[t + "head.weight"] = randomTensor({out, 128}, rng, 0.1f);
    w[t + "head.bias"] = randomTensor({out}, rng, 0.1f);
  }
  return w;
}

// ---- the reference: each layer as the textbook formula, in double ----
std::vector<double> conv(const std::vector<double>& x, int in, int len, const WeightTensor& w, const WeightTensor& b,
                         int k, int s, int* out_len) {
  const int out = w.shape[0];
  const int n = convLength(len, k, s);
  std::vector<double> y(static_cast<size_t>(out) * n);
  for (int o = 0; o < out; ++o)
    for (int t = 0; t < n; ++t) {
      double acc = b.values[o];
      for (int i = 0; i < in; ++i)
        for (int j = 0; j < k; ++j) acc += w.values[(o * in + i) * k + j] * x[i * len + t * s + j];
      y[o * n + t] = std::max(acc, 0.0);
    }
  *out_len = n;
  return y;
}

std::vector<double> dense(const std::vector<double>& x, const WeightTensor& w, const WeightTensor& b, bool relu) {
  const int out = w.shape[0], in = w.shape[1];
  std::vector<double> y(out);
  for (int o = 0; o < out; ++o) {
    double acc = b.values[o];
    for (int i = 0; i < in; ++i) acc += w.values[o * in + i] * x[i];
    y[o] = relu ? std::max(acc, 0.0) : acc;
  }
  return y;
}

std::vector<double> referenceTower(const WeightMap& w, const std::string& p, const PolicyNetworkSettings& s,
                                   const std::vector<float>& scans, double gx, double gy, double v, double om) {
  std::vector<double> x(scans.begin(), scans.end());
  int n1 = 0, n2 = 0;
  x = conv(x, s.frames, s.beams, w.at(p + "conv1.weight"), w.at(p + "conv1.bias"), 5, 2, &n1);
  x = conv(x, 32, n1, w.at(p + "conv2.weight"), w.at(p + "conv2.bias"), 3, 2, &n2);
  x = dense(x, w.at(p + "fc1.weight"), w.at(p + "fc1.bias"), true);
  auto clip = [&](double g) { return std::max(-s.goal_clip, std::min(s.goal_clip, g / s.goal_scale)); };
  x.push_back(clip(gx));
  x.push_back(clip(gy));
  x.push_back(v / s.v_max);
  x.push_back(om / s.w_max);
  x = dense(x, w.at(p + "fc2.weight"), w.at(p + "fc2.bias"), true);
  return dense(x, w.at(p + "head.weight"), w.at(p + "head.bias"), false);
}

TEST(PolicyNetwork, MatchesTheLayerByLayerReference) {
  for (int frames : {1, 3}) {
    PolicyNetworkSettings s;
    s.frames = frames;
    s.beams = frames == 1 ? 97 : 360;  // an odd length exercises the strided tails
    s.v_max = 0.8;
    s.w_max = 1.5;
    std::mt19937 rng(7 + frames);
    const WeightMap w = randomWeights(s, rng);
    PolicyNetwork net(s, w);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::normal_distribution<double> g(0.0, 6.0);  // beyond goal_scale * goal_clip at times: the clip is tested
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<float> scans(static_cast<size_t>(s.frames) * s.beams);
      for (float& r : scans) r = u(rng);
      const Eigen::Vector2f goal(static_cast<float>(g(rng)), static_cast<float>(g(rng)));
      const Eigen::Vector2f vel(u(rng), 2 * u(rng) - 1);
      const auto ra = referenceTower(w, "actor.", s, scans, goal.x(), goal.y(), vel.x(), vel.y());
      const Eigen::Vector2f a = net.actorMean(scans.data(), goal, vel);
      EXPECT_NEAR(a.x(), s.v_max / (1 + std::exp(-ra[0])), 1e-5);
      EXPECT_NEAR(a.y(), s.w_max * std::tanh(ra[1]), 1e-5);
      PolicyNetwork::RowMatrix goals(5, 2);
      for (int i = 0; i < 5; ++i) goals.row(i) << static_cast<float>(g(rng)), static_cast<float>(g(rng));
      const Eigen::VectorXf values = net.criticValues(scans.data(), goals, vel);
      ASSERT_EQ(values.size(), 5);
      for (int i = 0; i < 5; ++i) {
        const auto rc = referenceTower(w, "critic.", s, scans, goals(i, 0), goals(i, 1), vel.x(), vel.y());
        EXPECT_NEAR(values[i], rc[0], 1e-4 * std::max(1.0, std::abs(rc[0])));
      }
    }
  }
}

TEST(PolicyBatch, MatchesTheReferenceObservationByObservation) {
  for (bool simd : {true, false}) {
    for (int frames : {3, 2}) {
      PolicyNetworkSettings s;
      s.frames = frames;
      s.beams = frames == 3 ? 360 : 101;  // an odd length exercises the strided tails
      s.v_max = 0.9;
      s.w_max = 1.2;
      std::mt19937 rng(11 + frames);
      const WeightMap w = randomWeights(s, rng);
      const rl2::PolicyBatch batch(s, w, simd);
      if (!simd) EXPECT_FALSE(batch.vectorized());
      std::uniform_real_distribution<float> u(0.0f, 1.0f);
      std::normal_distribution<float> g(0.0f, 6.0f);
      const int n = 8;  // not a multiple of the kernel's 3-row blocks
      const size_t obs = static_cast<size_t>(s.frames) * s.beams;
      std::vector<float> scans(n * obs), goals(2 * n), vels(2 * n), means(2 * n, NAN), values(n, NAN);
      for (float& r : scans) r = u(rng);
      for (int i = 0; i < n; ++i) {
        goals[2 * i] = g(rng);
        goals[2 * i + 1] = g(rng);
        vels[2 * i] = u(rng);
        vels[2 * i + 1] = 2 * u(rng) - 1;
      }
      batch.evaluate(n, scans.data(), goals.data(), vels.data(), means.data(), values.data());
      for (int i = 0; i < n; ++i) {
        const std::vector<float> one(scans.begin() + i * obs, scans.begin() + (i + 1) * obs);
        const double gx = goals[2 * i], gy = goals[2 * i + 1], v = vels[2 * i], om = vels[2 * i + 1];
        const auto ra = referenceTower(w, "actor.", s, one, gx, gy, v, om);
        const auto rc = referenceTower(w, "critic.", s, one, gx, gy, v, om);
        EXPECT_NEAR(means[2 * i], s.v_max / (1 + std::exp(-ra[0])), 1e-5) << "simd " << simd << " row " << i;
        EXPECT_NEAR(means[2 * i + 1], s.w_max * std::tanh(ra[1]), 1e-5) << "simd " << simd << " row " << i;
        EXPECT_NEAR(values[i], rc[0], 1e-4 * std::max(1.0, std::abs(rc[0]))) << "simd " << simd << " row " << i;
      }
      // a non-finite input anywhere in the batch is refused; an empty batch is nothing to do
      goals[2 * 5 + 1] = NAN;
      EXPECT_THROW(batch.evaluate(n, scans.data(), goals.data(), vels.data(), means.data(), values.data()),
                   std::invalid_argument);
      goals[2 * 5 + 1] = 1.0f;
      scans[3 * obs + 17] = INFINITY;
      EXPECT_THROW(batch.evaluate(n, scans.data(), goals.data(), vels.data(), means.data(), values.data()),
                   std::invalid_argument);
      EXPECT_NO_THROW(batch.evaluate(0, nullptr, nullptr, nullptr, nullptr, nullptr));
    }
  }
}

TEST(PolicyBatch, RejectsMisshapenWeights) {
  PolicyNetworkSettings s;
  std::mt19937 rng(2);
  WeightMap w = randomWeights(s, rng);
  w["actor.conv2.weight"] = randomTensor({32, 16, 3}, rng, 0.1f);
  EXPECT_THROW(rl2::PolicyBatch(s, w), std::invalid_argument);
  w.erase("actor.conv2.weight");
  EXPECT_THROW(rl2::PolicyBatch(s, w), std::invalid_argument);
}

TEST(PolicyNetwork, RejectsBadWeightsAndInputs) {
  PolicyNetworkSettings s;
  std::mt19937 rng(1);
  WeightMap w = randomWeights(s, rng);
  WeightMap missing = w;
  missing.erase("actor.fc2.bias");
  EXPECT_THROW(PolicyNetwork(s, missing), std::invalid_argument);
  WeightMap wrong = w;
  wrong["critic.fc1.weight"] = randomTensor({256, 10}, rng, 0.1f);
  EXPECT_THROW(PolicyNetwork(s, wrong), std::invalid_argument);
  PolicyNetworkSettings bad = s;
  bad.v_max = 0;
  EXPECT_THROW(PolicyNetwork(bad, w), std::invalid_argument);
  PolicyNetwork net(s, w);
  std::vector<float> scans(3 * 360, 0.5f);
  EXPECT_THROW(net.actorMean(scans.data(), Eigen::Vector2f(NAN, 0), Eigen::Vector2f(0, 0)), std::invalid_argument);
  scans[100] = INFINITY;
  EXPECT_THROW(net.actorMean(scans.data(), Eigen::Vector2f(1, 0), Eigen::Vector2f(0, 0)), std::invalid_argument);
  scans[100] = 0.5f;
  EXPECT_EQ(net.criticValues(scans.data(), PolicyNetwork::RowMatrix(0, 2), Eigen::Vector2f(0, 0)).size(), 0);
}

}  // namespace
