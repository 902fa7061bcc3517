#include "rl2/localizer_params.h"

#include <stdexcept>

namespace rl2 {

const std::vector<std::string>& localizerParamNames() {
  static const std::vector<std::string> names{
      "min_particles", "max_particles", "kld_err", "kld_z", "update_min_d", "update_min_a", "resample_interval",
      "recovery_alpha_slow", "recovery_alpha_fast", "recovery_per_beam", "odom_alpha1", "odom_alpha2", "odom_alpha3",
      "odom_alpha4", "laser_z_hit", "laser_z_rand", "laser_sigma_hit", "laser_likelihood_max_dist", "laser_max_beams",
      "match_distance", "do_beamskip", "beam_skip_distance", "beam_skip_threshold", "beam_skip_error_threshold",
      "global_candidates", "initial_pose_snap", "seed"};
  return names;
}

ParticleFilterSettings localizerParams(const ParamReader& p) {
  ParticleFilterSettings s;
  p.get("min_particles", &s.min_particles);
  p.get("max_particles", &s.max_particles);
  p.get("kld_err", &s.kld_err);
  p.get("kld_z", &s.kld_z);
  p.get("update_min_d", &s.update_min_d);
  p.get("update_min_a", &s.update_min_a);
  p.get("resample_interval", &s.resample_interval);
  p.get("recovery_alpha_slow", &s.recovery_alpha_slow);
  p.get("recovery_alpha_fast", &s.recovery_alpha_fast);
  p.get("recovery_per_beam", &s.recovery_per_beam);
  p.get("odom_alpha1", &s.odom.alpha1);
  p.get("odom_alpha2", &s.odom.alpha2);
  p.get("odom_alpha3", &s.odom.alpha3);
  p.get("odom_alpha4", &s.odom.alpha4);
  p.get("laser_z_hit", &s.laser.z_hit);
  p.get("laser_z_rand", &s.laser.z_rand);
  p.get("laser_sigma_hit", &s.laser.sigma_hit);
  p.get("laser_likelihood_max_dist", &s.laser.likelihood_max_dist);
  p.get("laser_max_beams", &s.laser_max_beams);
  p.get("match_distance", &s.match_distance);
  p.get("do_beamskip", &s.do_beamskip);
  p.get("beam_skip_distance", &s.beam_skip_distance);
  p.get("beam_skip_threshold", &s.beam_skip_threshold);
  p.get("beam_skip_error_threshold", &s.beam_skip_error_threshold);
  p.get("global_candidates", &s.global_candidates);
  p.get("initial_pose_snap", &s.initial_pose_snap);
  int seed = static_cast<int>(s.seed);
  p.get("seed", &seed);
  if (seed < 0) throw std::invalid_argument("parameter " + p.qualified("seed") + " must be >= 0");
  s.seed = static_cast<uint64_t>(seed);
  s.validate();  // throws std::invalid_argument naming the field
  return s;
}

}  // namespace rl2
