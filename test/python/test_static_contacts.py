"""No robot-caused contact with walls (issue 41.1). The baseline (global plan + DWA, the
particle filter in the loop) on a fixed set of validation-seed episodes in which the DWA
without footprint padding or speed scaling drove into a wall. With the settings nav.launch
runs (config/navigation.yaml) none of them may touch one; with the old settings at least one
must (so the test can fail). The same for the RL actor's static guard on the table episode in
which it touched a pillar with the localization 0.03 m off (below)."""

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


# The RL actor under the static guard: an episode (rl, corridor, ORCA crowd) in which the guard,
# checking commands at the localizer's estimate alone, let the robot into a wall; checked also where
# the scan puts the robot, it does not (docs/studies/static_contacts.md). First the table episode
# 40 000 066 (the estimate 0.03 m and 8 degrees off, a pillar at 7.0 s); since ORCA's exact
# least-violation program (git 5459880) its crowd walks otherwise and it touches nothing, so now
# validation episode 31 (seed 30 000 031): a wall at 3.4 s with the estimate 0.10 m off, none
# within 6 s with the scan check (the estimate 0.015 m off).
RL_CONTACT = ("corridor", 30_000_031, "orca", 6.0)


def rl_wall_contact(scan_alignment):
    from rl2 import _core
    from rl2.learn.policy import load
    from rl2.learn.rl_policy import DEFAULT_MODEL, RlPolicy
    from rl2.nav.rl_planner import RlLocalPlanner

    model = load(DEFAULT_MODEL)
    guard = _core.StaticGuardSettings()
    guard.scan_alignment = scan_alignment
    scenario, seed, crowd, seconds = RL_CONTACT
    r = run_episode(Task(scenario, 100, seconds, crowd=crowd), seed, "rl",
                    lambda: RlLocalPlanner(RlPolicy(model), guard_settings=guard), localization="pf", recovery="none")
    return r.outcome == "collision" and r.hit == "wall"


def test_the_rl_guard_keeps_off_a_pillar_the_estimate_misplaces():
    assert not rl_wall_contact(scan_alignment=True)


def test_at_the_estimate_alone_it_did_not():
    assert rl_wall_contact(scan_alignment=False), "the episode no longer tests anything: pick one where it does"
