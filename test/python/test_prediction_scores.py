"""Recorded pedestrians (rl2.sim.recordings) and the predictors scored on them
(rl2.eval.prediction_scores, tools/studies/score_predictor): files written by the test (straight
walkers: constant velocity is exact; malformed rows refused naming the line), then the shared
ETH/UCY recordings (skipped, naming the path, where they are absent)."""

import os
import subprocess
import sys

import numpy as np
import pytest

from rl2 import _core
from rl2.eval import prediction_scores as ps
from rl2.sim import recordings

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def write(path, rows):
    with open(path, "w") as f:
        for r in rows:
            f.write("\t".join(str(v) for v in r) + "\n")
    return str(path)


def straight_walkers(path, n_frames=40, gap_for=None):
    """Three people on straight lines at 2.5 Hz (frames 10 apart), two of them passing 3 m apart."""
    rows = []
    for k in range(n_frames):
        for pid, (x0, y0, vx, vy) in enumerate([(0, 0, 1.2, 0.0), (30, 3, -1.0, 0.2), (10, 10, 0.0, 0.0)], 1):
            if pid == gap_for and k == 20:
                continue
            rows.append((100 + 10 * k, pid, x0 + vx * 0.4 * k, y0 + vy * 0.4 * k))
    return write(path, rows)


def test_load_and_its_errors(tmp_path):
    rec = recordings.load(straight_walkers(tmp_path / "walk.txt", gap_for=2))
    assert rec.frame_step == 10 and rec.first_frame == 100 and rec.steps == 40
    assert list(rec.ids) == [1, 2, 3] and rec.gaps == 1
    assert np.isnan(rec.positions[20, 1, 0]) and np.allclose(rec.positions[5, 0], [2.4, 0.0])
    assert rec.median_moving_speed() == pytest.approx(1.02, abs=0.2) and not rec.notes
    fast = recordings.load(straight_walkers(tmp_path / "walk.txt"), dt=0.2)  # 2.4 m/s: suspect timing
    assert fast.notes and "suspect" in fast.notes[0]
    with pytest.raises(FileNotFoundError, match="nowhere.txt"):
        recordings.load(str(tmp_path / "nowhere.txt"))
    for rows, what in [([(1, 1, 0.0)], "4 columns"), ([(1, 1, 0.0, "nan")], "not finite"),
                       ([(1, 1, 0.0, "x")], "not a number"), ([(1, 1, 0, 0), (1, 1, 1, 1)], "twice")]:
        with pytest.raises(ValueError, match=what):
            recordings.load(write(tmp_path / "bad.txt", rows))
    with pytest.raises(ValueError, match=r"bad.txt:2"):
        recordings.load(write(tmp_path / "bad.txt", [(1, 1, 0, 0), (11, 1, 0)]))


def test_straight_walkers_are_constant_velocity(tmp_path):
    a = recordings.load(straight_walkers(tmp_path / "a.txt"))
    b = recordings.load(straight_walkers(tmp_path / "b.txt", n_frames=30))
    idx = ps.samples(a)
    # every full 20-step window of each person: 3 people x (40 - 19) windows
    assert len(idx) == 3 * (40 - ps.OBS - ps.PRED + 1)
    result = ps.score({"a": a, "b": b})
    for m in ("cv", "linear"):
        assert result["a"][m]["fde_12"] < 1e-6, m
    # people far apart walking on as they walk: the crowd model adds nothing
    assert result["a"]["social_force"]["fde_12"] < 1e-6
    # the shield's intent speeds the 1.02 m/s walker up to its preferred 1.15 m/s: a real error
    assert result["a"]["shield"]["fde_12"] > 0.05
    assert result["a"]["linear_fitted_on"] == ["b"]
    with pytest.raises(ValueError, match="at least two"):
        ps.score({"a": a}, ["linear"])
    with pytest.raises(ValueError, match="unknown predictors"):
        ps.score({"a": a, "b": b}, ["oracle"])
    lines = ps.table(result)
    assert lines[0].startswith("| scene") and len(lines) == 2 + 2 * len(ps.METHODS)


def need_ethucy():
    have = recordings.available()
    if len(have) < len(recordings.SCENES):
        pytest.skip(f"the ETH/UCY recordings are not at {recordings.scene_path('biwi_eth')} and beside it (RL2_DATA)")
    return have


def test_recorded_people():
    need_ethucy()
    recs = {s: recordings.load(s) for s in ("biwi_hotel", "crowds_zara01", "students001")}
    eth = recordings.load("biwi_eth")
    assert eth.notes, "biwi_eth's 2.5 m/s median at 0.4 s per step must be flagged"
    assert all(not r.notes for r in recs.values())
    result = ps.score(recs, max_samples=150)
    for name, row in result.items():
        cv = row["cv"]
        # constant velocity on these scenes: errors grow with the horizon, FDE at 4.8 s of the order
        # of the published 0.6-1.5 m
        assert cv["fde_1"] < cv["fde_3"] < cv["fde_5"] < cv["fde_12"], name
        assert 0.3 < cv["fde_12"] < 2.0, name
    # the crowd model without people minding each other is constant velocity exactly
    ws = _core.WorldSettings()
    c = ws.crowd
    c.people_interact = False
    ws.crowd = c
    rec = recs["crowds_zara01"]
    idx = ps.samples(rec)[:200]
    past, fut = ps.windows(rec, idx)
    assert np.allclose(ps.predict_social_force(rec, idx, ws), ps.predict_cv(past), atol=1e-9)


def test_score_predictor_script(tmp_path):
    need_ethucy()
    out = tmp_path / "scores.json"
    r = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "studies", "score_predictor"), "--scenes",
                        "biwi_hotel,uni_examples", "--max-samples", "60", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "| biwi_hotel (0.4 s) | 60 | cv |" in r.stdout and "beats constant velocity" in r.stdout
    import json
    d = json.load(open(out))
    assert d["provenance"]["git_commit"] and d["provenance"]["code_fingerprint"] and set(d["scenes"]) == {"biwi_hotel", "uni_examples"}
    bad = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "studies", "score_predictor"), "--scenes", "biwi_hotel",
                          "--frame-dt", "biwi_eth=0.8"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "not scored" in bad.stderr


def test_spacing_measures_how_close_people_come(tmp_path):
    """Two people walking side by side 0.8 m apart at 1.2 m/s and one standing 5 m away: the
    nearest-neighbour distances are 0.8 m (the pair) and ~5 m (the one standing), the only
    walking pair is the two, 0.8 m apart; and the distances do not depend on the assumed step."""
    rows = []
    for k in range(30):
        x = 1.2 * 0.4 * k
        rows += [(10 * k, 1, x, 0.0), (10 * k, 2, x, 0.8), (10 * k, 3, x, 5.8)]
    path = write(tmp_path / "pair.txt", rows)
    s = recordings.spacing(recordings.load(path))
    assert s.pairs == 29  # one pair per step with a next step
    assert s.pair_p10 == pytest.approx(0.8) and s.pair_p50 == pytest.approx(0.8)
    assert s.nearest_p1 == pytest.approx(0.8) and s.nearest_p50 == pytest.approx(0.8)
    slow = recordings.spacing(recordings.load(path, dt=0.8))  # speeds halved: 0.6 m/s, still walking
    assert slow.pairs == 29 and slow.pair_p50 == pytest.approx(0.8)
    # the third walks alongside too, 5 m off: too far to be a pair
    assert recordings.spacing(recordings.load(path), near=6.0).pairs == 29 * 3


def test_recording_timing_script():
    need_ethucy()
    r = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "studies", "recording_timing"), "--scenes",
                        "biwi_eth,biwi_hotel,crowds_zara01"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    rows = {line.split("|")[1].strip(): line for line in r.stdout.splitlines() if line.startswith("| biwi") or
            line.startswith("| crowds")}
    assert set(rows) == {"biwi_eth", "biwi_hotel", "crowds_zara01"}
    speed = {k: float(v.split("|")[4]) for k, v in rows.items()}
    assert speed["biwi_eth"] > 2.0 > speed["biwi_hotel"] > speed["crowds_zara01"] > 1.0
    bad = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "studies", "recording_timing"), "--scenes",
                          "no_such_scene"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "no file" in bad.stderr
