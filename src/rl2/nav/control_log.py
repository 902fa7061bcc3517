"""Reads a controller log (rl2/control_log.h: the LocalPlanner nodelet's ~record_inputs) and
replays it through rl2._core.Controller: what the nodelet's controller was given and what it
answered, so that the in-process controller can be checked against the ROS one.

    records = read("inputs.txt")
    answers = replay(records, controller, grid)   # [(recorded (v, w), replayed (v, w))] per "C" line
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from rl2 import _core

_FIELDS = 17  # t, pose (3), lidar (3), v, w, goal (2), latency, angle_min, angle_increment, range_min, range_max, n


@dataclass
class Record:
    kind: str                  # "O" observed, "C" observed and commanded, "M" map set
    t: float = 0.0
    pose: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    lidar: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    v: float = 0.0
    w: float = 0.0
    goal: Tuple[float, float] = (0.0, 0.0)
    latency: float = 0.0
    angle_min: float = 0.0
    angle_increment: float = 0.0
    range_min: float = 0.0
    range_max: float = float("inf")
    ranges: Optional[np.ndarray] = None
    command: Optional[Tuple[float, float]] = None
    localization_doubtful: bool = False  # "C" lines: the navigator drove on a doubted pose


def _parse(line: str) -> Optional[Record]:
    parts = line.split()
    if not parts or parts[0] not in ("O", "C", "M"):
        raise ValueError(f"not a controller log line: {line[:40]!r}")
    if parts[0] == "M":
        return Record("M")
    x = [float.fromhex(p) for p in parts[1:_FIELDS]]
    if len(parts) < _FIELDS + 1:
        return None
    n = int(parts[_FIELDS])
    tail = parts[_FIELDS + 1:]
    want = n + (3 if parts[0] == "C" else 0)  # "C": the command and the doubt flag
    if len(tail) != want:
        return None  # a line cut short (the log of a node still running)
    ranges = np.array([float.fromhex(p) for p in tail[:n]], dtype=np.float32)
    cmd = (float.fromhex(tail[n]), float.fromhex(tail[n + 1])) if parts[0] == "C" else None
    doubtful = parts[0] == "C" and tail[n + 2] == "1"
    return Record(parts[0], x[0], tuple(x[1:4]), tuple(x[4:7]), x[7], x[8], (x[9], x[10]), x[11], x[12], x[13],
                  x[14], x[15], ranges, cmd, doubtful)


def read(path: str) -> List[Record]:
    """Every complete line of the log (a cut last line is left out); ValueError naming the file
    for a file that is not a controller log."""
    out = []
    with open(path) as f:
        for i, line in enumerate(f, 1):
            if not line.endswith("\n"):
                break
            try:
                r = _parse(line)
            except ValueError as e:
                raise ValueError(f"{path}:{i}: {e}") from None
            if r is not None:
                out.append(r)
    return out


def replay(records: List[Record], controller: "_core.Controller", grid: "_core.OccupancyGrid") -> List[tuple]:
    """The records through `controller` (the map set where the log says it was): for each "C"
    record, (the recorded command, the replayed one)."""
    out = []
    for r in records:
        if r.kind == "M":
            controller.set_map(grid)
            continue
        scan = (r.ranges, r.angle_min, r.angle_increment, r.range_min, r.range_max)
        if r.kind == "O":
            controller.observe(r.t, r.pose, r.v, r.w, *scan, lidar=r.lidar, latency=r.latency)
        else:
            o = controller.compute(r.t, r.pose, r.v, r.w, r.goal, *scan, lidar=r.lidar, latency=r.latency,
                                   localization_doubtful=r.localization_doubtful)
            out.append((r.command, (o.v, o.w)))
    return out
