"""Issue 7's in-process bar: with the localizer kidnapped (told, with confidence, that the
robot is 4 m from where it is, 10 s into the episode), rl2 re-localizes through recovery in
>= 80 % of 102 seeded episodes (34 per scenario map, 100 pedestrians, the committed model).
The same episodes as `python -m rl2.eval.bench --methods rl2 --episodes 34 --kidnap 10,4
--max-time 120 --seeds dev` (the seeds eta and the veto were chosen on: this tests a bar, it reports no table) (README: 101 of 102, rotate in place 92 of 102 on the same seeds). ~90 s on
two cores. And a kidnap under the paper's 3 m deviation threshold: 2 m in the supermarket,
where a filter left 2 m off sits in the wrong aisle (README: 33 of 34 with rl2's eta 1.5 m,
17 of 34 with the paper's 3 m). ~40 s. And the mode switcher's veto on the real localizer:
through odometry drift it keeps a filter that tracks (~1 s)."""

import math
import os

import numpy as np

from rl2 import _core
from rl2.nav.mode_switcher import ModeSwitcher, SwitcherSettings
from rl2.sim.episode import PfLocalization
from rl2.sim.scenario import load_scenario

from rl2.eval import bench
from rl2.learn.rl_policy import DEFAULT_MODEL
from rl2.sim.metrics import wilson


def test_rl2_relocalizes_after_a_kidnap_in_at_least_80_percent_of_102_episodes():
    assert os.path.isfile(DEFAULT_MODEL), DEFAULT_MODEL
    jobs = bench.specs(["rl2"], list(bench.SCENARIOS), [100], 34, max_time=120.0, kidnap=(10.0, 4.0),
                       seed_base=bench.DEV_SEED_BASE)
    assert len(jobs) == 102 and len({(j.scenario, j.seed) for j in jobs}) == 102
    rows = [row for _, row, _ in bench.run_process(jobs, 2, DEFAULT_MODEL, progress=False)]
    back = sum(float(r["relocalized_after"]) >= 0 for r in rows)
    lo, hi = wilson(back, len(rows))
    by_map = {s: sum(float(r["relocalized_after"]) >= 0 for r in rows if r["scenario"] == s) for s in bench.SCENARIOS}
    assert back >= 0.8 * len(rows), f"re-localized {back} of {len(rows)} (Wilson {lo:.2f}-{hi:.2f}); per map {by_map}"


def test_rl2_relocalizes_after_a_two_metre_kidnap_in_the_supermarket():
    jobs = bench.specs(["rl2"], ["supermarket"], [100], 34, max_time=120.0, kidnap=(10.0, 2.0),
                       seed_base=bench.DEV_SEED_BASE)
    rows = [row for _, row, _ in bench.run_process(jobs, 2, DEFAULT_MODEL, progress=False)]
    back = sum(float(r["relocalized_after"]) >= 0 for r in rows)
    assert back >= 0.8 * len(rows), f"re-localized {back} of {len(rows)} after a 2 m kidnap"


def test_veto_keeps_a_tracking_localizer_through_odometry_drift():
    # the airport's false alarms, made quick: odometry 4x noisier than the World's (alpha2 0.1,
    # alpha3 0.2) and no fix trusted after the start (eta_rc tiny), so the prediction drifts
    # metres within a 20 m drive while the particle filter tracks the robot
    sc = load_scenario("supermarket", pedestrians=0)
    st = sc.world_settings()
    o = st.odometry
    o.alpha2, o.alpha3 = 0.1, 0.2
    st.odometry = o
    for seed in (1, 2):
        w = _core.World(sc.grid, st, sc.core_flows(), 0, np.array([(20.0, 17.2, 0.3)]), seed)
        nav = _core.NavigationField(w.distance_field, 6.1, 28.0, 0.5, 0.3)
        loc = PfLocalization(sc.grid, st.lidar, w.true_poses[0], w.odom_poses[0])
        plain = ModeSwitcher(SwitcherSettings(veto_ratio=0.0, eta_rc=1e-6))
        veto = ModeSwitcher(SwitcherSettings(veto_ratio=1.25, eta_rc=1e-6))
        for sw in (plain, veto):
            sw.trust(tuple(w.true_poses[0]), tuple(w.odom_poses[0]))
        entered = {id(plain): 0, id(veto): 0}
        worst = 0.0
        for k in range(900):
            p = w.true_poses[0]
            dist, heading = min((nav.distance(p[0] + 0.5 * math.cos(a), p[1] + 0.5 * math.sin(a)), a)
                                for a in np.linspace(-math.pi, math.pi, 16, endpoint=False))
            if dist < 0.6:
                break
            e = math.atan2(math.sin(heading - p[2]), math.cos(heading - p[2]))
            w.step(np.array([[0.5 if abs(e) < 0.5 else 0.05, 2.0 * e]]))
            t, odom = (k + 1) * st.dt, tuple(w.odom_poses[0])
            updated = loc.update(odom, w.scans[0])
            cov = loc.pf.covariance
            for sw in (plain, veto):
                if sw.mode == ModeSwitcher.NORMAL:  # watching only: nobody restarts the filter
                    changed = (sw.update(t, odom, tuple(loc.pf.mean), cov[0, 0], cov[1, 1], loc.pf.match_score,
                                         score=loc.score) if updated else sw.tick(t, odom, score=loc.score))
                    entered[id(sw)] += changed
            est, truth = loc.pose(odom), w.true_poses[0]
            worst = max(worst, math.hypot(est[0] - truth[0], est[1] - truth[1]))
        assert dist < 0.6, f"seed {seed}: the drive did not reach its goal ({dist:.1f} m left)"
        assert worst < 0.5, f"seed {seed}: the filter itself was {worst:.2f} m off"
        assert entered[id(plain)] == 1, f"seed {seed}: the drift should raise the paper's deviation alarm"
        assert entered[id(veto)] == 0 and veto.vetoes >= 1, f"seed {seed}: {veto.reason}"
        fit = plain.alarm_fits[0]  # judged with the veto off too: the scan fit the localizer, not the prediction
        assert not fit.vetoed and fit.at_pose > 1.25 * fit.at_predicted
