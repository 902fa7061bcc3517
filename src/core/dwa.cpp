#include "rl2/dwa.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rl2 {

void DwaSettings::validate() const {
  auto fail = [](const char* w) { throw std::invalid_argument(std::string("dwa: ") + w); };
  if (!(max_vel_x >= min_vel_x)) fail("max_vel_x must be >= min_vel_x");
  if (!(max_vel_theta >= min_vel_theta)) fail("max_vel_theta must be >= min_vel_theta");
  if (!(acc_lim_x > 0.0) || !(acc_lim_theta > 0.0)) fail("acceleration limits must be positive");
  if (!(sim_time > 0.0) || !(sim_granularity > 0.0)) fail("sim_time and sim_granularity must be positive");
  if (vx_samples < 1 || vth_samples < 1) fail("vx_samples and vth_samples must be >= 1");
  if (!(controller_frequency > 0.0)) fail("controller_frequency must be positive");
  if (!(oscillation_reset_dist >= 0.0) || !(oscillation_reset_angle >= 0.0)) fail("oscillation resets must be >= 0");
  if (!(scaling_speed >= 0.0) || !(max_scaling_factor >= 0.0)) fail("scaling_speed and max_scaling_factor must be >= 0");
}

DwaPlanner::DwaPlanner(const DwaSettings& s) : s_(s) { s_.validate(); }

void DwaPlanner::setPlan(const std::vector<double>& path) {
  plan_ = path;
  flip_blocked_ = false;
  last_w_sign_ = 0;
}

void DwaPlanner::buildMaps(const Costmap& cm) {
  w_ = cm.width();
  h_ = cm.height();
  const size_t n = static_cast<size_t>(w_) * h_;
  const float inf = std::numeric_limits<float>::infinity();
  path_dist_.assign(n, inf);
  goal_dist_.assign(n, inf);
  queue_.clear();
  // Seeds: the plan's cells inside the window; the local goal = the last of them.
  int gx = -1, gy = -1;
  const size_t m = plan_.size() / 2;
  for (size_t i = 0; i < m; ++i) {
    int cx, cy;
    if (!cm.worldToCell(plan_[2 * i], plan_[2 * i + 1], &cx, &cy)) {
      if (gx >= 0) break;  // left the window after having entered it
      continue;
    }
    path_dist_[static_cast<size_t>(cy) * w_ + cx] = 0.0f;
    gx = cx;
    gy = cy;
  }
  auto grow = [&](std::vector<float>& d) {
    // Breadth-first (4-connected, like base_local_planner's MapGrid) over non-lethal cells.
    queue_.clear();
    for (size_t i = 0; i < n; ++i)
      if (d[i] == 0.0f) queue_.push_back(static_cast<int>(i));
    for (size_t q = 0; q < queue_.size(); ++q) {
      const int i = queue_[q], x = i % w_, y = i / w_;
      const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
      for (const auto& p : nb) {
        if (p[0] < 0 || p[1] < 0 || p[0] >= w_ || p[1] >= h_) continue;
        const int j = p[1] * w_ + p[0];
        if (d[j] != inf || cm.cost(p[0], p[1]) >= cost::kInscribed) continue;
        d[j] = d[i] + 1.0f;
        queue_.push_back(j);
      }
    }
  };
  if (gx >= 0) {
    grow(path_dist_);
    goal_dist_[static_cast<size_t>(gy) * w_ + gx] = 0.0f;
    grow(goal_dist_);
  }
}

uint8_t DwaPlanner::blockingCost(const Costmap& cm, double v) const {
  const double speed = std::fabs(v);
  if (speed <= s_.scaling_speed || s_.max_vel_x <= s_.scaling_speed || s_.max_scaling_factor <= 0.0) return cost::kInscribed;
  const double scale = 1.0 + s_.max_scaling_factor * std::min(1.0, (speed - s_.scaling_speed) / (s_.max_vel_x - s_.scaling_speed));
  const CostmapSettings& cs = cm.settings();
  // Costs fall monotonically with the distance beyond the padded radius: the cost at the
  // scaled radius is the least cost of a cell inside it (0 beyond the inflation: every
  // inflated cell then counts, the most the costs tell).
  const uint8_t c = inflationCost(cs.paddedRadius() * scale, cs);
  return std::max<uint8_t>(1, std::min<uint8_t>(c, cost::kInscribed));
}

double DwaPlanner::lethalClearance(const Costmap& cm, double x, double y) const {
  // the nearest lethal cell's centre within the padded radius and a cell (beyond it a cell
  // is not inscribed); none there: that reach
  const double res = cm.resolution();
  const double reach = cm.settings().paddedRadius() + res;
  int cx, cy;
  if (!cm.worldToCell(x, y, &cx, &cy)) return 0.0;
  const int r = static_cast<int>(std::ceil(reach / res));
  double best2 = reach * reach;
  for (int j = std::max(0, cy - r); j <= std::min(h_ - 1, cy + r); ++j)
    for (int i = std::max(0, cx - r); i <= std::min(w_ - 1, cx + r); ++i) {
      if (cm.cost(i, j) != cost::kLethal) continue;
      double px, py;
      cm.cellToWorld(i, j, &px, &py);
      best2 = std::min(best2, (px - x) * (px - x) + (py - y) * (py - y));
    }
  return std::sqrt(best2);
}

double DwaPlanner::score(const Costmap& cm, const Pose2D& pose, double v, double w, bool* valid) const {
  // Simulate at constant (v, w); step so that consecutive points are sim_granularity apart.
  const double dist = std::max(std::fabs(v) * s_.sim_time, std::fabs(w) * s_.sim_time * 0.2);
  const int steps = std::max(1, static_cast<int>(std::ceil(dist / s_.sim_granularity)));
  const double dt = s_.sim_time / steps;
  double x = pose.x, y = pose.y, th = pose.yaw;
  int max_cost = 0;
  // A robot already inside the inscribed zone (pushed there by a person, or its real motion
  // lagged the simulated one) may leave it: until it is out, inscribed cells are allowed as
  // long as the clearance (the distance to the nearest lethal cell) never falls below the
  // most it has reached on the way; lethal cells never are. The inscribed band's cost is
  // flat (253), so "the cost does not rise" would let a robot pushed into one obstacle's band
  // drive through it into another's. The speed-scaled footprint's band has no such
  // allowance: a robot too close for its speed must slow down (as dwa's).
  const uint8_t blocking = blockingCost(cm, v);
  const uint8_t here = cm.costAt(x, y);
  bool escaping = here >= cost::kInscribed && here < cost::kLethal;
  double clearance = escaping ? lethalClearance(cm, x, y) : 0.0;
  for (int k = 0; k < steps; ++k) {
    x += v * std::cos(th) * dt;
    y += v * std::sin(th) * dt;
    th += w * dt;
    const uint8_t c = cm.costAt(x, y);
    if (escaping && c < cost::kInscribed) escaping = false;
    bool blocked = c >= blocking;  // lethal, inscribed (the scaled footprint hits) or unknown
    if (blocked && escaping && c < cost::kLethal) {
      const double d = lethalClearance(cm, x, y);
      blocked = d < clearance - kClearanceSlack;
      clearance = std::max(clearance, d);
    }
    if (blocked) {
      *valid = false;
      return 0.0;
    }
    max_cost = std::max<int>(max_cost, c);
  }
  auto lookup = [&](const std::vector<float>& d, double px, double py) {
    int cx, cy;
    if (!cm.worldToCell(px, py, &cx, &cy)) return std::numeric_limits<float>::infinity();
    return d[static_cast<size_t>(cy) * w_ + cx];
  };
  const double fx = x + forward_point_ * std::cos(th), fy = y + forward_point_ * std::sin(th);
  const float pd = lookup(path_dist_, x, y), gd = lookup(goal_dist_, x, y);
  const float apd = lookup(path_dist_, fx, fy), agd = lookup(goal_dist_, fx, fy);
  if (!std::isfinite(pd) || !std::isfinite(gd)) {
    *valid = false;
    return 0.0;
  }
  const double res = cm.resolution();
  const double pdist_scale = s_.path_distance_bias * res, gdist_scale = s_.goal_distance_bias * res;
  // Final approach (goal closer than twice the forward point): only the goal distance
  // and obstacles count. With the path term a robot slightly beside the path's last
  // cells would rather stop than close the last decimetres (seen 0.3 m short).
  double c = (final_approach_ ? 0.0 : pdist_scale * pd) + gdist_scale * gd + s_.occdist_scale * max_cost;
  // dwa's alignment and goal-front critics on the forward point. A forward point in an
  // obstacle (no distance) must not look attractive: it costs the endpoint's distance
  // plus the whole forward distance.
  const float fwd_cells = static_cast<float>(forward_point_ / res);
  if (!final_approach_) c += pdist_scale * (std::isfinite(apd) ? apd : pd + fwd_cells);
  c += gdist_scale * (std::isfinite(agd) ? agd : gd + fwd_cells);
  *valid = true;
  return c;
}

DwaResult DwaPlanner::computeVelocity(const Costmap& cm, const Pose2D& pose, double v, double w) {
  DwaResult r;
  if (!pose.isFinite() || !std::isfinite(v) || !std::isfinite(w)) {
    r.error = "pose or velocity is not finite";
    return r;
  }
  if (plan_.size() < 2) {
    r.error = "no plan";
    return r;
  }
  const double gx = plan_[plan_.size() - 2], gy = plan_.back();
  if (std::hypot(gx - pose.x, gy - pose.y) <= s_.xy_goal_tolerance) {
    r.ok = true;  // arrived: stop
    return r;
  }
  buildMaps(cm);
  const double to_goal = std::hypot(gx - pose.x, gy - pose.y);
  // The forward point shrinks with the remaining distance, so that near the goal turning
  // toward it still pays off (dwa switches its forward-point critics off instead and
  // relies on a separate rotate-to-goal controller).
  forward_point_ = std::min(s_.forward_point_distance, 0.5 * to_goal);
  final_approach_ = to_goal < 2.0 * s_.forward_point_distance;
  // Oscillation: once the turn direction flipped, keep it until the robot moved a bit.
  if (flip_blocked_ && (std::hypot(pose.x - osc_x_, pose.y - osc_y_) > s_.oscillation_reset_dist ||
                        std::fabs(normalizeAngle(pose.yaw - osc_yaw_)) > s_.oscillation_reset_angle)) {
    flip_blocked_ = false;
  }
  const double period = 1.0 / s_.controller_frequency;
  // The reachable window, both ends inside the limits: a measured velocity beyond them (an
  // odometry twist is noisy) must not carry a sample past max_vel_x / max_vel_theta.
  const double v_lo = std::clamp(v - s_.acc_lim_x * period, s_.min_vel_x, s_.max_vel_x);
  const double v_hi = std::clamp(v + s_.acc_lim_x * period, s_.min_vel_x, s_.max_vel_x);
  const double w_lo = std::clamp(w - s_.acc_lim_theta * period, s_.min_vel_theta, s_.max_vel_theta);
  const double w_hi = std::clamp(w + s_.acc_lim_theta * period, s_.min_vel_theta, s_.max_vel_theta);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < s_.vx_samples; ++i) {
    const double vs = s_.vx_samples == 1 ? v_hi : v_lo + (v_hi - v_lo) * i / (s_.vx_samples - 1);
    for (int j = 0; j < s_.vth_samples; ++j) {
      const double ws = s_.vth_samples == 1 ? 0.0 : w_lo + (w_hi - w_lo) * j / (s_.vth_samples - 1);
      const int sign = ws > 1e-3 ? 1 : (ws < -1e-3 ? -1 : 0);
      if (flip_blocked_ && sign != 0 && sign != last_w_sign_ && std::fabs(vs) < 1e-3) continue;
      bool valid = false;
      ++r.evaluated;
      const double c = score(cm, pose, vs, ws, &valid);
      if (!valid) continue;
      ++r.valid;
      if (c < best) {
        best = c;
        r.v = vs;
        r.w = ws;
      }
    }
  }
  if (r.valid == 0) {
    r.error = "no valid trajectory (all " + std::to_string(r.evaluated) + " samples collide or leave the map)";
    r.v = r.w = 0.0;
    return r;
  }
  const int sign = r.w > 1e-3 ? 1 : (r.w < -1e-3 ? -1 : 0);
  if (sign != 0 && last_w_sign_ != 0 && sign != last_w_sign_ && !flip_blocked_) {
    flip_blocked_ = true;
    osc_x_ = pose.x;
    osc_y_ = pose.y;
    osc_yaw_ = pose.yaw;
  }
  if (sign != 0) last_w_sign_ = sign;
  r.cost = best;
  r.ok = true;
  return r;
}

}  // namespace rl2
