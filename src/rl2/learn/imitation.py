"""Fine-tunes the RL actor by imitation (DAgger, Ross et al. 2011) of a privileged teacher.

The teacher is a privileged rl2.learn.oracle_planner.OraclePlanner (`teacher`): it reads the
people's true positions and velocities, which the actor has to infer from its three scans,
and with oracle-world also rolls the World's own crowd model forward for each command. Each iteration plays
`episodes` evaluation-style episodes (rl2.sim.episode.run_episode: one robot, the navigator's
sub-goals, ground-truth localization) on training seeds, executes the teacher's command
with probability beta (halved every iteration) and the student's otherwise, and records
what the student saw (scans, goal, velocity) with the teacher's command as the label; the
actor tower is then fitted to all data so far (mean squared error of the mean command,
per unit of each limit). The critic and the log-std are left as they are (the recovery
selector keeps its critic). In the `self_taught` tasks the label is the starting actor's
own command (the oracle is greedy and stalls at the supermarket's shelf corners), so the
student keeps what it did there.

    python -m rl2.learn.imitation --init models/ppo/model.pt --out runs/dagger --seed 1

Writes OUT/model.pt (loadable with weights_only=True), OUT/model.json (the starting
model's record plus this run under "imitation", its command appended to "commands") and
OUT/imitation.csv (one row per iteration). Every field of ImitationConfig is a flag.
"""

from __future__ import annotations

import csv
import json
import os
import shlex
import sys
import time
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from typing import Dict, List, Optional

import numpy as np
import torch

from rl2.learn.oracle_planner import TEACHERS
from rl2.learn.policy import load, save
from rl2.learn.rl_policy import RlPolicy
from rl2.learn.train import parse_config
from rl2.nav.observation import goal_in_robot_frame
from rl2.nav.rl_planner import RlLocalPlanner
from rl2.provenance import file_sha256, provenance
from rl2.sim import crowd_variants
from rl2.sim.episode import Task, default_tasks, run_episode

SEED_BASE = 500_000        # imitation episodes use seeds SEED_BASE + seed * SEEDS_PER_RUN + k (< 1e6: training)
SEEDS_PER_RUN = 20_000


@dataclass
class ImitationConfig:
    init: str = "models/ppo/model.pt"
    """Actor-critic to start from (a checkpoint written by rl2.learn.train)."""
    out: str = "runs/dagger"
    """Output folder (model.pt, model.json, imitation.csv)."""
    seed: int = 1
    """Seeds the episodes (SEED_BASE + seed * 20000 + k), the mixing draws and the fit's minibatch order."""
    iterations: int = 4
    """DAgger iterations (collect, then fit on everything collected)."""
    episodes: int = 160
    """Episodes per iteration, over the task mix in turn."""
    tasks: str = "corridor+corridor+open_crossing+airport+supermarket"
    """'+'-joined task mix (rl2.sim.episode task names; repeat one to weight it)."""
    teacher: str = "oracle"
    """The privileged teacher (rl2.learn.oracle_planner.TEACHERS): oracle (people at constant velocity,
    0.5 s) or oracle-world (the World's own crowd model in the loop, 1 s; slower to label)."""
    self_taught: str = "supermarket"
    """'+'-joined tasks labelled by the starting actor's own command instead of the oracle."""
    pedestrians: str = "100"
    """'+'-joined pedestrian counts for the scenario maps, cycled so every task gets each (the
    open crossing keeps its 50)."""
    crowds: str = "default"
    """'+'-joined crowd variants (rl2.sim.crowd_variants: config/crowds.yaml names or files), cycled
    so every task and count gets each (e.g. default+orca+randomized: training across crowds)."""
    max_time: float = 120.0
    """[s] episode cap."""
    beta: float = 0.5
    """Probability of executing the teacher's command in iteration 0; halved every iteration."""
    epochs: int = 3
    """Passes of the fit per iteration."""
    fit_samples: int = 0
    """Samples per pass, drawn from all data collected so far (0 = all of it: full epochs);
    bounds the fit's time as the data grows."""
    lr: float = 1e-4
    """Adam learning rate (actor tower only)."""
    minibatch: int = 256
    """Samples per gradient step."""
    workers: int = 2
    """Processes collecting episodes."""
    threads: int = 2
    """torch intra-op threads for the fit."""
    max_minutes: float = 0.0
    """Stop before an iteration that would end after this much wall time (0 = no limit)."""

    def validate(self) -> None:
        if self.teacher not in TEACHERS:
            raise ValueError(f"unknown teacher {self.teacher!r} (known: {', '.join(sorted(TEACHERS))})")
        known = {t.name for t in default_tasks()}
        for name in self.task_list() + self.self_taught_list():
            if name not in known:
                raise ValueError(f"unknown task {name!r} (known: {', '.join(sorted(known))})")
        if not 0 <= self.seed < (1_000_000 - SEED_BASE) // SEEDS_PER_RUN:
            raise ValueError(f"seed must be in [0, {(1_000_000 - SEED_BASE) // SEEDS_PER_RUN}) (training seeds stay below 1e6)")
        if self.iterations * self.episodes > SEEDS_PER_RUN:
            raise ValueError(f"iterations * episodes must be at most {SEEDS_PER_RUN}")
        if self.fit_samples < 0:
            raise ValueError(f"fit_samples must be >= 0, got {self.fit_samples}")
        try:
            counts = self.pedestrian_counts()
        except ValueError:
            counts = []
        if not counts or min(counts) < 1:
            raise ValueError(f"pedestrians must be '+'-joined counts >= 1, got {self.pedestrians!r}")
        if not self.crowd_list():
            raise ValueError("crowds must name at least one crowd variant")
        for c in self.crowd_list():
            crowd_variants.variant(c)  # unknown or bad: an error naming the file and the field
        for name in ("iterations", "episodes", "epochs", "minibatch", "workers", "threads"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not 0.0 <= self.beta <= 1.0:
            raise ValueError(f"beta must be in [0, 1], got {self.beta}")
        if self.lr <= 0 or self.max_time <= 0 or self.max_minutes < 0:
            raise ValueError("lr and max_time must be > 0, max_minutes >= 0")

    def task_list(self) -> List[str]:
        return [t for t in self.tasks.split("+") if t]

    def pedestrian_counts(self) -> List[int]:
        return [int(n) for n in str(self.pedestrians).split("+") if n]

    def crowd_list(self) -> List[str]:
        return [c for c in self.crowds.split("+") if c]

    def self_taught_list(self) -> List[str]:
        return [t for t in self.self_taught.split("+") if t]


class Collector:
    """rl2.nav.navigator.LocalPlanner that drives with the student (or, with probability beta,
    the teacher) and records every control cycle's student input with the teacher's command."""
    name = "dagger"

    def __init__(self, student, teacher, beta: float, rng: np.random.Generator):
        self.student = student      # rl2.learn.rl_policy.RlPolicy (deterministic)
        # the student's own command comes from the deployed planner around it (actor + static
        # guard once the navigator hands over its map); the labels stay the teacher's
        self.driver = RlLocalPlanner(student)
        self.teacher = teacher      # OraclePlanner, or an RlPolicy without the final-approach rule
        self.privileged = hasattr(teacher, "attach_world")  # the oracle reads the World
        self.beta = beta
        self.rng = rng
        self.frames: List[np.ndarray] = []
        self.goals: List[np.ndarray] = []
        self.vels: List[tuple] = []
        self.labels: List[tuple] = []

    def attach_world(self, world) -> None:
        if self.privileged:
            self.teacher.attach_world(world)

    def set_map(self, grid) -> None:
        self.driver.set_map(grid)

    def reset(self, path: np.ndarray) -> None:
        pass

    def compute(self, obs, subgoal, costmap):
        own = self.driver.compute(obs, subgoal, costmap)[:2]  # pushes the scan into the student's history
        goal = goal_in_robot_frame(np.asarray(obs.pose, dtype=float), np.asarray(subgoal, dtype=float))[0]
        if self.privileged:
            label = self.teacher.compute(obs, subgoal, costmap)[:2]
        else:
            self.teacher.push_scan(obs.scan, obs.angle_min, obs.angle_increment)
            label = self.teacher.act(goal, obs.velocity)
        self.frames.append(self.student.frames.astype(np.float16))  # [0, 1]: float16 keeps ~3 digits, half the memory
        self.goals.append(goal.astype(np.float32))
        self.vels.append(obs.velocity)
        self.labels.append(label)
        v, w = label if self.rng.random() < self.beta else own
        return float(v), float(w), ""

    def arrays(self) -> Dict[str, np.ndarray]:
        n = len(self.labels)
        if n == 0:
            return {}
        return {"scans": np.stack(self.frames), "goal": np.stack(self.goals),
                "vel": np.asarray(self.vels, dtype=np.float32).reshape(n, 2),
                "label": np.asarray(self.labels, dtype=np.float32).reshape(n, 2)}


_worker: dict = {}


def _init_worker(init_path: str) -> None:
    torch.set_num_threads(1)
    _worker["reference"] = load(init_path)


def _episode(job):
    """(task name, pedestrians, max_time, seed, student weights path, beta, self_taught, teacher,
    crowd variant) -> (task label, outcome, arrays)."""
    name, peds, max_time, seed, student_path, beta, self_taught, teacher_name, crowd = job
    student = RlPolicy(load(student_path))
    teacher = RlPolicy(_worker["reference"], final_approach=False) if self_taught else TEACHERS[teacher_name]()
    col = Collector(student, teacher, beta, np.random.default_rng(seed))
    task = Task(name, 50 if name == "open_crossing" else peds, max_time, crowd=crowd)
    r = run_episode(task, seed, "dagger", lambda: col)
    return name if crowd == crowd_variants.DEFAULT else f"{name}/{crowd}", r.outcome, col.arrays()


def _concat(parts: List[Dict[str, np.ndarray]]) -> Dict[str, np.ndarray]:
    parts = [p for p in parts if p]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]} if parts else {}


def _loss(model, scans, goal, vel, label):
    """Squared error of the actor's mean command against the labels, per unit of each limit."""
    return (((model.mean(scans.float(), goal, vel) - label) / model.limits) ** 2).mean()


def fit(model, data: Dict[str, np.ndarray], epochs: int, minibatch: int, opt, gen, samples: int = 0) -> float:
    """Fits the actor's mean command to data["label"] in `epochs` passes, each over all data
    or, with samples > 0, over that many samples drawn from it (without replacement); returns
    the last pass's mean loss (squared error per unit of each limit)."""
    scans = torch.from_numpy(data["scans"])
    goal, vel, label = (torch.from_numpy(data[k]) for k in ("goal", "vel", "label"))
    n = len(label)
    model.train()
    total = 0.0
    for _ in range(epochs):
        perm = torch.randperm(n, generator=gen)
        if samples > 0:
            perm = perm[:samples]
        total, count = 0.0, 0
        for i in range(0, len(perm), minibatch):
            idx = perm[i:i + minibatch]
            loss = _loss(model, scans[idx], goal[idx], vel[idx], label[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(idx)
            count += len(idx)
        total /= max(count, 1)
    model.eval()
    return total


def mse(model, data: Dict[str, np.ndarray]) -> float:
    """The fit's loss on data without changing the model."""
    with torch.no_grad():
        return float(_loss(model, *(torch.from_numpy(data[k]) for k in ("scans", "goal", "vel", "label"))))


def run(cfg: ImitationConfig, command: str = "", log=print) -> dict:
    cfg.validate()
    if not os.path.isfile(cfg.init):
        raise FileNotFoundError(f"starting model {cfg.init!r} does not exist")
    start = time.monotonic()
    os.makedirs(cfg.out, exist_ok=True)
    torch.manual_seed(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    model = load(cfg.init)
    opt = torch.optim.Adam(model.actor.parameters(), lr=cfg.lr)
    student_path = os.path.join(cfg.out, "student.pt")
    save(model, student_path, {"imitation_iteration": 0})
    tasks, self_taught, counts = cfg.task_list(), set(cfg.self_taught_list()), cfg.pedestrian_counts()
    crowds = cfg.crowd_list()
    data: Dict[str, np.ndarray] = {}
    rows, episodes = [], 0
    base = SEED_BASE + cfg.seed * SEEDS_PER_RUN
    last_iteration_s = previous_iteration_s = 0.0
    ctx = get_context("fork")
    with ctx.Pool(cfg.workers, initializer=_init_worker, initargs=(cfg.init,)) as pool:
        for it in range(cfg.iterations):
            elapsed = time.monotonic() - start
            # the next iteration is predicted to grow as the last one did (its fit covers more data)
            expect = last_iteration_s * max(1.0, last_iteration_s / previous_iteration_s) if previous_iteration_s else \
                last_iteration_s
            if cfg.max_minutes and elapsed + expect > 60.0 * cfg.max_minutes:
                log(f"stopping before iteration {it}: {elapsed:.0f} s + ~{expect:.0f} s would pass "
                    f"max_minutes {cfg.max_minutes}")
                break
            t0 = time.monotonic()
            beta = cfg.beta * 0.5 ** it
            jobs = [(tasks[k % len(tasks)], counts[(k // len(tasks)) % len(counts)], cfg.max_time,
                     base + it * cfg.episodes + k, student_path,
                     beta, tasks[k % len(tasks)] in self_taught, cfg.teacher,
                     crowds[(k // (len(tasks) * len(counts))) % len(crowds)]) for k in range(cfg.episodes)]
            results = pool.map(_episode, jobs, chunksize=1)
            episodes += len(results)
            new = _concat([r[2] for r in results])
            before = mse(model, new) if new else float("nan")
            data = _concat([data, new])
            torch.set_num_threads(cfg.threads)
            loss = fit(model, data, cfg.epochs, cfg.minibatch, opt, gen, cfg.fit_samples) if data else float("nan")
            torch.set_num_threads(1)
            save(model, student_path, {"imitation_iteration": it + 1})
            outcomes: Dict[str, Dict[str, int]] = {}
            for name, outcome, _ in results:
                outcomes.setdefault(name, {}).setdefault(outcome, 0)
                outcomes[name][outcome] += 1
            success = {n: round(o.get("success", 0) / sum(o.values()), 3) for n, o in outcomes.items()}
            previous_iteration_s, last_iteration_s = last_iteration_s, time.monotonic() - t0
            row = {"iteration": it, "beta": beta, "episodes": len(results), "new_samples": len(new.get("label", [])),
                   "samples": len(data.get("label", [])), "loss_new_before": round(before, 5),
                   "loss_after": round(loss, 5), "success": json.dumps(success), "seconds": round(last_iteration_s, 1),
                   "wall_s": round(time.monotonic() - start, 1)}
            rows.append(row)
            log(f"iteration {it}: beta {beta:.3f}, {row['new_samples']} new samples ({row['samples']} in all), "
                f"loss on the new data {before:.4f} before the fit, {loss:.4f} after; episode success {success}; "
                f"{last_iteration_s:.0f} s")
    wall = time.monotonic() - start
    with open(os.path.join(cfg.out, "imitation.csv"), "w", newline="") as f:
        if rows:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    record = {}
    init_json = os.path.splitext(cfg.init)[0] + ".json"
    if os.path.isfile(init_json):
        with open(init_json) as f:
            record = json.load(f)
    record.pop("evaluation", None)  # it was the starting model's
    imitation = {"command": command, "seed": cfg.seed, "config": asdict(cfg), "init_sha256": file_sha256(cfg.init),
                 "iterations": len(rows), "episodes": episodes, "samples": len(data.get("label", [])),
                 "wall_s": round(wall, 1)}
    record["imitation"] = imitation
    record["provenance"] = provenance()  # this run's (the starting model's is in its own model.json)
    record.setdefault("commands", []).append({"command": command, "from_step": record.get("env_steps", 0)})
    if "wall_s" in record:
        record["wall_s_total"] = round(float(record["wall_s"]) + wall, 1)
    save(model, os.path.join(cfg.out, "model.pt"), {**record, "config": record.get("config", {})})
    with open(os.path.join(cfg.out, "model.json"), "w") as f:
        json.dump(record, f, indent=1)
    os.remove(student_path)
    log(f"wrote {os.path.join(cfg.out, 'model.pt')} after {len(rows)} iterations, {imitation['samples']} samples, "
        f"{wall:.0f} s")
    return record


def parse_args(argv: List[str]) -> ImitationConfig:
    return parse_config(ImitationConfig, argv, __doc__)


def main(argv: Optional[List[str]] = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    cfg = parse_args(argv)
    try:
        run(cfg, "python -m rl2.learn.imitation " + " ".join(shlex.quote(a) for a in argv))
    except (ValueError, FileNotFoundError) as e:
        print(f"rl2.learn.imitation: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
