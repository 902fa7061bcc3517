// The RL controller (rl2/controller.h): the actor through its filters against the same parts
// composed by hand, the robot's limits at the output, latency, maps, parameters and the log.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "rl2/control_log.h"
#include "rl2/controller.h"
#include "rl2/controller_params.h"
#include "rl2/scan_input.h"
#include "room_scene.h"

namespace {

using namespace rl2_test;

const std::string kModel = std::string(RL2_SOURCE_DIR) + "/models/ppo/model.safetensors";

std::shared_ptr<RlPlanner> planner(bool final_approach = true) {
  return std::make_shared<RlPlanner>(RlPlanner::fromFile(kModel, final_approach));
}

/// The named filter's step of a command (fails the test when absent).
const FilterStep& stepOf(const ControlOutput& out, const std::string& name) {
  for (const ControlStep& st : out.steps)
    if (st.filter == name) return st.step;
  ADD_FAILURE() << "no step " << name;
  static const FilterStep none;
  return none;
}

ControlInput input(double t, const Pose2D& pose, double v, const std::vector<float>& scan, double gx, double gy) {
  ControlInput in;
  in.t = t;
  in.pose = in.lidar = pose;
  in.v = v;
  in.goal_x = gx;
  in.goal_y = gy;
  in.scan.ranges = scan.data();
  in.scan.n = scan.size();
  in.scan.angle_min = -kPi + kPi / 360;  // scanOf's beams sit at half-increment offsets
  in.scan.angle_increment = 2 * kPi / 360;
  in.scan.range_min = 0.1;
  in.scan.range_max = 6.0;
  return in;
}

TEST(Controller, WithoutFiltersItIsTheActorsMean) {
  ControllerSettings s;
  s.static_guard = false;
  s.doubtful_scan_guard = false;
  Controller c(planner(false), s);
  EXPECT_TRUE(c.filters().empty());
  auto ref = planner(false);
  const auto scan = scanOf(5, 5, 0, {}, 360, 6.0);
  const ControlInput in = input(0.0, {5, 5, 0.3}, 0.2, scan, 8.0, 6.0);
  const ControlOutput out = c.compute(in);
  ref->pushScan(scan.data(), scan.size(), in.scan.angle_min, in.scan.angle_increment);
  const double dx = 3.0, dy = 1.0, cy = std::cos(0.3), sy = std::sin(0.3);
  const auto mean = ref->actorMean(cy * dx + sy * dy, -sy * dx + cy * dy, 0.2, 0.0);
  EXPECT_EQ(out.v, mean.first);
  EXPECT_EQ(out.w, mean.second);
  EXPECT_EQ(out.actor_v, mean.first);
  EXPECT_TRUE(out.steps.empty());
}

// A laser that sees only the front half (lgfloor's Hokuyo): the actor's rear bearings read
// the map, ray cast from the robot (or +Inf without unseen_from_map), and reversing is cut.
TEST(Controller, AFrontLaserSeesTheMapBehindAndDoesNotReverse) {
  const auto grid = room();
  const Pose2D pose{2.0, 10.0, 0.0};  // 1.95 m from the wall behind
  const auto full = scanOf(pose.x, pose.y, pose.yaw, {}, 360, 6.0);
  const std::vector<float> front(full.begin() + 90, full.begin() + 270);  // -90 .. +90 deg
  ControllerSettings s;
  s.static_guard = false;
  Controller c(planner(false), s);
  c.setMap(grid);
  ControlInput in = input(0.0, pose, 0.0, front, 8.0, 10.0);
  in.scan.angle_min = -kPi / 2 + kPi / 360;
  c.observe(in);
  int seen = 0;
  for (uint8_t v : c.seen()) seen += v;
  EXPECT_EQ(seen, 180);  // -90 .. +89 deg: the nearest beam of each, as toTrainingLayout
  EXPECT_TRUE(c.rearUnseen());
  const RayCaster caster(*grid, c.planner().settings().max_range);
  const std::vector<float>& r = c.planner().ranges();
  for (int i = 0; i < 360; ++i) {
    const double theta = -kPi + 2 * kPi / 360 * i;
    if (c.seen()[i]) continue;
    EXPECT_EQ(r[i], caster.cast(pose.x, pose.y, pose.yaw + theta)) << i;
  }
  EXPECT_NEAR(r[0], 1.95, 0.05);  // straight back: the wall
  const std::pair<double, double> reverse{-0.2, 0.3};
  const ControlOutput o = c.command(in, &reverse);
  EXPECT_EQ(o.v, 0.0);
  EXPECT_EQ(o.w, 0.3);
  EXPECT_TRUE(o.blind_reverse);
  EXPECT_TRUE(o.limited);
  // the full circle: reversing is the actor's
  ControlInput all = input(0.1, pose, 0.0, full, 8.0, 10.0);
  c.observe(all);
  EXPECT_FALSE(c.rearUnseen());
  const ControlOutput back = c.command(all, &reverse);
  EXPECT_EQ(back.v, -0.2);
  EXPECT_FALSE(back.blind_reverse);
  // without the map fill the unseen bearings read nothing there
  s.unseen_from_map = false;
  Controller blind(planner(false), s);
  blind.setMap(grid);
  blind.observe(in);
  for (int i = 0; i < 360; ++i) {
    if (!blind.seen()[i]) EXPECT_EQ(blind.planner().ranges()[i], std::numeric_limits<float>::infinity()) << i;
  }
  // an old Hokuyo driver's 0 for "no echo" (below range_min: invalid, REP 117) behind the
  // robot: those bearings are unseen too, read the map, and reversing is cut
  std::vector<float> zeros = full;
  for (int i = 0; i < 40; ++i) zeros[(340 + i) % 360] = 0.0f;
  ControlInput z = input(0.2, pose, 0.0, zeros, 8.0, 10.0);
  c.observe(z);
  EXPECT_TRUE(c.rearUnseen());
  EXPECT_EQ(c.seen()[0], 0);
  EXPECT_EQ(c.planner().ranges()[0], caster.cast(pose.x, pose.y, pose.yaw - kPi));
  EXPECT_EQ(c.command(z, &reverse).v, 0.0);
  s.rear_half_angle = 4.0;
  EXPECT_THROW(Controller(planner(false), s), std::invalid_argument);
}

// The chain against its parts composed by hand (the Python chain the benchmark ran before
// the controller): actor + final approach -> crowd shield -> static guard, a walker coming at
// the robot in the room, over 30 cycles.
TEST(Controller, ChainEqualsItsPartsComposedByHand) {
  const auto grid = room();
  ControllerSettings s;
  s.crowd_shield = true;
  Controller c(planner(), s);
  EXPECT_EQ(c.notReady(), "crowd shield waiting for a map; static guard waiting for a map");
  c.setMap(grid);
  EXPECT_EQ(c.notReady(), "");
  ASSERT_EQ(c.filters().size(), 4u);
  EXPECT_STREQ(c.filters()[0]->name(), "final_approach");
  EXPECT_STREQ(c.filters()[1]->name(), "crowd_shield");
  EXPECT_STREQ(c.filters()[2]->name(), "static_guard");
  EXPECT_STREQ(c.filters()[3]->name(), "doubtful_scan_guard");  // passes every command on: no doubt here

  auto ref = planner();
  const ControllerSettings eff = effectiveSettings(s, ref->settings().network);
  CrowdShield shield(grid, eff.shield, eff.crowd, eff.robot, eff.shield_step);
  StaticGuard guard(*grid, eff.guard);
  int vetoes = 0;
  Pose2D pose{3, 10, 0};
  double v = 0.0;
  for (int k = 0; k < 30; ++k) {
    const double t = 0.1 * k;
    const std::vector<Pedestrian> people{person(9.0 - 1.0 * t, 10.0, -1.0, 0.0)};
    const auto scan = scanOf(pose.x, pose.y, pose.yaw, people, 360, 6.0);
    const ControlInput in = input(t, pose, v, scan, 15.0, 10.0);
    const ControlOutput out = c.compute(in);
    // by hand (the controller reads scans as REP 117 has them: below range_min invalid)
    std::vector<float> clean = scan;
    sanitizeScan(clean.data(), clean.size(), in.scan.range_min, in.scan.range_max);
    ref->pushScan(clean.data(), clean.size(), in.scan.angle_min, in.scan.angle_increment);
    const double dx = 15.0 - pose.x, dy = 10.0 - pose.y, cy = std::cos(pose.yaw), sy = std::sin(pose.yaw);
    auto [hv, hw] = ref->act(cy * dx + sy * dy, -sy * dx + cy * dy, v, 0.0);
    shield.observe(t, pose, clean.data(), clean.size(), in.scan.angle_min, in.scan.angle_increment, 0.1, 6.0);
    RobotState r;
    r.pose = pose;
    r.v = v;
    const ShieldDecision d = shield.filter(t, r, 15.0, 10.0, hv, hw);
    vetoes += d.vetoed;
    const GuardedCommand g = guard.filter(pose, v, d.v, d.w);
    ASSERT_EQ(out.v, g.v) << "cycle " << k;
    ASSERT_EQ(out.w, g.w) << "cycle " << k;
    EXPECT_EQ(out.steps[1].step.changed, d.vetoed);
    // drive on with the command
    v = out.v;
    pose.x += out.v * 0.1 * std::cos(pose.yaw);
    pose.y += out.v * 0.1 * std::sin(pose.yaw);
    pose.yaw += out.w * 0.1;
  }
  EXPECT_GT(vetoes, 0);  // the walker made the shield act: the comparison covered a veto
  EXPECT_EQ(c.crowdShield()->vetoes(), vetoes);
}

TEST(Controller, CommandsLeaveWithinTheRobotsLimits) {
  ControllerSettings s;
  s.static_guard = false;
  s.robot.v_max = 0.5;
  s.robot.w_max = 0.4;
  Controller c(planner(false), s);
  const auto scan = scanOf(5, 5, 0, {}, 360, 6.0);
  const ControlInput in = input(0.0, {5, 5, 0}, 0.0, scan, 8.0, 5.0);
  const std::pair<double, double> wild{1.37, -1.0};
  const ControlOutput out = c.compute(in, &wild);
  EXPECT_EQ(out.actor_v, 1.37);
  EXPECT_EQ(out.v, 0.5);
  EXPECT_EQ(out.w, -0.4);
  EXPECT_TRUE(out.limited);
  const std::pair<double, double> bad{NAN, 0.0};
  EXPECT_THROW(c.command(in, &bad), std::invalid_argument);
}

TEST(Controller, TheStaticGuardActsWhereTheCommandActs) {
  // heading at the east wall (inner face x = 19.95) at 0.5 m/s, 0.175 m to stop: 0.42 m of
  // clearance at x 19.35 leaves 0.245 m (stands), 0.4 s later (x 19.55) 0.045 m < the margin
  const auto grid = room();
  Controller c(planner(false), ControllerSettings());
  c.setMap(grid);
  const auto scan = scanOf(19.35, 10.0, 0, {}, 360, 6.0);
  ControlInput in = input(0.0, {19.35, 10.0, 0.0}, 0.5, scan, 19.9, 10.0);
  const std::pair<double, double> ahead{0.5, 0.0};
  const ControlOutput now = c.compute(in, &ahead);
  EXPECT_EQ(now.v, 0.5);
  in.latency = 0.4;  // 0.2 m further on at the measured 0.5 m/s
  const ControlOutput later = c.command(in, &ahead);
  EXPECT_LT(later.v, 0.5);
  EXPECT_TRUE(stepOf(later, "static_guard").changed);
  EXPECT_NE(stepOf(later, "static_guard").note.find("static guard"), std::string::npos);
}

TEST(Controller, TheStaticGuardChecksWhereTheScanPutsTheRobot) {
  // The truth: 0.03 m from the north wall (inner face y = 19.95), heading 8 degrees into it at
  // 0.3 m/s. The estimate: 0.03 m farther out, heading along the wall, where braking from the
  // actor's (0.5, 0) keeps its clearance. The scan, taken at the truth, shows the wall nearer
  // and converging: with the scan alignment the guard holds the command back, without it not.
  const auto grid = room();
  const double y = 19.95 - 0.18 - 0.03;
  const auto scan = scanOf(10.0, y, 0.14, {}, 360, 6.0);
  const ControlInput in = input(0.0, {10.0, y - 0.03, 0.0}, 0.3, scan, 15.0, y - 0.03);
  const std::pair<double, double> along{0.5, 0.0};
  ControllerSettings blind;
  blind.guard.scan_alignment = false;
  Controller estimate_only(planner(false), blind);
  estimate_only.setMap(grid);
  EXPECT_EQ(estimate_only.compute(in, &along).v, 0.5);
  Controller aligned(planner(false), ControllerSettings());
  aligned.setMap(grid);
  const ControlOutput out = aligned.compute(in, &along);
  EXPECT_LT(out.v, 0.5);
  EXPECT_NE(stepOf(out, "static_guard").note.find("the scan puts the robot"), std::string::npos)
      << stepOf(out, "static_guard").note;
}

TEST(Controller, TheStaticGuardStopsForTheSpeedTheCommandsImply) {
  // Driving at the east wall (inner face x = 19.95) at 0.9 m/s, the odometry's twist reads
  // 0.6 (noise): from 0.6 the guard sees 0.31 m to stop, from 0.9 it is 0.5 m, and 0.45 m of
  // clearance is left. A controller that sent 0.9 a cycle ago knows the robot cannot have
  // slowed below 0.8; one without that history trusts the twist and lets the command pass.
  const auto grid = room();
  const std::pair<double, double> fast{0.9, 0.0};
  const double x = 19.95 - 0.18 - 0.45;
  const auto far = scanOf(17.0, 10.0, 0, {}, 360, 6.0), near = scanOf(x, 10.0, 0, {}, 360, 6.0);
  Controller fresh(planner(false), ControllerSettings());
  fresh.setMap(grid);
  const ControlOutput trusting = fresh.compute(input(0.1, {x, 10.0, 0.0}, 0.6, near, 19.9, 10.0), &fast);
  EXPECT_EQ(trusting.v, 0.9);
  Controller driving(planner(false), ControllerSettings());
  driving.setMap(grid);
  ASSERT_EQ(driving.compute(input(0.0, {17.0, 10.0, 0.0}, 0.9, far, 19.9, 10.0), &fast).v, 0.9);
  const ControlOutput knowing = driving.compute(input(0.1, {x, 10.0, 0.0}, 0.6, near, 19.9, 10.0), &fast);
  EXPECT_LT(knowing.v, 0.9);
  EXPECT_NE(stepOf(knowing, "static_guard").note.find("static guard"), std::string::npos);
  // after a reset (a new goal) or a gap longer than max_latency the history says nothing
  driving.reset();
  EXPECT_EQ(driving.compute(input(0.2, {x, 10.0, 0.0}, 0.6, near, 19.9, 10.0), &fast).v, 0.9);
  Controller idle(planner(false), ControllerSettings());
  idle.setMap(grid);
  idle.compute(input(0.0, {17.0, 10.0, 0.0}, 0.9, far, 19.9, 10.0), &fast);
  EXPECT_EQ(idle.compute(input(1.0, {x, 10.0, 0.0}, 0.6, near, 19.9, 10.0), &fast).v, 0.9);
}

TEST(Controller, OnADoubtedPoseItStopsShortOfWhatTheLidarSees) {
  // The estimate puts the robot in the middle of the room (the static guard sees 9 m of free
  // floor ahead), but the robot truly stands 0.5 m short of the east wall, which its scan shows.
  // Trusted, the actor's (0.8, 0) goes out; on a doubted pose the robot must be able to stop
  // short of the scan's wall: from 0.8 m/s it needs 0.32 m + a period's 0.08 m, and only
  // 0.5 - 0.18 - 0.05 m are left, so no speed of the guard's is safe: it stops.
  const auto grid = room();
  Controller c(planner(false), ControllerSettings());
  c.setMap(grid);
  const auto scan = scanOf(19.95 - 0.5, 10.0, 0.0, {}, 360, 6.0);
  ControlInput in = input(0.0, {10.0, 10.0, 0.0}, 0.8, scan, 19.0, 10.0);
  const std::pair<double, double> ahead{0.8, 0.0};
  const ControlOutput trusted = c.compute(in, &ahead);
  EXPECT_EQ(trusted.v, 0.8);
  EXPECT_FALSE(stepOf(trusted, "doubtful_scan_guard").changed);
  in.localization_doubtful = true;
  const ControlOutput doubted = c.command(in, &ahead);
  EXPECT_EQ(doubted.v, 0.0);
  EXPECT_TRUE(stepOf(doubted, "doubtful_scan_guard").changed);
  EXPECT_NE(stepOf(doubted, "doubtful_scan_guard").note.find("scan guard"), std::string::npos);
  EXPECT_EQ(doubted.w, 0.0);
  // off (doubtful_scan_guard false): the doubted pose is driven as a trusted one
  ControllerSettings off;
  off.doubtful_scan_guard = false;
  Controller plain(planner(false), off);
  plain.setMap(grid);
  EXPECT_EQ(plain.compute(in, &ahead).v, 0.8);
}

TEST(Controller, BadInputIsRefused) {
  ControllerSettings s;
  s.crowd_shield = true;
  Controller c(planner(), s);
  const auto scan = scanOf(5, 5, 0, {}, 360, 6.0);
  ControlInput in = input(0.0, {5, 5, 0}, 0.0, scan, 8.0, 5.0);
  EXPECT_THROW(c.command(in), std::logic_error);  // no scan yet
  // without a map the shield and guard pass the command on and say why
  const ControlOutput out = c.compute(in);
  EXPECT_NE(out.steps[1].step.note.find("waiting for a map"), std::string::npos);
  EXPECT_FALSE(out.steps[1].step.changed);
  in.pose.x = NAN;
  EXPECT_THROW(c.compute(in), std::invalid_argument);
  in.pose.x = 5;
  in.goal_y = INFINITY;
  EXPECT_THROW(c.compute(in), std::invalid_argument);
  std::vector<float> blind(360, NAN);
  in.goal_y = 5;
  in.scan.ranges = blind.data();
  EXPECT_THROW(c.observe(in), std::invalid_argument);
  EXPECT_THROW(c.setMap(nullptr), std::invalid_argument);
  EXPECT_THROW(Controller(nullptr, ControllerSettings()), std::invalid_argument);
  ControllerSettings bad;
  bad.shield_step = 0.0;
  EXPECT_THROW(Controller(planner(), bad), std::invalid_argument);
}

class MapParams : public ParamReader {
 public:
  std::map<std::string, double> numbers;
  std::map<std::string, bool> flags;
  std::map<std::string, std::string> texts;
  void get(const std::string& n, double* v) const override {
    if (numbers.count(n)) *v = numbers.at(n);
  }
  void get(const std::string& n, int* v) const override {
    if (numbers.count(n)) *v = static_cast<int>(numbers.at(n));
  }
  void get(const std::string& n, bool* v) const override {
    if (flags.count(n)) *v = flags.at(n);
  }
  void get(const std::string& n, std::string* v) const override {
    if (texts.count(n)) *v = texts.at(n);
  }
  std::string qualified(const std::string& n) const override { return "~" + n; }
};

TEST(ControllerParams, NamesSetFieldsAndDefaultsStayTheStructs) {
  MapParams p;
  const ControllerParams d = controllerParams(p);
  EXPECT_EQ(d.settings.robot.radius, DiffDriveSettings().radius);
  EXPECT_EQ(d.settings.shield.horizon, CrowdShieldSettings().horizon);
  EXPECT_EQ(d.settings.guard.period, StaticGuardSettings().period);
  EXPECT_TRUE(d.final_approach);
  p.numbers = {{"robot_radius", 0.3}, {"crowd_shield_horizon", 0.7}, {"static_guard_period", 0.2},
               {"max_vel_x", 0.5}};
  p.flags = {{"crowd_shield", true}, {"final_approach", false}, {"doubtful_scan_guard", false}};
  p.texts = {{"crowd_shield_intent", "heading"}};
  const ControllerParams q = controllerParams(p);
  EXPECT_EQ(q.settings.robot.radius, 0.3);
  EXPECT_EQ(q.settings.shield.horizon, 0.7);
  EXPECT_EQ(q.settings.guard.period, 0.2);
  EXPECT_EQ(q.settings.robot.v_max, 0.5);
  EXPECT_TRUE(q.settings.crowd_shield);
  EXPECT_FALSE(q.final_approach);
  EXPECT_TRUE(d.settings.doubtful_scan_guard);
  EXPECT_FALSE(q.settings.doubtful_scan_guard);
  EXPECT_EQ(q.settings.shield.intent, PersonIntent::kHeading);
  // the controller runs every filter at the robot's radius
  EXPECT_EQ(effectiveSettings(q.settings, PolicyNetworkSettings()).guard.radius, 0.3);
  p.texts = {{"crowd_shield_intent", "routes"}};
  try {
    controllerParams(p);
    FAIL() << "routes accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("~crowd_shield_intent"), std::string::npos);
  }
  p.texts.clear();
  p.numbers = {{"crowd_shield_robot_regard", 2.0}};
  EXPECT_THROW(controllerParams(p), std::invalid_argument);
  p.numbers = {{"acc_lim_x", NAN}};
  EXPECT_THROW(controllerParams(p), std::invalid_argument);
}

TEST(ControlLog, LinesHoldTheInputsExactly) {
  const std::string path = ::testing::TempDir() + "/rl2_control_log.txt";
  const std::vector<float> scan{1.5f, INFINITY, -INFINITY, 0.1f};
  ControlInput in = input(12.3, {1.0 / 3.0, 2.0, -0.5}, 0.25, scan, 4.0, 5.0);
  in.latency = 0.0123;
  {
    ControlLog log(path);
    log.observed(in);
    log.commanded(in, 0.7, -0.1);
  }
  std::ifstream f(path);
  std::string o, cmd;
  std::getline(f, o);
  std::getline(f, cmd);
  std::istringstream a(o), b(cmd);
  std::string kind, tok;
  a >> kind;
  EXPECT_EQ(kind, "O");
  std::vector<double> vals;
  while (a >> tok) vals.push_back(std::strtod(tok.c_str(), nullptr));
  ASSERT_EQ(vals.size(), 17u + scan.size());
  EXPECT_EQ(vals[0], 12.3);
  EXPECT_EQ(vals[1], 1.0 / 3.0);
  EXPECT_EQ(vals[11], 0.0123);
  EXPECT_EQ(vals[16], 4.0);  // the beam count
  EXPECT_EQ(vals[17], 1.5);
  EXPECT_TRUE(std::isinf(vals[18]) && vals[18] > 0);
  b >> kind;
  EXPECT_EQ(kind, "C");
  vals.clear();
  while (b >> tok) vals.push_back(std::strtod(tok.c_str(), nullptr));
  ASSERT_EQ(vals.size(), 20u + scan.size());
  EXPECT_EQ(vals[vals.size() - 3], 0.7);
  EXPECT_EQ(vals[vals.size() - 2], -0.1);
  EXPECT_EQ(vals.back(), 0.0);  // the pose not doubted
  in.localization_doubtful = true;
  {
    ControlLog log(path);
    log.commanded(in, 0.7, -0.1);
  }
  std::ifstream g(path);
  std::getline(g, cmd);
  EXPECT_EQ(cmd.substr(cmd.size() - 2), " 1");
  std::remove(path.c_str());
  EXPECT_THROW(ControlLog("/nonexistent/dir/log.txt"), std::runtime_error);
}

}  // namespace
