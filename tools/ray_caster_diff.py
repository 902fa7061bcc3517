#!/usr/bin/env python3
"""Scans of the scene maps from fixed poses, to compare two builds of the ray caster.

    python3 tools/ray_caster_diff.py --out a.npz          (with one build of rl2._core)
    python3 tools/ray_caster_diff.py --out b.npz          (with another)
    python3 tools/ray_caster_diff.py --compare a.npz b.npz

Poses per scene: random free ones at random headings, the same at heading 0 (beams along
the grid axes), and ones on cell corners; 360 beams, 10 m, at every SIMD level the CPU
has. --compare prints, per pose kind, how many ranges differ and by how much.
"""

import argparse
import sys

import numpy as np

KINDS = ("random", "heading0", "corner")


def cast(n_per_kind):
    from rl2 import _core
    from rl2.sim.scenario import load_scenario
    out = {}
    levels = [lv for lv in ("scalar", "avx2", "avx512") if _core.set_simd_level(lv) == lv]
    for scene in ("corridor", "supermarket", "airport"):
        grid = _core.load_map(load_scenario(scene).map_yaml)
        rng = np.random.default_rng(7)
        free = np.argwhere(grid.data == 0)
        cells = free[rng.integers(0, len(free), n_per_kind)][:, ::-1].astype(np.int32)
        xy = grid.cell_to_world(cells) + rng.uniform(-0.025, 0.025, (n_per_kind, 2))
        poses = {"random": np.c_[xy, rng.uniform(-np.pi, np.pi, n_per_kind)],
                 "heading0": np.c_[xy, np.zeros(n_per_kind)],
                 "corner": np.c_[grid.cell_to_world(cells) - grid.resolution / 2, rng.uniform(-np.pi, np.pi, n_per_kind)]}
        for lv in levels:
            _core.set_simd_level(lv)
            rc = _core.RayCaster(grid, 10.0)
            for kind in KINDS:
                out[f"{scene}/{lv}/{kind}"] = rc.cast_scans(poses[kind], 360, -np.pi, 2 * np.pi / 360)
    _core.set_simd_level("auto")
    return out


def compare(a_path, b_path):
    a, b = np.load(a_path), np.load(b_path)
    common = sorted(set(a.files) & set(b.files))
    if not common:
        sys.exit("no common scans")
    for kind in KINDS:
        keys = [k for k in common if k.endswith("/" + kind)]
        x = np.concatenate([a[k].ravel() for k in keys])
        y = np.concatenate([b[k].ravel() for k in keys])
        both = np.isfinite(x) & np.isfinite(y)
        diff = np.zeros_like(x)
        diff[both] = np.abs(x[both] - y[both])
        differ = (diff > 0) | (np.isfinite(x) != np.isfinite(y))
        print(f"{kind:9s} {x.size:10d} ranges, {int(differ.sum()):7d} differ, max |d| {diff.max():.3g} m, "
              f"{int((diff > 1e-4).sum())} by > 0.1 mm, {int((np.isfinite(x) != np.isfinite(y)).sum())} hit / no-hit")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", help="write this build's scans here (npz)")
    ap.add_argument("--poses", type=int, default=20000, help="poses per kind and scene")
    ap.add_argument("--compare", nargs=2, metavar=("A", "B"))
    args = ap.parse_args()
    if args.compare:
        compare(*args.compare)
    elif args.out:
        np.savez_compressed(args.out, **cast(args.poses))
    else:
        ap.error("--out or --compare")


if __name__ == "__main__":
    main()
