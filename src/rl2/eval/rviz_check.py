"""Checks an rviz screenshot (config/rviz/nav.rviz colours) for a blank view and for the
displays it must show, by counting pixels of each display's colour in the 3D view.

    python3 -m rl2.eval.rviz_check shot.png [--require map,pedestrians,plan,scan]

Colours (nav.rviz): the map's free space is light grey, pedestrians orange cylinders,
the global plan cyan, the scan yellow, the particles red, the chosen recovery point
magenta. Shading and alpha blending shift them, so each is a colour range.
"""

from __future__ import annotations

import argparse
import sys
from typing import Dict, Sequence

import numpy as np

# display -> (predicate over r, g, b int arrays, minimum pixel count)
DISPLAYS = {
    "map": (lambda r, g, b: (abs(r - g) < 8) & (abs(g - b) < 8) & (r > 150) & (r < 235), 5000),
    "pedestrians": (lambda r, g, b: (r > 180) & (g > 100) & (g < 180) & (b < 110), 40),
    "plan": (lambda r, g, b: (g > 200) & (b > 200) & (r < 170), 15),
    "scan": (lambda r, g, b: (r > 200) & (g > 200) & (b < 120), 8),
    "particles": (lambda r, g, b: (r > 200) & (g < 80) & (b < 50), 3),
    "recovery_target": (lambda r, g, b: (r > 200) & (g < 80) & (b > 200), 10),
}
DEFAULT_REQUIRED = ("map", "pedestrians", "plan", "scan")


def view_region(img: np.ndarray) -> np.ndarray:
    """The 3D view: rviz's layout puts the panels on the left (~25 % of the width) and the
    tool bar on top; the rest is the render area."""
    h, w = img.shape[:2]
    return img[int(0.07 * h):int(0.95 * h), int(0.26 * w):w]


def analyse(img: np.ndarray) -> Dict[str, int]:
    """Pixel count per display colour in the view, plus 'std' (x100) of the view's grey level."""
    if img.ndim != 3 or img.shape[2] < 3 or img.shape[0] < 100 or img.shape[1] < 100:
        raise ValueError(f"rviz_check: expected an RGB screenshot of at least 100x100, got shape {img.shape}")
    v = view_region(img[..., :3]).astype(int)
    r, g, b = v[..., 0], v[..., 1], v[..., 2]
    out = {name: int(np.count_nonzero(pred(r, g, b))) for name, (pred, _) in DISPLAYS.items()}
    out["std"] = int(100 * float(v.mean(axis=2).std()))
    return out


def check(img: np.ndarray, required: Sequence[str] = DEFAULT_REQUIRED) -> list:
    """Problems found (empty = the screenshot shows a non-blank view with every required display)."""
    unknown = [d for d in required if d not in DISPLAYS]
    if unknown:
        raise ValueError(f"rviz_check: unknown displays {unknown} (known: {', '.join(DISPLAYS)})")
    a = analyse(img)
    problems = []
    if a["std"] < 500:
        problems.append(f"the 3D view is blank (grey-level std {a['std'] / 100:.1f})")
    for d in required:
        if a[d] < DISPLAYS[d][1]:
            problems.append(f"display '{d}' not visible ({a[d]} pixels of its colour, need {DISPLAYS[d][1]})")
    return problems


def load(path: str) -> np.ndarray:
    from PIL import Image
    try:
        return np.asarray(Image.open(path).convert("RGB"))
    except (OSError, ValueError) as e:
        raise ValueError(f"rviz_check: cannot read {path}: {e}") from None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("png")
    ap.add_argument("--require", default=",".join(DEFAULT_REQUIRED))
    a = ap.parse_args(argv)
    try:
        img = load(a.png)
        problems = check(img, [d for d in a.require.split(",") if d])
    except ValueError as e:
        print(e, file=sys.stderr)
        return 2
    counts = analyse(img)
    print(f"{a.png}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    for p in problems:
        print(f"FAIL: {p}")
    print("OK" if not problems else f"{len(problems)} problem(s)")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
