"""In-process evaluation of local planners (RL and DWA side by side, same episodes).

Each episode is one robot in a fresh World built from the episode's seed, driven by
rl2.navigator.Navigator (global plan, sub-goals, recovery) with the chosen local planner
and ground-truth localization, at the simulator's 10 Hz. Both planners see the same
initial world (same seed); the worlds then differ as the pedestrians react to the robot.

Outcomes, first that applies: success (within the navigator's xy_goal_tolerance, the
paper's r_arrive 0.5 m), collision (any contact with a wall, pedestrian or robot; the
episode ends there), frozen (the paper's definition: forward speed below v_frozen 0.2 m/s
for all of dt_frozen 10 s), aborted (the navigator gave up), timeout. Speed is the mean
velocity (path length / time) of successful episodes, as in the paper's table.

Tasks: `open_crossing` (12 m across an empty 14 m room through 50 pedestrians on 8
crossing flows) and the scenario maps (their start and goal regions, N pedestrians).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Callable, Dict, List, Optional

import numpy as np

from rl2 import _core
from rl2.crowd_env import make_arena
from rl2.navigator import DwaLocalPlanner, Navigator, NavigatorSettings, Observation, Status
from rl2.sampling import sample_points
from rl2.scenario import load_scenario, sample_free_points

EVAL_SEED_BASE = 10_000_000  # episode seeds start here; training worlds use seeds < 1e6


@dataclass
class Task:
    name: str               # "open_crossing" or a scenario name
    pedestrians: int
    max_time: float         # [s] then the episode is a timeout
    v_frozen: float = 0.2   # [m/s] the paper's frozen speed
    dt_frozen: float = 10.0  # [s] the paper's frozen window


def default_tasks(pedestrians: int = 100) -> List[Task]:
    return [Task("open_crossing", 50, 60.0)] + [Task(n, pedestrians, 240.0) for n in ("corridor", "supermarket", "airport")]


@dataclass
class EpisodeResult:
    task: str
    planner: str
    seed: int
    outcome: str            # success | collision | frozen | aborted | timeout
    time: float             # [s]
    path_length: float      # [m]
    speed: float            # [m/s] path_length / time
    hit: str = ""           # what a collision hit (wall | pedestrian | robot)
    by_robot: bool = False  # the robot moved into it (False: a pedestrian walked into the robot)


def _open_crossing(seed: int, pedestrians: int):
    """Grid, flows, start pose and goal of one open-crossing episode: start and goal 12 m
    apart on opposite sides of the room (random side, lateral offset up to 3 m)."""
    rng = np.random.default_rng(seed)
    size = 14.0
    grid = make_arena(size, 0, rng)  # free square [0.5, 14.5]^2
    df = _core.DistanceField(grid)
    flows = []
    for k in range(8):
        pts = sample_points(df, lambda: tuple(rng.uniform(1.0, size, size=2)), 2, 0.8, size / 2)
        flows.append(_core.Flow(pts, spread=1.0, weight=1.0, mode=_core.FlowMode.PINGPONG, name=f"flow{k}"))
    mid = 0.5 + size / 2
    offset = rng.uniform(-3.0, 3.0)
    along = math.sqrt(12.0 ** 2 - offset ** 2)
    c = rng.uniform(mid - 3.0, mid + 3.0)
    start, goal = np.array([mid - along / 2, c - offset / 2]), np.array([mid + along / 2, c + offset / 2])
    side = int(rng.integers(4))          # which wall the robot starts at
    if side & 1:
        start, goal = 2 * mid - start, 2 * mid - goal  # mirror: start on the other side
    if side & 2:
        start, goal = start[::-1].copy(), goal[::-1].copy()  # swap axes: cross the other way
    yaw = math.atan2(goal[1] - start[1], goal[0] - start[0])
    return grid, flows, (float(start[0]), float(start[1]), yaw), (float(goal[0]), float(goal[1]))


def _scenario_episode(task: Task, seed: int):
    sc = load_scenario(task.name, pedestrians=task.pedestrians)
    rng = np.random.default_rng(seed)
    st = sc.world_settings()
    start = sample_free_points(sc, sc.start, 1, st.robot.radius + 0.3, 0.0, rng)[0]
    goal = sample_free_points(sc, sc.goal, 1, 0.5, 0.0, rng)[0]
    return sc.grid, sc.core_flows(), (start[0], start[1], sc.start.yaw), (goal[0], goal[1]), st


def run_episode(task: Task, seed: int, planner_name: str, make_planner: Callable[[], object],
                nav_settings: Optional[NavigatorSettings] = None) -> EpisodeResult:
    if task.name == "open_crossing":
        grid, flows, start, goal = _open_crossing(seed, task.pedestrians)
        settings = _core.WorldSettings()
    else:
        grid, flows, start, goal, settings = _scenario_episode(task, seed)
    world = _core.World(grid, settings, flows, task.pedestrians, np.array([start], dtype=float), seed)
    ns = nav_settings or NavigatorSettings()
    nav = Navigator(grid, ns, make_planner())
    nav.set_goal(goal[0], goal[1], 0.0, now=0.0)
    dt = settings.dt
    steps_per_cycle = max(1, round(1.0 / (ns.controller_frequency * dt)))
    t, length, slow_since = 0.0, 0.0, 0.0
    cmd = np.zeros((1, 2))
    outcome, hit, by_robot = "timeout", "", False
    lidar = settings.lidar
    inc = lidar.fov / lidar.beams
    while t < task.max_time:
        pose = world.true_poses[0]
        vel = world.velocities[0]
        obs = Observation(pose=tuple(pose), velocity=(float(vel[0]), float(vel[1])), scan=world.scans[0],
                          angle_min=-lidar.fov / 2, angle_increment=inc, time=t)
        v, w = nav.step(obs)
        if nav.status == Status.SUCCEEDED:
            outcome = "success"
            break
        if nav.status == Status.ABORTED:
            outcome = "aborted"
            break
        cmd[0] = (v, w)
        collided = False
        for _ in range(steps_per_cycle):
            before = world.true_poses[0]
            world.step(cmd)
            t += dt
            after = world.true_poses[0]
            length += math.hypot(after[0] - before[0], after[1] - before[1])
            cols = world.collisions
            if cols:
                outcome, hit, by_robot, collided = "collision", cols[0]["kind"], bool(cols[0]["by_robot"]), True
                break
            if world.velocities[0][0] >= task.v_frozen:
                slow_since = t
        if collided:
            break
        if t - slow_since >= task.dt_frozen:
            outcome = "frozen"
            break
    return EpisodeResult(task.name, planner_name, seed, outcome, round(t, 2), round(length, 3),
                         round(length / t, 4) if t > 0 else 0.0, hit, by_robot)


def summarize(results: List[EpisodeResult]) -> Dict[str, Dict[str, Dict[str, float]]]:
    """{task: {planner: {episodes, success, collision, frozen, aborted, timeout, speed}}}."""
    out: Dict[str, Dict[str, Dict[str, float]]] = {}
    for r in results:
        out.setdefault(r.task, {}).setdefault(r.planner, {"_list": []})["_list"].append(r)
    for task, by_planner in out.items():
        for planner, d in by_planner.items():
            rs = d.pop("_list")
            n = len(rs)
            d["episodes"] = n
            for k in ("success", "collision", "frozen", "aborted", "timeout"):
                d[k] = sum(r.outcome == k for r in rs) / n
            d["collision_by_pedestrian"] = sum(r.outcome == "collision" and not r.by_robot for r in rs) / n
            ok = [r.speed for r in rs if r.outcome == "success"]
            d["speed"] = float(np.mean(ok)) if ok else float("nan")
    return out


def dwa_settings() -> "_core.DwaSettings":
    """DWA with the same limits as the RL actor and the simulated robot (1.0 m/s, 1.0 rad/s,
    1.0 m/s^2, 3.0 rad/s^2), so the comparison is about the planners, not the limits."""
    s = _core.DwaSettings()
    s.max_vel_x, s.max_vel_theta, s.min_vel_theta = 1.0, 1.0, -1.0
    s.acc_lim_x, s.acc_lim_theta = 1.0, 3.0
    return s


def planner_factories(model_path: Optional[str]) -> Dict[str, Callable[[], object]]:
    out: Dict[str, Callable[[], object]] = {"dwa": lambda: DwaLocalPlanner(dwa_settings())}
    if model_path:
        from rl2.policy import load
        from rl2.rl_planner import RlLocalPlanner, RlPolicy
        model = load(model_path)
        out["rl"] = lambda: RlLocalPlanner(RlPolicy(model))
    return out


def as_dicts(results: List[EpisodeResult]) -> List[dict]:
    return [asdict(r) for r in results]
