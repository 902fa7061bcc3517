"""The RL local planner at run time: the trained actor drives toward the sub-goal, the
critic scores candidate goals. The work is done by the C++ core's rl2._core.RlPlanner - scan
history, the network (the same layers and weights as the torch model, one observation per
call, ~2.5x faster than torch there) and the final-approach rule for goals close by - the
class the LocalPlanner nodelet runs in ROS; torch only loads .pt checkpoints and samples
stochastic actions. Used in-process by the benchmark and the evaluation, which plug
`RlLocalPlanner` into rl2.navigator.Navigator.

    from rl2.rl_planner import RlPolicy
    pol = RlPolicy.from_file("models/ppo/model.pt")
    pol.push_scan(ranges, angle_min, angle_increment)       # every scan (10 Hz)
    v, w = pol.act(goal_in_robot_frame_xy, (v_now, w_now))
    values = pol.score_goals(goals_in_robot_frame_xy, (v_now, w_now))
"""

from __future__ import annotations

import math
import os
from typing import Optional, Sequence, Tuple

import numpy as np
import torch

from rl2 import _core
from rl2.observation import PolicyConfig, goal_in_robot_frame
from rl2.policy import ActorCritic, load
from rl2.rollout_policy import network_settings, network_weights
from rl2.crowd_shield import CrowdShield, CrowdShieldSettings
from rl2.safety_shield import SafetyShield

_PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_MODEL = os.path.join(_PACKAGE_DIR, "models", "ppo", "model.pt")


class RlPolicy:
    """One robot's RL planner: rl2._core.RlPlanner (scan history, the actor's mean command,
    the final-approach rule, critic scores) plus, when the torch model is at hand, stochastic
    actions, and the optional safety shield. `from_file` takes a torch checkpoint (.pt) or
    its safetensors export (.safetensors, no torch needed: deterministic only)."""

    def __init__(self, model: Optional[ActorCritic], deterministic: bool = True, shield: Optional[SafetyShield] = None,
                 final_approach: bool = True, planner: Optional["_core.RlPlanner"] = None):
        if model is None and planner is None:
            raise ValueError("RlPolicy needs a torch model or a core planner")
        self.model = model.eval() if model is not None else None
        if planner is None:
            s = _core.RlPlannerSettings()
            s.network = network_settings(model.cfg)
            s.max_range = model.cfg.max_range
            s.frame_stride = model.cfg.frame_stride
            s.final_approach = final_approach
            planner = _core.RlPlanner(s, network_weights(model))  # a copy: later changes to model's weights are not seen
        self.planner = planner
        ns = planner.settings.network
        self.cfg = model.cfg if model is not None else PolicyConfig(
            beams=ns.beams, frames=ns.frames, frame_stride=planner.settings.frame_stride,
            max_range=planner.settings.max_range, v_max=ns.v_max, w_max=ns.w_max,
            goal_scale=ns.goal_scale, goal_clip=ns.goal_clip)
        if not deterministic and self.model is None:
            raise ValueError("stochastic actions need the torch checkpoint (.pt), not its safetensors export")
        self.deterministic = deterministic
        # the rule applied after a sampled action (the C++ planner applies it to the mean itself)
        self._final = _core.FinalApproach(planner.settings.final) if planner.settings.final_approach else None
        self.shield = shield          # None: the actor's command goes out as is
        self.shield_note = ""         # why the shield changed the last command ("" if it did not)
        n = self.cfg.beams
        self._angles = -math.pi + (2 * math.pi / n) * np.arange(n)  # the training lidar layout

    @classmethod
    def from_file(cls, path: str = DEFAULT_MODEL, deterministic: bool = True,
                  shield: Optional[SafetyShield] = None, final_approach: bool = True) -> "RlPolicy":
        if path.endswith(".safetensors"):
            return cls(None, deterministic, shield, final_approach, planner=_core.RlPlanner.from_file(path, final_approach))
        return cls(load(path), deterministic, shield, final_approach)

    @property
    def frames(self) -> Optional[np.ndarray]:
        """[frames, beams] the network's input in [0, 1] (None before the first scan)."""
        return self.planner.frames if self.planner.has_scan else None

    @property
    def ranges(self) -> Optional[np.ndarray]:
        """The latest scan [m] in the training layout (None before the first scan)."""
        return self.planner.ranges if self.planner.has_scan else None

    def reset(self) -> None:
        self.planner.reset()

    def push_scan(self, ranges: np.ndarray, angle_min: float = -math.pi,
                  angle_increment: float = 2 * math.pi / 360) -> None:
        """Adds one scan (REP 117 ranges). Scans with another beam count or start angle are
        resampled to the training layout (nearest beam by angle); angles the scan does
        not cover read as max range. ValueError("bad scan: ...") for an unusable one
        (rl2._core.scan_problem: no readings, bad angles, mostly NaN)."""
        self.planner.push_scan(np.asarray(ranges, dtype=np.float32).ravel(), float(angle_min), float(angle_increment))

    def _inputs(self, vel: Sequence[float]):
        """The observation as torch tensors ([1, frames, beams], [1, 2])."""
        if not self.planner.has_scan:
            raise RuntimeError("no scan yet: call push_scan first")
        v = np.asarray(vel, dtype=np.float32).reshape(1, 2)
        return torch.from_numpy(self.frames[None].copy()), torch.from_numpy(v)

    def act(self, goal_xy: Sequence[float], vel: Sequence[float]) -> Tuple[float, float]:
        """Goal in the robot frame [m] and the measured (v, w) -> command (v, w): the actor's
        mean (or a sample), through the final-approach rule and the shield when they are on."""
        gx, gy = (float(c) for c in np.asarray(goal_xy, dtype=float).reshape(2))
        v_now, w_now = (float(c) for c in np.asarray(vel, dtype=float).reshape(2))
        if not (math.isfinite(gx) and math.isfinite(gy)):
            raise ValueError(f"goal {goal_xy} is not finite")
        if not (math.isfinite(v_now) and math.isfinite(w_now)):
            raise ValueError(f"velocity {vel} is not finite")
        if not self.planner.has_scan:
            raise RuntimeError("no scan yet: call push_scan first")
        if self.deterministic:
            cmd_v, cmd_w = self.planner.act(gx, gy, v_now, w_now)
        else:
            scans, v = self._inputs((v_now, w_now))
            with torch.no_grad():
                a, _, _, _ = self.model.act(scans, torch.tensor([[gx, gy]], dtype=torch.float32), v, deterministic=False)
            cmd_v, cmd_w = float(a[0, 0]), float(a[0, 1])
            if self._final is not None:
                cmd_v, cmd_w = self._final.filter(cmd_v, cmd_w, float(np.float32(gx)), float(np.float32(gy)))
        if self.shield is not None:
            cmd_v, cmd_w, self.shield_note = self.shield.filter(cmd_v, cmd_w, v_now, self.ranges, self._angles)
        return cmd_v, cmd_w

    def score_goals(self, goals_xy: np.ndarray, vel: Sequence[float]) -> np.ndarray:
        """[K, 2] candidate goals in the robot frame [m] -> [K] critic values (higher: the
        robot is more likely to get there soon from what it sees now)."""
        g = np.asarray(goals_xy, dtype=np.float32).reshape(-1, 2)
        if not np.all(np.isfinite(g)):
            raise ValueError("candidate goals must be finite")
        if len(g) == 0:
            return np.zeros(0, dtype=np.float32)
        v_now, w_now = (float(c) for c in np.asarray(vel, dtype=float).reshape(2))
        if not (math.isfinite(v_now) and math.isfinite(w_now)):
            raise ValueError(f"velocity {vel} is not finite")
        if not self.planner.has_scan:
            raise RuntimeError("no scan yet: call push_scan first")
        return self.planner.score_goals(g, v_now, w_now)


class RlLocalPlanner:
    """rl2.navigator.LocalPlanner over RlPolicy: the sub-goal (map frame) goes to the actor
    in the robot frame of the navigator's pose estimate. With `static_guard` (the default)
    the actor's command is checked against the static map at that pose
    (rl2/static_guard.h: it must be able to stop short of every mapped wall and pillar;
    `guard_settings`, default StaticGuardSettings()) once the navigator hands over its map
    (set_map). With `crowd_shield` (rl2.crowd_shield; off by default) the actor's command is
    first checked against the people the lidar shows, rolled forward 1 s with the crowd model,
    and replaced when it would touch someone."""
    name = "rl"

    def __init__(self, policy: RlPolicy, static_guard: bool = True,
                 guard_settings: Optional["_core.StaticGuardSettings"] = None,
                 crowd_shield: Optional[CrowdShieldSettings] = None):
        self.policy = policy
        self.guard_settings = (guard_settings or _core.StaticGuardSettings()) if static_guard else None
        self.guard: Optional["_core.StaticGuard"] = None
        self.guard_scale = 1.0  # speed fraction the guard kept on the last command
        self.shield_settings = crowd_shield
        self.shield: Optional[CrowdShield] = None
        self.shield_note = ""   # why the crowd shield replaced the last command ("" if it did not)
        self.routes = []        # the scene's pedestrian routes, for the crowd shield's prediction
        self.world = None       # the in-process World, for a crowd shield's privileged knowledge only

    def set_routes(self, flows) -> None:
        """The scene's pedestrian routes ([_core.Flow]), for a crowd shield with intent "routes"."""
        self.routes = list(flows)
        if self.shield is not None:
            self.shield.set_routes(self.routes)

    def attach_world(self, world) -> None:
        """The in-process World, for a crowd shield whose knowledge is privileged ("true...")."""
        self.world = world
        if self.shield is not None:
            self.shield.attach_world(world)

    def set_map(self, grid: "_core.OccupancyGrid") -> None:
        """The static map (the navigator's); builds the guard's distance field."""
        if self.guard_settings is not None:
            self.guard = _core.StaticGuard(grid, self.guard_settings)
        if self.shield_settings is not None:
            self.shield = CrowdShield(grid, self.shield_settings,
                                      actor_limits=(self.policy.cfg.v_max, self.policy.cfg.w_max))
            self.shield.set_routes(self.routes)
            if self.world is not None:
                self.shield.attach_world(self.world)

    def reset(self, path: np.ndarray) -> None:
        pass  # the scan history carries over re-plans

    def compute(self, obs, subgoal, costmap) -> Tuple[float, float, str]:
        self.policy.push_scan(obs.scan, obs.angle_min, obs.angle_increment)
        goal = goal_in_robot_frame(np.asarray(obs.pose, dtype=float), np.asarray(subgoal, dtype=float))[0]
        v, w = self.policy.act(goal, obs.velocity)
        if self.shield is not None:
            v, w, self.shield_note = self.shield.filter(obs, subgoal, v, w)
        if self.guard is not None:
            v, w, self.guard_scale = self.guard.filter(tuple(obs.pose), float(obs.velocity[0]), v, w)
        return v, w, ""
