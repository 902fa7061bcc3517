"""The in-process evaluation: task geometry, outcome detection (success, collision,
frozen) and determinism, with simple scripted planners and DWA."""

import math

import numpy as np

from rl2 import _core
from rl2.eval.evaluation import EVAL_SEED_BASE, planner_factories, summarize
from rl2.sim.episode import EpisodeResult, Task, _open_crossing, run_episode


def test_open_crossing_is_12_m_across_free_space():
    for seed in range(20):
        grid, flows, start, goal = _open_crossing(EVAL_SEED_BASE + seed, 50)
        assert abs(math.hypot(goal[0] - start[0], goal[1] - start[1]) - 12.0) < 1e-9
        df = _core.DistanceField(grid)
        assert df.at(np.array([start[:2], goal]))[0] > 0.5 and df.at(np.array([start[:2], goal]))[1] > 0.5
        assert abs(math.atan2(goal[1] - start[1], goal[0] - start[0]) - start[2]) < 1e-9  # facing the goal
        assert len(flows) == 8


class Scripted:
    name = "scripted"

    def __init__(self, fn):
        self.fn = fn

    def reset(self, path):
        pass

    def compute(self, obs, subgoal, costmap):
        return (*self.fn(obs), "")


def test_standing_still_is_frozen_after_ten_seconds():
    r = run_episode(Task("corridor", 0, 60.0), 1, "still", lambda: Scripted(lambda o: (0.0, 0.0)))
    assert r.outcome == "frozen" and abs(r.time - 10.0) < 0.25 and r.path_length == 0.0


def test_driving_into_the_wall_is_a_collision_by_the_robot():
    # turn to face the corridor's side wall, then drive straight at it
    def into_wall(o):
        return (1.0, 0.0) if 1.2 < o.pose[2] < 2.2 else (0.0, 1.0)
    r = run_episode(Task("corridor", 0, 60.0), 1, "wall", lambda: Scripted(into_wall))
    assert r.outcome == "collision" and r.hit == "wall" and r.by_robot
    assert r.time < 10.0


def test_dwa_episode_is_deterministic_and_succeeds_in_an_empty_room():
    dwa = planner_factories("")["dwa"]
    a = run_episode(Task("open_crossing", 0, 60.0), EVAL_SEED_BASE + 3, "dwa", dwa)
    b = run_episode(Task("open_crossing", 0, 60.0), EVAL_SEED_BASE + 3, "dwa", dwa)
    assert a == b
    assert a.outcome == "success" and a.speed > 0.5 and 11.0 < a.path_length < 14.0


def test_summary_rates_and_speed_of_successes_only():
    rs = [EpisodeResult("t", "p", i, o, 10.0, l, l / 10.0, "pedestrian" if o == "collision" else "", False)
          for i, (o, l) in enumerate([("success", 8.0), ("success", 6.0), ("collision", 3.0), ("frozen", 0.0)])]
    d = summarize(rs)["t"]["p"]
    assert d["episodes"] == 4 and d["success"] == 0.5 and d["collision"] == 0.25 and d["frozen"] == 0.25
    assert d["collision_by_pedestrian"] == 0.25 and abs(d["speed"] - 0.7) < 1e-12


def test_kidnapped_localizer_is_lost_without_recovery_and_restarted_with_it():
    """With the particle filter in the loop, a confident 4 m kidnap: no recovery -> lost by
    the paper's definition; rotate recovery -> the switcher restarts it from odometry."""
    dwa = planner_factories("")["dwa"]
    task = Task("supermarket", 0, 120.0)
    lost = run_episode(task, EVAL_SEED_BASE, "dwa", dwa, localization="pf", recovery="none", kidnap=(5.0, 4.0, 0.0))
    assert lost.outcome == "lost" and lost.relocalized_after < 0
    back = run_episode(task, EVAL_SEED_BASE, "dwa", dwa, localization="pf", recovery="rotate", kidnap=(5.0, 4.0, 0.0))
    assert back.recoveries >= 1 and 0 <= back.relocalized_after < 15.0
    # and stays localized; how DWA then fares with the shelves is not this test's business
    # (with beam skipping on, this seed's DWA run clips a shelf at 26 s, 0.03 m from the truth)
    assert back.outcome not in ("lost", "wrong_place")
    d = summarize([lost, back])["supermarket"]["dwa"]
    assert d["relocalized"] == 0.5 and d["relocalized_after"] == back.relocalized_after and d["lost"] == 0.5
