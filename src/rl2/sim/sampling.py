"""Sampling of free positions (robot starts, goals) with clearance and separation."""

from __future__ import annotations

import math
from typing import Callable, List, Optional, Tuple

import numpy as np


def sample_points(distance_field, draw: Callable[[], Tuple[float, float]], n: int, clearance: float,
                  separation: float, avoid: Optional[np.ndarray] = None, tries: int = 5000) -> np.ndarray:
    """Up to n points from draw() at least `clearance` [m] from obstacles (distance field)
    and `separation` [m] from each other and from `avoid` ([M, 2]). Returns [k, 2], k <= n:
    the caller decides whether fewer is an error."""
    out: List[Tuple[float, float]] = []
    others = [] if avoid is None else [tuple(p) for p in np.atleast_2d(avoid)[:, :2]]
    for _ in range(tries):
        if len(out) == n:
            break
        x, y = draw()
        if distance_field.at(np.array([[x, y]]))[0] < clearance:
            continue
        if any(math.hypot(x - a, y - b) < separation for a, b in out + others):
            continue
        out.append((x, y))
    return np.asarray(out).reshape(-1, 2)
