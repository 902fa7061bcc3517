"""A privileged reference planner for judging how hard a scene is, not a navigation method.

`OraclePlanner` sees what no robot can: every pedestrian's true position and velocity,
read from the in-process World (`attach_world`). Each control cycle it rolls candidate
commands forward (constant v, w for `horizon` seconds, the people at their current
velocities), ranks those that would touch a person or a wall within the horizon below all
others (a later contact above an earlier one), and among the rest picks the one that makes
the most progress toward the sub-goal plus `clearance_weight` times its least clearance
(counted up to `margin`). It has the actor's
limits (0 <= v <= 1 m/s, |w| <= 1 rad/s, the robot's accelerations), so its success rate
in an open-flow scene (crossing, corridor, airport) is a rough ceiling for a forward-driving
planner that predicts the crowd well from its own sensors: where it collides too, the
crowd left no room. It is greedy (0.5 s lookahead toward the sub-goal, no path following),
so it stalls at shelf corners in the supermarket and says nothing about that scene.
With `world_model` it does not assume constant velocities: each candidate is rolled on a
copy of the World's own crowd (`World.predict_clearance`), people reacting to the robot as
they will, so its collisions are ones that no constant command over the horizon avoids.
Evaluation only (`scripts/evaluate_planner --planners oracle`); ROS never runs it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from rl2 import _core
from rl2.nav.typed_setting import typed


@dataclass
class OracleSettings:
    horizon: float = 0.5          # [s] how far candidates are rolled forward
    step: float = 0.1             # [s] rollout time step
    window: float = 0.3           # [s] dynamic window: commands reachable in this time
    v_samples: int = 7
    w_samples: int = 11
    max_v: float = 1.0            # [m/s] the actor's limits
    max_w: float = 1.0            # [rad/s]
    acc_v: float = 1.0            # [m/s^2] the simulated robot's
    acc_w: float = 3.0            # [rad/s^2]
    margin: float = 0.5           # [m] clearance below this is penalized
    clearance_weight: float = 4.0  # score per metre of clearance (up to margin)
    sensing_range: float = 6.0    # [m] people farther than this are ignored
    predict: bool = True          # roll people forward at their velocities (False: as standing)
    world_model: bool = False     # roll each candidate on a copy of the World's crowd, which reacts to
                                  # the robot (World.predict_clearance; step must be the World's dt)
    people_radius: float = 6.0    # [m] world_model: only people this close take part (0: everybody)


def ranking(s: OracleSettings) -> "_core.ShieldRanking":
    """The candidate window and ranking weights of `s` for the core's candidate_commands and
    rank_rollouts (the crowd shield's, rl2/crowd_shield.h)."""
    r = _core.ShieldRanking()
    for name in ("window", "v_samples", "w_samples", "max_v", "max_w", "acc_v", "acc_w", "clearance_weight"):
        setattr(r, name, getattr(s, name))
    r.clearance_margin = s.margin
    r.shallow_contact_first = False  # same-step contacts tie, as when the oracle's reference figures were measured
    return r


def candidate_commands(s: OracleSettings, v0: float, w0: float) -> np.ndarray:
    """[v_samples * w_samples, 2] commands reachable from (v0, w0) within s.window seconds."""
    return _core.candidate_commands(ranking(s), float(v0), float(w0))


def rank_rollouts(s: OracleSettings, pose, subgoal, clear: np.ndarray, ex: np.ndarray, ey: np.ndarray):
    """Scores rollouts (clearance [C, K], end points [C]): progress toward the sub-goal plus
    s.clearance_weight x the least clearance (up to s.margin) for those that touch nothing;
    those that do rank below all of them, a later contact above an earlier one. Returns
    (score [C], least clearance [C])."""
    score = _core.rank_rollouts(ranking(s), tuple(float(c) for c in pose[:3]), (float(subgoal[0]), float(subgoal[1])),
                                clear, ex, ey)
    return score, clear.min(axis=1)


class OraclePlanner:
    """rl2.nav.navigator.LocalPlanner with perfect knowledge of the crowd (see the module doc)."""
    name = "oracle"

    def __init__(self, settings: Optional[OracleSettings] = None):
        self.s = settings or OracleSettings()
        self.world = None
        self.radius = _core.DiffDriveSettings().radius  # [m] the robot's

    def attach_world(self, world) -> None:
        self.world = world
        self.radius = world.settings.robot.radius

    def reset(self, path: np.ndarray) -> None:
        pass

    def candidates(self, v0: float, w0: float) -> np.ndarray:
        return candidate_commands(self.s, v0, w0)

    def compute(self, obs, subgoal, costmap) -> Tuple[float, float, str]:
        cmds = self.candidates(float(obs.velocity[0]), float(obs.velocity[1]))
        score, _ = self.evaluate(obs, subgoal, cmds)
        best = int(np.argmax(score))
        return float(cmds[best, 0]), float(cmds[best, 1]), ""

    def evaluate(self, obs, subgoal, cmds: np.ndarray):
        """Scores [C, 2] commands; returns (score [C], the least clearance along each rollout [C])."""
        if self.world is None:
            raise RuntimeError("OraclePlanner needs attach_world(world) before compute()")
        s = self.s
        k = max(1, int(round(s.horizon / s.step)))
        # clearance [C, K] along each rollout and where each ends ([C] x, y)
        clear, ex, ey = self._rollout_world(cmds, k) if s.world_model else self._rollout_constant(obs, cmds, k)
        return rank_rollouts(s, obs.pose, subgoal, clear, ex, ey)

    def _rollout_constant(self, obs, cmds: np.ndarray, k: int):
        """Constant (v, w) arcs, the people at constant velocity (or standing, predict=False)."""
        s = self.s
        x, y, th = obs.pose
        t = s.step * np.arange(1, k + 1)                       # [K]
        v, w = cmds[:, :1], cmds[:, 1:]                        # [C, 1]
        ang = th + w * t                                       # [C, K]
        straight = np.abs(w) < 1e-6
        ws = np.where(straight, 1.0, w)
        rx = np.where(straight, x + v * t * math.cos(th), x + v / ws * (np.sin(ang) - math.sin(th)))
        ry = np.where(straight, y + v * t * math.sin(th), y - v / ws * (np.cos(ang) - math.cos(th)))
        # clearance to walls along each rollout, then to the people within sensing range
        clear = self.world.distance_field.at(np.stack([rx.ravel(), ry.ravel()], axis=1)).reshape(rx.shape) - self.radius
        peds = np.asarray(self.world.pedestrians, dtype=float).reshape(-1, 7)
        p = peds[np.hypot(peds[:, 0] - x, peds[:, 1] - y) < s.sensing_range]
        if len(p):
            vel = p[:, 2:4] if s.predict else np.zeros_like(p[:, 2:4])
            px = p[:, 0][None, None, :] + vel[:, 0][None, None, :] * t[None, :, None]   # [1, K, P]
            py = p[:, 1][None, None, :] + vel[:, 1][None, None, :] * t[None, :, None]
            d = np.hypot(rx[:, :, None] - px, ry[:, :, None] - py) - p[:, 4][None, None, :] - self.radius
            clear = np.minimum(clear, d.min(axis=2))
        return clear, rx[:, -1], ry[:, -1]

    def _rollout_world(self, cmds: np.ndarray, k: int):
        """The World's own crowd model in the loop: the robot's true state, its acceleration
        limits, and people who react to it step by step."""
        s = self.s
        if abs(s.step - self.world.settings.dt) > 1e-9:
            raise ValueError(f"world_model needs step == the World's dt ({self.world.settings.dt} s), got {s.step}")
        seq = np.repeat(np.asarray(cmds, dtype=float)[:, None, :], k, axis=1)
        clear, poses = self.world.predict_clearance(0, seq, s.people_radius)
        return clear, poses[:, -1, 0], poses[:, -1, 1]


def world_model_settings(**overrides) -> OracleSettings:
    """The world-model oracle's settings: 1 s ahead, 5 x 7 commands, the people within 6 m (as
    evaluated and as a DAgger teacher), with `overrides` (OracleSettings fields). Raises ValueError
    for an unknown field or a bad value."""
    s = OracleSettings(horizon=1.0, v_samples=5, w_samples=7, people_radius=6.0, world_model=True)
    for name, value in overrides.items():
        if name not in OracleSettings.__dataclass_fields__:
            raise ValueError(f"unknown oracle settings ['{name}'] (known: {', '.join(OracleSettings.__dataclass_fields__)})")
        setattr(s, name, typed(f"oracle setting {name}", value, getattr(s, name)))
    if not (s.horizon >= s.step > 0 and math.isfinite(s.horizon)):
        raise ValueError(f"oracle setting horizon must be >= step = {s.step} s, got {s.horizon}")
    if not s.world_model:
        raise ValueError("the world-model oracle keeps world_model true")
    ranking(s).validate()  # windows, samples, limits and weights
    return s


def world_model_oracle(settings: Optional[OracleSettings] = None) -> OraclePlanner:
    """The oracle with the World's crowd model in the loop (world_model_settings() by default)."""
    return OraclePlanner(settings or world_model_settings())


TEACHERS = {"oracle": OraclePlanner, "oracle-world": world_model_oracle}


class VetoedActor:
    """A privileged reference for the actor: its command stands unless, rolled ahead over the
    oracle's horizon (1 s unless set) on a copy of the World's crowd (world_model_oracle's
    rollout; with recorded people, their recorded future), it would touch someone; then the
    world-model oracle's choice goes out. What the actor could reach with a perfect prediction
    of the crowd (rl2.nav.crowd_shield is the same rule with what the lidar shows).
    Evaluation only (`scripts/evaluate_planner --planners rl-vetoed`)."""
    name = "rl-vetoed"

    def __init__(self, actor, oracle: Optional[OraclePlanner] = None):
        self.actor = actor        # an rl2.nav.rl_planner.RlLocalPlanner
        self.oracle = oracle or world_model_oracle()
        self.vetoes = 0

    def attach_world(self, world) -> None:
        self.oracle.attach_world(world)

    def set_map(self, grid) -> None:
        self.actor.set_map(grid)

    def reset(self, path: np.ndarray) -> None:
        self.actor.reset(path)

    def compute(self, obs, subgoal, costmap) -> Tuple[float, float, str]:
        v, w, why = self.actor.compute(obs, subgoal, costmap)
        cmds = np.vstack([[v, w], self.oracle.candidates(float(obs.velocity[0]), float(obs.velocity[1]))])
        score, least = self.oracle.evaluate(obs, subgoal, cmds)
        if least[0] > 0.0:
            return v, w, why
        self.vetoes += 1
        best = int(np.argmax(score))
        return float(cmds[best, 0]), float(cmds[best, 1]), "vetoed: the World's crowd model predicts contact"
