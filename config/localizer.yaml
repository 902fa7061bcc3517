# rl2/Localizer parameters (amcl's names). Omitted ones keep amcl's defaults, declared
# once in include/rl2/particle_filter.h. The values below are tuned for the simulated
# Turtlebot (odometry noise alpha 0.05 / 0.01 / 0.05 / 0.01) and its 360-beam lidar; on a
# real robot, start from amcl's defaults (odom_alpha* 0.2, laser_sigma_hit 0.2, 30 beams).
min_particles: 100
max_particles: 5000
kld_err: 0.01
kld_z: 0.99
update_min_d: 0.1            # [m]
update_min_a: 0.1            # [rad]
resample_interval: 2
recovery_alpha_slow: 0.001   # amcl's default 0.0 disables random injection
recovery_alpha_fast: 0.1
odom_alpha1: 0.1
odom_alpha2: 0.02
odom_alpha3: 0.1
odom_alpha4: 0.02
laser_z_hit: 0.95
laser_z_rand: 0.05
laser_sigma_hit: 0.15        # [m]
laser_likelihood_max_dist: 2.0
laser_max_beams: 60
transform_tolerance: 0.1     # [s]
global_candidates: 100000    # scan-matched proposals for global localization / injection (0 = amcl)
match_distance: 0.2          # [m] beam "explained by the map" radius for match_score
# amcl's beam skipping (amcl's default is off): beams that fewer than 30 % of the particles
# place within 0.5 m of a mapped obstacle are pedestrians, not walls, and are left out of
# the update (all beams count when over 90 % would be). In the airport at 100 pedestrians
# it cut the RL planner's lost rate from 70 to 12 % (python -m rl2.bench --episodes 100
# with and without --localizer-set do_beamskip=false; README "The localizer").
do_beamskip: true
beam_skip_distance: 0.5      # [m]
beam_skip_threshold: 0.3
beam_skip_error_threshold: 0.9
initial_pose_snap: 1.5       # [m] an initial pose in a wall / unknown space moves to the nearest free cell within this
global_frame_id: map
odom_frame_id: odom
base_frame_id: base_footprint
save_pose_rate: 1.0          # [Hz] estimate -> ~saved_pose; a respawned localizer resumes there (same launch ~session)
