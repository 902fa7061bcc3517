#include "rl2/crowd.h"

#include <algorithm>
#include <cstring>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rl2 {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("crowd: " + what); }

void requirePositive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v)) bad(std::string(name) + " must be positive and finite");
}
void requireNonNegative(double v, const char* name) {
  if (!(v >= 0.0) || !std::isfinite(v)) bad(std::string(name) + " must be >= 0 and finite");
}

}  // namespace

void CrowdSettings::validate() const {
  requirePositive(tau, "tau");
  requirePositive(orca_time_horizon, "orca_time_horizon");
  requirePositive(orca_obstacle_horizon, "orca_obstacle_horizon");
  requirePositive(orca_range, "orca_range");
  requireNonNegative(orca_margin, "orca_margin");
  if (orca_max_neighbors < 1) bad("orca_max_neighbors must be >= 1");
  requirePositive(speed_min, "speed_min");
  requirePositive(radius_min, "radius_min");
  if (speed_max < speed_min) bad("speed_max must be >= speed_min");
  if (radius_max < radius_min) bad("radius_max must be >= radius_min");
  if (radius_max > 1.0) bad("radius_max must be <= 1 m");
  if (!(max_speed_factor >= 1.0)) bad("max_speed_factor must be >= 1");
  requireNonNegative(ped_strength, "ped_strength");
  requirePositive(ped_range, "ped_range");
  if (!(anisotropy >= 0.0 && anisotropy <= 1.0)) bad("anisotropy must be in [0, 1]");
  requireNonNegative(wall_strength, "wall_strength");
  requirePositive(wall_range, "wall_range");
  requireNonNegative(robot_strength, "robot_strength");
  requirePositive(robot_range, "robot_range");
  requireNonNegative(robot_weight, "robot_weight");
  requireNonNegative(robot_anticipation, "robot_anticipation");
  requireNonNegative(body_stiffness, "body_stiffness");
  requireNonNegative(patience, "patience");
  if (!(patience_spread >= 0.0 && patience_spread < 1.0)) bad("patience_spread must be in [0, 1)");
  requireNonNegative(stuck_speed, "stuck_speed");
  requireNonNegative(give_way_time, "give_way_time");
  if (!(give_way_speed >= 0.0 && give_way_speed <= 1.0)) bad("give_way_speed must be in [0, 1]");
  requireNonNegative(give_way_reach, "give_way_reach");
  requireNonNegative(respawn_clearance, "respawn_clearance");
  requirePositive(cutoff, "cutoff");
  requirePositive(waypoint_tolerance, "waypoint_tolerance");
  requirePositive(field_cell, "field_cell");
  requireNonNegative(field_clearance, "field_clearance");
}

Crowd::Crowd(const DistanceField& df, const RayCaster& caster, const CrowdSettings& settings,
             std::vector<Flow> flows, int count, uint64_t seed, const std::vector<Agent>& keep_clear)
    : df_(&df), caster_(&caster), settings_(settings), flows_(std::move(flows)), rng_(seed) {
  settings_.validate();
  if (count < 0) bad("pedestrian count must be >= 0, got " + std::to_string(count));
  if (count > 0 && flows_.empty()) bad("pedestrians need at least one flow");
  // Navigation fields, one per waypoint of every flow.
  fields_.resize(flows_.size());
  for (size_t f = 0; f < flows_.size(); ++f) {
    const Flow& flow = flows_[f];
    const std::string name = flow.name.empty() ? "#" + std::to_string(f) : "'" + flow.name + "'";
    if (flow.waypoints.size() < 4 || flow.waypoints.size() % 2) bad("flow " + name + " needs at least two waypoints");
    if (!(flow.spread >= 0.0)) bad("flow " + name + ": spread must be >= 0");
    if (!(flow.weight > 0.0)) bad("flow " + name + ": weight must be positive");
    for (size_t w = 0; w * 2 < flow.waypoints.size(); ++w) {
      const double x = flow.waypoints[2 * w], y = flow.waypoints[2 * w + 1];
      if (!std::isfinite(x) || !std::isfinite(y)) bad("flow " + name + ": waypoint is not finite");
      if (df.at(x, y) < settings_.field_clearance) {
        std::ostringstream os;
        os << "flow " << name << ": waypoint " << w << " (" << x << ", " << y << ") is in or next to an obstacle";
        bad(os.str());
      }
      try {
        fields_[f].push_back(std::make_shared<const NavigationField>(df, x, y, flow.spread, settings_.field_clearance,
                                                               settings_.field_cell));
      } catch (const std::invalid_argument& e) {
        bad("flow " + name + ": " + e.what());
      }
    }
    // Every leg must be walkable.
    for (size_t w = 0; w + 1 < fields_[f].size(); ++w) {
      if (!fields_[f][w + 1]->reachable(flow.waypoints[2 * w], flow.waypoints[2 * w + 1])) {
        bad("flow " + name + ": waypoint " + std::to_string(w + 1) + " cannot be reached from waypoint " +
            std::to_string(w));
      }
    }
  }

  sizeGrid();

  // Placement: flows share pedestrians by weight (largest remainder, deterministic).
  double total = 0.0;
  for (const auto& f : flows_) total += f.weight;
  std::vector<int> per_flow(flows_.size(), 0);
  int assigned = 0;
  for (size_t f = 0; f < flows_.size(); ++f) {
    per_flow[f] = static_cast<int>(std::floor(count * flows_[f].weight / total));
    assigned += per_flow[f];
  }
  for (size_t f = 0; assigned < count; f = (f + 1) % flows_.size(), ++assigned) per_flow[f]++;
  peds_.reserve(static_cast<size_t>(count));
  // Round robin over the flows, so that no flow only gets the space the others left.
  std::vector<int> left = per_flow;
  for (int placed = 0; placed < count;) {
    for (size_t f = 0; f < flows_.size(); ++f) {
      if (left[f] == 0) continue;
      --left[f];
      ++placed;
      Pedestrian p;
      p.radius = rng_.uniform(settings_.radius_min, settings_.radius_max);
      p.v0 = rng_.uniform(settings_.speed_min, settings_.speed_max);
      p.id = next_id_++;
      // Along the flow's legs first; then anywhere it can walk its route from.
      if (!placeOnFlow(p, static_cast<int>(f), keep_clear, 500) && !placeAnywhere(p, static_cast<int>(f), keep_clear, 5000)) {
        std::ostringstream os;
        os << "cannot place pedestrian " << peds_.size() + 1 << " of " << count << " (flow '" << flows_[f].name
           << "'): no free space left (use fewer pedestrians or a larger map)";
        bad(os.str());
      }
      peds_.push_back(p);
    }
  }
  fx_.resize(peds_.size());
  fy_.resize(peds_.size());
}

Crowd::Crowd(const DistanceField& df, const RayCaster& caster, const CrowdSettings& settings,
             const std::vector<Pedestrian>& people)
    : Crowd(df, caster, settings, {}, 0, 0) {
  std::vector<Pedestrian> off_route = people;
  for (Pedestrian& p : off_route) p.flow = Pedestrian::kNoFlow;
  setPeople(off_route);
}

void Crowd::setPeople(const std::vector<Pedestrian>& people) {
  std::vector<Pedestrian> out;
  out.reserve(people.size());
  for (const Pedestrian& q : people) {
    const std::string who = "person " + std::to_string(out.size());
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.vx) || !std::isfinite(q.vy))
      bad(who + ": position and velocity must be finite");
    if (!(q.radius > 0.0 && q.radius <= 1.0)) bad(who + ": radius must be in (0, 1] m");
    Pedestrian p = q;
    if (q.flow != Pedestrian::kNoFlow) {  // on one of this crowd's routes
      if (q.flow < 0 || q.flow >= static_cast<int>(flows_.size())) bad(who + ": no flow " + std::to_string(q.flow));
      const int n = static_cast<int>(flows_[q.flow].waypoints.size() / 2);
      if (q.target < 0 || q.target >= n) bad(who + ": flow " + std::to_string(q.flow) + " has no waypoint " +
                                             std::to_string(q.target));
      if (q.direction != 1 && q.direction != -1) bad(who + ": direction must be +1 or -1");
      if (!(q.v0 > 0.0 && std::isfinite(q.v0))) bad(who + ": a person on a flow needs a positive preferred speed");
    } else {
      const double hl = std::hypot(q.hx, q.hy);
      if (q.v0 > 0.0 && hl > 1e-9 && std::isfinite(q.v0) && std::isfinite(hl)) {  // the caller's intent
        p.hx = q.hx / hl;
        p.hy = q.hy / hl;
      } else {  // none given: walks on as it is walking
        p.v0 = std::hypot(q.vx, q.vy);
        p.hx = p.v0 > 1e-9 ? q.vx / p.v0 : 0.0;
        p.hy = p.v0 > 1e-9 ? q.vy / p.v0 : 0.0;
      }
    }
    p.id = next_id_++;
    out.push_back(p);
  }
  peds_ = std::move(out);
  fx_.resize(peds_.size());
  fy_.resize(peds_.size());
}

double Crowd::likeliestRoute(double x, double y, double hx, double hy, int* flow, int* target,
                             int* direction) const {
  double best = -2.0;
  for (size_t f = 0; f < flows_.size(); ++f) {
    const int n = static_cast<int>(fields_[f].size());
    for (int w = 0; w < n; ++w) {
      double ex, ey;
      if (!fields_[f][w]->direction(x, y, &ex, &ey)) continue;
      const double c = ex * hx + ey * hy;
      if (c <= best) continue;
      best = c;
      *flow = static_cast<int>(f);
      *target = w;
      // walking toward waypoint w: on from w in the direction it came (forward unless w is the
      // first, which only the way back leads to; a loop's first follows its last)
      *direction = (w == 0 && flows_[f].mode == FlowMode::kPingPong) ? -1 : 1;
    }
  }
  return best;
}

namespace {
/// [m] initial placement keeps this gap to the keep_clear discs (robot start poses)
constexpr double kPlacementGap = 0.3;
}  // namespace

const NavigationField& Crowd::field(int flow, int waypoint) const { return *fields_[flow][waypoint]; }

void Crowd::desiredDirection(const Pedestrian& p, double* ex, double* ey) const {
  *ex = 0.0;
  *ey = 0.0;
  if (p.track >= 0 && tracks_) {  // a recorded person (kReactive): toward its path a little ahead
    double tx, ty;
    (*tracks_)[p.track].at(p.track_t + kReactiveLookahead, &tx, &ty);
    const double dx = tx - p.x, dy = ty - p.y, l = std::sqrt(dx * dx + dy * dy);
    if (l > 0.05) {
      *ex = dx / l;
      *ey = dy / l;
    }
    return;
  }
  if (p.flow == Pedestrian::kNoFlow) {  // a tracked person: walks on as it was walking
    *ex = p.hx;
    *ey = p.hy;
    return;
  }
  const NavigationField& nav = field(p.flow, p.target);
  if (nav.direction(p.x, p.y, ex, ey)) return;
  // off the field (pushed into a corner): head straight for the waypoint
  const double gx = nav.goalX() - p.x, gy = nav.goalY() - p.y, l = std::sqrt(gx * gx + gy * gy);
  if (l > 1e-9) {
    *ex = gx / l;
    *ey = gy / l;
  }
}

bool Crowd::spotIsFree(double x, double y, double r, const Agent* keep_clear, size_t n_keep, double clear_gap,
                       size_t skip) const {
  // Cheapest tests first (the answer is the same in any order): a respawn region next to a
  // parked robot fails every attempt on the robot test, before the O(N) pedestrian loop.
  if (df_->at(x, y) < r + 0.05) return false;
  for (size_t k = 0; k < n_keep; ++k) {
    const Agent& a = keep_clear[k];
    const double dx = a.x - x, dy = a.y - y, rr = a.radius + r + clear_gap;
    if (dx * dx + dy * dy < rr * rr) return false;
  }
  for (size_t j = 0; j < peds_.size(); ++j) {
    if (j == skip) continue;
    const double dx = peds_[j].x - x, dy = peds_[j].y - y, rr = peds_[j].radius + r + 0.05;
    if (dx * dx + dy * dy < rr * rr) return false;
  }
  return true;
}

bool Crowd::placeOnFlow(Pedestrian& p, int f, const std::vector<Agent>& keep_clear, int tries) {
  const Flow& flow = flows_[f];
  const int n = static_cast<int>(flow.waypoints.size() / 2);
  for (int attempt = 0; attempt < tries; ++attempt) {
    // A random point near a random leg, walking toward one of its ends.
    const int leg = static_cast<int>(rng_.below(static_cast<uint64_t>(n - 1)));
    const double s = rng_.uniform();
    const double ax = flow.waypoints[2 * leg], ay = flow.waypoints[2 * leg + 1];
    const double bx = flow.waypoints[2 * leg + 2], by = flow.waypoints[2 * leg + 3];
    const double jitter = std::max(flow.spread, 1.0);
    const double x = ax + s * (bx - ax) + rng_.uniform(-jitter, jitter);
    const double y = ay + s * (by - ay) + rng_.uniform(-jitter, jitter);
    const bool forward = flow.mode != FlowMode::kPingPong || rng_.uniform() < 0.5;
    const int target = forward ? leg + 1 : leg;
    if (!field(f, target).reachable(x, y) ||
        !spotIsFree(x, y, p.radius, keep_clear.data(), keep_clear.size(), kPlacementGap, peds_.size()))
      continue;
    p.x = x;
    p.y = y;
    p.vx = p.vy = 0.0;
    p.flow = f;
    p.target = target;
    p.direction = forward ? 1 : -1;
    return true;
  }
  return false;
}

bool Crowd::placeAnywhere(Pedestrian& p, int f, const std::vector<Agent>& keep_clear, int tries) {
  const OccupancyGrid& g = df_->grid();
  const int n = static_cast<int>(flows_[f].waypoints.size() / 2);
  for (int attempt = 0; attempt < tries; ++attempt) {
    double x, y;
    g.cellToWorld(static_cast<int>(rng_.below(g.width())), static_cast<int>(rng_.below(g.height())), &x, &y);
    const int target = 1 + static_cast<int>(rng_.below(static_cast<uint64_t>(n - 1)));
    if (!field(f, target).reachable(x, y) ||
        !spotIsFree(x, y, p.radius, keep_clear.data(), keep_clear.size(), kPlacementGap, peds_.size()))
      continue;
    p.x = x;
    p.y = y;
    p.vx = p.vy = 0.0;
    p.flow = f;
    p.target = target;
    p.direction = 1;
    return true;
  }
  return false;
}

void Crowd::advanceWaypoint(Pedestrian& p, const Agent* agents, int n_agents) {
  const Flow& flow = flows_[p.flow];
  const int n = static_cast<int>(flow.waypoints.size() / 2);
  const int next = p.target + p.direction;
  if (next >= 0 && next < n) {
    p.target = next;
    return;
  }
  switch (flow.mode) {
    case FlowMode::kLoop:
      p.target = 0;
      break;
    case FlowMode::kPingPong:
      p.direction = -p.direction;
      p.target += p.direction;
      break;
    case FlowMode::kRespawn: {
      // Reappear in the first waypoint's region if there is room (clear of pedestrians, walls
      // and, by respawn_clearance, robots: nobody materializes on or next to a robot); else
      // keep waiting here.
      for (int attempt = 0; attempt < 20; ++attempt) {
        const double a = rng_.uniform(0.0, 2.0 * M_PI), r = flow.spread * std::sqrt(rng_.uniform());
        const double x = flow.waypoints[0] + r * std::cos(a), y = flow.waypoints[1] + r * std::sin(a);
        const size_t self = static_cast<size_t>(&p - peds_.data());
        if (spotIsFree(x, y, p.radius, agents, static_cast<size_t>(n_agents), settings_.respawn_clearance, self) &&
            field(p.flow, 1).reachable(x, y)) {
          p.x = x;
          p.y = y;
          p.vx = p.vy = 0.0;
          p.target = 1;
          p.direction = 1;
          p.id = next_id_++;
          return;
        }
      }
      break;
    }
  }
}

namespace {

/// A fraction in [0, 1) fixed by a pedestrian's id (Knuth's multiplicative hash): no draw from
/// the crowd's random stream, so the same seed places the same people with or without the rule.
double idFraction(uint32_t id) { return static_cast<double>(static_cast<uint32_t>(id * 2654435761u)) / 4294967296.0; }

}  // namespace

void Crowd::giveWay(Pedestrian& p, double dt, double* ex, double* ey, double* v0) const {
  const CrowdSettings& s = settings_;
  if (p.giving_way <= 0.0) {
    const bool wants = *ex != 0.0 || *ey != 0.0;
    p.blocked = wants && p.vx * *ex + p.vy * *ey < s.stuck_speed ? p.blocked + dt : 0.0;
    const double patience = s.patience * (1.0 + s.patience_spread * (2.0 * idFraction(p.id) - 1.0));
    if (p.blocked < patience) return;
    p.blocked = 0.0;
    p.giving_way = s.give_way_time;
  }
  // giving way (from this step on): back the way it came, slower
  p.giving_way = std::max(0.0, p.giving_way - dt);
  *ex = -*ex;
  *ey = -*ey;
  *v0 *= s.give_way_speed;
}

void Crowd::queueBehind(int y, int o, double gap) {
  // o gives way with y when o is blocked, close behind y and wants to go the way y wanted to
  // (y's wanted direction is reversed while it gives way)
  if (gap >= settings_.give_way_reach) return;
  Pedestrian& q = peds_[o];
  const Pedestrian& p = peds_[y];
  if (q.flow == Pedestrian::kNoFlow || q.blocked <= 0.0 || q.giving_way > 0.0) return;
  const double same = -(ex_[o] * ex_[y] + ey_[o] * ey_[y]);
  const double ahead = (p.x - q.x) * ex_[o] + (p.y - q.y) * ey_[o];
  if (same > 0.5 && ahead > 0.0) {
    q.giving_way = p.giving_way;
    q.blocked = 0.0;
  }
}

void Crowd::sizeGrid() {  // spatial hash over the map (grid frame), cells of `cutoff` metres
  cell_ = settings_.cutoff;
  gw_ = std::max(1, static_cast<int>(std::ceil(df_->grid().widthMetres() / cell_)));
  gh_ = std::max(1, static_cast<int>(std::ceil(df_->grid().heightMetres() / cell_)));
}

void Crowd::buildGrid() {
  const size_t n = peds_.size();
  const int cells = gw_ * gh_;
  cell_start_.assign(static_cast<size_t>(cells) + 1, 0);
  ped_cell_.resize(n);
  cell_items_.resize(n);
  const OccupancyGrid& g = df_->grid();
  for (size_t i = 0; i < n; ++i) {
    double px, py;
    g.worldToGrid(peds_[i].x, peds_[i].y, &px, &py);
    const int cx = std::clamp(static_cast<int>(px / cell_), 0, gw_ - 1);
    const int cy = std::clamp(static_cast<int>(py / cell_), 0, gh_ - 1);
    ped_cell_[i] = cy * gw_ + cx;
    cell_start_[ped_cell_[i] + 1]++;
  }
  for (int c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  std::vector<int>& fill = fill_scratch();
  fill.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < n; ++i) cell_items_[fill[ped_cell_[i]]++] = static_cast<int>(i);
}

namespace {

/// exp(x) for the force laws: relative error < 3e-6 over [-80, 80] (clamped outside),
/// several times faster than std::exp and branch-free. x log2(e) = k + f, |f| <= 1/2,
/// 2^f by its degree-5 Taylor polynomial in f ln 2.
inline double fastExp(double x) {
  x = std::clamp(x, -80.0, 80.0);
  const double t = x * 1.4426950408889634;
  const double k = std::nearbyint(t);
  const double l = 0.6931471805599453 * (t - k);
  const double p = 1.0 + l * (1.0 + l * (0.5 + l * (1.0 / 6 + l * (1.0 / 24 + l * (1.0 / 120)))));
  const int64_t bits = static_cast<int64_t>(k + 1023) << 52;
  double scale;
  std::memcpy(&scale, &bits, sizeof(scale));
  return p * scale;
}

}  // namespace

void Crowd::step(double dt, const Agent* agents, int n_agents) {
  if (!(dt > 0.0) || !std::isfinite(dt)) bad("step: dt must be positive");
  if (tracks_ && !replayBegin(dt, agents, n_agents)) return;  // kReplay: placed from the recording
  const size_t n = peds_.size();
  if (n == 0) return;
  const CrowdSettings& s = settings_;
  fx_.resize(n);
  fy_.resize(n);
  // the hash serves the pair passes alone (ORCA builds its own below, after pass 1's respawns)
  if (s.people_interact && s.model != CrowdModel::kOrca) buildGrid();
  const double cutoff2 = s.cutoff * s.cutoff;
  const double half_cell = 0.5 * df_->resolution();
  ex_.resize(n);
  ey_.resize(n);
  yielding_.assign(n, 0);

  // Pass 1: desired direction, driving force, robots and walls.
  for (size_t i = 0; i < n; ++i) {
    Pedestrian& p = peds_[i];
    double ex = 0.0, ey = 0.0;
    if (p.flow != Pedestrian::kNoFlow && field(p.flow, p.target).distance(p.x, p.y) <= s.waypoint_tolerance)
      advanceWaypoint(p, agents, n_agents);
    desiredDirection(p, &ex, &ey);
    double v0 = p.v0;
    if (p.flow != Pedestrian::kNoFlow && s.patience > 0.0) {
      giveWay(p, dt, &ex, &ey, &v0);
      yielding_[i] = p.giving_way > 0.0;
    }
    ex_[i] = ex;
    ey_[i] = ey;
    if (s.model == CrowdModel::kOrca) {  // the preferred velocity, for orcaMove
      fx_[i] = v0 * ex;
      fy_[i] = v0 * ey;
      continue;
    }
    double fx = (v0 * ex - p.vx) / s.tau;
    double fy = (v0 * ey - p.vy) / s.tau;
    for (int a = 0; a < n_agents; ++a) {
      const Agent& r = agents[a];
      const double dx = p.x - r.x, dy = p.y - r.y;
      const double d2 = dx * dx + dy * dy;
      if (d2 > cutoff2 || d2 < 1e-12) continue;
      const double d = std::sqrt(d2), rr = p.radius + r.radius;
      // Closest approach within the anticipation horizon at current velocities; the push
      // points from the robot's to the person's position at that moment (sideways for a
      // head-on approach, which is what makes people step aside). If the pair would pass
      // through each other, the current direction is kept.
      double cx = dx, cy = dy;
      const double rvx = p.vx - r.vx, rvy = p.vy - r.vy, rv2 = rvx * rvx + rvy * rvy;
      if (s.robot_anticipation > 0.0 && rv2 > 1e-12) {
        const double t = std::clamp(-(dx * rvx + dy * rvy) / rv2, 0.0, s.robot_anticipation);
        cx = dx + t * rvx;
        cy = dy + t * rvy;
      }
      double dc = std::sqrt(cx * cx + cy * cy);
      double nx = dx / d, ny = dy / d;
      if (dc > 1e-6) {
        nx = cx / dc;
        ny = cy / dc;
      }
      dc = std::min(dc, d);
      const double cos_phi = -(dx / d * ex + dy / d * ey);
      const double w = s.anisotropy + (1.0 - s.anisotropy) * 0.5 * (1.0 + cos_phi);
      const double mag = s.robot_weight * s.robot_strength * fastExp((rr - dc) / s.robot_range) * w;
      const double body = d < rr ? s.body_stiffness * (rr - d) : 0.0;
      fx += mag * nx + body * dx / d;
      fy += mag * ny + body * dy / d;
    }
    double gx = 0.0, gy = 0.0;
    const double dw = df_->interpolate(p.x, p.y, &gx, &gy) - half_cell;
    if (dw < s.cutoff) {
      const double gl = std::sqrt(gx * gx + gy * gy);
      if (gl > 1e-9) {
        double mag = s.wall_strength * fastExp((p.radius - dw) / s.wall_range);
        if (dw < p.radius) mag += s.body_stiffness * (p.radius - dw);
        fx += mag * gx / gl;
        fy += mag * gy / gl;
      }
    }
    fx_[i] = fx;
    fy_[i] = fy;
  }

  if (s.model == CrowdModel::kOrca) {
    buildGrid();  // pass 1 may have respawned people far from the cells the hash has them in
    orcaMove(dt, agents, n_agents);
    if (tracks_) replayEnd();
    return;
  }

  // Pass 2: pedestrian pairs, each once (this cell and four forward neighbours), sharing
  // the exponential; the anisotropic weight differs for the two sides.
  const double A = s.ped_strength, invB = 1.0 / s.ped_range, lam = s.anisotropy, k = s.body_stiffness;
  auto pair = [&](int i, int j) {
    const Pedestrian& p = peds_[i];
    const Pedestrian& q = peds_[j];
    const double dx = p.x - q.x, dy = p.y - q.y;
    const double d2 = dx * dx + dy * dy;
    if (d2 > cutoff2 || d2 < 1e-12) return;
    const double d = std::sqrt(d2), inv = 1.0 / d;
    const double nx = dx * inv, ny = dy * inv;  // from q to p
    const double rr = p.radius + q.radius;
    const double base = A * fastExp((rr - d) * invB);
    const double body = d < rr ? k * (rr - d) : 0.0;
    const double wi = lam + (1.0 - lam) * 0.5 * (1.0 - (nx * ex_[i] + ny * ey_[i]));
    const double wj = lam + (1.0 - lam) * 0.5 * (1.0 + (nx * ex_[j] + ny * ey_[j]));
    const double mi = base * wi + body, mj = base * wj + body;
    fx_[i] += mi * nx;
    fy_[i] += mi * ny;
    fx_[j] -= mj * nx;
    fy_[j] -= mj * ny;
    if (yielding_[i] != yielding_[j]) yielding_[i] ? queueBehind(i, j, d - rr) : queueBehind(j, i, d - rr);
  };
  if (s.people_interact) forEachNearPair(pair);

  // Pass 3: integrate (semi-implicit Euler) with speed cap and wall-safe moves.
  for (size_t i = 0; i < n; ++i) {
    Pedestrian& p = peds_[i];
    p.vx += dt * fx_[i];
    p.vy += dt * fy_[i];
    // (a tracked person standing still can still be pushed: its cap is from the slowest preference)
    const double vmax = s.max_speed_factor * std::max(p.v0, s.speed_min);
    const double v2 = p.vx * p.vx + p.vy * p.vy;
    if (v2 > vmax * vmax) {
      const double f = vmax / std::sqrt(v2);
      p.vx *= f;
      p.vy *= f;
    }
    moveSafely(p, p.vx * dt, p.vy * dt, true);
  }

  // Pass 4: bodies do not interpenetrate. An explicit step at dt = 0.1 s cannot use a
  // realistic contact stiffness, so overlaps left after integration are resolved by
  // moving both pedestrians apart (half each), again without entering walls. The hash
  // from pass 1 still holds: nobody moved more than 0.2 m, far less than a hash cell.
  std::fill(fx_.begin(), fx_.end(), 0.0);
  std::fill(fy_.begin(), fy_.end(), 0.0);
  auto separate = [&](int i, int j) {
    const Pedestrian& p = peds_[i];
    const Pedestrian& q = peds_[j];
    const double dx = p.x - q.x, dy = p.y - q.y, rr = p.radius + q.radius;
    const double d2 = dx * dx + dy * dy;
    if (d2 >= rr * rr || d2 < 1e-12) return;
    const double d = std::sqrt(d2), push = 0.5 * (rr - d) / d;
    fx_[i] += push * dx;
    fy_[i] += push * dy;
    fx_[j] -= push * dx;
    fy_[j] -= push * dy;
  };
  if (s.people_interact) forEachNearPair(separate);
  for (size_t i = 0; i < n; ++i) {
    if (fx_[i] != 0.0 || fy_[i] != 0.0) moveSafely(peds_[i], fx_[i], fy_[i], false);
  }
  if (tracks_) replayEnd();
}

void Crowd::moveSafely(Pedestrian& p, double mx, double my, bool adjust_velocity) {
  const double half_cell = 0.5 * df_->resolution();
  const double len = std::sqrt(mx * mx + my * my);
  if (len < 1e-12) return;
  const double here = df_->at(p.x, p.y) - half_cell;
  if (here <= len + p.radius) {
    // Near a wall: the segment must stay clear of obstacle cells and end with clearance.
    const double clear_needed = 0.5 * p.radius;
    auto ok = [&](double ddx, double ddy) {
      const double l = std::sqrt(ddx * ddx + ddy * ddy);
      if (l < 1e-12) return true;
      const float free_len = caster_->cast(p.x, p.y, std::atan2(ddy, ddx));
      return free_len > l + 0.5 * half_cell && df_->at(p.x + ddx, p.y + ddy) - half_cell >= clear_needed;
    };
    if (!ok(mx, my)) {
      // Slide: try the two axis-aligned parts of the move, then give up and stay.
      if (ok(mx, 0.0)) {
        my = 0.0;
        if (adjust_velocity) p.vy = 0.0;
      } else if (ok(0.0, my)) {
        mx = 0.0;
        if (adjust_velocity) p.vx = 0.0;
      } else {
        mx = my = 0.0;
        if (adjust_velocity) p.vx = p.vy = 0.0;
      }
    }
  }
  p.x += mx;
  p.y += my;
}

void Crowd::circles(std::vector<Circle>* out) const {
  out->resize(peds_.size());
  for (size_t i = 0; i < peds_.size(); ++i) (*out)[i] = Circle{peds_[i].x, peds_[i].y, peds_[i].radius};
}

size_t Crowd::memoryBytes() const {
  size_t b = peds_.capacity() * sizeof(Pedestrian);
  for (const auto& ff : fields_)
    for (const auto& f : ff) b += f->memoryBytes();
  return b;
}

}  // namespace rl2
