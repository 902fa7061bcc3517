"""rl2.eval: the evaluation - the planners by name and the evaluation table, the benchmark, the
lost detector's ROC, where episodes end, the rviz screenshot check. May import every other
subpackage; no other subpackage imports it (test/python/test_architecture.py)."""
