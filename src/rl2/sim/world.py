"""The ROS-free crowd world in Python: a thin layer over the C++ `_core.World`.

    from rl2.sim.world import World
    w = World.from_scenario("airport", num_robots=1, seed=0)
    out = w.step([[0.5, 0.0]])     # (v [m/s], w [rad/s]) per robot
    out.scans                      # [R, 360] float32, REP 117 (+inf = nothing in range)

Everything (pedestrians, robots, odometry, lidar) advances in lockstep by `dt`
(default 0.1 s). Several robots per world see and avoid each other; many worlds can be
stepped side by side with `step_many`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Sequence

import numpy as np

from rl2 import _core
from rl2.sim.scenario import Scenario, load_scenario, sample_free_points


@dataclass
class StepResult:
    time: float                 # [s] simulated time after the step
    scans: np.ndarray           # [R, beams] float32 ranges, REP 117
    odom_poses: np.ndarray      # [R, 3] odometry pose (odom frame)
    odom_twists: np.ndarray     # [R, 2] odometry (v, w)
    true_poses: np.ndarray      # [R, 3] ground truth (map frame)
    velocities: np.ndarray      # [R, 2] true (v, w)
    collisions: List[dict]      # {robot, kind: wall|pedestrian|robot, other, x, y}


class World:
    def __init__(self, scenario: Scenario, robot_starts: np.ndarray, seed: Optional[int] = None,
                 settings: Optional["_core.WorldSettings"] = None):
        self.scenario = scenario
        self.settings = settings if settings is not None else scenario.world_settings()
        self.seed = scenario.seed if seed is None else seed
        starts = np.atleast_2d(np.asarray(robot_starts, dtype=float))
        self._w = _core.World(scenario.grid, self.settings, scenario.core_flows(), scenario.pedestrians, starts,
                              self.seed)

    @classmethod
    def from_scenario(cls, scenario, num_robots: int = 1, seed: Optional[int] = None, pedestrians: Optional[int] = None,
                      settings: Optional["_core.WorldSettings"] = None) -> "World":
        """Robots start in the scenario's start region (random free spots, seeded)."""
        sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, pedestrians=pedestrians)
        if num_robots < 1:
            raise ValueError("num_robots must be >= 1")
        seed = sc.seed if seed is None else seed
        st = settings if settings is not None else sc.world_settings()
        rng = np.random.default_rng(seed)
        xy = sample_free_points(sc, sc.start, num_robots, st.robot.radius + 0.1, 2 * st.robot.radius + 0.3, rng)
        starts = np.c_[xy, np.full(num_robots, sc.start.yaw)]
        return cls(sc, starts, seed=seed, settings=st)

    # --- stepping ---------------------------------------------------------------------
    def step(self, cmds: Sequence[Sequence[float]]) -> StepResult:
        self._w.step(np.asarray(cmds, dtype=float).reshape(self.num_robots, 2))
        return self.observe()

    def step_raw(self, cmds: np.ndarray) -> None:
        """Step without building a StepResult (fast path for training loops)."""
        self._w.step(cmds)

    def observe(self) -> StepResult:
        w = self._w
        return StepResult(w.time, w.scans, w.odom_poses, w.odom_twists, w.true_poses, w.velocities, w.collisions)

    def reset_robot(self, i: int, pose: Sequence[float]) -> None:
        self._w.reset_robot(i, np.asarray(pose, dtype=float))

    def predict_clearance(self, robot: int, cmds: np.ndarray, people_radius: float = 0.0):
        """What-if rollouts, privileged (the simulator's own crowd model; for reference
        planners and analysis): cmds [C, K, 2] (v, w) per candidate and step, each rolled on
        its own copy of the crowd, which reacts to the robot; people_radius > 0: only the
        people that close [m] take part (faster). Returns (clearance [C, K], the least gap [m]
        to people and the map in each step, <= 0 is contact; poses [C, K, 3]). The world is
        not changed."""
        return self._w.predict_clearance(robot, np.asarray(cmds, dtype=float), people_radius)

    # --- state ------------------------------------------------------------------------
    @property
    def core(self) -> "_core.World":
        return self._w

    @property
    def num_robots(self) -> int:
        return self._w.num_robots

    @property
    def time(self) -> float:
        return self._w.time

    @property
    def dt(self) -> float:
        return self.settings.dt

    @property
    def scans(self) -> np.ndarray:
        return self._w.scans

    @property
    def true_poses(self) -> np.ndarray:
        return self._w.true_poses

    @property
    def odom_poses(self) -> np.ndarray:
        return self._w.odom_poses

    @property
    def pedestrians(self) -> np.ndarray:
        """[P, 7]: x, y, vx, vy, radius, id, flow."""
        return self._w.pedestrians

    @property
    def collisions(self) -> List[dict]:
        return self._w.collisions


def step_many(worlds: Sequence[World], cmds: Sequence[np.ndarray]) -> None:
    """Steps several worlds in one C++ call (the GIL is released meanwhile)."""
    _core.step_worlds([w.core for w in worlds], [np.asarray(c, dtype=float) for c in cmds])
