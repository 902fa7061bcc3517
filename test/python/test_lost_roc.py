"""rl2.eval.lost_roc: ground-truth lost time, switcher replay and ROC on synthetic traces."""

import numpy as np
import pytest

from rl2.eval.lost_roc import alarms, as_array, auc, explain, lost_time, operating_point, roc
from rl2.nav.mode_switcher import SwitcherSettings


def make_trace(T=60.0, dt=0.5, jump_at=None, jump=(5.0, 0.0), cov=0.02, cov_rise_at=None, match=0.8):
    """Robot driving +x at 0.5 m/s; perfect odometry; the estimate equals the truth until
    jump_at, then is offset by `jump` (the truth keeps going)."""
    rows = []
    for t in np.arange(0.0, T, dt):
        x = 0.5 * t
        ex, ey = x, 0.0
        if jump_at is not None and t >= jump_at:
            ex, ey = x + jump[0], jump[1]
        c = cov if cov_rise_at is None or t < cov_rise_at else 0.5
        rows.append((t, x, 0.0, 0.0, ex, ey, 0.0, c / 2, c / 2, match, x, 0.0))
    return as_array(rows)


def test_lost_time_is_end_of_first_stretch_beyond_distance():
    assert lost_time(make_trace()) is None
    tr = make_trace(jump_at=20.0)
    assert lost_time(tr) == pytest.approx(30.0)
    # a 2 m offset is never lost; one good update breaks a stretch
    assert lost_time(make_trace(jump_at=20.0, jump=(2.0, 0.0))) is None
    tr2 = tr.copy()
    k = int(np.searchsorted(tr2[:, 0], 25.0))
    tr2[k, 4:6] = tr2[k, 10:12]
    assert lost_time(tr2) == pytest.approx(35.5)


def test_replay_detects_a_jump_and_a_covariance_rise():
    s = SwitcherSettings()
    a = alarms(make_trace(jump_at=20.0), s)
    assert a and 20.0 <= a[0] <= 21.0  # deviation 5 m > eta, after the 0.5 s hold
    assert alarms(make_trace(), s) == []
    a2 = alarms(make_trace(cov_rise_at=10.0), s)
    assert a2 and 10.0 <= a2[0] <= 11.0
    assert alarms(make_trace(cov_rise_at=10.0), SwitcherSettings(eta_c=1.0, eta_rc=0.08)) == []


def test_operating_point_counts_detections_false_alarms_and_latency():
    traces = [make_trace(jump_at=20.0), make_trace(jump_at=15.0), make_trace(), make_trace(cov_rise_at=30.0)]
    p = operating_point(traces, SwitcherSettings())
    assert (p.lost, p.detected, p.not_lost, p.false_alarms) == (2, 2, 2, 1)
    assert p.tpr == 1.0 and p.fpr == 0.5
    assert 0.0 <= p.latency <= 1.0
    # deviation alone: no false alarm from the covariance rise; too high a threshold misses
    curves = roc(traces, etas=(3.0, 10.0), eta_cs=(0.2, 1.0))
    dev = {q.eta: q for q in curves["deviation"]}
    assert dev[3.0].tpr == 1.0 and dev[3.0].fpr == 0.0
    assert dev[10.0].tpr == 0.0
    cov = {q.eta_c: q for q in curves["covariance"]}
    assert cov[0.2].fpr == 0.5 and cov[0.2].tpr == 0.0 and cov[1.0].fpr == 0.0
    assert auc(curves["deviation"]) == pytest.approx(1.0)
    labels = [q.label for q in curves["combined"]]
    assert labels[0] == "eta=1.5, eta_c=0.2" and labels[-1] == "eta=3, eta_c=0.2 (paper)"
    assert [q.label for q in roc(traces, SwitcherSettings(eta=3.0))["combined"]][-1] == "eta=3, eta_c=0.4"
    # a 5 m jump that lasts 5 s is neither lost nor clean: reported apart
    brief = make_trace(jump_at=20.0)
    k = int(np.searchsorted(brief[:, 0], 25.0))
    brief[k:, 4:6] = brief[k:, 10:12]
    q = operating_point([brief], SwitcherSettings())
    assert (q.lost, q.not_lost, q.brief, q.brief_alarms) == (0, 0, 1, 1)


def test_late_alarm_is_a_miss():
    # the estimate jumps 5 m at t=20 (lost at 30) and the covariance then grows slowly:
    # a covariance detector at 0.15 fires before the lost time, one at 0.4 only after it
    rows = []
    for t in np.arange(0.0, 80.0, 0.5):
        off = 5.0 if t >= 20.0 else 0.0
        c = 0.02 + 0.02 * max(0.0, t - 20.0)
        rows.append((t, 0.5 * t, 0.0, 0.0, 0.5 * t + off, 0.0, 0.0, c / 2, c / 2, 0.8, 0.5 * t, 0.0))
    tr = as_array(rows)
    assert lost_time(tr) == pytest.approx(30.0)
    early = operating_point([tr], SwitcherSettings(eta=1e9, eta_c=0.15))
    assert early.detected == 1 and 6.0 <= early.latency <= 8.5
    late = operating_point([tr], SwitcherSettings(eta=1e9, eta_c=0.4))
    assert alarms(tr, SwitcherSettings(eta=1e9, eta_c=0.4))  # it does fire, at ~40 s
    assert late.lost == 1 and late.detected == 0


def test_explain_lists_false_alarms_and_misses_with_what_the_switcher_saw():
    traces = [make_trace(jump_at=20.0), make_trace(), make_trace(cov_rise_at=30.0)]
    wrong = explain(traces, SwitcherSettings())
    assert [(e["episode"], e["kind"]) for e in wrong] == [(2, "false alarm")]
    (t, why, err, cov, match), = wrong[0]["alarms"]
    assert 30.0 <= t <= 31.0 and "covariance" in why
    assert err == pytest.approx(0.0) and cov == pytest.approx(0.5) and match == pytest.approx(0.8)
    assert wrong[0]["t_lost"] is None and wrong[0]["max_error"] == pytest.approx(0.0)
    # deviation off: the jump is missed; the covariance rise is then no false alarm either
    missed = explain(traces, SwitcherSettings(eta=1e9, eta_c=1.0, eta_rc=0.08))
    assert [(e["episode"], e["kind"], e["alarms"]) for e in missed] == [(0, "missed", [])]
    assert missed[0]["t_lost"] == pytest.approx(30.0) and missed[0]["max_error"] == pytest.approx(5.0)


def test_bad_traces_are_rejected():
    with pytest.raises(ValueError):
        as_array([(0.0,) * 11])
    tr = make_trace()
    tr[3, 4] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        as_array(tr)
    with pytest.raises(ValueError, match="decrease"):
        as_array(make_trace()[::-1])


def test_alarm_fits_sort_alarms_by_the_truth_and_the_report_counts_vetoes():
    from rl2.eval.lost_roc import alarm_fits, veto_report
    rows = [{"alarms": "1.41/0.05/1.57/0.08v;0.37/2.10/0.09/2.05"}, {"alarms": ""},
            {"alarms": "1.51/4.00/0.11/3.98;1.12/1.90/0.16/1.90;0.9/0.2/0.3/0.1"}, {"other": 1}]
    fits = alarm_fits(rows)
    assert fits == {"drift": [(1.41, 0.08)], "jump": [(0.37, 2.05), (1.51, 3.98), (1.12, 1.90)], "other": [(0.9, 0.1)]}
    text = veto_report(rows, ratios=(1.1, 1.25))
    # the corridor's 4 m kidnap that fit 1.5 times better is a jump: never vetoed
    assert "veto_ratio 1.1, jump_step 0.5 m: vetoes 1 of 1 drift alarms, 0 of 3 jumps, 0 of 1 others" in text
    assert "vetoes 1 of 1 drift alarms, 1 of 3 jumps" in veto_report(rows, ratios=(1.25,), jump_step=5.0)
    with pytest.raises(ValueError, match="cannot read"):
        alarm_fits([{"alarms": "1.2/0.3/0.1"}])


def test_the_roc_file_records_its_provenance_and_the_traces(tmp_path):
    """tools/studies/lost_detector_report --load: the JSON (rl2.eval.lost_roc.report) carries the analysis'
    provenance and the recording run's; the plot and the printed report carry it too."""
    import json
    import os
    import subprocess
    import sys
    from conftest import REPO
    from rl2.eval.lost_roc import report
    traces = [make_trace(jump_at=20.0), make_trace(), make_trace(cov_rise_at=30.0)]
    recorded = {"code_fingerprint": "a" * 64, "git_commit": "1" * 40, "command": "lost_detector_report --save"}
    meta = {"command": "x", "planner": "dwa", "pedestrians": 0, "provenance": recorded,
            "episodes": [{"task": "corridor", "seed": i, "kidnap": None, "outcome": "success"} for i in range(3)]}
    path = tmp_path / "traces.npz"
    np.savez_compressed(path, meta=json.dumps(meta), **{f"trace_{i}": t for i, t in enumerate(traces)})
    out, png = tmp_path / "roc.json", tmp_path / "roc.png"
    script = os.path.join(REPO, "tools", "studies", "lost_detector_report")
    r = subprocess.run([sys.executable, script, "--load", str(path), "--json", str(out), "--plot", str(png)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert doc["traces_provenance"] == recorded and doc["episodes"] == 3 and doc["lost"] == 1
    assert doc["provenance"]["argv"][:3] == ["tools/studies/lost_detector_report", "--load", str(path)]
    assert len(doc["provenance"]["code_fingerprint"]) == 64 and "provenance" not in doc["meta"]
    assert f"code fingerprint {doc['provenance']['code_fingerprint']}" in r.stdout.splitlines()[-1]
    from PIL import Image
    assert json.loads(Image.open(png).text["Comment"].split(" ", 2)[2]) == doc["provenance"]
    # traces recorded here: no traces_provenance of their own
    own = report(roc(traces), 3, {}, {"code_fingerprint": "b" * 64})
    assert own["provenance"]["code_fingerprint"] == "b" * 64 and "traces_provenance" not in own
    assert report(roc(traces), 3, {}, {}, loaded=True)["traces_provenance"] is None
