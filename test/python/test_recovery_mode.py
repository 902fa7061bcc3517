"""The recovery-point selector on constructed critic values and distances, and the mode
switcher on synthetic pose / covariance streams."""

import math

import numpy as np
import pytest

from rl2.nav.mode_switcher import PAPER_ETA, ModeSwitcher, SwitcherSettings, compose, inverse
from rl2.nav.recovery_selector import SelectorSettings, distance_term, normalize_critic, select

POINTS = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]])
GOAL = (20.0, 0.0)


def test_terms_and_normalizations():
    np.testing.assert_allclose(distance_term(POINTS, GOAL), [-20 / 30, -10 / 30, 0.0])
    v = np.array([-30.0, -10.0, 10.0])
    np.testing.assert_allclose(normalize_critic(v, "share"), [0.0, 20 / 60, 40 / 60])
    np.testing.assert_allclose(normalize_critic(v, "minmax"), [0.0, 0.5, 1.0])
    np.testing.assert_allclose(normalize_critic(v, "none"), v)
    np.testing.assert_allclose(normalize_critic(np.full(4, 7.0), "share"), 0.25)  # all equal: no preference


def test_distance_wins_when_the_critic_has_no_preference():
    sel = select(np.zeros(3), np.full(3, 1 / 3), POINTS, GOAL)
    assert sel.index == 2  # the point at the goal


def test_critic_overrides_distance_when_the_near_point_is_blocked():
    # the point at the goal is unreachable through the crowd (very low value), the middle one is open
    sel = select(np.array([0.0, 20.0, -60.0]), np.full(3, 1 / 3), POINTS, GOAL, SelectorSettings(w_rl=2.0))
    assert sel.index == 1
    # with the paper's weights, the same values: 0.5 * share vs 1.0 * distance share
    s = select(np.array([0.0, 20.0, -60.0]), np.full(3, 1 / 3), POINTS, GOAL)
    expect = 0.5 * normalize_critic(np.array([0.0, 20.0, -60.0]), "share") + 0.2 / 3 + distance_term(POINTS, GOAL)
    np.testing.assert_allclose(s.scores, expect)
    assert s.index == int(np.argmax(expect))


def test_corner_share_breaks_ties():
    pts = np.array([[0.0, 5.0], [0.0, -5.0]])
    sel = select(np.zeros(2), np.array([0.3, 0.7]), pts, (10.0, 0.0))
    assert sel.index == 1


def test_choice_sticks_unless_clearly_beaten():
    pts = np.array([[0.0, 5.0], [0.0, -5.0], [30.0, 0.0]])
    w = np.array([0.5, 0.5, 0.0])
    # two points nearly tied (critic a hair apart), a third far worse
    a = select(np.array([10.0, 10.2, -50.0]), w, pts, (10.0, 0.0))
    assert a.index == 1
    # the tie flips by a hair: the current choice (1) stays ...
    b = select(np.array([10.2, 10.0, -50.0]), w, pts, (10.0, 0.0), current=1)
    assert b.index == 1 and int(np.argmax(b.scores)) == 0
    # ... without hysteresis it would flip, and a clear win moves it
    assert select(np.array([10.2, 10.0, -50.0]), w, pts, (10.0, 0.0), SelectorSettings(switch_margin=0.0), current=1).index == 0
    assert select(np.array([30.0, 10.0, -50.0]), w, pts, (10.0, 0.0), current=1).index == 0
    with pytest.raises(ValueError, match="switch_margin"):
        select(np.zeros(3), w, pts, (0.0, 0.0), SelectorSettings(switch_margin=2.0))


def test_selector_rejects_bad_input():
    with pytest.raises(ValueError, match="no candidate"):
        select(np.zeros(0), np.zeros(0), np.zeros((0, 2)), GOAL)
    with pytest.raises(ValueError, match="finite"):
        select(np.array([np.nan, 0, 0]), np.full(3, 1 / 3), POINTS, GOAL)
    with pytest.raises(ValueError, match="weights"):
        select(np.zeros(3), np.full(2, 0.5), POINTS, GOAL)
    with pytest.raises(ValueError, match="normalization"):
        SelectorSettings(normalization="softmax").validate()


def test_pose_algebra():
    a, b = (1.0, 2.0, 0.5), (-0.3, 0.7, -1.2)
    np.testing.assert_allclose(compose(inverse(a), compose(a, b)), b, atol=1e-12)


def stream(sw, t0, t1, odom_fn, pose_fn, cov_fn, match=0.9, dt=0.1, score_fn=None):
    changes = []
    for i in range(round((t1 - t0) / dt)):
        t = t0 + i * dt
        score = None if score_fn is None else score_fn(t)
        if sw.update(t, odom_fn(t), pose_fn(t), cov_fn(t), cov_fn(t), match, score=score):
            changes.append((round(t, 2), sw.mode))
    return changes


def test_jump_enters_recovery_and_restarts_from_odometry():
    sw = ModeSwitcher()
    odom = lambda t: (0.5 * t + 100.0, 50.0, 0.0)   # noqa: E731  (odom frame offset from the map)
    good = lambda t: (0.5 * t, 0.0, 0.0)             # noqa: E731
    assert stream(sw, 0, 5, odom, good, lambda t: 0.01) == []
    assert sw.mode == "normal" and sw.deviation < 1e-9
    # the localizer jumps 4 m sideways (locked onto a look-alike aisle) at t = 5
    jumped = lambda t: (0.5 * t, 4.0, 0.0)           # noqa: E731
    ch = stream(sw, 5, 6, odom, jumped, lambda t: 0.01)
    assert ch == [(5.5, "recovery")]                 # after the 0.5 s hold
    assert "odometry prediction" in sw.reason
    np.testing.assert_allclose(sw.restart_pose[:2], (0.5 * 5.5, 0.0), atol=1e-9)
    # restarted there, the localizer is uncertain for a while, then converges on the truth
    assert stream(sw, 6, 8, odom, good, lambda t: 0.3) == []
    ch = stream(sw, 8, 10, odom, good, lambda t: 0.01)
    assert [m for _, m in ch] == ["normal"]


def test_a_two_metre_jump_enters_recovery_with_the_default_but_not_with_the_papers_eta():
    # a localizer put 2 m off (a kidnap under the paper's 3 m) stays there without help
    odom = lambda t: (0.5 * t + 100.0, 50.0, 0.0)   # noqa: E731
    good = lambda t: (0.5 * t, 0.0, 0.0)             # noqa: E731
    off = lambda t: (0.5 * t + 1.6, 1.2, 0.0)        # noqa: E731  (2.0 m from the truth)
    paper = ModeSwitcher(SwitcherSettings(eta=PAPER_ETA))
    sw = ModeSwitcher()
    assert sw.s.eta == 1.5 and PAPER_ETA == 3.0
    for s in (paper, sw):
        assert stream(s, 0, 5, odom, good, lambda t: 0.01) == []
    assert stream(paper, 5, 20, odom, off, lambda t: 0.01) == [] and paper.mode == "normal"
    assert stream(sw, 5, 6, odom, off, lambda t: 0.01) == [(5.5, "recovery")]
    assert "odometry prediction" in sw.reason
    np.testing.assert_allclose(sw.restart_pose[:2], good(5.5)[:2], atol=1e-9)
    # odometry drift of a metre since the last trusted fix is no alarm
    drift = lambda t: (0.5 * t + 0.9, 0.0, 0.0)      # noqa: E731
    quiet = ModeSwitcher()
    assert stream(quiet, 0, 5, odom, good, lambda t: 0.01) == []
    assert stream(quiet, 5, 20, odom, drift, lambda t: 0.01, match=0.2) == [] and quiet.mode == "normal"


def test_covariance_hysteresis_does_not_flap():
    sw = ModeSwitcher()
    odom = lambda t: (t, 0.0, 0.0)  # noqa: E731
    pose = odom
    # normal mode, covariance hovering about eta_c (0.19 .. 0.21) in bursts shorter than enter_hold: no entry
    hover_c = lambda t: 0.5 * (0.2 + 0.01 * math.sin(7 * t))  # each axis; the trace oscillates about 0.2  # noqa: E731
    assert stream(sw, 0, 3, odom, pose, hover_c) == []
    # clearly above eta_c: one entry after the hold
    ch = stream(sw, 3, 4, odom, pose, lambda t: 0.15)
    assert len(ch) == 1 and ch[0][1] == "recovery" and 3.0 <= ch[0][0] <= 3.5 and "covariance" in sw.reason
    assert sw.restart_pose is None  # unsure but not jumped: no restart from odometry
    # hovering about eta_c or about eta_rc (dips shorter than leave_hold): stays in recovery
    assert stream(sw, 4, 6, odom, pose, hover_c) == []
    hover_rc = lambda t: 0.5 * (0.08 + 0.01 * math.sin(9 * t))  # noqa: E731
    assert stream(sw, 6, 9, odom, pose, hover_rc) == []
    # clearly below eta_rc for > 1 s: back to normal, once
    ch = stream(sw, 9, 11, odom, pose, lambda t: 0.01)
    assert [m for _, m in ch] == ["normal"] and "re-localized" in sw.reason


def test_low_match_score_keeps_recovery():
    sw = ModeSwitcher()
    odom = lambda t: (t, 0.0, 0.0)  # noqa: E731
    stream(sw, 0, 1, odom, odom, lambda t: 0.2)
    assert sw.mode == "recovery"
    assert stream(sw, 1, 4, odom, odom, lambda t: 0.01, match=0.2) == []  # confident but matching badly
    assert stream(sw, 4, 6, odom, odom, lambda t: 0.01, match=0.8)[0][1] == "normal"


def test_switcher_rejects_bad_settings_and_input():
    with pytest.raises(ValueError, match="eta_rc"):
        SwitcherSettings(eta_rc=0.3, eta_c=0.2).validate()
    with pytest.raises(ValueError, match="non-finite"):
        ModeSwitcher().update(0.0, (0, 0, 0), (math.nan, 0, 0), 0.01, 0.01)


def test_trusted_start_pose_catches_a_jump_before_any_trusted_update():
    # the airport failure: a crowd at the start keeps the match score below min_match, so no
    # update is ever trusted; the filter then locks onto a look-alike place 39 m away with a
    # small covariance. Without an anchor the deviation test is blind; the trusted start pose
    # (the /initialpose the localizer was given) is the anchor.
    odom = lambda t: (0.5 * t + 3.0, -2.0, 0.0)   # noqa: E731  (odom frame offset from the map)
    good = lambda t: (0.5 * t, 0.0, 0.0)            # noqa: E731
    far = lambda t: good(t) if t < 2.5 else (41.0, 30.0, 2.0)  # noqa: E731
    blind = ModeSwitcher()
    assert stream(blind, 0, 10, odom, far, lambda t: 0.01, match=0.3) == []
    sw = ModeSwitcher()
    sw.trust(good(0.0), odom(0.0))
    assert stream(sw, 0, 2.5, odom, far, lambda t: 0.01, match=0.3) == []
    ch = stream(sw, 2.5, 4, odom, far, lambda t: 0.01, match=0.3)
    assert ch == [(3.0, "recovery")] and "odometry prediction" in sw.reason
    np.testing.assert_allclose(sw.restart_pose[:2], good(3.0)[:2], atol=1e-9)
    with pytest.raises(ValueError, match="trusted fix"):
        sw.trust((math.inf, 0.0, 0.0), odom(0.0))


def test_enter_hold_runs_on_the_clock_when_the_filter_stops_updating():
    # the airport misses of the ROC: the filter jumps 20 m, then the robot freezes, so the
    # filter (which updates on motion only) gives no second update to complete the hold
    odom = lambda t: (0.5 * min(t, 2.0) + 10.0, 5.0, 0.0)  # noqa: E731  (stops at t = 2)
    sw = ModeSwitcher()
    sw.trust((0.0, 0.0, 0.0), odom(0.0))
    assert stream(sw, 0, 2, odom, lambda t: (0.5 * t, 0.0, 0.0), lambda t: 0.01) == []
    assert sw.update(2.0, odom(2.0), (21.0, 3.0, 0.0), 0.01, 0.01, 0.9) is False  # one update: jumped
    assert sw.tick(2.3, odom(2.3)) is False and sw.mode == "normal"               # hold not run out
    assert sw.tick(2.5, odom(2.5)) is True and sw.mode == "recovery"              # no update needed
    assert "odometry prediction" in sw.reason
    np.testing.assert_allclose(sw.restart_pose[:2], (1.0, 0.0), atol=1e-9)
    assert sw.tick(3.0, odom(3.0)) is False                                       # entered once
    # leaving still needs updates: ticks alone never end recovery
    assert not any(sw.tick(3.0 + 0.1 * i) for i in range(50)) and sw.mode == "recovery"


def test_tick_without_a_pending_condition_or_after_a_new_fix_does_nothing():
    odom = lambda t: (t, 0.0, 0.0)  # noqa: E731
    sw = ModeSwitcher()
    assert sw.tick(100.0) is False  # nothing was ever pending
    sw.trust(odom(0.0), odom(0.0))
    assert stream(sw, 0, 1, odom, odom, lambda t: 0.01) == []
    assert sw.update(1.0, odom(1.0), (1.0, 5.0, 0.0), 0.01, 0.01) is False  # a jump begins the hold
    sw.trust((1.0, 5.0, 0.0), odom(1.0))  # a user's "2D Pose Estimate" says it is right there
    assert sw.tick(5.0, odom(1.0)) is False and sw.mode == "normal"
    # a condition that cleared at the last update is not pending any more
    sw.update(5.1, odom(1.0), (1.0, 5.0, 0.0), 0.5, 0.5)   # covariance too high
    sw.update(5.2, odom(1.0), (1.0, 5.0, 0.0), 0.01, 0.01)  # cleared
    assert sw.tick(9.0, odom(1.0)) is False and sw.mode == "normal"
    with pytest.raises(ValueError, match="non-finite"):
        sw.tick(math.nan)
    with pytest.raises(ValueError, match="non-finite"):
        sw.tick(1.0, (0.0, math.inf, 0.0))


def scan_fit(truth):
    """A scorer for time t: the scan's likelihood peaks at the true pose (1 + 30 at it,
    falling off over ~0.3 m and ~0.2 rad), as a beam model's does."""
    def at(t):
        def score(poses):
            p = np.asarray(poses, dtype=float)
            x, y, yaw = truth(t)
            d2 = (p[:, 0] - x) ** 2 + (p[:, 1] - y) ** 2
            dw = np.arctan2(np.sin(p[:, 2] - yaw), np.cos(p[:, 2] - yaw))
            return 1.0 + 30.0 * np.exp(-d2 / 0.1 - dw ** 2 / 0.04)
        return score
    return at


def test_veto_keeps_a_localizer_the_scan_agrees_with_against_drifted_odometry():
    # the airport's false alarms: no trusted fix for ~30 m in a crowd (match < min_match), the
    # odometry prediction drifts 2 m while the filter tracks the truth
    odom = lambda t: (0.5 * t + 100.0, 50.0 + 0.08 * t, 0.0)  # noqa: E731  (drifts 0.08 m/s sideways)
    good = lambda t: (0.5 * t, 0.0, 0.0)                        # noqa: E731
    fit = scan_fit(good)
    plain, veto = ModeSwitcher(SwitcherSettings(veto_ratio=0.0)), ModeSwitcher(SwitcherSettings(veto_ratio=1.25))
    for sw in (plain, veto):
        sw.trust(good(0.0), odom(0.0))
    assert stream(plain, 0, 30, odom, good, lambda t: 0.01, match=0.2, score_fn=fit) == [(19.3, "recovery")]
    assert plain.vetoes == 0 and plain.restart_pose is not None  # the paper's rule restarts at the prediction
    # judged with the veto off too (for rl2.eval.lost_roc.veto_report): the scan fit the localizer
    assert len(plain.alarm_fits) == 1 and not plain.alarm_fits[0].vetoed
    assert plain.alarm_fits[0].at_pose > 10 * plain.alarm_fits[0].at_predicted
    assert plain.alarm_fits[0].max_step < 0.05  # drift creeps (0.008 m per update here)
    assert stream(veto, 0, 30, odom, good, lambda t: 0.01, match=0.2, score_fn=fit) == []
    assert veto.mode == "normal" and veto.vetoes == 1 and "vetoed" in veto.veto_reason
    at_pose, at_pred = veto.last_veto
    assert at_pose > 25 and at_pred < 2                          # the prediction was ~1.5 m off
    assert veto.deviation < 0.9                                  # re-anchored at the localizer's pose
    # without a scorer there is nothing to veto with: the paper's rule
    blind = ModeSwitcher(SwitcherSettings(veto_ratio=1.25))
    blind.trust(good(0.0), odom(0.0))
    assert stream(blind, 0, 30, odom, good, lambda t: 0.01, match=0.2) == [(19.3, "recovery")]


def test_veto_lets_a_kidnap_and_a_covariance_alarm_through():
    odom = lambda t: (0.5 * t + 100.0, 50.0, 0.0)   # noqa: E731
    good = lambda t: (0.5 * t, 0.0, 0.0)             # noqa: E731
    off = lambda t: (0.5 * t + 1.6, 1.2, 0.0)        # noqa: E731  (put 2.0 m off: the scan fits the prediction)
    sw = ModeSwitcher(SwitcherSettings(veto_ratio=1.25))
    assert stream(sw, 0, 5, odom, good, lambda t: 0.01, score_fn=scan_fit(good)) == []
    assert stream(sw, 5, 6, odom, off, lambda t: 0.01, score_fn=scan_fit(good)) == [(5.5, "recovery")]
    assert sw.vetoes == 0 and sw.last_veto[1] > 25 * sw.last_veto[0]
    np.testing.assert_allclose(sw.restart_pose[:2], good(5.5)[:2], atol=1e-9)
    # a jump the scan agrees with (an aliased place, the corridor's featureless middle) is
    # still a jump: the one-update step of 2 m rules the veto out
    alias = ModeSwitcher(SwitcherSettings(veto_ratio=1.25))
    assert stream(alias, 0, 5, odom, good, lambda t: 0.01, score_fn=scan_fit(good)) == []
    assert stream(alias, 5, 6, odom, off, lambda t: 0.01, score_fn=scan_fit(off)) == [(5.5, "recovery")]
    fit = alias.alarm_fits[0]
    assert fit.at_pose > 25 * fit.at_predicted and fit.max_step > 1.9 and not fit.vetoed and alias.vetoes == 0
    # a deviation that comes with an uncertain filter is not vetoed, even where the scan agrees
    cov = ModeSwitcher(SwitcherSettings(veto_ratio=1.25))
    assert stream(cov, 0, 5, odom, good, lambda t: 0.01, score_fn=scan_fit(off)) == []
    assert stream(cov, 5, 6, odom, off, lambda t: 0.5, score_fn=scan_fit(off)) == [(5.5, "recovery")]
    assert cov.vetoes == 0 and cov.last_veto is None


def test_veto_on_the_clock_moves_the_estimate_by_odometry():
    # the hold runs out on a tick: the last update's estimate is carried to now by odometry
    odom = lambda t: (0.5 * t + 10.0, 5.0 + 0.3 * t, 0.0)  # noqa: E731  (drifts 0.3 m/s sideways)
    good = lambda t: (0.5 * t, 0.0, 0.0)                    # noqa: E731
    sw = ModeSwitcher(SwitcherSettings(veto_ratio=1.25))
    sw.trust(good(0.0), odom(0.0))
    assert stream(sw, 0, 5.2, odom, good, lambda t: 0.01, match=0.2) == []  # the alarm's hold begins at 5.1
    assert sw.deviation > 1.5 and sw.mode == "normal"
    assert sw.tick(5.3, odom(5.3), score=scan_fit(good)(5.3)) is False and sw.vetoes == 0  # hold not run out
    assert sw.tick(5.6, odom(5.6), score=scan_fit(good)(5.6)) is False and sw.mode == "normal"
    assert sw.vetoes == 1
    # the new fix: the estimate of 5.1 moved by the odometry of 5.1 -> 5.6 (0.25, 0.15)
    np.testing.assert_allclose(sw.anchor[0][:2], (0.5 * 5.1 + 0.25, 0.15), atol=1e-9)
    np.testing.assert_allclose(sw.predicted(odom(6.0))[:2], (3.0, 0.27), atol=1e-9)


def test_veto_rejects_bad_settings_and_scores():
    with pytest.raises(ValueError, match="veto_ratio"):
        SwitcherSettings(veto_ratio=0.5).validate()
    with pytest.raises(ValueError, match="veto_ratio"):
        SwitcherSettings(veto_ratio=math.nan).validate()
    with pytest.raises(ValueError, match="jump_step"):
        SwitcherSettings(jump_step=0.0).validate()
    odom = lambda t: (0.5 * t, 0.0, 0.0)             # noqa: E731
    sw = ModeSwitcher(SwitcherSettings(veto_ratio=1.25))
    sw.trust((0.0, 0.0, 0.0), odom(0.0))
    with pytest.raises(ValueError, match="finite likelihoods"):
        stream(sw, 0, 2, odom, lambda t: (0.5 * t, 3.0, 0.0), lambda t: 0.01, score_fn=lambda t: (lambda p: [1.0]))


def test_the_switchers_measured_defaults():
    # eta 1.5 m (the paper's 3.0 misses kidnaps under 3 m) and the drift veto (docs/studies)
    assert SwitcherSettings().veto_ratio == 1.25 and SwitcherSettings().eta == 1.5
