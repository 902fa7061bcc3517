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
