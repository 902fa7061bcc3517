#include "rl2/global_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>
#include <stdexcept>

namespace rl2 {

void PlannerSettings::validate() const {
  if (!(neutral_cost > 0.0)) throw std::invalid_argument("planner: neutral_cost must be positive");
  if (!(cost_factor >= 0.0)) throw std::invalid_argument("planner: cost_factor must be >= 0");
  if (!(default_tolerance >= 0.0)) throw std::invalid_argument("planner: default_tolerance must be >= 0");
  if (max_expansions < 1) throw std::invalid_argument("planner: max_expansions must be >= 1");
}

GlobalPlanner::GlobalPlanner(const PlannerSettings& s) : s_(s) { s_.validate(); }

namespace {

inline bool traversable(uint8_t c, bool allow_unknown) {
  return c < cost::kInscribed || (c == cost::kUnknown && allow_unknown);
}

}  // namespace

PlanResult GlobalPlanner::plan(const Costmap& cm, double sx, double sy, double gx, double gy, double tolerance) {
  PlanResult r;
  if (!std::isfinite(sx) || !std::isfinite(sy) || !std::isfinite(gx) || !std::isfinite(gy)) {
    r.error = "start or goal is not finite";
    return r;
  }
  const int w = cm.width(), h = cm.height();
  int scx, scy, gcx, gcy;
  if (!cm.worldToCell(sx, sy, &scx, &scy)) {
    r.error = "the start is outside the costmap";
    return r;
  }
  std::ostringstream goal_text;
  goal_text << "goal (" << gx << ", " << gy << ")";
  if (!cm.worldToCell(gx, gy, &gcx, &gcy)) {
    r.error = goal_text.str() + " is outside the map";
    return r;
  }
  const bool unk = s_.allow_unknown;
  // A start in an untraversable cell (e.g. pushed into inflation by a pedestrian) is
  // planned from anyway, as navfn does: only the goal is checked.
  if (!traversable(cm.cost(gcx, gcy), unk)) {
    const double tol = tolerance < 0.0 ? s_.default_tolerance : tolerance;
    const int rad = static_cast<int>(std::ceil(tol / cm.resolution()));
    double best = std::numeric_limits<double>::infinity();
    int bx = -1, by = -1;
    for (int dy = -rad; dy <= rad; ++dy)
      for (int dx = -rad; dx <= rad; ++dx) {
        const int x = gcx + dx, y = gcy + dy;
        if (x < 0 || y < 0 || x >= w || y >= h || !traversable(cm.cost(x, y), unk)) continue;
        const double d = std::hypot(dx, dy) * cm.resolution();
        if (d <= tol && d < best) {
          best = d;
          bx = x;
          by = y;
        }
      }
    if (bx < 0) {
      std::ostringstream os;
      os << goal_text.str() << " is inside an obstacle (cost " << static_cast<int>(cm.cost(gcx, gcy))
         << ") with no free cell within the " << tol << " m tolerance";
      r.error = os.str();
      return r;
    }
    gcx = bx;
    gcy = by;
  }
  const size_t n = static_cast<size_t>(w) * h;
  if (g_.size() != n) {
    g_.assign(n, 0.0f);
    parent_.assign(n, -1);
    stamp_.assign(n, 0);
    generation_ = 0;
  }
  // Generation stamps instead of clearing a million cells per plan: a cell's g is valid
  // when stamp == generation (open or closed), and it is closed when stamp == generation + 1.
  generation_ += 2;
  if (generation_ >= 0xFFFFFFF0u) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 2;
  }
  const uint32_t seen = generation_, done = generation_ + 1;
  const int start = scy * w + scx, goal = gcy * w + gcx;
  const float nc = static_cast<float>(s_.neutral_cost), cf = static_cast<float>(s_.cost_factor);
  const std::vector<uint8_t>& c = cm.costs();
  const float inf = std::numeric_limits<float>::infinity();
  auto stepCost = [&](int j) {
    const uint8_t cj = c[j];
    if (!traversable(cj, unk)) return inf;
    return nc + cf * static_cast<float>(cj == cost::kUnknown ? cost::kInscribed - 1 : cj);
  };
  auto heuristic = [&](int i) {
    if (!s_.use_astar) return 0.0f;
    const int x = i % w, y = i / w;
    const float dx = static_cast<float>(std::abs(x - gcx)), dy = static_cast<float>(std::abs(y - gcy));
    // Octile distance times the cheapest step cost: admissible and consistent.
    return nc * (std::max(dx, dy) + static_cast<float>(M_SQRT2 - 1.0) * std::min(dx, dy));
  };
  // Open list: a radix heap on f quantized to 1/kKeyScale (A* with a consistent heuristic
  // pops non-decreasing f, which is all a radix heap needs). Equal keys come out last-in
  // first-out, i.e. deepest first, which keeps the search narrow on plateaus of equal f.
  // The quantization can cost at most 1/kKeyScale per expansion over the optimum.
  constexpr float kKeyScale = 16.0f;
  for (auto& b : buckets_) b.clear();
  uint32_t last = 0;
  size_t open_size = 0;
  auto bucketOf = [&](uint32_t key) { return key == last ? 0 : 32 - __builtin_clz(key ^ last); };
  auto push = [&](float f, int i) {
    const uint32_t key = static_cast<uint32_t>(f * kKeyScale);
    buckets_[bucketOf(key)].push_back({key, i});
    ++open_size;
  };
  g_[start] = 0.0f;
  parent_[start] = -1;
  stamp_[start] = seen;
  push(heuristic(start), start);
  const int offs[8] = {1, -1, w, -w, w + 1, -w + 1, w - 1, -w - 1};
  const int dxs[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dys[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const float len[8] = {1, 1, 1, 1, float(M_SQRT2), float(M_SQRT2), float(M_SQRT2), float(M_SQRT2)};
  long expansions = 0;
  bool found = false;
  while (open_size > 0) {
    if (buckets_[0].empty()) {
      int b = 1;
      while (buckets_[b].empty()) ++b;
      uint32_t lo = UINT32_MAX;
      for (const auto& e : buckets_[b]) lo = std::min(lo, e.first);
      last = lo;
      for (const auto& e : buckets_[b]) buckets_[bucketOf(e.first)].push_back(e);
      buckets_[b].clear();
    }
    const int i = buckets_[0].back().second;
    buckets_[0].pop_back();
    --open_size;
    if (stamp_[i] == done) continue;
    stamp_[i] = done;
    if (i == goal) {
      found = true;
      break;
    }
    if (++expansions > s_.max_expansions) {
      r.error = "planner gave up after " + std::to_string(s_.max_expansions) + " expansions (timeout)";
      r.expansions = expansions;
      return r;
    }
    const int x = i % w, y = i / w;
    const bool interior = x > 0 && y > 0 && x < w - 1 && y < h - 1;
    const float gi = g_[i];
    for (int k = 0; k < 8; ++k) {
      if (!interior) {
        const int nx = x + dxs[k], ny = y + dys[k];
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      }
      const int j = i + offs[k];
      if (stamp_[j] == done) continue;
      const float sc = stepCost(j);
      if (sc == inf) continue;
      // No corner cutting through untraversable cells.
      if (k >= 4 && (!traversable(c[i + dxs[k]], unk) || !traversable(c[i + dys[k] * w], unk))) continue;
      const float gj = gi + len[k] * sc;
      if (stamp_[j] != seen || gj < g_[j]) {
        stamp_[j] = seen;
        g_[j] = gj;
        parent_[j] = i;
        push(gj + heuristic(j), j);
      }
    }
  }
  r.expansions = expansions;
  if (!found) {
    r.error = goal_text.str() + " is unreachable from the start";
    return r;
  }
  std::vector<int> cells;
  for (int i = goal; i != -1; i = parent_[i]) cells.push_back(i);
  std::reverse(cells.begin(), cells.end());
  r.path.reserve(2 * cells.size());
  for (int i : cells) {
    double x, y;
    cm.cellToWorld(i % w, i / w, &x, &y);
    r.path.push_back(x);
    r.path.push_back(y);
  }
  cm.cellToWorld(gcx, gcy, &r.goal_x, &r.goal_y);
  r.cost = g_[goal];
  r.ok = true;
  return r;
}

void lookAhead(const std::vector<double>& path, double x, double y, double lookahead, double* ox, double* oy) {
  const size_t n = path.size() / 2;
  if (n == 0) {
    *ox = x;
    *oy = y;
    return;
  }
  size_t nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    const double d = std::hypot(path[2 * i] - x, path[2 * i + 1] - y);
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  double acc = 0.0;
  for (size_t i = nearest; i + 1 < n; ++i) {
    const double seg = std::hypot(path[2 * i + 2] - path[2 * i], path[2 * i + 3] - path[2 * i + 1]);
    if (acc + seg >= lookahead) {
      const double t = (lookahead - acc) / seg;
      *ox = path[2 * i] + t * (path[2 * i + 2] - path[2 * i]);
      *oy = path[2 * i + 1] + t * (path[2 * i + 3] - path[2 * i + 1]);
      return;
    }
    acc += seg;
  }
  *ox = path[2 * (n - 1)];
  *oy = path[2 * (n - 1) + 1];
}

}  // namespace rl2
