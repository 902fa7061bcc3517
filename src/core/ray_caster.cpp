#include "rl2/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <atomic>
#include <stdexcept>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define RL2_HAVE_X86 1
#endif

namespace rl2 {

namespace {
constexpr uint8_t kObstacle = 0;
constexpr uint8_t kOffMap = 255;
constexpr float kInfF = std::numeric_limits<float>::infinity();
// From any point of a cell, an obstacle cell whose centre is d cells from this cell's
// centre is at least d - sqrt(2) cells away (half a diagonal at each end).
constexpr float kCellSlack = 1.4143f;
// Jumps are stored in half cells: 253 units = 126.5 cells, beyond a 6 m range at 0.05 m.
constexpr float kUnitsPerCell = 2.0f;
constexpr float kCellsPerUnit = 1.0f / kUnitsPerCell;
// Where the hair moves the float position by less than its rounding step (a direction
// component near 0, large coordinates), a walk can take a few more hair steps to leave a
// cell; after this many in a row the cell index steps across the boundary by itself.
constexpr int kMaxStuckSteps = 64;
}  // namespace

RayCaster::RayCaster(const OccupancyGrid& grid, double max_range, const ObstaclePolicy& policy)
    : grid_(&grid), max_range_(max_range) {
  if (!(max_range > 0.0) || !std::isfinite(max_range)) {
    throw std::invalid_argument("RayCaster: max_range must be a positive finite number of metres");
  }
  inv_res_ = static_cast<float>(1.0 / grid.resolution());
  max_range_cells_ = static_cast<float>(max_range / grid.resolution());
  const int w = grid.width(), h = grid.height();
  stride_ = w + 2;
  // +4: 32-bit gathers read up to 3 bytes past the last cell.
  table_.assign(static_cast<size_t>(stride_) * (h + 2) + 4, kOffMap);
  const DistanceField df(grid, policy);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float d = df.atCell(x, y) * inv_res_;  // cells
      uint8_t v;
      if (d <= 0.0f) {
        v = kObstacle;
      } else {
        // Never jump past the map edge by more than into the padding ring.
        const float edge = static_cast<float>(std::min(std::min(x, y), std::min(w - 1 - x, h - 1 - y)));
        const float safe = std::min(std::isfinite(d) ? d - kCellSlack : 1e9f, edge);
        v = static_cast<uint8_t>(1 + std::clamp(static_cast<int>(std::floor(safe * kUnitsPerCell)), 0, 253));
      }
      table_[static_cast<size_t>(y + 1) * stride_ + (x + 1)] = v;
    }
  }
}

// (gx, gy): ray start in padded cell units; (dx, dy): unit direction in the grid frame.
// Counts its loop iterations into *steps when given one.
float RayCaster::castCells(float gx, float gy, float dx, float dy, long* steps) const {
  const uint8_t* tab = table_.data();
  int ix = static_cast<int>(gx), iy = static_cast<int>(gy);
  uint8_t v = tab[iy * stride_ + ix];
  if (v == kObstacle || v == kOffMap) return v == kObstacle ? 0.0f : kInfF;
  const float rmax = max_range_cells_;
  // Per-axis reciprocal for the exact boundary walk; huge where the axis is unused.
  const float inv_dx = dx != 0.0f ? 1.0f / dx : 1e30f;
  const float inv_dy = dy != 0.0f ? 1.0f / dy : 1e30f;
  // A zero component counts as positive, so its boundary time (next boundary - g) * 1e30
  // is huge and positive (never the next boundary).
  const float step_x = dx >= 0.0f ? 1.0f : 0.0f;
  const float step_y = dy >= 0.0f ? 1.0f : 0.0f;
  const int cell_x = dx >= 0.0f ? 1 : -1, cell_y = dy >= 0.0f ? 1 : -1;
  float t = 0.0f;
  int stuck = 0;  // walk steps in a row whose position did not leave the cell
  while (true) {
    if (steps != nullptr) ++*steps;
    const bool walk = v == 1;
    float tx = 0.0f, ty = 0.0f;
    if (!walk) {
      t += static_cast<float>(v - 1) * kCellsPerUnit;
    } else {
      // Exact walk to the next cell boundary (plus a hair to land inside the next cell).
      tx = (static_cast<float>(ix) + step_x - gx) * inv_dx;
      ty = (static_cast<float>(iy) + step_y - gy) * inv_dy;
      t = std::max(t, std::min(tx, ty)) + 1e-4f;
    }
    if (t >= rmax) return kInfF;
    const int nx = static_cast<int>(gx + t * dx), ny = static_cast<int>(gy + t * dy);
    stuck = walk && nx == ix && ny == iy ? stuck + 1 : 0;
    if (stuck > kMaxStuckSteps) {
      // The float position does not cross the boundary (a start on a cell boundary with a
      // direction component of ~1e-16): step the index across it, or the walk would
      // crawl by the hair all the way (~1e6 steps per ray).
      if (tx <= ty) {
        ix += cell_x;
      } else {
        iy += cell_y;
      }
      stuck = 0;
    } else {
      ix = nx;
      iy = ny;
    }
    v = tab[iy * stride_ + ix];
    if (v == kObstacle) return t;
    if (v == kOffMap) return kInfF;
  }
}

#ifdef RL2_HAVE_X86
namespace {

bool cpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

std::atomic<int> g_requested_level{static_cast<int>(SimdLevel::kAuto)};

/// G groups of eight rays from one start point, in lockstep: the same arithmetic as
/// castCells (AVX2 without FMA, so results match the scalar path), one gather per group
/// and step. Several independent groups per loop hide the gather latency. A lane still
/// walking after max_steps (a ray whose float position cannot cross a cell boundary; see
/// castCells) gets NaN, and the function returns true: the caller recasts it in scalar.
template <int G>
__attribute__((target("avx2"))) bool castGroups(const uint8_t* tab, int stride, float gx0, float gy0,
                                                const float* dxs, const float* dys, float rmax, float scale,
                                                int max_steps, float* out) {
  const __m256 gx = _mm256_set1_ps(gx0), gy = _mm256_set1_ps(gy0);
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const __m256 big = _mm256_set1_ps(1e30f);
  const __m256 half = _mm256_set1_ps(kCellsPerUnit);
  const __m256 hair = _mm256_set1_ps(1e-4f), vrmax = _mm256_set1_ps(rmax), vscale = _mm256_set1_ps(scale);
  const __m256i vstride = _mm256_set1_epi32(stride), byte = _mm256_set1_epi32(0xFF);
  const __m256i ione = _mm256_set1_epi32(1), ioff = _mm256_set1_epi32(255), izero = _mm256_setzero_si256();
  const __m256i ix0 = _mm256_cvttps_epi32(gx), iy0 = _mm256_cvttps_epi32(gy);
  const __m256i v0 = _mm256_set1_epi32(tab[static_cast<int>(gy0) * stride + static_cast<int>(gx0)]);

  __m256 dx[G], dy[G], inv_dx[G], inv_dy[G], step_x[G], step_y[G], t[G], result[G], active[G];
  __m256i ix[G], iy[G], v[G];
  for (int g = 0; g < G; ++g) {
    dx[g] = _mm256_loadu_ps(dxs + 8 * g);
    dy[g] = _mm256_loadu_ps(dys + 8 * g);
    inv_dx[g] = _mm256_blendv_ps(big, _mm256_div_ps(one, dx[g]), _mm256_cmp_ps(dx[g], zero, _CMP_NEQ_OQ));
    inv_dy[g] = _mm256_blendv_ps(big, _mm256_div_ps(one, dy[g]), _mm256_cmp_ps(dy[g], zero, _CMP_NEQ_OQ));
    step_x[g] = _mm256_and_ps(_mm256_cmp_ps(dx[g], zero, _CMP_GE_OQ), one);  // zero counts as positive
    step_y[g] = _mm256_and_ps(_mm256_cmp_ps(dy[g], zero, _CMP_GE_OQ), one);
    t[g] = zero;
    result[g] = _mm256_set1_ps(std::numeric_limits<float>::infinity());
    active[g] = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    ix[g] = ix0;
    iy[g] = iy0;
    v[g] = v0;
  }
  int any = 0;
  int steps_left = max_steps;
  while (true) {
    any = 0;
    for (int g = 0; g < G; ++g) {
      if (G > 1 && _mm256_movemask_ps(active[g]) == 0) continue;  // this group is done
      const __m256 jump_len = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_sub_epi32(v[g], ione)), half);
      const __m256 is_jump = _mm256_castsi256_ps(_mm256_cmpgt_epi32(v[g], ione));
      const __m256 tx =
          _mm256_mul_ps(_mm256_sub_ps(_mm256_add_ps(_mm256_cvtepi32_ps(ix[g]), step_x[g]), gx), inv_dx[g]);
      const __m256 ty =
          _mm256_mul_ps(_mm256_sub_ps(_mm256_add_ps(_mm256_cvtepi32_ps(iy[g]), step_y[g]), gy), inv_dy[g]);
      const __m256 t_walk = _mm256_add_ps(_mm256_max_ps(t[g], _mm256_min_ps(tx, ty)), hair);
      const __m256 t_next = _mm256_blendv_ps(t_walk, _mm256_add_ps(t[g], jump_len), is_jump);
      t[g] = _mm256_blendv_ps(t[g], t_next, active[g]);
      active[g] = _mm256_andnot_ps(_mm256_cmp_ps(t[g], vrmax, _CMP_GE_OQ), active[g]);  // out of range
      ix[g] = _mm256_cvttps_epi32(_mm256_add_ps(gx, _mm256_mul_ps(t[g], dx[g])));
      iy[g] = _mm256_cvttps_epi32(_mm256_add_ps(gy, _mm256_mul_ps(t[g], dy[g])));
      const __m256i idx = _mm256_add_epi32(_mm256_mullo_epi32(iy[g], vstride), ix[g]);
      v[g] = _mm256_and_si256(_mm256_i32gather_epi32(reinterpret_cast<const int*>(tab), idx, 1), byte);
      const __m256 hit = _mm256_and_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(v[g], izero)), active[g]);
      result[g] = _mm256_blendv_ps(result[g], _mm256_mul_ps(t[g], vscale), hit);
      active[g] = _mm256_andnot_ps(hit, active[g]);
      active[g] = _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(v[g], ioff)), active[g]);  // off map
      any |= _mm256_movemask_ps(active[g]);
    }
    if (any == 0 || __builtin_expect(--steps_left == 0, 0)) break;
  }
  const __m256 nan = _mm256_set1_ps(std::numeric_limits<float>::quiet_NaN());
  for (int g = 0; g < G; ++g) _mm256_storeu_ps(out + 8 * g, _mm256_blendv_ps(result[g], nan, active[g]));
  return any != 0;
}

bool cpuHasAvx512() {
  static const bool has = __builtin_cpu_supports("avx512f");
  return has;
}

/// The AVX-512 variant of castGroups: G groups of sixteen rays, mask registers for the
/// lane states and masked gathers (finished lanes load nothing). Same algorithm; the
/// compiler may fuse multiply-adds here, so results can differ from the scalar path by
/// float rounding. Unfinished lanes after max_steps: NaN and true, as castGroups.
template <int G>
__attribute__((target("avx512f"))) bool castGroups16(const uint8_t* tab, int stride, float gx0, float gy0,
                                                     const float* dxs, const float* dys, float rmax, float scale,
                                                     int max_steps, float* out) {
  const __m512 gx = _mm512_set1_ps(gx0), gy = _mm512_set1_ps(gy0);
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f), big = _mm512_set1_ps(1e30f);
  const __m512 half = _mm512_set1_ps(kCellsPerUnit), hair = _mm512_set1_ps(1e-4f);
  const __m512 vrmax = _mm512_set1_ps(rmax), vscale = _mm512_set1_ps(scale);
  const __m512i vstride = _mm512_set1_epi32(stride), byte = _mm512_set1_epi32(0xFF);
  const __m512i ione = _mm512_set1_epi32(1), ioff = _mm512_set1_epi32(255), izero = _mm512_setzero_si512();
  const __m512i ix0 = _mm512_cvttps_epi32(gx), iy0 = _mm512_cvttps_epi32(gy);
  const __m512i v0 = _mm512_set1_epi32(tab[static_cast<int>(gy0) * stride + static_cast<int>(gx0)]);

  __m512 dx[G], dy[G], inv_dx[G], inv_dy[G], step_x[G], step_y[G], t[G], result[G];
  __m512i ix[G], iy[G], v[G];
  __mmask16 active[G];
  for (int g = 0; g < G; ++g) {
    dx[g] = _mm512_loadu_ps(dxs + 16 * g);
    dy[g] = _mm512_loadu_ps(dys + 16 * g);
    inv_dx[g] = _mm512_mask_div_ps(big, _mm512_cmp_ps_mask(dx[g], zero, _CMP_NEQ_OQ), one, dx[g]);
    inv_dy[g] = _mm512_mask_div_ps(big, _mm512_cmp_ps_mask(dy[g], zero, _CMP_NEQ_OQ), one, dy[g]);
    step_x[g] = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(dx[g], zero, _CMP_GE_OQ), one);  // zero: positive
    step_y[g] = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(dy[g], zero, _CMP_GE_OQ), one);
    t[g] = zero;
    result[g] = _mm512_set1_ps(std::numeric_limits<float>::infinity());
    active[g] = 0xFFFF;
    ix[g] = ix0;
    iy[g] = iy0;
    v[g] = v0;
  }
  unsigned any = 0;
  int steps_left = max_steps;
  while (true) {
    any = 0;
    for (int g = 0; g < G; ++g) {
      if (G > 1 && active[g] == 0) continue;
      const __m512 jump_len = _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_sub_epi32(v[g], ione)), half);
      const __mmask16 is_jump = _mm512_cmpgt_epi32_mask(v[g], ione);
      const __m512 tx = _mm512_mul_ps(_mm512_sub_ps(_mm512_add_ps(_mm512_cvtepi32_ps(ix[g]), step_x[g]), gx), inv_dx[g]);
      const __m512 ty = _mm512_mul_ps(_mm512_sub_ps(_mm512_add_ps(_mm512_cvtepi32_ps(iy[g]), step_y[g]), gy), inv_dy[g]);
      const __m512 t_walk = _mm512_add_ps(_mm512_max_ps(t[g], _mm512_min_ps(tx, ty)), hair);
      const __m512 t_next = _mm512_mask_blend_ps(is_jump, t_walk, _mm512_add_ps(t[g], jump_len));
      t[g] = _mm512_mask_mov_ps(t[g], active[g], t_next);
      active[g] &= static_cast<__mmask16>(~_mm512_cmp_ps_mask(t[g], vrmax, _CMP_GE_OQ));  // out of range
      ix[g] = _mm512_cvttps_epi32(_mm512_add_ps(gx, _mm512_mul_ps(t[g], dx[g])));
      iy[g] = _mm512_cvttps_epi32(_mm512_add_ps(gy, _mm512_mul_ps(t[g], dy[g])));
      const __m512i idx = _mm512_add_epi32(_mm512_mullo_epi32(iy[g], vstride), ix[g]);
      v[g] = _mm512_and_si512(_mm512_mask_i32gather_epi32(ioff, active[g], idx, tab, 1), byte);
      const __mmask16 hit = _mm512_cmpeq_epi32_mask(v[g], izero) & active[g];
      result[g] = _mm512_mask_mov_ps(result[g], hit, _mm512_mul_ps(t[g], vscale));
      active[g] &= static_cast<__mmask16>(~hit & ~_mm512_cmpeq_epi32_mask(v[g], ioff));
      any |= active[g];
    }
    if (any == 0 || __builtin_expect(--steps_left == 0, 0)) break;
  }
  const __m512 nan = _mm512_set1_ps(std::numeric_limits<float>::quiet_NaN());
  for (int g = 0; g < G; ++g) _mm512_storeu_ps(out + 16 * g, _mm512_mask_mov_ps(result[g], active[g], nan));
  return any != 0;
}

}  // namespace
#endif

SimdLevel activeSimdLevel() {
#ifdef RL2_HAVE_X86
  const int best = cpuHasAvx512() ? 3 : (cpuHasAvx2() ? 2 : 1);
  const int req = g_requested_level.load(std::memory_order_relaxed);
  return static_cast<SimdLevel>(req == 0 ? best : std::min(req, best));
#else
  return SimdLevel::kScalar;
#endif
}

SimdLevel requestedSimdLevel() {
#ifdef RL2_HAVE_X86
  return static_cast<SimdLevel>(g_requested_level.load(std::memory_order_relaxed));
#else
  return SimdLevel::kAuto;
#endif
}

SimdLevel setSimdLevel(SimdLevel level) {
#ifdef RL2_HAVE_X86
  g_requested_level.store(static_cast<int>(level), std::memory_order_relaxed);
#endif
  return activeSimdLevel();
}

namespace {

/// Unit vectors of the beams relative to the sensor heading, cached per thread and
/// scan layout (recomputed only when the layout changes): cos in [0, beams), sin after.
const std::vector<double>& beamTable(const ScanGeometry& geom) {
  thread_local ScanGeometry cached{0, 0.0, 0.0, 0.0};
  thread_local std::vector<double> table;
  if (cached.beams != geom.beams || cached.angle_min != geom.angle_min ||
      cached.angle_increment != geom.angle_increment) {
    table.resize(2 * static_cast<size_t>(geom.beams));
    for (int k = 0; k < geom.beams; ++k) {
      table[k] = std::cos(geom.angle_min + k * geom.angle_increment);
      table[geom.beams + k] = std::sin(geom.angle_min + k * geom.angle_increment);
    }
    cached = geom;
  }
  return table;
}

}  // namespace

float RayCaster::castCounted(double x, double y, double angle, long* steps) const {
  double px, py;
  grid_->worldToGrid(x, y, &px, &py);
  const double gx = px * inv_res_ + 1.0, gy = py * inv_res_ + 1.0;  // +1: padding
  if (!(gx >= 1.0 && gy >= 1.0 && gx < stride_ - 1 && gy < grid_->height() + 1)) return 0.0f;
  const double a = angle - grid_->origin().yaw;
  const float t = castCells(static_cast<float>(gx), static_cast<float>(gy), static_cast<float>(std::cos(a)),
                            static_cast<float>(std::sin(a)), steps);
  return t * static_cast<float>(grid_->resolution());
}

float RayCaster::cast(double x, double y, double angle) const { return castCounted(x, y, angle, nullptr); }

long RayCaster::castSteps(double x, double y, double angle) const {
  long steps = 0;
  castCounted(x, y, angle, &steps);
  return steps;
}

void RayCaster::castScan(const Pose2D& pose, const ScanGeometry& geom, float* out) const {
  double px, py;
  grid_->worldToGrid(pose.x, pose.y, &px, &py);
  const double gx = px * inv_res_ + 1.0, gy = py * inv_res_ + 1.0;
  const float res = static_cast<float>(grid_->resolution());
  if (!(gx >= 1.0 && gy >= 1.0 && gx < stride_ - 1 && gy < grid_->height() + 1)) {
    std::fill(out, out + geom.beams, 0.0f);
    return;
  }
  const float fgx = static_cast<float>(gx), fgy = static_cast<float>(gy);
  const uint8_t v0 = table_[static_cast<size_t>(static_cast<int>(fgy)) * stride_ + static_cast<int>(fgx)];
  if (v0 == kObstacle) {
    std::fill(out, out + geom.beams, 0.0f);
    return;
  }
  // Beam directions in the grid frame: the cached table rotated by the heading.
  const std::vector<double>& table = beamTable(geom);
  const double* base_c = table.data();
  const double* base_s = table.data() + geom.beams;
  thread_local std::vector<float> dirs;
  dirs.resize(2 * static_cast<size_t>(geom.beams) + 16);
  float* dxs = dirs.data();
  float* dys = dirs.data() + geom.beams + 8;
  const double heading = pose.yaw - grid_->origin().yaw;
  const double ch = std::cos(heading), sh = std::sin(heading);
  for (int k = 0; k < geom.beams; ++k) {
    dxs[k] = static_cast<float>(ch * base_c[k] - sh * base_s[k]);
    dys[k] = static_cast<float>(sh * base_c[k] + ch * base_s[k]);
  }
  int i = 0;
#ifdef RL2_HAVE_X86
  const SimdLevel level = activeSimdLevel();
  // A ray crosses at most ~2 boundaries per cell of range; far more steps mean a lane that
  // cannot cross one, which the scalar walk below handles.
  const int max_steps = 4 * static_cast<int>(max_range_cells_) + 256;
  bool unfinished = false;
  if (level == SimdLevel::kAvx512) {
    for (; i + 64 <= geom.beams; i += 64) {
      unfinished |= castGroups16<4>(table_.data(), stride_, fgx, fgy, dxs + i, dys + i, max_range_cells_, res, max_steps, out + i);
    }
    for (; i + 32 <= geom.beams; i += 32) {
      unfinished |= castGroups16<2>(table_.data(), stride_, fgx, fgy, dxs + i, dys + i, max_range_cells_, res, max_steps, out + i);
    }
    for (; i + 16 <= geom.beams; i += 16) {
      unfinished |= castGroups16<1>(table_.data(), stride_, fgx, fgy, dxs + i, dys + i, max_range_cells_, res, max_steps, out + i);
    }
  }
  if (level >= SimdLevel::kAvx2) {
    for (; i + 32 <= geom.beams; i += 32) {
      unfinished |= castGroups<4>(table_.data(), stride_, fgx, fgy, dxs + i, dys + i, max_range_cells_, res, max_steps, out + i);
    }
    for (; i + 8 <= geom.beams; i += 8) {
      unfinished |= castGroups<1>(table_.data(), stride_, fgx, fgy, dxs + i, dys + i, max_range_cells_, res, max_steps, out + i);
    }
  }
  if (unfinished) {
    for (int k = 0; k < i; ++k) {
      if (std::isnan(out[k])) out[k] = castCells(fgx, fgy, dxs[k], dys[k], nullptr) * res;
    }
  }
#endif
  for (; i < geom.beams; ++i) out[i] = castCells(fgx, fgy, dxs[i], dys[i], nullptr) * res;
}

void RayCaster::castScans(const Pose2D* poses, int n, const ScanGeometry& geom, float* out) const {
  for (int k = 0; k < n; ++k) castScan(poses[k], geom, out + static_cast<size_t>(k) * geom.beams);
}

void RayCaster::castCircles(const Pose2D& pose, const ScanGeometry& geom, const Circle* circles, int n,
                            float* out) {
  const double reach = geom.max_range;
  const bool wrap = geom.fullCircle();
  const std::vector<double>& table = beamTable(geom);
  const double* rel_c = table.data();
  const double* rel_s = table.data() + geom.beams;
  const double ch = std::cos(pose.yaw), sh = std::sin(pose.yaw);
  for (int k = 0; k < n; ++k) {
    const Circle& c = circles[k];
    const double wx = c.x - pose.x, wy = c.y - pose.y;
    const double d2 = wx * wx + wy * wy;
    const double r2 = c.r * c.r;
    if (d2 > (reach + c.r) * (reach + c.r) || !(c.r > 0.0)) continue;
    if (d2 <= r2) {  // the sensor is inside the circle: every beam is blocked at once
      std::fill(out, out + geom.beams, 0.0f);
      return;
    }
    // Centre in the sensor frame, so beam directions come straight from the table.
    const double ex = ch * wx + sh * wy, ey = -sh * wx + ch * wy;
    const double dist = std::sqrt(d2);
    const double bearing = std::atan2(ey, ex);
    const double half = std::asin(std::min(1.0, c.r / dist));
    const int lo = static_cast<int>(std::ceil((bearing - half - geom.angle_min) / geom.angle_increment));
    const int hi = static_cast<int>(std::floor((bearing + half - geom.angle_min) / geom.angle_increment));
    for (int i = lo; i <= hi; ++i) {
      int idx = i;
      if (wrap) {
        idx %= geom.beams;
        if (idx < 0) idx += geom.beams;
      } else if (idx < 0 || idx >= geom.beams) {
        continue;
      }
      const double b = ex * rel_c[idx] + ey * rel_s[idx];
      const double disc = b * b - (d2 - r2);
      if (disc < 0.0 || b <= 0.0) continue;
      const double t = b - std::sqrt(disc);
      if (t <= reach && t < out[idx]) out[idx] = static_cast<float>(t);
    }
  }
}

}  // namespace rl2
