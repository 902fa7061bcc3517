"""How well the mode switcher detects a lost localizer: ground truth, replay, ROC.

An episode's trace is what the switcher saw at every localizer update plus the truth (rows
of rl2.sim.episode.run_episode(..., trace=[]): t, odom pose, estimate, cov_xx, cov_yy,
match score, true x, y). With recovery "none" the switcher does not change what the robot
does, so one recorded episode can be replayed through switchers with any thresholds.

Ground truth (the paper's lost definition): the estimate is more than `distance` (3 m)
from the truth for all of `duration` (10 s). The episode is *lost* at t_lost, the end of
the first such stretch, which began at t_onset = t_lost - duration.

Per episode, the detector's alarms are its switches to recovery:
- lost episode, detected: an alarm at t_onset - early <= t_alarm <= t_lost (it may fire a
  little before the error passes 3 m: a filter that locks onto the wrong place jumps);
  latency: the first such t_alarm - t_onset;
- lost episode, missed: no alarm in that window (none, only earlier or only later);
- clean episode (the error never exceeded `distance`), false alarm: any alarm;
- brief episodes (the error exceeded `distance`, but never for `duration`: the filter
  found itself again, or the episode ended first) count as neither; their alarm rate is
  reported apart (an alarm there is arguably right).
The ROC sweeps one threshold with the other signal off, and reports the combined
operating point (both signals, the configured thresholds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from rl2.nav.mode_switcher import PAPER_ETA, ModeSwitcher, SwitcherSettings
from rl2.sim.metrics import HeldFor

COLUMNS = ("t", "odom_x", "odom_y", "odom_yaw", "x", "y", "yaw", "cov_xx", "cov_yy", "match", "true_x", "true_y")


def as_array(trace: Sequence[Sequence[float]]) -> np.ndarray:
    a = np.asarray(trace, dtype=float).reshape(-1, len(COLUMNS))
    if not np.all(np.isfinite(a)):
        raise ValueError("lost_roc: trace has non-finite values")
    if len(a) > 1 and np.any(np.diff(a[:, 0]) < 0):
        raise ValueError("lost_roc: trace times must not decrease")
    return a


def max_error(trace: np.ndarray) -> float:
    """[m] the largest distance between the estimate and the truth over the trace."""
    if len(trace) == 0:
        return 0.0
    return float(np.hypot(trace[:, 4] - trace[:, 10], trace[:, 5] - trace[:, 11]).max())


def lost_time(trace: np.ndarray, distance: float = 3.0, duration: float = 10.0) -> Optional[float]:
    """t_lost: when the error has been above `distance` at every update for `duration`
    seconds (None if never). Updates are the only samples: a stretch starts at its first
    update above the distance and is broken by any update at or below it."""
    err = np.hypot(trace[:, 4] - trace[:, 10], trace[:, 5] - trace[:, 11])
    held = HeldFor(duration)
    for t, e in zip(trace[:, 0], err):
        if held.update(t, e > distance):
            return float(held.since + duration)
    return None


def alarms(trace: np.ndarray, settings: SwitcherSettings, tick: float = 0.1) -> List[float]:
    """The times a ModeSwitcher with these settings enters recovery on this trace (its rows are
    localizer updates; between them it is ticked every `tick` seconds, the control period)."""
    return [t for t, _ in replay(trace, settings, tick)]


def replay(trace: np.ndarray, settings: SwitcherSettings, tick: float = 0.1) -> List[Tuple[float, str]]:
    """(time, the switcher's reason) of every entry into recovery; see alarms(). The traces
    hold no scans, so the replay has no scorer: the switcher without its veto."""
    sw = ModeSwitcher(replace(settings))
    if len(trace):  # the localizer started at the truth, a trusted fix (the trace has no true yaw: the estimate's)
        r = trace[0]
        sw.trust((r[10], r[11], r[6]), (r[1], r[2], r[3]))
    out = []
    prev = None
    for r in trace:
        if prev is not None:  # between updates the switcher is ticked on the clock, as in run_episode
            for tt in np.arange(prev[0] + tick, r[0] - 1e-9, tick):
                if sw.tick(float(tt), (prev[1], prev[2], prev[3])):
                    out.append((float(tt), sw.reason))
        if sw.update(r[0], (r[1], r[2], r[3]), (r[4], r[5], r[6]), r[7], r[8], r[9]) and sw.mode == sw.RECOVERY:
            out.append((float(r[0]), sw.reason))
        prev = r
    return out


@dataclass
class Point:
    """One detector operating point over a set of episodes."""
    label: str
    eta: float
    eta_c: float
    lost: int              # episodes that got lost (ground truth)
    detected: int          # of those, alarmed in [t_onset - early, t_lost]
    not_lost: int          # clean episodes: the error never exceeded the distance
    false_alarms: int      # clean episodes with an alarm
    latency: float         # [s] median t_alarm - t_onset over detected episodes (nan if none)
    brief: int = 0         # episodes off by more than the distance, but not for the duration
    brief_alarms: int = 0  # of those, with an alarm

    @property
    def tpr(self) -> float:
        return self.detected / self.lost if self.lost else float("nan")

    @property
    def fpr(self) -> float:
        return self.false_alarms / self.not_lost if self.not_lost else float("nan")


def judge(trace: np.ndarray, alarm_times: Sequence[float], distance: float = 3.0, duration: float = 10.0,
          early: float = 10.0) -> Tuple[str, Optional[float], List[float]]:
    """(kind, t_lost, alarms that count) of one episode: kind "lost" (t_lost set; the alarms in
    its detection window [t_onset - early, t_lost]), "clean" (every alarm is a false one) or
    "brief" (every alarm is reported apart)."""
    t_lost = lost_time(trace, distance, duration)
    if t_lost is None:
        return ("brief" if max_error(trace) > distance else "clean"), None, list(alarm_times)
    onset = t_lost - duration
    return "lost", t_lost, [t for t in alarm_times if onset - early <= t <= t_lost]


def operating_point(traces: List[np.ndarray], settings: SwitcherSettings, label: str = "",
                    distance: float = 3.0, duration: float = 10.0, early: float = 10.0) -> Point:
    lost = detected = not_lost = false_alarms = brief = brief_alarms = 0
    lat = []
    for tr in traces:
        kind, t_lost, hits = judge(tr, alarms(tr, settings), distance, duration, early)
        if kind == "brief":
            brief += 1
            brief_alarms += bool(hits)
        elif kind == "clean":
            not_lost += 1
            false_alarms += bool(hits)
        else:
            lost += 1
            if hits:
                detected += 1
                lat.append(hits[0] - (t_lost - duration))
    return Point(label, settings.eta, settings.eta_c, lost, detected, not_lost, false_alarms,
                 float(np.median(lat)) if lat else float("nan"), brief, brief_alarms)


def explain(traces: List[np.ndarray], settings: SwitcherSettings, distance: float = 3.0, duration: float = 10.0,
            early: float = 10.0) -> List[dict]:
    """The episodes these settings get wrong, with what the switcher saw: every clean episode
    with an alarm ("false alarm") and every lost one without an alarm in its window
    ("missed"). Per episode: index, kind, max_error [m], t_lost [s] (None if clean), and its
    alarms as (t [s], reason, error [m], covariance trace [m^2], match) at the last update
    at or before each alarm."""
    out = []
    for i, tr in enumerate(traces):
        entries = replay(tr, settings)
        kind, t_lost, hits = judge(tr, [t for t, _ in entries], distance, duration, early)
        if not ((kind == "clean" and hits) or (kind == "lost" and not hits)):
            continue
        err = np.hypot(tr[:, 4] - tr[:, 10], tr[:, 5] - tr[:, 11])
        rows = []
        for t, why in entries:
            k = max(int(np.searchsorted(tr[:, 0], t, side="right")) - 1, 0)
            rows.append((t, why, float(err[k]), float(tr[k, 7] + tr[k, 8]), float(tr[k, 9])))
        out.append({"episode": i, "kind": "false alarm" if kind == "clean" else "missed",
                    "max_error": float(err.max()), "t_lost": t_lost, "alarms": rows})
    return out


OFF = 1e9  # a threshold that never fires


def roc(traces: List[np.ndarray], base: Optional[SwitcherSettings] = None,
        etas: Sequence[float] = (0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 10.0),
        eta_cs: Sequence[float] = (0.01, 0.02, 0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2),
        combined_eta_cs: Sequence[float] = (0.3, 0.4), paper: Optional[Tuple[float, float]] = (PAPER_ETA, 0.2),
        **kw) -> Dict[str, List[Point]]:
    """{"deviation": points sweeping eta (covariance off), "covariance": sweeping eta_c
    (deviation off), "combined": [the base settings, then base with each combined_eta_cs,
    then the paper's Table I (eta, eta_c) unless base is it]}. eta_rc stays below eta_c."""
    base = base or SwitcherSettings()
    out: Dict[str, List[Point]] = {"deviation": [], "covariance": [], "combined": []}
    for eta in etas:
        out["deviation"].append(operating_point(traces, replace(base, eta=eta, eta_c=OFF), f"eta={eta:g}", **kw))
    for eta_c in eta_cs:
        s = replace(base, eta=OFF, eta_c=eta_c, eta_rc=min(base.eta_rc, 0.4 * eta_c))
        out["covariance"].append(operating_point(traces, s, f"eta_c={eta_c:g}", **kw))
    out["combined"].append(operating_point(traces, base, f"eta={base.eta:g}, eta_c={base.eta_c:g}", **kw))
    for eta_c in combined_eta_cs:  # alternatives to the configured point, same eta
        if eta_c != base.eta_c:
            s = replace(base, eta_c=eta_c, eta_rc=min(base.eta_rc, 0.4 * eta_c))
            out["combined"].append(operating_point(traces, s, f"eta={base.eta:g}, eta_c={eta_c:g}", **kw))
    if paper is not None and (base.eta, base.eta_c) != tuple(paper):
        s = replace(base, eta=paper[0], eta_c=paper[1], eta_rc=min(base.eta_rc, 0.4 * paper[1]))
        out["combined"].append(operating_point(traces, s, f"eta={paper[0]:g}, eta_c={paper[1]:g} (paper)", **kw))
    return out


def report(curves: Dict[str, List[Point]], episodes: int, meta: dict, provenance: dict,
           loaded: bool = False, traces_provenance: Optional[dict] = None) -> dict:
    """The ROC results file (tools/studies/lost_detector_report --json): the analysis' provenance
    (rl2.provenance) at the top, the run's meta, the episode and lost counts, every curve's
    points with their TPR / FPR and the sweeps' AUC. loaded: the traces were read from a file,
    recorded by the run whose provenance is traces_provenance (None: a file from before
    provenance was recorded); else this process recorded them and its provenance is theirs."""
    out = {"provenance": provenance}
    if loaded:
        out["traces_provenance"] = traces_provenance
    out.update({"meta": meta, "episodes": episodes, "lost": curves["combined"][0].lost if curves["combined"] else 0,
                "curves": {k: [dict(p.__dict__, tpr=p.tpr, fpr=p.fpr) for p in v] for k, v in curves.items()},
                "auc": {k: auc(v) for k, v in curves.items() if k != "combined"}})
    return out


def auc(points: List[Point]) -> float:
    """Area under the ROC polyline through (0, 0), the points and (1, 1)."""
    xy = sorted({(0.0, 0.0), (1.0, 1.0)} | {(p.fpr, p.tpr) for p in points
                                             if math.isfinite(p.fpr) and math.isfinite(p.tpr)})
    xs, ys = zip(*xy)
    return float(np.trapz(ys, xs))


# ---------------------------------------------------------------- the veto's alarms

def alarm_fits(rows: Iterable[dict], right: float = 0.5, wrong: float = 1.0) -> Dict[str, List[Tuple[float, float]]]:
    """(fit ratio, largest one-update step [m]) of the deviation alarms in benchmark rows
    (their `alarms` column, rl2.sim.episode.EpisodeResult.alarms; the fit ratio is the
    localizer's / the odometry prediction's scan likelihood), by what the truth says: "drift"
    where the localizer was right (error < `right` m) and the prediction wrong (> `wrong` m),
    "jump" the other way round, "other" for the rest (both right or both wrong)."""
    out: Dict[str, List[Tuple[float, float]]] = {"drift": [], "jump": [], "other": []}
    for r in rows:
        for item in filter(None, str(r.get("alarms") or "").split(";")):
            parts = item.rstrip("v").split("/")
            if len(parts) != 4:
                raise ValueError(f"alarms: cannot read {item!r} (ratio/localizer error/prediction error/step[v])")
            ratio, e_loc, e_pred, step = (float(p) for p in parts)
            kind = "drift" if e_loc < right and e_pred > wrong else "jump" if e_pred < right and e_loc > wrong else "other"
            out[kind].append((ratio, step))
    return out


def veto_report(rows: Iterable[dict], ratios: Sequence[float] = (1.1, 1.25, 1.5, 2.0), jump_step: float = 0.5) -> str:
    """Text: the fit ratios and steps of each kind of alarm, and how many of each the veto
    (fit ratio >= r and step < jump_step) would veto: drift alarms should be, jumps should not."""
    fits = alarm_fits(rows)
    lines = []
    for kind, label in (("drift", "odometry drifted (localizer right)"), ("jump", "localizer jumped (prediction right)"),
                        ("other", "neither or both right")):
        if not fits[kind]:
            lines.append(f"{label}: no alarms")
            continue
        for name, v in (("fit ratio", sorted(f for f, _ in fits[kind])), ("step [m]", sorted(s for _, s in fits[kind]))):
            q = np.quantile(v, [0.1, 0.5, 0.9])
            lines.append(f"{label}: {len(v)} alarms, {name} min {v[0]:.2f}, 10/50/90 % {q[0]:.2f} / {q[1]:.2f} / "
                         f"{q[2]:.2f}, max {v[-1]:.2f}")
    for r in ratios:
        n = {k: sum(f >= r and s < jump_step for f, s in v) for k, v in fits.items()}
        lines.append(f"veto_ratio {r:g}, jump_step {jump_step:g} m: vetoes {n['drift']} of {len(fits['drift'])} drift "
                     f"alarms, {n['jump']} of {len(fits['jump'])} jumps, {n['other']} of {len(fits['other'])} others")
    return "\n".join(lines)
