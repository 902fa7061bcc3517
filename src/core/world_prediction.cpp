#include "rl2/world_prediction.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl2/crowd_prediction.h"

namespace rl2 {

void predictClearance(const World& world, int robot, const double* cmds, int n_candidates, int steps,
                      double* clearance, double* poses, double people_radius) {
  if (robot < 0 || robot >= world.numRobots()) {
    throw std::invalid_argument("predictClearance: robot " + std::to_string(robot) + " out of range");
  }
  if (n_candidates <= 0 || steps <= 0) throw std::invalid_argument("predictClearance: sizes must be positive");
  if (!(people_radius >= 0.0)) throw std::invalid_argument("predictClearance: people_radius must be >= 0");
  const WorldSettings& s = world.settings();
  std::vector<Agent> agents(static_cast<size_t>(world.numRobots()));
  for (int j = 0; j < world.numRobots(); ++j) {
    const RobotState& o = world.robot(j);
    agents[j] = Agent{o.pose.x, o.pose.y, 0.0, 0.0, s.robot.radius};  // the other robots stand still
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
  rolloutClearance(base, world.distanceField(), s.robot, s.dt, world.robot(robot), std::move(agents), robot, cmds,
                   n_candidates, steps, clearance, poses);
}

}  // namespace rl2
