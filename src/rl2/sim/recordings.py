"""Recorded pedestrians (ETH / UCY): the shared data's `ethucy/<scene>.txt` files read into dense
tracks. Each file has one row per person and annotated frame, `frame ped_id x y` (tab- or
space-separated, metres, the scene's own world frame), the common "raw" layout of the sgan /
Trajectron++ copies. Annotation is at 2.5 Hz: one annotation step is FRAME_DT seconds in the
standard protocol.

The data is not the project's to redistribute: it is read from `$RL2_DATA/ethucy` (default
../shared/data/ethucy, rl2.shared_data), never copied into the repository.
"""

import math
import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from rl2 import shared_data

FRAME_DT = 0.4  # [s] one annotation step (2.5 Hz), the 8-observed / 12-predicted protocol's
SCENES = ("biwi_eth", "biwi_hotel", "crowds_zara01", "crowds_zara03", "students001", "uni_examples")
PLAUSIBLE_WALKING = 2.0  # [m/s] a scene whose median moving speed is above this has a suspect time step


def scene_path(scene: str) -> str:
    """The file of a scene name (SCENES) in the shared data, or `scene` itself when it is a path."""
    if os.sep in scene or scene.endswith(".txt"):
        return scene
    return shared_data.path("ethucy", scene + ".txt")


@dataclass
class Recording:
    """One recording on its annotation steps: positions[k, i] = (x, y) [m] of person ids[i] at
    step k (frame first_frame + k * frame_step), NaN where that person is not annotated."""
    name: str
    path: str
    first_frame: int
    frame_step: int
    ids: np.ndarray            # [N] the file's person ids
    positions: np.ndarray      # [F, N, 2]
    dt: float = FRAME_DT       # [s] per annotation step
    gaps: int = 0              # annotated tracks with a missing step in between (kept as NaN)
    notes: List[str] = field(default_factory=list)

    @property
    def steps(self) -> int:
        return self.positions.shape[0]

    def present(self, k: int) -> np.ndarray:
        """Indices of the people annotated at step k."""
        return np.flatnonzero(np.isfinite(self.positions[k, :, 0]))

    def extent(self):
        """(x_min, y_min, x_max, y_max) [m] of every annotated position."""
        p = self.positions.reshape(-1, 2)
        p = p[np.isfinite(p[:, 0])]
        return float(p[:, 0].min()), float(p[:, 1].min()), float(p[:, 0].max()), float(p[:, 1].max())

    def step_speeds(self) -> np.ndarray:
        """[m/s] every person's speed between consecutive annotated steps (dt apart)."""
        d = np.diff(self.positions, axis=0)
        s = np.hypot(d[..., 0], d[..., 1]) / self.dt
        return s[np.isfinite(s)]

    def median_moving_speed(self, moving: float = 0.2) -> float:
        """[m/s] median speed of the steps faster than `moving` (the timing check)."""
        s = self.step_speeds()
        s = s[s > moving]
        return float(np.median(s)) if len(s) else float("nan")


@dataclass
class Spacing:
    """How close a recording's people come, the scale check beside the timing one: nearest-neighbour
    distances [m] over every annotated step, and the distances between walking pairs (both moving
    faster than `moving` m/s with velocities within `together` of each other's speed, closer than
    `near` m: people walking side by side)."""
    nearest_p1: float
    nearest_p5: float
    nearest_p50: float
    pairs: int
    pair_p10: float
    pair_p50: float


def spacing(rec: Recording, moving: float = 0.5, together: float = 0.3, near: float = 2.0) -> Spacing:
    """The Spacing of `rec` (velocities from consecutive steps, rec.dt apart; the pair test scales
    with the speeds, so a wrong dt changes which pairs count but not their distances)."""
    nearest, pair = [], []
    for k in range(rec.steps - 1):
        both = np.flatnonzero(np.isfinite(rec.positions[k, :, 0]) & np.isfinite(rec.positions[k + 1, :, 0]))
        if len(both) < 2:
            continue
        x = rec.positions[k, both]
        v = (rec.positions[k + 1, both] - x) / rec.dt
        d = np.hypot(x[:, None, 0] - x[None, :, 0], x[:, None, 1] - x[None, :, 1])
        np.fill_diagonal(d, np.inf)
        nearest.extend(d.min(axis=1))
        speed = np.hypot(v[:, 0], v[:, 1])
        dv = np.hypot(v[:, None, 0] - v[None, :, 0], v[:, None, 1] - v[None, :, 1])
        walking = (speed[:, None] > moving) & (speed[None, :] > moving)
        close = (d < near) & (dv < together * np.maximum(speed[:, None], speed[None, :]))
        pair.extend(d[np.triu(walking & close, 1)])
    nearest, pair = np.asarray(nearest), np.asarray(pair)
    q = (lambda a, p: float(np.percentile(a, p)) if len(a) else float("nan"))
    return Spacing(q(nearest, 1), q(nearest, 5), q(nearest, 50), len(pair), q(pair, 10), q(pair, 50))


def load(scene: str, dt: Optional[float] = None) -> Recording:
    """Reads a scene (a SCENES name or a file path) into a Recording. dt [s] per annotation step
    (default FRAME_DT). Raises FileNotFoundError naming the path when it is absent and
    ValueError naming the file and the row for malformed content (not 4 columns, not finite,
    frames that are not on one step, a person twice in a frame)."""
    path = scene_path(scene)
    if not os.path.exists(path):
        raise FileNotFoundError(f"recording {scene}: no file {path} (the shared data: $RL2_DATA/ethucy, "
                                f"default {shared_data.path('ethucy')})")
    rows = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            parts = line.split()
            if not parts or parts[0].startswith("#"):
                continue
            if len(parts) != 4:
                raise ValueError(f"{path}:{n}: expected 4 columns (frame ped_id x y), got {len(parts)}")
            try:
                vals = [float(p) for p in parts]
            except ValueError:
                raise ValueError(f"{path}:{n}: not a number in {line.strip()!r}") from None
            if not all(math.isfinite(v) for v in vals):
                raise ValueError(f"{path}:{n}: not finite: {line.strip()!r}")
            rows.append(vals)
    if not rows:
        raise ValueError(f"{path}: no rows")
    a = np.array(rows)
    frames = a[:, 0]
    if np.any(frames != np.round(frames)):
        raise ValueError(f"{path}: frame numbers must be integers")
    frames = frames.astype(np.int64)
    uniq = np.unique(frames)
    step = int(np.gcd.reduce(np.diff(uniq))) if len(uniq) > 1 else 1
    if step <= 0:
        raise ValueError(f"{path}: frame numbers must increase")
    ids, col = np.unique(a[:, 1].astype(np.int64), return_inverse=True)
    k = (frames - uniq[0]) // step
    if len(np.unique(k * len(ids) + col)) != len(k):
        raise ValueError(f"{path}: a person is annotated twice in one frame")
    pos = np.full((int(k.max()) + 1, len(ids), 2), np.nan)
    pos[k, col] = a[:, 2:4]
    # a person whose annotated steps are not consecutive: the missing ones stay NaN
    gaps = 0
    for i in range(len(ids)):
        ks = np.flatnonzero(np.isfinite(pos[:, i, 0]))
        gaps += int(len(ks) and ks[-1] - ks[0] + 1 != len(ks))
    rec = Recording(os.path.splitext(os.path.basename(path))[0], path, int(uniq[0]), step, ids, pos,
                    dt if dt is not None else FRAME_DT, gaps)
    if not (rec.dt > 0 and math.isfinite(rec.dt)):
        raise ValueError(f"recording {rec.name}: dt must be positive, got {rec.dt}")
    speed = rec.median_moving_speed()
    if speed > PLAUSIBLE_WALKING:
        rec.notes.append(f"{rec.name}: median moving speed {speed:.2f} m/s at {rec.dt:g} s per annotation step "
                         f"(walking is 1.1-1.5 m/s): the step's duration or the scale is suspect")
    return rec


def available(scenes=SCENES) -> Dict[str, str]:
    """{scene: path} of the scenes whose files exist."""
    return {s: scene_path(s) for s in scenes if os.path.exists(scene_path(s))}
