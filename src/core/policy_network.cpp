#include "rl2/policy_network.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

namespace rl2 {

void PolicyNetworkSettings::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("PolicyNetworkSettings: " + what); };
  if (frames < 1) fail("frames must be >= 1");
  if (beams < 9) fail("beams must be >= 9 (two strided convolutions need them)");
  if (!(v_max > 0) || !std::isfinite(v_max)) fail("v_max must be positive and finite");
  if (!(w_max > 0) || !std::isfinite(w_max)) fail("w_max must be positive and finite");
  if (!(goal_scale > 0) || !std::isfinite(goal_scale)) fail("goal_scale must be positive and finite");
  if (!(goal_clip > 0)) fail("goal_clip must be positive");
}

namespace {

std::string shapeText(const std::vector<int>& s) {
  std::ostringstream o;
  o << "[";
  for (size_t i = 0; i < s.size(); ++i) o << (i ? ", " : "") << s[i];
  o << "]";
  return o.str();
}

}  // namespace

const WeightTensor& requireTensor(const WeightMap& w, const std::string& name, const std::vector<int>& shape) {
  const auto it = w.find(name);
  if (it == w.end()) throw std::invalid_argument("policy weights: '" + name + "' is missing");
  const WeightTensor& t = it->second;
  if (t.shape != shape) {
    throw std::invalid_argument("policy weights: '" + name + "' has shape " + shapeText(t.shape) + ", the network needs " +
                                shapeText(shape));
  }
  size_t n = 1;
  for (int d : shape) n *= static_cast<size_t>(d);
  if (t.values.size() != n) {
    throw std::invalid_argument("policy weights: '" + name + "' holds " + std::to_string(t.values.size()) +
                                " values for shape " + shapeText(shape));
  }
  for (float v : t.values) {
    if (!std::isfinite(v)) throw std::invalid_argument("policy weights: '" + name + "' has a non-finite value");
  }
  return t;
}

Eigen::Vector2f normalizedGoal(const PolicyNetworkSettings& s, float gx, float gy) {
  const float scale = static_cast<float>(s.goal_scale), clip = static_cast<float>(s.goal_clip);
  return {std::clamp(gx / scale, -clip, clip), std::clamp(gy / scale, -clip, clip)};
}

Eigen::Vector2f normalizedVelocity(const PolicyNetworkSettings& s, float v, float w) {
  return {static_cast<float>(v / s.v_max), static_cast<float>(w / s.w_max)};
}

Eigen::Vector2f actorCommand(const PolicyNetworkSettings& s, float h0, float h1) {
  return {static_cast<float>(s.v_max) * (1.0f / (1.0f + std::exp(-h0))), static_cast<float>(s.w_max) * std::tanh(h1)};
}

int convolvedLength1(int beams) { return (beams - 5) / 2 + 1; }
int convolvedLength2(int beams) { return (convolvedLength1(beams) - 3) / 2 + 1; }

namespace {

PolicyNetwork::RowMatrix matrixOf(const WeightTensor& t, int rows, int cols) {
  return Eigen::Map<const PolicyNetwork::RowMatrix>(t.values.data(), rows, cols);
}

Eigen::VectorXf vectorOf(const WeightTensor& t) {
  return Eigen::Map<const Eigen::VectorXf>(t.values.data(), static_cast<Eigen::Index>(t.values.size()));
}

/// im2col of a [channels, length] row-major signal for a strided 1-D convolution:
/// row (c * kernel + j), column t = x[c, t * stride + j].
void im2col(const float* x, int channels, int length, int kernel, int stride, int out_len, PolicyNetwork::RowMatrix& cols) {
  for (int c = 0; c < channels; ++c) {
    const float* xc = x + static_cast<size_t>(c) * length;
    for (int j = 0; j < kernel; ++j) {
      float* row = cols.row(c * kernel + j).data();
      for (int t = 0; t < out_len; ++t) row[t] = xc[t * stride + j];
    }
  }
}

void requireFiniteScans(const float* scans, size_t n) {
  if (scans == nullptr) throw std::invalid_argument("PolicyNetwork: no scans");
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(scans[i])) throw std::invalid_argument("PolicyNetwork: scan values must be finite (preprocess them)");
  }
}

}  // namespace

PolicyNetwork::PolicyNetwork(const PolicyNetworkSettings& settings, const WeightMap& weights) : settings_(settings) {
  settings_.validate();
  n1_ = convolvedLength1(settings_.beams);
  n2_ = convolvedLength2(settings_.beams);
  actor_ = loadTower("actor.", weights, 2);
  critic_ = loadTower("critic.", weights, 1);
}

PolicyNetwork::Tower PolicyNetwork::loadTower(const std::string& p, const WeightMap& w, int out) const {
  Tower t;
  const int f = settings_.frames;
  t.conv1 = Conv{f, 32, 5, 2, matrixOf(requireTensor(w, p + "conv1.weight", {32, f, 5}), 32, f * 5),
                 vectorOf(requireTensor(w, p + "conv1.bias", {32}))};
  t.conv2 = Conv{32, 32, 3, 2, matrixOf(requireTensor(w, p + "conv2.weight", {32, 32, 3}), 32, 32 * 3),
                 vectorOf(requireTensor(w, p + "conv2.bias", {32}))};
  t.fc1 = Dense{matrixOf(requireTensor(w, p + "fc1.weight", {256, 32 * n2_}), 256, 32 * n2_),
                vectorOf(requireTensor(w, p + "fc1.bias", {256}))};
  t.fc2 = Dense{matrixOf(requireTensor(w, p + "fc2.weight", {128, 256 + 4}), 128, 256 + 4),
                vectorOf(requireTensor(w, p + "fc2.bias", {128}))};
  t.head = Dense{matrixOf(requireTensor(w, p + "head.weight", {out, 128}), out, 128), vectorOf(requireTensor(w, p + "head.bias", {out}))};
  t.cols1.resize(f * 5, n1_);
  t.act1.resize(32, n1_);
  t.cols2.resize(32 * 3, n2_);
  t.act2.resize(32, n2_);
  t.feat.resize(256);
  return t;
}

void PolicyNetwork::features(Tower& t, const float* scans) const {
  im2col(scans, settings_.frames, settings_.beams, 5, 2, n1_, t.cols1);
  t.act1.noalias() = t.conv1.weight * t.cols1;
  t.act1 = (t.act1.colwise() + t.conv1.bias).cwiseMax(0.0f);
  im2col(t.act1.data(), 32, n1_, 3, 2, n2_, t.cols2);
  t.act2.noalias() = t.conv2.weight * t.cols2;
  t.act2 = (t.act2.colwise() + t.conv2.bias).cwiseMax(0.0f);
  // torch's flatten(1) of [32, n2] is channel-major: exactly act2's row-major storage
  const Eigen::Map<const Eigen::VectorXf> flat(t.act2.data(), 32 * n2_);
  t.feat.noalias() = t.fc1.weight * flat;
  t.feat = (t.feat + t.fc1.bias).cwiseMax(0.0f);
}

PolicyNetwork::RowMatrix PolicyNetwork::heads(const Tower& t, const RowMatrix& goals, const Eigen::Vector2f& velocity) const {
  const Eigen::Index k = goals.rows();
  // fc2 splits into the feature part (the same for every goal) and the (goal, velocity) part
  const Eigen::Vector2f vel = normalizedVelocity(settings_, velocity.x(), velocity.y());
  const Eigen::VectorXf base = t.fc2.weight.leftCols(256) * t.feat + t.fc2.bias + t.fc2.weight.col(258) * vel.x() +
                               t.fc2.weight.col(259) * vel.y();
  RowMatrix g(k, 2);
  for (Eigen::Index i = 0; i < k; ++i) g.row(i) = normalizedGoal(settings_, goals(i, 0), goals(i, 1)).transpose();
  RowMatrix hidden = g * t.fc2.weight.middleCols(256, 2).transpose();  // [K, 128]
  hidden.rowwise() += base.transpose();
  hidden = hidden.cwiseMax(0.0f);
  RowMatrix out = hidden * t.head.weight.transpose();
  out.rowwise() += t.head.bias.transpose();
  return out;
}

Eigen::Vector2f PolicyNetwork::actorMean(const float* scans, const Eigen::Vector2f& goal, const Eigen::Vector2f& velocity) {
  if (!goal.allFinite() || !velocity.allFinite()) throw std::invalid_argument("PolicyNetwork: goal and velocity must be finite");
  requireFiniteScans(scans, static_cast<size_t>(settings_.frames) * settings_.beams);
  features(actor_, scans);
  RowMatrix g(1, 2);
  g << goal.x(), goal.y();
  const RowMatrix h = heads(actor_, g, velocity);
  return actorCommand(settings_, h(0, 0), h(0, 1));
}

Eigen::VectorXf PolicyNetwork::criticValues(const float* scans, const RowMatrix& goals, const Eigen::Vector2f& velocity) {
  if (!goals.allFinite() || !velocity.allFinite()) throw std::invalid_argument("PolicyNetwork: goals and velocity must be finite");
  if (goals.rows() == 0) return Eigen::VectorXf(0);
  requireFiniteScans(scans, static_cast<size_t>(settings_.frames) * settings_.beams);
  features(critic_, scans);
  return heads(critic_, goals, velocity).col(0);
}

}  // namespace rl2
