#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "rl2/ray_caster.h"
#include "rl2/scan_alignment.h"
#include "rl2/static_guard.h"

using namespace rl2;

namespace {

constexpr double kRes = 0.05;

/// 8 m x 4 m room (walls three cells thick on the border: a scan point the lidar's noise puts
/// beyond a wall must still be inside it, as in a map with unknown space behind its walls)
/// with a 0.4 m square pillar centred at (5, 2).
OccupancyGrid room() {
  OccupancyGrid g(160, 80, kRes, Pose2D{}, OccupancyGrid::kFree);
  for (int k = 0; k < 3; ++k) {
    for (int x = 0; x < 160; ++x) g.set(x, k, OccupancyGrid::kOccupied), g.set(x, 79 - k, OccupancyGrid::kOccupied);
    for (int y = 0; y < 80; ++y) g.set(k, y, OccupancyGrid::kOccupied), g.set(159 - k, y, OccupancyGrid::kOccupied);
  }
  for (int x = 96; x < 104; ++x)
    for (int y = 36; y < 44; ++y) g.set(x, y, OccupancyGrid::kOccupied);
  return g;
}

/// Reference: signed distance from (x, y) to the boundary of the obstacle cells, brute force
/// (outside: to the nearest obstacle cell's square; inside: to the nearest free cell's).
double refSigned(const OccupancyGrid& g, double x, double y) {
  const int cx = static_cast<int>(std::floor(x / kRes)), cy = static_cast<int>(std::floor(y / kRes));
  const bool inside = g.at(cx, cy) == OccupancyGrid::kOccupied;
  double best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < g.height(); ++j)
    for (int i = 0; i < g.width(); ++i) {
      if ((g.at(i, j) == OccupancyGrid::kOccupied) == inside) continue;
      const double dx = std::max({i * kRes - x, 0.0, x - (i + 1) * kRes});
      const double dy = std::max({j * kRes - y, 0.0, y - (j + 1) * kRes});
      best = std::min(best, std::hypot(dx, dy));
    }
  return inside ? -best : best;
}

/// A 360-beam scan from `truth` with Gaussian range noise, and `people` discs in the way.
struct Scan {
  std::vector<float> ranges;
  std::vector<double> angles;
};
Scan scanFrom(const OccupancyGrid& g, const Pose2D& truth, double sigma, unsigned seed,
              const std::vector<std::pair<double, double>>& people = {}) {
  const RayCaster caster(g, 6.0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Scan s;
  for (int i = 0; i < 360; ++i) {
    const double a = -M_PI + i * M_PI / 180.0, world = truth.yaw + a;
    double r = caster.cast(truth.x, truth.y, world);
    for (const auto& [px, py] : people) {  // a person of radius 0.25 m
      const double dx = px - truth.x, dy = py - truth.y, along = dx * std::cos(world) + dy * std::sin(world);
      const double off2 = dx * dx + dy * dy - along * along;
      if (along > 0 && off2 < 0.0625) r = std::min(r, along - std::sqrt(0.0625 - off2));
    }
    s.ranges.push_back(std::isfinite(r) ? static_cast<float>(r + noise(rng)) : std::numeric_limits<float>::infinity());
    s.angles.push_back(a);
  }
  return s;
}

}  // namespace

TEST(ScanAlignment, SurfaceDistanceAgreesWithBruteForce) {
  const OccupancyGrid g = room();
  const ScanAlignment align(g);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(4.5, 5.5), uy(1.5, 2.5);
  for (int i = 0; i < 400; ++i) {
    const double x = ux(rng), y = uy(rng);
    double gx, gy;
    const double d = align.surfaceDistance(x, y, &gx, &gy), ref = refSigned(g, x, y);
    // within a cell of a corner the cell-centre fields round it; elsewhere they agree closely
    EXPECT_NEAR(d, ref, std::fabs(ref) < 0.1 ? 0.03 : 0.02) << x << " " << y;
  }
}

TEST(ScanAlignment, RecoversAnEstimateOffByCentimetresAndDegrees) {
  const OccupancyGrid g = room();
  const ScanAlignment align(g);
  const Pose2D truth{4.55, 1.45, 0.3};
  const Pose2D estimate{4.52, 1.48, 0.3 - 0.14};  // 4 cm and 8 degrees off
  for (unsigned seed = 0; seed < 5; ++seed) {
    const Scan s = scanFrom(g, truth, 0.05, seed, {{6.0, 1.2}, {3.5, 2.6}, {4.2, 3.0}});
    const ScanAlignmentResult r = align.align(estimate, s.ranges.data(), s.angles.data(), s.ranges.size());
    ASSERT_TRUE(r.ok) << r.why;
    EXPECT_LT(std::hypot(r.pose.x - truth.x, r.pose.y - truth.y), 0.015) << seed;
    EXPECT_LT(std::fabs(normalizeAngle(r.pose.yaw - truth.yaw)), 0.01) << seed;
    EXPECT_GT(r.points, 100);
    EXPECT_NEAR(r.rms, 0.05, 0.02);  // the lidar's noise, within the gate
  }
}

TEST(ScanAlignment, RefusesWhatItCannotTrust) {
  const OccupancyGrid g = room();
  const ScanAlignment align(g);
  std::vector<float> none(360, std::numeric_limits<float>::infinity());
  std::vector<double> angles(360);
  for (int i = 0; i < 360; ++i) angles[i] = -M_PI + i * M_PI / 180.0;
  ScanAlignmentResult r = align.align(Pose2D{4.0, 2.0, 0.0}, none.data(), angles.data(), 360);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.why.find("scan points"), std::string::npos) << r.why;
  EXPECT_DOUBLE_EQ(r.pose.x, 4.0);
  // An estimate half a metre off along the room: the points the fit can use (the long walls'
  // and none of the pillar's, beyond its gate) do not see that direction, and the prior keeps
  // it: the fit refines, it does not relocalize, and never moves the estimate away.
  const Scan s = scanFrom(g, Pose2D{4.0, 2.0, 0.0}, 0.05, 1);
  r = align.align(Pose2D{3.5, 2.03, 0.0}, s.ranges.data(), s.angles.data(), s.ranges.size());
  EXPECT_LE(std::hypot(r.pose.x - 4.0, r.pose.y - 2.0), std::hypot(3.5 - 4.0, 2.03 - 2.0));
  EXPECT_NEAR(r.pose.x, 3.5, 0.15);
  EXPECT_THROW(align.align(Pose2D{std::nan(""), 0, 0}, s.ranges.data(), s.angles.data(), 360), std::invalid_argument);
  ScanAlignmentSettings bad;
  bad.final_gate = 0.5;
  EXPECT_THROW(ScanAlignment(g, bad), std::invalid_argument);
}

TEST(ScanAlignment, TheGuardCatchesASlideTheEstimateCallsParallel) {
  // The truth: 0.03 m from the pillar's south face (y = 1.8), heading 8 degrees into it at
  // 0.3 m/s. The estimate: 0.03 m farther out and heading along the face. Braking along the
  // face looks safe at the estimate (no closer); at the scan-aligned pose it is not.
  const OccupancyGrid g = room();
  const StaticGuardSettings gs;
  const StaticGuard guard(g, gs);
  const ScanAlignment align(g);
  const double y = 1.8 - gs.radius - 0.03;
  const Pose2D truth{4.9, y, 0.14}, estimate{4.9, y - 0.03, 0.0};
  ASSERT_GE(guard.slack(estimate, 0.3, 0.5, 0.0), 0.0);
  ASSERT_LT(guard.slack(truth, 0.3, 0.5, 0.0), 0.0);
  const Scan s = scanFrom(g, truth, 0.05, 11);
  const ScanAlignmentResult r = align.align(estimate, s.ranges.data(), s.angles.data(), s.ranges.size());
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_DOUBLE_EQ(guard.filter(estimate, nullptr, 0.3, 0.5, 0.0).v, 0.5);
  EXPECT_DOUBLE_EQ(guard.filter(estimate, &r.pose, 0.3, 0.5, 0.0).v, 0.0);
}
