"""The scan guard (rl2/scan_guard.h, rl2._core.ScanGuard; the controller's scan_guard filter):
the stopping-arc check against the latest scan, against hand-worked cases."""

import math

import numpy as np
import pytest

from rl2 import _core

ANGLES = -math.pi + (2 * math.pi / 360) * np.arange(360)


def scan_with_wall_ahead(distance):
    """A wall perpendicular to the heading at `distance` [m], nothing elsewhere."""
    r = np.full(360, np.inf)
    c = np.cos(ANGLES)
    front = c > 0.2
    r[front] = distance / c[front]
    return r


def test_free_space_keeps_the_command():
    sh = _core.ScanGuard()
    assert sh.filter(0.8, 0.3, 0.8, np.full(360, np.inf), ANGLES) == (0.8, 0.3, 1.0)


def test_wall_within_the_stopping_distance_cuts_the_speed():
    sh = _core.ScanGuard()  # radius 0.18 + margin 0.05, braking 1 m/s^2, period 0.1 s
    # at 1 m/s: 0.1 s at ~1 m/s then 0.5 m of braking = 0.6 m; the wall at 0.7 m leaves 0.1 < 0.23
    v, w, kept = sh.filter(1.0, 0.0, 1.0, scan_with_wall_ahead(0.7), ANGLES)
    assert v < 1.0 and w == 0.0 and kept == v
    # the chosen speed is the largest tried fraction whose stopping arc ends 0.23 m short
    for f in (1.0, 0.75, 0.5, 0.25):
        v1 = max(1.0 - 0.1, f * 1.0)  # cannot slow by more than 0.1 m/s in one period
        d = 0.5 * (1.0 + v1) * 0.1 + v1 * v1 / 2.0
        if d + 0.23 <= 0.7:
            assert v == pytest.approx(f)
            break
    else:
        assert v == 0.0 and kept == 0.0
    # far enough away: unchanged
    assert sh.filter(1.0, 0.0, 1.0, scan_with_wall_ahead(1.5), ANGLES)[0] == 1.0


def test_a_slow_robot_may_creep_toward_a_wall_that_a_fast_one_may_not():
    sh = _core.ScanGuard()
    wall = scan_with_wall_ahead(0.5)
    assert sh.filter(0.2, 0.0, 0.2, wall, ANGLES)[0] == 0.2   # 0.02 + 0.045 m to stop: clear
    assert sh.filter(0.9, 0.0, 0.9, wall, ANGLES)[0] < 0.9


def test_points_behind_or_beside_do_not_block_driving_away():
    sh = _core.ScanGuard()
    r = np.full(360, np.inf)
    r[0] = 0.2      # a pedestrian touching the robot from behind (angle -pi)
    r[90] = 0.21    # and one at the side (angle -pi/2)
    assert sh.filter(0.8, 0.0, 0.8, r, ANGLES)[0] == 0.8
    # the same pedestrian in front blocks it
    r2 = np.full(360, np.inf)
    r2[180] = 0.3
    assert sh.filter(0.8, 0.0, 0.8, r2, ANGLES)[0] == 0.0


def test_turning_arc_is_checked_not_the_straight_line():
    sh = _core.ScanGuard()
    r = np.full(360, np.inf)
    r[180] = 0.7    # a point straight ahead, inside the 0.6 m + 0.23 m a straight stop needs at 1 m/s
    # a left turn of curvature 2/m passes it at >= 0.37 m
    assert sh.filter(1.0, 2.0, 1.0, r, ANGLES)[0] == 1.0
    assert sh.filter(1.0, 0.0, 1.0, r, ANGLES)[0] < 1.0


def test_bad_input_is_rejected():
    sh = _core.ScanGuard()
    with pytest.raises(ValueError, match="non-finite"):
        sh.filter(math.nan, 0.0, 0.0, np.full(360, np.inf), ANGLES)
    with pytest.raises(ValueError, match="angles"):
        sh.filter(0.5, 0.0, 0.0, np.full(10, np.inf), ANGLES)
    bad = _core.ScanGuardSettings()
    bad.radius = 0.0
    with pytest.raises(ValueError, match="radius"):
        bad.validate()
    bad = _core.ScanGuardSettings()
    bad.scales = [1.5]
    with pytest.raises(ValueError, match="scales"):
        _core.ScanGuard(bad)
    # NaN / zero ranges are no returns, not obstacles
    r = np.full(360, np.nan)
    r[180] = 0.0
    assert sh.filter(0.8, 0.0, 0.8, r, ANGLES)[0] == 0.8
