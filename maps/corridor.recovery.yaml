# Candidate recovery points (rl2.recovery_points); regenerated when the map or the
# parameters change. points/centroids [m, map frame], weights = counts / sum.
map: corridor.yaml
map_digest: 7ad6a9ff2e807453e3babeb7dbead658afe66e79d8bb3be61cee92928d78aade
parameters: {harris_block_size: 5, harris_ksize: 3, harris_k: 0.04, harris_quality: 0.05,
  clusters: 8, split_distance: 4.0, max_clusters: 60, clearance: 0.5, seed: 0}
points:
- [2.475, 4.475]
- [4.475, 8.275]
- [8.225, 4.875]
- [9.275, 7.525]
- [13.925, 5.725]
- [18.775, 6.225]
- [41.475, 6.725]
- [46.175, 5.875]
- [51.275, 4.875]
- [56.475, 10.525]
- [56.525, 6.625]
- [61.025, 7.525]
weights: [0.007194, 0.079137, 0.129496, 0.043165, 0.107914, 0.100719, 0.086331, 0.115108,
  0.115108, 0.007194, 0.165468, 0.043165]
counts: [1, 11, 18, 6, 15, 14, 12, 16, 16, 1, 23, 6]
centroids:
- [2.075, 4.075]
- [4.42, 8.284]
- [8.222, 4.9]
- [9.308, 8.433]
- [13.925, 5.732]
- [18.771, 6.236]
- [41.5, 6.708]
- [46.175, 5.881]
- [51.3, 4.894]
- [56.075, 10.925]
- [56.518, 6.608]
- [61.042, 7.933]
