#include "rl2/crowd_shield.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rl2 {
namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("crowd shield: " + what); }

void positive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v)) bad(std::string(name) + " must be positive, got " + std::to_string(v));
}

void nonNegative(double v, const char* name) {
  if (!(v >= 0.0) || !std::isfinite(v)) bad(std::string(name) + " must be >= 0, got " + std::to_string(v));
}

/// n values from a to b, as numpy.linspace computes them (the last one exactly b).
std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> out(static_cast<size_t>(n), a);
  if (n < 2) return out;
  const double step = (b - a) / (n - 1);
  for (int i = 1; i < n - 1; ++i) out[i] = i * step + a;
  out[n - 1] = b;
  return out;
}

/// The crowd model the prediction assumes: `crowd` with people minding robots `regard` times as much
/// (and, without people_interact, not minding each other).
CrowdSettings regarded(CrowdSettings crowd, double regard, bool people_interact) {
  crowd.robot_weight *= regard;
  crowd.people_interact = crowd.people_interact && people_interact;
  return crowd;
}

/// The people with their velocities and intended headings turned by `angle` [rad].
std::vector<Pedestrian> turned(std::vector<Pedestrian> people, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  for (Pedestrian& p : people) {
    const double vx = p.vx, hx = p.hx;
    p.vx = c * vx - s * p.vy;
    p.vy = s * vx + c * p.vy;
    p.hx = c * hx - s * p.hy;
    p.hy = s * hx + c * p.hy;
  }
  return people;
}

/// The ranking's contact rule on one rollout (gaps [steps]; pushed [steps], given with
/// passive_safety, else null): the first step with a gap <= 0, or with pushed the first step the
/// robot pushed into; `steps` when none.
int firstContact(const double* gaps, const unsigned char* pushed, int steps) {
  for (int k = 0; k < steps; ++k) {
    if (pushed != nullptr ? pushed[k] != 0 : gaps[k] <= 0.0) return k;
  }
  return steps;
}

bool finiteState(const RobotState& r) {
  return std::isfinite(r.pose.x) && std::isfinite(r.pose.y) && std::isfinite(r.pose.yaw) && std::isfinite(r.v) &&
         std::isfinite(r.w);
}

}  // namespace

PersonIntent personIntentFrom(const std::string& name) {
  if (name == "heading") return PersonIntent::kHeading;
  if (name == "speed") return PersonIntent::kSpeed;
  if (name == "routes") return PersonIntent::kRoutes;
  bad("intent must be heading, speed or routes, got '" + name + "'");
}

const char* personIntentName(PersonIntent intent) {
  switch (intent) {
    case PersonIntent::kHeading: return "heading";
    case PersonIntent::kSpeed: return "speed";
    case PersonIntent::kRoutes: return "routes";
  }
  return "?";
}

void ShieldRanking::validate() const {
  positive(window, "window");
  if (v_samples < 1 || w_samples < 1) bad("v_samples and w_samples must be >= 1");
  positive(max_v, "max_v");
  positive(max_w, "max_w");
  nonNegative(acc_v, "acc_v");
  nonNegative(acc_w, "acc_w");
  nonNegative(clearance_margin, "clearance_margin");
  nonNegative(clearance_weight, "clearance_weight");
}

void CrowdShieldSettings::validate() const {
  positive(horizon, "horizon");
  if (!(veto_horizon >= 0.0 && veto_horizon <= horizon))
    bad("veto_horizon must be in [0, horizon = " + std::to_string(horizon) + "] s, got " + std::to_string(veto_horizon));
  nonNegative(margin, "margin");
  nonNegative(spread_rate, "spread_rate");
  positive(people_radius, "people_radius");
  if (!(heading_spread >= 0.0 && heading_spread <= M_PI))
    bad("heading_spread must be in [0, pi], got " + std::to_string(heading_spread));
  if (!(robot_regard >= 0.0 && robot_regard <= 1.0))
    bad("robot_regard must be in [0, 1], got " + std::to_string(robot_regard));
  if (intent != PersonIntent::kHeading && intent != PersonIntent::kSpeed && intent != PersonIntent::kRoutes)
    bad("unknown intent");
  route_prior.validate();
  ranking.validate();
  tracker.validate();
}

std::vector<double> candidateCommands(const ShieldRanking& r, double v0, double w0) {
  if (!std::isfinite(v0) || !std::isfinite(w0)) bad("the measured velocity must be finite");
  // the window around the measured velocity, inside the limits (a measured velocity beyond a
  // limit - odometry noise - leaves the window at that limit, never beyond it)
  const auto v = linspace(std::clamp(v0 - r.acc_v * r.window, 0.0, r.max_v),
                          std::clamp(v0 + r.acc_v * r.window, 0.0, r.max_v), r.v_samples);
  const auto w = linspace(std::clamp(w0 - r.acc_w * r.window, -r.max_w, r.max_w),
                          std::clamp(w0 + r.acc_w * r.window, -r.max_w, r.max_w), r.w_samples);
  std::vector<double> out;
  out.reserve((v.size() + 1) * w.size() * 2);
  for (double vi : v) {
    for (double wi : w) {
      out.push_back(vi);
      out.push_back(wi);
    }
  }
  if (r.passive_safety) {  // braking to a stop (the rollout decelerates within the robot's limit)
    for (double wi : w) {
      out.push_back(0.0);
      out.push_back(wi);
    }
  }
  return out;
}

std::vector<double> rankRollouts(const ShieldRanking& r, const Pose2D& pose, double goal_x, double goal_y,
                                 const double* clearance, int n, int steps, const double* ex, const double* ey,
                                 const unsigned char* pushed) {
  if (r.passive_safety && pushed == nullptr) bad("passive_safety ranks by the rollouts' pushed flags: none given");
  const double d0 = std::hypot(goal_x - pose.x, goal_y - pose.y);
  std::vector<double> score(static_cast<size_t>(n));
  for (int c = 0; c < n; ++c) {
    const double* row = clearance + static_cast<size_t>(c) * steps;
    const int first_hit = firstContact(row, r.passive_safety ? pushed + static_cast<size_t>(c) * steps : nullptr, steps);
    const double least = *std::min_element(row, row + steps);
    const double progress = d0 - std::hypot(goal_x - ex[c], goal_y - ey[c]);
    // a contact's depth term lies in [-0.5, 0]: it orders contacts at the same step only
    const double depth = r.shallow_contact_first ? 0.5 * std::max(least, -1.0) : 0.0;
    score[c] = first_hit < steps ? -1e3 + first_hit + depth
                                 : progress + r.clearance_weight * std::min(least, r.clearance_margin);
  }
  return score;
}

CrowdShield::CrowdShield(std::shared_ptr<const OccupancyGrid> grid, const CrowdShieldSettings& settings,
                         const CrowdSettings& crowd, const DiffDriveSettings& robot, double dt)
    : s_((settings.validate(), settings)),
      tracker_(grid, settings.tracker),
      predictor_(grid, regarded(crowd, settings.robot_regard, settings.people_interact), robot, dt),
      steps_(std::max(1, static_cast<int>(std::lround(settings.horizon / dt)))),
      veto_steps_(settings.veto_horizon > 0.0
                      ? std::clamp(static_cast<int>(std::lround(settings.veto_horizon / dt)), 1, steps_)
                      : steps_),
      dt_(dt) {}

void CrowdShield::reset() {
  tracker_.reset();
  observed_t_ = -1e300;
}

void CrowdShield::setRoutes(std::vector<Flow> flows) {
  if (s_.intent == PersonIntent::kRoutes) predictor_.setRoutes(std::move(flows), s_.route_prior);
}

void CrowdShield::observe(double t, const Pose2D& pose, const float* ranges, size_t n, double angle_min,
                          double angle_increment, double range_min, double range_max) {
  tracker_.update(t, pose, ranges, n, angle_min, angle_increment, range_min, range_max);
  observed_t_ = t;
  observed_ = pose;
}

std::vector<Pedestrian> CrowdShield::people(double t, const Pose2D& pose) const {
  std::vector<Pedestrian> out;
  for (Pedestrian p : tracker_.people(t)) {
    if (!(std::hypot(p.x - pose.x, p.y - pose.y) < s_.people_radius)) continue;
    p.v0 = 0.0;  // no intent of its own: walks on as it walks, or a known route (kRoutes)
    p.hx = p.hy = 0.0;
    if (s_.intent == PersonIntent::kSpeed) {
      const double speed = std::hypot(p.vx, p.vy);
      if (speed > 1e-9) {  // standing people stand
        p.hx = p.vx / speed;
        p.hy = p.vy / speed;
        p.v0 = std::max(speed, s_.route_prior.preferred_speed);
      }
    }
    out.push_back(p);
  }
  return out;
}

ShieldDecision CrowdShield::filter(double t, const RobotState& robot, double goal_x, double goal_y, double v_cmd,
                                   double w_cmd) {
  if (!std::isfinite(t)) bad("time must be finite");
  RobotState r = robot;
  r.pose = alignedRobot(t, robot.pose);
  return filterAmong(people(t, r.pose), r, goal_x, goal_y, v_cmd, w_cmd);
}

Pose2D CrowdShield::alignedRobot(double t, const Pose2D& pose) const {
  if (t != observed_t_) return pose;
  // this scan's alignment to the map moves the robot too: where the scan puts it
  const Pose2D& a = tracker_.alignedPose();
  const double d = a.yaw - observed_.yaw, c = std::cos(d), s = std::sin(d);
  const double dx = pose.x - observed_.x, dy = pose.y - observed_.y;
  return Pose2D{a.x + c * dx - s * dy, a.y + s * dx + c * dy, pose.yaw + d};
}

ShieldDecision CrowdShield::filterAmong(const std::vector<Pedestrian>& people, const RobotState& robot, double goal_x,
                                        double goal_y, double v_cmd, double w_cmd) {
  if (!finiteState(robot)) bad("the robot's pose and velocity must be finite");
  if (!std::isfinite(goal_x) || !std::isfinite(goal_y)) bad("the sub-goal must be finite");
  if (!std::isfinite(v_cmd) || !std::isfinite(w_cmd)) bad("the actor's command must be finite");
  ++cycles_;
  const int k = steps_;
  auto held = [k](const std::vector<double>& cmds) {  // [count, k, 2]: each command held for the horizon
    const size_t count = cmds.size() / 2;
    std::vector<double> seq(count * k * 2);
    for (size_t c = 0; c < count; ++c) {
      for (int j = 0; j < k; ++j) {
        seq[(c * k + j) * 2] = cmds[2 * c];
        seq[(c * k + j) * 2 + 1] = cmds[2 * c + 1];
      }
    }
    return seq;
  };
  // the people as tracked and, with heading_spread, turned either way: each step's least gap
  // over the three (the end poses, for the ranking's progress, are the as-tracked rollout's)
  std::vector<std::vector<Pedestrian>> turned_ways;
  if (s_.heading_spread > 0.0) turned_ways = {turned(people, s_.heading_spread), turned(people, -s_.heading_spread)};
  std::vector<double> other, people_gap;
  std::vector<unsigned char> other_pushed;
  const bool spread = s_.spread_rate > 0.0;
  // clear: each step's least predicted gap; with spread_rate also soft: the same with the gap
  // to the people cut by the spread so far (step j is (j + 1) dt ahead)
  auto cut = [&](const double* gap, double* out, int count) {
    for (int c = 0; c < count; ++c) {
      for (int j = 0; j < k; ++j) {
        const size_t i = static_cast<size_t>(c) * k + j;
        out[i] = std::min(gap[i], people_gap[i] - s_.spread_rate * (j + 1) * dt_);
      }
    }
  };
  std::vector<double> other_soft;
  auto rollout = [&](const std::vector<double>& seq, int count, double* clear, double* soft, double* poses,
                     unsigned char* pushed) {
    const size_t size = static_cast<size_t>(count) * k;
    if (spread) people_gap.resize(size);
    predictor_.predict(robot, people, seq.data(), count, k, clear, poses, pushed, spread ? people_gap.data() : nullptr);
    if (spread) cut(clear, soft, count);
    other.resize(size);
    if (spread) other_soft.resize(size);
    if (pushed) other_pushed.resize(other.size());
    for (const auto& way : turned_ways) {
      predictor_.predict(robot, way, seq.data(), count, k, other.data(), nullptr, pushed ? other_pushed.data() : nullptr,
                         spread ? people_gap.data() : nullptr);
      if (spread) cut(other.data(), other_soft.data(), count);
      for (size_t i = 0; i < other.size(); ++i) {
        clear[i] = std::min(clear[i], other[i]);
        if (spread) soft[i] = std::min(soft[i], other_soft[i]);
        if (pushed) pushed[i] |= other_pushed[i];
      }
    }
  };
  // the actor's command alone first: most cycles it stands and the candidates are not needed
  std::vector<double> cmds{v_cmd, w_cmd};
  std::vector<double> clear(static_cast<size_t>(k)), soft(spread ? static_cast<size_t>(k) : 0),
      poses(static_cast<size_t>(k) * 3);
  const bool passive = s_.ranking.passive_safety;
  std::vector<unsigned char> pushed(passive ? static_cast<size_t>(k) : 0);
  rollout(held(cmds), 1, clear.data(), soft.data(), poses.data(), passive ? pushed.data() : nullptr);
  ShieldDecision d;
  const double raw_gap = *std::min_element(clear.begin(), clear.begin() + veto_steps_);
  d.gap = spread ? *std::min_element(soft.begin(), soft.begin() + veto_steps_) : raw_gap;
  d.v = v_cmd;
  d.w = w_cmd;
  if (d.gap > s_.margin) return d;
  // row 0 the actor's command, then the candidates
  const std::vector<double> cand = candidateCommands(s_.ranking, robot.v, robot.w);
  cmds.insert(cmds.end(), cand.begin(), cand.end());
  const int n = static_cast<int>(cmds.size() / 2);
  clear.resize(static_cast<size_t>(n) * k);
  if (spread) soft.resize(clear.size());
  poses.resize(static_cast<size_t>(n) * k * 3);
  if (passive) pushed.resize(static_cast<size_t>(n) * k);
  rollout(held(cand), n - 1, clear.data() + k, spread ? soft.data() + k : nullptr, poses.data() + static_cast<size_t>(k) * 3,
          passive ? pushed.data() + k : nullptr);
  std::vector<double> ex(n), ey(n);
  for (int c = 0; c < n; ++c) {
    ex[c] = poses[(static_cast<size_t>(c) * k + k - 1) * 3];
    ey[c] = poses[(static_cast<size_t>(c) * k + k - 1) * 3 + 1];
  }
  const unsigned char* push = passive ? pushed.data() : nullptr;
  auto best_of = [&](const std::vector<double>& gaps) {
    const auto score = rankRollouts(s_.ranking, robot.pose, goal_x, goal_y, gaps.data(), n, k, ex.data(), ey.data(), push);
    return static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin());
  };
  int best = best_of(spread ? soft : clear);
  if (spread && firstContact(soft.data() + static_cast<size_t>(best) * k, push ? push + static_cast<size_t>(best) * k : nullptr, k) < k) {
    // nothing keeps clear of the grown people: as without the spread (the actor's command stands
    // when it touches no one as predicted, else the best as predicted)
    if (raw_gap > s_.margin) return d;
    best = best_of(clear);
  }
  ++vetoes_;
  d.vetoed = true;
  d.v = cmds[2 * best];
  d.w = cmds[2 * best + 1];
  return d;
}

}  // namespace rl2
