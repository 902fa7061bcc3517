// NavigationField against a plain fast marching over the same coarse cells, its accuracy
// against straight-line distances in the open, straight headings down a corridor, and its
// distances-only mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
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
/// `clearance`; seeds within the radius at 0; then, until none is left, the trial cell with
/// the least value (found by an O(n) scan) is accepted and its 4-neighbours get the upwind
/// solution of (T - a)^2 + (T - b)^2 = h^2 over their accepted neighbours (a: the smaller
/// along x, b along y; T = min(a, b) + h when only one side is known or they differ by h).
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
  auto accepted = [&](int cx, int cy) {
    if (cx < 0 || cy < 0 || cx >= w || cy >= h || !done[cy * w + cx]) return inf;
    return d[cy * w + cx];
  };
  for (;;) {
    int best = -1;
    for (size_t i = 0; i < d.size(); ++i)
      if (!done[i] && d[i] < inf && (best < 0 || d[i] < d[best])) best = static_cast<int>(i);
    if (best < 0) break;
    done[best] = true;
    const int cx = best % w, cy = best / w;
    const int nxs[4] = {cx + 1, cx - 1, cx, cx}, nys[4] = {cy, cy, cy + 1, cy - 1};
    for (int k = 0; k < 4; ++k) {
      const int nx = nxs[k], ny = nys[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h || !free[ny * w + nx] || done[ny * w + nx]) continue;
      const double a = std::min(accepted(nx - 1, ny), accepted(nx + 1, ny));
      const double b = std::min(accepted(nx, ny - 1), accepted(nx, ny + 1));
      double t;
      if (std::isinf(a) || std::isinf(b) || std::abs(a - b) >= cell) {
        t = std::min(a, b) + cell;
      } else {
        t = 0.5 * (a + b + std::sqrt(2.0 * cell * cell - (a - b) * (a - b)));
      }
      if (t < d[ny * w + nx]) d[ny * w + nx] = t;
    }
  }
  return d;
}

/// A walled room, free inside: width x height [m] at 0.05 m.
std::shared_ptr<OccupancyGrid> openRoom(double width, double height) {
  const int w = static_cast<int>(std::lround(width / 0.05)), h = static_cast<int>(std::lround(height / 0.05));
  auto g = std::make_shared<OccupancyGrid>(w, h, 0.05, rl2::Pose2D{}, OccupancyGrid::kFree);
  for (int x = 0; x < w; ++x) {
    g->set(x, 0, OccupancyGrid::kOccupied);
    g->set(x, h - 1, OccupancyGrid::kOccupied);
  }
  for (int y = 0; y < h; ++y) {
    g->set(0, y, OccupancyGrid::kOccupied);
    g->set(w - 1, y, OccupancyGrid::kOccupied);
  }
  return g;
}

TEST(NavigationField, OpenRoomDistancesAreCloseToStraightLinesAtEveryAngle) {
  // In an empty room the geodesic distance of a cell is the straight line from its centre to
  // the nearest seed cell's. An 8-connected Dijkstra is exact along the 8 grid directions
  // only (7.6 % long at 22.5 deg, at any range); first-order fast marching errs most near a
  // small seed region, where the front is curved, and less further out - never short.
  const auto grid = openRoom(20.0, 20.0);
  const DistanceField df(*grid);
  const double gx = 10.0, gy = 10.0, radius = 0.5, cell = 0.2;
  const NavigationField nav(df, gx, gy, radius, 0.2, cell);
  std::vector<std::pair<double, double>> seeds;
  for (int cy = 0; cy < 100; ++cy)
    for (int cx = 0; cx < 100; ++cx) {
      const double x = (cx + 0.5) * cell, y = (cy + 0.5) * cell;
      if (std::hypot(x - gx, y - gy) <= radius) seeds.emplace_back(x, y);
    }
  ASSERT_FALSE(seeds.empty());
  for (const double r : {5.0, 8.0}) {
    double worst = 0.0, least = 1.0;
    for (int k = 0; k < 72; ++k) {
      const double a = k * M_PI / 36;
      const double cx = (std::floor((gx + r * std::cos(a)) / cell) + 0.5) * cell;
      const double cy = (std::floor((gy + r * std::sin(a)) / cell) + 0.5) * cell;
      double truth = std::numeric_limits<double>::infinity();
      for (const auto& [sx, sy] : seeds) truth = std::min(truth, std::hypot(cx - sx, cy - sy));
      const double err = (nav.distance(cx, cy) - truth) / truth;
      worst = std::max(worst, err);
      least = std::min(least, err);
    }
    EXPECT_LT(worst, r < 6.0 ? 0.05 : 0.035) << "at " << r << " m";
    EXPECT_GT(least, -1e-5) << "at " << r << " m";  // never shorter than the straight line
  }
}

TEST(NavigationField, HeadingsRunStraightDownACorridorTowardAFarGoal) {
  // 40 m x 4 m corridor, goal region at its west end: everywhere more than 8 m from it,
  // across the whole width, people are sent straight along the axis (an 8-connected field
  // sent half of them 26.6 deg across, toward the rows its distances favoured).
  const auto grid = openRoom(40.0, 4.0);
  const DistanceField df(*grid);
  const NavigationField nav(df, 1.5, 2.0, 1.2, 0.2, 0.2);
  int checked = 0;
  for (double x = 11.0; x < 39.0; x += 0.37) {
    for (double y = 0.35; y < 3.7; y += 0.1) {
      double ux = 0, uy = 0;
      ASSERT_TRUE(nav.direction(x, y, &ux, &uy)) << x << ", " << y;
      EXPECT_NEAR(ux, -1.0, 1e-6) << x << ", " << y;
      EXPECT_NEAR(uy, 0.0, 1e-3) << x << ", " << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000);
}

TEST(NavigationField, DistancesMatchAPlainFastMarchingAroundTheWall) {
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
  // the way from the far side goes through the gap (its lowest point with clearance at
  // y ~ 4.7 m), not the straight 6 m line under the wall
  const double around = std::hypot(5.0 - 2.0, 4.7 - 2.0) + std::hypot(gx - 5.0, 4.7 - gy) - 0.3;
  EXPECT_GT(nav.distance(2.0, 2.0), around);
  EXPECT_LT(nav.distance(2.0, 2.0), 1.15 * around);  // the coarse cells' detour through a 3-cell gap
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
