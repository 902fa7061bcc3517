"""rl2.sim.crowd_variants (config/crowds.yaml): fixed and drawn crowd settings per episode, a
scenario's own `sim: crowd:` ranges, bad files naming the file and the field, and the benchmark's
crowd axis (--crowds): rows, tables and figures per crowd."""

import json

import numpy as np
import pytest
import yaml

from rl2 import _core
from rl2.eval import bench
from rl2.sim import crowd_variants as cv
from rl2.sim.episode import Task, run_episode
from rl2.sim.scenario import ScenarioError, load_scenario
from rl2.eval.evaluation import planner_factories


def test_every_shipped_variant_loads_and_draws_within_its_ranges():
    assert {"default", "orca", "randomized"} <= set(cv.known())
    v = cv.variant("randomized")
    assert v.randomized and v.ranges["robot_weight"] == (0.2, 1.0)
    for seed in range(50):
        s = _core.WorldSettings()
        drawn = cv.draw("randomized", s, seed)
        assert set(drawn) == set(v.ranges)
        for k, (lo, hi) in v.ranges.items():
            if k in ("speed_min", "speed_max", "radius_min", "radius_max"):
                continue  # overlapping ranges may swap the pair's ends
            assert lo <= getattr(s.crowd, k) <= hi and drawn[k] == getattr(s.crowd, k)
        assert s.crowd.speed_min <= s.crowd.speed_max and s.crowd.radius_min <= s.crowd.radius_max
    s = _core.WorldSettings()
    assert cv.draw("orca", s, 1) == {"model": "orca"} and s.crowd.model == "orca"
    s = _core.WorldSettings()
    assert cv.draw("default", s, 1) == {} and s.crowd.model == "social_force"


def test_draws_are_fixed_by_the_seed_and_differ_across_seeds():
    a, b, c = (cv.draw("randomized", _core.WorldSettings(), seed) for seed in (7, 7, 8))
    assert a == b and a != c
    weights = [cv.draw("randomized", _core.WorldSettings(), s)["robot_weight"] for s in range(200)]
    assert 0.2 <= min(weights) < 0.3 and 0.9 < max(weights) <= 1.0  # spread over the range


def test_bad_variants_name_the_file_and_the_field(tmp_path):
    with pytest.raises(cv.CrowdVariantError, match="unknown crowd 'boids'"):
        cv.variant("boids")
    bad = {"no_such": {"no_such": 1}, "inverted": {"tau": [1.0, 0.5]}, "range_of_text": {"model": ["a", "b"]},
           "invalid_value": {"tau": -1.0}, "bad_model": {"model": "boids"}}
    for field, body in bad.items():
        f = tmp_path / f"{field}.yaml"
        f.write_text(yaml.safe_dump(body))
        with pytest.raises(cv.CrowdVariantError) as e:
            cv.variant(str(f))
        assert str(f) in str(e.value), field
    with pytest.raises(cv.CrowdVariantError, match="not found"):
        cv.variant(str(tmp_path / "missing.yaml"))
    good = tmp_path / "mine.yaml"
    good.write_text("robot_weight: [0.0, 0.5]\nmodel: orca\n")
    s = _core.WorldSettings()
    d = cv.draw(str(good), s, 3)
    assert 0.0 <= d["robot_weight"] <= 0.5 and s.crowd.model == "orca"


def _scenario_with(tmp_path, crowd: dict):
    doc = yaml.safe_load(open(load_scenario("supermarket").path))
    doc["map"] = load_scenario("supermarket").map_yaml
    doc["sim"] = {"crowd": crowd}
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def test_a_scenarios_crowd_ranges_are_drawn_per_episode_and_recorded(tmp_path):
    path = _scenario_with(tmp_path, {"robot_weight": [0.0, 0.4], "tau": 0.7})
    sc = load_scenario(path)
    assert sc.world_settings().crowd.tau == pytest.approx(0.7)
    assert sc.crowd_ranges.ranges == {"robot_weight": (0.0, 0.4)}
    make = planner_factories(None)["dwa"]
    rs = [run_episode(Task(path, 10, 3.0), seed, "dwa", make) for seed in (1, 2)]
    ws = [float(dict(kv.split("=") for kv in r.crowd_params.split(";"))["robot_weight"]) for r in rs]
    assert all(0.0 <= w <= 0.4 for w in ws) and ws[0] != ws[1]
    with pytest.raises(ScenarioError, match="tau"):
        load_scenario(_scenario_with(tmp_path, {"tau": [2.0, 1.0]}))
    with pytest.raises(ScenarioError, match="only crowd settings"):
        doc = yaml.safe_load(open(path))
        doc["sim"] = {"lidar": {"beams": [180, 360]}}
        (tmp_path / "lidar.yaml").write_text(yaml.safe_dump(doc))
        load_scenario(str(tmp_path / "lidar.yaml"))


def test_crowd_axis_parses_variants_and_recordings():
    axis = bench.crowd_axis("default,orca,replay:biwi_eth,biwi_hotel,randomized")
    assert [c for c, _ in axis] == ["default", "orca", "replay:biwi_eth,biwi_hotel", "randomized"]
    assert axis[2][1] == ["replay:biwi_eth", "replay:biwi_hotel"] and axis[0][1] is None
    with pytest.raises(ValueError, match="unknown crowd"):
        bench.specs(["baseline"], ["corridor"], [10], 1, crowd="boids")
    with pytest.raises(ValueError, match="no crowd variant"):
        bench.specs(["baseline"], ["replay:biwi_eth"], [0], 1, crowd="orca")
    a = bench.specs(["baseline"], ["corridor"], [10], 1)[0]
    b = bench.specs(["baseline"], ["corridor"], [10], 1, crowd="orca")[0]
    assert "crowd" not in json.loads(bench.spec_key(a)) and json.loads(bench.spec_key(b))["crowd"] == "orca"


def test_bench_runs_a_crowd_axis_with_a_table_and_figure_per_crowd(tmp_path):
    out = tmp_path / "b"
    rc = bench.main(["--methods", "baseline", "--scenarios", "supermarket", "--pedestrians", "20",
                     "--crowds", "default,orca,randomized", "--episodes", "2", "--max-time", "8",
                     "--workers", "1", "--out", str(out), "--progress", "false"])
    assert rc == 0
    rows = json.loads((out / "episodes.json").read_text())["episodes"]
    assert len(rows) == 6
    by = {}
    for r in rows:
        by.setdefault(r.get("crowd", "default"), []).append(r)
    assert set(by) == {"default", "orca", "randomized"}
    assert all(r["crowd_params"] == "model=orca" for r in by["orca"])
    assert all("robot_weight=" in r["crowd_params"] for r in by["randomized"])
    assert len({r["crowd_params"] for r in by["randomized"]}) == 2  # one draw per episode
    # the same seeds (starts and goals) under each crowd
    assert sorted(r["seed"] for r in by["orca"]) == sorted(r["seed"] for r in by["default"])
    cells = json.loads((out / "summary.json").read_text())["cells"]
    assert set(cells) == {"baseline/supermarket/20", "baseline/supermarket/20/orca",
                          "baseline/supermarket/20/randomized"}
    table = (out / "table.md").read_text()
    assert "### crowd: orca" in table and "### crowd: randomized" in table and "robot_weight=0.2..1" in table
    for c in ("default", "orca", "randomized"):
        assert (out / f"trajectories-{c}.png").stat().st_size > 0
