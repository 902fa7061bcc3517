// ORCA (rl2/orca.h): the linear program against a brute-force search over the speed disc (with
// room, the nearest allowed velocity; without, the least largest violation), the
// half-plane keeping a pair apart, and the crowd's ORCA model: agents swapping places across a
// circle never overlap and arrive; 100 people on crossing routes in open space never overlap and
// keep walking; people through a doorway never enter or cross a wall.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "rl2/crowd.h"
#include "rl2/orca.h"
#include "room_scene.h"

using namespace rl2;
using namespace rl2_test;

namespace {

bool inside(const std::vector<OrcaPlane>& planes, double vx, double vy, double slack = 0.0) {
  for (const OrcaPlane& p : planes)
    if ((vx - p.px) * p.nx + (vy - p.py) * p.ny < -slack - 1e-9) return false;
  return true;
}

}  // namespace

TEST(Orca, TheProgramFindsTheNearestAllowedVelocity) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int feasible = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double v_max = 1.5;
    std::vector<OrcaPlane> planes;
    const int n = 1 + trial % 5;
    for (int k = 0; k < n; ++k) {
      const double a = 3.14159 * u(rng);
      planes.push_back(OrcaPlane{0.8 * u(rng), 0.8 * u(rng), std::cos(a), std::sin(a)});
    }
    const double px = 1.2 * u(rng), py = 1.2 * u(rng);
    double vx, vy;
    const bool ok = orcaVelocity(planes, v_max, px, py, &vx, &vy);
    // reference: the nearest allowed point of a fine grid over the disc
    double best = 1e9, bx = 0, by = 0;
    const double h = 0.005;
    for (double x = -v_max; x <= v_max; x += h)
      for (double y = -v_max; y <= v_max; y += h)
        if (x * x + y * y <= v_max * v_max && inside(planes, x, y)) {
          const double d = std::hypot(x - px, y - py);
          if (d < best) best = d, bx = x, by = y;
        }
    if (best < 1e9) {
      ++feasible;
      ASSERT_TRUE(ok) << "trial " << trial;
      EXPECT_TRUE(inside(planes, vx, vy, 1e-6)) << "trial " << trial;
      EXPECT_LE(std::hypot(vx, vy), v_max + 1e-9);
      EXPECT_NEAR(std::hypot(vx - px, vy - py), best, 2 * h) << "trial " << trial << " grid best at " << bx << ", " << by;
    } else if (!ok) {
      EXPECT_LE(std::hypot(vx, vy), v_max + 1e-9);  // the least violation, still within the disc
    }
  }
  EXPECT_GT(feasible, 100);
}

TEST(Orca, WithNoRoomTheProgramViolatesTheSoftPlanesLeast) {
  // crowded programs (6-12 planes about the origin) that leave nothing; the first `hard` must hold.
  // Reference: over a fine grid of the disc, the least largest violation of the soft planes among
  // the points the hard ones allow (if they allow none: of every plane)
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int infeasible = 0, with_hard = 0;
  const double v_max = 1.2, h = 0.004;
  auto worstOf = [](const std::vector<OrcaPlane>& planes, size_t from, size_t to, double x, double y) {
    double w = -1e9;  // the largest violation of the planes [from, to)
    for (size_t k = from; k < to; ++k)
      w = std::max(w, -((x - planes[k].px) * planes[k].nx + (y - planes[k].py) * planes[k].ny));
    return w;
  };
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<OrcaPlane> planes;
    const int n = 6 + trial % 7;
    for (int k = 0; k < n; ++k) {  // planes facing outward from points near the origin: they conflict
      const double a = 3.14159 * u(rng), r = 0.3 + 0.5 * std::fabs(u(rng));
      planes.push_back(OrcaPlane{r * std::cos(a), r * std::sin(a), std::cos(a), std::sin(a)});
    }
    const size_t hard = trial % 3;  // 0, 1 or 2 hard planes first
    const double px = 0.8 * u(rng), py = 0.8 * u(rng);
    double vx, vy;
    std::vector<OrcaPlane> scratch;
    if (orcaVelocity(planes, v_max, px, py, &vx, &vy, hard, &scratch)) continue;
    ++infeasible;
    bool hard_room = false;
    double best = 1e9, best_all = 1e9;
    for (double x = -v_max; x <= v_max; x += h)
      for (double y = -v_max; y <= v_max; y += h) {
        if (x * x + y * y > v_max * v_max) continue;
        best_all = std::min(best_all, worstOf(planes, 0, planes.size(), x, y));
        if (worstOf(planes, 0, hard, x, y) <= 0.0) {
          hard_room = true;
          best = std::min(best, worstOf(planes, hard, planes.size(), x, y));
        }
      }
    EXPECT_LE(std::hypot(vx, vy), v_max + 1e-9) << "trial " << trial;
    if (hard_room) {
      if (hard > 0) ++with_hard;
      EXPECT_LE(worstOf(planes, 0, hard, vx, vy), 1e-6) << "trial " << trial;  // the hard planes hold
      EXPECT_NEAR(worstOf(planes, hard, planes.size(), vx, vy), best, 2 * h) << "trial " << trial;
    } else {
      EXPECT_NEAR(worstOf(planes, 0, planes.size(), vx, vy), best_all, 2 * h) << "trial " << trial;
    }
  }
  EXPECT_GT(infeasible, 100);
  EXPECT_GT(with_hard, 30);
}

TEST(Orca, APairWithinItsPlanesStaysApart) {
  // two discs walking straight at each other (slightly offset): each takes the velocity of its plane
  // nearest its preferred one; they pass without touching and keep going
  double ax = 0, ay = 0, bx = 6, by = 0.1, avx = 1, avy = 0, bvx = -1, bvy = 0;
  const double r = 0.5, dt = 0.1;
  double least = 1e9;
  for (int k = 0; k < 100; ++k) {
    const OrcaPlane pa = orcaPlane(bx - ax, by - ay, avx, avy, bvx, bvy, r, 2.0, dt, 0.5);
    const OrcaPlane pb = orcaPlane(ax - bx, ay - by, bvx, bvy, avx, avy, r, 2.0, dt, 0.5);
    double nax, nay, nbx, nby;
    ASSERT_TRUE(orcaVelocity({pa}, 1.3, 1.0, 0.0, &nax, &nay));
    ASSERT_TRUE(orcaVelocity({pb}, 1.3, -1.0, 0.0, &nbx, &nby));
    avx = nax, avy = nay, bvx = nbx, bvy = nby;
    ax += avx * dt, ay += avy * dt, bx += bvx * dt, by += bvy * dt;
    least = std::min(least, std::hypot(bx - ax, by - ay) - r);
  }
  EXPECT_GE(least, -1e-9);
  EXPECT_GT(ax, 6.0);  // passed each other
  EXPECT_LT(bx, 0.0);
}

TEST(Orca, CrowdSwapsAcrossACircleWithoutOverlap) {
  const RoomWorld w;
  CrowdSettings s;
  s.model = CrowdModel::kOrca;
  s.patience = 0.0;  // the give-way rule is the social force's standoff breaker: ORCA needs none here
  const int n = 16;
  std::vector<Flow> flows;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    Flow f;
    f.waypoints = {10 + 7 * std::cos(a), 10 + 7 * std::sin(a), 10 - 7 * std::cos(a), 10 - 7 * std::sin(a)};
    f.spread = 0.0;
    f.mode = FlowMode::kRespawn;  // one crossing each: the test follows the first
    flows.push_back(f);
  }
  Crowd crowd(w.df, w.caster, s, flows, 0, 1);
  std::vector<Pedestrian> people;
  for (int i = 0; i < n; ++i) {
    Pedestrian p;  // (a few centimetres off the exact circle: a perfectly symmetric start is a standoff)
    p.x = flows[i].waypoints[0] + 0.05 * std::sin(7.3 * i * i);
    p.y = flows[i].waypoints[1] + 0.05 * std::cos(3.1 * i * i * i);
    p.radius = 0.3;
    p.v0 = 1.2;
    p.flow = i;
    p.target = 1;
    people.push_back(p);
  }
  crowd.setPeople(people);
  double least = 1e9;
  std::vector<bool> arrived(n, false);
  for (int k = 0; k < 200; ++k) {  // 20 s: one crossing each (12 s at 1.2 m/s, then the respawn)
    crowd.step(0.1, nullptr, 0);
    const auto& q = crowd.pedestrians();
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j)
        least = std::min(least, std::hypot(q[i].x - q[j].x, q[i].y - q[j].y) - q[i].radius - q[j].radius);
      if (std::hypot(q[i].x - flows[i].waypoints[2], q[i].y - flows[i].waypoints[3]) < 1.0) arrived[i] = true;
    }
  }
  EXPECT_GE(least, 0.0) << "the least gap between two of them; fallbacks " << crowd.orcaFallbacks();
  for (int i = 0; i < n; ++i) EXPECT_TRUE(arrived[i]) << "agent " << i;
  EXPECT_EQ(crowdModelFrom("orca"), CrowdModel::kOrca);
  EXPECT_THROW(crowdModelFrom("boids"), std::invalid_argument);
}

namespace {

/// The least gap between two of the crowd's people [m].
double leastGap(const Crowd& crowd) {
  const auto& q = crowd.pedestrians();
  double least = 1e9;
  for (size_t i = 0; i < q.size(); ++i)
    for (size_t j = i + 1; j < q.size(); ++j)
      least = std::min(least, std::hypot(q[i].x - q[j].x, q[i].y - q[j].y) - q[i].radius - q[j].radius);
  return least;
}

}  // namespace

TEST(Orca, AHundredOnCrossingRoutesNeverOverlap) {
  const RoomWorld w;
  CrowdSettings s;
  s.model = CrowdModel::kOrca;
  std::vector<Flow> flows(2);  // two ping-pong routes crossing at the room's centre
  flows[0].waypoints = {2.0, 10.0, 18.0, 10.0};
  flows[1].waypoints = {10.0, 2.0, 10.0, 18.0};
  for (Flow& f : flows) f.spread = 2.0;
  Crowd crowd(w.df, w.caster, s, flows, 100, 3);
  ASSERT_EQ(crowd.pedestrians().size(), 100u);
  ASSERT_GE(leastGap(crowd), 0.0) << "placed overlapping";
  double least = 1e9, walked = 0.0;
  std::vector<double> x0, y0;
  for (const Pedestrian& p : crowd.pedestrians()) x0.push_back(p.x), y0.push_back(p.y);
  for (int k = 0; k < 600; ++k) {  // 60 s
    crowd.step(0.1, nullptr, 0);
    least = std::min(least, leastGap(crowd));
  }
  const auto& q = crowd.pedestrians();
  for (size_t i = 0; i < q.size(); ++i) walked += std::hypot(q[i].x - x0[i], q[i].y - y0[i]) > 1.0;
  EXPECT_GE(least, -1e-9) << "fallbacks " << crowd.orcaFallbacks() << ", shortened steps " << crowd.orcaShortened();
  EXPECT_GE(walked, 90) << "people more than 1 m from where they started after 60 s";
  double mean_speed = 0.0;
  for (const Pedestrian& p : q) mean_speed += std::hypot(p.vx, p.vy) / q.size();
  EXPECT_GT(mean_speed, 0.5) << "the crowd jammed";
}

TEST(Orca, PeopleThroughADoorwayNeverEnterOrCrossAWall) {
  // the room split at x = 10 m by a wall with a 2 m doorway (y 9-11 m); a ping-pong route through it
  auto g = std::make_shared<OccupancyGrid>(*room());
  for (int cy = 0; cy < 400; ++cy) {
    const double y = (cy + 0.5) * 0.05;
    if (y > 9.0 && y < 11.0) continue;
    for (int cx = 199; cx <= 201; ++cx) g->set(cx, cy, OccupancyGrid::kOccupied);
  }
  const DistanceField df(*g);
  const RayCaster caster(*g, 10.0);
  CrowdSettings s;
  s.model = CrowdModel::kOrca;
  Flow route;
  route.waypoints = {3.0, 10.0, 17.0, 10.0};
  route.spread = 2.0;
  Crowd crowd(df, caster, s, {route}, 30, 5);
  std::vector<double> side;
  for (const Pedestrian& p : crowd.pedestrians()) side.push_back(p.x < 10.0 ? -1 : 1);
  int through = 0;
  for (int k = 0; k < 900; ++k) {  // 90 s
    crowd.step(0.1, nullptr, 0);
    const auto& q = crowd.pedestrians();
    for (size_t i = 0; i < q.size(); ++i) {
      ASSERT_GT(df.at(q[i].x, q[i].y), 0.0) << "person " << i << " inside a wall at step " << k;
      const double now = q[i].x < 10.0 ? -1 : 1;
      if (now != side[i]) {  // changed sides: only through the doorway
        EXPECT_GT(q[i].y, 9.0) << "person " << i << " crossed the wall at step " << k;
        EXPECT_LT(q[i].y, 11.0) << "person " << i << " crossed the wall at step " << k;
        side[i] = now;
        ++through;
      }
    }
  }
  EXPECT_GE(through, 30) << "crossings of the doorway in 90 s";
}

TEST(Orca, PeopleWhoMindTheRobotNeverWalkIntoIt) {
  // a standing robot in the middle of two crossing streams of 60 people: nobody who minds it
  // (robot_weight > 0) walks into its body; people who ignore it (robot_weight 0) do
  const RoomWorld w;
  auto contacts = [&](double robot_weight) {
    CrowdSettings s;
    s.model = CrowdModel::kOrca;
    s.robot_weight = robot_weight;
    std::vector<Flow> flows(2);
    flows[0].waypoints = {2.0, 10.0, 18.0, 10.0};
    flows[1].waypoints = {10.0, 2.0, 10.0, 18.0};
    for (Flow& f : flows) f.spread = 1.5;
    const Agent robot{10.0, 10.0, 0.0, 0.0, 0.18};
    Crowd crowd(w.df, w.caster, s, flows, 60, 11, {robot});
    int touching = 0;
    for (int k = 0; k < 600; ++k) {
      crowd.step(0.1, &robot, 1);
      for (const Pedestrian& p : crowd.pedestrians())
        touching += std::hypot(p.x - robot.x, p.y - robot.y) < p.radius + robot.radius - 1e-9;
    }
    return touching;
  };
  EXPECT_EQ(contacts(1.0), 0);
  EXPECT_EQ(contacts(0.2), 0);
  EXPECT_GT(contacts(0.0), 0) << "people who ignore the robot walk through its place";
}
