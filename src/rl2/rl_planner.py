"""The RL local planner at run time: the trained actor drives toward the sub-goal, the
critic scores candidate goals. Inference runs in the C++ core (rl2._core.PolicyNetwork: the
same layers and weights as the torch model, one observation per call, ~2.5x faster than
torch there); torch is only used to load the checkpoint and for stochastic actions. Used in-process (the benchmark and the evaluation plug
`RlLocalPlanner` into rl2.navigator.Navigator) and by the `local_planner` ROS node.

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
from rl2.observation import goal_in_robot_frame, preprocess_scans, scan_problem
from rl2.policy import ActorCritic, load
from rl2.final_approach import FinalApproach, FinalApproachSettings
from rl2.safety_shield import SafetyShield

_PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_MODEL = os.path.join(_PACKAGE_DIR, "models", "ppo", "model.pt")


def inference_network(model: ActorCritic) -> "_core.PolicyNetwork":
    """The model's actor and critic as the C++ core's inference network (weights copied)."""
    s = _core.PolicyNetworkSettings()
    for name in ("beams", "frames", "v_max", "w_max", "goal_scale", "goal_clip"):
        setattr(s, name, getattr(model.cfg, name))
    weights = {k: v.detach().cpu().float().numpy() for k, v in model.state_dict().items()
               if k.startswith(("actor.", "critic."))}
    return _core.PolicyNetwork(s, weights)


class RlPolicy:
    """One robot's actor-critic with its scan history (the last `frames` scans)."""

    def __init__(self, model: ActorCritic, deterministic: bool = True, shield: Optional[SafetyShield] = None,
                 final_approach: bool = True):
        self.model = model.eval()
        self.cfg = model.cfg
        # goals closer than 1.5 m (the end of the path) are driven onto geometrically: rl2.final_approach
        self.final_approach = FinalApproach(FinalApproachSettings(w_max=model.cfg.w_max)) if final_approach else None
        self.net = inference_network(self.model)  # a copy: changes to model's weights later are not seen
        self.deterministic = deterministic
        self.shield = shield          # None: the actor's command goes out as is
        self.shield_note = ""         # why the shield changed the last command ("" if it did not)
        self.frames: Optional[np.ndarray] = None  # [frames, beams] in [0, 1]
        self.ranges: Optional[np.ndarray] = None  # the latest scan [m] in the training layout
        n = self.cfg.beams
        self._angles = -math.pi + (2 * math.pi / n) * np.arange(n)  # the training lidar layout

    @classmethod
    def from_file(cls, path: str = DEFAULT_MODEL, deterministic: bool = True,
                  shield: Optional[SafetyShield] = None, final_approach: bool = True) -> "RlPolicy":
        return cls(load(path), deterministic, shield, final_approach)

    def reset(self) -> None:
        self.frames = None
        self.ranges = None

    def push_scan(self, ranges: np.ndarray, angle_min: float = -math.pi,
                  angle_increment: float = 2 * math.pi / 360) -> None:
        """Adds one scan (REP 117 ranges). Scans with another beam count or start angle are
        resampled to the training layout (nearest beam by angle); angles the scan does
        not cover read as max range."""
        r = np.asarray(ranges, dtype=np.float32).ravel()
        bad = scan_problem(r, angle_min, angle_increment)
        if bad:
            # REP 117: NaN is an invalid reading; a scan made mostly of them says nothing
            # about the space around the robot (and must not read as free space)
            raise ValueError(f"bad scan: {bad}")
        n = self.cfg.beams
        if r.size != n or abs(angle_min + math.pi) > 1e-3 or abs(angle_increment - 2 * math.pi / n) > 1e-5:
            idx = np.round(((self._angles - angle_min) / angle_increment)) % round(2 * math.pi / abs(angle_increment))
            idx = idx.astype(np.int64)
            covered = (idx >= 0) & (idx < r.size)
            out = np.full(n, np.inf, dtype=np.float32)
            out[covered] = r[idx[covered]]
            r = out
        self.ranges = r
        scan = preprocess_scans(r, self.cfg.max_range)
        if self.frames is None:
            self.frames = np.repeat(scan[None, :], self.cfg.frames, axis=0)
        else:
            self.frames = np.concatenate([self.frames[1:], scan[None, :]], axis=0)

    def _require_scan(self) -> None:
        if self.frames is None:
            raise RuntimeError("no scan yet: call push_scan first")

    @staticmethod
    def _velocity(vel: Sequence[float]) -> np.ndarray:
        v = np.asarray(vel, dtype=np.float32).reshape(2)
        if not np.all(np.isfinite(v)):
            raise ValueError(f"velocity {vel} is not finite")
        return v

    def _inputs(self, vel: Sequence[float]):
        """The observation as torch tensors ([1, frames, beams], [1, 2])."""
        self._require_scan()
        return torch.from_numpy(self.frames[None].copy()), torch.from_numpy(self._velocity(vel)[None])

    def act(self, goal_xy: Sequence[float], vel: Sequence[float]) -> Tuple[float, float]:
        """Goal in the robot frame [m] and the measured (v, w) -> command (v, w): the actor's
        mean (or a sample), through the final-approach rule and the shield when they are on."""
        g = np.asarray(goal_xy, dtype=np.float32).reshape(1, 2)
        if not np.all(np.isfinite(g)):
            raise ValueError(f"goal {goal_xy} is not finite")
        if self.deterministic:
            # the mean action alone (already inside the limits): no sampling, no critic pass
            self._require_scan()
            cmd_v, cmd_w = self.net.actor_mean(self.frames, g[0], self._velocity(vel))
        else:
            scans, v = self._inputs(vel)
            with torch.no_grad():
                a, _, _, _ = self.model.act(scans, torch.from_numpy(g), v, deterministic=False)
            cmd_v, cmd_w = float(a[0, 0]), float(a[0, 1])
        if self.final_approach is not None:
            cmd_v, cmd_w = self.final_approach.filter(cmd_v, cmd_w, g[0])
        if self.shield is not None:
            cmd_v, cmd_w, self.shield_note = self.shield.filter(cmd_v, cmd_w, float(vel[0]), self.ranges, self._angles)
        return cmd_v, cmd_w

    def score_goals(self, goals_xy: np.ndarray, vel: Sequence[float]) -> np.ndarray:
        """[K, 2] candidate goals in the robot frame [m] -> [K] critic values (higher: the
        robot is more likely to get there soon from what it sees now)."""
        g = np.asarray(goals_xy, dtype=np.float32).reshape(-1, 2)
        if not np.all(np.isfinite(g)):
            raise ValueError("candidate goals must be finite")
        if len(g) == 0:
            return np.zeros(0, dtype=np.float32)
        self._require_scan()
        return self.net.critic_values(self.frames, g, self._velocity(vel))


class RlLocalPlanner:
    """rl2.navigator.LocalPlanner over RlPolicy: the sub-goal (map frame) goes to the actor
    in the robot frame of the navigator's pose estimate."""
    name = "rl"

    def __init__(self, policy: RlPolicy):
        self.policy = policy

    def reset(self, path: np.ndarray) -> None:
        pass  # the scan history carries over re-plans

    def compute(self, obs, subgoal, costmap) -> Tuple[float, float, str]:
        self.policy.push_scan(obs.scan, obs.angle_min, obs.angle_increment)
        goal = goal_in_robot_frame(np.asarray(obs.pose, dtype=float), np.asarray(subgoal, dtype=float))[0]
        v, w = self.policy.act(goal, obs.velocity)
        return v, w, ""
