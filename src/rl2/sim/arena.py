"""The generated training room ("arena" stages of rl2.learn.crowd_env, and the evaluation's
open_crossing task): a square room with random boxes."""

from __future__ import annotations

import numpy as np

from rl2 import _core
from rl2.sim.map_drawing import FREE, OCCUPIED, MapCanvas


def make_arena(size: float, boxes: int, rng: np.random.Generator) -> "_core.OccupancyGrid":
    """A square room with random boxes, as an OccupancyGrid (0.05 m cells)."""
    c = MapCanvas(size + 1.0, size + 1.0, fill=OCCUPIED)
    c.rect(0.5, 0.5, size + 0.5, size + 0.5, FREE)
    for _ in range(boxes):
        w, h = rng.uniform(0.4, 1.6, size=2)
        x, y = rng.uniform(2.0, size - 1.0, size=2)
        c.rect(x, y, x + w, y + h, OCCUPIED)
    data = np.where(c.image[::-1] == OCCUPIED, 100, 0).astype(np.int8)
    return _core.OccupancyGrid(np.ascontiguousarray(data), c.resolution, (0.0, 0.0, 0.0))
