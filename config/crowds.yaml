# Crowd variants: the benchmark's crowd axis (python -m rl2.eval.bench --crowds default,orca,...) and
# training's (python -m rl2.learn.train --crowds ...). Each variant sets crowd settings over the
# scenario's own (include/rl2/crowd.h CrowdSettings: names, units and defaults live there): a value,
# or [low, high], drawn uniformly for each episode from the episode's seed (the row records the
# draw). Read by rl2.sim.crowd_variants; a user's own file: --crowds path/to/variant.yaml (one
# mapping of settings).
#
# None of these was tuned: the ranges span the published walking-style parameters around the
# simulator's defaults (Helbing & Molnar 1995; Moussaid et al. 2009: relaxation 0.3-1 s, desired
# speeds 0.5-1.8 m/s) and, for robot_weight, people who mind the robot from a fifth as much as the
# model assumes to fully (CrowdNav's invisible robot is `invisible`).

default: {}

# the second crowd model: optimal reciprocal collision avoidance (rl2/orca.h), its own defaults
orca:
  model: orca

# the social force with every walking-style parameter drawn per episode
randomized:
  tau: [0.3, 1.0]               # [s] relaxation time
  speed_min: [0.5, 1.0]         # [m/s] preferred speeds uniform in [speed_min, speed_max]
  speed_max: [1.1, 1.8]         # [m/s]
  radius_min: [0.15, 0.25]      # [m] body radii uniform in [radius_min, radius_max]
  radius_max: [0.25, 0.35]      # [m]
  ped_strength: [1.0, 4.0]      # [m/s^2] person-person repulsion A
  ped_range: [0.2, 0.5]         # [m] its range B
  anisotropy: [0.1, 1.0]        # weight of what is behind (1 isotropic)
  robot_strength: [1.5, 6.0]    # [m/s^2] robot repulsion (before robot_weight)
  robot_range: [0.2, 0.8]       # [m]
  robot_weight: [0.2, 1.0]      # how much people mind the robot
  robot_anticipation: [0.0, 2.0]  # [s] closest-approach horizon people judge the robot by

# ORCA with its horizon, speeds, radii and regard for the robot drawn per episode
orca-randomized:
  model: orca
  orca_time_horizon: [1.0, 3.0]  # [s]
  speed_min: [0.5, 1.0]
  speed_max: [1.1, 1.8]
  radius_min: [0.15, 0.25]
  radius_max: [0.25, 0.35]
  robot_weight: [0.2, 1.0]      # ORCA: the share of the avoidance a person takes toward a robot

# people who do not mind the robot at all (CrowdNav's invisible-robot setting)
invisible:
  robot_weight: 0.0
