"""The RL actor's last metre and a half (ROS-free): a geometric rule for goals close by.

Sub-goals are normally 3 m ahead on the path (the navigator's subgoal_lookahead), which is
what the actor was trained on. Only the end of the path (the goal, or a recovery point)
comes closer, and there the trained actor has a blind spot: a goal beside or behind it at
under a metre (after passing it 0.5-1 m aside) makes it creep forward at ~0.05 m/s without
turning - "frozen" 0.6-1 m from the goal in an empty supermarket (4 of 10 episodes with 0
pedestrians, `python -m rl2.bench --methods rl --scenarios supermarket --pedestrians 0
--episodes 10`), or orbiting it until the stuck recovery turns the robot around.

Within `radius` of the goal (robot frame):
- a goal more than `turn_bearing` off the heading: turn in place toward it at
  `turn_rate` (no forward motion: driving on would only carry the robot past it);
- otherwise the actor's speed is kept (it still slows for what it sees), capped so that
  the goal lies on an arc the robot can turn (v <= w_max * R with R = d^2 / (2 |y|), the
  circle through the robot tangent to its heading and through the goal), and the turn
  rate is that arc's (w = v * 2 y / d^2): the robot drives onto the goal instead of past it.

    fa = FinalApproach(FinalApproachSettings(w_max=1.0))
    v, w = fa.filter(v_actor, w_actor, goal_xy_in_robot_frame)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Tuple


@dataclass
class FinalApproachSettings:
    radius: float = 1.5         # [m] the rule acts on goals closer than this (half the 3 m sub-goal lookahead)
    turn_bearing: float = 1.0   # [rad] goals further off the heading are turned to in place
    turn_rate: float = 1.0      # [rad/s] rate of that turn
    w_max: float = 1.0          # [rad/s] the robot's turn-rate limit (the actor's)
    arc_margin: float = 0.8     # the speed cap uses this fraction of w_max (room for the actor's noise)

    def validate(self) -> None:
        for name in ("radius", "turn_bearing", "turn_rate", "w_max"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"final approach: {name} must be positive, got {v!r}")
        if not 0 < self.arc_margin <= 1:
            raise ValueError(f"final approach: arc_margin must be in (0, 1], got {self.arc_margin!r}")
        if self.turn_rate > self.w_max:
            raise ValueError(f"final approach: turn_rate {self.turn_rate} exceeds w_max {self.w_max}")


class FinalApproach:
    def __init__(self, settings: FinalApproachSettings = None):
        self.s = settings or FinalApproachSettings()
        self.s.validate()

    def filter(self, v: float, w: float, goal_xy: Sequence[float]) -> Tuple[float, float]:
        """The actor's (v, w) and the goal in the robot frame [m] -> the command (v, w)."""
        gx, gy = float(goal_xy[0]), float(goal_xy[1])
        d2 = gx * gx + gy * gy
        if not d2 < self.s.radius ** 2:
            return v, w
        bearing = math.atan2(gy, gx)
        if abs(bearing) > self.s.turn_bearing:
            return 0.0, math.copysign(self.s.turn_rate, bearing)
        if d2 < 1e-12:
            return v, w
        curvature = 2.0 * gy / d2  # [1/m] of the arc through the goal
        v = max(0.0, v)
        if abs(curvature) > 1e-9:
            v = min(v, self.s.arc_margin * self.s.w_max / abs(curvature))
        return v, v * curvature
