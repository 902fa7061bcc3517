image: gradient.pgm
resolution: 0.1
origin: [-0.8, 1.5, 0.0]
negate: 1
occupied_thresh: 0.7
free_thresh: 0.25
