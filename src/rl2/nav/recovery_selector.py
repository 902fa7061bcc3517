"""(RL)^2's recovery-point selector (ROS-free): every control step in recovery,

    k* = argmax_k ( w_rl * v_rl_k + w_cp * v_cp_k + w_d * v_d_k )

with v_cp_k the point's preference weight (corners share, sums to 1), v_d_k =
-|goal - p_k| / sum_j |goal - p_j| (sums to -1) and v_rl_k the critic's value of the
current observation with p_k as the goal. The critic's raw values are returns (tens of
reward units, possibly negative), not shares, so they are normalized across the
candidates the same way as the other two terms: shifted to start at zero and divided by
their sum ("share", the default: v_rl in [0, 1], summing to 1). "minmax" scales to
[0, 1] instead (the best candidate gets 1: the critic dominates), "none" uses raw values.
Defaults w_rl 0.5, w_cp 0.2, w_d 1.0 are the paper's Table I.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

NORMALIZATIONS = ("share", "minmax", "none")


@dataclass
class SelectorSettings:
    w_rl: float = 0.5              # weight of the critic's reachability term
    w_cp: float = 0.2              # weight of the corner-share (feature richness) term
    w_d: float = 1.0               # weight of the distance-to-goal term
    normalization: str = "share"   # critic values across candidates: share | minmax | none
    switch_margin: float = 0.1     # keep the current point unless the best beats it by this share of the score spread

    def validate(self) -> None:
        for name in ("w_rl", "w_cp", "w_d"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"recovery selector: {name} must be finite and >= 0, got {v!r}")
        if not (isinstance(self.switch_margin, (int, float)) and 0 <= self.switch_margin <= 1):
            raise ValueError(f"recovery selector: switch_margin must be in [0, 1], got {self.switch_margin!r}")
        if self.normalization not in NORMALIZATIONS:
            raise ValueError(f"recovery selector: normalization must be one of {NORMALIZATIONS}, got {self.normalization!r}")


def normalize_critic(values: np.ndarray, how: str) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if how == "none" or len(v) == 0:
        return v.copy()
    shifted = v - v.min()
    if how == "minmax":
        span = shifted.max()
        return shifted / span if span > 0 else np.zeros_like(v)
    total = shifted.sum()
    return shifted / total if total > 0 else np.full_like(v, 1.0 / len(v))


def distance_term(points: np.ndarray, goal: Tuple[float, float]) -> np.ndarray:
    d = np.linalg.norm(np.asarray(points, dtype=float) - np.asarray(goal, dtype=float), axis=1)
    total = d.sum()
    return -d / total if total > 0 else np.zeros_like(d)


@dataclass
class Selection:
    index: int               # k*
    scores: np.ndarray       # [K] the fused score of each candidate
    v_rl: np.ndarray         # [K] normalized critic term
    v_cp: np.ndarray         # [K]
    v_d: np.ndarray          # [K]


def select(critic_values: np.ndarray, weights: np.ndarray, points: np.ndarray, goal: Tuple[float, float],
           s: Optional[SelectorSettings] = None, current: Optional[int] = None) -> Selection:
    """Fuses the three terms for K candidates and picks the best (ties: the lowest index).
    With `current` (the point chosen last time) the choice only moves when the best beats
    it by switch_margin x (max - min score): no flapping between near-equal points."""
    s = s or SelectorSettings()
    s.validate()
    cv, w, p = np.asarray(critic_values, float).ravel(), np.asarray(weights, float).ravel(), np.asarray(points, float)
    if len(cv) == 0:
        raise ValueError("recovery selector: no candidate recovery points")
    if not (len(cv) == len(w) == len(p)) or p.shape[1:] != (2,):
        raise ValueError(f"recovery selector: {len(cv)} critic values, {len(w)} weights and points of shape {p.shape}")
    if not (np.all(np.isfinite(cv)) and np.all(np.isfinite(w)) and np.all(np.isfinite(p)) and all(map(math.isfinite, goal))):
        raise ValueError("recovery selector: critic values, weights, points and goal must be finite")
    v_rl = normalize_critic(cv, s.normalization)
    v_d = distance_term(p, goal)
    scores = s.w_rl * v_rl + s.w_cp * w + s.w_d * v_d
    best = int(np.argmax(scores))
    if current is not None and 0 <= current < len(scores) and best != current:
        if scores[best] - scores[current] <= s.switch_margin * float(scores.max() - scores.min()):
            best = current
    return Selection(best, scores, v_rl, w, v_d)


class RecoveryTargetSelector:
    """The navigator's `recovery_target` for recovery rl2: candidate points + weights, and
    a critic scorer `score(goals_in_robot_frame [K, 2], velocity) -> [K]` (e.g.
    rl2.learn.rl_policy.RlPolicy.score_goals, or the LocalPlanner nodelet's ~score_goals service, the same C++ planner).
    `last` keeps the latest Selection (for publishing the scores)."""

    def __init__(self, points: np.ndarray, weights: np.ndarray, score, settings: Optional[SelectorSettings] = None):
        self.points = np.asarray(points, dtype=float).reshape(-1, 2)
        self.weights = np.asarray(weights, dtype=float).ravel()
        if len(self.points) == 0 or len(self.points) != len(self.weights):
            raise ValueError(f"recovery selector: {len(self.points)} points and {len(self.weights)} weights")
        self.score = score
        self.settings = settings or SelectorSettings()
        self.settings.validate()
        self.last: Optional[Selection] = None

    def __call__(self, obs, goal: Tuple[float, float]) -> Tuple[float, float]:
        x, y, yaw = obs.pose
        c, s = math.cos(yaw), math.sin(yaw)
        d = self.points - (x, y)
        in_robot = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)
        values = np.asarray(self.score(in_robot, obs.velocity), dtype=float)
        self.last = select(values, self.weights, self.points, goal, self.settings,
                           current=None if self.last is None else self.last.index)
        p = self.points[self.last.index]
        return float(p[0]), float(p[1])
