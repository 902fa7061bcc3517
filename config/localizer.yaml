# rl2/Localizer parameters (amcl's names): only what differs from the defaults, which live in
# include/rl2/particle_filter.h (the filter's; most are amcl's, a few are rl2's own, e.g.
# recovery_alpha_slow 0.001 where amcl's 0.0 disables random injection) and in the node
# (src/ros/localizer.cpp: transform_tolerance 0.1 s, save_pose_rate 1 Hz; frames: rl2/frames.h).
# The values below are tuned for the simulated Turtlebot (odometry noise alpha 0.05 / 0.01 /
# 0.05 / 0.01) and its 360-beam lidar; on a real robot, start from amcl's defaults
# (odom_alpha* 0.2, laser_sigma_hit 0.2, 30 beams).
update_min_d: 0.1            # [m]
update_min_a: 0.1            # [rad]
odom_alpha1: 0.1
odom_alpha2: 0.02
odom_alpha3: 0.1
odom_alpha4: 0.02
laser_sigma_hit: 0.15        # [m]
laser_max_beams: 60
# amcl's beam skipping (amcl's default is off): beams that fewer than 30 % of the particles
# place within 0.5 m of a mapped obstacle are pedestrians, not walls, and are left out of
# the update (all beams count when over 90 % would be). In the airport at 100 pedestrians
# it cut the RL planner's lost rate from 70 to 12 % (python -m rl2.eval.bench --episodes 100
# with and without --localizer-set do_beamskip=false; README "The localizer").
do_beamskip: true
