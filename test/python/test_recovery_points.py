"""Recovery points on synthetic maps with known corners: near the corner clusters, in
the passage-way with clearance, weights summing to 1, deterministic, cached beside the
map and recomputed when the map or the parameters change."""

import os

import numpy as np
import pytest

from rl2 import _core
from rl2.nav.recovery_points import (RecoveryPointSettings, cache_path, compute_recovery_points, load_settings,
                                     recovery_points_for_map)
from rl2.sim.map_drawing import FREE, OCCUPIED, MapCanvas


def room_with_boxes(boxes):
    """A 30 x 12 m room (walls 0.5 m) with square boxes; -> OccupancyGrid."""
    c = MapCanvas(31.0, 13.0, fill=OCCUPIED)
    c.rect(0.5, 0.5, 30.5, 12.5, FREE)
    for x, y, size in boxes:
        c.rect(x, y, x + size, y + size, OCCUPIED)
    data = np.where(c.image[::-1] == OCCUPIED, 100, 0).astype(np.int8)
    return _core.OccupancyGrid(np.ascontiguousarray(data), c.resolution, (0.0, 0.0, 0.0))


BOXES = [(6.0, 5.0, 1.5), (15.0, 5.0, 1.5), (24.0, 5.0, 1.5)]


def test_points_near_corner_clusters_in_free_space():
    grid = room_with_boxes(BOXES)
    s = RecoveryPointSettings(clusters=4, split_distance=3.0)
    rp = compute_recovery_points(grid, s)
    assert abs(rp.weights.sum() - 1.0) < 1e-12 and np.all(rp.weights > 0)
    assert rp.counts.sum() == len(rp.corners)
    df = _core.DistanceField(grid)
    assert np.all(df.at(rp.points) >= s.clearance - 1e-9)
    # every box's four corners are found, and some recovery point is within 2.5 m of each box
    for x, y, size in BOXES:
        box_corners = np.array([[x, y], [x + size, y], [x, y + size], [x + size, y + size]])
        d = np.linalg.norm(rp.corners[:, None, :] - box_corners[None], axis=2).min(axis=0)
        assert np.all(d < 0.3), d
        centre = np.array([x + size / 2, y + size / 2])
        assert np.linalg.norm(rp.points - centre, axis=1).min() < 2.5
    # refinement: no corner is farther than split_distance from its cluster's centroid
    for c in rp.corners:
        assert np.linalg.norm(rp.centroids - c, axis=1).min() <= s.split_distance + 1e-9


def test_rotated_origin_rotates_the_points():
    """A map whose origin is turned (nav_msgs allows a yaw) gives the same points, turned:
    corners and passage-way cells are placed through the origin's pose, not just shifted."""
    flat = room_with_boxes(BOXES)
    yaw, ox, oy = 0.7, 3.0, -2.0
    turned = _core.OccupancyGrid(np.asarray(flat.data), flat.resolution, (ox, oy, yaw))
    s = RecoveryPointSettings(clusters=4, split_distance=3.0)
    a, b = compute_recovery_points(flat, s), compute_recovery_points(turned, s)
    c, sn = np.cos(yaw), np.sin(yaw)
    moved = lambda p: np.stack([ox + c * p[:, 0] - sn * p[:, 1], oy + sn * p[:, 0] + c * p[:, 1]], axis=1)
    np.testing.assert_allclose(np.sort(np.linalg.norm(b.corners - [ox, oy], axis=1)),
                               np.sort(np.linalg.norm(a.corners, axis=1)), atol=1e-9)
    assert len(a.points) == len(b.points)
    d = np.linalg.norm(moved(a.points)[:, None] - b.points[None], axis=2).min(axis=1)
    assert np.all(d < 1e-6), d
    assert np.all(_core.DistanceField(turned).at(b.points) >= s.clearance - 1e-9)


def test_deterministic_and_more_corners_weigh_more():
    grid = room_with_boxes(BOXES + [(15.2, 9.0, 0.6), (16.2, 9.0, 0.6)])  # extra corners near the middle box
    a = compute_recovery_points(grid, RecoveryPointSettings(clusters=4, split_distance=3.0))
    b = compute_recovery_points(grid, RecoveryPointSettings(clusters=4, split_distance=3.0))
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.weights, b.weights)
    middle = np.argmin(np.linalg.norm(a.points - [16.0, 7.5], axis=1))
    left = np.argmin(np.linalg.norm(a.points - [6.75, 5.75], axis=1))
    assert a.weights[middle] > a.weights[left]


def test_cache_beside_the_map(tmp_path):
    import shutil
    for ext in ("yaml", "pgm"):
        shutil.copy(os.path.join(os.path.dirname(__file__), "..", "..", "maps", f"corridor.{ext}"), tmp_path)
    m = str(tmp_path / "corridor.yaml")
    s = load_settings()
    first = recovery_points_for_map(m, s)
    assert os.path.exists(cache_path(m))
    stamp = os.path.getmtime(cache_path(m))
    again = recovery_points_for_map(m, s)  # from the cache
    np.testing.assert_array_equal(first.points, again.points)
    assert os.path.getmtime(cache_path(m)) == stamp
    s2 = RecoveryPointSettings(**{**s.__dict__, "split_distance": 2.0})
    finer = recovery_points_for_map(m, s2)  # parameters changed: recomputed
    assert len(finer.points) > len(first.points)
    with open(cache_path(m)) as f:
        assert "split_distance: 2.0" in f.read()


def test_bad_parameters_and_maps():
    with pytest.raises(ValueError, match="harris_ksize"):
        RecoveryPointSettings(harris_ksize=4).validate()
    with pytest.raises(ValueError, match="unknown parameters"):
        RecoveryPointSettings.from_dict({"clusterz": 3})
    with pytest.raises(ValueError, match="clearance"):
        RecoveryPointSettings(clearance=-1.0).validate()
    empty = _core.OccupancyGrid(np.zeros((100, 100), np.int8), 0.05, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="no corners"):
        compute_recovery_points(empty)


@pytest.mark.parametrize("name", ["corridor", "supermarket", "airport"])
def test_committed_caches_are_current(name):
    """maps/<name>.recovery.yaml must be what the current code and config/recovery.yaml give."""
    import yaml
    from rl2.nav.recovery_points import map_digest
    path = os.path.join(os.path.dirname(__file__), "..", "..", "maps", f"{name}.yaml")
    with open(cache_path(path)) as f:
        cached = yaml.safe_load(f)
    grid = _core.load_map(path)
    s = load_settings()
    assert cached["map_digest"] == map_digest(grid) and cached["parameters"] == s.__dict__
    fresh = compute_recovery_points(grid, s)
    np.testing.assert_allclose(np.asarray(cached["points"]), fresh.points, atol=1e-3)
    assert cached["counts"] == fresh.counts.tolist()
