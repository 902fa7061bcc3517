# (RL)^2 recovery mode parameters. Units: m, s. Defaults live in the dataclasses
# (rl2/recovery_points.py RecoveryPointSettings, ...); this file lists what rl2 uses.
recovery_points:
  harris_block_size: 5     # [cells] Harris neighbourhood
  harris_ksize: 3          # Sobel aperture
  harris_k: 0.04
  harris_quality: 0.05     # local maxima above this fraction of the strongest response
  clusters: 8              # initial K-Means K
  split_distance: 4.0      # [m] farther corners start a new cluster
  max_clusters: 60
  clearance: 0.5           # [m] from obstacles (robot radius 0.18 m + margin)
  seed: 0
