// NavigationField against a plain Dijkstra over the same coarse cells, and its
// distances-only mode.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "rl2/distance_field.h"
#include "rl2/navigation_field.h"
#include "rl2/occupancy_grid.h"

namespace {

using rl2::DistanceField;
using rl2::NavigationField;
using rl2::OccupancyGrid;

/// 10 m x 6 m walled room with a wall across x = 5 m, open only at 4.5 m <= y <= 5.5 m.
std::shared_ptr<OccupancyGrid> roomWithWall() {
  auto g = std::make_shared<OccupancyGrid>(200, 120, 0.05, rl2::Pose2D{}, OccupancyGrid::kFree);
  for (int x = 0; x < 200; ++x) {
    g->set(x, 0, OccupancyGrid::kOccupied);
    g->set(x, 119, OccupancyGrid::kOccupied);
  }
  for (int y = 0; y < 120; ++y) {
    g->set(0, y, OccupancyGrid::kOccupied);
    g->set(199, y, OccupancyGrid::kOccupied);
    if (y < 90 || y > 110) g->set(100, y, OccupancyGrid::kOccupied);
  }
  return g;
}

/// The textbook version: cells free where the distance field at their centre is at least
/// `clearance`; 8-connected, no corner cutting; O(n^2) selection of the nearest open cell.
std::vector<double> referenceDistances(const DistanceField& df, int w, int h, double cell, double gx, double gy,
                                       double radius, double clearance) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d(static_cast<size_t>(w) * h, inf);
  std::vector<bool> free(d.size()), done(d.size(), false);
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx) {
      const double x = (cx + 0.5) * cell, y = (cy + 0.5) * cell;
      const int i = cy * w + cx;
      free[i] = df.at(x, y) >= clearance;
      if (free[i] && std::hypot(x - gx, y - gy) <= std::max(radius, 0.75 * cell)) d[i] = 0.0;
    }
  for (;;) {
    int best = -1;
    for (size_t i = 0; i < d.size(); ++i)
      if (!done[i] && d[i] < inf && (best < 0 || d[i] < d[best])) best = static_cast<int>(i);
    if (best < 0) break;
    done[best] = true;
    const int cx = best % w, cy = best / w;
    for (int oy = -1; oy <= 1; ++oy)
      for (int ox = -1; ox <= 1; ++ox) {
        const int nx = cx + ox, ny = cy + oy;
        if ((ox == 0 && oy == 0) || nx < 0 || ny < 0 || nx >= w || ny >= h || !free[ny * w + nx]) continue;
        if (ox != 0 && oy != 0 && (!free[cy * w + nx] || !free[ny * w + cx])) continue;
        const double nd = d[best] + std::hypot(ox, oy) * cell;
        if (nd < d[ny * w + nx]) d[ny * w + nx] = nd;
      }
  }
  return d;
}

TEST(NavigationField, DistancesMatchAPlainDijkstraAroundTheWall) {
  const auto grid = roomWithWall();
  const DistanceField df(*grid);
  const double cell = 0.25, clearance = 0.2, gx = 8.0, gy = 2.0;
  const NavigationField nav(df, gx, gy, 0.3, clearance, cell);
  const int w = 40, h = 24;  // 10 m / 0.25, 6 m / 0.25
  const std::vector<double> ref = referenceDistances(df, w, h, cell, gx, gy, 0.3, clearance);
  int reachable = 0;
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx) {
      const double x = (cx + 0.5) * cell, y = (cy + 0.5) * cell, r = ref[cy * w + cx];
      const float d = nav.distance(x, y);
      if (std::isinf(r)) {
        EXPECT_TRUE(std::isinf(d)) << "cell " << cx << ", " << cy;
      } else {
        ++reachable;
        EXPECT_NEAR(d, r, 1e-4 * (1.0 + r)) << "cell " << cx << ", " << cy;
      }
    }
  EXPECT_GT(reachable, w * h / 2);
  // the way from the far side goes through the gap: longer than the straight line
  const double around = std::hypot(5.0 - 2.0, 5.0 - 2.0) + std::hypot(gx - 5.0, gy - 5.0);
  EXPECT_GT(nav.distance(2.0, 2.0), 0.95 * around);
  EXPECT_TRUE(std::isinf(nav.distance(-1.0, 2.0)));  // off the map
}

TEST(NavigationField, DirectionsLeadDownhillAndCanBeLeftOut) {
  const auto grid = roomWithWall();
  const DistanceField df(*grid);
  const NavigationField full(df, 8.0, 2.0, 0.3, 0.2, 0.25);
  const NavigationField bare(df, 8.0, 2.0, 0.3, 0.2, 0.25, /*directions=*/false);
  EXPECT_TRUE(full.hasDirections());
  EXPECT_FALSE(bare.hasDirections());
  EXPECT_LT(bare.memoryBytes(), full.memoryBytes());
  int checked = 0;
  for (double y = 0.4; y < 5.7; y += 0.35)
    for (double x = 0.4; x < 9.7; x += 0.35) {
      EXPECT_EQ(full.distance(x, y), bare.distance(x, y));  // the same distances, bit for bit
      double ux = 7, uy = 7;
      EXPECT_FALSE(bare.direction(x, y, &ux, &uy));
      EXPECT_EQ(ux, 7);  // unchanged when there is none
      if (!full.reachable(x, y) || full.distance(x, y) < 0.5) continue;
      ASSERT_TRUE(full.direction(x, y, &ux, &uy)) << x << ", " << y;
      EXPECT_NEAR(std::hypot(ux, uy), 1.0, 1e-5);
      // half a cell along it the distance to go is smaller
      EXPECT_LT(full.distance(x + 0.5 * ux, y + 0.5 * uy), full.distance(x, y) + 1e-6) << x << ", " << y;
      ++checked;
    }
  EXPECT_GT(checked, 100);
}

}  // namespace
