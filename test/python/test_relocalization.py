"""Issue 7's in-process bar: with the localizer kidnapped (told, with confidence, that the
robot is 4 m from where it is, 10 s into the episode), rl2 re-localizes through recovery in
>= 80 % of 102 seeded episodes (34 per scenario map, 100 pedestrians, the committed model).
The same episodes as `python -m rl2.bench --methods rl2 --episodes 34 --kidnap 10,4
--max-time 120` (README: 101 of 102, rotate in place 92 of 102 on the same seeds). ~90 s on
two cores. And a kidnap under the paper's 3 m deviation threshold: 2 m in the supermarket,
where a filter left 2 m off sits in the wrong aisle (README: 33 of 34 with rl2's eta 1.5 m,
17 of 34 with the paper's 3 m). ~40 s."""

import os

from rl2 import bench
from rl2.metrics import wilson
from rl2.rl_planner import DEFAULT_MODEL


def test_rl2_relocalizes_after_a_kidnap_in_at_least_80_percent_of_102_episodes():
    assert os.path.isfile(DEFAULT_MODEL), DEFAULT_MODEL
    jobs = bench.specs(["rl2"], list(bench.SCENARIOS), [100], 34, max_time=120.0, kidnap=(10.0, 4.0))
    assert len(jobs) == 102 and len({(j.scenario, j.seed) for j in jobs}) == 102
    rows = [row for _, row, _ in bench.run_process(jobs, 2, DEFAULT_MODEL, progress=False)]
    back = sum(float(r["relocalized_after"]) >= 0 for r in rows)
    lo, hi = wilson(back, len(rows))
    by_map = {s: sum(float(r["relocalized_after"]) >= 0 for r in rows if r["scenario"] == s) for s in bench.SCENARIOS}
    assert back >= 0.8 * len(rows), f"re-localized {back} of {len(rows)} (Wilson {lo:.2f}-{hi:.2f}); per map {by_map}"


def test_rl2_relocalizes_after_a_two_metre_kidnap_in_the_supermarket():
    jobs = bench.specs(["rl2"], ["supermarket"], [100], 34, max_time=120.0, kidnap=(10.0, 2.0))
    rows = [row for _, row, _ in bench.run_process(jobs, 2, DEFAULT_MODEL, progress=False)]
    back = sum(float(r["relocalized_after"]) >= 0 for r in rows)
    assert back >= 0.8 * len(rows), f"re-localized {back} of {len(rows)} after a 2 m kidnap"
