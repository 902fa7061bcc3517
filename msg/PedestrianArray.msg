# The simulated crowd at one instant (header.stamp = simulation time of that state).
Header header
rl2/Pedestrian[] pedestrians
