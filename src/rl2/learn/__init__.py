"""rl2.learn: the learning - the torch actor-critic and its run-time wrapper (RlPolicy), PPO,
training, the rollout network, the training environments, the privileged oracle teachers and
DAgger. Imports rl2.nav and rl2.sim, not rl2.eval (test/python/test_architecture.py)."""
