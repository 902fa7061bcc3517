"""The final-approach rule (rl2/final_approach.h, through rl2._core): goals close by are
driven onto, not past; far goals untouched."""

import math

import numpy as np
import pytest

from rl2._core import FinalApproach, FinalApproachSettings


def settings(**kw):
    s = FinalApproachSettings()
    for k, v in kw.items():
        setattr(s, k, v)
    return s


def drive(fa, start_goal, actor=(0.8, 0.0), dt=0.1, steps=200):
    """Unicycle toward a fixed world goal with a constant 'actor' command through the rule;
    returns the closest distance reached."""
    x, y, th = 0.0, 0.0, 0.0
    gx, gy = start_goal
    best = math.hypot(gx, gy)
    for _ in range(steps):
        c, s = math.cos(th), math.sin(th)
        local = (c * (gx - x) + s * (gy - y), -s * (gx - x) + c * (gy - y))
        v, w = fa.filter(actor[0], actor[1], *local)
        assert 0.0 <= v <= actor[0] + 1e-12 and abs(w) <= fa.settings.w_max + 1e-12
        x, y, th = x + v * math.cos(th) * dt, y + v * math.sin(th) * dt, th + w * dt
        best = min(best, math.hypot(gx - x, gy - y))
    return best


def test_far_goals_leave_the_actor_alone():
    fa = FinalApproach()
    assert fa.filter(0.7, -0.3, 3.0, 0.5) == (0.7, -0.3)
    assert fa.filter(0.7, -0.3, -2.0, 0.0) == (0.7, -0.3)


def test_goal_behind_is_turned_to_in_place():
    fa = FinalApproach()
    assert fa.filter(0.5, 0.0, -0.6, -0.6) == (0.0, -1.0)  # behind, right: turn right
    assert fa.filter(0.5, -0.4, 0.1, 0.8) == (0.0, 1.0)     # beside, left: turn left


def test_speed_is_capped_onto_an_arc_through_the_goal():
    fa = FinalApproach()
    v, w = fa.filter(1.0, 0.0, 1.0, 0.5)
    r = (1.0 ** 2 + 0.5 ** 2) / (2 * 0.5)  # 1.25 m arc
    assert v == pytest.approx(min(1.0, 0.8 * r))
    assert w == pytest.approx(v / r)
    v, w = fa.filter(0.6, 0.9, 1.2, 0.0)  # straight ahead: the actor's speed, no turn
    assert (v, w) == (0.6, 0.0)


@pytest.mark.parametrize("goal", [(0.5, -0.8), (1.0, 0.7), (-0.7, 0.3), (0.3, 0.05), (1.4, -0.2)])
def test_a_straight_driving_actor_reaches_every_nearby_goal(goal):
    # without the rule a robot going straight at 0.8 m/s passes goals off its line by their offset
    assert drive(FinalApproach(), goal) < 0.05
    assert drive(FinalApproach(settings(radius=1e-3)), goal) > 0.04


def test_settings_are_validated():
    for bad in (dict(radius=0), dict(turn_rate=-1), dict(arc_margin=1.5), dict(turn_rate=2.0, w_max=1.0),
                dict(w_max=float("nan"))):
        with pytest.raises(ValueError, match="final approach"):
            FinalApproach(settings(**bad))
