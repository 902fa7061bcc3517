"""Where benchmark episodes end: each episode's last true position (python -m rl2.eval.bench
writes the trajectories) placed near the scenario's start region, near its goal region, or
in between, counted per method and outcome. It shows where a method collides or freezes
(in the corridor: at its ends, where the start and goal lie and the crowd turns back)."""

from __future__ import annotations

from collections import defaultdict
from typing import Dict, Iterable, List, Sequence, Tuple

import numpy as np

PLACES = ("start", "goal", "between")


def place_of(end: Sequence[float], start: Sequence[float], goal: Sequence[float], near: float) -> str:
    """'start' / 'goal' when `end` (x, y) [m] is within `near` [m] of that region's centre
    (the closer one if both), else 'between'."""
    if not near > 0:
        raise ValueError(f"near must be positive, got {near!r}")
    ds, dg = (float(np.hypot(end[0] - c[0], end[1] - c[1])) for c in (start, goal))
    if min(ds, dg) > near:
        return "between"
    return "start" if ds < dg else "goal"


def count_ends(rows: Iterable[dict], trajectories: Iterable[np.ndarray],
               regions: Dict[str, Tuple[Sequence[float], Sequence[float]]],
               near: float) -> Dict[Tuple[str, int, str, str], Dict[str, int]]:
    """(scenario, pedestrians, method, outcome) -> {place: episodes}. `regions` maps a
    scenario to its (start centre, goal centre); a trajectory's rows are (t, x, y, ...) with
    the true position in columns 1-2."""
    out: Dict[Tuple[str, int, str, str], Dict[str, int]] = defaultdict(lambda: dict.fromkeys(PLACES, 0))
    for r, tr in zip(rows, trajectories):
        tr = np.asarray(tr)
        if tr.ndim != 2 or len(tr) == 0 or tr.shape[1] < 3:
            raise ValueError(f"episode {r.get('method')}/{r.get('scenario')}/{r.get('seed')}: no trajectory")
        start, goal = regions[r["scenario"]]
        out[(r["scenario"], int(r["pedestrians"]), r["method"], r["outcome"])][place_of(tr[-1, 1:3], start, goal, near)] += 1
    return dict(out)


def format_ends(counts: Dict[Tuple[str, int, str, str], Dict[str, int]], outcomes: Sequence[str], near: float) -> str:
    lines: List[str] = [f"episodes ending within {near:g} m of the start / of the goal / in between"]
    for key in sorted(counts):
        scenario, peds, method, outcome = key
        if outcome not in outcomes:
            continue
        c = counts[key]
        lines.append(f"{scenario:12s} {peds:4d} {method:12s} {outcome:10s} {sum(c.values()):4d}: "
                     + " / ".join(str(c[p]) for p in PLACES))
    return "\n".join(lines)
