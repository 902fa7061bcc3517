"""Episode metrics with the paper's definitions (Table I thresholds), and their statistics.

- lost: the localization error is above 3.0 m for all of 10 s;
- frozen: the forward speed is below 0.2 m/s for all of 10 s;
- success: the navigator believes it arrived and the true position is within R_ARRIVE 0.5 m;
both are "a condition held for a whole window", judged at the simulator's samples
(HeldFor). Wilson score intervals for the rates; the circumstances of a contact with a
person (tools/studies/collision_report).
"""

from __future__ import annotations

import math
from typing import Dict, Iterable, Optional, Sequence, Tuple


R_ARRIVE = 0.5  # [m] success: the true position this close to the goal (the paper's r_arrive)


class HeldFor:
    """True once a condition has held at every sample for `duration` seconds: a stretch
    starts at its first sample with the condition and any sample without it ends it. With
    samples dt apart, a stretch of n samples spans (n - 1)·dt, so 10 s at 10 Hz needs 101
    consecutive samples; a 9.9 s excursion is not enough."""

    def __init__(self, duration: float):
        if not (math.isfinite(duration) and duration >= 0):
            raise ValueError(f"HeldFor: duration must be finite and >= 0, got {duration!r}")
        self.duration = duration
        self.since: Optional[float] = None

    def update(self, t: float, condition: bool) -> bool:
        if not condition:
            self.since = None
            return False
        if self.since is None:
            self.since = t
        # a hair of slack so 10.0 s of 0.1 s steps summed in floating point still counts
        return t - self.since >= self.duration - 1e-6

    def reset(self) -> None:
        self.since = None


def wilson(successes: int, n: int, z: float = 1.96) -> Tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % for z = 1.96); (nan, nan) for n = 0."""
    if n < 0 or successes < 0 or successes > n:
        raise ValueError(f"wilson: need 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return (float("nan"), float("nan"))
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # exact at the ends (rounding can leave centre - half a hair above 0 for 0 of n), and
    # never excluding p itself
    lo = 0.0 if successes == 0 else min(p, max(0.0, centre - half))
    hi = 1.0 if successes == n else max(p, min(1.0, centre + half))
    return (lo, hi)


def contact_circumstances(robot_pose: Sequence[float], robot_v: float, person: Sequence[float],
                          others: Iterable[Sequence[float]]) -> Dict[str, object]:
    """Where a person the robot touched came from, seen in the control cycle before the
    contact. robot_pose (x, y, yaw) [m, rad], robot_v its forward speed [m/s], person
    (x, y, vx, vy) [m, m/s], others: the other people's (x, y). Returns bearing [deg] of
    the person in the robot frame and its sector (front |b| < 45, back |b| > 135, else
    side), closing speed [m/s] (> 0: the gap shrinks), the person's own speed, and how many
    others stand within 1 m of the person (pressed by the crowd or not)."""
    x, y, yaw = (float(v) for v in robot_pose[:3])
    px, py, pvx, pvy = (float(v) for v in person[:4])
    if not all(math.isfinite(v) for v in (x, y, yaw, robot_v, px, py, pvx, pvy)):
        raise ValueError("contact_circumstances: poses and velocities must be finite")
    dx, dy = px - x, py - y
    d = math.hypot(dx, dy)
    bearing = (math.degrees(math.atan2(dy, dx) - yaw) + 180.0) % 360.0 - 180.0
    sector = "front" if abs(bearing) < 45.0 else "back" if abs(bearing) > 135.0 else "side"
    rvx, rvy = robot_v * math.cos(yaw), robot_v * math.sin(yaw)
    closing = 0.0 if d < 1e-9 else -((pvx - rvx) * dx + (pvy - rvy) * dy) / d
    crowd = sum(1 for o in others if math.hypot(float(o[0]) - px, float(o[1]) - py) < 1.0)
    return {"bearing": bearing, "sector": sector, "closing": closing, "person_speed": math.hypot(pvx, pvy),
            "crowd": crowd}
