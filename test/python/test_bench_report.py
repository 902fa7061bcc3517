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


def prov(code="c", commit="1"):
    """A run's provenance as rl2.eval.bench records it beside its episodes.csv (rl2.provenance)."""
    return {"code_fingerprint": code * 64, "git_commit": commit * 40, "git_dirty": False,
            "command": "python -m rl2.eval.bench", "machine": {"cpu": "CPU", "hostname": "h"}}


def run(tmp_path, *files, provenances=None, args=()):
    """bench_report over the files (CSV texts), each with its provenance sidecar (default: all
    the same code; None in provenances: no sidecar)."""
    paths = []
    for i, text in enumerate(files):
        p = tmp_path / f"run{i}.csv"
        p.write_text(text)
        side = tmp_path / f"run{i}.csv.provenance.json"
        pv = prov() if provenances is None else provenances[i]
        if pv is not None:
            side.write_text(json.dumps({"file": p.name, "provenance": pv}))
        elif side.exists():
            side.unlink()
        paths.append(str(p))
    return subprocess.run([sys.executable, SCRIPT, *paths, *args, "--out", str(tmp_path / "out")],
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
    r = run(tmp_path, table, again, args=["--replace"])
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["cells"]["rl2/corridor/100"]["success"]["rate"] == 1.0
    assert summary["cells"]["rl/corridor/100"]["frozen"]["rate"] == 1.0  # cells of no later file stay
    assert summary["meta"]["replaced"] == {paths[0]: ["rl2/corridor/100"]}
    assert (tmp_path / "out" / "episodes.csv").read_text().count("\n") == 4  # header + 3 episodes


def test_a_crowd_axis_run_keeps_each_crowds_episodes_and_cells_apart(tmp_path):
    # the same method, scene and seed under two crowd variants are two episodes (bench --crowds)
    head = HEAD.rstrip("\n") + ",crowd,crowd_params\n"
    axis = (head + row("rl2", 100, 1, "success").rstrip("\n") + ",,\n"
            + row("rl2", 100, 1, "collision").rstrip("\n") + ",orca,model=orca\n")
    r = run(tmp_path, axis)
    assert r.returncode == 0, r.stderr
    cells = json.loads((tmp_path / "out" / "summary.json").read_text())["cells"]
    assert cells["rl2/corridor/100"]["success"]["rate"] == 1.0
    assert cells["rl2/corridor/100/orca"]["collision"]["rate"] == 1.0
    again = head + row("rl2", 100, 1, "success").rstrip("\n") + ",orca,model=orca\n"
    r = run(tmp_path, axis, again, args=["--replace"])
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["cells"]["rl2/corridor/100/orca"]["success"]["rate"] == 1.0
    assert summary["cells"]["rl2/corridor/100"]["success"]["rate"] == 1.0  # the default crowd's cell stays
    assert summary["meta"]["replaced"] == {str(tmp_path / "run0.csv"): ["rl2/corridor/100/orca"]}


def test_runs_of_different_code_are_refused_with_the_files_named(tmp_path):
    a = HEAD + row("rl2", 100, 1, "success")
    b = HEAD + row("rl2", 150, 1, "success")
    r = run(tmp_path, a, b, provenances=[prov("a", "1"), prov("b", "2")])
    assert r.returncode == 2
    assert "different code" in r.stderr and "--allow-mixed-code" in r.stderr
    for name, code, commit in (("run0.csv", "a", "1"), ("run1.csv", "b", "2")):
        assert name in r.stderr and code * 12 in r.stderr and commit * 10 in r.stderr
    assert not (tmp_path / "out" / "summary.json").exists()
    # a file without provenance (an old run, or its sidecar not copied along) is refused too
    r = run(tmp_path, a, b, provenances=[prov(), None])
    assert r.returncode == 2 and "no provenance" in r.stderr and "run1.csv" in r.stderr
    r = run(tmp_path, a, provenances=[None])
    assert r.returncode == 2 and "run0.csv" in r.stderr


def test_allow_mixed_code_joins_with_a_warning_and_records_every_source(tmp_path):
    a = HEAD + row("rl2", 100, 1, "success")
    b = HEAD + row("rl2", 150, 1, "success")
    r = run(tmp_path, a, b, provenances=[prov("a", "1"), None], args=["--allow-mixed-code"])
    assert r.returncode == 0, r.stderr
    assert "warning" in r.stderr and "run1.csv" in r.stderr
    out = tmp_path / "out"
    doc = json.loads((out / "summary.json").read_text())
    assert doc["meta"]["mixed_code"] is True
    assert [s["provenance"] for s in doc["sources"]] == [prov("a", "1"), None]
    assert [os.path.basename(s["file"]) for s in doc["sources"]] == ["run0.csv", "run1.csv"]
    assert "--allow-mixed-code" in doc["provenance"]["command"]  # the joiner's own
    assert doc["provenance"]["code_fingerprint"] and doc["provenance"]["machine"]["cpu"]
    side = json.loads((out / "episodes.csv.provenance.json").read_text())
    assert side["sources"] == doc["sources"] and side["provenance"] == doc["provenance"]
    md = (out / "table.md").read_text()
    assert "Provenance: commit" in md and "a" * 12 in md and "no provenance" in md


def test_a_joined_report_is_checked_against_its_sources_code(tmp_path):
    a = HEAD + row("rl2", 100, 1, "success")
    b = HEAD + row("rl2", 150, 1, "success")
    r = run(tmp_path, a, b)  # the same code: joined, no warning
    assert r.returncode == 0 and "warning" not in r.stderr, r.stderr
    joined = tmp_path / "out" / "episodes.csv"
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["meta"]["mixed_code"] is False
    later = tmp_path / "later"
    later.mkdir()
    c = later / "episodes.csv"
    c.write_text(HEAD + row("rl2", 200, 1, "success"))
    (later / "episodes.csv.provenance.json").write_text(json.dumps({"provenance": prov("d", "3")}))
    r = subprocess.run([sys.executable, SCRIPT, str(joined), str(c), "--out", str(tmp_path / "again")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "run0.csv" in r.stderr and "later/episodes.csv" in r.stderr, r.stderr
    (later / "episodes.csv.provenance.json").write_text(json.dumps({"provenance": prov()}))
    r = subprocess.run([sys.executable, SCRIPT, str(joined), str(c), "--out", str(tmp_path / "again")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    sources = json.loads((tmp_path / "again" / "summary.json").read_text())["sources"]
    assert len(sources) == 3 and all(s["provenance"] == prov() for s in sources)


def test_runs_of_different_models_or_cpus_are_joined_with_a_note(tmp_path):
    paths = []
    for i, (model, cpu) in enumerate((("1" * 64, "CPU A"), ("2" * 64, "CPU B"))):
        p = tmp_path / f"m{i}.csv"
        p.write_text(HEAD + row("rl2", 100 + 50 * i, 1, "success"))
        pv = dict(prov(), machine={"cpu": cpu})
        (tmp_path / f"m{i}.csv.provenance.json").write_text(json.dumps({"provenance": pv,
                                                                         "meta": {"model_sha256": model}}))
        paths.append(str(p))
    r = subprocess.run([sys.executable, SCRIPT, *paths, "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "different models" in r.stderr and "1" * 12 in r.stderr and "2" * 12 in r.stderr
    assert "different CPUs" in r.stderr and "CPU A" in r.stderr and "CPU B" in r.stderr
    sources = json.loads((tmp_path / "out" / "summary.json").read_text())["sources"]
    assert [s["model_sha256"] for s in sources] == ["1" * 64, "2" * 64]
