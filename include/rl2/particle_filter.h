/// @file particle_filter.h
/// @brief AMCL-like Monte Carlo localization: odometry motion model, likelihood-field
/// laser model, KLD-sampling, low-variance resampling, augmented-MCL random injection,
/// update gating, global localization, clustered pose estimate with covariance, and a
/// scan-to-map match score. ROS-free; parameter names follow amcl.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "rl2/likelihood_field.h"
#include "rl2/motion_model.h"
#include "rl2/occupancy_grid.h"
#include "rl2/pose2d.h"
#include "rl2/rng.h"

namespace rl2 {

struct ParticleFilterSettings {
  int min_particles = 100;           ///< amcl min_particles
  int max_particles = 5000;          ///< amcl max_particles
  double kld_err = 0.01;             ///< amcl kld_err
  double kld_z = 0.99;               ///< amcl kld_z (upper standard normal quantile 1 - delta)
  double update_min_d = 0.2;         ///< [m] amcl update_min_d
  double update_min_a = M_PI / 6.0;  ///< [rad] amcl update_min_a
  int resample_interval = 2;         ///< amcl resample_interval
  double recovery_alpha_slow = 0.001;  ///< amcl recovery_alpha_slow (amcl's default 0 disables it)
  double recovery_alpha_fast = 0.1;    ///< amcl recovery_alpha_fast (amcl's default 0 disables it)
  /// What the injection's averages w_slow / w_fast track: true = the cloud's mean likelihood
  /// per beam used (how well it explains the beams it weighs); false = amcl's, the mean of
  /// 1 + the sum over the beams, which falls when fewer beams count (people hiding the walls,
  /// beams skipped) and then injects random particles into a filter that tracks well.
  bool recovery_per_beam = true;
  MotionNoise odom;                  ///< amcl odom_alpha1..4 (0.2 each)
  LaserModelSettings laser;          ///< amcl laser_z_hit, laser_z_rand, laser_sigma_hit, laser_likelihood_max_dist
  int laser_max_beams = 30;          ///< amcl laser_max_beams
  double match_distance = 0.2;       ///< [m] a beam is "explained" when its endpoint is this close to an obstacle
  /// amcl's beam skipping (likelihood_field_prob): a beam whose endpoint lies within
  /// beam_skip_distance of an obstacle for fewer than beam_skip_threshold of the
  /// particles is taken for an unmapped (moving) obstacle and left out of the sensor
  /// update, unless more than beam_skip_error_threshold of the beams would be left out
  /// (the filter disagrees with the map everywhere: then all beams count).
  bool do_beamskip = false;          ///< amcl do_beamskip
  double beam_skip_distance = 0.5;   ///< [m] amcl beam_skip_distance
  double beam_skip_threshold = 0.3;  ///< amcl beam_skip_threshold (fraction of particles)
  double beam_skip_error_threshold = 0.9;  ///< amcl beam_skip_error_threshold (fraction of beams)
  double bin_xy = 0.5;               ///< [m] KLD / cluster histogram cell
  double bin_yaw = 10.0 * M_PI / 180.0;  ///< [rad] KLD / cluster histogram cell
  /// Global localization and random injection: the first scan after globalLocalization()
  /// scores this many uniform free-space poses and keeps the max_particles best; injected
  /// particles are drawn from the best of such proposals for the current scan (sensor
  /// resetting). 0 = amcl's behaviour (plain uniform poses). Dense proposals put particles
  /// near the true pose, which 5,000 uniform ones over a 1,000 m^2 map rarely do.
  int global_candidates = 100000;
  /// [m] an initial pose (/initialpose, a restart) in an obstacle or unknown space is moved
  /// to the nearest known-free cell within this (OccupancyGrid::nearestFree); none: rejected
  double initial_pose_snap = 1.5;
  uint64_t seed = 0;
  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

/// A scan as the filter needs it (sensor_msgs/LaserScan fields).
struct ScanData {
  const float* ranges = nullptr;
  int count = 0;
  double angle_min = -M_PI;
  double angle_increment = 2.0 * M_PI / 360.0;
  double range_min = 0.1;
  double range_max = 6.0;
  Pose2D laser_in_base{};  ///< pose of the laser in the robot (base) frame
};

struct PoseEstimate {
  Pose2D mean;
  double cov[9] = {0};    ///< row-major 3x3 over (x, y, yaw) [m^2, m*rad, rad^2]
  double weight = 0.0;    ///< share of the total weight in the chosen cluster
  int clusters = 0;
};

class ParticleFilter {
 public:
  ParticleFilter(std::shared_ptr<const OccupancyGrid> grid, const ParticleFilterSettings& s);

  /// Gaussian cloud around `mean` with 3x3 covariance `cov` (row-major; amcl's
  /// initial_cov_xx/yy/aa on the diagonal). Throws std::invalid_argument if the mean is
  /// off the map or inside an obstacle, or the covariance is not finite / negative.
  void setPose(const Pose2D& mean, const double cov[9]);
  /// max_particles particles spread uniformly over the free space.
  void globalLocalization();
  /// Forgets the odometry reference (e.g. after time went backwards): the next update
  /// re-anchors without moving the particles.
  void resetOdometry() { have_odom_ = false; }

  /// One step: `odom` is the robot pose in the odometry frame at the scan's time.
  /// Returns true when the filter updated (moved enough since the last update, or the
  /// first scan, or `force`); false when gated. Beams that are NaN, +/-inf, or outside
  /// [range_min, range_max) are skipped. Throws std::invalid_argument for a malformed
  /// scan (no ranges, non-positive increment, non-finite odom).
  bool update(const Pose2D& odom, const ScanData& scan, bool force = false);

  const PoseEstimate& estimate() const { return estimate_; }
  /// Fraction of the last scan's valid beams whose endpoint, from the estimated pose,
  /// lies within match_distance of an occupied cell (1 = the map explains the scan).
  double matchScore() const { return match_score_; }
  int numParticles() const { return static_cast<int>(particles_.size() / 4); }
  /// x, y, yaw, weight per particle (interleaved).
  const std::vector<double>& particles() const { return particles_; }
  long updates() const { return updates_; }
  /// Beams the last sensor update weighed with, and how many of the selected ones beam
  /// skipping left out (0 when do_beamskip is off or the error threshold forced a full update).
  int beamsUsed() const { return beams_; }
  int beamsSkipped() const { return beams_skipped_; }
  /// Recent random-injection probability max(0, 1 - w_fast / w_slow).
  double injectionProbability() const { return w_slow_ > 0.0 ? std::max(0.0, 1.0 - w_fast_ / w_slow_) : 0.0; }
  const ParticleFilterSettings& settings() const { return s_; }
  const OccupancyGrid& grid() const { return *grid_; }
  const LikelihoodField& likelihoodField() const { return field_; }
  size_t memoryBytes() const;

  /// Sensor update only (the benchmark's kernel): weights *= likelihood for the
  /// selected beams of `scan`. Public for measurement; update() calls it.
  void sensorUpdate(const ScanData& scan);
  /// Likelihood of n arbitrary poses (x, y, yaw interleaved) for the beams of `scan`
  /// that a sensor update would use, before beam skipping (for the mode switcher's veto,
  /// tests and diagnostics). Leaves the filter's state untouched.
  void likelihoods(const double* poses, int n, const ScanData& scan, double* out) const;

 private:
  void selectBeams(const ScanData& scan);
  /// Up to laser_max_beams valid beams of `scan`, evenly spread, as endpoints in the base
  /// frame written to bx, by (room for laser_max_beams each); returns how many.
  int selectBeams(const ScanData& scan, float* bx, float* by) const;
  void skipBeams();
  void motionUpdate(const Pose2D& from, const Pose2D& to);
  void globalProposal();
  int scoreProposals();
  void injectedPose(double* p);
  void resample();
  void computeEstimate();
  void computeMatchScore(const ScanData& scan);
  void randomFreePose(double* p);
  int binOf(const double* p, int64_t* key) const;

  std::shared_ptr<const OccupancyGrid> grid_;
  ParticleFilterSettings s_;
  LikelihoodField field_;
  Rng rng_;
  std::vector<int32_t> free_cells_;
  std::vector<double> particles_;   // x, y, yaw, w
  std::vector<double> scratch_;     // resampling target
  std::vector<double> poses_, lik_; // scoring buffers
  std::vector<double> cdf_;
  std::vector<double> cand_, cand_lik_;  // global-localization proposals
  std::vector<int> cand_order_;
  bool global_pending_ = false;
  int pool_ = 0;
  std::vector<float> bx_, by_;      // beam endpoints in the base frame (padded)
  int beams_ = 0;
  int beams_skipped_ = 0;
  std::vector<int> beam_hits_;      // beam skipping: particles that explain each beam
  // Histogram for KLD and clustering: open addressing on bin keys.
  std::vector<int64_t> bin_keys_;
  std::vector<int> bin_ids_, parent_;
  std::vector<int> particle_bin_;
  std::vector<double> cl_w_, cl_x_, cl_y_, cl_c_, cl_s_;
  bool have_odom_ = false;
  Pose2D last_odom_{};
  long updates_ = 0;
  long since_resample_ = 0;
  double w_slow_ = 0.0, w_fast_ = 0.0;
  double match_score_ = 0.0;
  PoseEstimate estimate_;
};

}  // namespace rl2
