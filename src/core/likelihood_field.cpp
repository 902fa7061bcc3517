#include "rl2/likelihood_field.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "rl2/ray_caster.h"  // SimdLevel

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define RL2_HAVE_X86 1
#endif

namespace rl2 {

void LaserModelSettings::validate() const {
  auto fail = [](const char* w) { throw std::invalid_argument(std::string("laser model: ") + w); };
  if (!(z_hit >= 0.0 && z_rand >= 0.0 && z_hit + z_rand > 0.0)) fail("laser_z_hit and laser_z_rand must be >= 0, not both 0");
  if (!(sigma_hit > 0.0)) fail("laser_sigma_hit must be positive");
  if (!(likelihood_max_dist > 0.0)) fail("laser_likelihood_max_dist must be positive");
  if (!(range_max > 0.0) || !std::isfinite(range_max)) fail("range_max must be positive and finite");
}

LikelihoodField::LikelihoodField(const OccupancyGrid& grid, const LaserModelSettings& s)
    : grid_(&grid), s_(s), w_(grid.width()), h_(grid.height()) {
  s_.validate();
  inv_res_ = static_cast<float>(1.0 / grid.resolution());
  ObstaclePolicy occupied_only;
  occupied_only.unknown_is_obstacle = false;
  const DistanceField df(grid, occupied_only);
  // Inside obstacles, the distance to the nearest non-occupied cell: an endpoint deep
  // inside a wall is as wrong as one far in front of it (a plain likelihood field scores
  // it perfect, which biases the filter toward walls by about the range noise).
  std::vector<int8_t> inverted(grid.data().size());
  for (size_t i = 0; i < inverted.size(); ++i) {
    inverted[i] = occupied_only.isObstacle(grid.data()[i]) ? OccupancyGrid::kFree : OccupancyGrid::kOccupied;
  }
  const OccupancyGrid inside(grid.width(), grid.height(), grid.resolution(), grid.origin(), std::move(inverted));
  const DistanceField df_inside(inside, occupied_only);
  auto pz3 = [&](double d) {
    const double pz = s_.z_hit * std::exp(-d * d / (2.0 * s_.sigma_hit * s_.sigma_hit)) + s_.z_rand / s_.range_max;
    return static_cast<float>(pz * pz * pz);
  };
  off_value_ = pz3(s_.likelihood_max_dist);
  lik_.resize(df.data().size());
  dist_.resize(df.data().size());
  const double half = 0.5 * grid.resolution();
  for (size_t i = 0; i < lik_.size(); ++i) {
    // Distance to the obstacle surface rather than to cell centres: beams end on the faces
    // of obstacle cells, which either neighbouring cell may hold.
    const double centre = df.data()[i] > 0.0f ? df.data()[i] : df_inside.data()[i];
    const double d = std::min(std::max(0.0, centre - half), s_.likelihood_max_dist);
    dist_[i] = static_cast<float>(d);
    lik_[i] = pz3(d);
  }
}

float LikelihoodField::valueAt(double wx, double wy) const {
  const Cell c = grid_->worldToCell(wx, wy);
  return grid_->inBounds(c.x, c.y) ? lik_[static_cast<size_t>(c.y) * w_ + c.x] : off_value_;
}

float LikelihoodField::distanceAt(double wx, double wy) const {
  const Cell c = grid_->worldToCell(wx, wy);
  return grid_->inBounds(c.x, c.y) ? dist_[static_cast<size_t>(c.y) * w_ + c.x]
                                   : static_cast<float>(s_.likelihood_max_dist);
}

namespace {

/// Particle pose in the grid frame, in cells: position and heading cos/sin.
struct GridPose {
  float x, y, c, s;
};

inline GridPose toGrid(const OccupancyGrid& g, float inv_res, const double* p) {
  double gx, gy;
  g.worldToGrid(p[0], p[1], &gx, &gy);
  const double yaw = p[2] - g.origin().yaw;
  return GridPose{static_cast<float>(gx * inv_res), static_cast<float>(gy * inv_res), static_cast<float>(std::cos(yaw)),
                  static_cast<float>(std::sin(yaw))};
}

/// The value in `table` (one float per cell) at beam (bx, by)'s endpoint from pose p, `off`
/// off the grid: the one endpoint-to-cell rule of the scalar kernels.
inline float endpointValue(const float* table, int w, int h, float off, const GridPose& p, float bx, float by,
                           float inv_res) {
  const float fx = std::floor(p.x + (p.c * bx - p.s * by) * inv_res);
  const float fy = std::floor(p.y + (p.s * bx + p.c * by) * inv_res);
  if (fx >= 0.0f && fy >= 0.0f && fx < w && fy < h) return table[static_cast<size_t>(fy) * w + static_cast<size_t>(fx)];
  return off;
}

float scoreScalar(const float* lik, int w, int h, float off, const GridPose& p, const float* bx, const float* by,
                  int beams, float inv_res) {
  float sum = 0.0f;
  for (int b = 0; b < beams; ++b) sum += endpointValue(lik, w, h, off, p, bx[b], by[b], inv_res);
  return sum;
}

void countNearScalar(const float* dist, int w, int h, float off, float near, const GridPose& p, const float* bx,
                     const float* by, int beams, float inv_res, int* counts) {
  for (int b = 0; b < beams; ++b) counts[b] += endpointValue(dist, w, h, off, p, bx[b], by[b], inv_res) < near;
}

#ifdef RL2_HAVE_X86
bool hasAvx2() {
  static const bool v = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return v;
}
bool hasAvx512() {
  static const bool v = __builtin_cpu_supports("avx512f");
  return v;
}

/// One pose's beam endpoints, 8 at a time: the values in `table` (one float per cell) at
/// their cells, `off` off the grid (the one endpoint-to-cell rule of the AVX2 kernels).
/// Beams are read in blocks of 8: the caller pads bx / by.
struct EndpointsAvx2 {
  __m256 px, py, c, s, zero, wf, hf, off;
  __m256i w;

  __attribute__((target("avx2,fma"))) EndpointsAvx2(const GridPose& p, int width, int height, float off_value,
                                                     float inv_res)
      : px(_mm256_set1_ps(p.x)), py(_mm256_set1_ps(p.y)), c(_mm256_set1_ps(p.c * inv_res)),
        s(_mm256_set1_ps(p.s * inv_res)), zero(_mm256_setzero_ps()), wf(_mm256_set1_ps(static_cast<float>(width))),
        hf(_mm256_set1_ps(static_cast<float>(height))), off(_mm256_set1_ps(off_value)), w(_mm256_set1_epi32(width)) {}

  __attribute__((target("avx2,fma"))) __m256 values(const float* table, const float* bx, const float* by) const {
    const __m256 x = _mm256_loadu_ps(bx), y = _mm256_loadu_ps(by);
    const __m256 ex = _mm256_floor_ps(_mm256_fmadd_ps(c, x, _mm256_fnmadd_ps(s, y, px)));
    const __m256 ey = _mm256_floor_ps(_mm256_fmadd_ps(s, x, _mm256_fmadd_ps(c, y, py)));
    const __m256 in = _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(ex, zero, _CMP_GE_OQ), _mm256_cmp_ps(ey, zero, _CMP_GE_OQ)),
                                    _mm256_and_ps(_mm256_cmp_ps(ex, wf, _CMP_LT_OQ), _mm256_cmp_ps(ey, hf, _CMP_LT_OQ)));
    // Off-map lanes index cell 0 (masked out of the gather anyway).
    const __m256i idx = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_cvttps_epi32(_mm256_and_ps(ey, in)), w),
                                         _mm256_cvttps_epi32(_mm256_and_ps(ex, in)));
    return _mm256_mask_i32gather_ps(off, table, idx, in, 4);
  }
};

/// Lanes [0, rem) set (all of them for rem >= 8).
__attribute__((target("avx2"))) inline __m256i lanesBelow(int rem) {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(rem), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

__attribute__((target("avx2,fma"))) float scoreAvx2(const float* lik, int w, int h, float off, const GridPose& p,
                                                   const float* bx, const float* by, int beams, float inv_res) {
  const EndpointsAvx2 ends(p, w, h, off, inv_res);
  __m256 acc = _mm256_setzero_ps();
  for (int b = 0; b < beams; b += 8) {
    const __m256 v = ends.values(lik, bx + b, by + b);
    // tail: the lanes past the last beam count nothing
    acc = _mm256_add_ps(acc, beams - b < 8 ? _mm256_and_ps(v, _mm256_castsi256_ps(lanesBelow(beams - b))) : v);
  }
  __m128 lo = _mm_add_ps(_mm256_castps256_ps128(acc), _mm256_extractf128_ps(acc, 1));
  lo = _mm_add_ps(lo, _mm_movehl_ps(lo, lo));
  lo = _mm_add_ss(lo, _mm_shuffle_ps(lo, lo, 1));
  return _mm_cvtss_f32(lo);
}

/// Same endpoints as scoreAvx2; each beam's count goes up by one when its distance is < near.
__attribute__((target("avx2,fma"))) void countNearAvx2(const float* dist, int w, int h, float off, float near,
                                                      const GridPose& p, const float* bx, const float* by, int beams,
                                                      float inv_res, int* counts) {
  const EndpointsAvx2 ends(p, w, h, off, inv_res);
  const __m256 vnear = _mm256_set1_ps(near);
  for (int b = 0; b < beams; b += 8) {
    const __m256i hit = _mm256_castps_si256(_mm256_cmp_ps(ends.values(dist, bx + b, by + b), vnear, _CMP_LT_OQ));
    const __m256i keep = lanesBelow(beams - b);  // no write past the last beam
    const __m256i old = _mm256_maskload_epi32(counts + b, keep);
    _mm256_maskstore_epi32(counts + b, keep, _mm256_sub_epi32(old, hit));  // hit lanes are -1
  }
}

__attribute__((target("avx512f"))) float scoreAvx512(const float* lik, int w, int h, float off, const GridPose& p,
                                                     const float* bx, const float* by, int beams, float inv_res) {
  const __m512 px = _mm512_set1_ps(p.x), py = _mm512_set1_ps(p.y);
  const __m512 c = _mm512_set1_ps(p.c * inv_res), s = _mm512_set1_ps(p.s * inv_res);
  const __m512 zero = _mm512_setzero_ps(), wf = _mm512_set1_ps(static_cast<float>(w)),
               hf = _mm512_set1_ps(static_cast<float>(h)), voff = _mm512_set1_ps(off);
  const __m512i vw = _mm512_set1_epi32(w);
  __m512 acc = zero;
  for (int b = 0; b < beams; b += 16) {
    const int rem = beams - b;
    const __mmask16 valid = rem >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << rem) - 1u);
    const __m512 x = _mm512_maskz_loadu_ps(valid, bx + b), y = _mm512_maskz_loadu_ps(valid, by + b);
    const __m512 ex = _mm512_floor_ps(_mm512_fmadd_ps(c, x, _mm512_fnmadd_ps(s, y, px)));
    const __m512 ey = _mm512_floor_ps(_mm512_fmadd_ps(s, x, _mm512_fmadd_ps(c, y, py)));
    const __mmask16 in = _mm512_cmp_ps_mask(ex, zero, _CMP_GE_OQ) & _mm512_cmp_ps_mask(ey, zero, _CMP_GE_OQ) &
                         _mm512_cmp_ps_mask(ex, wf, _CMP_LT_OQ) & _mm512_cmp_ps_mask(ey, hf, _CMP_LT_OQ) & valid;
    const __m512i idx = _mm512_add_epi32(_mm512_mullo_epi32(_mm512_cvttps_epi32(ey), vw), _mm512_cvttps_epi32(ex));
    const __m512 v = _mm512_mask_i32gather_ps(voff, in, idx, lik, 4);
    acc = _mm512_mask_add_ps(acc, valid, acc, v);
  }
  return _mm512_reduce_add_ps(acc);
}
#endif

}  // namespace

void LikelihoodField::score(const double* poses, int stride, int n, const float* bx, const float* by, int beams,
                            double* out) const {
  const float* lik = lik_.data();
#ifdef RL2_HAVE_X86
  const SimdLevel level = activeSimdLevel();
  // AVX2 is the default: on this project's machines it beats AVX-512 for 30-60 beams
  // (tools/studies/bench_localizer); the AVX-512 kernel runs only when that level is forced.
  const bool use512 = level == SimdLevel::kAvx512 && requestedSimdLevel() == SimdLevel::kAvx512 && hasAvx512();
  const bool use2 = !use512 && level >= SimdLevel::kAvx2 && hasAvx2();
#endif
  for (int i = 0; i < n; ++i) {
    const GridPose p = toGrid(*grid_, inv_res_, poses + static_cast<size_t>(stride) * i);
    float sum;
#ifdef RL2_HAVE_X86
    if (use512) {
      sum = scoreAvx512(lik, w_, h_, off_value_, p, bx, by, beams, inv_res_);
    } else if (use2) {
      sum = scoreAvx2(lik, w_, h_, off_value_, p, bx, by, beams, inv_res_);
    } else
#endif
    {
      sum = scoreScalar(lik, w_, h_, off_value_, p, bx, by, beams, inv_res_);
    }
    out[i] = 1.0 + static_cast<double>(sum);
  }
}

void LikelihoodField::countNear(const double* poses, int stride, int n, const float* bx, const float* by, int beams,
                                float near, int* counts) const {
  const float off = static_cast<float>(s_.likelihood_max_dist);
#ifdef RL2_HAVE_X86
  const bool use2 = activeSimdLevel() >= SimdLevel::kAvx2 && hasAvx2();
#endif
  for (int i = 0; i < n; ++i) {
    const GridPose p = toGrid(*grid_, inv_res_, poses + static_cast<size_t>(stride) * i);
#ifdef RL2_HAVE_X86
    if (use2) {
      countNearAvx2(dist_.data(), w_, h_, off, near, p, bx, by, beams, inv_res_, counts);
      continue;
    }
#endif
    countNearScalar(dist_.data(), w_, h_, off, near, p, bx, by, beams, inv_res_, counts);
  }
}

}  // namespace rl2
