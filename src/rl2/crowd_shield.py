"""A crowd-prediction shield under the RL actor (ROS-free): the actor's command stands
unless, rolled forward among the people the lidar shows, it would touch someone.

Each control cycle the scan goes to a PeopleTracker (rl2/people_tracker.h: scan points the
static map does not explain, grouped into bodies, tracked for their velocity). The actor's
command, held for `horizon` seconds, is rolled forward with a CrowdPredictor
(rl2/crowd_prediction.h): the tracked people within `people_radius` walk on as they were
walking and react to the robot and to each other with the crowd's social force. If its
least predicted gap is above `margin`, the command goes out unchanged; otherwise the shield
takes, among v_samples x w_samples commands reachable within `window` seconds, the one the
privileged reference planner would take (rl2.oracle_planner.rank_rollouts: no predicted
contact first, then progress toward the sub-goal plus clearance), but with what the robot
sees instead of the simulator's state. It sees only what the lidar sees (occluded people
are not there, tracks coast `coast` seconds) and assumes the people's intent is their
current heading.

    shield = CrowdShield(grid, CrowdShieldSettings())
    v, w, why = shield.filter(obs, subgoal, v, w)   # why: "" when the actor's command stands
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Tuple

import numpy as np

from rl2 import _core
from rl2.oracle_planner import OracleSettings, candidate_commands, rank_rollouts


@dataclass
class CrowdShieldSettings:
    horizon: float = 1.0          # [s] how far commands are rolled forward (in World dt steps)
    margin: float = 0.0           # [m] the actor's command stands while its least predicted gap exceeds this
    people_radius: float = 6.0    # [m] tracked people farther than this take no part
    ranking: OracleSettings = field(default_factory=lambda: OracleSettings(v_samples=5, w_samples=7))
                                  # candidate set and ranking of the replacement (window, limits, weights)

    def validate(self) -> None:
        for name in ("horizon", "people_radius"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"crowd shield: {name} must be positive, got {v!r}")
        if not (math.isfinite(self.margin) and self.margin >= 0):
            raise ValueError(f"crowd shield: margin must be >= 0, got {self.margin!r}")


class CrowdShield:
    def __init__(self, grid: "_core.OccupancyGrid", settings: CrowdShieldSettings = None,
                 world: "_core.WorldSettings" = None, tracker: "_core.PeopleTrackerSettings" = None):
        self.s = settings or CrowdShieldSettings()
        self.s.validate()
        self.world = world or _core.WorldSettings()  # the crowd model and robot kinematics assumed
        self.tracker = _core.PeopleTracker(grid, tracker or _core.PeopleTrackerSettings())
        self.predictor = _core.CrowdPredictor(grid, self.world)
        self.steps = max(1, int(round(self.s.horizon / self.world.dt)))
        self.vetoes = 0               # cycles in which the actor's command was replaced
        self.cycles = 0

    def reset(self) -> None:
        self.tracker.reset()

    def people(self, t: float, pose) -> np.ndarray:
        """[P, 5] tracked people (x, y, vx, vy, radius) within people_radius of pose, at time t."""
        p = self.tracker.people(t).reshape(-1, 5)
        return p[np.hypot(p[:, 0] - pose[0], p[:, 1] - pose[1]) < self.s.people_radius]

    def filter(self, obs, subgoal, v_cmd: float, w_cmd: float) -> Tuple[float, float, str]:
        """obs: rl2.navigator.Observation (pose, velocity, scan, its angles, time)."""
        lid = self.world.lidar
        pose = np.asarray(obs.pose, dtype=float)
        self.tracker.update(float(obs.time), pose, np.asarray(obs.scan, dtype=np.float32), float(obs.angle_min),
                            float(obs.angle_increment), lid.range_min, lid.range_max)
        self.cycles += 1
        v0, w0 = float(obs.velocity[0]), float(obs.velocity[1])
        cmds = np.vstack([[v_cmd, w_cmd], candidate_commands(self.s.ranking, v0, w0)])
        seq = np.repeat(cmds[:, None, :], self.steps, axis=1)
        clear, poses = self.predictor.predict(pose, v0, w0, self.people(float(obs.time), pose), seq)
        if clear[0].min() > self.s.margin:
            return v_cmd, w_cmd, ""
        self.vetoes += 1
        score, _ = rank_rollouts(self.s.ranking, pose, subgoal, clear, poses[:, -1, 0], poses[:, -1, 1])
        best = int(np.argmax(score))
        return (float(cmds[best, 0]), float(cmds[best, 1]),
                f"crowd shield: predicted gap {clear[0].min():.2f} m within {self.s.horizon:g} s")
