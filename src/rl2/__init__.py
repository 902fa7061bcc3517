"""rl2: (RL)^2 crowd navigation. ROS-free Python package over the C++ core `rl2._core`.

Modules that import rospy live only under scripts/ (the nodes); everything here runs
without ROS, in-process, for training, benchmarking and tests. Subpackages by job:
rl2.nav (run time: what the nodes and the in-process navigation run), rl2.sim (scenarios,
the World, episodes), rl2.learn (torch actor-critic, PPO, imitation, environments) and
rl2.eval (evaluation, benchmark); rl2.provenance serves them all. Who may import whom:
test/python/test_architecture.py.
"""

__version__ = "0.1.0"
