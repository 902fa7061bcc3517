#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "rl2/occupancy_grid.h"

using rl2::Cell;
using rl2::OccupancyGrid;
using rl2::Pose2D;

TEST(OccupancyGrid, ConstructsFilled) {
  OccupancyGrid g(4, 3, 0.05, Pose2D{1.0, 2.0, 0.0}, OccupancyGrid::kFree);
  EXPECT_EQ(g.width(), 4);
  EXPECT_EQ(g.height(), 3);
  EXPECT_EQ(g.data().size(), 12u);
  EXPECT_EQ(g.count(OccupancyGrid::kFree), 12u);
  EXPECT_DOUBLE_EQ(g.widthMetres(), 0.2);
}

TEST(OccupancyGrid, RejectsBadGeometryAndData) {
  EXPECT_THROW(OccupancyGrid(0, 3, 0.05), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(3, -1, 0.05), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(3, 3, 0.0), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(3, 3, -0.1), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(3, 3, std::nan("")), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(2, 2, 0.1, Pose2D{}, std::vector<int8_t>(3, 0)), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(2, 2, 0.1, Pose2D{}, std::vector<int8_t>{0, 0, 101, 0}),
               std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(2, 2, 0.1, Pose2D{std::nan(""), 0, 0}, OccupancyGrid::kFree),
               std::invalid_argument);
}

TEST(OccupancyGrid, RowZeroIsBottom) {
  std::vector<int8_t> d = {0, 1, 2, 3, 4, 5};  // width 3, height 2
  OccupancyGrid g(3, 2, 1.0, Pose2D{}, d);
  EXPECT_EQ(g.at(0, 0), 0);
  EXPECT_EQ(g.at(2, 0), 2);
  EXPECT_EQ(g.at(0, 1), 3);
  const Cell c = g.worldToCell(2.5, 1.5);  // upper-right cell
  EXPECT_EQ(c.x, 2);
  EXPECT_EQ(c.y, 1);
  EXPECT_EQ(g.at(c.x, c.y), 5);
}

TEST(OccupancyGrid, WorldCellRoundTripWithRotatedOrigin) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  for (int trial = 0; trial < 20; ++trial) {
    OccupancyGrid g(50, 40, 0.05, Pose2D{-3.0, 4.5, yaw(rng)}, OccupancyGrid::kFree);
    for (int cy = 0; cy < g.height(); cy += 7) {
      for (int cx = 0; cx < g.width(); cx += 5) {
        double wx, wy;
        g.cellToWorld(cx, cy, &wx, &wy);
        const Cell c = g.worldToCell(wx, wy);
        EXPECT_EQ(c.x, cx);
        EXPECT_EQ(c.y, cy);
      }
    }
  }
}

TEST(OccupancyGrid, RotatedOriginPlacesCellsCorrectly) {
  // Grid rotated by +90 deg: the grid's +x axis points along world +y.
  OccupancyGrid g(10, 10, 0.5, Pose2D{1.0, 1.0, M_PI / 2}, OccupancyGrid::kFree);
  double wx, wy;
  g.cellToWorld(2, 0, &wx, &wy);  // grid (1.25, 0.25)
  EXPECT_NEAR(wx, 1.0 - 0.25, 1e-12);
  EXPECT_NEAR(wy, 1.0 + 1.25, 1e-12);
}

TEST(OccupancyGrid, NonFinitePointsAreOutOfBounds) {
  OccupancyGrid g(10, 10, 0.1, Pose2D{}, OccupancyGrid::kFree);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& p : {std::pair<double, double>{nan, 0.5}, {0.5, inf}, {-inf, 0.5}, {1e300, 0.5}}) {
    const Cell c = g.worldToCell(p.first, p.second);
    EXPECT_FALSE(g.inBounds(c.x, c.y));
  }
  EXPECT_EQ(g.valueOr(-1, 3, 42), 42);
}

// nearestFree against a brute-force reference: every known-free cell, the smallest
// cell-centre distance to the point's cell within max_r, ties broken in row-major order.
TEST(OccupancyGrid, NearestFreeMatchesBruteForce) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> cell(0, 9);
  OccupancyGrid g(30, 20, 0.1, Pose2D{-1.0, 0.5, 0.0}, OccupancyGrid::kOccupied);
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x) {
      const int r = cell(rng);
      g.set(x, y, r < 2 ? OccupancyGrid::kFree : r < 3 ? OccupancyGrid::kUnknown : OccupancyGrid::kOccupied);
    }
  std::uniform_real_distribution<double> wx(-1.5, 2.5), wy(0.0, 3.0), rad(0.0, 0.6);
  int snapped = 0, none = 0;
  for (int k = 0; k < 2000; ++k) {
    const double px = wx(rng), py = wy(rng), max_r = rad(rng);
    const Cell c = g.worldToCell(px, py);
    const long rc = static_cast<long>(std::ceil(max_r / g.resolution()));
    bool found = false;
    double ex = 0, ey = 0;
    if (g.inBounds(c.x, c.y) && g.at(c.x, c.y) == OccupancyGrid::kFree) {
      found = true;
      ex = px;
      ey = py;
    } else {
      long best = -1;
      for (int y = 0; y < g.height(); ++y)
        for (int x = 0; x < g.width(); ++x) {
          if (g.at(x, y) != OccupancyGrid::kFree) continue;
          if (std::labs(x - c.x) > rc || std::labs(y - c.y) > rc) continue;
          const long d2 = static_cast<long>(x - c.x) * (x - c.x) + static_cast<long>(y - c.y) * (y - c.y);
          if (d2 > rc * rc || (best >= 0 && d2 >= best)) continue;
          best = d2;
          g.cellToWorld(x, y, &ex, &ey);
          found = true;
        }
    }
    double ox = 0, oy = 0;
    ASSERT_EQ(g.nearestFree(px, py, max_r, &ox, &oy), found) << px << ", " << py << " r " << max_r;
    if (found) {
      EXPECT_DOUBLE_EQ(ox, ex);
      EXPECT_DOUBLE_EQ(oy, ey);
      snapped += (ox != px || oy != py);
    } else {
      ++none;
    }
  }
  EXPECT_GT(snapped, 100);  // both branches exercised
  EXPECT_GT(none, 100);
  double ox = 0, oy = 0;
  EXPECT_FALSE(g.nearestFree(std::nan(""), 1.0, 1.0, &ox, &oy));
  EXPECT_FALSE(g.nearestFree(0.0, 1.0, -1.0, &ox, &oy));
}
