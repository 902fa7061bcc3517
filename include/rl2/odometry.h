/// @file odometry.h
/// @brief Wheel odometry with the noise of AMCL's diff-drive odometry model
/// (Thrun et al., Probabilistic Robotics, sample_motion_model_odometry) and optional
/// wheel-slip events, kept apart from the ground truth.
#pragma once

#include "rl2/pose2d.h"
#include "rl2/rng.h"

namespace rl2 {

struct OdometrySettings {
  double alpha1 = 0.05;         ///< rotation noise from rotation
  double alpha2 = 0.01;         ///< rotation noise from translation
  double alpha3 = 0.05;         ///< translation noise from translation
  double alpha4 = 0.01;         ///< translation noise from rotation
  double slip_rate = 0.0;       ///< [1/s] expected wheel-slip events per second (0 = none)
  double slip_duration = 0.5;   ///< [s] length of one event
  double slip_fraction = 0.6;   ///< share of the wheel motion lost during a slip (0..1)
  void validate() const;        ///< throws std::invalid_argument naming the bad field
};

class Odometry {
 public:
  Odometry(const OdometrySettings& s, const Pose2D& start) : s_(s), pose_(start) {}

  /// Reports a wheel motion from `from` to `to` (the pose the wheels think they
  /// drove, in any fixed frame) and adds it, with noise, to the odometry pose.
  void addMotion(const Pose2D& from, const Pose2D& to, Rng& rng);
  void reset(const Pose2D& p) { pose_ = p; slip_left_ = 0.0; }

  /// Advances the slip state by dt; returns the share of wheel motion the ground
  /// really makes this step (1 = no slip).
  double slipFactor(double dt, Rng& rng);
  bool slipping() const { return slip_left_ > 0.0; }

  const Pose2D& pose() const { return pose_; }

 private:
  OdometrySettings s_;
  Pose2D pose_;
  double slip_left_ = 0.0;
};

}  // namespace rl2
