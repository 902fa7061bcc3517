# (RL)^2 recovery mode parameters: only what differs from the defaults, which live in the
# dataclasses (rl2.nav.recovery_points.RecoveryPointSettings: Harris corners, K-means clusters,
# clearance 0.5 m from obstacles, seed 0). Units: m. rl2 runs the defaults.
recovery_points: {}
