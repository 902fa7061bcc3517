"""No robot-caused contact with walls (issue 41.1): the baseline (global plan + DWA, the
particle filter in the loop) on a fixed set of validation-seed episodes in which the DWA
without footprint padding or speed scaling drove into a wall. With the settings nav.launch
runs (config/navigation.yaml) none of them may touch one; with the old settings at least one
must (so the test can fail)."""

from rl2.eval.bench import VALIDATION_SEED_BASE
from rl2.eval.evaluation import DwaLocalPlanner
from rl2.nav import navigation_config
from rl2.sim.episode import Task, run_episode

# (scenario, validation episode, seconds): episodes whose unpadded DWA touched a wall before then
# (chosen anew after the DWA's escape rule changed, git cf5bfc4: the first four, corridor 2,
# airport 28 / 34, supermarket 12, no longer touch one unpadded either)
CONTACTS = [("corridor", 16, 8.0), ("corridor", 47, 10.0), ("supermarket", 28, 24.0), ("airport", 52, 27.0)]
OLD = {"costmap/footprint_padding": 0.0, "local_costmap/footprint_padding": 0.0,
       "dwa/max_scaling_factor": 0.0}  # before issue 41


def wall_contacts(overrides=None):
    config = navigation_config.load(overrides=overrides)
    hits = []
    for scenario, episode, seconds in CONTACTS:
        r = run_episode(Task(scenario, 100, seconds), VALIDATION_SEED_BASE + episode, "dwa",
                        lambda: DwaLocalPlanner(config.dwa), localization="pf", recovery="rotate",
                        navigation=config)
        if r.outcome == "collision" and r.hit == "wall":
            assert r.by_robot  # a wall never walks into the robot
            hits.append((scenario, episode, r.time))
    return hits


def test_the_baseline_keeps_off_the_walls():
    assert wall_contacts() == []


def test_without_padding_it_did_not():
    assert wall_contacts(OLD), "the episodes no longer test anything: pick ones where the old DWA hits a wall"
