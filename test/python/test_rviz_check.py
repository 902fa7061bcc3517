"""rl2.eval.rviz_check: blank views and missing displays are caught; a full view passes."""

import os

import numpy as np
import pytest

from rl2.eval.rviz_check import analyse, check, load, main

DEMO_SHOT = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "demo_rviz.png")


def synthetic(plan=True, peds=True, scan=True, map_=True):
    img = np.full((900, 1400, 3), 32, np.uint8)
    img[:, :360] = 239  # the panels
    if map_:
        img[200:700, 500:1200] = 210
        img[200:210, 500:1200] = 6  # a wall
    if peds:
        for k in range(6):
            img[300 + 40 * k:310 + 40 * k, 700:710] = (228, 136, 44)
    if plan:
        img[450:453, 520:1100] = (53, 244, 244)
    if scan:
        img[400:420:2, 900:905] = (255, 255, 0)
    return img


def test_full_view_passes_and_each_missing_display_is_named():
    assert check(synthetic()) == []
    assert any("'plan'" in p for p in check(synthetic(plan=False)))
    assert any("'pedestrians'" in p for p in check(synthetic(peds=False)))
    assert any("'scan'" in p for p in check(synthetic(scan=False)))


def test_blank_view_fails():
    img = np.full((900, 1400, 3), 32, np.uint8)
    img[:, :360] = 239
    problems = check(img)
    assert any("blank" in p for p in problems) and len(problems) == 5


def test_bad_inputs(tmp_path):
    with pytest.raises(ValueError):
        analyse(np.zeros((50, 50, 3), np.uint8))
    with pytest.raises(ValueError, match="unknown displays"):
        check(synthetic(), ["lidar"])
    bad = tmp_path / "x.png"
    bad.write_bytes(b"not a png")
    with pytest.raises(ValueError, match="cannot read"):
        load(str(bad))
    assert main([str(bad)]) == 2


@pytest.mark.skipif(not os.path.exists(DEMO_SHOT), reason="no committed demo screenshot")
def test_committed_demo_screenshot_shows_the_displays():
    assert check(load(DEMO_SHOT)) == []
