#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "rl2/crowd_prediction.h"
#include "rl2/people_tracker.h"
#include "room_scene.h"

using namespace rl2;
using namespace rl2_test;

TEST(CrowdPrediction, TrackedPeopleWalkOnAsTheyWereWalking) {
  const RoomWorld w;
  CrowdSettings s;
  // far apart and from the walls: no forces but the drive, which is balanced (v0 = |v|)
  Crowd crowd(w.df, w.caster, s, {person(5, 5, 0.8, 0.6), person(15, 15, 0, 0)});
  for (int k = 0; k < 20; ++k) crowd.step(0.1, nullptr, 0);
  EXPECT_NEAR(crowd.pedestrians()[0].x, 5 + 0.8 * 2.0, 1e-9);
  EXPECT_NEAR(crowd.pedestrians()[0].y, 5 + 0.6 * 2.0, 1e-9);
  EXPECT_NEAR(crowd.pedestrians()[1].x, 15, 1e-12);  // standing still stays
  EXPECT_NEAR(crowd.pedestrians()[1].y, 15, 1e-12);
  // two people walking into each other turn aside (the social force acts on tracked people too)
  Crowd pair(w.df, w.caster, s, {person(9, 10, 1.0, 0.0), person(11, 10.05, -1.0, 0.0)});
  for (int k = 0; k < 20; ++k) pair.step(0.1, nullptr, 0);
  const auto& q = pair.pedestrians();
  EXPECT_GT(std::hypot(q[0].x - q[1].x, q[0].y - q[1].y), q[0].radius + q[1].radius);
  EXPECT_GT(std::abs(q[0].y - 10.0), 0.1);
  // a given intent: standing now, wants to walk north at 1 m/s: relaxes toward it (tau)
  Pedestrian turner = person(5, 15, 0.0, 0.0);
  turner.hx = 0.0;
  turner.hy = 2.0;  // any length: the direction counts
  turner.v0 = 1.0;
  Crowd intent(w.df, w.caster, s, {turner});
  for (int k = 0; k < 30; ++k) intent.step(0.1, nullptr, 0);
  EXPECT_NEAR(intent.pedestrians()[0].vy, 1.0, 0.01);  // 1 - (1 - dt / tau)^30 of the way
  EXPECT_NEAR(intent.pedestrians()[0].vx, 0.0, 1e-12);
  EXPECT_THROW(Crowd(w.df, w.caster, s, {person(NAN, 1, 0, 0)}), std::invalid_argument);
  EXPECT_THROW(Crowd(w.df, w.caster, s, {person(1, 1, 0, 0, 0.0)}), std::invalid_argument);
}

TEST(CrowdPrediction, InertPeopleGiveTheGeometricGap) {
  // with people who ignore the robot and each other (and nothing near the walls) the
  // predicted gap is plain geometry: robot at speed on a straight line, people at constant velocity
  CrowdSettings s;
  s.robot_weight = 0.0;
  s.ped_strength = 0.0;
  DiffDriveSettings robot;
  const double dt = 0.1;
  CrowdPredictor pred(room(), s, robot, dt);
  RobotState st;
  st.pose = Pose2D{5.0, 10.0, 0.0};
  st.v = 0.5;  // already at the commanded speed: no acceleration phase
  const std::vector<Pedestrian> people = {person(9.0, 12.0, 0.0, -0.8), person(6.0, 16.0, 0.3, 0.0)};
  const int steps = 20;
  std::vector<double> cmds;
  for (int k = 0; k < steps; ++k) cmds.insert(cmds.end(), {0.5, 0.0});
  std::vector<double> clear(steps), poses(steps * 3);
  pred.predict(st, people, cmds.data(), 1, steps, clear.data(), poses.data());
  for (int k = 0; k < steps; ++k) {
    const double t = (k + 1) * dt, x = 5.0 + 0.5 * t;
    EXPECT_NEAR(poses[3 * k], x, 1e-9);
    double ref = 1e9;
    for (const Pedestrian& p : people)
      ref = std::min(ref, std::hypot(p.x + p.vx * t - x, p.y + p.vy * t - 10.0) - p.radius - robot.radius);
    ref = std::min(ref, 10.0 - 0.05 - 0.025 - robot.radius);  // the nearest wall face (y = 0.05 or 19.95)
    EXPECT_NEAR(clear[k], ref, 1e-6) << "step " << k;
  }
  EXPECT_GT(*std::min_element(clear.begin(), clear.end()), 0.0);  // nobody comes that close
  // someone standing on the robot's line: contact is predicted, and the robot is held there
  const std::vector<Pedestrian> blocker = {person(6.0, 10.0, 0.0, 0.0)};
  pred.predict(st, blocker, cmds.data(), 1, steps, clear.data(), poses.data());
  EXPECT_LE(*std::min_element(clear.begin(), clear.end()), 0.0);
  EXPECT_LT(poses[3 * (steps - 1)], 6.0 - 0.25 - robot.radius + 0.06);  // stopped at the contact
  EXPECT_THROW(pred.predict(RobotState{Pose2D{NAN, 0, 0}}, people, cmds.data(), 1, steps, clear.data()),
               std::invalid_argument);
  EXPECT_THROW(CrowdPredictor(room(), s, robot, 0.0), std::invalid_argument);
}

TEST(CrowdPrediction, PushedMarksOnlyTheContactsTheRobotsOwnMoveMakes) {
  // people who ignore the robot (robot_weight 0) and each other: the robot driving at someone
  // standing pushes (its move into contact, refused); the robot standing while someone walks
  // into it does not, though the gap is as negative; nor does backing out of an overlap
  CrowdSettings s;
  s.robot_weight = 0.0;
  s.ped_strength = 0.0;
  const DiffDriveSettings robot;
  CrowdPredictor pred(room(), s, robot, 0.1);
  const int steps = 15;
  RobotState st;
  st.pose = Pose2D{5.0, 10.0, 0.0};
  st.v = 0.5;
  std::vector<double> drive, stand, back;
  for (int k = 0; k < steps; ++k) {
    drive.insert(drive.end(), {0.5, 0.0});
    stand.insert(stand.end(), {0.0, 0.0});
    back.insert(back.end(), {-0.2, 0.0});
  }
  std::vector<double> clear(steps);
  std::vector<unsigned char> pushed(steps, 7);
  // someone standing 0.8 m ahead: the robot (radius 0.18) reaches them (radius 0.25) at 0.37 m driven
  pred.predict(st, {person(5.8, 10.0, 0.0, 0.0)}, drive.data(), 1, steps, clear.data(), nullptr, pushed.data());
  int first = -1;
  for (int k = 0; k < steps; ++k) {
    EXPECT_TRUE(pushed[k] == 0 || pushed[k] == 1) << "step " << k;
    if (pushed[k] && first < 0) first = k;
    if (pushed[k]) EXPECT_LE(clear[k], 0.0) << "a push is a contact, step " << k;
  }
  ASSERT_GE(first, 0) << "driving into a standing person pushes";
  EXPECT_GT(clear[first - 1], 0.0) << "the first push is the first contact";
  // standing (braked from 0.5 m/s, 0.125 m) while a walker comes at 1 m/s from 1.2 m ahead
  const std::vector<Pedestrian> walker = {person(6.2, 10.0, -1.0, 0.0)};
  pred.predict(st, walker, stand.data(), 1, steps, clear.data(), nullptr, pushed.data());
  EXPECT_LE(*std::min_element(clear.begin(), clear.end()), 0.0) << "the walker reaches the robot";
  EXPECT_EQ(std::count(pushed.begin(), pushed.end(), 1), 0) << "but the robot did not move into them";
  // driving at the same walker: the robot's own moves into them count
  pred.predict(st, walker, drive.data(), 1, steps, clear.data(), nullptr, pushed.data());
  EXPECT_GT(std::count(pushed.begin(), pushed.end(), 1), 0);
  // inside someone's body and backing out of it: no push
  RobotState inside = st;
  inside.v = 0.0;
  pred.predict(inside, {person(5.3, 10.0, 0.0, 0.0)}, back.data(), 1, steps, clear.data(), nullptr, pushed.data());
  EXPECT_LE(clear[0], 0.0);
  EXPECT_EQ(std::count(pushed.begin(), pushed.end(), 1), 0);
}

TEST(CrowdPrediction, SharedStepsForPeopleWhoIgnoreTheRobotGiveTheSameFigures) {
  // robot_weight 0 (the shield's default): the people's steps are computed once for all the
  // candidates, each on its own crowd copy only from when it touches someone. Against the
  // copy per candidate throughout (forced by a second agent beyond every cutoff, which adds
  // exact zeros), bit for bit, in a crowd where some candidates run into people.
  const RoomWorld w;
  CrowdSettings s;
  s.robot_weight = 0.0;
  std::vector<Pedestrian> people;
  for (int i = 0; i < 12; ++i) people.push_back(person(6.0 + 0.7 * (i % 4), 8.5 + 1.1 * (i / 4), -0.6 + 0.1 * i, 0.05 * (i % 3) - 0.05));
  Crowd base(w.df, w.caster, s, people);
  const DiffDriveSettings robot;
  RobotState st;
  st.pose = Pose2D{4.8, 9.6, 0.0};
  st.v = 0.6;
  const int steps = 10, n = 15;
  std::vector<double> cmds;
  for (int c = 0; c < n; ++c)
    for (int k = 0; k < steps; ++k) cmds.insert(cmds.end(), {0.1 * (c % 5) + 0.4, -1.0 + 0.5 * (c / 5) + 0.05 * k});
  std::vector<double> fast(n * steps), slow(n * steps), fast_poses(n * steps * 3), slow_poses(n * steps * 3);
  rolloutClearance(base, w.df, robot, 0.1, st, std::vector<Agent>(1), 0, cmds.data(), n, steps, fast.data(),
                   fast_poses.data());
  rolloutClearance(base, w.df, robot, 0.1, st, {Agent{}, Agent{1.0, 1.0, 0.0, 0.0, 0.2}}, 0, cmds.data(), n, steps,
                   slow.data(), slow_poses.data());
  int touching = 0;
  for (int c = 0; c < n; ++c) touching += *std::min_element(&slow[c * steps], &slow[c * steps] + steps) <= 0.0;
  ASSERT_GT(touching, 2) << touching;  // the copy-on-touch path is exercised
  ASSERT_LT(touching, n) << touching;  // and the shared one
  for (int i = 0; i < n * steps; ++i) EXPECT_EQ(fast[i], slow[i]) << "candidate " << i / steps << " step " << i % steps;
  EXPECT_EQ(fast_poses, slow_poses);
}

TEST(CrowdPrediction, PeopleAloneAsTheCrowdWouldWalkThem) {
  // predictPeople: no robot among them; each step is the crowd's own (reference: a Crowd of
  // the same people stepped by hand), a lone walker far from all goes on at constant velocity
  const RoomWorld w;
  CrowdSettings s;
  const double dt = 0.1;
  CrowdPredictor pred(room(), s, DiffDriveSettings{}, dt);
  const std::vector<Pedestrian> people = {person(9, 10, 1.0, 0.0), person(11, 10.05, -1.0, 0.0), person(4, 4, 0.3, 0.5)};
  const int steps = 25;
  std::vector<double> got(static_cast<size_t>(steps) * people.size() * 2);
  pred.predictPeople(people, steps, got.data());
  Crowd ref(w.df, w.caster, s, people);
  for (int k = 0; k < steps; ++k) {
    ref.step(dt, nullptr, 0);
    for (size_t i = 0; i < people.size(); ++i) {
      EXPECT_NEAR(got[(k * people.size() + i) * 2], ref.pedestrians()[i].x, 1e-12) << k << " " << i;
      EXPECT_NEAR(got[(k * people.size() + i) * 2 + 1], ref.pedestrians()[i].y, 1e-12) << k << " " << i;
    }
  }
  const size_t last = (steps - 1) * people.size() * 2;
  EXPECT_NEAR(got[last + 4], 4 + 0.3 * steps * dt, 1e-9);
  EXPECT_NEAR(got[last + 5], 4 + 0.5 * steps * dt, 1e-9);
  EXPECT_GT(std::abs(got[last + 1] - 10.0), 0.1);  // the pair walking into each other turned aside
  // without people_interact each walks on at constant velocity among the others (the pair too)
  CrowdSettings alone = s;
  alone.people_interact = false;
  CrowdPredictor cv(room(), alone, DiffDriveSettings{}, dt);
  cv.predictPeople(people, steps, got.data());
  for (size_t i = 0; i < people.size(); ++i) {
    EXPECT_NEAR(got[last + 2 * i], people[i].x + people[i].vx * steps * dt, 1e-9) << i;
    EXPECT_NEAR(got[last + 2 * i + 1], people[i].y + people[i].vy * steps * dt, 1e-9) << i;
  }
  EXPECT_THROW(pred.predictPeople(people, 0, got.data()), std::invalid_argument);
  EXPECT_THROW(pred.predictPeople({person(NAN, 1, 0, 0)}, 1, got.data()), std::invalid_argument);
}

TEST(PeopleTracker, TracksWalkersFromScans) {
  auto g = room();
  PeopleTracker tracker(g);
  const double range_max = 8.0;
  const int beams = 360;
  const Pose2D robot{10.0, 10.0, 0.3};
  std::vector<Pedestrian> people = {person(12.0, 11.0, -0.6, 0.4, 0.25), person(7.0, 8.0, 0.9, 0.0, 0.3)};
  for (int k = 0; k < 15; ++k) {
    const double t = 0.1 * k;
    std::vector<Pedestrian> now = people;
    for (auto& p : now) {
      p.x += p.vx * t;
      p.y += p.vy * t;
    }
    const auto scan = scanOf(robot.x, robot.y, robot.yaw, now, beams, range_max);
    tracker.update(t, robot, scan.data(), scan.size(), -kPi + kPi / beams, 2 * kPi / beams, 0.1, range_max);
    EXPECT_EQ(tracker.detections().size(), 4u) << "scan " << k;  // the walls are the map's: not people
  }
  const auto out = tracker.people(1.4);
  ASSERT_EQ(out.size(), 2u);
  for (const Pedestrian& p : people) {
    const double x = p.x + p.vx * 1.4, y = p.y + p.vy * 1.4;
    const Pedestrian* best = &out[0];
    for (const auto& q : out)
      if (std::hypot(q.x - x, q.y - y) < std::hypot(best->x - x, best->y - y)) best = &q;
    EXPECT_LT(std::hypot(best->x - x, best->y - y), 0.06);        // centre, not the near surface
    EXPECT_LT(std::hypot(best->vx - p.vx, best->vy - p.vy), 0.1);  // velocity from the filter
  }
  // nothing but walls: the tracks coast for `coast` seconds, then go
  const auto empty = scanOf(robot.x, robot.y, robot.yaw, {}, beams, range_max);
  tracker.update(1.5, robot, empty.data(), empty.size(), -kPi + kPi / beams, 2 * kPi / beams, 0.1, range_max);
  EXPECT_EQ(tracker.tracks().size(), 2u);
  tracker.update(2.1, robot, empty.data(), empty.size(), -kPi + kPi / beams, 2 * kPi / beams, 0.1, range_max);
  EXPECT_TRUE(tracker.tracks().empty());
  EXPECT_THROW(tracker.update(1.0, robot, empty.data(), empty.size(), 0, 0.01, 0.1, 8), std::invalid_argument);
  EXPECT_THROW(tracker.update(3.0, Pose2D{NAN, 0, 0}, empty.data(), empty.size(), 0, 0.01, 0.1, 8),
               std::invalid_argument);
  PeopleTrackerSettings bad;
  bad.alpha = 0.0;
  EXPECT_THROW(PeopleTracker(g, bad), std::invalid_argument);
}

namespace {
/// One route across the room, west (3, 10) <-> east (17, 10), ping-pong.
Flow eastWest() {
  Flow f;
  f.waypoints = {3.0, 10.0, 17.0, 10.0};
  f.spread = 0.5;
  f.mode = FlowMode::kPingPong;
  f.name = "east_west";
  return f;
}
}  // namespace

TEST(PeopleTracker, AlignsAnOffEstimateToTheMapSoWallsAreNotPeople) {
  // the scan is taken from the true pose, the tracker is told a pose 6 / 4 cm and 1.7 degrees
  // off (a localizer's error): the walls' end points miss the map by up to ~0.2 m at 7 m
  const double range_max = 8.0;
  const int beams = 360;
  const Pose2D truth{4.0, 5.0, 0.4}, told{4.06, 4.96, 0.43};
  const std::vector<Pedestrian> people = {person(7.0, 7.0, 0.0, 0.0, 0.25)};
  const auto scan = scanOf(truth.x, truth.y, truth.yaw, people, beams, range_max);
  PeopleTrackerSettings off;
  off.align_iterations = 0;
  PeopleTracker aligned(room()), unaligned(room(), off);
  for (PeopleTracker* t : {&aligned, &unaligned}) {
    t->update(0.0, told, scan.data(), scan.size(), -kPi + kPi / beams, 2 * kPi / beams, 0.1, range_max);
  }
  EXPECT_GT(unaligned.detections().size(), 2u);  // without the alignment: wall pieces as people
  ASSERT_EQ(aligned.detections().size(), 2u);    // with it: the one person
  EXPECT_NEAR(aligned.detections()[0], 7.0, 0.1);
  EXPECT_NEAR(aligned.detections()[1], 7.0, 0.1);
  const Pose2D& p = aligned.alignedPose();
  EXPECT_NEAR(p.x, truth.x, 0.03);
  EXPECT_NEAR(p.y, truth.y, 0.03);
  EXPECT_NEAR(p.yaw, truth.yaw, 0.006);
  EXPECT_EQ(unaligned.alignedPose().x, told.x);  // off: the estimate as told
  // an exact estimate stays within a cell's quarter (the walls' faces fit it best)
  PeopleTracker exact(room());
  exact.update(0.0, truth, scan.data(), scan.size(), -kPi + kPi / beams, 2 * kPi / beams, 0.1, range_max);
  EXPECT_NEAR(exact.alignedPose().x, truth.x, 0.0125);
  EXPECT_NEAR(exact.alignedPose().y, truth.y, 0.0125);
  EXPECT_NEAR(exact.alignedPose().yaw, truth.yaw, 0.0025);
  PeopleTrackerSettings bad;
  bad.align_iterations = -1;
  EXPECT_THROW(PeopleTracker(room(), bad), std::invalid_argument);
}

TEST(CrowdPrediction, LikeliestRouteFollowsTheHeading) {
  const RoomWorld w;
  const Crowd routes(w.df, w.caster, CrowdSettings{}, {eastWest()}, 0, 0);
  int flow = -1, target = -1, direction = 0;
  // heading east, a little north: toward the east waypoint, on forward (the field's directions
  // come in steps of about 27 degrees: cosines of 0.79 and up are a match)
  EXPECT_GT(routes.likeliestRoute(10, 10.5, std::cos(0.2), std::sin(0.2), &flow, &target, &direction), 0.75);
  EXPECT_EQ(flow, 0);
  EXPECT_EQ(target, 1);
  EXPECT_EQ(direction, 1);
  // heading west: toward the first waypoint, on back the way it came
  EXPECT_GT(routes.likeliestRoute(10, 9.5, -1, 0, &flow, &target, &direction), 0.75);
  EXPECT_EQ(target, 0);
  EXPECT_EQ(direction, -1);
  // north of the route heading north: away from both waypoints
  EXPECT_LT(routes.likeliestRoute(10, 12, 0, 1, &flow, &target, &direction), 0.0);
  // no flows: nothing to match, outputs untouched
  const Crowd none(w.df, w.caster, CrowdSettings{}, {}, 0, 0);
  flow = 7;
  EXPECT_EQ(none.likeliestRoute(10, 10, 1, 0, &flow, &target, &direction), -2.0);
  EXPECT_EQ(flow, 7);
}

TEST(CrowdPrediction, SetPeopleOnARouteWalksIt) {
  const RoomWorld w;
  Crowd crowd(w.df, w.caster, CrowdSettings{}, {eastWest()}, 0, 0);
  Pedestrian p = person(5, 12, 0, 0);  // standing, north of the route, heading for the east waypoint
  p.flow = 0;
  p.target = 1;
  p.direction = 1;
  p.v0 = 1.0;
  crowd.setPeople({p});
  for (int k = 0; k < 30; ++k) crowd.step(0.1, nullptr, 0);
  const Pedestrian& q = crowd.pedestrians()[0];
  // 3 s toward (17, 10): well under way, east and toward the route's line
  EXPECT_GT(q.x, 6.5);
  EXPECT_LT(q.y, 12.0);
  EXPECT_GT(std::hypot(q.vx, q.vy), 0.8);
  // bad routes are refused with the reason
  Pedestrian bad = p;
  bad.flow = 1;
  EXPECT_THROW(crowd.setPeople({bad}), std::invalid_argument);
  bad = p;
  bad.target = 2;
  EXPECT_THROW(crowd.setPeople({bad}), std::invalid_argument);
  bad = p;
  bad.v0 = 0.0;
  EXPECT_THROW(crowd.setPeople({bad}), std::invalid_argument);
  bad = p;
  bad.direction = 0;
  EXPECT_THROW(crowd.setPeople({bad}), std::invalid_argument);
}

TEST(CrowdPrediction, RoutePriorGuessesIntentFromTheMapsRoutes) {
  auto g = room();
  CrowdPredictor pred(g, CrowdSettings{}, DiffDriveSettings{}, 0.1);
  const std::vector<Pedestrian> people = {
      person(6, 10, 0.5, 0.05),  // slowed down, along the route eastward
      person(10, 12, 0.0, 0.6),  // walking north, away from both ends of the route
      person(8, 14, 0.1, 0.0),   // almost standing
  };
  // without routes nobody has a route
  for (const Pedestrian& p : pred.withIntent(people)) EXPECT_EQ(p.flow, Pedestrian::kNoFlow);
  RoutePrior prior;
  pred.setRoutes({eastWest()}, prior);
  const auto guessed = pred.withIntent(people);
  ASSERT_EQ(guessed.size(), 3u);
  EXPECT_EQ(guessed[0].flow, 0);
  EXPECT_EQ(guessed[0].target, 1);
  EXPECT_DOUBLE_EQ(guessed[0].v0, prior.preferred_speed);  // speeds up to what people want
  EXPECT_EQ(guessed[1].flow, Pedestrian::kNoFlow);          // off every route's direction
  EXPECT_EQ(guessed[2].flow, Pedestrian::kNoFlow);          // below min_speed
  // a caller's own intent stands
  std::vector<Pedestrian> own = people;
  own[0].hx = 0.0;
  own[0].hy = 1.0;
  own[0].v0 = 0.9;
  EXPECT_EQ(pred.withIntent(own)[0].flow, Pedestrian::kNoFlow);

  // the guess changes the prediction: the slowed walker speeds up east, so after 2 s a robot
  // standing 2.3 m ahead of it on the route is reached only under the prior
  std::vector<double> cmds(2 * 20, 0.0);
  std::vector<double> with(20), without(20);
  const RobotState st{Pose2D{8.3, 10.05, 0.0}};
  pred.predict(st, {people[0]}, cmds.data(), 1, 20, with.data());
  CrowdPredictor plain(g, CrowdSettings{}, DiffDriveSettings{}, 0.1);
  plain.predict(st, {people[0]}, cmds.data(), 1, 20, without.data());
  EXPECT_LT(*std::min_element(with.begin(), with.end()), *std::min_element(without.begin(), without.end()) - 0.1);

  RoutePrior badp;
  badp.max_angle = -1;
  EXPECT_THROW(pred.setRoutes({eastWest()}, badp), std::invalid_argument);
  Flow broken = eastWest();
  broken.waypoints = {3.0, 10.0};
  EXPECT_THROW(pred.setRoutes({broken}, prior), std::invalid_argument);
  pred.setRoutes({}, prior);  // no routes again
  EXPECT_EQ(pred.withIntent(people)[0].flow, Pedestrian::kNoFlow);
}

namespace {
/// The near-side points of circles (cx, cy, r) seen from the origin by beams 1 degree apart
/// (the nearest circle per beam), in beam order, with range noise of `sigma` (deterministic).
void arcPoints(const std::vector<std::array<double, 3>>& circles, double sigma, std::vector<double>* px,
               std::vector<double>* py) {
  for (int b = -90; b <= 90; ++b) {
    const double a = b * kPi / 180.0, ux = std::cos(a), uy = std::sin(a);
    double best = INFINITY;
    for (const auto& c : circles) {  // ray-circle intersection: t^2 - 2 t (u.c) + |c|^2 - r^2 = 0
      const double uc = ux * c[0] + uy * c[1], disc = uc * uc - (c[0] * c[0] + c[1] * c[1] - c[2] * c[2]);
      if (disc >= 0.0) best = std::min(best, uc - std::sqrt(disc));
    }
    if (!std::isfinite(best)) continue;
    const double r = best + sigma * std::sin(12.9898 * b);  // bounded pseudo-noise
    px->push_back(r * ux);
    py->push_back(r * uy);
  }
}
}  // namespace

TEST(PeopleTracker, FitBodiesSeparatesPeopleShoulderToShoulder) {
  // two bodies touching side by side 2.5 m away: one segment of points, cut where one arc
  // ends and the other begins; each run's circle is its body
  std::vector<double> px, py;
  arcPoints({{{2.5, -0.26, 0.25}, {2.5, 0.26, 0.25}}}, 0.0, &px, &py);
  auto c = fitBodies(px, py, 0.0, 0.0, 0.25, 0.75, 16.0, 0.05, 2);
  ASSERT_EQ(c.size(), 4u);
  if (c[1] > c[3]) std::swap(c[0], c[2]), std::swap(c[1], c[3]);
  EXPECT_NEAR(c[0], 2.5, 0.02);
  EXPECT_NEAR(c[1], -0.26, 0.02);
  EXPECT_NEAR(c[2], 2.5, 0.02);
  EXPECT_NEAR(c[3], 0.26, 0.02);
  // one body, with noise at the lidar's sigma and a radius off the assumed one: one centre
  px.clear();
  py.clear();
  arcPoints({{{1.5, 0.3, 0.3}}}, 0.05, &px, &py);
  c = fitBodies(px, py, 0.0, 0.0, 0.25, 0.75, 16.0, 0.05, 2);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(c[0], 1.5, 0.08);
  EXPECT_NEAR(c[1], 0.3, 0.05);
  // a single point is below min_points: nothing; no points: nothing
  EXPECT_TRUE(fitBodies({3.0}, {0.0}, 0.0, 0.0, 0.25, 0.75, 16.0, 0.05, 2).empty());
  EXPECT_TRUE(fitBodies({}, {}, 0.0, 0.0, 0.25, 0.75, 16.0, 0.05, 2).empty());
  EXPECT_THROW(fitBodies({3.0, 3.1}, {0.0}, 0.0, 0.0, 0.25, 0.75, 16.0, 0.05, 2), std::invalid_argument);
  PeopleTrackerSettings bad;
  bad.body_span = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}
