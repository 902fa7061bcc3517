#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

#include "rl2/map_loader.h"
#include "rl2/ray_caster.h"
#include "rl2/ray_reference.h"
#include "rl2/rng.h"

using namespace rl2;

namespace {

/// An empty room of w x h metres at 0.05 m with one-cell walls at the border, plus
/// some random boxes when `clutter`.
OccupancyGrid makeRoom(double w, double h, bool clutter, uint64_t seed) {
  const double res = 0.05;
  OccupancyGrid g(static_cast<int>(w / res), static_cast<int>(h / res), res, Pose2D{-1.0, 2.0, 0.0},
                  OccupancyGrid::kFree);
  for (int x = 0; x < g.width(); ++x) {
    g.set(x, 0, 100);
    g.set(x, g.height() - 1, 100);
  }
  for (int y = 0; y < g.height(); ++y) {
    g.set(0, y, 100);
    g.set(g.width() - 1, y, 100);
  }
  if (clutter) {
    Rng rng(seed);
    for (int k = 0; k < 40; ++k) {
      const int x0 = static_cast<int>(rng.below(g.width())), y0 = static_cast<int>(rng.below(g.height()));
      const int bw = 1 + static_cast<int>(rng.below(20)), bh = 1 + static_cast<int>(rng.below(20));
      for (int y = y0; y < std::min(g.height(), y0 + bh); ++y)
        for (int x = x0; x < std::min(g.width(), x0 + bw); ++x) g.set(x, y, k % 5 == 0 ? -1 : 100);
    }
  }
  return g;
}

/// Fast vs per-cell reference on random free poses and angles: agreement within one
/// cell, and the same verdict on "no hit within range".
void compareWithReference(const OccupancyGrid& g, double max_range, int rays, uint64_t seed) {
  const ObstaclePolicy policy;
  const RayCaster caster(g, max_range, policy);
  Rng rng(seed);
  int compared = 0, hits = 0;
  const double tol = g.resolution() + 1e-4;
  while (compared < rays) {
    const int cx = static_cast<int>(rng.below(g.width())), cy = static_cast<int>(rng.below(g.height()));
    if (policy.isObstacle(g.at(cx, cy))) continue;
    double x, y;
    g.cellToWorld(cx, cy, &x, &y);
    x += rng.uniform(-0.5, 0.5) * g.resolution();
    y += rng.uniform(-0.5, 0.5) * g.resolution();
    const double a = rng.uniform(-M_PI, M_PI);
    const float fast = caster.cast(x, y, a);
    const float ref = reference::castPerCell(g, policy, x, y, a, max_range);
    ++compared;
    if (std::isinf(ref) || std::isinf(fast)) {
      // Only a ray that ends within a cell of max_range may disagree on hit / no hit.
      const float other = std::isinf(ref) ? fast : ref;
      if (!(std::isinf(ref) && std::isinf(fast))) {
        EXPECT_GT(other, max_range - tol) << "x=" << x << " y=" << y << " a=" << a;
      }
      continue;
    }
    ++hits;
    ASSERT_NEAR(fast, ref, tol) << "x=" << x << " y=" << y << " a=" << a;
  }
  EXPECT_GT(hits, rays / 10);
}

/// A fast range against the per-cell reference for a scan beam: within one cell, or both
/// without a hit (where one of them ends within a cell of `range`, the other may not hit).
::testing::AssertionResult sameRange(float fast, float ref, double range) {
  if (std::isinf(ref) || std::isinf(fast)) {
    if ((std::isinf(ref) && std::isinf(fast)) || std::min(ref, fast) > static_cast<float>(range) - 0.051f) {
      return ::testing::AssertionSuccess();
    }
  } else if (std::fabs(static_cast<double>(fast) - ref) <= static_cast<double>(0.0501f)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "range " << fast << " vs per-cell reference " << ref;
}

}  // namespace

TEST(RayCaster, KnownGeometry) {
  const OccupancyGrid g = makeRoom(10.0, 6.0, false, 0);
  const RayCaster caster(g, 20.0);
  // Room interior spans x in [-0.95, 8.95], y in [2.05, 7.95] (walls one cell thick).
  EXPECT_NEAR(caster.cast(4.0, 5.0, 0.0), 8.95 - 4.0, 1e-4);
  EXPECT_NEAR(caster.cast(4.0, 5.0, M_PI), 4.0 + 0.95, 1e-4);
  EXPECT_NEAR(caster.cast(4.0, 5.0, M_PI / 2), 7.95 - 5.0, 1e-4);
  EXPECT_NEAR(caster.cast(4.0, 5.0, -M_PI / 2), 5.0 - 2.05, 1e-4);
  // 45 degrees from (0, 3.05): hits the top wall at y = 7.95 after 4.9 * sqrt(2).
  EXPECT_NEAR(caster.cast(0.0, 3.05, M_PI / 4), 4.9 * std::sqrt(2.0), 1e-3);
  // Short range: no hit -> +inf; inside a wall or off the map -> 0.
  const RayCaster short_caster(g, 2.0);
  EXPECT_TRUE(std::isinf(short_caster.cast(4.0, 5.0, 0.0)));
  EXPECT_EQ(caster.cast(-0.99, 5.0, 0.0), 0.0f);
  EXPECT_EQ(caster.cast(-50.0, 5.0, 0.0), 0.0f);
}

TEST(RayCaster, MatchesPerCellReferenceOnRandomMaps) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    compareWithReference(makeRoom(12.0, 9.0, true, seed), 6.0, 4000, seed);
  }
}

TEST(RayCaster, MatchesPerCellReferenceOnSceneMaps) {
  for (const char* scene : {"corridor", "supermarket", "airport"}) {
    const OccupancyGrid g = loadMap(std::string(RL2_SOURCE_DIR) + "/maps/" + scene + ".yaml");
    compareWithReference(g, 6.0, 20000, 42);
  }
}

TEST(RayCaster, RotatedMapOrigin) {
  OccupancyGrid base = makeRoom(8.0, 8.0, true, 9);
  const OccupancyGrid g(base.width(), base.height(), base.resolution(), Pose2D{3.0, -2.0, 0.6}, base.data());
  compareWithReference(g, 6.0, 3000, 9);
}

TEST(RayCaster, ScanMatchesSingleRaysOnEverySimdPath) {
  const OccupancyGrid g = makeRoom(12.0, 9.0, true, 3);
  const RayCaster caster(g, 6.0);
  ScanGeometry geom;  // 360 beams, -pi .. pi
  Rng rng(11);
  const ObstaclePolicy policy;
  for (const SimdLevel level : {SimdLevel::kScalar, SimdLevel::kAvx2, SimdLevel::kAvx512}) {
    const SimdLevel active = setSimdLevel(level);
    if (active != level) continue;  // the CPU lacks it
    for (int trial = 0; trial < 50; ++trial) {
      Pose2D pose{rng.uniform(0.0, 10.0), rng.uniform(2.5, 10.5), rng.uniform(-M_PI, M_PI)};
      const Cell c = g.worldToCell(pose.x, pose.y);
      if (policy.isObstacle(g.at(c.x, c.y))) continue;
      std::vector<float> scan(geom.beams);
      caster.castScan(pose, geom, scan.data());
      for (int i = 0; i < geom.beams; ++i) {
        const double a = pose.yaw + geom.angle_min + i * geom.angle_increment;
        const float ref = reference::castPerCell(g, policy, pose.x, pose.y, a, 6.0);
        ASSERT_TRUE(sameRange(scan[i], ref, 6.0)) << "level " << static_cast<int>(level) << " beam " << i;
      }
    }
  }
  setSimdLevel(SimdLevel::kAuto);
}

// Rays along a grid axis (a zero direction component, e.g. a person sliding along a wall or
// the robot at heading 0) from cells next to a wall: the exact boundary walk must still
// step cell by cell. It once crawled by its 1e-4-cell hair (~2e6 steps for a 10 m ray).
TEST(RayCaster, AxisAlignedRaysNextToWallsStepCellByCell) {
  const OccupancyGrid g = makeRoom(12.0, 9.0, false, 0);  // interior x in [-0.95, 10.95], y in [2.05, 10.95]
  const ObstaclePolicy policy;
  const double range = 10.0;
  const RayCaster caster(g, range, policy);
  const long bound = static_cast<long>(2.0 * range / g.resolution()) + 8;
  const double starts[][2] = {{5.0, 2.06}, {5.0, 2.08}, {5.013, 10.94}, {-0.94, 6.0}, {10.93, 4.3}, {3.3, 2.051}};
  for (const auto& s : starts) {
    for (const double a : {0.0, -0.0, M_PI / 2, M_PI, -M_PI, -M_PI / 2}) {
      const long steps = caster.castSteps(s[0], s[1], a);
      EXPECT_LE(steps, bound) << "x=" << s[0] << " y=" << s[1] << " a=" << a;
      const float fast = caster.cast(s[0], s[1], a);
      const float ref = reference::castPerCell(g, policy, s[0], s[1], a, range);
      if (std::isinf(ref)) {
        EXPECT_TRUE(std::isinf(fast) || fast > range - 0.051) << "x=" << s[0] << " y=" << s[1] << " a=" << a;
      } else {
        EXPECT_NEAR(fast, ref, 0.0501f) << "x=" << s[0] << " y=" << s[1] << " a=" << a;
      }
    }
  }
  // Far from walls the skip table jumps: a ray across the room's middle takes few steps.
  EXPECT_LT(caster.castSteps(5.0, 6.5, 0.0), 40);
  // The scan kernels at heading 0 from the same starts and from starts on a cell boundary
  // (y = 2.1: beams at +-pi have a y component of ~1e-16, and the walk must step the index
  // across the boundary itself): every beam as the per-cell reference.
  ScanGeometry geom;
  geom.max_range = range;
  std::vector<float> scan(geom.beams);
  for (const SimdLevel level : {SimdLevel::kScalar, SimdLevel::kAvx2, SimdLevel::kAvx512}) {
    if (setSimdLevel(level) != level) continue;  // the CPU lacks it
    for (const auto& s : {std::array<double, 2>{5.0, 2.1}, std::array<double, 2>{4.0, 2.1},
                          std::array<double, 2>{-0.9, 6.0}, std::array<double, 2>{5.0, 2.06}}) {
      const Pose2D pose{s[0], s[1], 0.0};
      caster.castScan(pose, geom, scan.data());
      for (int i = 0; i < geom.beams; ++i) {
        const double a = geom.angle_min + i * geom.angle_increment;
        const float ref = reference::castPerCell(g, policy, s[0], s[1], a, range);
        EXPECT_TRUE(sameRange(scan[i], ref, range))
            << "level " << static_cast<int>(level) << " x=" << s[0] << " y=" << s[1] << " beam " << i;
      }
    }
  }
  setSimdLevel(SimdLevel::kAuto);
}

TEST(RayCaster, CirclesExactDistances) {
  ScanGeometry geom;
  geom.max_range = 6.0;
  std::vector<float> scan(geom.beams, std::numeric_limits<float>::infinity());
  const Pose2D pose{1.0, 1.0, 0.0};
  // Straight ahead (beam 180 points along +x), 3 m away, radius 0.5 -> 2.5 m.
  const Circle ahead{4.0, 1.0, 0.5};
  RayCaster::castCircles(pose, geom, &ahead, 1, scan.data());
  EXPECT_NEAR(scan[180], 2.5f, 1e-5);
  // Beam 181 (+1 deg): exact chord distance.
  const double a = M_PI / 180.0;
  const double b = 3.0 * std::cos(a);
  EXPECT_NEAR(scan[181], b - std::sqrt(b * b - (9.0 - 0.25)), 1e-5);
  EXPECT_TRUE(std::isinf(scan[0]));
  EXPECT_TRUE(std::isinf(scan[90]));

  // Random circles and poses against brute force over every beam.
  Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Pose2D p{rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-M_PI, M_PI)};
    std::vector<Circle> cs;
    for (int k = 0; k < 30; ++k) cs.push_back({rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(0.15, 0.35)});
    std::vector<float> got(geom.beams, std::numeric_limits<float>::infinity());
    RayCaster::castCircles(p, geom, cs.data(), static_cast<int>(cs.size()), got.data());
    bool inside = false;
    for (const auto& c : cs) inside |= std::hypot(c.x - p.x, c.y - p.y) <= c.r;
    for (int i = 0; i < geom.beams; ++i) {
      const double ang = p.yaw + geom.angle_min + i * geom.angle_increment;
      const double ux = std::cos(ang), uy = std::sin(ang);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& c : cs) {
        const double ex = c.x - p.x, ey = c.y - p.y;
        const double bb = ex * ux + ey * uy, disc = bb * bb - (ex * ex + ey * ey - c.r * c.r);
        if (disc >= 0 && bb > 0) {
          const double t = bb - std::sqrt(disc);
          if (t <= geom.max_range) best = std::min(best, t);
        }
      }
      if (inside) {
        EXPECT_EQ(got[i], 0.0f);
      } else if (std::isinf(best)) {
        EXPECT_TRUE(std::isinf(got[i])) << trial << " beam " << i;
      } else {
        EXPECT_NEAR(got[i], best, 1e-4) << trial << " beam " << i;
      }
    }
  }
}

TEST(RayCaster, RejectsBadRange) {
  const OccupancyGrid g = makeRoom(4.0, 4.0, false, 0);
  EXPECT_THROW(RayCaster(g, 0.0), std::invalid_argument);
  EXPECT_THROW(RayCaster(g, std::numeric_limits<double>::infinity()), std::invalid_argument);
}
