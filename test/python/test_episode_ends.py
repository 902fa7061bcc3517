"""rl2.eval.episode_ends on hand-made episodes: the last true position decides the place."""

import numpy as np
import pytest

from rl2.eval.episode_ends import count_ends, format_ends, place_of

START, GOAL = (4.5, 6.0), (59.0, 6.0)


def traj(*xy):
    """Trajectory rows (t, true x, true y, est x, est y, mode) through the given points."""
    return np.array([[i, x, y, x + 5.0, y, 0.0] for i, (x, y) in enumerate(xy)])


def test_place_of():
    assert place_of((5.0, 6.0), START, GOAL, 6.0) == "start"
    assert place_of((53.5, 6.0), START, GOAL, 6.0) == "goal"
    assert place_of((52.9, 6.0), START, GOAL, 6.0) == "between"
    assert place_of((6.0, 6.0), START, (7.0, 6.0), 6.0) == "goal"  # both near: the closer
    with pytest.raises(ValueError):
        place_of((0, 0), START, GOAL, 0.0)


def test_count_ends_uses_the_last_true_position():
    rows = [dict(scenario="corridor", pedestrians=100, method="rl2", outcome="collision", seed=s) for s in range(3)]
    rows.append(dict(scenario="corridor", pedestrians=100, method="rl", outcome="frozen", seed=9))
    trajs = [traj((4.5, 6), (58.0, 6.2)),   # ends at the goal (its estimate, 5 m on, is not used)
             traj((4.5, 6), (30.0, 6.0)),   # between
             traj((6.0, 5.0)),              # at the start
             traj((4.5, 6), (57.0, 4.5))]
    c = count_ends(rows, trajs, {"corridor": (START, GOAL)}, near=6.0)
    assert c[("corridor", 100, "rl2", "collision")] == {"start": 1, "goal": 1, "between": 1}
    assert c[("corridor", 100, "rl", "frozen")] == {"start": 0, "goal": 1, "between": 0}
    text = format_ends(c, ["collision"], 6.0)
    assert "rl2" in text and "3: 1 / 1 / 1" in text and "frozen" not in text
    with pytest.raises(ValueError):
        count_ends(rows[:1], [np.zeros((0, 6))], {"corridor": (START, GOAL)}, 6.0)
