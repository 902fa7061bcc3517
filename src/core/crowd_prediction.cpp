#include "rl2/crowd_prediction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace rl2 {
namespace {

/// Least gap between the robot disc at (x, y) and any person (+infinity: nobody).
double peopleGap(const Crowd& crowd, double x, double y, double r) {
  double gap = std::numeric_limits<double>::infinity();
  for (const Pedestrian& q : crowd.pedestrians()) gap = std::min(gap, std::hypot(q.x - x, q.y - y) - q.radius - r);
  return gap;
}

/// Least gap between the robot disc at (x, y) and the static map or any person.
double leastGap(const DistanceField& df, const Crowd& crowd, double x, double y, double r) {
  return std::min(df.discGap(x, y, r), peopleGap(crowd, x, y, r));
}

/// Whether the robot (agents[0], the only agent) moves nobody but by touching them: social
/// force with robot_weight 0 (the shield's default robot_regard), no routes (no respawns, which
/// look for a spot clear of the agents) and no replay. The people's steps are then the same for
/// every candidate until the robot overlaps someone (the body force), bit for bit: the robot's
/// other terms are exact zeros.
bool robotOnlyPushes(const Crowd& c, size_t n_agents) {
  return n_agents == 1 && c.settings().model == CrowdModel::kSocialForce && c.settings().robot_weight == 0.0 &&
         c.flows().empty() && !c.replaying();
}

/// Whether the robot disc at (x, y) overlaps a person (Crowd::step's body force on them).
bool overlapsSomeone(const Crowd& crowd, double x, double y, double r) {
  for (const Pedestrian& q : crowd.pedestrians()) {
    const double dx = q.x - x, dy = q.y - y, d2 = dx * dx + dy * dy, rr = q.radius + r;
    if (d2 < rr * rr && d2 >= 1e-12) return true;
  }
  return false;
}

}  // namespace

void rolloutClearance(const Crowd& base, const DistanceField& df, const DiffDriveSettings& robot, double dt,
                      const RobotState& start, std::vector<Agent> agents, int self, const double* cmds,
                      int n_candidates, int steps, double* clearance, double* poses, unsigned char* pushed,
                      double* people_clearance) {
  if (n_candidates <= 0 || steps <= 0) throw std::invalid_argument("rolloutClearance: sizes must be positive");
  if (self < 0 || self >= static_cast<int>(agents.size()))
    throw std::invalid_argument("rolloutClearance: agent " + std::to_string(self) + " out of range");
  const double r = robot.radius;
  // People the robot moves only by touching them: their steps once for all candidates
  // (ahead[k]: the crowd after k steps), each candidate on them until it touches someone,
  // then on its own copy from there. The same figures as a copy per candidate throughout,
  // at a fraction of the cost (a crowd step per step, not per candidate and step).
  std::vector<Crowd> ahead;
  if (robotOnlyPushes(base, agents.size())) {
    ahead.reserve(static_cast<size_t>(steps) + 1);
    ahead.push_back(base);
    for (int k = 0; k < steps; ++k) {
      ahead.push_back(ahead.back());
      ahead.back().step(dt, nullptr, 0);
    }
  }
  for (int c = 0; c < n_candidates; ++c) {
    std::optional<Crowd> own;  // this candidate's copy (always without `ahead`)
    if (ahead.empty()) own.emplace(base);
    RobotState st = start;
    double here = leastGap(df, base, st.pose.x, st.pose.y, r);  // gap where the robot stands now
    for (int k = 0; k < steps; ++k) {
      const Crowd& before = own ? *own : ahead[k];
      const double* cmd = cmds + (static_cast<size_t>(c) * steps + k) * 2;
      const DriveCommand dc = sanitizeCommand(robot, cmd[0], cmd[1]);
      accelerate(robot, dc.v, dc.w, dt, &st);
      Pose2D next = integrateArc(st.pose, st.v, st.w, dt);
      double gap = leastGap(df, before, next.x, next.y, r);
      // the people's part of the gap alone, measured at the same two moments (only when asked)
      double people = people_clearance != nullptr ? peopleGap(before, next.x, next.y, r) : 0.0;
      const bool pushes = gap <= 0.0 && gap < here;
      if (pushes) {  // into contact, deeper: reported; the translation is refused, the turn kept
        st.v = 0.0;
        next = Pose2D{st.pose.x, st.pose.y, next.yaw};
      }
      if (pushed != nullptr) pushed[static_cast<size_t>(c) * steps + k] = pushes ? 1 : 0;
      st.pose = next;
      agents[self] = Agent{st.pose.x, st.pose.y, st.v * std::cos(st.pose.yaw), st.v * std::sin(st.pose.yaw), r};
      if (!own && overlapsSomeone(ahead[k], st.pose.x, st.pose.y, r)) own.emplace(ahead[k]);  // it pushes: its own
      if (own) own->step(dt, agents.data(), static_cast<int>(agents.size()));
      const Crowd& after = own ? *own : ahead[k + 1];
      here = leastGap(df, after, st.pose.x, st.pose.y, r);  // people walking into it; next step's start
      gap = std::min(gap, here);
      clearance[static_cast<size_t>(c) * steps + k] = gap;
      if (people_clearance != nullptr) {
        people = std::min(people, peopleGap(after, st.pose.x, st.pose.y, r));
        people_clearance[static_cast<size_t>(c) * steps + k] = people;
      }
      if (poses != nullptr) {
        double* p = poses + (static_cast<size_t>(c) * steps + k) * 3;
        p[0] = st.pose.x;
        p[1] = st.pose.y;
        p[2] = st.pose.yaw;
      }
    }
  }
}

CrowdPredictor::CrowdPredictor(std::shared_ptr<const OccupancyGrid> grid, const CrowdSettings& crowd,
                               const DiffDriveSettings& robot, double dt)
    : grid_(grid ? std::move(grid) : throw std::invalid_argument("CrowdPredictor: no map")),
      df_(*grid_),
      caster_(*grid_, 10.0),
      crowd_(crowd),
      robot_(robot),
      dt_(dt) {
  crowd_.validate();
  robot_.validate();
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("CrowdPredictor: dt must be positive");
}

void CrowdPredictor::predict(const RobotState& robot, const std::vector<Pedestrian>& people, const double* cmds,
                             int n_candidates, int steps, double* clearance, double* poses,
                             unsigned char* pushed, double* people_clearance) const {
  if (!std::isfinite(robot.pose.x) || !std::isfinite(robot.pose.y) || !std::isfinite(robot.pose.yaw) ||
      !std::isfinite(robot.v) || !std::isfinite(robot.w))
    throw std::invalid_argument("CrowdPredictor: the robot's state must be finite");
  // on the known routes' crowd (its navigation fields shared, not rebuilt), else on one without flows
  Crowd base = routes_ ? *routes_ : Crowd(df_, caster_, crowd_, std::vector<Pedestrian>{});
  base.setPeople(withIntent(people));
  std::vector<Agent> agents(1);
  rolloutClearance(base, df_, robot_, dt_, robot, agents, 0, cmds, n_candidates, steps, clearance, poses, pushed,
                   people_clearance);
}

void CrowdPredictor::predictPeople(const std::vector<Pedestrian>& people, int steps, double* positions) const {
  if (steps <= 0) throw std::invalid_argument("CrowdPredictor: steps must be positive");
  Crowd crowd = routes_ ? *routes_ : Crowd(df_, caster_, crowd_, std::vector<Pedestrian>{});
  crowd.setPeople(withIntent(people));
  const size_t n = people.size();
  for (int k = 0; k < steps; ++k) {
    crowd.step(dt_, nullptr, 0);
    const std::vector<Pedestrian>& now = crowd.pedestrians();
    double* out = positions + static_cast<size_t>(k) * n * 2;
    for (size_t i = 0; i < n; ++i) {
      out[2 * i] = now[i].x;
      out[2 * i + 1] = now[i].y;
    }
  }
}

void RoutePrior::validate() const {
  if (!(min_speed >= 0.0) || !std::isfinite(min_speed)) throw std::invalid_argument("RoutePrior: min_speed must be >= 0");
  if (!(max_angle >= 0.0 && max_angle <= M_PI)) throw std::invalid_argument("RoutePrior: max_angle must be in [0, pi]");
  if (!(preferred_speed >= 0.0) || !std::isfinite(preferred_speed))
    throw std::invalid_argument("RoutePrior: preferred_speed must be >= 0");
}

void CrowdPredictor::setRoutes(std::vector<Flow> flows, const RoutePrior& prior) {
  prior.validate();
  if (flows.empty()) {
    routes_.reset();
    return;
  }
  routes_ = std::make_unique<const Crowd>(df_, caster_, crowd_, std::move(flows), 0, 0);
  prior_ = prior;
}

std::vector<Pedestrian> CrowdPredictor::withIntent(const std::vector<Pedestrian>& people) const {
  std::vector<Pedestrian> out = people;
  const double min_cos = std::cos(prior_.max_angle);
  for (Pedestrian& p : out) {
    const bool own = p.v0 > 0.0 && std::hypot(p.hx, p.hy) > 1e-9;  // an intent of its own
    p.flow = Pedestrian::kNoFlow;
    if (own || !routes_ || !std::isfinite(p.vx) || !std::isfinite(p.vy)) continue;
    const double speed = std::hypot(p.vx, p.vy);
    if (!(speed >= prior_.min_speed) || speed <= 0.0) continue;
    int flow = 0, target = 0, direction = 1;
    if (routes_->likeliestRoute(p.x, p.y, p.vx / speed, p.vy / speed, &flow, &target, &direction) < min_cos) continue;
    p.flow = flow;
    p.target = target;
    p.direction = direction;
    p.v0 = std::max(speed, prior_.preferred_speed);
  }
  return out;
}

}  // namespace rl2
