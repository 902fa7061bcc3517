"""PPO training of the RL local planner in the in-process crowd world.

    python -m rl2.learn.train --seed 1 --total-steps 20000000 --max-hours 2 --worlds 4 --out runs/ppo1
                                                                            (or: rosrun rl2 train ...)
    python -m rl2.learn.train --resume runs/ppo1/checkpoint.pt              (continue a run; flags
                                                                            given here override its config)
    python -m rl2.learn.train --export runs/ppo1/checkpoint.pt models/ppo1  (model.pt + model.json now)
    python -m rl2.learn.train --init models/ppo/model.pt --crowds default+orca+randomized --stages corridor+supermarket+airport ...
                                                                            (fine-tune across crowd variants)

Every field of TrainConfig is a command-line flag (--horizon 128, --lr 3e-4, ...). A run
writes progress.csv (one row per update: env steps, env steps/s, episodes, success /
collision / timeout rates, return, losses, curriculum stage), checkpoint.pt (model,
optimizer, curriculum position, counters; loadable with weights_only=True),
model.pt + model.json (the policy and how it was made, with each start's rl2.provenance:
commit, dirty tree, code fingerprint, command, machine) at the end, and TensorBoard
scalars under tb/ when the tensorboard package is installed.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field, fields, replace
from typing import List, Optional

import numpy as np
import torch

from rl2.learn.crowd_env import CrowdNavEnv, RewardConfig, StageConfig
from rl2.learn.policy import ActorCritic, PolicyConfig, export_safetensors, load, save
from rl2.learn.ppo import PPOConfig, compute_gae, ppo_update
from rl2.learn.rollout_policy import RolloutPolicy
from rl2.provenance import provenance
from rl2.sim import crowd_variants

DEFAULT_CURRICULUM = [
    # A trivial task for smoke tests: short hops in an empty room.
    StageConfig("trivial", "arena", robots=16, pedestrians=0, goal_distance=(1.0, 2.5), max_steps=60,
                arena_size=8.0, arena_boxes=0),
    StageConfig("open_arena", "arena", robots=16, pedestrians=0, goal_distance=(3.0, 8.0), max_steps=200),
    StageConfig("arena_crowd", "arena", robots=16, pedestrians=30, goal_distance=(4.0, 10.0), max_steps=250),
    # The open-area task: 12 m across an empty 14 m room through 50 pedestrians.
    StageConfig("open_crossing", "arena", robots=8, pedestrians=50, goal_distance=(10.0, 12.5), max_steps=300,
                arena_size=14.0, arena_boxes=0, arena_flows=8),
    StageConfig("corridor", "corridor", robots=8, pedestrians=100, goal_distance=(8.0, 20.0), max_steps=400),
    StageConfig("supermarket", "supermarket", robots=8, pedestrians=100, goal_distance=(8.0, 20.0), max_steps=400),
    StageConfig("airport", "airport", robots=8, pedestrians=100, goal_distance=(8.0, 20.0), max_steps=400),
]

# A curriculum step may mix stages: "a+b" builds worlds round-robin from a and b, so the
# policy keeps every skill while it learns the next one.
DEFAULT_STAGES = "open_arena,arena_crowd+open_crossing,open_crossing+corridor+supermarket+airport"


@dataclass
class TrainConfig:
    seed: int = 1
    """Seeds the worlds, the network initialization and PPO's minibatch order."""
    total_steps: int = 3_000_000
    """Environment steps (robot-steps) to train for."""
    worlds: int = 2
    """Worlds stepped side by side (each with the stage's number of robots)."""
    horizon: int = 128
    """Steps per rollout before each PPO update (Long et al.: 128)."""
    gamma: float = 0.99
    """Discount."""
    lam: float = 0.95
    """GAE lambda."""
    clip: float = 0.1
    """PPO ratio clip."""
    epochs: int = 4
    """PPO epochs per update."""
    minibatch: int = 1024
    """PPO minibatch size."""
    lr: float = 3e-4
    """Adam learning rate."""
    advance_success: float = 0.8
    """Curriculum: move to the next stage when the recent success rate reaches this ..."""
    advance_window: int = 200
    """... over this many recent episodes (and at least that many were played)."""
    stages: str = DEFAULT_STAGES
    """Curriculum: comma-separated steps, each a '+'-joined mix of DEFAULT_CURRICULUM names."""
    crowds: str = "default"
    """'+'-joined crowd variants (rl2.sim.crowd_variants: config/crowds.yaml names or files): world k
    takes stage k of the curriculum step's mix and crowd k // (stages in the mix), both cycled, so
    --worlds = stages x crowds gives every pair; each world draws its crowd from its seed."""
    init: str = ""
    """Path of a model.pt (rl2.learn.policy.save) whose weights the run starts from (fine-tuning);
    empty: a fresh network."""
    max_hours: float = 0.0
    """Stop (and write the model) after this much wall time, resumed runs included (0 = no limit)."""
    bf16: bool = True
    """Autocast the PPO update's scan towers to bfloat16 (2.2x faster on AMX / AVX512-BF16 CPUs;
    rollouts and the small layers stay float32)."""
    out: str = "runs/ppo"
    """Output folder (progress.csv, checkpoint.pt, model.pt, model.json)."""
    checkpoint_every: int = 20
    """Updates between checkpoints."""
    resume: str = ""
    """Path of a checkpoint.pt to continue from (its config wins, except the flags given with --resume)."""
    frame_stride: int = 1
    """The policy stacks scans t, t-s, t-2s (s = this; 1 = consecutive, Long et al.): a longer
    history shows how people move. Saved with the model; the run-time planner follows it."""
    proximity_penalty: float = 0.0
    """Reward: minus this per step and metre of clearance below proximity_clearance (0 = Long et al.'s reward)."""
    proximity_clearance: float = 0.3
    """[m] clearance (robot surface to the nearest scan point) below which the proximity penalty applies."""
    threads: int = 2
    """torch intra-op threads for the PPO update."""
    rollout_threads: int = 2
    """Threads collecting the rollouts, each stepping its share of the worlds with the C++
    network (rl2.learn.rollout_policy; both it and the world release the GIL). The rollout is
    the same for any number: each world samples with its own random generator."""
    progress: bool = True
    """Show a tqdm progress bar."""

    def __post_init__(self):
        for name in ("worlds", "horizon", "epochs", "minibatch", "advance_window", "checkpoint_every", "threads",
                     "rollout_threads", "frame_stride"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"TrainConfig.{name} must be >= 1, got {getattr(self, name)}")
        for name in ("gamma", "lam"):
            if not 0.0 < float(getattr(self, name)) <= 1.0:
                raise ValueError(f"TrainConfig.{name} must be in (0, 1], got {getattr(self, name)}")
        if not (self.lr > 0.0 and self.clip > 0.0):
            raise ValueError(f"TrainConfig.lr and .clip must be > 0, got {self.lr} and {self.clip}")


def parse_config(cls, argv: List[str], description: str):
    """A config dataclass from the command line: every field is a flag (--field-name, typed
    by its default; bools take 1/true/yes)."""
    ap = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    for f in fields(cls):
        flag = "--" + f.name.replace("_", "-")
        if f.type in ("bool", bool):
            ap.add_argument(flag, type=lambda s: s.lower() in ("1", "true", "yes"), default=f.default)
        else:
            ap.add_argument(flag, type=type(f.default), default=f.default)
    return cls(**vars(ap.parse_args(argv)))


def parse_args(argv: List[str]) -> TrainConfig:
    return parse_config(TrainConfig, argv, __doc__)


def bf16_is_fast() -> bool:
    """bfloat16 matmuls beat float32 only with AMX or AVX512-BF16 (x86 Linux: /proc/cpuinfo)."""
    try:
        with open("/proc/cpuinfo") as f:
            flags = f.read()
    except OSError:
        return False
    return "amx_bf16" in flags or "avx512_bf16" in flags


def collect_rollout(envs: List[CrowdNavEnv], obs: List[dict], rngs: List[np.random.Generator],
                    policy: RolloutPolicy, horizon: int, threads: int):
    """`horizon` steps of every world with actions sampled from `policy`; obs[j] is world
    j's current observation (replaced by its last). The worlds are split into `threads`
    groups, one thread each: a group's observations go through the network as one batch,
    then each of its worlds steps (the C++ network and world release the GIL; groups never
    wait for each other). Each world samples with its own generator and the network treats
    every row alike, so the result does not depend on `threads`. -> (buffers [horizon, N,
    ...]: scans, goal, vel, raw, logp, val, rew, done; last values [N]; finished episodes'
    infos, world by world)."""
    T = horizon
    offsets = np.cumsum([0] + [e.n for e in envs])
    n = int(offsets[-1])
    frames, beams = obs[0]["scans"].shape[1:]
    buf = {"scans": np.zeros((T, n, frames, beams), np.float32), "goal": np.zeros((T, n, 2), np.float32),
           "vel": np.zeros((T, n, 2), np.float32), "raw": np.zeros((T, n, 2), np.float32),
           "logp": np.zeros((T, n), np.float32), "val": np.zeros((T, n), np.float32),
           "rew": np.zeros((T, n), np.float32), "done": np.zeros((T, n), np.float32)}
    last = np.zeros(n, np.float32)
    outcomes = [[] for _ in envs]

    def run_group(group: range) -> None:
        lo, hi = offsets[group.start], offsets[group.stop]  # the group's rows: contiguous
        for t in range(T):
            for j in group:
                sl = slice(offsets[j], offsets[j + 1])
                for k in ("scans", "goal", "vel"):
                    buf[k][t, sl] = obs[j][k]
            mean, buf["val"][t, lo:hi] = policy.evaluate(buf["scans"][t, lo:hi], buf["goal"][t, lo:hi],
                                                         buf["vel"][t, lo:hi])
            for j in group:
                sl, m = slice(offsets[j], offsets[j + 1]), slice(offsets[j] - lo, offsets[j + 1] - lo)
                act, buf["logp"][t, sl], buf["raw"][t, sl] = policy.sample(mean[m], rngs[j])
                obs[j], r, d, info = envs[j].step(act)
                buf["rew"][t, sl], buf["done"][t, sl] = r, d
                outcomes[j] += info
        for j in group:
            sl = slice(offsets[j], offsets[j + 1])
            last[sl] = policy.value(obs[j]["scans"], obs[j]["goal"], obs[j]["vel"])

    k = max(1, min(threads, len(envs)))
    bounds = [round(i * len(envs) / k) for i in range(k + 1)]
    groups = [range(bounds[i], bounds[i + 1]) for i in range(k)]
    if k == 1:
        run_group(groups[0])
    else:
        with ThreadPoolExecutor(k) as pool:
            list(pool.map(run_group, groups))
    return buf, last, [o for world in outcomes for o in world]


class Trainer:
    def __init__(self, cfg: TrainConfig, argv: Optional[List[str]] = None):
        self.cfg = cfg
        torch.set_num_threads(1)
        torch.manual_seed(cfg.seed)
        self.rng = np.random.default_rng(cfg.seed)
        by_name = {s.name: s for s in DEFAULT_CURRICULUM}
        steps = [step.split("+") for step in cfg.stages.split(",")]
        unknown = [n for step in steps for n in step if n not in by_name]
        if unknown:
            raise ValueError(f"unknown curriculum stages {unknown} (known: {', '.join(by_name)})")
        self.stages = [[by_name[n] for n in step] for step in steps]
        self.stage_names = [s for s in cfg.stages.split(",")]
        self.crowds = [c.strip() for c in cfg.crowds.split("+")]
        if not all(self.crowds):
            raise ValueError(f"crowds must be '+'-joined crowd variant names, got {cfg.crowds!r}")
        for c in self.crowds:
            crowd_variants.variant(c)  # unknown or bad: an error naming the file and the field
        self.policy_cfg = PolicyConfig(frame_stride=cfg.frame_stride)
        self.model = ActorCritic(self.policy_cfg)
        if cfg.init and not cfg.resume:
            start = load(cfg.init)  # weights-only; a bad or missing file fails naming it
            if start.cfg != self.policy_cfg:
                raise ValueError(f"--init {cfg.init}: its network ({start.cfg}) differs from this run's "
                                 f"({self.policy_cfg}); give the same --frame-stride")
            self.model.load_state_dict(start.state_dict())
        self.opt = torch.optim.Adam(self.model.parameters(), lr=cfg.lr)
        self.ppo = PPOConfig(clip=cfg.clip, epochs=cfg.epochs, minibatch=cfg.minibatch, lr=cfg.lr,
                             bf16=cfg.bf16 and bf16_is_fast())
        self.stage_idx, self.steps, self.updates, self.episodes = 0, 0, 0, 0
        self.recent = deque(maxlen=cfg.advance_window)
        self.wall_start = time.time()
        self.wall_before = 0.0
        self.commands: List[dict] = []  # every start of this run: command line and the step it began at
        os.makedirs(cfg.out, exist_ok=True)
        if cfg.resume:
            self._load(cfg.resume)
        self.commands.append({"command": " ".join(["python", "-m", "rl2.learn.train"] + list(argv or [])),
                              "from_step": self.steps,  # and the code, command and machine of this start
                              "provenance": provenance(["python", "-m", "rl2.learn.train", *(argv or [])])})
        self.rollout = RolloutPolicy(self.model)  # synced with the model before every rollout
        self._build_envs()

    def _build_envs(self):
        mix = self.stages[self.stage_idx]
        seed0 = self.cfg.seed * 1000 + self.stage_idx * 100 + self.updates
        reward = RewardConfig(proximity_penalty=self.cfg.proximity_penalty,
                              proximity_clearance=self.cfg.proximity_clearance)
        # world k: stage k of the mix, cycled, and crowd k // len(mix), cycled (with len(mix) x
        # len(crowds) worlds every stage meets every crowd)
        self.envs = [CrowdNavEnv(replace(mix[k % len(mix)], crowd=self.crowds[(k // len(mix)) % len(self.crowds)]),
                                 seed=seed0 + k, policy=self.policy_cfg, reward=reward)
                     for k in range(max(self.cfg.worlds, len(mix)))]
        # each world's action noise (its own stream: the rollout does not depend on threading)
        self.env_rngs = [np.random.default_rng([self.cfg.seed, self.stage_idx, self.updates, k])
                         for k in range(len(self.envs))]
        self.obs = [e.reset() for e in self.envs]

    def wall(self) -> float:
        return self.wall_before + time.time() - self.wall_start

    def _out_of_time(self) -> bool:
        return self.cfg.max_hours > 0 and self.wall() >= 3600.0 * self.cfg.max_hours

    # --- checkpoints --------------------------------------------------------------------
    def _save_checkpoint(self):
        blob = {"model": self.model.state_dict(), "optimizer": self.opt.state_dict(), "config": asdict(self.cfg),
                "stage_idx": self.stage_idx, "steps": self.steps, "updates": self.updates,
                "episodes": self.episodes, "wall": self.wall_before + time.time() - self.wall_start,
                "recent": [1.0 if r else 0.0 for r in self.recent], "commands": json.dumps(self.commands)}
        tmp = os.path.join(self.cfg.out, "checkpoint.pt.tmp")
        torch.save(blob, tmp)
        os.replace(tmp, os.path.join(self.cfg.out, "checkpoint.pt"))

    def _load(self, path):
        blob = torch.load(path, map_location="cpu", weights_only=True)
        self.model.load_state_dict(blob["model"])
        self.opt.load_state_dict(blob["optimizer"])
        self.stage_idx, self.steps = int(blob["stage_idx"]), int(blob["steps"])
        self.updates, self.episodes = int(blob["updates"]), int(blob["episodes"])
        self.wall_before = float(blob["wall"])
        self.recent.extend(bool(r) for r in blob["recent"])
        self.commands = json.loads(blob["commands"]) if "commands" in blob else [
            {"command": command_from_config(blob["config"]), "from_step": 0}]

    # --- one update -----------------------------------------------------------------------
    def collect(self):
        """One rollout of `horizon` steps in every world -> (PPO batch, finished episodes'
        infos, env steps)."""
        self.rollout.sync(self.model)
        buf, last, outcomes = collect_rollout(self.envs, self.obs, self.env_rngs, self.rollout, self.cfg.horizon,
                                              self.cfg.rollout_threads)
        T, n = buf["rew"].shape
        adv, ret = compute_gae(buf["rew"], buf["val"], buf["done"], last, self.cfg.gamma, self.cfg.lam)
        flat = {k: torch.from_numpy(buf[k].reshape((T * n,) + buf[k].shape[2:])) for k in ("scans", "goal", "vel", "raw", "logp")}
        flat["adv"] = torch.from_numpy(adv.reshape(-1).astype(np.float32))
        flat["ret"] = torch.from_numpy(ret.reshape(-1).astype(np.float32))
        return flat, outcomes, T * n

    def run(self):
        cfg = self.cfg
        bar = None
        if cfg.progress:
            try:
                from tqdm import tqdm
                bar = tqdm(total=cfg.total_steps, initial=self.steps, unit="step", dynamic_ncols=True)
            except ImportError:
                bar = None
        tb = None
        try:  # TensorBoard logs when the tensorboard package is installed (progress.csv always)
            from torch.utils.tensorboard import SummaryWriter
            tb = SummaryWriter(os.path.join(cfg.out, "tb"))
        except ImportError:
            pass
        log_path = os.path.join(cfg.out, "progress.csv")
        if cfg.resume:
            trim_progress(log_path, self.updates)  # rows written after the checkpoint are redone
        new_log = not os.path.exists(log_path)
        with open(log_path, "a", newline="") as f:
            writer = csv.writer(f)
            if new_log:
                writer.writerow(["update", "env_steps", "env_steps_per_s", "wall_s", "stage", "episodes", "success",
                                 "collision", "timeout", "mean_return", "mean_speed", "policy_loss", "value_loss",
                                 "entropy", "approx_kl", "clip_frac", "log_std_v", "log_std_w"])
            while self.steps < cfg.total_steps and not self._out_of_time():
                t0 = time.time()
                batch, outcomes, n = self.collect()
                t_collect = time.time() - t0
                torch.set_num_threads(cfg.threads)
                stats = ppo_update(self.model, self.opt, batch, self.ppo, self.rng)
                torch.set_num_threads(1)
                self.steps += n
                self.updates += 1
                self.episodes += len(outcomes)
                for o in outcomes:
                    self.recent.append(o["outcome"] == "success")
                rate = lambda k: sum(o["outcome"] == k for o in outcomes) / max(len(outcomes), 1)  # noqa: E731
                mean = lambda k: float(np.mean([o[k] for o in outcomes])) if outcomes else float("nan")  # noqa: E731
                sps = n / max(t_collect, 1e-9)
                stage = self.stage_names[self.stage_idx]
                ls = self.model.log_std.detach().numpy()
                writer.writerow([self.updates, self.steps, round(sps), round(self.wall_before + time.time() - self.wall_start, 1),
                                 stage, len(outcomes), rate("success"), rate("collision"), rate("timeout"),
                                 mean("return"), mean("speed"), stats["policy_loss"], stats["value_loss"],
                                 stats["entropy"], stats["approx_kl"], stats["clip_frac"], ls[0], ls[1]])
                f.flush()
                if tb is not None:
                    for k, v in (("env_steps_per_s", sps), ("success", rate("success")), ("collision", rate("collision")),
                                 ("timeout", rate("timeout")), ("return", mean("return")), ("speed", mean("speed")),
                                 ("value_loss", stats["value_loss"]), ("approx_kl", stats["approx_kl"])):
                        tb.add_scalar(k, v, self.steps)
                if bar is not None:
                    bar.update(n)
                    bar.set_postfix(stage=stage, succ=f"{np.mean(self.recent) if self.recent else 0:.2f}", sps=f"{sps:.0f}")
                if (len(self.recent) == self.recent.maxlen and np.mean(self.recent) >= cfg.advance_success
                        and self.stage_idx + 1 < len(self.stages)):
                    self.stage_idx += 1
                    self.recent.clear()
                    self._build_envs()
                if self.updates % cfg.checkpoint_every == 0:
                    self._save_checkpoint()
        if bar is not None:
            bar.close()
        if tb is not None:
            tb.close()
        self._save_checkpoint()
        meta = {"provenance": self.commands[-1]["provenance"],  # this run's (every start's is in commands)
                "command": self.commands[0]["command"], "commands": self.commands, "seed": cfg.seed,
                "env_steps": self.steps, "updates": self.updates, "episodes": self.episodes,
                "wall_s": round(self.wall_before + time.time() - self.wall_start, 1),
                "final_stage": self.stage_names[self.stage_idx], "config": asdict(cfg)}
        save(self.model, os.path.join(cfg.out, "model.pt"), meta)
        export_safetensors(self.model, os.path.join(cfg.out, "model.safetensors"))  # for the C++ LocalPlanner nodelet
        with open(os.path.join(cfg.out, "model.json"), "w") as f:
            json.dump(meta, f, indent=2)
        return meta


def trim_progress(path: str, updates: int) -> None:
    """Drops progress.csv rows of updates after `updates` (a run stopped after its last
    checkpoint leaves them; the resumed run writes those updates again)."""
    if not os.path.exists(path):
        return
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    keep = rows[:1] + [r for r in rows[1:] if r and int(r[0]) <= updates]
    if len(keep) != len(rows):
        with open(path + ".tmp", "w", newline="") as f:
            csv.writer(f).writerows(keep)
        os.replace(path + ".tmp", path)


def command_from_config(cfg: dict) -> str:
    """The command line that gives this config (the flags that differ from the defaults)."""
    parts = ["python", "-m", "rl2.learn.train"]
    for f in fields(TrainConfig):
        if f.name in cfg and (cfg[f.name] != f.default or f.name == "seed") and f.name != "resume":
            v = cfg[f.name]
            parts += ["--" + f.name.replace("_", "-"), str(v).lower() if isinstance(v, bool) else str(v)]
    return " ".join(parts)


def export_checkpoint(checkpoint: str, out_dir: str) -> dict:
    """Writes model.pt + model.json from a (possibly unfinished) run's checkpoint.pt."""
    blob = torch.load(checkpoint, map_location="cpu", weights_only=True)
    cfg = blob["config"]
    model = ActorCritic(PolicyConfig(frame_stride=int(cfg.get("frame_stride", 1))))
    model.load_state_dict(blob["model"])
    commands = json.loads(blob["commands"]) if "commands" in blob else [{"command": command_from_config(cfg), "from_step": 0}]
    # provenance: the export's; the training's starts have theirs in commands (those that recorded it)
    meta = {"provenance": provenance(), "command": commands[0]["command"], "commands": commands, "seed": cfg["seed"], "env_steps": int(blob["steps"]), "updates": int(blob["updates"]),
            "episodes": int(blob["episodes"]), "wall_s": round(float(blob["wall"]), 1),
            "stage": cfg["stages"].split(",")[int(blob["stage_idx"])], "finished": int(blob["steps"]) >= cfg["total_steps"],
            "config": cfg}
    os.makedirs(out_dir, exist_ok=True)
    save(model, os.path.join(out_dir, "model.pt"), meta)
    export_safetensors(model, os.path.join(out_dir, "model.safetensors"))
    with open(os.path.join(out_dir, "model.json"), "w") as f:
        json.dump(meta, f, indent=2)
    return meta


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--export"]:
        if len(argv) != 3:
            print("usage: python -m rl2.learn.train --export RUN/checkpoint.pt OUT_DIR", file=sys.stderr)
            return 2
        print(json.dumps({k: v for k, v in export_checkpoint(argv[1], argv[2]).items() if k != "config"}))
        return 0
    cfg = parse_args(argv)
    if cfg.resume:
        # The checkpoint's config, except the flags given on this command line.
        blob = torch.load(cfg.resume, map_location="cpu", weights_only=True)
        given = {a[2:].split("=")[0].replace("-", "_") for a in argv if a.startswith("--")}
        saved = {k: v for k, v in blob["config"].items() if k in TrainConfig.__dataclass_fields__}
        if "frame_stride" in given and cfg.frame_stride != saved.get("frame_stride", 1):
            raise SystemExit(f"--frame-stride {cfg.frame_stride}: the checkpoint's policy stacks every "
                             f"{saved.get('frame_stride', 1)}. scan; a resumed run cannot change its observation")
        saved.update({k: getattr(cfg, k) for k in given | {"resume"}})
        cfg = TrainConfig(**saved)
    meta = Trainer(cfg, argv).run()
    print(json.dumps({k: meta[k] for k in ("env_steps", "updates", "episodes", "wall_s", "final_stage")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
