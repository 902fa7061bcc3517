/// @file motion_model.h
/// @brief The diff-drive odometry motion model of AMCL (Thrun, Burgard & Fox,
/// Probabilistic Robotics, sample_motion_model_odometry), shared by the simulator's
/// odometry noise and the particle filter's prediction step.
#pragma once

#include "rl2/pose2d.h"
#include "rl2/rng.h"

namespace rl2 {

/// Noise parameters, AMCL's odom_alpha1..4.
struct MotionNoise {
  double alpha1 = 0.2;  ///< rotation noise from rotation
  double alpha2 = 0.2;  ///< rotation noise from translation
  double alpha3 = 0.2;  ///< translation noise from translation
  double alpha4 = 0.2;  ///< translation noise from rotation
};

/// A motion as rotate (rot1), drive straight (trans), rotate (rot2).
struct OdometryDelta {
  double rot1 = 0.0, trans = 0.0, rot2 = 0.0;
  /// Standard deviations of the three parts under `noise`.
  double sd_rot1 = 0.0, sd_trans = 0.0, sd_rot2 = 0.0;

  /// Decomposes from -> to; backwards driving counts as forward with reversed heading
  /// for the noise magnitudes, as AMCL does.
  static OdometryDelta between(const Pose2D& from, const Pose2D& to, const MotionNoise& noise);
};

/// Moves `p` by a noisy sample of `d`, in p's own heading.
inline void sampleMotion(const OdometryDelta& d, Rng& rng, double* x, double* y, double* yaw) {
  const double r1 = d.rot1 - d.sd_rot1 * rng.normal();
  const double tr = d.trans - d.sd_trans * rng.normal();
  const double r2 = d.rot2 - d.sd_rot2 * rng.normal();
  *x += tr * std::cos(*yaw + r1);
  *y += tr * std::sin(*yaw + r1);
  *yaw = normalizeAngle(*yaw + r1 + r2);
}

}  // namespace rl2
