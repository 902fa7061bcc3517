#include <gtest/gtest.h>

#include <cmath>

#include "rl2/distance_field.h"
#include "rl2/rng.h"

using namespace rl2;

TEST(DistanceField, MatchesBruteForce) {
  Rng rng(3);
  OccupancyGrid g(37, 23, 0.1, Pose2D{}, OccupancyGrid::kFree);
  std::vector<std::pair<int, int>> obstacles;
  for (int k = 0; k < 25; ++k) {
    const int x = static_cast<int>(rng.below(37)), y = static_cast<int>(rng.below(23));
    g.set(x, y, k % 4 == 0 ? -1 : 100);
    obstacles.emplace_back(x, y);
  }
  const DistanceField df(g);
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      double best = 1e9;
      for (const auto& [ox, oy] : obstacles) best = std::min(best, std::hypot(x - ox, y - oy));
      EXPECT_NEAR(df.atCell(x, y), best * 0.1, 1e-5) << x << "," << y;
    }
  }
}

TEST(DistanceField, UnknownPolicyAndEmptyGrid) {
  OccupancyGrid g(10, 10, 0.1, Pose2D{}, OccupancyGrid::kFree);
  g.set(5, 5, -1);
  ObstaclePolicy ignore_unknown;
  ignore_unknown.unknown_is_obstacle = false;
  EXPECT_TRUE(std::isinf(DistanceField(g, ignore_unknown).atCell(0, 0)));
  EXPECT_NEAR(DistanceField(g).atCell(5, 8), 0.3, 1e-6);
}

TEST(DistanceField, InterpolationAndGradient) {
  OccupancyGrid g(40, 40, 0.1, Pose2D{}, OccupancyGrid::kFree);
  for (int y = 0; y < 40; ++y) g.set(0, y, 100);  // wall along x = 0
  const DistanceField df(g);
  double gx, gy;
  const float d = df.interpolate(2.0, 2.0, &gx, &gy);
  EXPECT_NEAR(d, 2.0 - 0.05 + 0.0, 0.051);  // wall cell centre at x = 0.05
  EXPECT_NEAR(gx, 1.0, 1e-3);
  EXPECT_NEAR(gy, 0.0, 1e-3);
  EXPECT_EQ(df.at(-1.0, 2.0), 0.0f);  // off the map counts as blocked
}
