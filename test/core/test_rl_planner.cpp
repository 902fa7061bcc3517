// The RL planner's run-time pieces: scan checks and layout, the final-approach rule, the
// safetensors reader and the planner's scan history.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "rl2/final_approach.h"
#include "rl2/rl_planner.h"
#include "rl2/safetensors.h"
#include "rl2/scan_input.h"

namespace {

const float kInf = std::numeric_limits<float>::infinity();
const float kNan = std::numeric_limits<float>::quiet_NaN();

TEST(ScanInput, ProblemsAreNamed) {
  std::vector<float> r(360, 2.0f);
  EXPECT_EQ(rl2::scanProblem(r.data(), r.size(), -M_PI, M_PI / 180), "");
  EXPECT_EQ(rl2::scanProblem(r.data(), 0, -M_PI, M_PI / 180), "no readings");
  EXPECT_NE(rl2::scanProblem(r.data(), r.size(), NAN, M_PI / 180).find("angle_min"), std::string::npos);
  EXPECT_NE(rl2::scanProblem(r.data(), r.size(), -M_PI, 0.0), "");
  for (int i = 0; i < 180; ++i) r[i] = kNan;  // exactly half: still usable
  EXPECT_EQ(rl2::scanProblem(r.data(), r.size(), -M_PI, M_PI / 180), "");
  r[180] = kNan;
  EXPECT_EQ(rl2::scanProblem(r.data(), r.size(), -M_PI, M_PI / 180), "50% of 360 readings NaN");
}

TEST(ScanInput, LayoutIsResampledByAngle) {
  std::vector<float> ref(360);
  for (int i = 0; i < 360; ++i) ref[i] = 0.5f + 0.01f * i;
  // the training layout is copied as is
  EXPECT_EQ(rl2::toTrainingLayout(ref.data(), 360, -M_PI, 2 * M_PI / 360, 360), ref);
  // 720 beams at half the increment: every other one
  std::vector<float> fine(720);
  for (int i = 0; i < 720; ++i) fine[i] = ref[i / 2];
  EXPECT_EQ(rl2::toTrainingLayout(fine.data(), 720, -M_PI, M_PI / 360, 360), ref);
  // starting at 0 rad: the same readings rolled by half a turn
  std::vector<float> rolled(360);
  for (int i = 0; i < 360; ++i) rolled[i] = ref[(i + 180) % 360];
  EXPECT_EQ(rl2::toTrainingLayout(rolled.data(), 360, 0.0, 2 * M_PI / 360, 360), ref);
  // the front half only: the back reads +Inf
  const auto front = rl2::toTrainingLayout(ref.data() + 90, 180, -M_PI / 2, 2 * M_PI / 360, 360);
  for (int i = 0; i < 360; ++i) {
    if (i >= 90 && i < 270) EXPECT_EQ(front[i], ref[i]) << i;
    else EXPECT_EQ(front[i], kInf) << i;
  }
}

// A laser at `mount` (base frame) in a round room of radius R centred on the base: each
// beam's range to the wall, by solving |mount + r * dir| = R (the reference).
std::vector<float> roomScan(const rl2::Pose2D& mount, double angle_min, double inc, int n, double R) {
  std::vector<float> out(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double a = mount.yaw + angle_min + inc * j, dx = std::cos(a), dy = std::sin(a);
    const double b = mount.x * dx + mount.y * dy, c = mount.x * mount.x + mount.y * mount.y - R * R;
    out[j] = static_cast<float>(-b + std::sqrt(b * b - c));
  }
  return out;
}

TEST(ScanInput, AnyLaserInTheBaseLayout) {
  const double R = 3.0, step = 2 * M_PI / 360;
  // the training layout at the centre: copied bit for bit, all seen
  std::vector<float> ref(360);
  for (int i = 0; i < 360; ++i) ref[i] = 0.5f + 0.01f * i;
  const rl2::LayoutScan same = rl2::toBaseLayout(ref.data(), 360, -M_PI, step, rl2::Pose2D{}, 360, 6.0);
  EXPECT_EQ(same.ranges, ref);
  EXPECT_TRUE(same.all_seen());
  // lgfloor's Hokuyo: 512 beams over 180 degrees, 0.135 m ahead of the centre
  const rl2::Pose2D fwd{0.135, 0.0, 0.0};
  const double inc = M_PI / 511;
  const auto hokuyo = roomScan(fwd, -M_PI / 2, inc, 512, R);
  const rl2::LayoutScan h = rl2::toBaseLayout(hokuyo.data(), 512, -M_PI / 2, inc, fwd, 360, 6.0);
  int seen = 0;
  for (int i = 0; i < 360; ++i) {
    const double theta = -M_PI + step * i;
    // the beam toward a bearing's far point (6 m): a little wider than +-90 deg seen from the centre
    const double phi = std::atan2(6.0 * std::sin(theta), 6.0 * std::cos(theta) - 0.135);
    const bool inside = std::abs(phi) <= M_PI / 2 + inc / 2;
    EXPECT_EQ(h.seen[i] != 0, inside) << i;
    if (inside) EXPECT_NEAR(h.ranges[i], R, 1e-4) << i;  // every point is R from the centre
    else EXPECT_EQ(h.ranges[i], kInf) << i;
    seen += h.seen[i];
  }
  EXPECT_NEAR(seen, 177, 1);  // +-88.7 deg: from the centre the sweep ahead looks narrower
  EXPECT_FALSE(h.all_seen());
  // upside down and turned half a turn (a negative increment), the full circle: all seen at R
  const rl2::Pose2D flipped{-0.1, 0.05, M_PI};
  const auto back = roomScan(flipped, M_PI, -step / 2, 720, R);
  const rl2::LayoutScan f = rl2::toBaseLayout(back.data(), 720, M_PI, -step / 2, flipped, 360, 6.0);
  EXPECT_TRUE(f.all_seen());
  for (int i = 0; i < 360; ++i) EXPECT_NEAR(f.ranges[i], R, 1e-4) << i;
  // a 270-degree laser facing left: the unseen quarter is the right-hand one
  const rl2::Pose2D left{0.0, 0.0, M_PI / 2};
  const auto wide = roomScan(left, -3 * M_PI / 4, step, 271, R);
  const rl2::LayoutScan w = rl2::toBaseLayout(wide.data(), 271, -3 * M_PI / 4, step, left, 360, 6.0);
  for (int i = 0; i < 360; ++i) {
    const double theta = -M_PI + step * i;  // unseen: bearings within 45 deg of -90 deg (a beam's width less)
    if (std::abs(theta + M_PI / 2) < M_PI / 4 - step) EXPECT_FALSE(w.seen[i]) << i;
    if (std::abs(theta + M_PI / 2) > M_PI / 4 + step) EXPECT_TRUE(w.seen[i]) << i;
  }
  // an obstacle close to an offset laser lands at its own bearing from the centre: a post
  // 0.3 m left of the Hokuyo reads 0.33 m at 66 deg, not at the laser's 90 deg beam
  std::vector<float> post = hokuyo;
  post[511] = 0.3f;  // the laser's +90 deg beam
  const rl2::LayoutScan p = rl2::toBaseLayout(post.data(), 512, -M_PI / 2, inc, fwd, 360, 6.0);
  const int k = static_cast<int>(std::lround((std::atan2(0.3, 0.135) + M_PI) / step));
  EXPECT_NEAR(p.ranges[k], std::hypot(0.3, 0.135), 1e-5);
  EXPECT_NEAR(p.ranges[268], R, 1e-4);  // 88 deg from the centre: the wall
}

TEST(ScanInput, SanitizedAsRep117) {
  std::vector<float> r = {0.0f, 0.05f, 0.1f, 3.0f, 6.0f, 6.5f, kInf, -kInf, kNan};
  EXPECT_EQ(rl2::sanitizeScan(r.data(), r.size(), 0.1, 6.0), 3u);
  EXPECT_TRUE(std::isnan(r[0]) && std::isnan(r[1]));
  EXPECT_EQ(r[2], 0.1f);
  EXPECT_EQ(r[4], 6.0f);
  EXPECT_EQ(r[5], kInf);
  EXPECT_EQ(r[6], kInf);
  EXPECT_EQ(r[7], -kInf);
  EXPECT_TRUE(std::isnan(r[8]));
}

TEST(ScanInput, Normalization) {
  std::vector<float> r = {3.0f, kInf, kNan, -kInf, -0.5f, 7.0f, 0.0f};
  rl2::normalizeScan(r.data(), r.size(), 6.0);
  const std::vector<float> expect = {0.5f, 1.0f, 1.0f, 0.0f, 0.0f, 1.0f, 0.0f};
  EXPECT_EQ(r, expect);
}

TEST(FinalApproach, Rules) {
  const rl2::FinalApproach fa;
  EXPECT_EQ(fa.filter(0.7, -0.3, 3.0, 0.5), std::make_pair(0.7, -0.3));   // far: untouched
  EXPECT_EQ(fa.filter(0.5, 0.0, -0.6, -0.6), std::make_pair(0.0, -1.0));  // behind right: turn right
  const auto [v, w] = fa.filter(1.0, 0.0, 1.0, 0.5);
  const double r = (1.0 + 0.25) / (2 * 0.5);
  EXPECT_NEAR(v, 0.8 * r, 1e-12);
  EXPECT_NEAR(w, v / r, 1e-12);
  rl2::FinalApproachSettings bad;
  bad.arc_margin = 0;
  EXPECT_THROW(rl2::FinalApproach{bad}, std::invalid_argument);
}

// a safetensors file written here by hand: one 2x2 tensor and metadata
std::string safetensorsBytes(const std::string& header, const std::vector<float>& data) {
  std::string out(8, '\0');
  uint64_t n = header.size();
  for (int b = 0; b < 8; ++b) out[b] = static_cast<char>((n >> (8 * b)) & 0xff);
  out += header;
  out.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(float));
  return out;
}

TEST(Safetensors, ReadsF32TensorsAndMetadata) {
  const std::string h =
      R"({"w":{"dtype":"F32","shape":[2,2],"data_offsets":[0,16]},"__metadata__":{"beams":"360","note":"a \"q\""}})";
  const auto f = rl2::parseSafetensors(safetensorsBytes(h, {1, 2, 3, 4}), "mem");
  ASSERT_EQ(f.tensors.count("w"), 1u);
  EXPECT_EQ(f.tensors.at("w").shape, (std::vector<int>{2, 2}));
  EXPECT_EQ(f.tensors.at("w").values, (std::vector<float>{1, 2, 3, 4}));
  EXPECT_EQ(f.metadata.at("beams"), "360");
  EXPECT_EQ(f.metadata.at("note"), "a \"q\"");
}

TEST(Safetensors, RejectsBrokenFiles) {
  const std::vector<float> d = {1, 2, 3, 4};
  auto bad = [&](const std::string& header, const std::string& why) {
    try {
      rl2::parseSafetensors(safetensorsBytes(header, d), "f.safetensors");
      ADD_FAILURE() << "accepted: " << header;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("f.safetensors"), std::string::npos);
    }
  };
  bad(R"({"w":{"dtype":"F16","shape":[2,2],"data_offsets":[0,8]}})", "F16");
  bad(R"({"w":{"dtype":"F32","shape":[2,3],"data_offsets":[0,16]}})", "do not fit");
  bad(R"({"w":{"dtype":"F32","shape":[2,2],"data_offsets":[0,32]}})", "do not fit");
  bad(R"({"w":{"dtype":"F32","shape":[2,2]}})", "data_offsets");
  bad(R"({"w":{"dtype":"F32","shape":[2,2],"data_offsets":[0,16]})", "bad JSON");
  bad(R"([1,2])", "not a JSON object");
  EXPECT_THROW(rl2::parseSafetensors("abc", "x"), std::runtime_error);
  EXPECT_THROW(rl2::readSafetensors("/nonexistent/model.safetensors"), std::runtime_error);
}

rl2::WeightMap randomWeights(int beams) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 0.05f);
  rl2::WeightMap w;
  const int n2 = ((beams - 5) / 2 + 1 - 3) / 2 + 1;
  auto t = [&](std::vector<int> shape) {
    rl2::WeightTensor x;
    x.shape = shape;
    size_t c = 1;
    for (int d : shape) c *= d;
    for (size_t i = 0; i < c; ++i) x.values.push_back(n(rng));
    return x;
  };
  for (std::string p : {"actor.", "critic."}) {
    w[p + "conv1.weight"] = t({32, 3, 5});
    w[p + "conv1.bias"] = t({32});
    w[p + "conv2.weight"] = t({32, 32, 3});
    w[p + "conv2.bias"] = t({32});
    w[p + "fc1.weight"] = t({256, 32 * n2});
    w[p + "fc1.bias"] = t({256});
    w[p + "fc2.weight"] = t({128, 260});
    w[p + "fc2.bias"] = t({128});
    w[p + "head.weight"] = t({p == "actor." ? 2 : 1, 128});
    w[p + "head.bias"] = t({p == "actor." ? 2 : 1});
  }
  return w;
}

TEST(RlPlanner, HistoryKeepsTheLastFramesAndBadScansAreNotAdded) {
  rl2::RlPlannerSettings s;
  s.network.beams = 36;
  rl2::RlPlanner planner(s, randomWeights(36));
  EXPECT_THROW(planner.act(1, 0, 0, 0), std::logic_error);
  const double inc = 2 * M_PI / 36;
  for (float r : {1.0f, 2.0f, 3.0f, 4.0f}) {
    std::vector<float> scan(36, r);
    planner.pushScan(scan.data(), scan.size(), -M_PI, inc);
  }
  EXPECT_FLOAT_EQ(planner.frames()[0], 2.0f / 6);
  EXPECT_FLOAT_EQ(planner.frames()[36], 3.0f / 6);
  EXPECT_FLOAT_EQ(planner.frames()[72], 4.0f / 6);
  std::vector<float> broken(36, kNan);
  EXPECT_THROW(planner.pushScan(broken.data(), broken.size(), -M_PI, inc), std::invalid_argument);
  EXPECT_FLOAT_EQ(planner.frames()[72], 4.0f / 6);  // not added
  const auto [v, wv] = planner.act(5.0, 0.3, 0.2, 0.0);
  EXPECT_GE(v, 0.0);
  EXPECT_LE(v, s.network.v_max);
  EXPECT_LE(std::abs(wv), s.network.w_max);
  EXPECT_EQ(planner.act(-0.5, 0.1, 0.2, 0.0), std::make_pair(0.0, 1.0));  // the final-approach rule is on
  EXPECT_THROW(planner.act(NAN, 0, 0, 0), std::invalid_argument);
  planner.reset();
  EXPECT_FALSE(planner.hasScan());
}

TEST(RlPlanner, FrameStrideStacksEveryStrideThScan) {
  rl2::RlPlannerSettings s;
  s.network.beams = 36;
  s.frame_stride = 2;  // frames: scans t-4, t-2, t
  rl2::RlPlanner planner(s, randomWeights(36));
  const double inc = 2 * M_PI / 36;
  auto push = [&](float r) {
    std::vector<float> scan(36, r);
    planner.pushScan(scan.data(), scan.size(), -M_PI, inc);
  };
  push(1.0f);  // the first scan fills the whole history
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(planner.frames()[36 * k], 1.0f / 6);
  for (float r : {1.5f, 2.0f, 2.5f, 3.0f, 3.5f, 4.0f}) push(r);
  EXPECT_FLOAT_EQ(planner.frames()[0], 2.0f / 6);
  EXPECT_FLOAT_EQ(planner.frames()[36], 3.0f / 6);
  EXPECT_FLOAT_EQ(planner.frames()[72], 4.0f / 6);
  s.frame_stride = 0;
  EXPECT_THROW(rl2::RlPlanner(s, randomWeights(36)), std::invalid_argument);
}

TEST(RlPlanner, ACopyOfTheNetworkScoresTheFramesAsThePlannerDoes) {
  // the local planner nodelet scores ~score_goals on a copy of the network from a copy of the
  // frames, outside its lock: the values must be the planner's own
  rl2::RlPlannerSettings s;
  s.network.beams = 36;
  rl2::RlPlanner planner(s, randomWeights(36));
  rl2::PolicyNetwork copy = planner.network();
  const double inc = 2 * M_PI / 36;
  for (float r : {1.0f, 2.5f, 4.0f}) {
    std::vector<float> scan(36);
    for (int i = 0; i < 36; ++i) scan[i] = r + 0.05f * i;
    planner.pushScan(scan.data(), scan.size(), -M_PI, inc);
  }
  rl2::PolicyNetwork::RowMatrix goals(4, 2);
  goals << 3.0f, 0.0f, -1.0f, 2.0f, 0.5f, -0.5f, 8.0f, 8.0f;
  const std::vector<float> frames = planner.frames();
  const Eigen::VectorXf mine = planner.scoreGoals(goals, 0.4, -0.2);
  const Eigen::VectorXf theirs = copy.criticValues(frames.data(), goals, Eigen::Vector2f(0.4f, -0.2f));
  ASSERT_EQ(mine.size(), 4);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(mine[k], theirs[k]) << k;
  EXPECT_NE(mine[0], mine[3]);  // the goals matter (a test that could not fail otherwise)
}

}  // namespace
