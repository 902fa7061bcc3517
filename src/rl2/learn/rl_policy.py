"""The RL actor-critic of one robot (RlPolicy): rl2._core.RlPlanner (scan history, the
network - the same layers and weights as the torch model, one observation per call -, the
final-approach rule, critic scores) plus, when the torch model is at hand, stochastic actions;
torch only loads .pt checkpoints and samples. rl2.nav.rl_planner.RlLocalPlanner runs it through
the controller's filters.

    from rl2.learn.rl_policy import RlPolicy
    pol = RlPolicy.from_file("models/ppo/model.pt")
    values = pol.score_goals(goals_in_robot_frame_xy, (v_now, w_now))  # the critic, same scans
"""

from __future__ import annotations

import math
import os
from typing import Optional, Sequence, Tuple

import numpy as np
import torch

from rl2 import _core
from rl2.learn.policy import ActorCritic, load
from rl2.learn.rollout_policy import network_settings, network_weights
from rl2.nav.observation import PolicyConfig

_PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
DEFAULT_MODEL = os.path.join(_PACKAGE_DIR, "models", "ppo", "model.pt")


class RlPolicy:
    """One robot's RL actor-critic: rl2._core.RlPlanner (scan history, the actor's mean command,
    the final-approach rule, critic scores) plus, when the torch model is at hand, stochastic
    actions. `from_file` takes a torch checkpoint (.pt) or its safetensors export
    (.safetensors, no torch needed: deterministic only). `act` is the actor alone (and its
    final-approach rule); RlLocalPlanner runs it through the controller's filters."""

    def __init__(self, model: Optional[ActorCritic], deterministic: bool = True, final_approach: bool = True,
                 planner: Optional["_core.RlPlanner"] = None):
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

    @classmethod
    def from_file(cls, path: str = DEFAULT_MODEL, deterministic: bool = True,
                  final_approach: bool = True) -> "RlPolicy":
        if path.endswith(".safetensors"):
            return cls(None, deterministic, final_approach, planner=_core.RlPlanner.from_file(path, final_approach))
        return cls(load(path), deterministic, final_approach)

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
        """Goal in the robot frame [m] and the measured (v, w) -> the actor's command (v, w):
        its mean (or a sample) through the final-approach rule when it is on."""
        gx, gy = (float(c) for c in np.asarray(goal_xy, dtype=float).reshape(2))
        v_now, w_now = (float(c) for c in np.asarray(vel, dtype=float).reshape(2))
        if not (math.isfinite(gx) and math.isfinite(gy)):
            raise ValueError(f"goal {goal_xy} is not finite")
        if not (math.isfinite(v_now) and math.isfinite(w_now)):
            raise ValueError(f"velocity {vel} is not finite")
        if not self.planner.has_scan:
            raise RuntimeError("no scan yet: call push_scan first")
        if self.deterministic:
            return self.planner.act(gx, gy, v_now, w_now)
        cmd_v, cmd_w = self.sample(gx, gy, (v_now, w_now))
        if self._final is not None:
            cmd_v, cmd_w = self._final.filter(cmd_v, cmd_w, float(np.float32(gx)), float(np.float32(gy)))
        return cmd_v, cmd_w

    def sample(self, gx: float, gy: float, vel: Sequence[float]) -> Tuple[float, float]:
        """A stochastic action of the torch actor (no final-approach rule) for the latest scans."""
        scans, v = self._inputs(vel)
        with torch.no_grad():
            a, _, _, _ = self.model.act(scans, torch.tensor([[gx, gy]], dtype=torch.float32), v, deterministic=False)
        return float(a[0, 0]), float(a[0, 1])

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
