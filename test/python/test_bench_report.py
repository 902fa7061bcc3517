"""scripts/bench_report joins benchmark runs' episodes.csv into one report."""

import json
import os
import subprocess
import sys

from conftest import REPO

SCRIPT = os.path.join(REPO, "scripts", "bench_report")
HEAD = "method,scenario,pedestrians,seed,outcome,time,path_length,speed,recoveries,recovery_time,relocalized_after\n"


def row(method, peds, seed, outcome, speed=0.5):
    return f"{method},corridor,{peds},{seed},{outcome},60.0,30.0,{speed},1,10.0,-1.0\n"


def run(tmp_path, *files):
    paths = []
    for i, text in enumerate(files):
        p = tmp_path / f"run{i}.csv"
        p.write_text(text)
        paths.append(str(p))
    return subprocess.run([sys.executable, SCRIPT, *paths, "--out", str(tmp_path / "out")],
                          capture_output=True, text=True)


def test_two_runs_make_one_sweep(tmp_path):
    table = HEAD + row("rl2", 100, 1, "success", 0.8) + row("rl2", 100, 2, "collision") + row("rl", 100, 1, "frozen")
    dense = HEAD + row("rl2", 150, 1, "success", 0.6) + row("rl2", 150, 2, "success", 0.4) + row("rl2", 150, 3, "lost")
    r = run(tmp_path, table, dense)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "out"
    cells = json.loads((out / "summary.json").read_text())["cells"]
    assert set(cells) == {"rl2/corridor/100", "rl/corridor/100", "rl2/corridor/150"}
    c = cells["rl2/corridor/150"]
    assert c["episodes"] == 3
    assert abs(c["success"]["rate"] - 2 / 3) < 1e-12 and abs(c["lost"]["rate"] - 1 / 3) < 1e-12
    assert abs(c["velocity"] - 0.5) < 1e-12  # successful runs only
    assert cells["rl2/corridor/100"]["collision"]["rate"] == 0.5
    assert 0 < c["success"]["lo"] < 2 / 3 < c["success"]["hi"] < 1  # a Wilson interval
    md = (out / "table.md").read_text()
    assert "100 pedestrians" in md and "150 pedestrians" in md
    assert "| rl2 | 33 (6–79) | 0 (0–56) | 67 (21–94) | 0.50 |" in md
    assert (out / "sweep.png").stat().st_size > 0
    assert len((out / "episodes.csv").read_text().splitlines()) == 7


def test_an_episode_twice_or_a_foreign_file_is_refused(tmp_path):
    a = HEAD + row("rl2", 100, 1, "success")
    r = run(tmp_path, a, HEAD + row("rl2", 100, 1, "collision"))
    assert r.returncode == 2 and "each episode once" in r.stderr
    r = run(tmp_path, "method,seed\nrl2,1\n")
    assert r.returncode == 2 and "not a benchmark episodes.csv" in r.stderr
    r = run(tmp_path, HEAD + row("rl2", 100, 1, "vanished"))
    assert r.returncode == 2 and "unknown outcome" in r.stderr
    r = run(tmp_path, HEAD + row("rl2", "many", 1, "success"))
    assert r.returncode == 2 and "line 2" in r.stderr
    r = run(tmp_path, HEAD)
    assert r.returncode == 2 and "no episodes" in r.stderr
    assert not (tmp_path / "out" / "summary.json").exists()


def test_replace_puts_a_later_runs_cells_in_place_of_an_earlier_ones(tmp_path):
    table = HEAD + row("rl2", 100, 1, "collision") + row("rl2", 100, 2, "collision") + row("rl", 100, 1, "frozen")
    again = HEAD + row("rl2", 100, 1, "success", 0.8) + row("rl2", 100, 2, "success", 0.6)
    r = run(tmp_path, table, again)
    assert r.returncode != 0 and "each episode once" in r.stderr  # without --replace: refused
    paths = [str(tmp_path / "run0.csv"), str(tmp_path / "run1.csv")]
    r = subprocess.run([sys.executable, SCRIPT, *paths, "--replace", "--out", str(tmp_path / "out")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["cells"]["rl2/corridor/100"]["success"]["rate"] == 1.0
    assert summary["cells"]["rl/corridor/100"]["frozen"]["rate"] == 1.0  # cells of no later file stay
    assert summary["meta"]["replaced"] == {paths[0]: ["rl2/corridor/100"]}
    assert (tmp_path / "out" / "episodes.csv").read_text().count("\n") == 4  # header + 3 episodes
