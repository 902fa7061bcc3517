"""rl2.nav: the run time - what the ROS nodes and the in-process navigation run (the navigator,
the mode switcher, recovery points and their selector, the localizer's settings, observations,
the crowd shield's settings, the RL local planner over the core's controller). Imports neither
rl2.learn nor rl2.eval, and needs no torch (test/python/test_architecture.py)."""
