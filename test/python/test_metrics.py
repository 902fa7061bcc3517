"""rl2.sim.metrics: the paper's lost / frozen windows and Wilson intervals."""

import math

import numpy as np
import pytest

from rl2.sim.metrics import HeldFor, wilson


def first_true(duration, excursion, dt=0.1, T=30.0, start=5.0):
    """Feeds a condition that is true from `start` for `excursion` seconds (samples every
    dt, times accumulated like the simulator's); returns when HeldFor said yes, or None."""
    h = HeldFor(duration)
    t = 0.0
    while t < T:
        if h.update(t, start - 1e-9 <= t < start + excursion - 1e-9):
            return t
        t += dt
    return None


def test_a_9_9_second_excursion_is_not_held_10_seconds_is():
    assert first_true(10.0, 9.9) is None
    t = first_true(10.0, 10.1)  # 10.0 s from the first to the last sample of the stretch
    assert t is not None and t == pytest.approx(15.0)
    assert first_true(10.0, 25.0) == pytest.approx(15.0)


def test_interruption_restarts_the_window():
    h = HeldFor(2.0)
    assert not any(h.update(t, True) for t in (0.0, 1.0))
    assert not h.update(1.5, False)
    assert not h.update(2.0, True) and not h.update(3.5, True)
    assert h.update(4.0, True)
    with pytest.raises(ValueError):
        HeldFor(float("nan"))


def test_wilson_interval_reference_values():
    lo, hi = wilson(8, 10)
    # textbook value for 8/10 at 95 %: (0.490, 0.943)
    assert lo == pytest.approx(0.4902, abs=1e-3) and hi == pytest.approx(0.9433, abs=1e-3)
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == 1.0
    assert all(math.isnan(v) for v in wilson(0, 0))
    # the interval holds p for every count (0 of 11 once gave a lower bound of 1e-17 > 0,
    # which made the bench's error bars negative)
    for n in range(1, 300):
        assert wilson(0, n)[0] == 0.0 and wilson(n, n)[1] == 1.0
        assert all(wilson(k, n)[0] <= k / n <= wilson(k, n)[1] for k in range(n + 1))
    # it contains p and shrinks with n
    for n in (10, 100, 1000):
        lo, hi = wilson(n // 2, n)
        assert lo < 0.5 < hi
    assert np.diff([wilson(n // 2, n)[1] - wilson(n // 2, n)[0] for n in (10, 100, 1000)]).max() < 0
    with pytest.raises(ValueError):
        wilson(11, 10)


def test_contact_circumstances_sectors_closing_speed_and_crowd():
    from rl2.sim.metrics import contact_circumstances
    # Robot at the origin facing +y at 0.5 m/s; a person 0.4 m to its left (-x) walking
    # toward it (+x) at 1 m/s: a side contact, closing at 1 m/s (the robot's motion is
    # perpendicular to the gap).
    c = contact_circumstances((0.0, 0.0, math.pi / 2), 0.5, (-0.4, 0.0, 1.0, 0.0), [(-0.4, 0.6), (3.0, 3.0)])
    assert c["sector"] == "side" and c["bearing"] == pytest.approx(90.0)
    assert c["closing"] == pytest.approx(1.0) and c["person_speed"] == pytest.approx(1.0)
    assert c["crowd"] == 1
    # The same person ahead, standing: the robot closes at its own speed.
    ahead = contact_circumstances((0.0, 0.0, math.pi / 2), 0.5, (0.0, 0.4, 0.0, 0.0), [])
    assert ahead["sector"] == "front" and ahead["closing"] == pytest.approx(0.5)
    # Behind, walking away from a robot that drives away from it: the gap grows at 1.5 m/s.
    behind = contact_circumstances((0.0, 0.0, 0.0), 0.5, (-0.4, 0.0, -1.0, 0.0), [])
    assert behind["sector"] == "back" and behind["closing"] == pytest.approx(-1.5)
    with pytest.raises(ValueError):
        contact_circumstances((0.0, float("nan"), 0.0), 0.5, (0.0, 0.4, 0.0, 0.0), [])
