"""The in-process evaluation of local planners (RL and DWA side by side, same episodes): the
planners by name (planner_factories), the held-out episode seeds and the summary table.
Each episode is rl2.sim.episode.run_episode (its outcomes and tasks are described there);
scripts/evaluate_planner runs them.
"""

from __future__ import annotations

from dataclasses import asdict
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import torch

from rl2 import _core
from rl2.learn.oracle_planner import TEACHERS, VetoedActor, world_model_oracle
from rl2.learn.policy import load
from rl2.learn.rl_policy import RlPolicy
from rl2.nav import navigation_config
from rl2.nav.crowd_shield import CrowdShieldSettings
from rl2.nav.navigator import DwaLocalPlanner
from rl2.nav.rl_planner import RlLocalPlanner
from rl2.sim.episode import EpisodeResult

EVAL_SEED_BASE = 10_000_000  # episode seeds start here; training worlds use seeds < 1e6


def summarize(results: List[EpisodeResult]) -> Dict[str, Dict[str, Dict[str, float]]]:
    """{task: {planner: {episodes, success, collision, frozen, lost, wrong_place, aborted,
    timeout, speed, collision_by_pedestrian, relocalized, relocalized_after, recoveries}}}."""
    out: Dict[str, Dict[str, Dict[str, float]]] = {}
    for r in results:
        out.setdefault(r.task, {}).setdefault(r.planner, {"_list": []})["_list"].append(r)
    for task, by_planner in out.items():
        for planner, d in by_planner.items():
            rs = d.pop("_list")
            n = len(rs)
            d["episodes"] = n
            for k in ("success", "collision", "frozen", "lost", "wrong_place", "aborted", "timeout"):
                d[k] = sum(r.outcome == k for r in rs) / n
            d["collision_by_pedestrian"] = sum(r.outcome == "collision" and not r.by_robot for r in rs) / n
            # kidnapped episodes: re-localized (error < 0.5 m back in normal mode) and how fast
            back = [r.relocalized_after for r in rs if r.relocalized_after >= 0]
            d["relocalized"] = len(back) / n
            d["relocalized_after"] = float(np.median(back)) if back else float("nan")
            d["recoveries"] = float(np.mean([r.recoveries for r in rs]))
            ok = [r.speed for r in rs if r.outcome == "success"]
            d["speed"] = float(np.mean(ok)) if ok else float("nan")
    return out


def dwa_settings() -> "_core.DwaSettings":
    """The navigator's DWA as nav.launch runs it (config/navigation.yaml's dwa/: the simulated
    robot's limits, the RL actor's too, so the comparison is about the planners, not the
    limits; its window at the navigator's controller_frequency)."""
    return navigation_config.load().dwa


# The crowd shield with more and more of the truth about people (rl2.nav.crowd_shield's knowledge;
# the crowd-prediction study in README.md): "rl-crowd:<knowledge>" ("rl-crowd" is the default, "tracked+heading")
CROWD_STUDY = ("tracked", "tracked+routes", "tracked+intent", "truepos+speed", "truevel+speed", "truestate+speed",
               "visible+speed",
               "true", "true+speed", "true+routes", "true+dir", "true+v0", "true+intent")
MODEL_PLANNERS = ("rl", "rl-shield", "rl-crowd", *(f"rl-crowd:{k}" for k in CROWD_STUDY), "rl-vetoed")
# the planners planner_factories builds from a model


def planner_names() -> Tuple[str, ...]:
    """Every planner planner_factories can build (the MODEL_PLANNERS only with a model)."""
    return ("dwa", *TEACHERS, *MODEL_PLANNERS)


def planner_factories(model_path: Optional[str]) -> Dict[str, Callable[[], object]]:
    # oracle, oracle-world: privileged references (the latter with the World's crowd model in the loop)
    out: Dict[str, Callable[[], object]] = {"dwa": lambda: DwaLocalPlanner(dwa_settings()), **TEACHERS}
    if model_path:
        # One observation per call: intra-op threads only add overhead (and spin against
        # other processes), so episodes run torch on one thread.
        torch.set_num_threads(1)
        model = load(model_path)
        out["rl"] = lambda: RlLocalPlanner(RlPolicy(model))
        # the actor under the stopping-distance scan guard (rl2/scan_guard.h), for comparison
        out["rl-shield"] = lambda: RlLocalPlanner(RlPolicy(model), scan_guard=True)
        # the actor under the crowd-prediction shield (rl2.nav.crowd_shield: tracked people rolled 1 s ahead)
        out["rl-crowd"] = (lambda settings=None:  # settings: CrowdShieldSettings (None: the defaults)
                           RlLocalPlanner(RlPolicy(model), crowd_shield=settings or CrowdShieldSettings()))
        for k in CROWD_STUDY:  # the same with more of the truth (study only; all but "tracked..." read the World)
            out[f"rl-crowd:{k}"] = (lambda k=k: RlLocalPlanner(RlPolicy(model),
                                                               crowd_shield=CrowdShieldSettings(knowledge=k)))
        # privileged reference: the same rule with the World's own crowd model (rl2.learn.oracle_planner.VetoedActor)
        out["rl-vetoed"] = (lambda settings=None:  # settings: the world-model oracle's (None: its defaults)
                            VetoedActor(RlLocalPlanner(RlPolicy(model)), world_model_oracle(settings)))
    return out


def as_dicts(results: List[EpisodeResult]) -> List[dict]:
    return [asdict(r) for r in results]


def keep_latest(groups: Sequence[Sequence], key: Callable) -> Tuple[List[list], List[list]]:
    """Runs joined with replacement (scripts/evaluate_planner and scripts/bench_report
    --replace): groups are the runs' records, oldest first; a cell key(record) found in a later
    group leaves that cell's records of every earlier group out. Returns (the records kept of
    each group, the cells left out of each group, sorted), both in the groups' order."""
    later, kept, dropped = set(), [], []
    for group in reversed(groups):
        mine = {key(r) for r in group}
        gone = mine & later
        kept.append([r for r in group if key(r) not in gone])
        dropped.append(sorted(gone))
        later |= mine
    return kept[::-1], dropped[::-1]
