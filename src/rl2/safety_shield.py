"""A safety shield under the RL actor (ROS-free): the commanded (v, w) is kept only when
the robot can still stop along its arc short of everything the latest scan sees.

The check assumes the scan's points stand still (pedestrians move, so this is a floor,
not a guarantee) and the robot's own limits: over the next control period the speed moves
from the measured v toward the command within the acceleration limit, then the robot
brakes at that limit along the same arc. The command is unsafe when some point along that
stopping arc comes within radius + margin of a scan point *and* closer than it is now (a
point already inside the margin behind or beside the robot does not block driving away
from it). An unsafe command has its speed scaled down (the turn rate is kept) to the
largest safe fraction; when none is safe, v = 0 (brake as hard as the limits allow).

    shield = SafetyShield(ShieldSettings())
    v, w, why = shield.filter(v_cmd, w_cmd, v_now, ranges, angles)   # why: "" when unchanged
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np


@dataclass
class ShieldSettings:
    radius: float = 0.18          # [m] robot body radius (the World's DiffDriveSettings.radius)
    margin: float = 0.05          # [m] clearance kept beyond the radius
    acc_v: float = 1.0            # [m/s^2] braking (= acceleration) limit
    period: float = 0.1           # [s] control period: the command runs this long before braking
    step: float = 0.05            # [m] spacing of the checked poses along the arc
    scales: Sequence[float] = (1.0, 0.75, 0.5, 0.25)  # speed fractions tried, largest first (then 0)

    def validate(self) -> None:
        for name in ("radius", "acc_v", "period", "step"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"safety shield: {name} must be positive, got {v!r}")
        if not (math.isfinite(self.margin) and self.margin >= 0):
            raise ValueError(f"safety shield: margin must be >= 0, got {self.margin!r}")
        if not self.scales or any(not (0 < s <= 1) for s in self.scales):
            raise ValueError(f"safety shield: scales must be in (0, 1], got {self.scales!r}")


class SafetyShield:
    def __init__(self, settings: ShieldSettings = None):
        self.s = settings or ShieldSettings()
        self.s.validate()

    def _arc(self, v_cmd: float, w_cmd: float, v_now: float) -> np.ndarray:
        """[M, 2] robot positions (robot frame) along the stopping arc of this command."""
        s = self.s
        v1 = min(max(v_cmd, v_now - s.acc_v * s.period), v_now + s.acc_v * s.period)
        v1 = max(v1, 0.0)
        dist = 0.5 * (max(v_now, 0.0) + v1) * s.period + v1 * v1 / (2 * s.acc_v)
        if dist <= 1e-6:
            return np.zeros((0, 2))
        d = np.arange(1, int(math.ceil(dist / s.step)) + 1) * s.step
        d[-1] = dist
        k = w_cmd / v_cmd if v_cmd > 1e-6 else 0.0  # curvature [1/m] of the commanded arc
        if abs(k) < 1e-6:
            return np.stack([d, np.zeros_like(d)], axis=1)
        a = k * d
        return np.stack([np.sin(a) / k, (1 - np.cos(a)) / k], axis=1)

    def safe(self, v_cmd: float, w_cmd: float, v_now: float, points: np.ndarray) -> bool:
        arc = self._arc(v_cmd, w_cmd, v_now)
        if len(arc) == 0 or len(points) == 0:
            return True
        lim = self.s.radius + self.s.margin
        d0 = np.hypot(points[:, 0], points[:, 1])
        near = d0 < np.hypot(arc[-1, 0], arc[-1, 1]) + lim  # only points the arc can reach
        if not near.any():
            return True
        p = points[near]
        d = np.hypot(arc[:, None, 0] - p[None, :, 0], arc[:, None, 1] - p[None, :, 1])  # [M, N]
        return not np.any((d < lim) & (d < d0[near][None, :] - 1e-3))

    def filter(self, v_cmd: float, w_cmd: float, v_now: float, ranges: np.ndarray,
               angles: np.ndarray) -> Tuple[float, float, str]:
        """(v, w) to send and why it differs from the command ("" when it does not).
        ranges [m] (NaN / Inf / non-positive: no return) at angles [rad] in the robot frame."""
        vals = (v_cmd, w_cmd, v_now)
        if not all(math.isfinite(x) for x in vals):
            raise ValueError(f"safety shield: non-finite command or velocity {vals}")
        r = np.asarray(ranges, dtype=float).ravel()
        a = np.asarray(angles, dtype=float).ravel()
        if r.shape != a.shape:
            raise ValueError(f"safety shield: {r.size} ranges but {a.size} angles")
        if v_cmd <= 0.0:
            return v_cmd, w_cmd, ""
        ok = np.isfinite(r) & (r > 0)
        pts = np.stack([r[ok] * np.cos(a[ok]), r[ok] * np.sin(a[ok])], axis=1)
        for f in self.s.scales:
            if self.safe(f * v_cmd, w_cmd, v_now, pts):
                return (v_cmd, w_cmd, "") if f == 1.0 else (f * v_cmd, w_cmd, f"speed x{f:g}: obstacle on the stopping arc")
        return 0.0, w_cmd, "stop: no speed can stop short of the obstacle ahead"
