"""Episode metrics with the paper's definitions (Table I thresholds), and their statistics.

- lost: the localization error is above 3.0 m for all of 10 s;
- frozen: the forward speed is below 0.2 m/s for all of 10 s;
both are "a condition held for a whole window", judged at the simulator's samples
(HeldFor). Wilson score intervals for the rates.
"""

from __future__ import annotations

import math
from typing import Optional, Tuple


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
