"""rl2._core map loading and grid access against the plain-Python reference."""

import os

import numpy as np
import pytest

from conftest import REPO
from map_reference import expected_grid
from rl2 import _core

SCENES = ["corridor", "supermarket", "airport"]


@pytest.mark.parametrize("scene", SCENES)
def test_scene_maps_match_reference(scene):
    path = os.path.join(REPO, "maps", scene + ".yaml")
    grid = _core.load_map(path)
    meta, cells = expected_grid(path)
    assert grid.resolution == pytest.approx(meta["resolution"])
    assert grid.origin == pytest.approx(tuple(meta["origin"]))
    assert grid.data.shape == cells.shape
    np.testing.assert_array_equal(grid.data, cells)


@pytest.mark.parametrize("name", ["gradient", "gradient_negated"])
def test_graded_maps_match_reference(name):
    path = os.path.join(REPO, "test", "ros", "data", name + ".yaml")
    grid = _core.load_map(path)
    _, cells = expected_grid(path)
    np.testing.assert_array_equal(grid.data, cells)
    assert set(np.unique(grid.data)) == {-1, 0, 100}


def test_metadata():
    md = _core.load_map_metadata(os.path.join(REPO, "test", "ros", "data", "gradient_negated.yaml"))
    assert md.negate is True
    assert md.occupied_thresh == pytest.approx(0.7)
    assert md.free_thresh == pytest.approx(0.25)
    assert md.mode == _core.MapMode.TRINARY
    assert md.image_path.endswith("gradient.pgm")


def test_errors_name_file_and_problem(tmp_path):
    missing = str(tmp_path / "none.yaml")
    with pytest.raises(_core.MapLoadError, match="none.yaml.*no such file"):
        _core.load_map(missing)
    bad = tmp_path / "bad.yaml"
    bad.write_text("image: x.pgm\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\n"
                   "occupied_thresh: 0.65\nfree_thresh: 0.2\n")
    with pytest.raises(ValueError, match="bad.yaml.*resolution must be positive"):
        _core.load_map(str(bad))


def test_grid_from_numpy_and_batch_conversions():
    data = np.zeros((4, 6), dtype=np.int8)
    data[1, 2] = 100
    g = _core.OccupancyGrid(data, 0.5, (1.0, -1.0, 0.0))
    assert (g.width, g.height) == (6, 4)
    assert g.count(100) == 1
    cells = g.world_to_cell(np.array([[2.25, -0.25], [0.9, 0.0], [np.nan, 0.0]]))
    assert cells[0].tolist() == [2, 1]
    assert cells[1].tolist()[0] == -1  # left of the map
    assert not g.in_bounds(*cells[2].tolist())
    centres = g.cell_to_world(np.array([[2, 1]], dtype=np.int32))
    np.testing.assert_allclose(centres, [[2.25, -0.25]])
    view = g.data
    assert view[1, 2] == 100 and view.flags["C_CONTIGUOUS"]


def test_grid_rejects_bad_arrays():
    with pytest.raises(ValueError, match="2-D"):
        _core.OccupancyGrid(np.zeros(5, dtype=np.int8), 0.1)
    with pytest.raises(ValueError, match="resolution"):
        _core.OccupancyGrid(np.zeros((2, 2), dtype=np.int8), 0.0)
    with pytest.raises(ValueError, match="outside"):
        _core.OccupancyGrid(np.full((2, 2), 120, dtype=np.int8), 0.1)


def test_grid_from_an_occupancy_grid_message():
    # the nodes' one conversion of nav_msgs/OccupancyGrid (read by its fields: plain objects here)
    import math
    from types import SimpleNamespace as NS

    from rl2.nav.map_message import grid_from_message, yaw_of
    q = NS(x=0.0, y=0.0, z=math.sin(0.25), w=math.cos(0.25))  # yaw 0.5 rad
    assert yaw_of(q) == pytest.approx(0.5)
    info = NS(width=4, height=3, resolution=0.1, origin=NS(position=NS(x=1.0, y=-2.0), orientation=q))
    cells = [0] * 12
    cells[4 * 2 + 1] = 100  # row 2 (the top), column 1
    g = grid_from_message(NS(info=info, data=cells))
    assert (g.width, g.height) == (4, 3) and g.resolution == pytest.approx(0.1)
    assert g.origin == pytest.approx((1.0, -2.0, 0.5))
    assert np.asarray(g.data).reshape(3, 4)[2, 1] == 100
    with pytest.raises(ValueError, match="11 cells for 4 x 3"):
        grid_from_message(NS(info=info, data=cells[:11]))
