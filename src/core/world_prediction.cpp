#include "rl2/world_prediction.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace rl2 {
namespace {

/// Least gap between the robot disc at (x, y) and the static map or any person.
double leastGap(const World& world, const Crowd& crowd, double x, double y, double r) {
  double gap = world.wallGap(x, y, r);
  for (const Pedestrian& q : crowd.pedestrians()) {
    const double d = std::hypot(q.x - x, q.y - y) - q.radius - r;
    gap = std::min(gap, d);
  }
  return gap;
}

}  // namespace

void predictClearance(const World& world, int robot, const double* cmds, int n_candidates, int steps,
                      double* clearance, double* poses, double people_radius) {
  if (robot < 0 || robot >= world.numRobots()) {
    throw std::invalid_argument("predictClearance: robot " + std::to_string(robot) + " out of range");
  }
  if (n_candidates <= 0 || steps <= 0) throw std::invalid_argument("predictClearance: sizes must be positive");
  if (!(people_radius >= 0.0)) throw std::invalid_argument("predictClearance: people_radius must be >= 0");
  const WorldSettings& s = world.settings();
  const double r = s.robot.radius, dt = s.dt;
  std::vector<Agent> agents(static_cast<size_t>(world.numRobots()));
  for (int j = 0; j < world.numRobots(); ++j) {
    const RobotState& o = world.robot(j);
    agents[j] = Agent{o.pose.x, o.pose.y, 0.0, 0.0, r};  // the other robots stand still
  }
  Crowd base = world.crowd();
  if (people_radius > 0.0) {  // only the people near the robot take part
    const Pose2D& p0 = world.robot(robot).pose;
    auto& peds = base.mutablePedestrians();
    peds.erase(std::remove_if(peds.begin(), peds.end(),
                              [&](const Pedestrian& q) {
                                return std::hypot(q.x - p0.x, q.y - p0.y) > people_radius;
                              }),
               peds.end());
  }
  for (int c = 0; c < n_candidates; ++c) {
    Crowd crowd = base;
    RobotState st = world.robot(robot);
    double here = leastGap(world, crowd, st.pose.x, st.pose.y, r);  // gap where the robot stands now
    for (int k = 0; k < steps; ++k) {
      const double* cmd = cmds + (static_cast<size_t>(c) * steps + k) * 2;
      const DriveCommand dc = sanitizeCommand(s.robot, cmd[0], cmd[1]);
      accelerate(s.robot, dc.v, dc.w, dt, &st);
      Pose2D next = integrateArc(st.pose, st.v, st.w, dt);
      double gap = leastGap(world, crowd, next.x, next.y, r);
      if (gap <= 0.0 && gap < here) {  // into contact, deeper: reported; the translation is refused,
        st.v = 0.0;                     // the turn kept
        next = Pose2D{st.pose.x, st.pose.y, next.yaw};
      }
      st.pose = next;
      agents[robot] = Agent{st.pose.x, st.pose.y, st.v * std::cos(st.pose.yaw), st.v * std::sin(st.pose.yaw), r};
      crowd.step(dt, agents.data(), static_cast<int>(agents.size()));
      here = leastGap(world, crowd, st.pose.x, st.pose.y, r);  // people walking into it; next step's start
      gap = std::min(gap, here);
      clearance[static_cast<size_t>(c) * steps + k] = gap;
      if (poses != nullptr) {
        double* p = poses + (static_cast<size_t>(c) * steps + k) * 3;
        p[0] = st.pose.x;
        p[1] = st.pose.y;
        p[2] = st.pose.yaw;
      }
    }
  }
}

}  // namespace rl2
