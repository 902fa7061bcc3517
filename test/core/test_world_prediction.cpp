#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "rl2/world_prediction.h"

using namespace rl2;

namespace {

/// 16 m x 4 m corridor (walls on the border).
std::shared_ptr<const OccupancyGrid> corridor() {
  auto g = std::make_shared<OccupancyGrid>(320, 80, 0.05, Pose2D{}, OccupancyGrid::kFree);
  for (int x = 0; x < 320; ++x) {
    g->set(x, 0, OccupancyGrid::kOccupied);
    g->set(x, 79, OccupancyGrid::kOccupied);
  }
  for (int y = 0; y < 80; ++y) {
    g->set(0, y, OccupancyGrid::kOccupied);
    g->set(319, y, OccupancyGrid::kOccupied);
  }
  return g;
}

std::unique_ptr<World> makeWorld(uint64_t seed) {
  Flow f;
  f.waypoints = {1.5, 2.0, 14.5, 2.0};
  f.spread = 1.0;
  f.mode = FlowMode::kPingPong;
  f.name = "two_way";
  return std::make_unique<World>(corridor(), WorldSettings{}, std::vector<Flow>{f}, 30,
                                 std::vector<Pose2D>{Pose2D{2.0, 2.0, 0.0}}, seed);
}

/// Reference gap of the robot at `p` to the map (the World's field) and, by brute force, to `people`.
double gapTo(const World& w, const Pose2D& p, const std::vector<Pedestrian>& people) {
  const double r = w.settings().robot.radius;
  double g = w.distanceField().at(p.x, p.y) - 0.5 * w.grid().resolution() - r;
  for (const Pedestrian& q : people) g = std::min(g, std::hypot(q.x - p.x, q.y - p.y) - q.radius - r);
  return g;
}

std::vector<double> sequence(int steps, double v0, double w0, double v1, double w1) {
  std::vector<double> c;
  for (int k = 0; k < steps; ++k) {
    c.push_back(k < steps / 2 ? v0 : v1);
    c.push_back(k < steps / 2 ? w0 : w1);
  }
  return c;
}

}  // namespace

TEST(WorldPrediction, MatchesSteppingTheWorldItself) {
  const int warmup = 20, steps = 15;
  auto world = makeWorld(7);
  const double warm[2] = {0.6, 0.1};
  for (int k = 0; k < warmup; ++k) world->step(warm);
  const std::vector<std::vector<double>> cands = {sequence(steps, 0.8, 0.0, 0.8, 0.0),
                                                  sequence(steps, 0.3, 0.8, 0.0, -0.5),
                                                  sequence(steps, 1.0, -0.4, 0.5, 0.4)};
  std::vector<double> all;
  for (const auto& c : cands) all.insert(all.end(), c.begin(), c.end());
  const int n = static_cast<int>(cands.size());
  std::vector<double> clear(n * steps), poses(n * steps * 3);
  predictClearance(*world, 0, all.data(), n, steps, clear.data(), poses.data());
  int compared = 0;
  for (int c = 0; c < n; ++c) {
    auto ref = makeWorld(7);  // the same seed replays the same crowd
    for (int k = 0; k < warmup; ++k) ref->step(warm);
    for (int k = 0; k < steps; ++k) {
      const std::vector<Pedestrian> people_before = ref->crowd().pedestrians();
      ref->step(&cands[c][2 * k]);
      // the robot's move against the people as they were, then the people's move
      const double g = std::min(gapTo(*ref, ref->robot(0).pose, people_before),
                                gapTo(*ref, ref->robot(0).pose, ref->crowd().pedestrians()));
      const size_t i = static_cast<size_t>(c) * steps + k;
      ASSERT_NEAR(poses[3 * i], ref->robot(0).pose.x, 1e-9) << "candidate " << c << " step " << k;
      ASSERT_NEAR(poses[3 * i + 1], ref->robot(0).pose.y, 1e-9);
      ASSERT_NEAR(poses[3 * i + 2], ref->robot(0).pose.yaw, 1e-9);
      ++compared;
      if (!ref->collisions().empty()) {
        // a bump: both refuse the move; the prediction reports the gap of the move it refused
        // (in contact), the World the contact itself. Past it the two may differ.
        EXPECT_LE(clear[i], 0.0) << "candidate " << c << " step " << k;
        break;
      }
      ASSERT_NEAR(clear[i], g, 1e-9) << "candidate " << c << " step " << k;
      if (g <= 0.0) break;  // past a contact the World's refusal rule and the prediction's may differ
    }
  }
  EXPECT_GT(compared, 2 * steps);
  // people near the robot: the comparison exercised the crowd's reaction, not an empty corridor
  double least = 1e9;
  for (double c : clear) least = std::min(least, c);
  EXPECT_LT(least, 1.0);
}

TEST(WorldPrediction, LeavesTheWorldUnchanged) {
  auto world = makeWorld(3);
  const double cmd[2] = {0.5, 0.0};
  for (int k = 0; k < 10; ++k) world->step(cmd);
  const std::vector<Pedestrian> before = world->crowd().pedestrians();
  const Pose2D pose = world->robot(0).pose;
  const std::vector<double> c = sequence(10, 1.0, 1.0, 1.0, -1.0);
  std::vector<double> clear(10);
  predictClearance(*world, 0, c.data(), 1, 10, clear.data(), nullptr);
  const auto& after = world->crowd().pedestrians();
  ASSERT_EQ(after.size(), before.size());
  for (size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].x, before[i].x);
    EXPECT_EQ(after[i].vy, before[i].vy);
  }
  EXPECT_EQ(world->robot(0).pose.x, pose.x);
  // and the world then steps as if nothing had happened
  auto twin = makeWorld(3);
  for (int k = 0; k < 10; ++k) twin->step(cmd);
  world->step(cmd);
  twin->step(cmd);
  EXPECT_EQ(world->crowd().pedestrians()[5].x, twin->crowd().pedestrians()[5].x);
}

TEST(WorldPrediction, AMoveIntoTheWallIsReportedAndRefused) {
  auto world = makeWorld(11);
  // face the south wall (y = 0) from 2 m: at 1 m/s the robot reaches it within 2 s
  const std::vector<double> c = sequence(40, 1.0, 0.0, 1.0, 0.0);
  std::vector<double> clear(40), poses(120);
  world->resetRobot(0, Pose2D{8.0, 1.0, -M_PI / 2});
  predictClearance(*world, 0, c.data(), 1, 40, clear.data(), poses.data());
  int first = -1;
  for (int k = 0; k < 40; ++k)
    if (clear[k] <= 0.0) {
      first = k;
      break;
    }
  ASSERT_GE(first, 0) << "never touched the wall";
  const double wall_gap = world->distanceField().at(poses[3 * 39], poses[3 * 39 + 1]) - 0.025 - 0.18;
  EXPECT_GT(wall_gap, -0.11) << "drove through the wall";  // at most one step (0.1 m) into it
  EXPECT_NEAR(poses[3 * 39 + 1], poses[3 * 38 + 1], 1e-12) << "kept pushing into the wall";
}

TEST(WorldPrediction, RejectsBadArguments) {
  auto world = makeWorld(1);
  std::vector<double> c(4, 0.0), clear(2);
  EXPECT_THROW(predictClearance(*world, 1, c.data(), 1, 2, clear.data(), nullptr), std::invalid_argument);
  EXPECT_THROW(predictClearance(*world, -1, c.data(), 1, 2, clear.data(), nullptr), std::invalid_argument);
  EXPECT_THROW(predictClearance(*world, 0, c.data(), 0, 2, clear.data(), nullptr), std::invalid_argument);
  EXPECT_THROW(predictClearance(*world, 0, c.data(), 1, 0, clear.data(), nullptr), std::invalid_argument);
}

TEST(WorldPrediction, PeopleRadiusKeepsTheNearCrowdsAnswer) {
  auto world = makeWorld(5);
  const double cmd[2] = {0.7, 0.0};
  for (int k = 0; k < 25; ++k) world->step(cmd);
  const int steps = 10, n = 2;
  std::vector<double> c = sequence(steps, 0.9, 0.3, 0.6, -0.3);
  const std::vector<double> c2 = sequence(steps, 0.2, -0.8, 0.8, 0.0);
  c.insert(c.end(), c2.begin(), c2.end());
  std::vector<double> all(n * steps), near(n * steps), tiny(n * steps);
  predictClearance(*world, 0, c.data(), n, steps, all.data(), nullptr);
  // within 1 s nobody beyond 8 m can reach the robot or anyone near it (speeds <= 2 m/s, cutoff 2 m)
  predictClearance(*world, 0, c.data(), n, steps, near.data(), nullptr, 8.0);
  for (int i = 0; i < n * steps; ++i) EXPECT_NEAR(near[i], all[i], 1e-9) << i;
  // with nobody taking part only the walls are left: never closer than with the people
  predictClearance(*world, 0, c.data(), n, steps, tiny.data(), nullptr, 1e-6);
  int closer = 0;
  for (int i = 0; i < n * steps; ++i) {
    EXPECT_GE(tiny[i], all[i] - 1e-12) << i;
    closer += all[i] < tiny[i] - 1e-6;
  }
  EXPECT_GT(closer, 0) << "nobody came near: the comparison above tested only the walls";
  EXPECT_THROW(predictClearance(*world, 0, c.data(), n, steps, all.data(), nullptr, -1.0), std::invalid_argument);
}
