"""rl2: (RL)^2 crowd navigation. ROS-free Python package over the C++ core `rl2._core`.

Modules that import rospy live only under scripts/ (the nodes); everything here runs
without ROS, in-process, for training, benchmarking and tests.
"""

__version__ = "0.1.0"
