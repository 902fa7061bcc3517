// Doorways in the crowd model (rl2/crowd.h): a person at rest in front of a 1 m doorway can
// walk through it (the wall force's range), and two groups meeting in one get through in
// turn (the give-way rule, CrowdSettings::patience); under the plain social force they push
// against each other for good.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "rl2/crowd.h"
#include "room_scene.h"

using namespace rl2;
using namespace rl2_test;

namespace {

/// The 20 m x 20 m room split by a 0.15 m wall at x = 10 m with a 1 m doorway at y 9.5-10.5 m.
std::shared_ptr<const OccupancyGrid> splitRoom() {
  auto g = std::make_shared<OccupancyGrid>(*room());
  for (int cy = 0; cy < 400; ++cy) {
    const double y = (cy + 0.5) * 0.05;
    if (y > 9.5 && y < 10.5) continue;
    for (int cx = 199; cx <= 201; ++cx) g->set(cx, cy, OccupancyGrid::kOccupied);
  }
  return g;
}

struct SplitRoom {
  std::shared_ptr<const OccupancyGrid> grid = splitRoom();
  DistanceField df{*grid};
  RayCaster caster{*grid, 10.0};
  Flow route;  // one ping-pong route through the door
  SplitRoom() {
    route.waypoints = {4.0, 10.0, 16.0, 10.0};
    route.spread = 1.0;
  }
};

Pedestrian walker(double x, double y, bool eastward) {
  Pedestrian p = person(x, y, 0.0, 0.0, 0.25);
  p.flow = 0;
  p.target = eastward ? 1 : 0;
  p.direction = eastward ? 1 : -1;
  p.v0 = 1.2;
  return p;
}

/// `per_side` people west of the door walking east and as many east of it walking west, two
/// abreast (not mirror images of each other: a perfectly symmetric pair jams a door on its
/// own); how many of them spend at least 1 s on the other side of the wall within `seconds`.
int crossings(const CrowdSettings& s, double seconds, int per_side) {
  const SplitRoom w;
  Crowd crowd(w.df, w.caster, s, {w.route}, 0, 0);
  std::vector<Pedestrian> people;
  for (int k = 0; k < per_side; ++k) {
    for (int side : {-1, 1}) {
      people.push_back(walker(10.0 + side * (1.0 + 0.7 * (k / 2)), 9.45 + 0.8 * (k % 2) + 0.07 * k + 0.03 * side,
                              side < 0));
    }
  }
  crowd.setPeople(people);
  std::vector<double> across(people.size(), 0.0);
  const double dt = 0.1;
  for (int step = 0; step < static_cast<int>(seconds / dt); ++step) {
    crowd.step(dt, nullptr, 0);
    for (size_t i = 0; i < people.size(); ++i) {
      const double x = crowd.pedestrians()[i].x;
      if (i % 2 == 0 ? x > 10.5 : x < 9.5) across[i] += dt;  // even: started west
    }
  }
  int made_it = 0;
  for (double t : across) made_it += t >= 1.0;
  return made_it;
}

}  // namespace

TEST(CrowdDoorway, APersonAtRestWalksThroughADoorway) {
  // standing just outside the doorway, wanting to go through: within 5 s it is through
  auto through = [](double wall_range) {
    const SplitRoom w;
    CrowdSettings s;
    s.wall_range = wall_range;
    Crowd crowd(w.df, w.caster, s, {w.route}, 0, 0);
    crowd.setPeople({walker(10.35, 10.0, false)});
    for (int step = 0; step < 50; ++step) crowd.step(0.1, nullptr, 0);
    return crowd.pedestrians()[0].x < 9.5;
  };
  EXPECT_TRUE(through(CrowdSettings{}.wall_range));
  // the range before (0.2 m): the door posts push it back as hard as it pulls
  EXPECT_FALSE(through(0.2));
}

TEST(CrowdDoorway, GroupsMeetingInADoorwayGetThroughInTurn) {
  CrowdSettings s;
  ASSERT_GT(s.patience, 0.0);  // on by default
  CrowdSettings plain = s;     // the plain social force
  plain.patience = 0.0;
  for (int per_side : {1, 3}) {
    EXPECT_EQ(crossings(s, 30.0, per_side), 2 * per_side) << per_side;
    EXPECT_EQ(crossings(plain, 300.0, per_side), 0) << per_side;  // a standoff for good
  }
  EXPECT_EQ(crossings(s, 300.0, 6), 12);
  EXPECT_GE(crossings(s, 90.0, 6), 10);
  EXPECT_EQ(crossings(plain, 300.0, 6), 0);
}

TEST(CrowdDoorway, WalkersInTheOpenNeverGiveWay) {
  // one walker with room to walk is never blocked, so it never turns back
  const RoomWorld w;
  Flow f;
  f.waypoints = {3.0, 10.0, 17.0, 10.0};
  f.spread = 0.5;
  Crowd crowd(w.df, w.caster, CrowdSettings{}, {f}, 0, 0);
  Pedestrian p = walker(4.0, 10.0, true);
  p.vx = 1.2;  // under way at its preferred speed
  crowd.setPeople({p});
  double last_x = 4.0;
  for (int step = 0; step < 80; ++step) {
    crowd.step(0.1, nullptr, 0);
    EXPECT_GE(crowd.pedestrians()[0].x, last_x) << "step " << step;
    EXPECT_EQ(crowd.pedestrians()[0].giving_way, 0.0);
    last_x = crowd.pedestrians()[0].x;
  }
}

TEST(CrowdDoorway, GiveWaySettingsAreChecked) {
  for (auto bad : {+[](CrowdSettings& s) { s.patience = -1.0; }, +[](CrowdSettings& s) { s.patience_spread = 1.0; },
                   +[](CrowdSettings& s) { s.stuck_speed = -0.1; }, +[](CrowdSettings& s) { s.give_way_time = -1.0; },
                   +[](CrowdSettings& s) { s.give_way_speed = 1.5; }, +[](CrowdSettings& s) { s.give_way_reach = -0.1; }}) {
    CrowdSettings s;
    bad(s);
    EXPECT_THROW(s.validate(), std::invalid_argument);
  }
}
