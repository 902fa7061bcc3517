/// @file localizer_params.h
/// @brief The particle filter's parameters by their amcl names (the Localizer nodelet's
/// ~params and config/localizer.yaml), read through any rl2::ParamReader: the nodelet and
/// rl2.nav.localization (Python, rl2._core.localizer_params) share this one map from names to
/// ParticleFilterSettings, whose defaults stay in the struct.
///
/// Names: min_particles, max_particles, kld_err, kld_z, update_min_d [m], update_min_a [rad],
/// resample_interval, recovery_alpha_slow, recovery_alpha_fast, recovery_per_beam,
/// odom_alpha1..4, laser_z_hit, laser_z_rand, laser_sigma_hit [m], laser_likelihood_max_dist
/// [m], laser_max_beams, match_distance [m], do_beamskip, beam_skip_distance [m],
/// beam_skip_threshold, beam_skip_error_threshold, global_candidates, initial_pose_snap [m],
/// seed. (laser_max_range / laser_min_range, frames and initial poses are the node's own.)
#pragma once

#include <string>
#include <vector>

#include "rl2/param_reader.h"
#include "rl2/particle_filter.h"

namespace rl2 {

/// The parameters over the struct's defaults, validated (throws std::invalid_argument).
ParticleFilterSettings localizerParams(const ParamReader& params);

/// Every name localizerParams reads.
const std::vector<std::string>& localizerParamNames();

}  // namespace rl2
