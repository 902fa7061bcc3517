#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "rl2/crowd_shield.h"
#include "room_scene.h"

using namespace rl2;
using namespace rl2_test;

namespace {

constexpr double kDt = 0.1;
constexpr int kBeams = 360;
constexpr double kRangeMax = 10.0;

CrowdShield makeShield(const CrowdShieldSettings& s = {}) {
  return CrowdShield(room(), s, CrowdSettings{}, DiffDriveSettings{}, kDt);
}

RobotState robotAt(double x, double y, double yaw, double v, double w = 0.0) {
  RobotState r;
  r.pose = Pose2D{x, y, yaw};
  r.v = v;
  r.w = w;
  return r;
}

/// A scan of the room and of `people` from the robot's pose, into the shield.
void observe(CrowdShield* shield, double t, const Pose2D& pose, const std::vector<Pedestrian>& people) {
  const auto scan = scanOf(pose.x, pose.y, pose.yaw, people, kBeams, kRangeMax);
  shield->observe(t, pose, scan.data(), scan.size(), -kPi + kPi / kBeams, 2 * kPi / kBeams, 0.1, kRangeMax);
}

/// The reference for the ranking: every candidate rolled alone through the predictor, the
/// score written out from the definition; one score per command.
std::vector<double> referenceScores(const CrowdPredictor& pred, const ShieldRanking& r, const RobotState& robot,
                                    const std::vector<Pedestrian>& people, double gx, double gy,
                                    const std::vector<double>& cmds, int steps) {
  std::vector<double> scores;
  for (size_t c = 0; c < cmds.size() / 2; ++c) {
    std::vector<double> seq;
    for (int k = 0; k < steps; ++k) {
      seq.push_back(cmds[2 * c]);
      seq.push_back(cmds[2 * c + 1]);
    }
    std::vector<double> clear(steps), poses(3 * steps);
    pred.predict(robot, people, seq.data(), 1, steps, clear.data(), poses.data());
    double score;
    const auto hit = std::find_if(clear.begin(), clear.end(), [](double g) { return g <= 0.0; });
    if (hit != clear.end()) {
      score = -1000.0 + static_cast<double>(hit - clear.begin());
    } else {
      const double ex = poses[3 * (steps - 1)], ey = poses[3 * (steps - 1) + 1];
      const double least = *std::min_element(clear.begin(), clear.end());
      score = std::hypot(gx - robot.pose.x, gy - robot.pose.y) - std::hypot(gx - ex, gy - ey) +
              r.clearance_weight * std::min(least, r.clearance_margin);
    }
    scores.push_back(score);
  }
  return scores;
}

}  // namespace

TEST(CrowdShield, CandidatesSpanTheDynamicWindowWithinTheLimits) {
  ShieldRanking r;  // 5 x 7 over +-0.3 m/s, +-0.9 rad/s
  const auto c = candidateCommands(r, 0.5, 0.0);
  ASSERT_EQ(c.size(), 2u * 5 * 7);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 7; ++j) {
      EXPECT_NEAR(c[2 * (i * 7 + j)], 0.2 + 0.15 * i, 1e-12);          // v outer
      EXPECT_NEAR(c[2 * (i * 7 + j) + 1], -0.9 + 0.3 * j, 1e-12);      // w inner
    }
  }
  // at the limits the window is clipped: v in [0, 0.3] from standing, w in [0.1, 1] near max_w
  const auto e = candidateCommands(r, 0.0, 0.9);
  EXPECT_DOUBLE_EQ(e[0], 0.0);
  EXPECT_DOUBLE_EQ(e[e.size() - 2], 0.3);
  EXPECT_NEAR(e[1], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(e[13], 1.0);
  // a measured velocity beyond the limits (noisy odometry: 1.44 m/s against v_max 1): every
  // candidate stays within them
  const auto fast = candidateCommands(r, 1.44, -2.0);
  for (size_t i = 0; i < fast.size(); i += 2) {
    EXPECT_DOUBLE_EQ(fast[i], 1.0);
    EXPECT_DOUBLE_EQ(fast[i + 1], -1.0);
  }
  r.v_samples = r.w_samples = 1;  // one sample: the window's low end
  const auto one = candidateCommands(r, 0.5, 0.2);
  ASSERT_EQ(one.size(), 2u);
  EXPECT_NEAR(one[0], 0.2, 1e-12);
  EXPECT_NEAR(one[1], -0.7, 1e-12);
  EXPECT_THROW(candidateCommands(r, NAN, 0.0), std::invalid_argument);
}

TEST(CrowdShield, RankingPutsContactLastAndLaterContactAboveEarlier) {
  const ShieldRanking r;  // clearance counts up to 0.5 m, 4 per metre
  const Pose2D pose{0, 0, 0};
  // four rollouts of 3 steps toward (5, 0): safe and far, safe and near-miss, contact at 2, contact at 0
  const std::vector<double> clear = {1.0, 0.8, 0.9, 0.3, 0.2, 0.25, 0.5, 0.4, -0.1, 0.0, 0.6, 0.6};
  const std::vector<double> ex = {0.5, 1.0, 2.0, 3.0}, ey = {0.0, 0.0, 0.0, 0.0};
  const auto s = rankRollouts(r, pose, 5.0, 0.0, clear.data(), 4, 3, ex.data(), ey.data());
  ASSERT_EQ(s.size(), 4u);
  EXPECT_NEAR(s[0], 0.5 + 4 * 0.5, 1e-12);  // 0.8 m least, counted as 0.5
  EXPECT_NEAR(s[1], 1.0 + 4 * 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(s[2], -1000.0 + 2);  // first contact at step 2 (its depth not counted: the default)
  EXPECT_DOUBLE_EQ(s[3], -1000.0);  // a gap of exactly 0 is contact
  EXPECT_GT(s[1], s[2]);
  EXPECT_GT(s[2], s[3]);
}

TEST(CrowdShield, RankingPutsTheShallowerOfSameStepContactsFirst) {
  ShieldRanking r;
  r.shallow_contact_first = true;
  const Pose2D pose{0, 0, 0};
  // three rollouts of 3 steps: contact at step 1, 0.05 m deep; at step 1, 0.3 m deep; at step 2, 2 m deep
  const std::vector<double> clear = {0.4, -0.05, 0.1, 0.4, -0.3, -0.2, 0.4, 0.3, -2.0};
  const std::vector<double> ex = {1.0, 1.0, 1.0}, ey = {0.0, 0.0, 0.0};
  const auto s = rankRollouts(r, pose, 5.0, 0.0, clear.data(), 3, 3, ex.data(), ey.data());
  ASSERT_EQ(s.size(), 3u);
  EXPECT_NEAR(s[0], -1000.0 + 1 - 0.5 * 0.05, 1e-9);
  EXPECT_NEAR(s[1], -1000.0 + 1 - 0.5 * 0.3, 1e-9);
  EXPECT_NEAR(s[2], -1000.0 + 2 - 0.5 * 1.0, 1e-9);  // depth counted down to -1 m: a later contact still ranks higher
  EXPECT_GT(s[0], s[1]);
  EXPECT_GT(s[2], s[0]);
  r.shallow_contact_first = false;  // off: same-step contacts tie
  const auto tie = rankRollouts(r, pose, 5.0, 0.0, clear.data(), 3, 3, ex.data(), ey.data());
  EXPECT_DOUBLE_EQ(tie[0], -1000.0 + 1);
  EXPECT_DOUBLE_EQ(tie[0], tie[1]);
  EXPECT_DOUBLE_EQ(tie[2], -1000.0 + 2);
}

TEST(CrowdShield, PassiveSafetyCountsOnlyTheRobotsPushes) {
  ShieldRanking r;
  r.passive_safety = true;
  const Pose2D pose{0, 0, 0};
  // three rollouts of 3 steps toward (5, 0): walked into at step 1 (no push), pushes at step 2,
  // touches nothing
  const std::vector<double> clear = {0.3, -0.2, -0.1, 0.4, 0.2, -0.05, 0.6, 0.7, 0.8};
  const std::vector<unsigned char> pushed = {0, 0, 0, 0, 0, 1, 0, 0, 0};
  const std::vector<double> ex = {0.2, 1.0, 0.5}, ey = {0.0, 0.0, 0.0};
  const auto s = rankRollouts(r, pose, 5.0, 0.0, clear.data(), 3, 3, ex.data(), ey.data(), pushed.data());
  ASSERT_EQ(s.size(), 3u);
  EXPECT_NEAR(s[0], 0.2 + 4 * -0.2, 1e-12);  // no push: ranked as safe, its least gap (-0.2 m) counted
  EXPECT_DOUBLE_EQ(s[1], -1000.0 + 2);       // the push at step 2 is its contact
  EXPECT_NEAR(s[2], 0.5 + 4 * 0.5, 1e-12);
  EXPECT_GT(s[2], s[0]);
  EXPECT_GT(s[0], s[1]);
  // off (the default): every gap <= 0 is a contact, the pushes ignored
  r.passive_safety = false;
  const auto off = rankRollouts(r, pose, 5.0, 0.0, clear.data(), 3, 3, ex.data(), ey.data(), pushed.data());
  EXPECT_DOUBLE_EQ(off[0], -1000.0 + 1);
  EXPECT_DOUBLE_EQ(off[1], -1000.0 + 2);
  EXPECT_EQ(ShieldRanking{}.passive_safety, false);
  r.passive_safety = true;  // without the pushes there is nothing to rank by
  EXPECT_THROW(rankRollouts(r, pose, 5.0, 0.0, clear.data(), 3, 3, ex.data(), ey.data()), std::invalid_argument);
  // the candidates gain braking to a stop at each of the window's turn rates
  const auto plain = candidateCommands(ShieldRanking{}, 0.8, 0.2);
  const auto braking = candidateCommands(r, 0.8, 0.2);
  ASSERT_EQ(braking.size(), plain.size() + 2 * 7);
  EXPECT_TRUE(std::equal(plain.begin(), plain.end(), braking.begin()));
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(braking[plain.size() + 2 * j], 0.0);
    EXPECT_EQ(braking[plain.size() + 2 * j + 1], plain[2 * j + 1]);  // the turn rates of the first row
  }
}

TEST(CrowdShield, PassiveSafetyBrakesForSomeoneWhoWillNotGiveWay) {
  // the robot at 0.8 m/s, someone 1.2 m ahead walking at it at 1 m/s who ignores it (the
  // default prediction): every candidate of the window (0.5-1 m/s) touches them within 0.8 s;
  // without passive safety the latest contact wins (driving on), with it the robot brakes to a
  // stop (0.32 m in 0.8 s, the walker 0.8 m meanwhile) and is walked into standing
  const std::vector<Pedestrian> people = {person(5.0 + 1.2 + 0.43, 10.0, -1.0, 0.0)};
  const RobotState robot = robotAt(5.0, 10.0, 0.0, 0.8);
  CrowdShieldSettings s;
  CrowdShield plain = makeShield(s);
  const ShieldDecision d0 = plain.filterAmong(people, robot, 15.0, 10.0, 0.8, 0.0);
  s.ranking.passive_safety = true;
  CrowdShield passive = makeShield(s);
  const ShieldDecision d1 = passive.filterAmong(people, robot, 15.0, 10.0, 0.8, 0.0);
  EXPECT_TRUE(d0.vetoed);
  EXPECT_TRUE(d1.vetoed);
  EXPECT_GT(d0.v, 0.4);
  EXPECT_EQ(d1.v, 0.0);
  // the chosen command's rollout: walked into, but the robot never moves into the walker
  std::vector<double> seq;
  for (int k = 0; k < passive.steps(); ++k) seq.insert(seq.end(), {d1.v, d1.w});
  std::vector<double> clear(passive.steps());
  std::vector<unsigned char> pushed(passive.steps());
  passive.predictor().predict(robot, people, seq.data(), 1, passive.steps(), clear.data(), nullptr, pushed.data());
  EXPECT_LE(*std::min_element(clear.begin(), clear.end()), 0.0);
  EXPECT_EQ(std::count(pushed.begin(), pushed.end(), 1), 0);
}

TEST(CrowdShield, LeavesACommandAloneThatTouchesNobody) {
  CrowdShield shield = makeShield();
  const RobotState robot = robotAt(5.0, 10.0, 0.0, 0.6);
  const std::vector<Pedestrian> people = {person(8.0, 14.0, 0.0, 0.5)};  // off to the side, walking away
  for (int k = 0; k < 10; ++k) {
    const double t = kDt * k;
    std::vector<Pedestrian> now = people;
    now[0].y += 0.5 * t;
    observe(&shield, t, robot.pose, now);
    const ShieldDecision d = shield.filter(t, robot, 12.0, 10.0, 0.8, 0.1);
    EXPECT_FALSE(d.vetoed);
    EXPECT_EQ(d.v, 0.8);
    EXPECT_EQ(d.w, 0.1);
    EXPECT_GT(d.gap, 0.5);
  }
  EXPECT_EQ(shield.tracker().tracks().size(), 1u);
  EXPECT_EQ(shield.cycles(), 10);
  EXPECT_EQ(shield.vetoes(), 0);
}

TEST(CrowdShield, ReplacesACommandIntoTheWallWithTheBestSafeCandidate) {
  CrowdShield shield = makeShield();
  const RobotState robot = robotAt(19.0, 10.0, 0.0, 0.6);  // 0.95 m short of the east wall's face
  observe(&shield, 0.0, robot.pose, {});
  const ShieldDecision d = shield.filter(0.0, robot, 19.9, 10.0, 0.8, 0.0);
  EXPECT_TRUE(d.vetoed);
  EXPECT_LE(d.gap, 0.0);
  EXPECT_EQ(shield.vetoes(), 1);
  // the replacement is one of the reference ranking's best (turning either way from the wall
  // ahead scores the same to rounding: the room is symmetric about the robot's line), and it
  // touches nothing
  const auto cand = candidateCommands(shield.settings().ranking, robot.v, robot.w);
  const auto scores = referenceScores(shield.predictor(), shield.settings().ranking, robot, {}, 19.9, 10.0, cand,
                                      shield.steps());
  int chosen = -1;
  for (size_t c = 0; c < cand.size() / 2; ++c) {
    if (cand[2 * c] == d.v && cand[2 * c + 1] == d.w) chosen = static_cast<int>(c);
  }
  ASSERT_GE(chosen, 0);
  const double top = *std::max_element(scores.begin(), scores.end());
  EXPECT_GT(top, -1000.0 + shield.steps());  // some candidate touches nothing
  EXPECT_NEAR(scores[chosen], top, 1e-9);
  std::vector<double> seq, clear(shield.steps());
  for (int k = 0; k < shield.steps(); ++k) {
    seq.push_back(d.v);
    seq.push_back(d.w);
  }
  shield.predictor().predict(robot, {}, seq.data(), 1, shield.steps(), clear.data());
  EXPECT_GT(*std::min_element(clear.begin(), clear.end()), 0.0);
}

namespace {

/// The robot drives at 0.6 m/s (the actor asks 0.8) at someone walking at it at 1 m/s; the
/// true gap [m] when the shield first vetoes (-1: never), and the shield's veto count.
std::pair<double, int64_t> firstVetoGap(double robot_regard, double horizon = 1.0) {
  CrowdShieldSettings s;
  s.robot_regard = robot_regard;
  s.horizon = horizon;
  CrowdShield shield = makeShield(s);
  const Pedestrian walker = person(8.0, 10.0, -1.0, 0.0);  // on the robot's line, walking at it
  for (int k = 0; k < 30; ++k) {
    const double t = kDt * k;
    const RobotState robot = robotAt(4.0 + 0.6 * t, 10.0, 0.0, 0.6);
    Pedestrian now = walker;
    now.x += walker.vx * t;
    observe(&shield, t, robot.pose, {now});
    const ShieldDecision d = shield.filter(t, robot, 16.0, 10.0, 0.8, 0.0);
    if (k == 0) {
      EXPECT_FALSE(d.vetoed);  // first sighting: no velocity yet, and 3.6 m apart
    }
    if (d.vetoed) {
      EXPECT_GE(k, 1);
      EXPECT_LE(d.gap, 0.0);
      return {now.x - robot.pose.x - now.radius - 0.18, shield.vetoes()};
    }
  }
  return {-1.0, shield.vetoes()};
}

}  // namespace

TEST(CrowdShield, VetoesDrivingAtSomeoneWalkingAtTheRobot) {
  // the walker closes at 1.6 m/s and does not give way; the people the shield predicts give
  // way to the robot as the simulator's do, fully at robot_regard 1, so the alarm comes late
  // (measured at a 0.21 m gap), but before contact
  const auto [gap_full, vetoes_full] = firstVetoGap(1.0);
  EXPECT_GT(gap_full, 0.0);
  EXPECT_LT(gap_full, 1.0);
  EXPECT_EQ(vetoes_full, 1);
  // (all with a 1 s horizon) minding the robot less (0.5), they are predicted to come closer,
  // and the alarm comes earlier; not at all (0, the default): earlier still, but not before the
  // gap is within what the horizon closes as predicted (the walker at the speed prior's
  // 1.15 m/s, the robot speeding up to the 0.8 m/s asked: 1.95 m). Measured: 0.21, 0.53 and 1.81 m
  const auto [gap_default, vetoes_default] = firstVetoGap(0.5);
  const auto [gap_none, vetoes_none] = firstVetoGap(CrowdShieldSettings{}.robot_regard);
  EXPECT_EQ(CrowdShieldSettings{}.robot_regard, 0.0);
  EXPECT_GT(gap_default, gap_full);
  EXPECT_GT(gap_none, gap_default);
  EXPECT_LE(gap_none, 1.95);
  EXPECT_EQ(vetoes_default, 1);
  EXPECT_EQ(vetoes_none, 1);
  // the default 2 s horizon sees them coming sooner: before the gap is within 1 s's closing
  const auto [gap_long, vetoes_long] = firstVetoGap(0.0, CrowdShieldSettings{}.horizon);
  EXPECT_EQ(CrowdShieldSettings{}.horizon, 2.0);
  EXPECT_GT(gap_long, 1.95);
  EXPECT_EQ(vetoes_long, 1);
}

TEST(CrowdShield, PeopleTakeTheIntentTheSettingsName) {
  CrowdShieldSettings s;
  s.people_radius = 6.0;
  EXPECT_EQ(s.intent, PersonIntent::kHeading);  // the default (docs/studies/predictor_real_people.md)
  CrowdShield heading = makeShield(s);
  s.intent = PersonIntent::kSpeed;
  CrowdShield speed = makeShield(s);
  const Pose2D pose{5.0, 10.0, 0.0};
  // a slow walker 3 m ahead, someone standing, and a walker 8 m away (beyond people_radius)
  const std::vector<Pedestrian> start = {person(8.0, 10.0, 0.0, 0.5), person(5.0, 13.0, 0.0, 0.0),
                                         person(13.0, 10.0, -0.5, 0.0)};
  for (int k = 0; k < 8; ++k) {
    std::vector<Pedestrian> now = start;
    for (auto& p : now) {
      p.x += p.vx * kDt * k;
      p.y += p.vy * kDt * k;
    }
    observe(&speed, kDt * k, pose, now);
    observe(&heading, kDt * k, pose, now);
  }
  const double t = kDt * 7;
  const auto ps = speed.people(t, pose), ph = heading.people(t, pose);
  ASSERT_EQ(ps.size(), 2u);  // the far one is left out
  ASSERT_EQ(ph.size(), 2u);
  for (size_t i = 0; i < ps.size(); ++i) {
    const double sp = std::hypot(ps[i].vx, ps[i].vy);
    EXPECT_EQ(ph[i].v0, 0.0);  // "heading": no intent, walks on as it walks
    if (sp > 0.3) {            // the walker: on along its heading at the prior's speed
      EXPECT_NEAR(ps[i].v0, std::max(sp, 1.15), 1e-12);
      EXPECT_NEAR(ps[i].hx * sp, ps[i].vx, 1e-9);
      EXPECT_NEAR(ps[i].hy * sp, ps[i].vy, 1e-9);
    } else {
      EXPECT_LT(sp, 0.1);
    }
  }
  EXPECT_EQ(personIntentFrom("routes"), PersonIntent::kRoutes);
  EXPECT_STREQ(personIntentName(PersonIntent::kSpeed), "speed");
  EXPECT_THROW(personIntentFrom("goal"), std::invalid_argument);
}

TEST(CrowdShield, HeadingSpreadAlsoTriesThePeopleTurnedEitherWay) {
  // the robot stands; someone walks past it 0.7 m to one side (0.27 m clear as they walk:
  // people who do not mind the robot, for the geometry's sake), turned by 0.4 rad toward the
  // robot they would touch it within the second (measured: -0.06 m)
  CrowdShieldSettings s;
  s.robot_regard = 0.0;
  s.heading_spread = 0.0;
  CrowdShield plain = makeShield(s);
  s.heading_spread = 0.4;
  CrowdShield spread = makeShield(s);
  const RobotState robot = robotAt(5.0, 10.0, 0.0, 0.0);
  for (double side : {1.0, -1.0}) {  // left and right: the +- turns
    const std::vector<Pedestrian> people = {person(6.0, 10.0 + 0.7 * side, -1.0, 0.0)};
    const ShieldDecision a = plain.filterAmong(people, robot, 8.0, 10.0, 0.0, 0.0);
    const ShieldDecision b = spread.filterAmong(people, robot, 8.0, 10.0, 0.0, 0.0);
    EXPECT_FALSE(a.vetoed) << side;
    EXPECT_NEAR(a.gap, 0.27, 1e-9) << side;
    EXPECT_TRUE(b.vetoed) << side;
    EXPECT_LE(b.gap, 0.0) << side;
  }
  // the least gap over the three is never above the one as tracked
  const std::vector<Pedestrian> crowd = {person(7.0, 10.5, -0.8, 0.1), person(4.0, 12.0, 0.3, -0.9),
                                         person(3.0, 9.0, 1.0, 0.2)};
  for (double v : {0.0, 0.4, 0.8}) {
    const RobotState moving = robotAt(5.0, 10.0, 0.3, v);
    EXPECT_LE(spread.filterAmong(crowd, moving, 9.0, 11.0, v, 0.2).gap,
              plain.filterAmong(crowd, moving, 9.0, 11.0, v, 0.2).gap);
  }
  s.heading_spread = -0.1;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s.heading_spread = 4.0;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
}

TEST(CrowdShield, VetoHorizonJudgesTheActorsCommandOverItsFirstSecondsOnly) {
  // someone 2.5 m ahead walking at the robot at 1 m/s: the actor's 0.8 m/s meets them about
  // 1.5 s from now, within a 2 s horizon but not within its first second
  const RobotState robot = robotAt(5.0, 10.0, 0.0, 0.6);
  const std::vector<Pedestrian> people = {person(8.0, 10.0, -1.0, 0.0)};
  CrowdShieldSettings s;
  s.horizon = 2.0;
  CrowdShield whole = makeShield(s);
  EXPECT_EQ(whole.vetoSteps(), whole.steps());
  const ShieldDecision vetoed = whole.filterAmong(people, robot, 12.0, 10.0, 0.8, 0.0);
  EXPECT_TRUE(vetoed.vetoed);
  EXPECT_LE(vetoed.gap, 0.0);
  s.veto_horizon = 1.0;
  CrowdShield first = makeShield(s);
  EXPECT_EQ(first.steps(), 20);
  EXPECT_EQ(first.vetoSteps(), 10);
  const ShieldDecision stands = first.filterAmong(people, robot, 12.0, 10.0, 0.8, 0.0);
  EXPECT_FALSE(stands.vetoed);
  EXPECT_EQ(stands.v, 0.8);
  // the gap reported is the first second's: what a 1 s horizon alone predicts
  s = CrowdShieldSettings{};
  s.horizon = 1.0;
  CrowdShield one = makeShield(s);
  const ShieldDecision short_one = one.filterAmong(people, robot, 12.0, 10.0, 0.8, 0.0);
  EXPECT_FALSE(short_one.vetoed);
  EXPECT_NEAR(stands.gap, short_one.gap, 1e-9);
  EXPECT_GT(stands.gap, 0.0);
}

TEST(CrowdShield, SpreadRateCutsEachPredictedGapByItsTimeAhead) {
  // a standing robot asked to stand, someone standing 1 m to its side: the predicted gap is the
  // same at every step; with spread_rate it is cut by rate x (step's time ahead), least at the end
  const RobotState robot = robotAt(5.0, 10.0, 0.0, 0.0);
  const std::vector<Pedestrian> people = {person(5.0, 11.0, 0.0, 0.0)};
  CrowdShieldSettings s;
  s.horizon = 2.0;
  CrowdShield plain = makeShield(s);
  const ShieldDecision as_predicted = plain.filterAmong(people, robot, 12.0, 10.0, 0.0, 0.0);
  ASSERT_FALSE(as_predicted.vetoed);
  ASSERT_GT(as_predicted.gap, 0.4);
  s.spread_rate = 0.1;  // 0.2 m at 2 s: still clear
  CrowdShield spread = makeShield(s);
  const ShieldDecision cut = spread.filterAmong(people, robot, 12.0, 10.0, 0.0, 0.0);
  EXPECT_FALSE(cut.vetoed);
  EXPECT_NEAR(cut.gap, as_predicted.gap - 0.1 * 2.0, 1e-9);
  // a rate whose growth over the horizon exceeds the gap vetoes the same command
  s.spread_rate = (as_predicted.gap + 0.05) / 2.0;
  CrowdShield wide = makeShield(s);
  const ShieldDecision vetoed = wide.filterAmong(people, robot, 12.0, 10.0, 0.0, 0.0);
  EXPECT_TRUE(vetoed.vetoed);
  EXPECT_NEAR(vetoed.gap, -0.05, 1e-9);
  // the veto horizon judges the actor's gap over its own first second: cut by 1 s of growth
  s.veto_horizon = 1.0;
  CrowdShield first = makeShield(s);
  EXPECT_NEAR(first.filterAmong(people, robot, 12.0, 10.0, 0.0, 0.0).gap,
              as_predicted.gap - s.spread_rate * 1.0, 1e-9);
  // walls are where the map says: next to one, with the person farther, only the person's gap is cut
  const RobotState by_wall = robotAt(0.8, 10.0, 0.0, 0.0);  // the wall's face at x = 0.05 m
  const std::vector<Pedestrian> farther = {person(0.8, 11.5, 0.0, 0.0)};
  CrowdShieldSettings w;
  w.horizon = 2.0;
  const ShieldDecision wall_plain = makeShield(w).filterAmong(farther, by_wall, 12.0, 10.0, 0.0, 0.0);
  const double person_gap = 1.5 - 0.25 - DiffDriveSettings{}.radius;
  w.spread_rate = 0.1;  // the person's gap cut by 0.2 m: still more than the wall's
  const ShieldDecision wall_spread = makeShield(w).filterAmong(farther, by_wall, 12.0, 10.0, 0.0, 0.0);
  ASSERT_LT(wall_plain.gap, person_gap - 0.2);
  EXPECT_DOUBLE_EQ(wall_spread.gap, wall_plain.gap);
  w.spread_rate = 0.5;  // cut by 1 m at 2 s: below the wall's gap (the wall's force moves the person < 1 mm)
  EXPECT_NEAR(makeShield(w).filterAmong(farther, by_wall, 12.0, 10.0, 0.0, 0.0).gap, person_gap - 0.5 * 2.0, 0.005);
}

TEST(CrowdShield, SpreadRateIsAPreferenceThatGivesWayWhenNothingKeepsClearOfIt) {
  // eight people standing in a ring 1 m around a standing robot: as predicted, standing touches
  // no one; with every person grown by 0.5 m/s every candidate touches someone within 2 s
  const RobotState robot = robotAt(10.0, 10.0, 0.0, 0.0);
  std::vector<Pedestrian> ring;
  for (int i = 0; i < 8; ++i) ring.push_back(person(10.0 + std::cos(i * kPi / 4), 10.0 + std::sin(i * kPi / 4), 0.0, 0.0));
  CrowdShieldSettings s;
  s.horizon = 2.0;
  CrowdShield plain = makeShield(s);
  s.spread_rate = 0.5;
  CrowdShield spread = makeShield(s);
  // the actor asks to stand: touches no one as predicted, so it stands (not vetoed), its gap the grown one
  const ShieldDecision stand = spread.filterAmong(ring, robot, 15.0, 10.0, 0.0, 0.0);
  EXPECT_FALSE(stand.vetoed);
  EXPECT_EQ(stand.v, 0.0);
  EXPECT_EQ(stand.w, 0.0);
  EXPECT_LT(stand.gap, 0.0);
  EXPECT_EQ(spread.vetoes(), 0);
  // the actor drives into the ring: the replacement is the one chosen without the spread
  for (const double w : {0.0, 0.5, -0.8}) {
    const ShieldDecision a = plain.filterAmong(ring, robot, 15.0, 10.0, 1.0, w);
    const ShieldDecision b = spread.filterAmong(ring, robot, 15.0, 10.0, 1.0, w);
    ASSERT_TRUE(a.vetoed);
    EXPECT_TRUE(b.vetoed);
    EXPECT_EQ(a.v, b.v);
    EXPECT_EQ(a.w, b.w);
  }
}

TEST(CrowdShield, RejectsBadSettingsAndInput) {
  CrowdShieldSettings s;
  s.horizon = 0.0;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s = CrowdShieldSettings{};
  s.veto_horizon = -0.1;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s.veto_horizon = s.horizon + 0.1;  // beyond the horizon
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s.veto_horizon = NAN;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s = CrowdShieldSettings{};
  s.margin = -0.1;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s = CrowdShieldSettings{};
  s.spread_rate = -0.1;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s.spread_rate = NAN;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s = CrowdShieldSettings{};
  s.robot_regard = -0.1;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s.robot_regard = 1.5;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s.robot_regard = NAN;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s = CrowdShieldSettings{};
  s.ranking.v_samples = 0;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  s = CrowdShieldSettings{};
  s.tracker.gate = 0.0;
  EXPECT_THROW(makeShield(s), std::invalid_argument);
  EXPECT_THROW(CrowdShield(nullptr, CrowdShieldSettings{}, CrowdSettings{}, DiffDriveSettings{}, kDt),
               std::invalid_argument);
  EXPECT_THROW(CrowdShield(room(), CrowdShieldSettings{}, CrowdSettings{}, DiffDriveSettings{}, 0.0),
               std::invalid_argument);
  CrowdShield shield = makeShield();
  const RobotState ok = robotAt(5.0, 10.0, 0.0, 0.0);
  EXPECT_THROW(shield.filter(0.0, ok, NAN, 10.0, 0.5, 0.0), std::invalid_argument);
  EXPECT_THROW(shield.filter(0.0, ok, 8.0, 10.0, 0.5, INFINITY), std::invalid_argument);
  EXPECT_THROW(shield.filter(NAN, ok, 8.0, 10.0, 0.5, 0.0), std::invalid_argument);
  EXPECT_THROW(shield.filter(0.0, robotAt(5.0, NAN, 0.0, 0.0), 8.0, 10.0, 0.5, 0.0), std::invalid_argument);
  EXPECT_EQ(shield.cycles(), 0);  // refused calls are not counted
}
