#include "rl2/control_filters.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rl2 {
namespace {

FilterStep passed(double v, double w, std::string note = "") {
  FilterStep s;
  s.v = v;
  s.w = w;
  s.note = std::move(note);
  return s;
}

std::string figure(const char* fmt, double x) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), fmt, x);
  return buf;
}

}  // namespace

FilterStep FinalApproachFilter::apply(const ControlContext& c, double v, double w) {
  const auto [fv, fw] = rule_.filter(v, w, static_cast<float>(c.goal_x), static_cast<float>(c.goal_y));
  FilterStep s = passed(fv, fw);
  s.changed = fv != v || fw != w;
  if (s.changed) s.note = "final approach: goal within " + figure("%.2f m", rule_.settings().radius);
  return s;
}

FilterStep ScanGuardFilter::apply(const ControlContext& c, double v, double w) {
  if (only_when_doubtful_ && !c.in.localization_doubtful) {
    FilterStep s = passed(v, w);
    s.value = 1.0;
    return s;
  }
  const ScanGuardResult g = guard_.filter(v, w, c.v_bound, c.ranges, c.angles, c.beams);
  FilterStep s = passed(g.v, g.w);
  s.value = g.scale;
  s.changed = g.scale < 1.0;
  if (s.changed) {
    s.note = g.scale > 0.0 ? "scan guard: speed x" + figure("%g", g.scale) + ": obstacle on the stopping arc"
                           : "scan guard: stop: no speed can stop short of the obstacle ahead";
  }
  return s;
}

CrowdShieldFilter::CrowdShieldFilter(const CrowdShieldSettings& s, const CrowdSettings& crowd,
                                     const DiffDriveSettings& robot, double dt)
    : s_(s), crowd_(crowd), robot_(robot), dt_(dt) {
  s_.validate();
  crowd_.validate();
  robot_.validate();
  if (!(dt_ > 0.0) || !std::isfinite(dt_)) throw std::invalid_argument("crowd shield: the prediction step must be positive");
}

void CrowdShieldFilter::setMap(const std::shared_ptr<const OccupancyGrid>& grid) {
  auto shield = std::make_unique<CrowdShield>(grid, s_, crowd_, robot_, dt_);
  shield->setRoutes(routes_);
  shield_ = std::move(shield);
  observed_t_ = -1e300;
}

bool CrowdShieldFilter::ready(std::string* why) const {
  if (shield_) return true;
  if (why) *why = "crowd shield waiting for a map";
  return false;
}

void CrowdShieldFilter::setRoutes(std::vector<Flow> flows) {
  routes_ = std::move(flows);
  if (shield_) shield_->setRoutes(routes_);
}

void CrowdShieldFilter::reset() {
  if (shield_) shield_->reset();
  observed_t_ = -1e300;
}

void CrowdShieldFilter::observe(const ControlInput& in) {
  if (!shield_) return;
  const ScanView& sc = in.scan;
  auto track = [&] {
    shield_->observe(in.t, in.lidar, sc.ranges, sc.n, sc.angle_min, sc.angle_increment, sc.range_min, sc.range_max);
  };
  observe_error_.clear();
  try {
    track();
  } catch (const std::invalid_argument&) {
    // time went back (a restarted simulation, a looped bag): track afresh
    shield_->reset();
    try {
      track();
    } catch (const std::invalid_argument& e) {
      observe_error_ = std::string("scan not tracked: ") + e.what();
      observed_t_ = -1e300;
      return;
    }
  }
  observed_t_ = in.t;
}

FilterStep CrowdShieldFilter::apply(const ControlContext& c, double v, double w) {
  if (!shield_) return passed(v, w, "skipped: crowd shield waiting for a map");
  if (c.in.t != observed_t_) {
    return passed(v, w, "skipped: " + (observe_error_.empty() ? std::string("no scan tracked at this time") : observe_error_));
  }
  RobotState robot;
  robot.pose = c.in.pose;
  robot.v = c.in.v;
  robot.w = c.in.w;
  ShieldDecision d;
  if (source_) {
    std::vector<Pedestrian> people;
    Pose2D pose = robot.pose;
    source_(c.in.t, robot.pose, shield_->alignedRobot(c.in.t, robot.pose), &people, &pose);
    robot.pose = pose;
    d = shield_->filterAmong(people, robot, c.in.goal_x, c.in.goal_y, v, w);
  } else {
    d = shield_->filter(c.in.t, robot, c.in.goal_x, c.in.goal_y, v, w);
  }
  FilterStep s = passed(d.v, d.w);
  s.value = d.gap;
  s.changed = d.vetoed;
  if (d.vetoed) {
    s.note = "crowd shield: predicted gap " + figure("%.2f m", d.gap) + " within " + figure("%g s", s_.horizon);
  }
  return s;
}

void StaticGuardFilter::setMap(const std::shared_ptr<const OccupancyGrid>& grid) {
  guard_ = std::make_unique<StaticGuard>(*grid, s_);
  align_ = s_.scan_alignment ? std::make_unique<ScanAlignment>(*grid) : nullptr;
}

bool StaticGuardFilter::ready(std::string* why) const {
  if (guard_) return true;
  if (why) *why = "static guard waiting for a map";
  return false;
}

namespace {
constexpr double kGuardReach = 1.0;  // [m] longer than any stopping path the guard checks (1 m/s: 0.6 m)
}  // namespace

FilterStep StaticGuardFilter::apply(const ControlContext& c, double v, double w) {
  if (!guard_) return passed(v, w, "skipped: static guard waiting for a map");
  // The scan was taken at in.pose; where it puts the robot then, driven on as the estimate is
  // to where the command acts.
  Pose2D aligned;
  ScanAlignmentResult fit;  // ok false: no fit, or not trusted
  // Far enough from the map that no correction the fit is trusted with could make the
  // command unsafe: no fit (it costs a few hundred microseconds).
  const double reach = align_ ? align_->settings().max_shift + align_->settings().max_turn * kGuardReach : 0.0;
  if (align_ && guard_->slack(c.acting, c.v_bound, v, w) < reach) {
    fit = align_->align(c.in.pose, c.ranges, c.angles, c.beams);
    if (fit.ok) {
      const Pose2D& e = c.in.pose;
      const double ce = std::cos(e.yaw), se = std::sin(e.yaw), dx = c.acting.x - e.x, dy = c.acting.y - e.y;
      const double fx = ce * dx + se * dy, fy = -se * dx + ce * dy;  // acting in the scan pose's frame
      const double ca = std::cos(fit.pose.yaw), sa = std::sin(fit.pose.yaw);
      aligned = Pose2D{fit.pose.x + ca * fx - sa * fy, fit.pose.y + sa * fx + ca * fy,
                       normalizeAngle(fit.pose.yaw + c.acting.yaw - e.yaw)};
    }
  }
  const GuardedCommand g = guard_->filter(c.acting, fit.ok ? &aligned : nullptr, c.v_bound, v, w);
  FilterStep s = passed(g.v, g.w);
  s.value = g.scale;
  s.changed = g.scale < 1.0;
  if (s.changed) s.note = "static guard: kept " + figure("%.0f %%", 100.0 * g.scale) + " of the speed";
  if (g.w != w) s.note += figure(", turn %.2f", w) + figure(" -> %.2f rad/s", g.w);
  if (s.changed && fit.ok) {
    s.note += figure("; the scan puts the robot %.3f m", std::hypot(fit.pose.x - c.in.pose.x, fit.pose.y - c.in.pose.y)) +
              figure(", %.3f rad from the estimate", normalizeAngle(fit.pose.yaw - c.in.pose.yaw));
  }
  return s;
}

}  // namespace rl2
