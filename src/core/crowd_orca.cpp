// The crowd's ORCA model (CrowdModel::kOrca, crowd.h): Crowd::orcaMove and the model's name.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "rl2/crowd.h"
#include "rl2/orca.h"

namespace rl2 {
namespace {

constexpr double kRobotGap = 1e-6;  ///< [m] the least gap a step cut short leaves to a robot
constexpr int kCutRounds = 16;  ///< rounds of shortened steps before a pair still too close stops

}  // namespace

CrowdModel crowdModelFrom(const std::string& name) {
  if (name == "social_force") return CrowdModel::kSocialForce;
  if (name == "orca") return CrowdModel::kOrca;
  throw std::invalid_argument("crowd model must be social_force or orca, got '" + name + "'");
}

const char* crowdModelName(CrowdModel model) { return model == CrowdModel::kOrca ? "orca" : "social_force"; }

namespace {

/// The part c in [0, 1] of a relative move (mx, my) a pair at offset (rx, ry) may take so that its
/// squared distance stays at least floor2 (the smaller root of |r + c m|^2 = floor2); false when
/// the whole move keeps it (nothing to cut).
bool partKeepingApart(double rx, double ry, double mx, double my, double floor2, double* c) {
  const double ex = rx + mx, ey = ry + my;
  if (ex * ex + ey * ey >= floor2 - 1e-12) return false;
  const double qa = mx * mx + my * my, qb = rx * mx + ry * my, qc = rx * rx + ry * ry - floor2;
  const double disc = std::max(0.0, qb * qb - qa * qc);
  *c = qa > 1e-18 ? std::clamp((-qb - std::sqrt(disc)) / qa, 0.0, 1.0) : 0.0;
  return true;
}

}  // namespace

void Crowd::orcaMove(double dt, const Agent* agents, int n_agents) {
  const CrowdSettings& s = settings_;
  const size_t n = peds_.size();
  const double range2 = s.orca_range * s.orca_range;
  const double half_cell = 0.5 * df_->resolution();
  near_pairs_.clear();
  near_robots_.clear();
  double fastest = 0.0;  // [m/s] the speed cap of the fastest: pairs farther apart than twice its step cannot touch
  double max_radius = 0.0;  // [m] the largest body: with reach_step, how far apart a pair that could touch may be
  for (const Pedestrian& p : peds_) {
    fastest = std::max(fastest, s.max_speed_factor * std::max(p.v0, s.speed_min));
    max_radius = std::max(max_radius, p.radius);
  }
  const double reach_step = 2.0 * fastest * dt;
  // people: reciprocal, half each, against the orca_max_neighbors nearest within orca_range (RVO2's
  // maxNeighbors: a choice against everyone in reach of a dense crowd is over-constrained and, more
  // often than not, left with no velocity at all), from the hash's cells within reach
  const int reach = static_cast<int>(std::ceil(s.orca_range / cell_));
  const double inv_cell = 1.0 / cell_;
  const size_t most = static_cast<size_t>(s.orca_max_neighbors);
  std::vector<std::pair<double, int>>& near = orca_near_;
  std::vector<OrcaPlane>& planes = orca_planes_;
  // the people's positions and radii in the hash's order, packed (the scan below reads them cell by cell)
  orca_xyr_.resize(3 * n);
  for (size_t k = 0; k < n; ++k) {
    const Pedestrian& p = peds_[cell_items_[k]];
    orca_xyr_[3 * k] = p.x;
    orca_xyr_[3 * k + 1] = p.y;
    orca_xyr_[3 * k + 2] = p.radius;
  }
  new_vx_.resize(n);
  new_vy_.resize(n);
  if (orca_lim2_.size() != n) orca_lim2_.assign(n, range2);  // (a new crowd: no last step to start from)
  near.resize(n + 1);  // room for everyone (the scan writes one past the last it keeps)
  for (size_t i = 0; i < n; ++i) {
    const Pedestrian& a = peds_[i];
    planes.clear();  // the hard ones first (kept when the program has to give): the wall, then robots
    // the nearest wall: a still point at the obstacle's edge, avoided alone
    double wx = 0.0, wy = 0.0;
    const double dw = df_->interpolate(a.x, a.y, &wx, &wy) - half_cell;
    const double wl = std::sqrt(wx * wx + wy * wy);
    if (dw < s.cutoff && wl > 1e-9) {
      planes.push_back(orcaPlane(-dw * wx / wl, -dw * wy / wl, a.vx, a.vy, 0.0, 0.0, a.radius, s.orca_obstacle_horizon,
                                 dt, 1.0));
    }
    // robots: a person takes robot_weight (at most 1) of the avoidance: 1 all of it (a robot is not
    // assumed to give way), 0 none (people who ignore the robot, and may walk into it)
    if (s.robot_weight > 0.0) {
      const double share = std::min(1.0, s.robot_weight);
      for (int k = 0; k < n_agents; ++k) {
        const Agent& r = agents[k];
        const double dx = r.x - a.x, dy = r.y - a.y, rr = a.radius + r.radius;
        if (dx * dx + dy * dy > range2) continue;
        planes.push_back(orcaPlane(dx, dy, a.vx, a.vy, r.vx, r.vy, rr + s.orca_margin, s.orca_time_horizon, dt, share));
        if (dx * dx + dy * dy < (rr + reach_step) * (rr + reach_step)) near_robots_.emplace_back(static_cast<int>(i), k);
      }
    }
    const size_t hard = planes.size();
    // the nearest people
    const int cx = ped_cell_[i] % gw_, cy = ped_cell_[i] / gw_;
    const int x0 = std::max(0, cx - reach), x1 = std::min(gw_ - 1, cx + reach);
    double gx, gy;  // the person in the grid's frame (the hash's cells)
    df_->grid().worldToGrid(a.x, a.y, &gx, &gy);
    // everyone within sqrt(lim2) (at most orca_range) into `near`: (squared distance, place in the
    // hash's order), without a branch per candidate (the list keeps whoever counts)
    auto scan = [&](double lim2) {
      size_t m = 0;
      // the rows within the limit (the person's own always: it may stand clamped into it)
      const double lim = std::sqrt(lim2);
      const int y0 = std::min(cy, std::max(std::max(0, cy - reach), static_cast<int>((gy - lim) * inv_cell)));
      const int y1 = std::max(cy, std::min(std::min(gh_ - 1, cy + reach), static_cast<int>((gy + lim) * inv_cell)));
      for (int y = y0; y <= y1; ++y) {
        // the row's cells that reach within the limit are one run of the counting-sorted items (a row
        // wholly beyond it holds nobody who counts; the run's ends are truncated, not floored: below 0
        // both clamp to x0 >= 0)
        const double off = y > cy ? y * cell_ - gy : (y < cy ? gy - (y + 1) * cell_ : 0.0);
        const double half2 = lim2 - off * off;
        if (half2 < 0.0) continue;
        const double half = std::sqrt(half2);
        const int xa = std::max(x0, static_cast<int>((gx - half) * inv_cell));
        const int xb = std::min(x1, static_cast<int>((gx + half) * inv_cell));
        if (xa > xb) continue;
        const int end = cell_start_[y * gw_ + xb + 1];
        for (int k = cell_start_[y * gw_ + xa]; k < end; ++k) {
          const double dx = orca_xyr_[3 * k] - a.x, dy = orca_xyr_[3 * k + 1] - a.y, d2 = dx * dx + dy * dy;
          near[m] = {d2, k};
          m += static_cast<size_t>((d2 <= lim2) & (cell_items_[k] != static_cast<int>(i)));
        }
      }
      return m;
    };
    // The `most` nearest: first within the last step's `most`-th nearest distance grown by what a
    // step can close (reach_step; never less than this step's pairs' reach). Exact whenever `most` are
    // found there (the `most`-th nearest is then no farther); otherwise (people respawned, a crowd
    // thinning) the whole orca_range again.
    const double pair_reach = a.radius + max_radius + reach_step;  // this step's: the pairs are never missed
    const double lim2 = std::min(range2, std::max(orca_lim2_[i], pair_reach * pair_reach));
    size_t m = scan(lim2);
    if (m < most && lim2 < range2) m = scan(range2);
    for (size_t q = 0; q < m; ++q) {  // the pairs that could touch within this step (each once); indices
      const int k = near[q].second, j = cell_items_[k];
      const double r = a.radius + orca_xyr_[3 * k + 2] + reach_step;
      if ((static_cast<size_t>(j) > i) & (near[q].first < r * r)) near_pairs_.emplace_back(static_cast<int>(i), j);
      near[q].second = j;
    }
    if (m > most) {  // (nth_element: O(candidates), in no particular order)
      std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(most) - 1,
                       near.begin() + static_cast<std::ptrdiff_t>(m),
                       [](const auto& u, const auto& v) { return u.first < v.first; });
      m = most;
    }
    if (m == most) {
      double far2 = 0.0;
      for (size_t q = 0; q < m; ++q) far2 = std::max(far2, near[q].first);
      const double lim = std::sqrt(far2) + reach_step + 1e-6;
      orca_lim2_[i] = lim * lim;
    } else {
      orca_lim2_[i] = range2;
    }
    // (in any order: the program's answer does not depend on it)
    for (size_t q = 0; q < m; ++q) {
      const Pedestrian& b = peds_[near[q].second];
      planes.push_back(orcaPlane(b.x - a.x, b.y - a.y, a.vx, a.vy, b.vx, b.vy, a.radius + b.radius + s.orca_margin,
                                 s.orca_time_horizon, dt, 0.5));
    }
    const double v_max = s.max_speed_factor * std::max(a.v0, s.speed_min);
    if (!orcaVelocity(planes, v_max, fx_[i], fy_[i], &new_vx_[i], &new_vy_[i], hard, &orca_proj_)) ++orca_fallbacks_;
  }
  // Bodies do not pass through each other: in a jam the program's least-violation answer can close a
  // pair past contact, so each one's step is cut to the part that keeps every pair at least as far
  // apart as contact (or as it was, if it already overlapped); so, against the robots where they now
  // are, for people who mind them. The cuts only shrink, so this ends; with every step cut to
  // nothing the people stand where they were.
  step_scale_.assign(n, 1.0);
  // rounds of cuts (a queue of people walking one behind another settles one link per round); past
  // kCutRounds, both of a pair still closing too far stop, which settles in at most n more rounds
  bool cut = true;
  for (int round = 0; cut; ++round) {
    cut = false;
    const bool stop = round >= kCutRounds;
    for (const auto& [i, j] : near_pairs_) {
      const Pedestrian& a = peds_[i];
      const Pedestrian& b = peds_[j];
      const double rx = b.x - a.x, ry = b.y - a.y, r = a.radius + b.radius;
      const double mx = (step_scale_[j] * new_vx_[j] - step_scale_[i] * new_vx_[i]) * dt;
      const double my = (step_scale_[j] * new_vy_[j] - step_scale_[i] * new_vy_[i]) * dt;
      double c;  // contact, or what they have if less
      if (!partKeepingApart(rx, ry, mx, my, std::min(r * r, rx * rx + ry * ry), &c)) continue;
      if (stop) c = 0.0;
      step_scale_[i] *= c;
      step_scale_[j] *= c;
      cut = true;
    }
    for (const auto& [i, k] : near_robots_) {  // the robot stands: only the person's step
      const Pedestrian& p = peds_[i];
      // (kept a hair off contact: the World counts any overlap, and one at rounding error, as a collision)
      const double rx = agents[k].x - p.x, ry = agents[k].y - p.y, r = p.radius + agents[k].radius + kRobotGap;
      const double mx = -step_scale_[i] * new_vx_[i] * dt, my = -step_scale_[i] * new_vy_[i] * dt;
      double c;
      if (!partKeepingApart(rx, ry, mx, my, std::min(r * r, rx * rx + ry * ry), &c)) continue;
      step_scale_[i] *= c;
      cut = true;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    Pedestrian& p = peds_[i];
    if (step_scale_[i] < 1.0) ++orca_shortened_;
    p.vx = step_scale_[i] * new_vx_[i];  // the velocity taken, for the next step's planes
    p.vy = step_scale_[i] * new_vy_[i];
    moveSafely(p, p.vx * dt, p.vy * dt, true);
  }
}

}  // namespace rl2
