# Ground-truth state of the simulated world at header.stamp (frame: map), from which the
# ScanSimulator ray-traces /scan. For simulation and evaluation only: never consumed by
# the navigation stack itself.
Header header
geometry_msgs/Pose2D[] robot_poses   # [m, rad] true poses of the simulated robots
float64 robot_radius                 # [m]
rl2/Pedestrian[] pedestrians
