#include "rl2/controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rl2/scan_input.h"

namespace rl2 {

void ControllerSettings::validate() const {
  robot.validate();
  guard.validate();
  scan.validate();
  shield.validate();
  crowd.validate();
  if (!(shield_step > 0.0) || !std::isfinite(shield_step)) {
    throw std::invalid_argument("controller: shield_step must be positive");
  }
  if (!(max_latency >= 0.0) || !std::isfinite(max_latency)) {
    throw std::invalid_argument("controller: max_latency must be >= 0");
  }
  if (!(rear_half_angle >= 0.0 && rear_half_angle <= M_PI)) {
    throw std::invalid_argument("controller: rear_half_angle must be in [0, pi]");
  }
}

ControllerSettings effectiveSettings(ControllerSettings s, const PolicyNetworkSettings& actor) {
  s.guard.radius = s.robot.radius;
  s.guard.acc_v = s.robot.acc_v;
  s.scan.radius = s.robot.radius;
  s.scan.acc_v = s.robot.acc_v;
  ShieldRanking& r = s.shield.ranking;
  r.acc_v = s.robot.acc_v;  // the candidates: what the robot can reach
  r.acc_w = s.robot.acc_w;
  r.max_v = actor.v_max;    // within the actor's limits
  r.max_w = actor.w_max;
  return s;
}

Controller::Controller(std::shared_ptr<RlPlanner> planner, const ControllerSettings& settings)
    : planner_(std::move(planner)) {
  if (!planner_) throw std::invalid_argument("controller: no planner");
  s_ = effectiveSettings(settings, planner_->settings().network);
  s_.validate();
  const RlPlannerSettings& ps = planner_->settings();
  if (ps.final_approach) filters_.push_back(std::make_unique<FinalApproachFilter>(ps.final));
  if (s_.scan_guard) filters_.push_back(std::make_unique<ScanGuardFilter>(s_.scan));
  if (s_.crowd_shield) {
    auto f = std::make_unique<CrowdShieldFilter>(s_.shield, s_.crowd, s_.robot, s_.shield_step);
    crowd_ = f.get();
    filters_.push_back(std::move(f));
  }
  if (s_.static_guard) {
    auto f = std::make_unique<StaticGuardFilter>(s_.guard);
    guard_ = f.get();
    filters_.push_back(std::move(f));
  }
  if (s_.doubtful_scan_guard) filters_.push_back(std::make_unique<ScanGuardFilter>(s_.scan, true));
  const int n = ps.network.beams;
  angles_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) angles_[i] = -M_PI + (2.0 * M_PI / n) * i;
}

void Controller::setMap(std::shared_ptr<const OccupancyGrid> grid) {
  if (!grid || grid->width() <= 0 || grid->height() <= 0) throw std::invalid_argument("controller: empty or no map");
  for (auto& f : filters_) f->setMap(grid);
  caster_.reset();  // built on the first scan that needs it (a 360-degree laser never does)
  grid_ = std::move(grid);
}

void Controller::setRoutes(std::vector<Flow> flows) {
  if (crowd_) crowd_->setRoutes(std::move(flows));
}

void Controller::setPeopleSource(CrowdShieldFilter::PeopleSource source) {
  if (crowd_) crowd_->setPeopleSource(std::move(source));
}

void Controller::reset() {
  have_last_ = false;
  planner_->reset();
  for (auto& f : filters_) f->reset();
}

void Controller::observe(const ControlInput& in) {
  if (!std::isfinite(in.t)) throw std::invalid_argument("controller: the scan's time is not finite");
  if (!in.pose.isFinite() || !in.lidar.isFinite()) throw std::invalid_argument("controller: pose is not finite");
  // REP 117: readings outside the sensor's limits are invalid or "nothing in range"; the
  // actor, the filters (the people tracker) and the checks all see the same clean scan
  clean_.assign(in.scan.ranges, in.scan.ranges + in.scan.n);
  if (std::isfinite(in.scan.range_max) || in.scan.range_min > 0.0) {
    sanitizeScan(clean_.data(), clean_.size(), in.scan.range_min, in.scan.range_max);
  }
  ControlInput cin = in;
  cin.scan.ranges = clean_.data();
  const std::string bad = scanProblem(clean_.data(), clean_.size(), in.scan.angle_min, in.scan.angle_increment);
  if (!bad.empty()) throw std::invalid_argument("bad scan: " + bad);
  // the laser's mount on the base at the scan's time
  const double c = std::cos(in.pose.yaw), s = std::sin(in.pose.yaw);
  const double dx = in.lidar.x - in.pose.x, dy = in.lidar.y - in.pose.y;
  const Pose2D mount{c * dx + s * dy, -s * dx + c * dy, normalizeAngle(in.lidar.yaw - in.pose.yaw)};
  LayoutScan layout = toBaseLayout(clean_.data(), clean_.size(), in.scan.angle_min, in.scan.angle_increment, mount,
                                   planner_->settings().network.beams, planner_->settings().max_range);
  rear_unseen_ = false;
  if (!layout.all_seen()) {
    if (!caster_ && grid_ && s_.unseen_from_map) caster_ = std::make_unique<RayCaster>(*grid_, planner_->settings().max_range);
    for (size_t i = 0; i < layout.seen.size(); ++i) {
      if (layout.seen[i]) continue;
      if (std::abs(normalizeAngle(angles_[i] - M_PI)) <= s_.rear_half_angle) rear_unseen_ = true;
      if (caster_) {
        const float r = caster_->cast(in.pose.x, in.pose.y, in.pose.yaw + angles_[i]);
        if (!(layout.ranges[i] <= r)) layout.ranges[i] = r;  // a re-projected point may be nearer
      }
    }
  }
  seen_ = std::move(layout.seen);
  planner_->pushLayout(std::move(layout.ranges));
  for (auto& f : filters_) f->observe(cin);
}

ControlOutput Controller::command(const ControlInput& in, const std::pair<double, double>* actor) {
  if (!planner_->hasScan()) throw std::logic_error("controller: no scan yet: observe one first");
  if (!in.pose.isFinite()) throw std::invalid_argument("controller: pose is not finite");
  if (!std::isfinite(in.goal_x) || !std::isfinite(in.goal_y)) throw std::invalid_argument("controller: goal is not finite");
  if (!std::isfinite(in.v) || !std::isfinite(in.w)) throw std::invalid_argument("controller: velocity is not finite");
  const double dx = in.goal_x - in.pose.x, dy = in.goal_y - in.pose.y;
  const double c = std::cos(in.pose.yaw), s = std::sin(in.pose.yaw);
  const double gx = c * dx + s * dy, gy = -s * dx + c * dy;
  // where the command starts to act: the pose driven on at the measured twist for the latency
  Pose2D acting = in.pose;
  const double lag = std::clamp(std::isfinite(in.latency) ? in.latency : 0.0, 0.0, s_.max_latency);
  if (lag > 0.0) {
    const double mid = acting.yaw + 0.5 * in.w * lag;  // the arc's midpoint heading
    acting.x += in.v * lag * std::cos(mid);
    acting.y += in.v * lag * std::sin(mid);
    acting.yaw += in.w * lag;
  }
  const std::vector<float>& ranges = planner_->ranges();
  // The speed the last command implies: the robot moves from the bound it had then toward
  // that command within its acceleration limit. A command older than max_latency (the
  // navigator drove meanwhile, or nothing did) says nothing: the measured speed alone.
  double v_bound = in.v;
  if (have_last_ && in.t > last_t_ && in.t - last_t_ <= s_.max_latency) {
    const double dv = s_.robot.acc_v * (in.t - last_t_);
    v_bound = std::max(in.v, std::clamp(last_v_, last_bound_ - dv, last_bound_ + dv));
  }
  const ControlContext ctx{in, gx, gy, acting, ranges.data(), angles_.data(), ranges.size(), v_bound};
  ControlOutput out;
  if (actor != nullptr) {
    if (!std::isfinite(actor->first) || !std::isfinite(actor->second)) {
      throw std::invalid_argument("controller: the actor's command is not finite");
    }
    out.actor_v = actor->first;
    out.actor_w = actor->second;
  } else {
    std::tie(out.actor_v, out.actor_w) = planner_->actorMean(gx, gy, in.v, in.w);
  }
  double v = out.actor_v, w = out.actor_w;
  out.steps.reserve(filters_.size());
  for (auto& f : filters_) {
    FilterStep st = f->apply(ctx, v, w);
    v = st.v;
    w = st.w;
    out.steps.push_back(ControlStep{f->name(), std::move(st)});
  }
  double lv = std::clamp(v, s_.robot.v_min, s_.robot.v_max);
  const double lw = std::clamp(w, -s_.robot.w_max, s_.robot.w_max);
  out.limited = lv != v || lw != w;
  if (rear_unseen_ && lv < 0.0) {
    lv = 0.0;
    out.blind_reverse = out.limited = true;
  }
  out.v = lv;
  out.w = lw;
  have_last_ = true;
  last_t_ = in.t;
  last_v_ = lv;
  last_bound_ = v_bound;
  return out;
}

ControlOutput Controller::compute(const ControlInput& in, const std::pair<double, double>* actor) {
  observe(in);
  return command(in, actor);
}

std::string Controller::notReady() const {
  std::string out, why;
  for (const auto& f : filters_) {
    why.clear();
    if (!f->ready(&why)) out += (out.empty() ? "" : "; ") + why;
  }
  return out;
}

}  // namespace rl2
