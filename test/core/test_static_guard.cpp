#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "rl2/static_guard.h"

using namespace rl2;

namespace {

constexpr double kRes = 0.05;

/// 8 m x 4 m room (walls on the border) with a 0.4 m square pillar centred at (5, 2).
OccupancyGrid room() {
  OccupancyGrid g(160, 80, kRes, Pose2D{}, OccupancyGrid::kFree);
  for (int x = 0; x < 160; ++x) {
    g.set(x, 0, OccupancyGrid::kOccupied);
    g.set(x, 79, OccupancyGrid::kOccupied);
  }
  for (int y = 0; y < 80; ++y) {
    g.set(0, y, OccupancyGrid::kOccupied);
    g.set(159, y, OccupancyGrid::kOccupied);
  }
  for (int x = 96; x < 104; ++x)
    for (int y = 36; y < 44; ++y) g.set(x, y, OccupancyGrid::kOccupied);
  return g;
}

/// Reference: distance from (x, y) to the nearest occupied cell's square (brute force).
double refDistance(const OccupancyGrid& g, double x, double y) {
  static std::vector<std::pair<int, int>> cells;
  if (cells.empty()) {
    for (int cy = 0; cy < g.height(); ++cy)
      for (int cx = 0; cx < g.width(); ++cx)
        if (g.at(cx, cy) == OccupancyGrid::kOccupied) cells.emplace_back(cx, cy);
  }
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [cx, cy] : cells) {
    const double dx = std::max({cx * kRes - x, 0.0, x - (cx + 1) * kRes});
    const double dy = std::max({cy * kRes - y, 0.0, y - (cy + 1) * kRes});
    best = std::min(best, std::hypot(dx, dy));
  }
  return best;
}

/// Reference stopping path, integrated every millisecond (speed toward the command for a
/// period, then braking; the command's turn rate throughout), sampled every 10 mm, with the
/// guard's rule; returns the least of (clearance - what the pose must keep: the margin, or
/// inside it the clearance now) (> 0: safe), so that cases near the boundary can be told apart
/// from clear ones.
double refSlack(const OccupancyGrid& g, const StaticGuardSettings& s, const Pose2D& p, double v_now, double v, double w) {
  const double v1 = std::max(0.0, std::clamp(v, v_now - s.acc_v * s.period, v_now + s.acc_v * s.period));
  const double now = refDistance(g, p.x, p.y) - s.radius;
  double slack = std::numeric_limits<double>::infinity();
  double x = p.x, y = p.y, yaw = p.yaw, since = 0.0;
  for (double t = 0.0; t < s.period + v1 / s.acc_v; t += 1e-3) {
    const double speed = t < s.period ? v_now + (v1 - v_now) * t / s.period : std::max(0.0, v1 - s.acc_v * (t - s.period));
    x += speed * 1e-3 * std::cos(yaw);
    y += speed * 1e-3 * std::sin(yaw);
    yaw += w * 1e-3;
    since += speed * 1e-3;
    if (since < 0.01) continue;
    since = 0.0;
    const double cl = refDistance(g, x, y) - s.radius;
    slack = std::min(slack, cl - std::min(s.margin, now));
  }
  return slack;
}

}  // namespace

TEST(StaticGuard, StopsShortOfAWallAhead) {
  const StaticGuard guard(room());
  // Facing the pillar's west face (x = 4.8) from 1 m at 0.5 m/s: stopping takes
  // 0.05 + 0.125 = 0.175 m, far less than the ~0.8 m of clearance: unchanged.
  GuardedCommand c = guard.filter(Pose2D{3.8, 2.0, 0.0}, 0.5, 0.5, 0.0);
  EXPECT_DOUBLE_EQ(c.v, 0.5);
  EXPECT_DOUBLE_EQ(c.scale, 1.0);
  // 0.3 m from the face (clearance ~0.1 m) at 0.2 m/s: 0.5 m/s would reach 0.3 m/s and
  // need 0.07 m to stop; a quarter (0.125 m/s) needs 0.024 m and keeps the margin.
  c = guard.filter(Pose2D{4.5, 2.0, 0.0}, 0.2, 0.5, 0.0);
  EXPECT_LT(c.scale, 1.0);
  EXPECT_GT(c.scale, 0.0);
  EXPECT_DOUBLE_EQ(c.v, 0.5 * c.scale);
  EXPECT_DOUBLE_EQ(c.w, 0.0);
  // Already at 0.5 m/s there: braking alone needs 0.125 m, nothing forward is safe; the
  // turn rate is kept.
  c = guard.filter(Pose2D{4.5, 2.0, 0.0}, 0.5, 0.3, 0.4);
  EXPECT_DOUBLE_EQ(c.v, 0.0);
  EXPECT_DOUBLE_EQ(c.w, 0.4);
  EXPECT_DOUBLE_EQ(c.scale, 0.0);
}

TEST(StaticGuard, LetsTheRobotDriveAwayAndPassesReverseCommands) {
  const StaticGuard guard(room());
  const Pose2D near{4.58, 2.0, M_PI};  // inside the margin, facing away from the pillar
  EXPECT_LT(guard.clearance(near.x, near.y), 0.05);
  EXPECT_DOUBLE_EQ(guard.filter(near, 0.0, 0.8, 0.0).v, 0.8);
  EXPECT_DOUBLE_EQ(guard.filter(Pose2D{4.58, 2.0, 0.0}, 0.0, 0.8, 0.0).v, 0.0);  // facing it
  EXPECT_DOUBLE_EQ(guard.filter(Pose2D{4.58, 2.0, 0.0}, 0.0, -0.1, 0.0).v, -0.1);
  EXPECT_DOUBLE_EQ(guard.filter(Pose2D{4.58, 2.0, 0.0}, 0.0, 0.0, 1.0).w, 1.0);
}

TEST(StaticGuard, NeverIntoACellThatTouches) {
  const StaticGuard guard(room());
  // Facing the pillar's west face (x = 4.8) with radius 0.18 m: the cells from x = 4.60 on
  // touch (cell centre 4.625: 0.2 - 0.025 - 0.18 < 0) while the interpolated clearance there is
  // still 0.02 m. From x = 4.5999 (interpolated 0.0201 m, inside the margin) a creep of 0.95 mm
  // ends 0.95 mm closer, within the "no closer" tolerance of 1 mm, but in a touching cell.
  const Pose2D p{4.5999, 2.0, 0.0};
  ASSERT_NEAR(guard.clearance(p.x, p.y), 0.0201, 1e-4);
  ASSERT_GT(guard.cellClearance(p.x, p.y), 0.0);
  ASSERT_LT(guard.cellClearance(p.x + 0.00095, p.y), 0.0);
  ASSERT_GT(guard.clearance(p.x + 0.00095, p.y), guard.clearance(p.x, p.y) - 1e-3);
  EXPECT_DOUBLE_EQ(guard.filter(p, 0.0, 0.0163, 0.0).v, 0.0);
  EXPECT_DOUBLE_EQ(guard.filter(p, 0.0, 0.0, 0.5).w, 0.5);  // turning on the spot passes
  EXPECT_DOUBLE_EQ(guard.filter(Pose2D{4.5999, 2.0, M_PI}, 0.0, 0.5, 0.0).v, 0.5);  // and away
  // Already touching (x = 4.61): along the face stays allowed, deeper (toward it) does not.
  const Pose2D in{4.61, 2.0, 0.0};
  ASSERT_LT(guard.cellClearance(in.x, in.y), 0.0);
  EXPECT_DOUBLE_EQ(guard.filter(Pose2D{4.61, 1.95, M_PI / 2}, 0.0, 0.05, 0.0).v, 0.05);
  EXPECT_DOUBLE_EQ(guard.filter(in, 0.0, 0.3, 0.0).v, 0.0);
}

TEST(StaticGuard, TurnsMatter) {
  const StaticGuard guard(room());
  // 0.45 m from the pillar's south-west corner (4.8, 1.8), heading east at 0.8 m/s:
  // the arc curving left (under the pillar) is cut, the one curving right is not.
  const Pose2D p{4.4, 1.6, 0.0};
  EXPECT_LT(guard.filter(p, 0.8, 0.8, 1.0).scale, 1.0);
  EXPECT_DOUBLE_EQ(guard.filter(p, 0.8, 0.8, -1.0).scale, 1.0);
}

TEST(StaticGuard, AStopTurnsOnlyWhereBrakingWhileTurningIsSafe) {
  const StaticGuard guard(room());
  // 0.28 m below the pillar's south face (y = 1.8), heading east under it at 0.9 m/s and
  // told to turn left at 0.7 rad/s: no forward speed is safe. Braking from 0.9 m/s takes
  // about 0.5 m; turning left all the while winds the path up into the pillar, straight on
  // it passes beneath. The stop keeps less of the turn then (half of it here), one that
  // brakes safely.
  const Pose2D p{4.45, 1.52, 0.0};
  ASSERT_LT(guard.slack(p, 0.9, 0.0, 0.7), 0.0);
  ASSERT_GE(guard.slack(p, 0.9, 0.0, 0.0), 0.0);
  const GuardedCommand c = guard.filter(p, 0.9, 0.9, 0.7);
  EXPECT_DOUBLE_EQ(c.v, 0.0);
  EXPECT_DOUBLE_EQ(c.scale, 0.0);
  EXPECT_LT(c.w, 0.7);
  EXPECT_GE(guard.slack(p, 0.9, 0.0, c.w), 0.0);
  // turning right, away from it, the stop keeps the turn
  EXPECT_DOUBLE_EQ(guard.filter(p, 0.9, 0.9, -0.7).w, -0.7);
}

TEST(StaticGuard, AgreesWithBruteForceReference) {
  const OccupancyGrid g = room();
  const StaticGuard guard(g);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.3, 7.7), uy(0.3, 3.7), uyaw(-M_PI, M_PI), uv(0.05, 1.0), uw(-1.0, 1.0);
  int checked = 0, unsafe = 0;
  for (int i = 0; i < 3000; ++i) {
    const Pose2D p{ux(rng), uy(rng), uyaw(rng)};
    // near a wall already, where quantization decides "closer than now": not compared
    if (refDistance(g, p.x, p.y) - guard.settings().radius < guard.settings().margin + 0.08) continue;
    const double v_now = uv(rng), v = uv(rng), w = uw(rng);
    const double slack = refSlack(g, guard.settings(), p, v_now, v, w);
    if (std::fabs(slack) < 0.06) continue;  // within a cell or so of the boundary
    ++checked;
    unsafe += slack < 0;
    EXPECT_EQ(guard.safe(p, v_now, v, w), slack > 0) << p.x << " " << p.y << " " << p.yaw << " v " << v << " w " << w;
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(unsafe, 20);  // the sample reaches the interesting case
}

TEST(StaticGuard, BadInput) {
  const OccupancyGrid g = room();
  StaticGuardSettings s;
  s.radius = 0.0;
  EXPECT_THROW(StaticGuard(g, s), std::invalid_argument);
  s = StaticGuardSettings();
  s.margin = -0.1;
  EXPECT_THROW(StaticGuard(g, s), std::invalid_argument);
  const StaticGuard guard(g);
  EXPECT_THROW(guard.filter(Pose2D{std::nan(""), 1.0, 0.0}, 0.0, 0.5, 0.0), std::invalid_argument);
  EXPECT_THROW(guard.filter(Pose2D{1.0, 1.0, 0.0}, 0.0, std::numeric_limits<double>::infinity(), 0.0),
               std::invalid_argument);
}
