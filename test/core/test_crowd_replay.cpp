// Recorded people in the World (rl2/crowd_replay.h): replayed exactly (reference: the track's
// own linear interpolation, written out here), entering and leaving at their first and last
// times, waiting for a free spot next to a robot; reactive people walk around a robot standing
// on their path and back onto it.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "rl2/world.h"
#include "room_scene.h"

using namespace rl2;
using namespace rl2_test;

namespace {

/// A straight track from (x0, y) to (x1, y), n positions dt apart from t0.
RecordedTrack line(uint32_t id, double t0, double dt, double x0, double x1, double y, int n, double radius = 0.25) {
  RecordedTrack t;
  t.id = id;
  t.t0 = t0;
  t.dt = dt;
  t.radius = radius;
  for (int k = 0; k < n; ++k) t.xy.insert(t.xy.end(), {x0 + (x1 - x0) * k / (n - 1), y});
  return t;
}

const Pedestrian* byId(const World& w, uint32_t id) {
  for (const Pedestrian& p : w.crowd().pedestrians())
    if (p.id == id) return &p;
  return nullptr;
}

}  // namespace

TEST(CrowdReplay, ReplayedAsRecorded) {
  WorldSettings ws;
  World w(room(), ws, {}, 0, {Pose2D{10.0, 3.0, 0.0}}, 1);
  // 11: 2..18 m along y = 10 over 8 s (2 m/s) from t = 1 s; 12: only from t = 3 s, 1 position per
  // 0.4 s, wiggling; 13: begins right on the robot, so it waits until the robot has left
  auto tracks = std::make_shared<std::vector<RecordedTrack>>();
  tracks->push_back(line(11, 1.0, 0.4, 2.0, 18.0, 10.0, 21));
  RecordedTrack wiggle;
  wiggle.id = 12;
  wiggle.t0 = 3.0;
  wiggle.dt = 0.4;
  for (int k = 0; k < 10; ++k) wiggle.xy.insert(wiggle.xy.end(), {5.0 + 0.3 * k, 14.0 + (k % 2 ? 0.2 : -0.2)});
  tracks->push_back(wiggle);
  tracks->push_back(line(13, 0.5, 0.4, 10.0, 10.5, 3.0, 30));
  w.setRecording(tracks, ReplayMode::kReplay, 0.0);
  EXPECT_EQ(w.crowd().pedestrians().size(), 0u);
  const std::vector<double> stop{0.0, 0.0}, go{0.8, 0.0};
  bool robot_left = false;
  for (int k = 1; k <= 120; ++k) {
    w.step(k > 20 ? go.data() : stop.data());  // the robot drives off after 2 s
    const double t = k * ws.dt;
    const Pedestrian* a = byId(w, 11);
    if (t < 1.0 - 1e-9 || t > 9.0 + 1e-9) {
      EXPECT_EQ(a, nullptr) << "t " << t;
    } else {
      ASSERT_NE(a, nullptr) << "t " << t;
      EXPECT_NEAR(a->x, 2.0 + 2.0 * (t - 1.0), 1e-9);
      EXPECT_NEAR(a->y, 10.0, 1e-12);
      EXPECT_NEAR(a->vx, 2.0, 1e-9);
    }
    const Pedestrian* b = byId(w, 12);
    if (t >= 3.0 - 1e-9 && t <= 3.0 + 9 * 0.4 + 1e-9) {
      ASSERT_NE(b, nullptr) << "t " << t;
      const double u = (t - 3.0) / 0.4;
      const int s = std::min(static_cast<int>(u), 8);
      const double f = u - s;
      const double y0 = 14.0 + (s % 2 ? 0.2 : -0.2), y1 = 14.0 + ((s + 1) % 2 ? 0.2 : -0.2);
      EXPECT_NEAR(b->x, 5.0 + 0.3 * (s + f), 1e-9) << "t " << t;
      EXPECT_NEAR(b->y, y0 + f * (y1 - y0), 1e-9) << "t " << t;
    } else {
      EXPECT_EQ(b, nullptr) << "t " << t;
    }
    const double rx = w.robot(0).pose.x;
    const bool clear = std::abs(rx - 10.25) > ws.robot.radius + 0.25 + ws.crowd.respawn_clearance + 0.3;
    const Pedestrian* c = byId(w, 13);
    if (c == nullptr && !robot_left) {
      EXPECT_GT(w.crowd().tracksToCome(), 0u);
    } else if (c != nullptr) {
      robot_left = true;
      EXPECT_GT(std::abs(rx - c->x), ws.robot.radius + 0.25);  // appeared away from the robot
    }
    if (clear && k > 60) EXPECT_NE(c, nullptr) << "t " << t;
  }
  EXPECT_TRUE(robot_left);
  EXPECT_THROW(w.setRecording(nullptr, ReplayMode::kReplay, 0.0), std::invalid_argument);
  auto bad = std::make_shared<std::vector<RecordedTrack>>(1, line(1, 0.0, 0.4, 1, 2, 1, 3));
  (*bad)[0].radius = 0.0;
  EXPECT_THROW(w.setRecording(bad, ReplayMode::kReplay, 0.0), std::invalid_argument);
  EXPECT_THROW(replayModeFrom("ghost"), std::invalid_argument);
}

TEST(CrowdReplay, ReactivePeopleWalkAroundTheRobotAndBackOntoTheirPath) {
  WorldSettings ws;
  // the robot stands 0.1 m beside the recorded path of a person walking 1 m/s along y = 10
  World w(room(), ws, {}, 0, {Pose2D{10.0, 10.1, 0.0}}, 1);
  auto tracks = std::make_shared<std::vector<RecordedTrack>>();
  tracks->push_back(line(5, 0.0, 0.4, 2.0, 18.0, 10.0, 41));
  w.setRecording(tracks, ReplayMode::kReactive, 0.0);
  ASSERT_EQ(w.crowd().pedestrians().size(), 1u);
  const std::vector<double> stop{0.0, 0.0};
  double off = 0.0, last_x = 0.0;
  int contacts = 0, k = 0;
  for (; k < 400 && !w.crowd().pedestrians().empty(); ++k) {
    w.step(stop.data());
    contacts += static_cast<int>(w.collisions().size());
    const Pedestrian& p = w.crowd().pedestrians()[0];
    off = std::max(off, std::abs(p.y - 10.0));
    if (p.x > 14.0) EXPECT_LT(std::abs(p.y - 10.0), 0.25) << "back on its path, x " << p.x;
    last_x = p.x;
  }
  EXPECT_EQ(contacts, 0);
  EXPECT_GT(off, 0.3);            // went around
  EXPECT_GT(last_x, 17.0);        // to the end of its path, where it left
  EXPECT_LT(k * ws.dt, 16.0 + 4.0);  // at about its recorded speed (16 s), a little delayed
  EXPECT_TRUE(w.crowd().pedestrians().empty());
}

TEST(CrowdReplay, ContactsByFault) {
  // recorded people do not dodge: contacts are set up exactly. The fault: the robot's when it was
  // moving toward the person at contact (at kStoppedSpeed or faster), else the person's (rl2/world.h
  // Collision::by_robot).
  WorldSettings ws;
  ws.odometry = OdometrySettings{};
  struct Case {
    const char* what;
    double robot_v;         // commanded speed along +x
    RecordedTrack person;   // along y = 10
    bool robot_at_fault;
  };
  const std::vector<Case> cases = {
      {"a person walks into a standing robot", 0.0, line(1, 0.0, 0.4, 14.0, 8.0, 10.0, 16), false},
      {"the robot drives into a standing person", 0.6, line(2, 0.0, 0.4, 12.0, 12.0, 10.0, 60), true},
      {"a faster person catches the robot from behind", 0.3, line(3, 0.0, 0.4, 6.0, 18.0, 10.0, 16), false},
      {"both walk into each other", 0.5, line(4, 0.0, 0.4, 16.0, 10.0, 10.0, 16), true},
      // below kStoppedSpeed (0.05 m/s) the robot counts as stopped, from it as moving
      {"a person walks into a robot creeping at 0.04 m/s", 0.04, line(5, 0.0, 0.4, 14.0, 8.0, 10.0, 16), false},
      {"a person walks into a robot driving at 0.06 m/s", 0.06, line(6, 0.0, 0.4, 14.0, 8.0, 10.0, 16), true},
  };
  for (const Case& c : cases) {
    World w(room(), ws, {}, 0, {Pose2D{9.0, 10.0, 0.0}}, 1);
    w.setRecording(std::make_shared<std::vector<RecordedTrack>>(1, c.person), ReplayMode::kReplay, 0.0);
    const std::vector<double> cmd{c.robot_v, 0.0};
    bool hit = false;
    for (int k = 0; k < 300 && !hit; ++k) {
      w.step(cmd.data());
      for (const Collision& col : w.collisions()) {
        if (col.kind != Collision::kPedestrian) continue;
        hit = true;
        EXPECT_EQ(col.by_robot, c.robot_at_fault) << c.what;
        EXPECT_EQ(col.other, static_cast<int>(c.person.id)) << c.what;
      }
    }
    EXPECT_TRUE(hit) << c.what;
  }
}
