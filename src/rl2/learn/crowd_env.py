"""Vectorized crowd-navigation environment for training the RL local planner.

Many robots share one in-process World (they see and avoid each other, as in Long et
al.), pedestrians walk their flows, every robot has its own start, goal and episode, and
a robot whose episode ends (arrival, collision, timeout) is reset on its own. The
observation is what the deployed planner gets: the last `frames` scans, the velocity,
and the sub-goal `subgoal_lookahead` metres along the global planner's path, in the robot
frame. Reward after Long et al.: 2.5 x progress toward the goal (geodesic), +15 on
arrival, -15 on collision, -0.1 |w| when |w| > 0.7 rad/s; optionally (rl2's addition) a
proximity penalty per step, proportional to how far the clearance to the nearest scan
point is below proximity_clearance. A stage may name a crowd variant (config/crowds.yaml: ORCA,
randomized parameters, people who ignore the robot): each world draws its crowd from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from rl2 import _core
from rl2.nav.observation import PolicyConfig, goal_in_robot_frame, preprocess_scans
from rl2.sim import crowd_variants
from rl2.sim.arena import make_arena
from rl2.sim.sampling import sample_points
from rl2.sim.scenario import load_scenario


@dataclass
class RewardConfig:
    progress: float = 2.5       # per metre of geodesic progress toward the goal
    arrival: float = 15.0       # on reaching the goal
    collision: float = -15.0    # on any collision (the episode ends)
    turn_penalty: float = 0.1   # per rad/s of |w| beyond turn_threshold
    turn_threshold: float = 0.7  # [rad/s]
    arrive_radius: float = 0.4  # [m]
    proximity_penalty: float = 0.0    # per step and metre of clearance below proximity_clearance (0 = Long et al.)
    proximity_clearance: float = 0.3  # [m] robot surface to the nearest scan point


@dataclass
class StageConfig:
    name: str = "arena"
    map: str = "arena"          # "arena" (a generated room with boxes) or a scenario name
    robots: int = 8             # robots in the world
    pedestrians: int = 0
    goal_distance: Tuple[float, float] = (4.0, 12.0)  # [m] geodesic start -> goal
    max_steps: int = 300        # episode timeout [steps of dt]
    arena_size: float = 16.0    # [m] side of the generated arena
    arena_boxes: int = 8
    arena_flows: int = 4        # ping-pong pedestrian flows between random spots of the arena
    crowd: str = "default"      # crowd variant (rl2.sim.crowd_variants): its ranges drawn once per world


@dataclass
class _Episode:
    goal: Tuple[float, float] = (0.0, 0.0)
    nav: Optional[object] = None
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    prev_dist: float = 0.0
    steps: int = 0
    ret: float = 0.0
    dist_travelled: float = 0.0


class CrowdNavEnv:
    """`reset()` -> obs; `step(actions [N, 2])` -> (obs, rewards [N], dones [N], infos).
    obs = dict(scans [N, frames, beams] float32 in [0, 1], goal [N, 2] m, vel [N, 2]).
    infos: one dict per finished episode (robot, outcome, steps, return, speed)."""

    def __init__(self, stage: StageConfig, seed: int = 0, policy: PolicyConfig = PolicyConfig(),
                 reward: RewardConfig = RewardConfig(), subgoal_lookahead: float = 3.0):
        self.stage, self.policy, self.reward_cfg = stage, policy, reward
        self.lookahead = subgoal_lookahead
        self.rng = np.random.default_rng(seed)
        self.settings = _core.WorldSettings()
        if stage.map == "arena":
            self.grid = make_arena(stage.arena_size, stage.arena_boxes, self.rng)
            self.df = _core.DistanceField(self.grid)
            flows = self._arena_flows() if stage.pedestrians > 0 else []
        else:
            sc = load_scenario(stage.map, pedestrians=stage.pedestrians)
            self.grid, flows = sc.grid, sc.core_flows()
            self.settings = sc.world_settings()
            self.df = _core.DistanceField(self.grid)
        # the world's crowd: the variant's fixed settings and, from this world's seed, its draws
        # (an unknown variant or a bad file fails here, naming the file and the field)
        self.crowd_params = crowd_variants.draw(stage.crowd, self.settings, seed)
        self.costmap = _core.Costmap(self.grid)
        self.planner = _core.GlobalPlanner()
        self.n = stage.robots
        starts = self._free_points(self.n, clearance=0.6, separation=1.2)
        poses = np.c_[starts, self.rng.uniform(-math.pi, math.pi, self.n)]
        self.world = _core.World(self.grid, self.settings, flows, stage.pedestrians, poses, int(self.rng.integers(1 << 31)))
        self.dt = self.settings.dt
        # the last policy.history scans per robot, oldest first; the observation stacks
        # every frame_stride-th (as rl2._core.RlPlanner does)
        self.history = np.zeros((self.n, policy.history, policy.beams), dtype=np.float32)
        self.episodes: List[_Episode] = [_Episode() for _ in range(self.n)]
        self.cmds = np.zeros((self.n, 2))

    # --- geometry helpers -------------------------------------------------------------
    def _free_points(self, n: int, clearance: float, separation: float, avoid: Optional[np.ndarray] = None):
        w, h = self.grid.width * self.grid.resolution, self.grid.height * self.grid.resolution
        ox, oy, _ = self.grid.origin
        pts = sample_points(self.df, lambda: (ox + self.rng.uniform(0, w), oy + self.rng.uniform(0, h)), n,
                            clearance, separation, avoid=avoid, tries=20000)
        if len(pts) < n:
            raise RuntimeError(f"only {len(pts)} of {n} free points found")
        return pts

    def _arena_flows(self):
        flows = []
        s = self.stage.arena_size
        for k in range(self.stage.arena_flows):
            pts = self._free_points(2, clearance=0.8, separation=s / 2)
            flows.append(_core.Flow(pts, spread=1.0, weight=1.0, mode=_core.FlowMode.PINGPONG, name=f"flow{k}"))
        return flows

    def _new_episode(self, i: int, tries: int = 200) -> bool:
        """Picks a goal for robot i at a geodesic distance within the stage's range; False
        when none is found (the start is in a pocket of the map: pick another start)."""
        pose = self.world.true_poses[i]
        lo, hi = self.stage.goal_distance
        for _ in range(tries):
            goal = self._free_points(1, clearance=0.5, separation=0.0)[0]
            if not lo <= math.hypot(goal[0] - pose[0], goal[1] - pose[1]) <= hi:
                continue
            r = self.planner.plan(self.costmap, pose[:2], goal, 0.3)
            if not r["ok"]:
                continue
            nav = _core.NavigationField(self.df, goal[0], goal[1], 0.3, 0.2, directions=False)
            d = nav.distance(pose[0], pose[1])
            if not (math.isfinite(d) and lo <= d <= hi * 1.5):
                continue
            self.episodes[i] = _Episode(goal=(goal[0], goal[1]), nav=nav, path=r["path"], prev_dist=d)
            return True
        return False

    def _reset_robot(self, i: int) -> None:
        """A new start (away from the other robots and the pedestrians) and goal for robot i."""
        for _ in range(20):
            others = np.delete(self.world.true_poses[:, :2], i, axis=0)
            peds = self.world.pedestrians[:, :2] if self.stage.pedestrians > 0 else np.zeros((0, 2))
            p = self._free_points(1, clearance=0.6, separation=1.0, avoid=np.r_[others, peds])[0]
            self.world.reset_robot(i, np.array([p[0], p[1], self.rng.uniform(-math.pi, math.pi)]))
            if self._new_episode(i, tries=50):
                self.history[i] = preprocess_scans(self.world.scans[i], self.policy.max_range)[None, :]
                return
        raise RuntimeError(f"no start with a reachable goal found for robot {i} on map '{self.stage.map}'")

    # --- API ----------------------------------------------------------------------------
    def reset(self) -> dict:
        for i in range(self.n):
            if not self._new_episode(i):
                self._reset_robot(i)
        scans = preprocess_scans(self.world.scans, self.policy.max_range)
        self.history[:] = scans[:, None, :]
        return self._observe()

    def subgoals(self) -> np.ndarray:
        poses = self.world.true_poses
        return np.array([_core.look_ahead(self.episodes[i].path, poses[i, 0], poses[i, 1], self.lookahead)
                         for i in range(self.n)])

    def _observe(self) -> dict:
        poses = self.world.true_poses
        goal = goal_in_robot_frame(poses, self.subgoals()).astype(np.float32)
        vel = self.world.velocities.astype(np.float32)
        return {"scans": self.history[:, ::self.policy.frame_stride].copy(), "goal": goal, "vel": vel}

    def step(self, actions: np.ndarray):
        rc = self.reward_cfg
        self.cmds[:] = actions
        before = self.world.true_poses
        self.world.step(self.cmds)
        poses = self.world.true_poses
        scans = preprocess_scans(self.world.scans, self.policy.max_range)
        self.history[:, :-1] = self.history[:, 1:]
        self.history[:, -1] = scans
        collided = np.zeros(self.n, dtype=bool)
        hit = [""] * self.n
        by_robot = [False] * self.n
        for c in self.world.collisions:
            collided[c["robot"]] = True
            hit[c["robot"]] = c["kind"]
            by_robot[c["robot"]] = c["by_robot"]
        rewards = np.zeros(self.n, dtype=np.float32)
        if rc.proximity_penalty > 0:
            clearance = scans.min(axis=1) * self.policy.max_range - self.settings.robot.radius
            rewards -= rc.proximity_penalty * np.maximum(0.0, rc.proximity_clearance - clearance)
        dones = np.zeros(self.n, dtype=bool)
        infos = []
        for i in range(self.n):
            ep = self.episodes[i]
            ep.steps += 1
            ep.dist_travelled += math.hypot(poses[i, 0] - before[i, 0], poses[i, 1] - before[i, 1])
            d = ep.nav.distance(poses[i, 0], poses[i, 1])
            if not math.isfinite(d):
                d = ep.prev_dist
            r = float(rewards[i]) + rc.progress * (ep.prev_dist - d)
            ep.prev_dist = d
            w = abs(actions[i, 1])
            if w > rc.turn_threshold:
                r -= rc.turn_penalty * w
            outcome = None
            if collided[i]:
                r += rc.collision
                outcome = "collision"
            elif math.hypot(poses[i, 0] - ep.goal[0], poses[i, 1] - ep.goal[1]) < rc.arrive_radius:
                r += rc.arrival
                outcome = "success"
            elif ep.steps >= self.stage.max_steps:
                outcome = "timeout"
            ep.ret += r
            rewards[i] = r
            if outcome:
                dones[i] = True
                infos.append({"robot": i, "outcome": outcome, "steps": ep.steps, "return": ep.ret,
                              "speed": ep.dist_travelled / (ep.steps * self.dt), "hit": hit[i],
                              "by_robot": by_robot[i]})
                self._reset_robot(i)
        return self._observe(), rewards, dones, infos
