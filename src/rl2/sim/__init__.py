"""rl2.sim: the simulation - scenarios, the in-process World, the generated maps, one robot's
navigation episode through the run-time stack (rl2.sim.episode) and the paper's outcome
definitions (rl2.sim.metrics). Imports rl2.nav, neither rl2.learn nor rl2.eval, and needs no
torch (test/python/test_architecture.py)."""
