#include "rl2/policy_batch.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define RL2_HAVE_AVX2_KERNEL 1
#endif

namespace rl2 {

namespace {

/// Weights of a layer in panels: for each block of 32 outputs, its [K][32] slice
/// contiguous (panel p holds outputs 32p .. 32p + 31; 11 KB to 360 KB, so the panel stays in
/// cache while every row of the batch passes over it).
constexpr int kPanel = 32;

/// [outs][K] torch weights (row o at w[o * K]) -> panels. outs must be a multiple of 32.
std::vector<float> toPanels(const std::vector<float>& w, int outs, int K) {
  std::vector<float> p(static_cast<size_t>(outs) * K);
  for (int o = 0; o < outs; ++o)
    for (int k = 0; k < K; ++k) p[(static_cast<size_t>(o / kPanel) * K + k) * kPanel + o % kPanel] = w[static_cast<size_t>(o) * K + k];
  return p;
}

/// C[i][o] = act(bias[o] + sum_k A[i * a_stride + k] * W[o][k]) for i < rows, o < outs
/// (W in panels, outs a multiple of 32); act = ReLU when relu. The portable version (the
/// inner loop over outputs vectorizes without reassociating sums).
void denseRowsPortable(const float* A, long a_stride, int rows, const float* panels, int K, int outs,
                       const float* bias, bool relu, float* C, long c_stride) {
  for (int o0 = 0; o0 < outs; o0 += kPanel) {
    const float* panel = panels + static_cast<size_t>(o0) * K;
    for (int i = 0; i < rows; ++i) {
      float acc[kPanel];
      std::copy(bias + o0, bias + o0 + kPanel, acc);
      const float* a = A + i * a_stride;
      for (int k = 0; k < K; ++k) {
        const float ak = a[k];
        const float* w = panel + k * kPanel;
        for (int o = 0; o < kPanel; ++o) acc[o] += ak * w[o];
      }
      float* c = C + i * c_stride + o0;
      for (int o = 0; o < kPanel; ++o) c[o] = relu ? std::max(acc[o], 0.0f) : acc[o];
    }
  }
}

#ifdef RL2_HAVE_AVX2_KERNEL
/// c[0..32) = act(bias[0..32) + (v0, v1, v2, v3)).
__attribute__((target("avx2,fma"))) inline void storeRow(float* c, const float* bias, bool relu, __m256 v0,
                                                         __m256 v1, __m256 v2, __m256 v3) {
  v0 = _mm256_add_ps(v0, _mm256_loadu_ps(bias));
  v1 = _mm256_add_ps(v1, _mm256_loadu_ps(bias + 8));
  v2 = _mm256_add_ps(v2, _mm256_loadu_ps(bias + 16));
  v3 = _mm256_add_ps(v3, _mm256_loadu_ps(bias + 24));
  if (relu) {
    const __m256 zero = _mm256_setzero_ps();
    v0 = _mm256_max_ps(v0, zero);
    v1 = _mm256_max_ps(v1, zero);
    v2 = _mm256_max_ps(v2, zero);
    v3 = _mm256_max_ps(v3, zero);
  }
  _mm256_storeu_ps(c, v0);
  _mm256_storeu_ps(c + 8, v1);
  _mm256_storeu_ps(c + 16, v2);
  _mm256_storeu_ps(c + 24, v3);
}

/// The same with AVX2/FMA: blocks of 3 rows x 32 outputs (one panel), 12 accumulators,
/// each panel row loaded once per block.
__attribute__((target("avx2,fma"))) void denseRowsAvx2(const float* A, long a_stride, int rows, const float* panels,
                                                       int K, int outs, const float* bias, bool relu, float* C,
                                                       long c_stride) {
  const __m256 zero = _mm256_setzero_ps();
  for (int o0 = 0; o0 < outs; o0 += kPanel) {
    const float* panel = panels + static_cast<size_t>(o0) * K;
    for (int i0 = 0; i0 < rows; i0 += 3) {
      const int nr = std::min(3, rows - i0);
      const float* a0 = A + i0 * a_stride;
      const float* a1 = nr > 1 ? a0 + a_stride : a0;  // a short block repeats its first row (not stored)
      const float* a2 = nr > 2 ? a0 + 2 * a_stride : a0;
      __m256 c00 = zero, c01 = zero, c02 = zero, c03 = zero;
      __m256 c10 = zero, c11 = zero, c12 = zero, c13 = zero;
      __m256 c20 = zero, c21 = zero, c22 = zero, c23 = zero;
      const float* w = panel;
      for (int k = 0; k < K; ++k, w += kPanel) {
        const __m256 b0 = _mm256_broadcast_ss(a0 + k), b1 = _mm256_broadcast_ss(a1 + k),
                     b2 = _mm256_broadcast_ss(a2 + k);
        __m256 wv = _mm256_loadu_ps(w);
        c00 = _mm256_fmadd_ps(b0, wv, c00);
        c10 = _mm256_fmadd_ps(b1, wv, c10);
        c20 = _mm256_fmadd_ps(b2, wv, c20);
        wv = _mm256_loadu_ps(w + 8);
        c01 = _mm256_fmadd_ps(b0, wv, c01);
        c11 = _mm256_fmadd_ps(b1, wv, c11);
        c21 = _mm256_fmadd_ps(b2, wv, c21);
        wv = _mm256_loadu_ps(w + 16);
        c02 = _mm256_fmadd_ps(b0, wv, c02);
        c12 = _mm256_fmadd_ps(b1, wv, c12);
        c22 = _mm256_fmadd_ps(b2, wv, c22);
        wv = _mm256_loadu_ps(w + 24);
        c03 = _mm256_fmadd_ps(b0, wv, c03);
        c13 = _mm256_fmadd_ps(b1, wv, c13);
        c23 = _mm256_fmadd_ps(b2, wv, c23);
      }
      const float* b = bias + o0;
      storeRow(C + i0 * c_stride + o0, b, relu, c00, c01, c02, c03);
      if (nr > 1) storeRow(C + (i0 + 1) * c_stride + o0, b, relu, c10, c11, c12, c13);
      if (nr > 2) storeRow(C + (i0 + 2) * c_stride + o0, b, relu, c20, c21, c22, c23);
    }
  }
}
#endif

bool cpuHasAvx2Fma() {
#ifdef RL2_HAVE_AVX2_KERNEL
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
#else
  return false;
#endif
}

void denseRows(bool simd, const float* A, long a_stride, int rows, const float* panels, int K, int outs,
               const float* bias, bool relu, float* C, long c_stride) {
#ifdef RL2_HAVE_AVX2_KERNEL
  if (simd) {
    denseRowsAvx2(A, a_stride, rows, panels, K, outs, bias, relu, C, c_stride);
    return;
  }
#endif
  denseRowsPortable(A, a_stride, rows, panels, K, outs, bias, relu, C, c_stride);
}

}  // namespace

PolicyBatch::PolicyBatch(const PolicyNetworkSettings& settings, const WeightMap& weights, bool simd)
    : settings_(settings), simd_(simd && cpuHasAvx2Fma()) {
  settings_.validate();
  n1_ = convolvedLength1(settings_.beams);
  n2_ = convolvedLength2(settings_.beams);
  actor_ = loadTower("actor.", weights, 2);
  critic_ = loadTower("critic.", weights, 1);
}

PolicyBatch::Tower PolicyBatch::loadTower(const std::string& p, const WeightMap& w, int out) const {
  const int f = settings_.frames;
  Tower t;
  t.out = out;
  // conv1 [32][f][5] -> inputs in patch order (tap j, frame c)
  const auto& c1 = requireTensor(w, p + "conv1.weight", {32, f, 5}).values;
  std::vector<float> m(static_cast<size_t>(32) * 5 * f);
  for (int o = 0; o < 32; ++o)
    for (int c = 0; c < f; ++c)
      for (int j = 0; j < 5; ++j) m[o * 5 * f + j * f + c] = c1[(o * f + c) * 5 + j];
  t.conv1 = toPanels(m, 32, 5 * f);
  t.conv1_bias = requireTensor(w, p + "conv1.bias", {32}).values;
  // conv2 [32][32][3] -> patch order (tap j, channel c)
  const auto& c2 = requireTensor(w, p + "conv2.weight", {32, 32, 3}).values;
  m.assign(32 * 96, 0.0f);
  for (int o = 0; o < 32; ++o)
    for (int c = 0; c < 32; ++c)
      for (int j = 0; j < 3; ++j) m[o * 96 + j * 32 + c] = c2[(o * 32 + c) * 3 + j];
  t.conv2 = toPanels(m, 32, 96);
  t.conv2_bias = requireTensor(w, p + "conv2.bias", {32}).values;
  // fc1: torch's inputs are channel-major (c * n2 + position) -> (position * 32 + c)
  const int flat = 32 * n2_;
  const auto& f1 = requireTensor(w, p + "fc1.weight", {256, flat}).values;
  m.assign(static_cast<size_t>(256) * flat, 0.0f);
  for (int o = 0; o < 256; ++o)
    for (int c = 0; c < 32; ++c)
      for (int pos = 0; pos < n2_; ++pos)
        m[static_cast<size_t>(o) * flat + pos * 32 + c] = f1[static_cast<size_t>(o) * flat + c * n2_ + pos];
  t.fc1 = toPanels(m, 256, flat);
  t.fc1_bias = requireTensor(w, p + "fc1.bias", {256}).values;
  t.fc2 = toPanels(requireTensor(w, p + "fc2.weight", {128, 260}).values, 128, 260);
  t.fc2_bias = requireTensor(w, p + "fc2.bias", {128}).values;
  t.head = requireTensor(w, p + "head.weight", {out, 128}).values;
  t.head_bias = requireTensor(w, p + "head.bias", {out}).values;
  return t;
}

std::vector<float> PolicyBatch::run(const Tower& t, int n, const float* scans, const std::vector<float>& inputs) const {
  const int f = settings_.frames, beams = settings_.beams, flat_len = n2_ * 32;
  std::vector<float> x(static_cast<size_t>(beams) * f), act1(static_cast<size_t>(n1_) * 32);
  std::vector<float> flat(static_cast<size_t>(n) * flat_len);
  for (int i = 0; i < n; ++i) {
    const float* s = scans + static_cast<size_t>(i) * f * beams;
    for (int c = 0; c < f; ++c)  // [frames][beams] -> position-major [beams][frames]
      for (int b = 0; b < beams; ++b) x[b * f + c] = s[c * beams + b];
    // output position q reads positions 2q .. 2q + 4: one contiguous row of 5 * frames values
    denseRows(simd_, x.data(), 2 * f, n1_, t.conv1.data(), 5 * f, 32, t.conv1_bias.data(), true, act1.data(), 32);
    denseRows(simd_, act1.data(), 2 * 32, n2_, t.conv2.data(), 96, 32, t.conv2_bias.data(), true,
              flat.data() + static_cast<size_t>(i) * flat_len, 32);
  }
  std::vector<float> hidden1(static_cast<size_t>(n) * 260), hidden2(static_cast<size_t>(n) * 128);
  denseRows(simd_, flat.data(), flat_len, n, t.fc1.data(), flat_len, 256, t.fc1_bias.data(), true, hidden1.data(), 260);
  for (int i = 0; i < n; ++i) std::copy(&inputs[4 * i], &inputs[4 * i] + 4, &hidden1[260 * i + 256]);
  denseRows(simd_, hidden1.data(), 260, n, t.fc2.data(), 260, 128, t.fc2_bias.data(), true, hidden2.data(), 128);
  std::vector<float> out(static_cast<size_t>(n) * t.out);
  for (int i = 0; i < n; ++i)
    for (int q = 0; q < t.out; ++q) {
      float acc = t.head_bias[q];
      for (int k = 0; k < 128; ++k) acc += t.head[q * 128 + k] * hidden2[i * 128 + k];
      out[i * t.out + q] = acc;
    }
  return out;
}

void PolicyBatch::evaluate(int n, const float* scans, const float* goals, const float* velocities, float* means,
                           float* values) const {
  if (n < 0) throw std::invalid_argument("PolicyBatch: negative batch size");
  if (n == 0) return;
  if (scans == nullptr || goals == nullptr || velocities == nullptr || means == nullptr || values == nullptr) {
    throw std::invalid_argument("PolicyBatch: null buffer");
  }
  const size_t count = static_cast<size_t>(n) * settings_.frames * settings_.beams;
  for (size_t k = 0; k < count; ++k) {
    if (!std::isfinite(scans[k])) {
      throw std::invalid_argument("PolicyBatch: scan values must be finite (preprocess them); observation " +
                                  std::to_string(k / (count / n)));
    }
  }
  std::vector<float> inputs(static_cast<size_t>(n) * 4);  // as PolicyNetwork normalizes them
  for (int i = 0; i < n; ++i) {
    const float gx = goals[2 * i], gy = goals[2 * i + 1], v = velocities[2 * i], w = velocities[2 * i + 1];
    if (!std::isfinite(gx) || !std::isfinite(gy) || !std::isfinite(v) || !std::isfinite(w)) {
      throw std::invalid_argument("PolicyBatch: goals and velocities must be finite (observation " +
                                  std::to_string(i) + ")");
    }
    const Eigen::Vector2f g = normalizedGoal(settings_, gx, gy), u = normalizedVelocity(settings_, v, w);
    inputs[4 * i] = g.x();
    inputs[4 * i + 1] = g.y();
    inputs[4 * i + 2] = u.x();
    inputs[4 * i + 3] = u.y();
  }
  const std::vector<float> a = run(actor_, n, scans, inputs), c = run(critic_, n, scans, inputs);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2f m = actorCommand(settings_, a[2 * i], a[2 * i + 1]);
    means[2 * i] = m.x();
    means[2 * i + 1] = m.y();
    values[i] = c[i];
  }
}

}  // namespace rl2
