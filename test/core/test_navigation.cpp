#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rl2/costmap.h"
#include "rl2/dwa.h"
#include "rl2/global_planner.h"
#include "rl2/rng.h"
#include "rl2/world.h"

using namespace rl2;

namespace {

OccupancyGrid room(int w, int h, double res) {
  OccupancyGrid g(w, h, res, Pose2D{}, OccupancyGrid::kFree);
  for (int x = 0; x < w; ++x) g.set(x, 0, 100), g.set(x, h - 1, 100);
  for (int y = 0; y < h; ++y) g.set(0, y, 100), g.set(w - 1, y, 100);
  return g;
}

/// Plain O(V^2) Dijkstra with the planner's step costs: the brute-force reference.
double referenceCost(const Costmap& cm, int s, int g, const PlannerSettings& ps) {
  const int w = cm.width(), h = cm.height(), n = w * h;
  std::vector<double> d(n, std::numeric_limits<double>::infinity());
  std::vector<char> done(n, 0);
  d[s] = 0;
  auto ok = [&](int x, int y) { return cm.cost(x, y) < cost::kInscribed; };
  for (int it = 0; it < n; ++it) {
    int u = -1;
    for (int i = 0; i < n; ++i)
      if (!done[i] && (u < 0 || d[i] < d[u])) u = i;
    if (u < 0 || !std::isfinite(d[u])) break;
    done[u] = 1;
    const int x = u % w, y = u / w;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h || !ok(nx, ny)) continue;
        if (dx && dy && (!ok(nx, y) || !ok(x, ny))) continue;
        const double step = std::hypot(dx, dy) * (ps.neutral_cost + ps.cost_factor * cm.cost(nx, ny));
        d[ny * w + nx] = std::min(d[ny * w + nx], d[u] + step);
      }
  }
  return d[g];
}

}  // namespace

TEST(Costmap, InflationMatchesClosedForm) {
  OccupancyGrid g(41, 41, 0.05, Pose2D{}, OccupancyGrid::kFree);
  g.set(20, 20, 100);
  CostmapSettings s;
  const Costmap cm(g, s);
  for (int y = 0; y < 41; ++y)
    for (int x = 0; x < 41; ++x) {
      const double d = std::hypot(x - 20, y - 20) * 0.05;
      uint8_t want;
      if (d == 0.0) want = 254;
      else if (d <= s.inscribed_radius + s.footprint_padding) want = 253;
      else if (d > s.inflation_radius) want = 0;
      else want = static_cast<uint8_t>(252 * std::exp(-s.cost_scaling_factor * (d - s.inscribed_radius - s.footprint_padding)));
      ASSERT_EQ(cm.cost(x, y), want) << x << "," << y;
    }
  // Several obstacles: each cell takes the nearest one's cost.
  OccupancyGrid g2 = room(60, 40, 0.05);
  for (int x = 10; x < 30; ++x) g2.set(x, 20, 100);
  const Costmap cm2(g2, s);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 60; ++x) {
      double best = 1e9;
      for (int yy = 0; yy < 40; ++yy)
        for (int xx = 0; xx < 60; ++xx)
          if (g2.at(xx, yy) == 100) best = std::min(best, std::hypot(x - xx, y - yy) * 0.05);
      ASSERT_EQ(cm2.cost(x, y), inflationCost(best, s)) << x << "," << y;
    }
}

TEST(Costmap, MarksAndClearsByRaytracing) {
  OccupancyGrid g = room(200, 200, 0.05);  // 10 m room
  CostmapSettings s;
  Costmap local(g, 6.0, s);
  local.recentre(5.0, 5.0);
  ScanGeometry geom;
  std::vector<float> scan(geom.beams, std::numeric_limits<float>::infinity());
  scan[180] = 2.0f;  // straight ahead (+x): a pedestrian 2 m away
  const Pose2D pose{5.0, 5.0, 0.0};
  local.updateWithScan(pose, scan.data(), geom);
  EXPECT_EQ(local.costAt(7.0 + 0.01, 5.0), cost::kLethal);
  EXPECT_GT(local.costAt(6.8, 5.0), 0);  // inflated around it
  scan[180] = std::numeric_limits<float>::infinity();  // it walked away
  local.updateWithScan(pose, scan.data(), geom);
  EXPECT_EQ(local.costAt(7.0 + 0.01, 5.0), cost::kFree) << "ghost obstacle left behind";
  // Beyond obstacle_range: not marked.
  scan[180] = 2.8f;
  local.updateWithScan(pose, scan.data(), geom);
  EXPECT_EQ(local.costAt(7.8 + 0.01, 5.0), cost::kFree);
  // The rolling window follows the robot and keeps the static walls.
  local.recentre(8.0, 5.0);
  EXPECT_EQ(local.costAt(9.98, 5.0), cost::kLethal);
  EXPECT_GT(local.originX(), 4.0);
}

// A scan as costmap observations (hits, and free rays' ends at raytrace_range): the same
// costs as updateWithScan's; with a depth camera's table top (above the scan plane) in the
// same update the laser's clearing does not erase it, and the camera's next cloud clears it.
TEST(Costmap, ObservationsFollowCostmap2dsOrder) {
  OccupancyGrid g = room(200, 200, 0.05);
  CostmapSettings s;
  Costmap by_scan(g, 6.0, s), by_obs(g, 6.0, s);
  by_scan.recentre(5.0, 5.0);
  by_obs.recentre(5.0, 5.0);
  ScanGeometry geom;
  std::vector<float> scan(geom.beams, std::numeric_limits<float>::infinity());
  for (int i = 150; i < 210; i += 7) scan[i] = 1.0f + 0.02f * i;
  const Pose2D pose{5.0, 5.0, 0.3};
  CostmapObservation laser;
  laser.origin_x = pose.x;
  laser.origin_y = pose.y;
  laser.obstacle_range = s.obstacle_range;
  laser.raytrace_range = s.raytrace_range;
  for (int i = 0; i < geom.beams; ++i) {
    const double a = pose.yaw + geom.angle_min + i * geom.angle_increment;
    const bool hit = std::isfinite(scan[i]);
    const double r = hit ? scan[i] : s.raytrace_range;
    laser.xy.push_back(static_cast<float>(pose.x + r * std::cos(a)));
    laser.xy.push_back(static_cast<float>(pose.y + r * std::sin(a)));
    laser.hit.push_back(hit);
  }
  by_scan.updateWithScan(pose, scan.data(), geom);
  by_obs.updateWithObservations({laser});
  int differ = 0;
  for (int y = 0; y < by_scan.height(); ++y)
    for (int x = 0; x < by_scan.width(); ++x) differ += by_scan.cost(x, y) != by_obs.cost(x, y);
  EXPECT_LE(differ, 2) << "float endpoints may land one cell over at most at a couple of beams";

  // a table top 1 m ahead the laser does not see (its beams pass under it)
  std::vector<float> free_scan(geom.beams, std::numeric_limits<float>::infinity());
  const Pose2D ahead{5.0, 5.0, 0.0};
  CostmapObservation flat;  // the laser: nothing within range
  flat.origin_x = ahead.x;
  flat.origin_y = ahead.y;
  for (int i = 0; i < geom.beams; ++i) {
    const double a = geom.angle_min + i * geom.angle_increment;
    flat.xy.push_back(static_cast<float>(ahead.x + s.raytrace_range * std::cos(a)));
    flat.xy.push_back(static_cast<float>(ahead.y + s.raytrace_range * std::sin(a)));
    flat.hit.push_back(0);
  }
  CostmapObservation table;  // the camera, 0.1 m ahead of the centre
  table.origin_x = 5.1;
  table.origin_y = 5.0;
  for (double y = 4.8; y <= 5.2; y += 0.05) {
    table.xy.push_back(6.0f);
    table.xy.push_back(static_cast<float>(y));
  }
  Costmap cm(g, 6.0, s);
  cm.recentre(5.0, 5.0);
  cm.updateWithObservations({flat, table});
  EXPECT_EQ(cm.costAt(6.01, 5.0), cost::kLethal) << "the laser's clearing erased the camera's table";
  cm.updateWithObservations({flat});  // the laser alone clears it: why the buffers keep the cloud
  EXPECT_EQ(cm.costAt(6.01, 5.0), cost::kFree);
  cm.updateWithObservations({flat, table});
  CostmapObservation wall_behind = table;  // the table is gone: the camera sees the wall at 3 m
  wall_behind.xy.clear();
  for (double y = 4.0; y <= 6.0; y += 0.01) {  // a camera's rays are dense: every table cell is crossed
    wall_behind.xy.push_back(7.5f);
    wall_behind.xy.push_back(static_cast<float>(y));
  }
  wall_behind.marking = false;  // clearing only (a clearing-only source)
  cm.updateWithObservations({wall_behind});
  EXPECT_EQ(cm.costAt(6.01, 5.0), cost::kFree) << "the camera's rays did not clear the table";
  EXPECT_EQ(cm.costAt(7.51, 5.0), cost::kFree) << "a clearing-only source marked";
}

TEST(Costmap, ChangedBoxCoversEveryChangedCell) {
  // The incremental update (map_msgs/OccupancyGridUpdate) sends the box takeChanged returns:
  // every cell whose cost differs from the last snapshot must lie in it, and a scan's box
  // stays within the ray-trace range plus the inflation radius of the sensor.
  OccupancyGrid g = room(240, 200, 0.05);  // 12 m x 10 m
  CostmapSettings s;
  Costmap global(g, s);
  EXPECT_FALSE(global.takeChanged().empty());  // built: all of it
  EXPECT_TRUE(global.takeChanged().empty());
  Rng rng(7);
  ScanGeometry geom;
  std::vector<uint8_t> before = global.costs();
  for (int k = 0; k < 40; ++k) {
    const Pose2D pose{1.0 + 10.0 * rng.uniform(), 1.0 + 8.0 * rng.uniform(), 6.28 * rng.uniform()};
    std::vector<float> scan(geom.beams);
    for (float& r : scan) r = rng.uniform() < 0.3 ? std::numeric_limits<float>::infinity() : static_cast<float>(0.3 + 3.0 * rng.uniform());
    global.updateWithScan(pose, scan.data(), geom);
    const CellBox box = global.takeChanged();
    const std::vector<uint8_t>& after = global.costs();
    int changed = 0;
    for (int y = 0; y < global.height(); ++y)
      for (int x = 0; x < global.width(); ++x) {
        const size_t i = static_cast<size_t>(y) * global.width() + x;
        if (before[i] == after[i]) continue;
        ++changed;
        ASSERT_TRUE(!box.empty() && x >= box.x0 && x <= box.x1 && y >= box.y0 && y <= box.y1)
            << "scan " << k << ": cell " << x << "," << y << " changed outside the box";
      }
    EXPECT_GT(changed, 0) << "scan " << k;
    const double reach = std::max(s.raytrace_range, s.obstacle_range) + s.inflation_radius + 2 * 0.05;
    int sx, sy;
    ASSERT_TRUE(global.worldToCell(pose.x, pose.y, &sx, &sy));
    EXPECT_LE(box.width(), 2 * reach / 0.05 + 1);
    EXPECT_LE(std::abs(box.x0 - sx) * 0.05, reach);
    EXPECT_LE(std::abs(box.y1 - sy) * 0.05, reach);
    before = after;
  }
}

TEST(Costmap, CopyOfCostsPlansAsTheOriginal) {
  OccupancyGrid g = room(120, 80, 0.05);
  for (int y = 0; y < 60; ++y) g.set(60, y, 100);
  CostmapSettings s;
  Costmap local(g, 4.0, s);
  local.recentre(3.0, 2.0);
  ScanGeometry geom;
  std::vector<float> scan(geom.beams, std::numeric_limits<float>::infinity());
  scan[170] = 1.2f;
  local.updateWithScan(Pose2D{3.0, 2.0, 0.0}, scan.data(), geom);
  const Costmap copy = Costmap::fromCosts(local.width(), local.height(), local.resolution(), local.originX(),
                                          local.originY(), local.costs(), s);
  EXPECT_TRUE(copy.isCopy());
  EXPECT_FALSE(local.isCopy());
  EXPECT_EQ(copy.costs(), local.costs());
  for (double x = 1.0; x < 5.0; x += 0.13)
    for (double y = 0.1; y < 3.9; y += 0.17) ASSERT_EQ(copy.costAt(x, y), local.costAt(x, y)) << x << "," << y;
  GlobalPlanner a, b;
  const PlanResult ra = a.plan(local, 1.5, 1.0, 4.5, 3.5), rb = b.plan(copy, 1.5, 1.0, 4.5, 3.5);
  ASSERT_TRUE(ra.ok) << ra.error;
  EXPECT_EQ(ra.path, rb.path);
  EXPECT_EQ(ra.cost, rb.cost);
  // a copy has no layers to update
  Costmap c2 = copy;
  EXPECT_THROW(c2.updateWithScan(Pose2D{3.0, 2.0, 0.0}, scan.data(), geom), std::logic_error);
  EXPECT_THROW(c2.recentre(3.0, 2.0), std::logic_error);
  EXPECT_THROW(c2.clearObstacles(), std::logic_error);
  EXPECT_THROW(Costmap::fromCosts(10, 10, 0.05, 0, 0, std::vector<uint8_t>(99), s), std::invalid_argument);
  EXPECT_THROW(Costmap::fromCosts(10, 10, 0.0, 0, 0, std::vector<uint8_t>(100), s), std::invalid_argument);
  EXPECT_THROW(Costmap::fromCosts(10, 10, 0.05, NAN, 0, std::vector<uint8_t>(100), s), std::invalid_argument);
}

TEST(Costmap, OccupancyTranslationIsCostmap2ds) {
  EXPECT_EQ(occupancyOf(cost::kFree), 0);
  EXPECT_EQ(occupancyOf(1), 1);
  EXPECT_EQ(occupancyOf(252), 98);
  EXPECT_EQ(occupancyOf(cost::kInscribed), 99);
  EXPECT_EQ(occupancyOf(cost::kLethal), 100);
  EXPECT_EQ(occupancyOf(cost::kUnknown), -1);
  for (int c = 1; c < 252; ++c) EXPECT_LE(occupancyOf(static_cast<uint8_t>(c)), occupancyOf(static_cast<uint8_t>(c + 1)));
}

TEST(GlobalPlanner, OptimalAgainstBruteForce) {
  Rng rng(2);
  PlannerSettings ps;
  for (int trial = 0; trial < 30; ++trial) {
    OccupancyGrid g(24, 18, 0.1, Pose2D{}, OccupancyGrid::kFree);
    for (int k = 0; k < 40; ++k) g.set(static_cast<int>(rng.below(24)), static_cast<int>(rng.below(18)), 100);
    CostmapSettings cs;
    cs.inscribed_radius = 0.05;
    cs.inflation_radius = 0.3;
    const Costmap cm(g, cs);
    int sx, sy, gx, gy;
    do {
      sx = static_cast<int>(rng.below(24)), sy = static_cast<int>(rng.below(18));
      gx = static_cast<int>(rng.below(24)), gy = static_cast<int>(rng.below(18));
    } while (cm.cost(sx, sy) >= cost::kInscribed || cm.cost(gx, gy) >= cost::kInscribed);
    const double ref = referenceCost(cm, sy * 24 + sx, gy * 24 + gx, ps);
    for (bool astar : {true, false}) {
      PlannerSettings p2 = ps;
      p2.use_astar = astar;
      GlobalPlanner planner(p2);
      double wx, wy, vx, vy;
      cm.cellToWorld(sx, sy, &wx, &wy);
      cm.cellToWorld(gx, gy, &vx, &vy);
      const PlanResult r = planner.plan(cm, wx, wy, vx, vy, 0.0);
      if (!std::isfinite(ref)) {
        EXPECT_FALSE(r.ok);
        EXPECT_NE(r.error.find("unreachable"), std::string::npos);
        continue;
      }
      ASSERT_TRUE(r.ok) << r.error;
      EXPECT_NEAR(r.cost, ref, 1e-3 * ref + 1e-6) << "trial " << trial << (astar ? " A*" : " Dijkstra");
      EXPECT_NEAR(r.path[0], wx, 1e-9);
      EXPECT_NEAR(r.path[r.path.size() - 2], vx, 1e-9);
    }
  }
}

TEST(GlobalPlanner, BadGoalsGiveReasons) {
  OccupancyGrid g = room(100, 60, 0.05);
  for (int y = 0; y < 60; ++y) g.set(50, y, 100);  // a full wall: right half unreachable
  const Costmap cm(g, CostmapSettings{});
  GlobalPlanner planner;
  PlanResult r = planner.plan(cm, 1.0, 1.5, 40.0, 1.5);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("outside the map"), std::string::npos) << r.error;
  r = planner.plan(cm, 1.0, 1.5, 3.5, 1.5);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("unreachable"), std::string::npos) << r.error;
  r = planner.plan(cm, 1.0, 1.5, 2.51, 1.5, 0.1);  // in the wall, nothing free within 0.1 m
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("inside an obstacle"), std::string::npos) << r.error;
  r = planner.plan(cm, 1.0, 1.5, 2.51 - 0.3, 1.5, 0.5);  // in the inflation, tolerance helps
  EXPECT_TRUE(r.ok) << r.error;
  r = planner.plan(cm, std::nan(""), 1.5, 2.0, 1.5);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("not finite"), std::string::npos);
  PlannerSettings tiny;
  tiny.max_expansions = 10;
  GlobalPlanner impatient(tiny);
  r = impatient.plan(cm, 0.5, 0.5, 2.0, 2.5);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("timeout"), std::string::npos);
}

TEST(GlobalPlanner, LookAhead) {
  const std::vector<double> path = {0, 0, 1, 0, 2, 0, 2, 1, 2, 2};
  double x, y;
  lookAhead(path, 0.1, 0.2, 1.5, &x, &y);
  EXPECT_NEAR(x, 1.5, 1e-9);
  EXPECT_NEAR(y, 0.0, 1e-9);
  lookAhead(path, 1.9, 0.1, 1.5, &x, &y);  // nearest point (2, 0): 1.5 m on is (2, 1.5)
  EXPECT_NEAR(x, 2.0, 1e-9);
  EXPECT_NEAR(y, 1.5, 1e-9);
  lookAhead(path, 2.0, 1.8, 3.0, &x, &y);
  EXPECT_NEAR(y, 2.0, 1e-9);
}

TEST(Dwa, ReachesGoalsPastStaticObstacles) {
  auto g = std::make_shared<OccupancyGrid>(room(240, 160, 0.05));  // 12 x 8 m
  for (int y = 32; y < 110; ++y)
    for (int x = 90; x < 100; ++x) g->set(x, y, 100);  // a wall to go around (1.55 m gaps)
  for (int y = 90; y < 100; ++y)
    for (int x = 150; x < 170; ++x) g->set(x, y, 100);  // a box
  const Costmap global(*g, CostmapSettings{});
  GlobalPlanner planner;
  for (const auto& goal : {std::pair<double, double>{10.5, 2.0}, {10.5, 6.5}, {2.0, 6.5}}) {
    World world(g, WorldSettings{}, {}, 0, {Pose2D{1.5, 1.5, 0.0}}, 7);
    Costmap local(*g, 5.0, CostmapSettings{});
    // DWA's limits must be the robot's: the simulated Turtlebot accelerates at 1 m/s^2
    // and 3 rad/s^2, and the world steps at 10 Hz.
    DwaSettings ds;
    ds.acc_lim_x = world.settings().robot.acc_v;
    ds.acc_lim_theta = world.settings().robot.acc_w;
    ds.controller_frequency = 1.0 / world.settings().dt;
    DwaPlanner dwa(ds);
    const PlanResult plan = planner.plan(global, 1.5, 1.5, goal.first, goal.second);
    ASSERT_TRUE(plan.ok) << plan.error;
    dwa.setPlan(plan.path);
    bool reached = false;
    int collisions = 0;
    for (int k = 0; k < 600 && !reached; ++k) {
      const RobotState& st = world.robot(0);
      local.recentre(st.pose.x, st.pose.y);
      local.updateWithScan(st.pose, world.scans().data(), world.settings().lidar.geometry());
      const DwaResult r = dwa.computeVelocity(local, st.pose, st.v, st.w);
      if (getenv("RL2_DBG") && k % 25 == 0)
        std::printf("k=%d pose %.2f %.2f %.2f v %.2f cmd %.2f %.2f valid %d/%d cost-here %d %s\n", k, st.pose.x, st.pose.y,
                    st.pose.yaw, st.v, r.v, r.w, r.valid, r.evaluated, local.costAt(st.pose.x, st.pose.y), r.error.c_str());
      const double cmd[2] = {r.v, r.w};
      world.step(cmd);
      collisions += static_cast<int>(world.collisions().size());
      reached = std::hypot(world.robot(0).pose.x - goal.first, world.robot(0).pose.y - goal.second) < 0.15;
    }
    EXPECT_TRUE(reached) << "goal " << goal.first << "," << goal.second << " not reached, robot at "
                         << world.robot(0).pose.x << "," << world.robot(0).pose.y;
    EXPECT_EQ(collisions, 0);
  }
}

TEST(Dwa, CommandsStayWithinTheLimitsWhateverTheMeasuredVelocity) {
  // A noisy odometry twist can exceed the limits (the simulator's reached 1.44 m/s against a
  // 1.0 m/s robot): the sampled window must still lie inside them.
  auto g = std::make_shared<OccupancyGrid>(room(240, 160, 0.05));
  const Costmap global(*g, CostmapSettings{});
  Costmap local(*g, 5.0, CostmapSettings{});
  local.recentre(2.0, 4.0);
  GlobalPlanner planner;
  const PlanResult plan = planner.plan(global, 2.0, 4.0, 10.0, 4.0);
  ASSERT_TRUE(plan.ok) << plan.error;
  DwaSettings ds;
  ds.max_vel_x = 0.6;
  ds.acc_lim_x = 1.0;
  ds.acc_lim_theta = 3.0;
  ds.controller_frequency = 10.0;
  for (double v : {-0.5, 0.0, 0.59, 0.65, 0.8, 1.44, 3.0})
    for (double w : {-2.5, -1.05, 0.0, 1.05, 2.5}) {
      DwaPlanner dwa(ds);
      dwa.setPlan(plan.path);
      const DwaResult r = dwa.computeVelocity(local, Pose2D{2.0, 4.0, 0.0}, v, w);
      if (!r.ok) continue;
      EXPECT_LE(r.v, ds.max_vel_x + 1e-12) << "measured " << v << ", " << w;
      EXPECT_GE(r.v, ds.min_vel_x - 1e-12) << "measured " << v << ", " << w;
      EXPECT_LE(r.w, ds.max_vel_theta + 1e-12) << "measured " << v << ", " << w;
      EXPECT_GE(r.w, ds.min_vel_theta - 1e-12) << "measured " << v << ", " << w;
    }
}

TEST(Dwa, FootprintGrowsWithSpeed) {
  // A channel whose walls' cell centres lie 0.2 m from its centre line: the padded radius
  // (0.19 m) fits, the footprint scaled at 0.9-1.0 m/s (x 1.17-1.2) does not.
  OccupancyGrid g(240, 29, 0.05, Pose2D{}, OccupancyGrid::kFree);
  for (int x = 0; x < 240; ++x) g.set(x, 10, 100), g.set(x, 18, 100);
  const Costmap cm(g, CostmapSettings{});
  const double y = 14.5 * 0.05;
  ASSERT_LT(cm.costAt(1.0, y), cost::kInscribed);
  std::vector<double> path;
  for (double x = 1.0; x <= 11.0; x += 0.05) path.insert(path.end(), {x, y});
  DwaSettings ds;
  ds.max_vel_x = 1.0;
  ds.acc_lim_x = 1.0;
  ds.controller_frequency = 10.0;
  auto drive = [&](const DwaSettings& s, double v_now) {
    DwaPlanner dwa(s);
    dwa.setPlan(path);
    return dwa.computeVelocity(cm, Pose2D{1.0, y, 0.0}, v_now, 0.0);
  };
  const DwaResult slow = drive(ds, 0.3);
  ASSERT_TRUE(slow.ok) << slow.error;
  EXPECT_GT(slow.v, 0.2);
  const DwaResult fast = drive(ds, 1.0);
  EXPECT_FALSE(fast.ok) << "v " << fast.v;
  EXPECT_EQ(fast.valid, 0);
  DwaSettings unscaled = ds;
  unscaled.max_scaling_factor = 0.0;
  const DwaResult fast_unscaled = drive(unscaled, 1.0);
  ASSERT_TRUE(fast_unscaled.ok) << fast_unscaled.error;
  EXPECT_GT(fast_unscaled.v, 0.85);
}


TEST(Dwa, AnEscapeFromOneObstacleDoesNotRunIntoAnother) {
  // People walking beside the robot (a row of lethal cells 0.21 m from its centre) keep it
  // inside their padded inscribed band (0.23 m, the local window's padding); ahead on the
  // other side stands a pillar whose nearest cell centres lie 0.14 m beside the path, where
  // the robot's body would touch it. The two bands overlap and both cost 253: an escape may
  // leave the people's band but never lose clearance, so it must not follow the path through
  // the pillar's band into contact ("the cost does not rise" did).
  OccupancyGrid g = room(120, 80, 0.05);  // 6 x 4 m
  for (int x = 30; x < 49; ++x) g.set(x, 36, 100);  // the people: centres y 1.825, x 1.525-2.425
  for (int y = 43; y < 51; ++y)
    for (int x = 50; x < 54; ++x) g.set(x, y, 100);  // the pillar: centres x 2.525-2.675, y from 2.175
  CostmapSettings cs;
  cs.footprint_padding = 0.05;
  const Costmap cm(g, cs);
  const double y0 = 2.035;
  auto to_pillar = [&](double x, double y) {  // to the nearest pillar cell centre
    const double dx = std::max({0.0, 2.525 - x, x - 2.675}), dy = std::max({0.0, 2.175 - y, y - 2.525});
    return std::hypot(dx, dy);
  };
  Pose2D pose{2.025, y0, 0.0};
  ASSERT_EQ(cm.costAt(pose.x, pose.y), cost::kInscribed);
  std::vector<double> path;
  for (double x = 2.0; x <= 5.0; x += 0.05) path.insert(path.end(), {x, y0});
  const double contact = DiffDriveSettings{}.radius + 0.5 * cm.resolution();  // the World's
  DwaSettings ds;
  ds.acc_lim_x = 1.0;
  ds.acc_lim_theta = 3.0;
  ds.controller_frequency = 10.0;
  DwaPlanner dwa(ds);
  dwa.setPlan(path);
  double v = 0.6, w = 0.0, nearest = to_pillar(pose.x, pose.y);
  for (int k = 0; k < 60; ++k) {
    const DwaResult r = dwa.computeVelocity(cm, pose, v, w);
    v = r.v, w = r.w;
    for (int i = 0; i < 10; ++i) {
      pose.x += v * std::cos(pose.yaw) * 0.01;
      pose.y += v * std::sin(pose.yaw) * 0.01;
      pose.yaw += w * 0.01;
      nearest = std::min(nearest, to_pillar(pose.x, pose.y));
    }
  }
  EXPECT_GE(nearest, contact) << "the escape touched the pillar, robot at " << pose.x << ", " << pose.y;
}
