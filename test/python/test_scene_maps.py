"""The committed scene maps are exactly what scripts/generate_maps produces, and have
the sizes the evaluation needs."""

import filecmp
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO
from rl2 import _core


@pytest.mark.parametrize("scene", ["corridor", "supermarket", "airport"])
def test_committed_maps_are_regenerated_identically(scene, tmp_path):
    subprocess.run([sys.executable, os.path.join(REPO, "scripts", "generate_maps"), "--out", str(tmp_path), scene],
                   check=True, capture_output=True)
    for ext in (".yaml", ".pgm"):
        assert filecmp.cmp(tmp_path / (scene + ext), os.path.join(REPO, "maps", scene + ext), shallow=False), \
            f"maps/{scene}{ext} is stale: run scripts/generate_maps"


@pytest.mark.parametrize("scene,min_w,min_h", [("corridor", 60, 4), ("supermarket", 40, 30), ("airport", 60, 40)])
def test_free_space_extent(scene, min_w, min_h):
    g = _core.load_map(os.path.join(REPO, "maps", scene + ".yaml"))
    assert g.resolution == pytest.approx(0.05)
    known = np.argwhere(g.data != -1)  # the building: walls and everything inside them
    extent = (known.max(axis=0) - known.min(axis=0) + 1) * g.resolution - 2 * 0.3  # minus outer walls
    assert extent[1] >= min_w - 0.1 and extent[0] >= min_h - 0.1, extent
    assert g.count(100) > 0
