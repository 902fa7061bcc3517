#include "rl2/world.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rl2 {

void WorldSettings::validate() const {
  if (!(dt > 0.0 && dt <= 1.0)) throw std::invalid_argument("world: dt must be in (0, 1] s");
  lidar.validate();
  crowd.validate();
  robot.validate();
  odometry.validate();
}

World::World(std::shared_ptr<const OccupancyGrid> grid, const WorldSettings& settings, std::vector<Flow> flows,
             int pedestrians, const std::vector<Pose2D>& robot_starts, uint64_t seed)
    : grid_(std::move(grid)),
      settings_(settings),
      df_((settings.validate(), *grid_)),
      caster_(*grid_, settings.lidar.range_max),
      rng_(seed ^ 0x5eed5eedULL) {
  geom_ = settings_.lidar.geometry();
  std::vector<Agent> keep_clear;
  for (size_t i = 0; i < robot_starts.size(); ++i) {
    const Pose2D& p = robot_starts[i];
    if (!p.isFinite()) throw std::invalid_argument("world: robot " + std::to_string(i) + " start is not finite");
    if (hitsWall(p.x, p.y, settings_.robot.radius)) {
      std::ostringstream os;
      os << "world: robot " << i << " start (" << p.x << ", " << p.y << ") is inside or touching a wall";
      throw std::invalid_argument(os.str());
    }
    for (size_t j = 0; j < i; ++j) {
      if (std::hypot(p.x - robot_starts[j].x, p.y - robot_starts[j].y) < 2 * settings_.robot.radius) {
        throw std::invalid_argument("world: robots " + std::to_string(j) + " and " + std::to_string(i) +
                                    " start on top of each other");
      }
    }
    keep_clear.push_back(Agent{p.x, p.y, 0, 0, settings_.robot.radius});
    robots_.push_back(RobotState{p, 0.0, 0.0});
    odom_.emplace_back(settings_.odometry, p);
  }
  odom_v_.assign(robots_.size(), 0.0);
  odom_w_.assign(robots_.size(), 0.0);
  crowd_ = std::make_unique<Crowd>(df_, caster_, settings_.crowd, std::move(flows), pedestrians, seed, keep_clear);
  scans_.assign(robots_.size() * static_cast<size_t>(geom_.beams), 0.0f);
  scanAll();
}

void World::setRecording(std::shared_ptr<const std::vector<RecordedTrack>> tracks, ReplayMode mode,
                         double start_time) {
  std::vector<Agent> robots;
  for (const RobotState& st : robots_) robots.push_back(Agent{st.pose.x, st.pose.y, 0, 0, settings_.robot.radius});
  crowd_->setRecording(std::move(tracks), mode, start_time, robots);
  scanAll();
}

double World::wallGap(double x, double y, double r) const { return df_.discGap(x, y, r); }

bool World::hitsWall(double x, double y, double r) const { return wallGap(x, y, r) < 0.0; }

bool World::robotHitsSomething(int i, const Pose2D& p, Collision* c) const {
  const double r = settings_.robot.radius;
  c->robot = i;
  c->x = p.x;
  c->y = p.y;
  if (hitsWall(p.x, p.y, r)) {
    c->kind = Collision::kWall;
    c->other = -1;
    return true;
  }
  for (const Pedestrian& q : crowd_->pedestrians()) {
    const double dx = q.x - p.x, dy = q.y - p.y, rr = q.radius + r;
    if (dx * dx + dy * dy < rr * rr) {
      c->kind = Collision::kPedestrian;
      c->other = static_cast<int>(q.id);
      return true;
    }
  }
  for (int j = 0; j < numRobots(); ++j) {
    if (j == i) continue;
    const double dx = robots_[j].pose.x - p.x, dy = robots_[j].pose.y - p.y;
    if (dx * dx + dy * dy < 4 * r * r) {
      c->kind = Collision::kRobot;
      c->other = j;
      return true;
    }
  }
  return false;
}

bool World::movingToward(const Pose2D& pose, double v, int id) const {
  if (std::fabs(v) < kStoppedSpeed) return false;
  for (const Pedestrian& q : crowd_->pedestrians()) {
    if (static_cast<int>(q.id) != id) continue;
    return v * (std::cos(pose.yaw) * (q.x - pose.x) + std::sin(pose.yaw) * (q.y - pose.y)) > 0.0;
  }
  return false;
}

bool World::movesDeeper(int i, const Pose2D& from, const Pose2D& to) const {
  constexpr double kEps = 1e-9;  // [m] a pure turn leaves every overlap exactly as it was
  const double r = settings_.robot.radius;
  const double half_cell = 0.5 * grid_->resolution();
  const auto deeper = [&](double overlap_from, double overlap_to) {
    return overlap_to > 0.0 && overlap_to > overlap_from + kEps;
  };
  if (deeper(r - (df_.at(from.x, from.y) - half_cell), r - (df_.at(to.x, to.y) - half_cell))) return true;
  for (const Pedestrian& q : crowd_->pedestrians()) {
    const double rr = q.radius + r;
    if (deeper(rr - std::hypot(q.x - from.x, q.y - from.y), rr - std::hypot(q.x - to.x, q.y - to.y))) return true;
  }
  for (int j = 0; j < numRobots(); ++j) {
    if (j == i) continue;
    const Pose2D& o = robots_[j].pose;
    if (deeper(2 * r - std::hypot(o.x - from.x, o.y - from.y), 2 * r - std::hypot(o.x - to.x, o.y - to.y))) {
      return true;
    }
  }
  return false;
}

void World::step(const double* cmds) {
  const double dt = settings_.dt;
  collisions_.clear();
  // 1. Robots drive (a move into something is refused, its turn is not).
  for (int i = 0; i < numRobots(); ++i) {
    RobotState& st = robots_[i];
    const DriveCommand c = sanitizeCommand(settings_.robot, cmds[2 * i], cmds[2 * i + 1]);
    rejected_ += c.rejected;
    clamped_ += c.clamped;
    accelerate(settings_.robot, c.v, c.w, dt, &st);
    const double slip = odom_[i].slipFactor(dt, rng_);
    Pose2D wheel = integrateArc(st.pose, st.v, st.w, dt);    // what the wheels drove
    Pose2D truth = integrateArc(st.pose, st.v * slip, st.w * slip, dt);
    Collision col;
    if (robotHitsSomething(i, truth, &col)) {
      if (col.kind == Collision::kPedestrian) col.by_robot = movingToward(truth, st.v * slip, col.other);
      collisions_.push_back(col);  // every step in contact is reported
      if (movesDeeper(i, st.pose, truth)) {
        // Bumped: the translation is refused, the turn is not (a disc turning on the spot
        // touches nothing new; refusing it too left a robot that crept into a pillar at
        // 0.01 m/s unable ever to turn away). Backing off from a contact is allowed.
        st.v = 0.0;
        wheel = Pose2D{st.pose.x, st.pose.y, wheel.yaw};
        truth = Pose2D{st.pose.x, st.pose.y, truth.yaw};
      }
    }
    const Pose2D odom_before = odom_[i].pose();
    odom_[i].addMotion(st.pose, wheel, rng_);
    const Pose2D& ob = odom_[i].pose();
    odom_v_[i] = std::hypot(ob.x - odom_before.x, ob.y - odom_before.y) / dt * (st.v < 0 ? -1.0 : 1.0);
    odom_w_[i] = normalizeAngle(ob.yaw - odom_before.yaw) / dt;
    st.pose = truth;
  }
  // 2. Pedestrians walk, reacting to the robots.
  agents_.resize(robots_.size());
  for (int i = 0; i < numRobots(); ++i) {
    const RobotState& st = robots_[i];
    agents_[i] = Agent{st.pose.x, st.pose.y, st.v * std::cos(st.pose.yaw), st.v * std::sin(st.pose.yaw),
                       settings_.robot.radius};
  }
  crowd_->step(dt, agents_.data(), static_cast<int>(agents_.size()));
  // 3. Pedestrians who walked into a robot.
  for (int i = 0; i < numRobots(); ++i) {
    bool already = false;
    for (const auto& c : collisions_) already |= c.robot == i;
    if (already) continue;
    Collision col;
    if (robotHitsSomething(i, robots_[i].pose, &col) && col.kind == Collision::kPedestrian) {
      col.by_robot = movingToward(robots_[i].pose, robots_[i].v, col.other);  // the person walked in; it moving too?
      collisions_.push_back(col);
    }
  }
  time_ += dt;
  ++steps_;
  // 4. Sensors.
  scanAll();
}

void World::scanAll() {
  crowd_->circles(&circles_);
  const size_t n_peds = circles_.size();
  for (int i = 0; i < numRobots(); ++i) scanRobot(i, n_peds);
}

void World::scanRobot(int i, size_t n_peds) {
  // circles_ holds the pedestrians in [0, n_peds); the other robots are obstacles too.
  circles_.resize(n_peds);
  for (int j = 0; j < numRobots(); ++j) {
    if (j != i) circles_.push_back(Circle{robots_[j].pose.x, robots_[j].pose.y, settings_.robot.radius});
  }
  float* out = scans_.data() + static_cast<size_t>(i) * geom_.beams;
  caster_.castScan(robots_[i].pose, geom_, out);
  RayCaster::castCircles(robots_[i].pose, geom_, circles_.data(), static_cast<int>(circles_.size()), out);
  applyLidarNoise(settings_.lidar, rng_, out, geom_.beams);
}

void World::resetRobot(int i, const Pose2D& pose) {
  if (i < 0 || i >= numRobots()) throw std::invalid_argument("world: no robot " + std::to_string(i));
  if (!pose.isFinite() || hitsWall(pose.x, pose.y, settings_.robot.radius)) {
    throw std::invalid_argument("world: reset pose of robot " + std::to_string(i) + " is not free");
  }
  robots_[i] = RobotState{pose, 0.0, 0.0};
  odom_[i].reset(pose);
  odom_v_[i] = odom_w_[i] = 0.0;
  // Only this robot's scan is new (the others still see the old pose until the next step).
  crowd_->circles(&circles_);
  scanRobot(i, circles_.size());
}

size_t World::memoryBytes() const {
  return grid_->data().size() + df_.data().size() * sizeof(float) + caster_.memoryBytes() + crowd_->memoryBytes() +
         scans_.size() * sizeof(float);
}

}  // namespace rl2
