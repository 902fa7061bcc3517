"""Drawing of map_server-format maps from geometric primitives (ROS-free).

A `MapCanvas` is an image in map_server conventions: pixel value 254 = free, 0 =
occupied, 205 = unknown; image row 0 is the top of the map. Shapes are given in metres
in the map frame (origin at the lower-left corner of the image).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

FREE = 254
OCCUPIED = 0
UNKNOWN = 205


@dataclass
class MapCanvas:
    """A width_m x height_m map at `resolution` metres per pixel, filled with `fill`."""

    width_m: float
    height_m: float
    resolution: float = 0.05
    fill: int = UNKNOWN

    def __post_init__(self) -> None:
        if self.resolution <= 0 or self.width_m <= 0 or self.height_m <= 0:
            raise ValueError("MapCanvas: sizes and resolution must be positive")
        self.cols = int(round(self.width_m / self.resolution))
        self.rows = int(round(self.height_m / self.resolution))
        self.image = np.full((self.rows, self.cols), self.fill, dtype=np.uint8)

    def _span(self, lo: float, hi: float, n: int) -> slice:
        a = int(np.floor(min(lo, hi) / self.resolution + 1e-9))
        b = int(np.ceil(max(lo, hi) / self.resolution - 1e-9))
        return slice(max(0, a), min(n, b))

    def rect(self, x0: float, y0: float, x1: float, y1: float, value: int = OCCUPIED) -> None:
        """Fills the axis-aligned rectangle [x0, x1] x [y0, y1] (metres)."""
        cs = self._span(x0, x1, self.cols)
        ys = self._span(y0, y1, self.rows)
        # image rows run top-down: y in [y0, y1] -> rows [rows - y1/res, rows - y0/res)
        rs = slice(self.rows - ys.stop, self.rows - ys.start)
        self.image[rs, cs] = value

    def circle(self, cx: float, cy: float, r: float, value: int = OCCUPIED) -> None:
        """Fills a disc of radius r centred at (cx, cy) (metres)."""
        xs = (np.arange(self.cols) + 0.5) * self.resolution
        ys = (self.rows - np.arange(self.rows) - 0.5) * self.resolution
        mask = (xs[None, :] - cx) ** 2 + (ys[:, None] - cy) ** 2 <= r * r
        self.image[mask] = value

    def walls_around(self, x0: float, y0: float, x1: float, y1: float, t: float = 0.3) -> None:
        """Free interior [x0, x1] x [y0, y1] enclosed by walls of thickness t outside it."""
        self.rect(x0 - t, y0 - t, x1 + t, y1 + t, OCCUPIED)
        self.rect(x0, y0, x1, y1, FREE)

    def save(self, yaml_path: str, occupied_thresh: float = 0.65, free_thresh: float = 0.196) -> None:
        """Writes <name>.pgm (binary P5) and the map_server YAML beside it."""
        base = os.path.splitext(yaml_path)[0]
        pgm_path = base + ".pgm"
        with open(pgm_path, "wb") as f:
            f.write(b"P5\n%d %d\n255\n" % (self.cols, self.rows))
            f.write(np.ascontiguousarray(self.image).tobytes())
        with open(yaml_path, "w") as f:
            f.write(
                f"image: {os.path.basename(pgm_path)}\n"
                f"resolution: {self.resolution}\n"
                "origin: [0.0, 0.0, 0.0]\n"
                "negate: 0\n"
                f"occupied_thresh: {occupied_thresh}\n"
                f"free_thresh: {free_thresh}\n"
                "mode: trinary\n"
            )
