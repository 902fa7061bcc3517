"""The benchmark: the paper's table (and density sweep) for baseline, rl and rl2.

    python -m rl2.eval.bench --episodes 100 --workers 2 --out runs/bench         (the table, 100 pedestrians)
    python -m rl2.eval.bench --sweep --episodes 100 --workers 2 --out runs/sweep  (100/150/200/250)
    rosrun rl2 bench ...                                                       (the same)

Every episode is rl2.sim.episode.run_episode — the C++ World, the particle filter and the
mode switcher in the loop, the Navigator (costmap, Dijkstra global planner, sub-goals,
recoveries) and the local planner — the same components the ROS graph runs. Methods:

- baseline: Dijkstra + DWA, rotate in place when localization is doubtful or the robot is
  stuck (the paper's move_base baseline; stuck next to an obstacle, the navigator backs
  away from it instead);
- rl: Dijkstra + the RL actor, no localization recovery (stuck: the navigator's back-up or
  rotate in place, as move_base would);
- rl2: Dijkstra + the RL actor under the crowd-prediction shield (rl2/crowd_shield.h: the
  actor's command replaced when the lidar-tracked crowd, rolled 2 s forward (its horizon), would touch the
  robot; the LocalPlanner nodelet's ~crowd_shield) + (RL)^2 recovery (critic-selected
  recovery points): the full system, as nav.launch method:=rl2 runs it;
- rl2-noshield: rl2 without the crowd shield (the paper's (RL)^2: the actor + recovery);
- rl-rotate: the RL actor with the baseline's rotate-in-place recovery;
- rl-shield: the RL actor under the scan guard (rl2/scan_guard.h: speed cut when it could not stop short
  of what the scan sees), no recovery;
- rl-crowd: the RL actor under the crowd shield, no recovery;
- rl2-minmax, rl2-raw, rl2-nocritic: rl2-noshield with the critic values min-max scaled, raw,
  or left out of the selection (the normalization ablation);
- ref-vetoed, ref-oracle-world: privileged references that read the World (headroom studies, not
  navigation methods): the actor whose command is replaced when the World's own crowd model
  (the episode's model and drawn parameters; recorded people's recorded future) predicts a contact
  within 1 s (--reference-set horizon=H: H s), and the greedy world-model oracle alone
  (rl2.learn.oracle_planner); no recovery;
- ref-crowd: rl-crowd, the only method that takes a privileged crowd-shield knowledge
  (--shield-set knowledge=true+intent: the World's people and their goals; the decomposition
  of the shield's prediction error).

Metrics (rl2.sim.metrics, the paper's Table I): lost (estimate > 3.0 m from the truth for all
of 10 s), frozen (forward speed < 0.2 m/s for all of 10 s), success (within 0.5 m of the
goal), velocity (mean speed of the successful runs); each episode ends at its first
outcome, with collision, wrong_place (believed arrived elsewhere), aborted and timeout as
their own outcomes. Episodes use seeds BENCH_SEED_BASE + i (40 000 000 + i), shared by all methods and
densities. Output in --out: episodes.csv / episodes.json (one row per episode),
trajectories.npz, summary.json (rates with Wilson 95 % intervals), table.md (the paper's
layout), sweep.png (rates vs pedestrians, like the paper's Fig. 6) and trajectories.png
(one example per outcome). Each says where it came from (rl2.provenance: git commit, dirty
tree, code fingerprint, command line, machine): the JSON files in a top-level "provenance"
object, episodes.csv in episodes.csv.provenance.json beside it (copy it along with the CSV:
scripts/bench_report refuses episodes of unknown or different code), table.md in its
closing lines, the PNGs in a text chunk.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import os
import platform
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, fields
from multiprocessing import Pool
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
import yaml

from rl2 import _core
from rl2 import provenance as prov_mod
from rl2.eval.evaluation import planner_factories
from rl2.learn.oracle_planner import world_model_settings
from rl2.learn.rl_policy import DEFAULT_MODEL
from rl2.nav import navigation_config
from rl2.nav.crowd_shield import CrowdShieldSettings
from rl2.nav.localization import load_settings
from rl2.nav.navigator import DwaLocalPlanner
from rl2.nav.mode_switcher import SwitcherSettings
from rl2.nav.typed_setting import typed
from rl2.provenance import file_sha256
from rl2.sim import crowd_variants, recordings, replay_scene
from rl2.sim.episode import Task, kidnap_for, run_episode
from rl2.sim.metrics import wilson
from rl2.sim.scenario import load_scenario

METHODS: Dict[str, Tuple[str, str]] = {
    # the paper's three: move_base-like baseline, the actor, and rl2's full system (the actor
    # under the crowd shield, with (RL)^2 recovery)
    "baseline": ("dwa", "rotate"), "rl": ("rl", "none"), "rl2": ("rl-crowd", "rl2"),
    # the paper's (RL)^2: the actor and recovery, no crowd shield
    "rl2-noshield": ("rl", "rl2"),
    # the RL actor with the baseline's recovery (rotate in place), for rl2's side by side
    "rl-rotate": ("rl", "rotate"),
    # the RL actor under the stopping-distance scan guard (rl2/scan_guard.h), no recovery
    "rl-shield": ("rl-shield", "none"),
    # the RL actor under the crowd-prediction shield (rl2.nav.crowd_shield: lidar-tracked people
    # rolled forward with the crowd model), no recovery
    "rl-crowd": ("rl-crowd", "none"),
    # ablations of the recovery-point selector's critic term (rl2 uses "share"), without the shield
    "rl2-minmax": ("rl", "rl2:minmax"), "rl2-raw": ("rl", "rl2:none"), "rl2-nocritic": ("rl", "rl2:nocritic"),
    # privileged references (they read the World: headroom studies, never a navigation method): the
    # actor vetoed by the World's own crowd model, the episode's true parameters and model included
    # (rl2.learn.oracle_planner.VetoedActor), and the greedy world-model oracle alone
    "ref-vetoed": ("rl-vetoed", "none"), "ref-oracle-world": ("oracle-world", "none"),
    # and the crowd shield given more of the truth (--shield-set knowledge=true, true+intent, ...)
    "ref-crowd": ("rl-crowd", "none"),
}
REFERENCE_PREFIX = "ref-"  # the privileged references' names: only they may read the World
SCENARIOS = ("corridor", "supermarket", "airport")
SWEEP = (100, 150, 200, 250)
OUTCOMES = ("success", "lost", "frozen", "collision", "wrong_place", "aborted", "timeout")
# Seeds (training < 1e6, planner evaluation 10_000_000 + i): the reported tables use BENCH_SEED_BASE + i,
# which nothing was ever chosen on; settings are chosen on validation seeds. The tables up to issue 39
# used 20_000_000 + i, on which several settings were chosen (docs/tuning.md): those are now
# development seeds (--seeds dev), like the validation seeds, and no longer give a reported table.
BENCH_SEED_BASE = 40_000_000
VALIDATION_SEED_BASE = 30_000_000  # --seeds validation: where settings are chosen (never on the table's seeds)
DEV_SEED_BASE = 20_000_000  # --seeds dev: the former table seeds (settings were chosen on them)
SEED_BASES = {"bench": BENCH_SEED_BASE, "validation": VALIDATION_SEED_BASE, "dev": DEV_SEED_BASE}


@dataclass(frozen=True)
class Spec:
    """One episode of the benchmark."""
    method: str
    scenario: str
    pedestrians: int
    seed: int
    max_time: float = 240.0
    kidnap: Optional[Tuple[float, float]] = None  # (time [s], distance [m]): the localizer is told the robot is elsewhere
    eta_c: Optional[float] = None  # [m^2] the mode switcher's covariance threshold (None: its default, the paper's)
    localizer: Tuple[Tuple[str, object], ...] = ()  # localizer parameters over config/localizer.yaml (amcl names)
    switcher: Tuple[Tuple[str, float], ...] = ()  # mode switcher settings over SwitcherSettings' defaults
    shield: Tuple[Tuple[str, object], ...] = ()  # crowd shield settings over CrowdShieldSettings' defaults
    navigation: Tuple[Tuple[str, object], ...] = ()  # navigation settings over config/navigation.yaml ("dwa/occdist_scale")
    localization: str = "pf"  # pf: the particle filter and the mode switcher in the loop; truth: the true pose
    crowd: str = crowd_variants.DEFAULT  # crowd variant (rl2.sim.crowd_variants; recorded people: default only)
    reference: Tuple[Tuple[str, object], ...] = ()  # the world-model oracle's settings (ref-vetoed, ref-oracle-world)


def specs(methods: Sequence[str], scenarios: Sequence[str], pedestrians: Sequence[int], episodes: int,
          first_episode: int = 0, max_time: float = 240.0,
          kidnap: Optional[Tuple[float, float]] = None, eta_c: Optional[float] = None,
          localizer: Optional[dict] = None, switcher: Optional[dict] = None,
          shield: Optional[dict] = None, seed_base: int = BENCH_SEED_BASE,
          navigation: Optional[dict] = None, localization: str = "pf",
          crowd: str = crowd_variants.DEFAULT, reference: Optional[dict] = None) -> List[Spec]:
    bad = [m for m in methods if m not in METHODS]
    if bad:
        raise ValueError(f"unknown methods {bad} (known: {', '.join(METHODS)})")
    for s in scenarios:  # the paper's three, a scenario file of the user's (with its own map), or recorded people
        if s in SCENARIOS:
            continue
        try:
            if replay_scene.parse(s) is not None:
                replay_scene.scene(s)  # a missing or bad recording fails here naming the file
                continue
        except (OSError, ValueError) as e:
            raise ValueError(f"scene {s}: {e}") from None
        if not (os.path.sep in s or s.endswith(".yaml")):
            raise ValueError(f"unknown scenarios ['{s}'] (known: {', '.join(SCENARIOS)}, a path to a scenario YAML, "
                             f"or replay:<recording> / reactive:<recording>)")
        if not os.path.isfile(s):
            raise ValueError(f"scenario file {s} not found")
        load_scenario(s)  # a bad file fails here naming the file and the field, not in a worker
    if localization not in ("pf", "truth"):
        raise ValueError(f"localization must be pf or truth, got {localization!r}")
    crowd_variants.variant(crowd)  # an unknown or bad variant fails here naming the file and the field
    if crowd != crowd_variants.DEFAULT and any(replay_scene.parse(s) is not None for s in scenarios):
        raise ValueError(f"crowd {crowd}: recorded people (replay:/reactive:) take no crowd variant")
    if episodes <= 0 or first_episode < 0 or any(p < 0 for p in pedestrians) or not max_time > 0:
        raise ValueError("episodes must be > 0, first_episode >= 0, pedestrians >= 0, max_time > 0")
    if kidnap is not None and not (len(kidnap) == 2 and kidnap[0] >= 0 and kidnap[1] > 0):
        raise ValueError(f"kidnap must be (time >= 0 s, distance > 0 m), got {kidnap}")
    if eta_c is not None and not (math.isfinite(eta_c) and eta_c > 0):
        raise ValueError(f"eta_c must be positive, got {eta_c}")
    overrides = tuple(sorted((localizer or {}).items()))
    if overrides:
        load_settings(overrides=dict(overrides))  # unknown names and bad values fail here, not in a worker
    sw = tuple(sorted((switcher or {}).items()))
    if sw:
        switcher_settings(eta_c, sw)  # unknown names and bad values fail here, not in a worker
    sh = tuple(sorted((shield or {}).items()))
    if sh:
        refs_only = all(m.startswith(REFERENCE_PREFIX) for m in methods if METHODS[m][0] == SHIELDED)
        shield_settings(sh, allow_privileged=refs_only)  # unknown names and bad values fail here, not in a worker
        if not any(METHODS[m][0] == SHIELDED for m in methods):
            raise ValueError(f"crowd shield settings need a method with the shield "
                             f"({', '.join(m for m, (p, _) in METHODS.items() if p == SHIELDED)})")
    nav = tuple(sorted((navigation or {}).items()))
    if nav:
        navigation_config.load(overrides=dict(nav))  # unknown names and bad values fail here, not in a worker
    ref = tuple(sorted((reference or {}).items()))
    if ref:
        world_model_settings(**dict(ref))  # unknown names and bad values fail here, not in a worker
        if not any(METHODS[m][0] in ORACLE_PLANNERS for m in methods):
            raise ValueError(f"oracle settings need a method with the world-model oracle "
                             f"({', '.join(m for m, (p, _) in METHODS.items() if p in ORACLE_PLANNERS)})")
    return [Spec(m, s, p, seed_base + i, max_time, kidnap, eta_c, overrides, sw,
                 sh if METHODS[m][0] == SHIELDED else (), nav, localization, crowd,
                 ref if METHODS[m][0] in ORACLE_PLANNERS else ()) for p in pedestrians
            for s in scenarios for i in range(first_episode, first_episode + episodes) for m in methods]


def scene_grid(name: str) -> "_core.OccupancyGrid":
    """The map of a scene: a scenario's, or a replayed recording's open ground."""
    return replay_scene.scene(name).grid if replay_scene.parse(name) is not None else load_scenario(name).grid


def _replay_mode(token: str) -> bool:
    """Whether a --crowds token starts recorded people (replay:... / reactive:...)."""
    return token.partition(":")[0] in replay_scene.MODES and ":" in token


def crowd_axis(text: str) -> List[Tuple[str, Optional[List[str]]]]:
    """--crowds: "default,orca,replay:eth,hotel,randomized" -> [("default", None), ("orca", None),
    ("replay:eth,hotel", ["replay:eth", "replay:hotel"]), ("randomized", None)]: crowd variants
    (rl2.sim.crowd_variants, on the scenarios) and recorded people (their own scenes); the names after
    replay:/reactive: that are recordings (or all) belong to it."""
    out: List[str] = []
    for token in (t.strip() for t in text.split(",")):
        if not token:
            continue
        if out and not _replay_mode(token) and _replay_mode(out[-1]) and (token in recordings.SCENES or token == "all"):
            out[-1] += "," + token
        else:
            out.append(token)
    return [(c, crowd_scenes(c) if _replay_mode(c) else None) for c in out]


def crowd_scenes(crowd: str) -> List[str]:
    """The scenes of --crowd: "replay:<a>,<b>" -> ["replay:a", "replay:b"], "all" the six recordings."""
    mode, sep, names = crowd.partition(":")
    if not sep or mode not in replay_scene.MODES or not names:
        raise ValueError(f"--crowd {crowd!r}: expected replay:<recordings> or reactive:<recordings> "
                         f"(comma-separated, or all: {', '.join(recordings.SCENES)})")
    recs = list(recordings.SCENES) if names == "all" else [n for n in names.split(",") if n]
    return [f"{mode}:{r}" for r in recs]


SHIELDED = "rl-crowd"  # the planner of the methods with the crowd shield (rl2, rl-crowd)
ORACLE_PLANNERS = ("rl-vetoed", "oracle-world")  # the planners of the methods with the world-model oracle


def _fields(settings) -> Tuple[str, ...]:
    """The plain settings of a core settings object (its pybind fields)."""
    return tuple(n for n in dir(settings) if not n.startswith("_") and not callable(getattr(settings, n)))


# the CrowdShieldSettings fields whose own fields a --shield-set name may reach as "<field>.<name>"
SHIELD_NESTED = ("tracker",)


def shield_settings(overrides: Sequence[Tuple[str, object]] = (), allow_privileged: bool = False):
    """The crowd shield's settings of an episode: rl2.nav.crowd_shield.CrowdShieldSettings' defaults
    with `overrides` (name, value) among its plain fields, the ranking's flags (shallow_contact_first,
    passive_safety) and the people tracker's fields as "tracker.<field>" (typed as their defaults); None when there is
    nothing to change. A knowledge that reads the World is refused unless allow_privileged (the
    ref- methods').
    Raises ValueError for an unknown name or a bad value."""
    if not overrides:
        return None
    ranking_flags = ("shallow_contact_first", "passive_safety")  # the ranking's (rl2/crowd_shield.h ShieldRanking)
    known = ("horizon", "veto_horizon", "margin", "spread_rate", "people_radius", "robot_regard", "heading_spread", "people_interact", "knowledge",
             *ranking_flags)
    defaults = CrowdShieldSettings()
    nested = {p: _fields(getattr(defaults, p)) for p in SHIELD_NESTED}  # "tracker.<field>"
    values = dict(overrides)

    def is_nested(k: str) -> bool:
        prefix, dot, name = k.partition(".")
        return bool(dot) and name in nested.get(prefix, ())

    bad = sorted(k for k in values if k not in known and not is_nested(k))
    if bad:
        raise ValueError(f"unknown crowd shield settings {bad} (known: {', '.join(known)}, "
                         + ", ".join(f"{p}.<{'|'.join(f)}>" for p, f in nested.items()) + ")")
    plain = {k: v for k, v in values.items() if k in known and k not in ranking_flags}
    try:
        # knowledge is a name: "true" (read as a YAML boolean) stays the name "true"
        s = CrowdShieldSettings(**{k: ((str(v).lower() if isinstance(v, bool) else str(v)) if k == "knowledge" else
                                       typed(k, v, True) if k == "people_interact" else float(v))
                                   for k, v in plain.items()})
        r = s.ranking
        for k in ranking_flags:
            if k in values:
                setattr(r, k, typed(k, values[k], getattr(r, k)))
        s.ranking = r
        for prefix in SHIELD_NESTED:
            t = getattr(s, prefix)
            for k, v in values.items():
                if k.startswith(prefix + "."):
                    name = k[len(prefix) + 1:]
                    setattr(t, name, typed(k, v, getattr(t, name)))
            setattr(s, prefix, t)
        s.validate()
    except (TypeError, ValueError) as e:
        raise ValueError(f"crowd shield settings {values}: {e}") from None
    if s.privileged() and not allow_privileged:
        raise ValueError(f"crowd shield knowledge {s.knowledge!r} reads the simulator's people: the benchmark runs "
                         f"what a robot has ('tracked', 'tracked+routes', 'tracked+speed'); the privileged kinds are "
                         f"the reference method ref-crowd's (alone) and scripts/evaluate_planner's rl-crowd:<knowledge>")
    return s


def switcher_settings(eta_c: Optional[float], overrides: Sequence[Tuple[str, float]] = ()):
    """The mode switcher's settings of an episode: SwitcherSettings' defaults (the paper's
    Table I) with `overrides` (name, value) and eta_c; None when there is nothing to change.
    Raises ValueError for an unknown name or a bad value."""
    if eta_c is None and not overrides:
        return None
    known = {f.name for f in fields(SwitcherSettings)}
    values = dict(overrides)
    bad = sorted(set(values) - known)
    if bad:
        raise ValueError(f"unknown mode switcher settings {bad} (known: {', '.join(sorted(known))})")
    if eta_c is not None:
        values["eta_c"] = eta_c
    try:
        s = SwitcherSettings(**{k: float(v) for k, v in values.items()})
    except (TypeError, ValueError) as e:
        raise ValueError(f"mode switcher settings {values}: {e}") from None
    s.validate()
    return s


_FACTORIES: Dict[str, object] = {}


def init_worker(model: Optional[str]) -> None:
    """Loads the planners once per worker process."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    _FACTORIES.clear()
    _FACTORIES.update(planner_factories(model))


def run_spec(spec: Spec, trajectory_every: int = 10) -> Tuple[dict, np.ndarray]:
    """One episode: its row (outcome and measures) and its trajectory (every
    `trajectory_every`-th control cycle: t, true x, y, estimated x, y, in recovery)."""
    planner, recovery = METHODS[spec.method]
    if planner not in _FACTORIES:
        raise RuntimeError(f"method {spec.method} needs the RL model (--model)")
    make = _FACTORIES[planner]
    if spec.shield:
        settings = shield_settings(spec.shield, allow_privileged=spec.method.startswith(REFERENCE_PREFIX))
        make = (lambda: _FACTORIES[planner](settings))
    if spec.reference:
        oracle = world_model_settings(**dict(spec.reference))
        make = (lambda: _FACTORIES[planner](oracle))
    navigation = navigation_config.load(overrides=dict(spec.navigation)) if spec.navigation else None
    if navigation is not None and planner == "dwa":
        make = (lambda: DwaLocalPlanner(navigation.dwa))
    traj: list = []
    t0 = time.time()
    r = run_episode(Task(spec.scenario, spec.pedestrians, spec.max_time, crowd=spec.crowd), spec.seed, planner, make,
                    localization=spec.localization, recovery=recovery if spec.localization == "pf" else "none",
                    trajectory=traj,
                    kidnap=None if spec.kidnap is None else kidnap_for(spec.seed, *spec.kidnap),
                    switcher_settings=switcher_settings(spec.eta_c, spec.switcher),
                    localizer_overrides=dict(spec.localizer) or None, navigation=navigation)
    row = {"method": spec.method, "scenario": spec.scenario, "pedestrians": spec.pedestrians, "seed": spec.seed,
           "outcome": r.outcome, "time": r.time, "path_length": r.path_length,
           "speed": r.speed, "time_to_goal": r.time if r.outcome == "success" else None,
           "collision_with": r.hit, "collision_by_robot": r.by_robot,
           "recoveries": r.recoveries, "recovery_time": r.recovery_time,
           "relocalized_after": r.relocalized_after, "vetoes": r.vetoes, "alarms": r.alarms,
           "loc_error": r.loc_error, "wall_s": round(time.time() - t0, 3)}
    if spec.localization != "pf":
        row["localization"] = spec.localization
    if spec.crowd != crowd_variants.DEFAULT:
        row["crowd"] = spec.crowd
        row["crowd_params"] = r.crowd_params
    tr = np.asarray(traj, dtype=np.float32).reshape(-1, 6)
    if len(tr):
        tr = np.concatenate([tr[::trajectory_every], tr[-1:]])
    return row, tr


def _run_indexed(job):
    i, spec = job
    row, tr = run_spec(spec)
    return i, row, tr


def run_process(jobs: List[Spec], workers: int, model: Optional[str], progress: bool = True):
    """Runs the episodes on `workers` local processes; yields (index, row, trajectory)."""
    bar = _bar(len(jobs), progress)
    if workers <= 1:
        init_worker(model)
        for item in map(_run_indexed, enumerate(jobs)):
            bar.update(1)
            yield item
    else:
        with Pool(workers, initializer=init_worker, initargs=(model,)) as pool:
            for item in pool.imap_unordered(_run_indexed, enumerate(jobs), chunksize=1):
                bar.update(1)
                yield item
    bar.close()


def run_ray(jobs: List[Spec], address: str, model: Optional[str], progress: bool = True, chunk: int = 4):
    """Runs the same episodes as Ray tasks (a local instance, or a cluster at `address`);
    the model travels through Ray's object store, so workers need no shared disk."""
    import ray
    ray.init(address=address or None, ignore_reinit_error=True, include_dashboard=False,
             log_to_driver=False, runtime_env={"env_vars": {"OPENBLAS_NUM_THREADS": "1"}})
    model_ref = ray.put(open(model, "rb").read() if model else b"")

    @ray.remote(num_cpus=1)
    def episodes(model_bytes, batch):
        if "ready" not in _FACTORIES:
            path = None
            if model_bytes:
                fd, path = tempfile.mkstemp(suffix=".pt")
                with os.fdopen(fd, "wb") as f:
                    f.write(model_bytes)
            init_worker(path)
            _FACTORIES["ready"] = True
        return [_run_indexed(job) for job in batch]

    indexed = list(enumerate(jobs))
    pending = [episodes.remote(model_ref, indexed[k:k + chunk]) for k in range(0, len(indexed), chunk)]
    bar = _bar(len(jobs), progress)
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        for item in ray.get(done[0]):
            bar.update(1)
            yield item
    bar.close()


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _bar(total: int, progress: bool):
    if not progress:
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, unit="ep", smoothing=0.05)


# ---------------------------------------------------------------- statistics and output

def summarize(rows: Iterable[dict]) -> Dict[str, dict]:
    """{"method/scenario/pedestrians": {episodes, <outcome>: {rate, lo, hi}, velocity,
    time_to_goal, path_length, recoveries, recovery_time}} (means; velocity and time to goal
    over successful runs)."""
    groups: Dict[Tuple[str, str, int, str], List[dict]] = {}
    for r in rows:
        groups.setdefault((r["method"], r["scenario"], int(r["pedestrians"]), crowd_of(r)), []).append(r)
    out = {}
    for (m, s, p, c), rs in sorted(groups.items()):
        n = len(rs)
        d: dict = {"method": m, "scenario": s, "pedestrians": p, "crowd": c, "episodes": n}
        for o in OUTCOMES:
            k = sum(r["outcome"] == o for r in rs)
            lo, hi = wilson(k, n)
            d[o] = {"rate": k / n, "lo": lo, "hi": hi}
        ok = [r for r in rs if r["outcome"] == "success"]
        d["velocity"] = float(np.mean([r["speed"] for r in ok])) if ok else float("nan")
        d["time_to_goal"] = float(np.mean([r["time"] for r in ok])) if ok else float("nan")
        d["path_length"] = float(np.mean([r["path_length"] for r in rs]))
        d["recoveries"] = float(np.mean([r["recoveries"] for r in rs]))
        d["recovery_time"] = float(np.mean([r["recovery_time"] for r in rs]))
        # collisions by fault: the robot moved into the contact, or a person walked into a robot
        # that was not moving into them (None when a row does not say: older episode files)
        hits = [r for r in rs if r["outcome"] == "collision"]
        known = all(str(r.get("collision_by_robot", "")) in ("True", "False") for r in hits)
        for key, robot in (("collision_robot", True), ("collision_person", False)):
            k = sum(str(r.get("collision_by_robot")) == str(robot) for r in hits)
            lo, hi = wilson(k, n)
            d[key] = {"rate": k / n, "lo": lo, "hi": hi} if known else None
        back = [float(r["relocalized_after"]) for r in rs if float(r.get("relocalized_after", -1)) >= 0]
        lo, hi = wilson(len(back), n)
        d["relocalized"] = {"rate": len(back) / n, "lo": lo, "hi": hi}  # kidnapped runs: back in normal mode, < 0.5 m
        out[f"{m}/{s}/{p}" + ("" if c == crowd_variants.DEFAULT else f"/{c}")] = d
    return out


def crowd_of(row: dict) -> str:
    """A row's or summary cell's crowd variant (rows of the default crowd, and older files, have none)."""
    return str(row.get("crowd") or crowd_variants.DEFAULT)


def crowd_order(cells: Iterable[dict]) -> List[str]:
    """The crowd variants of summary cells, the default first, then as they came."""
    seen = list(dict.fromkeys(crowd_of(d) for d in cells))
    return sorted(seen, key=lambda c: c != crowd_variants.DEFAULT)


def static_contacts(rows: Iterable[dict]) -> List[dict]:
    """Every episode that ended with the robot touching a wall or another static obstacle, with
    the localization error at the contact (rows without it: None)."""
    out = []
    for r in rows:
        if r["outcome"] == "collision" and r.get("collision_with") == "wall":
            e = r.get("loc_error")
            out.append({"method": r["method"], "scenario": r["scenario"], "pedestrians": int(r["pedestrians"]),
                        "crowd": crowd_of(r), "seed": int(r["seed"]), "time": float(r["time"]),
                        "loc_error": float(e) if e not in (None, "") else None})
    return out


def static_contacts_text(rows: Iterable[dict]) -> str:
    """A line per contact with a static obstacle (its localization error at the contact), or that
    there was none: the table's collision column does not tell walls from people."""
    hits = static_contacts(rows)
    if not hits:
        return "Contacts with static obstacles (walls, shelves, pillars): none.\n\n"
    lines = [f"Contacts with static obstacles (walls, shelves, pillars): {len(hits)}, each with the "
             "localization error at the contact:", ""]
    for h in hits:
        e = "not recorded" if h["loc_error"] is None else f"{h['loc_error']:.2f} m"
        crowd = "" if h["crowd"] == crowd_variants.DEFAULT else f", crowd {h['crowd']}"
        lines.append(f"- {h['method']}, {h['scenario']}, {h['pedestrians']} pedestrians{crowd}, seed {h['seed']}, "
                     f"at {h['time']:.1f} s: localization error {e}")
    return "\n".join(lines) + "\n\n"


def scenario_order(cells: Iterable[dict]) -> List[str]:
    """The scenarios of summary cells: the paper's three in their order, then users' files as they came."""
    seen = list(dict.fromkeys(d["scenario"] for d in cells))
    return [s for s in SCENARIOS if s in seen] + [s for s in seen if s not in SCENARIOS]


def _pct(c: dict) -> str:
    return f"{100 * c['rate']:.0f} ({100 * c['lo']:.0f}–{100 * c['hi']:.0f})"


def markdown_table(summary: Dict[str, dict], pedestrians: int, crowd: str = crowd_variants.DEFAULT) -> str:
    """The paper's layout: rows = methods, column groups = scenarios, each with Lost /
    Frozen / Success [%] / Velocity [m/s] plus Collision (any contact) / its split by fault
    (robot / person) / Timeout [%]; percentages with their Wilson 95 % interval. One crowd
    variant's cells (rl2.sim.crowd_variants)."""
    cells = [d for d in summary.values()
             if d["pedestrians"] == pedestrians and crowd_of(d) == crowd]
    if not cells:
        raise ValueError(f"no results at {pedestrians} pedestrians with the {crowd} crowd")
    scen = scenario_order(cells)
    meth = [m for m in METHODS if any(d["method"] == m for d in cells)]
    cols = ("Lost", "Frozen", "Success", "Velocity", "Collision", "Collision robot / person", "Timeout")
    reloc = any(d.get("relocalized", {}).get("rate", 0) > 0 for d in cells)  # kidnap runs
    if reloc:
        cols += ("Re-localized",)
    head1 = "| method | " + " | ".join(f"{s} {c}" for s in scen for c in cols) + " |"
    head2 = "|---|" + "---|" * (len(scen) * len(cols))
    lines = [head1, head2]
    by = {(d["method"], d["scenario"]): d for d in cells}
    for m in meth:
        vals = []
        for s in scen:
            d = by.get((m, s))
            if d is None:
                vals += ["–"] * len(cols)
                continue
            v = d["velocity"]
            fault = (f"{100 * d['collision_robot']['rate']:.0f} / {100 * d['collision_person']['rate']:.0f}"
                     if d.get("collision_robot") and d.get("collision_person") else "–")
            vals += [_pct(d["lost"]), _pct(d["frozen"]), _pct(d["success"]),
                     f"{v:.2f}" if math.isfinite(v) else "–", _pct(d["collision"]), fault, _pct(d["timeout"])]
            if reloc:
                vals.append(_pct(d["relocalized"]))
        lines.append(f"| {m} | " + " | ".join(vals) + " |")
    n = sorted({d["episodes"] for d in cells})
    lines.append("")
    who = f"{pedestrians} pedestrians" if pedestrians else "recorded people (rl2.sim.replay_scene)"
    if crowd != crowd_variants.DEFAULT:
        v = crowd_variants.variant(crowd)
        who += (f", crowd variant {crowd} ({'drawn per episode' if v.randomized else 'fixed'}: "
                f"{crowd_variants.describe({**v.fixed, **{k: f'{lo:g}..{hi:g}' for k, (lo, hi) in v.ranges.items()}})})")
    lines.append(f"{who}, {'/'.join(map(str, n))} episodes per cell; rates in %, "
                 "Wilson 95 % interval in parentheses; velocity = mean speed of successful runs; collision = "
                 "any contact, split into the robot at fault / a person walking into a robot not moving "
                 "into them.")
    return "\n".join(lines) + "\n"


def write_outputs(out_dir: str, rows: List[dict], trajectories: List[np.ndarray], meta: dict,
                  provenance: Optional[dict] = None) -> Dict[str, dict]:
    """write_report's files, episodes.json, trajectories.npz and trajectories.png
    (provenance: rl2.provenance.provenance() of this process when not given)."""
    provenance = provenance or prov_mod.provenance()
    summary = write_report(out_dir, rows, meta, provenance)
    with open(os.path.join(out_dir, "episodes.json"), "w") as f:
        json.dump({"provenance": provenance, "meta": meta, "episodes": rows}, f, indent=1)
    np.savez_compressed(os.path.join(out_dir, "trajectories.npz"),
                        **{f"ep_{i}": t for i, t in enumerate(trajectories)})
    plot_trajectories(rows, trajectories, os.path.join(out_dir, "trajectories.png"), provenance)
    crowds = list(dict.fromkeys(crowd_of(r) for r in rows))
    if len(crowds) > 1:  # and one figure per crowd variant
        for c in crowds:
            pick = [i for i, r in enumerate(rows) if crowd_of(r) == c]
            plot_trajectories([rows[i] for i in pick], [trajectories[i] for i in pick],
                              os.path.join(out_dir, f"trajectories-{c.replace(os.path.sep, '_')}.png"), provenance)
    return summary


def write_report(out_dir: str, rows: List[dict], meta: dict, provenance: Optional[dict] = None,
                 sources: Optional[List[dict]] = None) -> Dict[str, dict]:
    """What the episodes' rows alone give (scripts/bench_report writes it for joined runs):
    episodes.csv (+ episodes.csv.provenance.json), summary.json, table.md (one table per
    pedestrian count, then the provenance), sweep.png. provenance: the writer's
    (rl2.provenance.provenance() of this process when not given); sources: for joined runs,
    one {"file", "provenance"} per source (their code made the episodes; recorded beside the
    writer's in every file)."""
    provenance = provenance or prov_mod.provenance()
    extra = {"sources": sources} if sources is not None else {}
    os.makedirs(out_dir, exist_ok=True)
    keys = list(dict.fromkeys(k for r in rows for k in r))  # every column, in first-seen order
    path = os.path.join(out_dir, "episodes.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, restval="")
        w.writeheader()
        w.writerows(rows)
    prov_mod.write_sidecar(path, provenance, meta=meta, **extra)
    summary = summarize(rows)
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump({"provenance": provenance, **extra, "meta": meta, "cells": summary,
                   "static_contacts": static_contacts(rows)}, f, indent=1)
    with open(os.path.join(out_dir, "table.md"), "w") as f:
        for c in crowd_order(summary.values()):
            for p in sorted({d["pedestrians"] for d in summary.values() if crowd_of(d) == c}):
                if c != crowd_variants.DEFAULT:
                    f.write(f"### crowd: {c}\n\n")
                f.write(markdown_table(summary, p, c) + "\n")
        f.write(static_contacts_text(rows))
        f.write(prov_mod.markdown_footer(provenance, None if sources is None else
                                         [(s["file"], s.get("provenance")) for s in sources]))
    plot_sweep(summary, os.path.join(out_dir, "sweep.png"), provenance)
    return summary


def plot_sweep(summary: Dict[str, dict], path: str, provenance: Optional[dict] = None) -> None:
    """Lost / frozen / success [%] and velocity vs pedestrians, one column per scenario
    (provenance: recorded in the PNG's text)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cells = list(summary.values())
    scen = scenario_order(cells)
    meth = [(m, c) for c in crowd_order(cells) for m in METHODS
            if any(d["method"] == m and crowd_of(d) == c for d in cells)]
    rows = ("lost", "frozen", "success", "velocity")
    fig, axes = plt.subplots(len(rows), len(scen), figsize=(3.4 * len(scen), 2.3 * len(rows)), squeeze=False)
    for j, s in enumerate(scen):
        for i, k in enumerate(rows):
            ax = axes[i][j]
            for m, c in meth:
                label = m if c == crowd_variants.DEFAULT else f"{m} ({c})"
                ds = sorted((d for d in cells if d["scenario"] == s and d["method"] == m and
                             crowd_of(d) == c), key=lambda d: d["pedestrians"])
                x = [d["pedestrians"] for d in ds]
                if k == "velocity":
                    ax.plot(x, [d["velocity"] for d in ds], "o-", label=label)
                else:
                    y = np.array([100 * d[k]["rate"] for d in ds])
                    err = np.array([[100 * (d[k]["rate"] - d[k]["lo"]) for d in ds],
                                    [100 * (d[k]["hi"] - d[k]["rate"]) for d in ds]])
                    ax.errorbar(x, y, yerr=err, fmt="o-", capsize=3, label=label)
            if i == 0:
                ax.set_title(s)
            if j == 0:
                ax.set_ylabel("velocity [m/s]" if k == "velocity" else f"{k} [%]")
            if i == len(rows) - 1:
                ax.set_xlabel("pedestrians")
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata=prov_mod.png_metadata(provenance) if provenance else None)
    plt.close(fig)


def plot_trajectories(rows: List[dict], trajectories: List[np.ndarray], path: str,
                      provenance: Optional[dict] = None) -> None:
    """One example episode per outcome that occurred (the first in run order), on its map:
    true path (solid), the localizer's estimate (dashed), recovery stretches in red
    (provenance: recorded in the PNG's text)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    examples = []
    for o in OUTCOMES:
        for r, tr in zip(rows, trajectories):
            if r["outcome"] == o and len(tr) > 1:
                examples.append((r, tr))
                break
    if not examples:
        return
    fig, axes = plt.subplots(1, len(examples), figsize=(4.2 * len(examples), 3.6), squeeze=False)
    maps = {}
    for ax, (r, tr) in zip(axes[0], examples):
        if r["scenario"] not in maps:
            g = scene_grid(r["scenario"])
            img = np.asarray(g.data, dtype=float).reshape(g.height, g.width)
            ox, oy = g.origin[0], g.origin[1]
            maps[r["scenario"]] = (img, (ox, ox + g.width * g.resolution, oy, oy + g.height * g.resolution))
        img, ext = maps[r["scenario"]]
        ax.imshow(img > 50, cmap="Greys", origin="lower", extent=ext, interpolation="nearest")
        ax.plot(tr[:, 1], tr[:, 2], "-", color="tab:blue", lw=1.5, label="true")
        ax.plot(tr[:, 3], tr[:, 4], "--", color="tab:orange", lw=1.0, label="estimate")
        rec = tr[:, 5] > 0.5
        if rec.any():
            ax.plot(tr[rec, 1], tr[rec, 2], ".", color="red", ms=3, label="in recovery")
        ax.plot(tr[0, 1], tr[0, 2], "go", ms=6)
        crowd = f"{r['pedestrians']} ped." if int(r["pedestrians"]) else "recorded people"
        if crowd_of(r) != crowd_variants.DEFAULT:
            crowd += f", {crowd_of(r)}"
        ax.set_title(f"{r['outcome']}: {r['method']}, {r['scenario']} ({crowd}), seed {r['seed']}",
                     fontsize=8)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata=prov_mod.png_metadata(provenance) if provenance else None)
    plt.close(fig)


# ---------------------------------------------------------------- resuming

PARTIAL = "episodes.partial.jsonl"  # in --out: one line per finished episode, for --resume


def parse_assignments(text: str) -> dict:
    """"a=1,b=false" -> {"a": 1, "b": False} (values read as YAML scalars; the flags, given more
    than once, are joined with commas first). A name given twice raises ValueError."""
    out = {}
    for item in (t.strip() for t in text.split(",")):
        if not item:
            continue
        name, eq, value = item.partition("=")
        if not eq or not name.strip():
            raise ValueError(f"--localizer-set, --switcher-set, --shield-set, --navigation-set and --reference-set want NAME=VALUE "
                             f"pairs, got {item!r}")
        if name.strip() in out:
            raise ValueError(f"{name.strip()} is given twice")
        out[name.strip()] = yaml.safe_load(value)
    return out


def spec_key(spec: Spec) -> str:
    d = asdict(spec)
    for name in ("switcher", "shield", "navigation", "reference"):  # the keys of episodes with default settings, as before the fields existed
        if not d[name]:
            del d[name]
    if d["localization"] == "pf":
        del d["localization"]
    if d["crowd"] == crowd_variants.DEFAULT:
        del d["crowd"]
    return json.dumps(d, sort_keys=True)


def code_sha256() -> str:
    """A fingerprint of the code that runs the episodes: the rl2 Python package, the
    compiled module and the core libraries it loaded (rl2_libraries), and the parameter files the episodes read (config/*.yaml, scenarios
    included). A resume log written by other code is refused: a behaviour change (a
    planner fix, a localizer parameter) would otherwise mix two versions' episodes in one
    table."""
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # src/rl2: every subpackage
    config = os.path.join(pkg, "..", "..", "config")
    files = []
    for root, dirs, names in os.walk(pkg):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        files += [os.path.join(root, f) for f in sorted(names) if f.endswith(".py")]
    for root, dirs, names in os.walk(config):
        dirs.sort()
        files += [os.path.join(root, f) for f in sorted(names) if f.endswith(".yaml")]
    h = hashlib.sha256()
    for path in files:
        h.update(os.path.relpath(path, pkg).encode())
        h.update(file_sha256(path).encode())
    for lib in [_core.__file__, *rl2_libraries()]:
        h.update(file_sha256(lib).encode())
    return h.hexdigest()


def rl2_libraries(maps: str = "/proc/self/maps") -> List[str]:
    """The rl2 shared libraries this process has loaded (librl2_core.so: the compiled module
    links the ROS-free core dynamically, so a change in the core - the crowd, the planners -
    leaves _core's own file as it was), from `maps` (Linux); [] where it cannot be read."""
    try:
        with open(maps) as f:
            fields = (line.split(None, 5) for line in f)  # address perms offset dev inode [path]
            paths = {x[5].strip() for x in fields if len(x) == 6}
    except OSError:
        return []
    return sorted(p for p in paths if os.path.basename(p).startswith("librl2") and os.path.isfile(p))


def cpu_model() -> str:
    """The CPU's model name (outcomes of chaotic episodes differ between CPUs whose ray-cast
    kernels differ, e.g. AVX-512 against AVX2), or platform.processor() where /proc has none."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def partial_provenance(path: str) -> Optional[dict]:
    """The provenance of the run that began a resume log (its first line; None for a log
    written before provenance was recorded)."""
    with open(path) as f:
        try:
            head = json.loads(f.readline())
        except json.JSONDecodeError:
            return None
    return head.get("provenance") if isinstance(head, dict) else None


def partial_line(key: str, row: dict, trajectory: np.ndarray) -> str:
    """One finished episode as a line of the resume log."""
    return json.dumps({"key": key, "row": row, "trajectory": np.asarray(trajectory).tolist()}) + "\n"


def load_partial(path: str, model_sha: str, code_sha: str = "") -> Dict[str, Tuple[dict, np.ndarray]]:
    """The episodes an interrupted run finished (spec key -> (row, trajectory)). Refuses
    a file written with another model or by other code (code_sha: code_sha256(); "" skips
    that check); a torn last line (the run was killed while writing it) is dropped."""
    done: Dict[str, Tuple[dict, np.ndarray]] = {}
    if not os.path.isfile(path):
        return done
    with open(path) as f:
        lines = f.read().split("\n")
    for n, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            d = json.loads(line)
        except json.JSONDecodeError:
            if n >= len(lines) - 2:
                break  # the torn last line
            raise ValueError(f"{path}:{n + 1}: not JSON; delete the file to start afresh")
        if "model_sha256" in d:
            if d["model_sha256"] != model_sha:
                raise ValueError(f"{path} was written with another model (sha256 {d['model_sha256'][:12]}..., "
                                 f"now {model_sha[:12]}...); use another --out or delete it")
            if code_sha and d.get("code_sha256") != code_sha:
                raise ValueError(f"{path} was written by other rl2 code (code sha256 "
                                 f"{str(d.get('code_sha256', 'not recorded'))[:12]}..., now {code_sha[:12]}...): its "
                                 "episodes would not match the ones run now; use another --out or delete it")
            continue
        done[d["key"]] = (d["row"], np.asarray(d["trajectory"], dtype=np.float32).reshape(-1, 6))
    return done


# ---------------------------------------------------------------- command line

def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--methods", default="baseline,rl,rl2",
                    help="comma-separated: baseline, rl, rl2 (also rl2-noshield, rl-rotate, rl-shield, rl-crowd; ablations rl2-minmax, rl2-raw, rl2-nocritic)")
    ap.add_argument("--scenarios", default=",".join(SCENARIOS),
                    help="comma-separated: corridor, supermarket, airport, or paths to scenario YAMLs (their own maps)")
    ap.add_argument("--crowd", default="",
                    help="recorded people instead of the scenarios' crowds: replay:<recordings> (as recorded, not "
                         "reacting to the robot) or reactive:<recordings> (their recorded paths as routes, the crowd "
                         "model around the robot), comma-separated ETH/UCY names or 'all' (rl2.sim.replay_scene; "
                         "replaces --scenarios and --pedestrians)")
    ap.add_argument("--crowds", default="",
                    help="the crowd axis, comma-separated: crowd variants of config/crowds.yaml (default, orca, "
                         "randomized, orca-randomized, invisible) or paths to a variant YAML, on the scenarios; and "
                         "replay:<recordings> / reactive:<recordings> as --crowd (e.g. default,orca,randomized,replay:all)")
    ap.add_argument("--pedestrians", default="100", help="comma-separated pedestrian counts")
    ap.add_argument("--localization", default="pf", choices=("pf", "truth"),
                    help="pf: the particle filter and the mode switcher in the loop (the tables); truth: the planners "
                         "get the true pose (no recovery: rl2 is then the shielded actor), e.g. on maps a localizer "
                         "cannot use")
    ap.add_argument("--sweep", action="store_true", help="pedestrians 100,150,200,250")
    ap.add_argument("--episodes", type=int, default=100, help="per method, scenario and density")
    ap.add_argument("--first-episode", type=int, default=0)
    ap.add_argument("--seeds", default="bench", choices=tuple(SEED_BASES),
                    help=f"bench: seeds {BENCH_SEED_BASE} + i (the reported tables, never used to choose a "
                         f"setting); validation: {VALIDATION_SEED_BASE} + i (for choosing settings); dev: "
                         f"{DEV_SEED_BASE} + i (the tables' seeds before issue 39, on which settings were chosen)")
    ap.add_argument("--max-time", type=float, default=240.0, help="[s] per episode, then timeout")
    ap.add_argument("--kidnap", default="", help="T,D: at T s tell the localizer, with confidence, that the robot "
                    "is D m away (direction from the seed); the table adds the re-localized rate")
    ap.add_argument("--eta-c", type=float, default=None,
                    help="[m^2] the mode switcher's covariance threshold (default: its own, the paper's 0.2)")
    ap.add_argument("--switcher-set", action="append", default=[], metavar="NAME=VALUE[,NAME=VALUE]",
                    help="mode switcher settings over its defaults (rl2.nav.mode_switcher.SwitcherSettings, e.g. eta=1.5)")
    ap.add_argument("--shield-set", action="append", default=[], metavar="NAME=VALUE[,NAME=VALUE]",
                    help="crowd shield settings over its defaults for rl2 and rl-crowd (rl2.nav.crowd_shield.CrowdShieldSettings: "
                         "horizon, veto_horizon, margin, spread_rate, people_radius, robot_regard, heading_spread, people_interact, knowledge, the ranking's "
                         "shallow_contact_first and passive_safety, and the people tracker's tracker.<field> (rl2/people_tracker.h); "
                         "e.g. robot_regard=1 or tracker.fit_bodies=true)")
    ap.add_argument("--reference-set", action="append", default=[], metavar="NAME=VALUE[,NAME=VALUE]",
                    help="the world-model oracle's settings for ref-vetoed and ref-oracle-world "
                         "(rl2.learn.oracle_planner.OracleSettings over world_model_settings(): e.g. horizon=2)")
    ap.add_argument("--localizer-set", action="append", default=[], metavar="NAME=VALUE[,NAME=VALUE]",
                    help="localizer parameters over config/localizer.yaml, amcl names (e.g. do_beamskip=false)")
    ap.add_argument("--navigation-set", action="append", default=[], metavar="NAME=VALUE[,NAME=VALUE]",
                    help="navigation settings over config/navigation.yaml, a section's as section/name "
                         "(costmap/footprint_padding=0.05,dwa/occdist_scale=0.02)")
    ap.add_argument("--model", default="", help="RL policy (default: models/ppo/model.pt when rl or rl2 runs)")
    ap.add_argument("--workers", type=int, default=2, help="local worker processes")
    ap.add_argument("--executor", default="process", choices=("process", "ray"))
    ap.add_argument("--ray-address", default="", help="Ray cluster address (empty: start a local instance)")
    ap.add_argument("--out", default="runs/bench")
    ap.add_argument("--progress", default="true", help="tqdm progress bar (true/false)")
    ap.add_argument("--resume", action="store_true",
                    help=f"keep the episodes an interrupted run with the same --out finished ({PARTIAL}) and run the rest")
    a = ap.parse_args(argv)
    try:
        peds = list(SWEEP) if a.sweep else [int(p) for p in a.pedestrians.split(",") if p]
    except ValueError:
        ap.error(f"--pedestrians wants comma-separated integers, got {a.pedestrians!r}")
    methods = [m for m in a.methods.split(",") if m]
    try:
        kidnap = tuple(float(v) for v in a.kidnap.split(",")) if a.kidnap else None
        localizer = parse_assignments(",".join(a.localizer_set))
        switcher = parse_assignments(",".join(a.switcher_set))
        shield = parse_assignments(",".join(a.shield_set))
        navigation = parse_assignments(",".join(a.navigation_set))
        reference = parse_assignments(",".join(a.reference_set))
        scenarios = [s for s in a.scenarios.split(",") if s]
        axis = crowd_axis(",".join(t for t in (a.crowd, a.crowds) if t)) or [(crowd_variants.DEFAULT, None)]
        jobs = []
        for crowd, scenes in axis:
            on = (scenes, [0], crowd_variants.DEFAULT) if scenes is not None else (scenarios, peds, crowd)
            jobs += specs(methods, on[0], on[1], a.episodes, a.first_episode, a.max_time, kidnap, a.eta_c, localizer,
                          switcher, shield, SEED_BASES[a.seeds], navigation, a.localization, on[2], reference)
    except ValueError as e:
        ap.error(str(e))
    if a.workers < 1:
        ap.error("--workers must be >= 1")
    model = a.model
    if not model and any(METHODS[m][0].startswith("rl") for m in methods):
        model = DEFAULT_MODEL
    if model and not os.path.isfile(model):
        ap.error(f"model file {model} not found")
    progress = a.progress.lower() in ("1", "true", "yes")
    # the code as the episodes start (the workers import it now; an edit during the run is not theirs)
    provenance = prov_mod.provenance(None if argv is None else ["python", "-m", "rl2.eval.bench", *argv])
    t0 = time.time()
    os.makedirs(a.out, exist_ok=True)
    partial = os.path.join(a.out, PARTIAL)
    sha, code = file_sha256(model or None), code_sha256()
    try:
        done = load_partial(partial, sha, code) if a.resume else {}
        resumed_from = partial_provenance(partial) if done else None
    except ValueError as e:
        ap.error(str(e))
    keys = [spec_key(j) for j in jobs]
    results = [done.get(k) for k in keys]
    todo = [i for i, r in enumerate(results) if r is None]
    if done:
        print(f"resuming: {len(jobs) - len(todo)} of {len(jobs)} episodes already in {partial}", flush=True)
    with open(partial, "w") as log:  # rewritten: what was kept (a torn last line is gone), then the rest
        log.write(json.dumps({"model_sha256": sha, "code_sha256": code,
                              "provenance": resumed_from or provenance}) + "\n")
        for k, (row, tr) in done.items():
            log.write(partial_line(k, row, tr))
        todo_jobs = [jobs[i] for i in todo]
        it = run_ray(todo_jobs, a.ray_address, model or None, progress) if a.executor == "ray" else \
            run_process(todo_jobs, a.workers, model or None, progress)
        for j, row, tr in it:
            i = todo[j]
            results[i] = (row, tr)
            log.write(partial_line(keys[i], row, tr))
            log.flush()
    wall = time.time() - t0
    rows = [r for r, _ in results]
    trajs = [t for _, t in results]
    meta = {"command": "python -m rl2.eval.bench " + " ".join(sys.argv[1:] if argv is None else argv),
            "model": model, "model_sha256": sha, "code_sha256": code, "seeds": f"{SEED_BASES[a.seeds] + a.first_episode}..{SEED_BASES[a.seeds] + a.first_episode + a.episodes - 1}",
            "episodes": len(jobs), "resumed_episodes": len(jobs) - len(todo), "wall_s": round(wall, 1),
            "episodes_per_s": round(len(todo) / wall, 3) if wall > 0 else None,
            "executor": a.executor, "workers": a.workers, "cpus": os.cpu_count(),
            "machine": platform.machine(), "cpu": cpu_model(), "python": platform.python_version()}
    if done:  # the kept episodes' run (the same code_sha256: its resume check)
        meta["resumed_from"] = resumed_from
    write_outputs(a.out, rows, trajs, meta, provenance)
    with open(os.path.join(a.out, "table.md")) as f:
        print(f.read())
    print(f"{len(todo)} episodes in {wall:.0f} s: {len(todo) / max(wall, 1e-9):.2f} episodes/s "
          f"({a.executor}, {a.workers if a.executor == 'process' else 'ray'} workers); results in {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
