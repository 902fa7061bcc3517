#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rl2/likelihood_field.h"
#include "rl2/map_loader.h"
#include "rl2/rng.h"
#include "rl2/navigation_field.h"
#include "rl2/particle_filter.h"
#include "rl2/ray_caster.h"
#include "rl2/world.h"

using namespace rl2;

namespace {

std::shared_ptr<const OccupancyGrid> scene(const char* name) {
  return std::make_shared<const OccupancyGrid>(loadMap(std::string(RL2_SOURCE_DIR) + "/maps/" + name + ".yaml"));
}

/// The settings of config/localizer.yaml: amcl's defaults with the odometry noise and
/// the laser model matched to the simulated Turtlebot and its lidar.
ParticleFilterSettings tuned() {
  ParticleFilterSettings s;
  s.odom = MotionNoise{0.1, 0.02, 0.1, 0.02};
  s.laser.sigma_hit = 0.15;
  s.laser_max_beams = 60;
  s.update_min_d = 0.1;
  s.update_min_a = 0.1;
  return s;
}

/// A robot in an empty scene driving toward `goal` along the geodesic field.
struct Drive {
  Drive(std::shared_ptr<const OccupancyGrid> g, Pose2D start, double gx, double gy, uint64_t seed)
      : world(g, WorldSettings{}, {}, 0, {start}, seed), nav(world.distanceField(), gx, gy, 0.5, 0.3) {}
  void step() {
    const Pose2D p = world.robot(0).pose;
    double best = std::numeric_limits<double>::infinity(), heading = p.yaw;
    for (int k = 0; k < 16; ++k) {
      const double a = -M_PI + k * M_PI / 8;
      const double d = nav.distance(p.x + 0.5 * std::cos(a), p.y + 0.5 * std::sin(a));
      if (d < best) {
        best = d;
        heading = a;
      }
    }
    const double e = normalizeAngle(heading - p.yaw);
    const double cmd[2] = {std::fabs(e) < 0.5 ? 0.5 : 0.05, 2.0 * e};
    world.step(cmd);
  }
  ScanData scan() const {
    ScanData s;
    s.ranges = world.scans().data();
    s.count = world.settings().lidar.beams;
    const ScanGeometry g = world.settings().lidar.geometry();
    s.angle_min = g.angle_min;
    s.angle_increment = g.angle_increment;
    s.range_min = world.settings().lidar.range_min;
    s.range_max = world.settings().lidar.range_max;
    return s;
  }
  double error(const ParticleFilter& pf) const {
    const Pose2D& t = world.robot(0).pose;
    return std::hypot(pf.estimate().mean.x - t.x, pf.estimate().mean.y - t.y);
  }
  double yawError(const ParticleFilter& pf) const {
    return std::fabs(normalizeAngle(pf.estimate().mean.yaw - world.robot(0).pose.yaw));
  }
  World world;
  NavigationField nav;
};

void trackingAccuracy(const char* name, Pose2D start, double gx, double gy) {
  auto g = scene(name);
  Drive d(g, start, gx, gy, 1);
  ParticleFilterSettings s = tuned();
  s.update_min_d = 0.05;  // >= 500 updates over the route
  s.update_min_a = 0.05;
  ParticleFilter pf(g, s);
  const double cov[9] = {0.25, 0, 0, 0, 0.25, 0, 0, 0, std::pow(M_PI / 12, 2)};
  pf.setPose(start, cov);
  double sum = 0, sum_yaw = 0;
  int n = 0;
  for (int k = 0; k < 1500; ++k) {
    d.step();
    if (pf.update(d.world.odometry(0).pose(), d.scan())) {
      sum += d.error(pf);
      sum_yaw += d.yawError(pf);
      ++n;
    }
  }
  ASSERT_GE(n, 500);
  const double mean = sum / n, mean_yaw = sum_yaw / n * 180.0 / M_PI;
  ::testing::Test::RecordProperty("mean_position_error_m", std::to_string(mean));
  ::testing::Test::RecordProperty("mean_yaw_error_deg", std::to_string(mean_yaw));
  std::printf("%s: %d updates, mean error %.3f m, %.2f deg\n", name, n, mean, mean_yaw);
  EXPECT_LE(mean, 0.10);
  EXPECT_LE(mean_yaw, 3.0);
}

}  // namespace

TEST(ParticleFilter, TracksInCorridor) { trackingAccuracy("corridor", Pose2D{4.5, 6.0, 0.0}, 59.0, 6.0); }

TEST(ParticleFilter, TracksInSupermarket) {
  trackingAccuracy("supermarket", Pose2D{33.0, 3.5, M_PI / 2}, 6.1, 28.0);
}

void globalConvergence(bool beamskip) {
  auto g = scene("supermarket");
  Drive d(g, Pose2D{33.0, 3.5, M_PI / 2}, 6.1, 28.0, 3);
  ParticleFilterSettings st = tuned();
  st.do_beamskip = beamskip;
  ParticleFilter pf(g, st);
  pf.globalLocalization();
  EXPECT_EQ(pf.numParticles(), 5000);
  int converged_at = -1;
  for (int k = 0; k < 1000 && pf.updates() < 200; ++k) {
    d.step();
    if (!pf.update(d.world.odometry(0).pose(), d.scan())) continue;
    if (pf.updates() % 20 == 0) {
      std::printf("global: update %ld, %d particles, error %.2f m, cluster weight %.2f\n", pf.updates(),
                  pf.numParticles(), d.error(pf), pf.estimate().weight);
    }
    if (converged_at < 0 && d.error(pf) < 0.3 && pf.estimate().weight > 0.9) converged_at = static_cast<int>(pf.updates());
  }
  ASSERT_GT(converged_at, 0) << "no convergence in " << pf.updates() << " updates";
  EXPECT_LT(d.error(pf), 0.3);
  EXPECT_LT(pf.numParticles(), 1500);  // KLD: far fewer particles once converged
  EXPECT_GE(pf.numParticles(), tuned().min_particles);
}

TEST(ParticleFilter, GlobalLocalizationConvergesInSupermarketAndKldShrinks) { globalConvergence(false); }
// Uniform particles disagree with the map on most beams: the error threshold keeps the
// update on all beams until the filter has converged.
TEST(ParticleFilter, GlobalLocalizationConvergesWithBeamSkipping) { globalConvergence(true); }

/// Beams [from, from + count) of the scan replaced by `range` (an unmapped obstacle).
std::vector<float> occlude(const ScanData& scan, int from, int count, float range) {
  std::vector<float> r(scan.ranges, scan.ranges + scan.count);
  for (int i = from; i < from + count; ++i) r[i % scan.count] = range;
  return r;
}

TEST(ParticleFilter, BeamSkippingLeavesOutWhatTheMapDoesNotExplain) {
  auto g = scene("supermarket");
  Drive d(g, Pose2D{20.0, 17.2, 0.3}, 6.1, 28.0, 5);  // an open aisle crossing
  ParticleFilterSettings st = tuned();
  st.do_beamskip = true;
  const double cov[9] = {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.001};
  ScanData scan = d.scan();
  // Reference: what skipping would leave out, computed directly from the particles.
  ParticleFilter pf(g, st);
  pf.setPose(d.world.robot(0).pose, cov);
  pf.sensorUpdate(scan);
  const int all = pf.beamsUsed() + pf.beamsSkipped();
  EXPECT_EQ(all, st.laser_max_beams);
  EXPECT_LE(pf.beamsSkipped(), 2) << "the map explains a clean scan";
  // A person 0.6 m away fills 60 of the 360 beams (1/6 of the selected ones).
  const std::vector<float> person = occlude(scan, 100, 60, 0.6f);
  scan.ranges = person.data();
  pf.setPose(d.world.robot(0).pose, cov);
  pf.sensorUpdate(scan);
  EXPECT_EQ(pf.beamsUsed() + pf.beamsSkipped(), all);
  EXPECT_GE(pf.beamsSkipped(), all / 6 - 1);
  EXPECT_LE(pf.beamsSkipped(), all / 6 + 3);
  // Off: every selected beam counts.
  ParticleFilterSettings off = st;
  off.do_beamskip = false;
  ParticleFilter plain(g, off);
  plain.setPose(d.world.robot(0).pose, cov);
  plain.sensorUpdate(scan);
  EXPECT_EQ(plain.beamsSkipped(), 0);
  EXPECT_EQ(plain.beamsUsed(), all);
  // Surrounded: more than beam_skip_error_threshold of the beams disagree, so all count.
  const std::vector<float> crowd = occlude(d.scan(), 0, 360, 0.6f);
  scan.ranges = crowd.data();
  pf.setPose(d.world.robot(0).pose, cov);
  pf.sensorUpdate(scan);
  EXPECT_EQ(pf.beamsSkipped(), 0);
  EXPECT_EQ(pf.beamsUsed(), all);
}

/// People step around a well-localized robot and hide 70 % of the beams at once (below the
/// all-beams fallback); beam skipping leaves them out. The injection's averages per beam used
/// (recovery_per_beam) see a cloud that still explains what it weighs and inject nothing;
/// amcl's sum over the beams falls with the beam count and injects random particles into a
/// filter that tracks (in the airport benchmark at git 729343f this jumped the estimate 32 m
/// from a 0.1 m error).
TEST(ParticleFilter, PeopleHidingWallsDoNotTriggerInjection) {
  auto run = [](bool per_beam, double* max_injection, double* max_error) {
    auto g = scene("supermarket");
    Drive d(g, Pose2D{20.0, 17.2, 0.3}, 6.1, 28.0, 5);
    ParticleFilterSettings st = tuned();
    st.do_beamskip = true;
    st.recovery_per_beam = per_beam;
    ParticleFilter pf(g, st);
    const double cov[9] = {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.001};
    pf.setPose(d.world.robot(0).pose, cov);
    *max_injection = *max_error = 0.0;
    int updates = 0;
    for (int k = 0; k < 400 && updates < 50; ++k) {
      d.step();
      const int hidden = updates >= 15 ? 252 : 0;  // of 360 beams, all at once, the arc moving
      const std::vector<float> r = occlude(d.scan(), 7 * updates, hidden, 0.6f);
      ScanData scan = d.scan();
      scan.ranges = r.data();
      if (!pf.update(d.world.odometry(0).pose(), scan)) continue;
      ++updates;
      *max_injection = std::max(*max_injection, pf.injectionProbability());
      *max_error = std::max(*max_error, d.error(pf));
    }
    ASSERT_EQ(updates, 50);
  };
  double inj = 0, err = 0, amcl_inj = 0, amcl_err = 0;
  run(true, &inj, &err);
  run(false, &amcl_inj, &amcl_err);
  std::printf("max injection probability per beam %.3f (error %.2f m), amcl %.3f (error %.2f m)\n", inj, err,
              amcl_inj, amcl_err);
  // amcl's probability is bounded by ~alpha_fast x the drop per resampling (it restarts the
  // averages after each injection), so 0.03 is a clear injection there (0.037 on this drive;
  // 0.04+ on the slightly different route the 8-connected field of git db58f2b and before gave).
  EXPECT_LT(inj, 0.025);
  EXPECT_LT(err, 0.3);
  EXPECT_GT(amcl_inj, 0.03) << "the reference (amcl's averages) should inject here";
}

TEST(ParticleFilter, KidnappedRobotRecoversThroughRandomInjection) {
  auto g = scene("supermarket");
  Drive d(g, Pose2D{33.0, 3.5, M_PI / 2}, 6.1, 28.0, 3);
  ParticleFilter pf(g, tuned());
  const double cov[9] = {0.05, 0, 0, 0, 0.05, 0, 0, 0, 0.01};
  pf.setPose(d.world.robot(0).pose, cov);
  for (int k = 0; k < 50; ++k) {
    const double cmd[2] = {0.3, 0.0};
    d.world.step(cmd);
    pf.update(d.world.odometry(0).pose(), d.scan());
  }
  ASSERT_LT(d.error(pf), 0.2);
  // Carried ~6 m to the produce corner (a distinctive place: kidnapping into one of the
  // look-alike aisles is perceptually aliased and cannot be recovered by any localizer).
  d.world.resetRobot(0, Pose2D{39.1, 8.0, M_PI / 2});
  const long kidnapped_at = pf.updates();
  long recovered = -1;
  for (int k = 0; k < 1500 && recovered < 0; ++k) {
    const double cmd[2] = {0.0, 0.6};
    d.world.step(cmd);
    if (pf.update(d.world.odometry(0).pose(), d.scan()) && d.error(pf) < 0.3) recovered = pf.updates();
  }
  ASSERT_GT(recovered, 0) << "not recovered";
  std::printf("kidnapped: recovered after %ld updates\n", recovered - kidnapped_at);
  EXPECT_LT(recovered - kidnapped_at, 300);
}

TEST(ParticleFilter, TruePoseIsMostLikelyAndKernelsAgree) {
  auto g = scene("supermarket");
  Drive d(g, Pose2D{20.0, 17.2, 0.3}, 6.1, 28.0, 5);
  ParticleFilter pf(g, tuned());
  const Pose2D t = d.world.robot(0).pose;
  std::vector<double> poses = {t.x, t.y, t.yaw};
  for (double o : {-0.3, -0.15, 0.15, 0.3}) {
    poses.insert(poses.end(), {t.x + o, t.y, t.yaw});
    poses.insert(poses.end(), {t.x, t.y + o, t.yaw});
    poses.insert(poses.end(), {t.x, t.y, t.yaw + o / 3});
  }
  const int n = static_cast<int>(poses.size() / 3);
  std::vector<double> ref(n), got(n);
  setSimdLevel(SimdLevel::kScalar);
  pf.likelihoods(poses.data(), n, d.scan(), ref.data());
  for (int i = 1; i < n; ++i) EXPECT_GT(ref[0], ref[i]) << i;
  for (const SimdLevel level : {SimdLevel::kAvx2, SimdLevel::kAvx512}) {
    if (setSimdLevel(level) != level) continue;
    pf.likelihoods(poses.data(), n, d.scan(), got.data());
    for (int i = 0; i < n; ++i) EXPECT_NEAR(got[i], ref[i], 1e-4 * ref[i]) << i;
  }
  setSimdLevel(SimdLevel::kAuto);
}

TEST(ParticleFilter, LikelihoodsLeaveTheFilterUntouched) {
  // The mode switcher's veto scores poses between updates: the filter must run as if it had not.
  auto g = scene("supermarket");
  ParticleFilterSettings st = tuned();
  st.do_beamskip = true;  // the state likelihoods() must not disturb: the skipped beams
  Drive d(g, Pose2D{20.0, 17.2, 0.3}, 6.1, 28.0, 5);
  ParticleFilter a(g, st), b(g, st);
  const double cov[9] = {0.04, 0, 0, 0, 0.04, 0, 0, 0, 0.01};
  a.setPose(d.world.robot(0).pose, cov);
  b.setPose(d.world.robot(0).pose, cov);
  int updates = 0;
  for (int k = 0; k < 300 && updates < 30; ++k) {
    d.step();
    const bool ua = a.update(d.world.odometry(0).pose(), d.scan());
    const Pose2D t = d.world.robot(0).pose;
    const double poses[6] = {t.x, t.y, t.yaw, t.x + 1.0, t.y, t.yaw};
    double lik[2];
    b.likelihoods(poses, 2, d.scan(), lik);  // before and after b's update: a never scores
    const bool ub = b.update(d.world.odometry(0).pose(), d.scan());
    b.likelihoods(poses, 2, d.scan(), lik);
    ASSERT_EQ(ua, ub) << k;
    updates += ua;
    EXPECT_GT(lik[0], lik[1]);
  }
  ASSERT_EQ(updates, 30);
  ASSERT_EQ(a.particles(), b.particles());
  EXPECT_EQ(a.beamsUsed(), b.beamsUsed());
}

TEST(LikelihoodField, BeamSkipCountsMatchDistanceLookupsAndKernelsAgree) {
  auto g = scene("supermarket");
  LaserModelSettings laser;
  const LikelihoodField field(*g, laser);
  Rng rng(11);
  const int n = 500, beams = 67;  // not a multiple of 8 or 16: the tails are counted too
  std::vector<double> poses;
  for (int i = 0; i < n; ++i) {
    poses.insert(poses.end(), {rng.uniform(-1.0, 43.0), rng.uniform(-1.0, 33.0), rng.uniform(-M_PI, M_PI), 0.0});
  }
  std::vector<float> bx(80, 0.0f), by(80, 0.0f);
  for (int b = 0; b < beams; ++b) {
    const double a = -M_PI + b * 2.0 * M_PI / beams, r = rng.uniform(0.2, 6.0);
    bx[b] = static_cast<float>(r * std::cos(a));
    by[b] = static_cast<float>(r * std::sin(a));
  }
  const float near = 0.5f;
  // Reference: one world-frame lookup per endpoint, in double precision.
  std::vector<int> ref(beams, 0);
  for (int i = 0; i < n; ++i) {
    const double* p = &poses[4 * i];
    const double c = std::cos(p[2]), s = std::sin(p[2]);
    for (int b = 0; b < beams; ++b) {
      ref[b] += field.distanceAt(p[0] + c * bx[b] - s * by[b], p[1] + s * bx[b] + c * by[b]) < near;
    }
  }
  int total = 0;
  for (int b = 0; b < beams; ++b) total += ref[b];
  ASSERT_GT(total, n * beams / 20) << "the test should see many near endpoints";
  ASSERT_LT(total, n * beams * 19 / 20);
  for (const SimdLevel level : {SimdLevel::kScalar, SimdLevel::kAvx2}) {
    if (setSimdLevel(level) != level) continue;
    std::vector<int> got(beams + 8, 7);  // starts at 7: counts are added; the entries past `beams` stay 7
    field.countNear(poses.data(), 4, n, bx.data(), by.data(), beams, near, got.data());
    int off = 0;
    for (int b = 0; b < beams; ++b) off += std::abs(got[b] - 7 - ref[b]);
    // float grid coordinates vs double world coordinates: an endpoint on a cell border may
    // fall on the other side, a handful in 33 500.
    EXPECT_LE(off, n * beams / 2000) << "level " << static_cast<int>(level);
    for (int b = beams; b < beams + 8; ++b) EXPECT_EQ(got[b], 7) << "wrote past the last beam";
  }
  setSimdLevel(SimdLevel::kAuto);
}

TEST(ParticleFilter, BadInput) {
  auto g = scene("supermarket");
  ParticleFilter pf(g, tuned());
  const double cov[9] = {0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1};
  EXPECT_THROW(pf.setPose(Pose2D{-5.0, 3.0, 0.0}, cov), std::invalid_argument);   // off the map
  EXPECT_THROW(pf.setPose(Pose2D{4.5, 12.0, 0.0}, cov), std::invalid_argument);   // inside a shelf
  EXPECT_THROW(pf.setPose(Pose2D{0.2, 0.2, 0.0}, cov), std::invalid_argument);    // unknown, outside
  EXPECT_THROW(pf.setPose(Pose2D{std::nan(""), 3.0, 0.0}, cov), std::invalid_argument);
  const double bad_cov[9] = {-1, 0, 0, 0, 0.1, 0, 0, 0, 0.1};
  EXPECT_THROW(pf.setPose(Pose2D{33.0, 3.5, 0.0}, bad_cov), std::invalid_argument);
  pf.setPose(Pose2D{33.0, 3.5, 0.0}, cov);
  std::vector<float> ranges(360, std::numeric_limits<float>::quiet_NaN());
  ranges[10] = -1.0f;
  ranges[20] = std::numeric_limits<float>::infinity();
  ranges[30] = -std::numeric_limits<float>::infinity();
  ScanData s;
  s.ranges = ranges.data();
  s.count = 360;
  const Pose2D before = pf.estimate().mean;
  EXPECT_TRUE(pf.update(Pose2D{0, 0, 0}, s, true));  // nothing usable: weights unchanged, no crash
  EXPECT_NEAR(pf.estimate().mean.x, before.x, 0.2);
  EXPECT_THROW(pf.update(Pose2D{std::nan(""), 0, 0}, s), std::invalid_argument);
  s.count = 0;
  EXPECT_THROW(pf.update(Pose2D{0, 0, 0}, s), std::invalid_argument);
  s.count = 360;
  s.angle_increment = 0.0;
  EXPECT_THROW(pf.update(Pose2D{0, 0, 0}, s), std::invalid_argument);
  ParticleFilterSettings bad = tuned();
  bad.max_particles = 10;
  bad.min_particles = 20;
  EXPECT_THROW(ParticleFilter(g, bad), std::invalid_argument);
  for (auto set : {+[](ParticleFilterSettings& b) { b.beam_skip_distance = 0.0; },
                   +[](ParticleFilterSettings& b) { b.beam_skip_threshold = 1.5; },
                   +[](ParticleFilterSettings& b) { b.beam_skip_error_threshold = -0.1; }}) {
    ParticleFilterSettings b = tuned();
    set(b);
    EXPECT_THROW(b.validate(), std::invalid_argument);
  }
}

// --- allocation check -------------------------------------------------------------
// Counts heap allocations made by this test binary (all tests share it; only the delta
// across the measured calls matters).
#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

TEST(ParticleFilter, SensorAndMotionUpdatesDoNotAllocate) {
  auto g = scene("airport");
  Drive d(g, Pose2D{10.0, 17.5, 0.0}, 44.0, 27.0, 2);
  ParticleFilter pf(g, tuned());
  const double cov[9] = {0.25, 0, 0, 0, 0.25, 0, 0, 0, 0.07};
  pf.setPose(d.world.robot(0).pose, cov);
  const ScanData scan = d.scan();
  pf.update(d.world.odometry(0).pose(), scan, true);  // warm up (thread-local tables etc.)
  const long before = g_allocations.load();
  for (int k = 0; k < 20; ++k) pf.sensorUpdate(scan);
  for (int k = 0; k < 20; ++k) pf.update(Pose2D{0.05 * k, 0.0, 0.01 * k}, scan, true);  // motion + sensor + resample
  EXPECT_EQ(g_allocations.load() - before, 0);
  ParticleFilterSettings st = tuned();
  st.do_beamskip = true;
  ParticleFilter skipping(g, st);
  skipping.setPose(d.world.robot(0).pose, cov);
  skipping.update(d.world.odometry(0).pose(), scan, true);
  const long before_skip = g_allocations.load();
  for (int k = 0; k < 20; ++k) skipping.update(Pose2D{0.05 * k, 0.0, 0.01 * k}, scan, true);
  EXPECT_EQ(g_allocations.load() - before_skip, 0);
}
