"""rl2._core.ScanAlignment from Python (rl2/scan_alignment.h; the fit itself is gtested): a
simulated scan brings a misplaced estimate back to the truth; bad input is refused with a reason."""

import math

import numpy as np
import pytest

from rl2 import _core
from rl2.sim.world import World


def corridor_scan():
    w = World.from_scenario("corridor", pedestrians=100, seed=3)
    for _ in range(10):
        w.step_raw(np.zeros((1, 2)))
    scan = np.asarray(w.scans[0], dtype=np.float32)
    angles = -math.pi + np.arange(scan.size) * 2 * math.pi / scan.size  # the simulated lidar's beams
    return w, scan, angles


def test_a_misplaced_estimate_comes_back_to_the_truth():
    w, scan, angles = corridor_scan()
    truth = w.true_poses[0]
    fit = _core.ScanAlignment(w.scenario.grid)
    r = fit.align((truth[0] - 0.04, truth[1] + 0.02, truth[2] - 0.12), scan, angles)
    assert r["ok"], r["why"]
    assert math.hypot(r["pose"][0] - truth[0], r["pose"][1] - truth[1]) < 0.02
    assert abs(r["pose"][2] - truth[2]) < 0.02
    assert r["points"] >= 40 and 0.0 < r["rms"] < 0.1


def test_no_points_is_a_refusal_with_its_reason():
    w, scan, angles = corridor_scan()
    fit = _core.ScanAlignment(w.scenario.grid)
    r = fit.align(tuple(w.true_poses[0]), np.full_like(scan, np.inf), angles)
    assert not r["ok"] and "scan points" in r["why"]


def test_bad_input_is_refused():
    w, scan, angles = corridor_scan()
    fit = _core.ScanAlignment(w.scenario.grid)
    with pytest.raises(ValueError, match="pose"):
        fit.align((1.0, 2.0), scan, angles)
    with pytest.raises(ValueError, match="one length"):
        fit.align((1.0, 2.0, 0.0), scan, angles[:-1])
    with pytest.raises(ValueError, match="finite"):
        fit.align((float("nan"), 2.0, 0.0), scan, angles)
