"""scripts/evaluate_planner without running episodes: --merge / --replace joins (each episode once), --shield-set checks."""

import json
import os
import subprocess
import sys
from dataclasses import asdict

from conftest import REPO
from rl2.sim.episode import EpisodeResult

SCRIPT = os.path.join(REPO, "scripts", "evaluate_planner")


def write(path, results, command=""):
    path.write_text(json.dumps({"command": command, "episodes": [asdict(r) for r in results]}))
    return str(path)


def episode(planner, seed, outcome, speed=0.8):
    return EpisodeResult("corridor", planner, seed, outcome, 60.0, 48.0, speed)


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, "--planners", "", *args], capture_output=True, text=True)


def test_runs_are_joined_without_running_anything(tmp_path):
    a = write(tmp_path / "a.json", [episode("rl", 1, "success"), episode("rl", 2, "collision")], "run a")
    b = write(tmp_path / "b.json", [episode("rl-crowd", 1, "success", 0.6), episode("rl-crowd", 2, "success", 1.0)])
    r = run("--merge", a, "--merge", b, "--out", str(tmp_path / "ab.json"))
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "ab.json").read_text())
    assert [m["command"] for m in doc["merged"]] == ["run a", ""]  # where the merged episodes came from
    assert doc["provenance"]["argv"][0] == "scripts/evaluate_planner" and len(doc["provenance"]["code_fingerprint"]) == 64
    assert [m["provenance"] for m in doc["merged"]] == [None, None]  # written before provenance was recorded
    assert "no provenance" in r.stderr and "a.json" in r.stderr  # said, not refused
    s = doc["summary"]["corridor"]
    assert s["rl"]["episodes"] == 2 and s["rl"]["success"] == 0.5 and s["rl"]["collision"] == 0.5
    assert s["rl-crowd"]["success"] == 1.0 and abs(s["rl-crowd"]["speed"] - 0.8) < 1e-9
    assert "0 episodes in" in r.stdout


def test_an_episode_merged_twice_is_refused(tmp_path):
    a = write(tmp_path / "a.json", [episode("rl", 1, "success")])
    b = write(tmp_path / "b.json", [episode("rl", 1, "collision")])
    r = run("--merge", a, "--merge", b, "--out", str(tmp_path / "ab.json"))
    assert r.returncode != 0 and "found twice" in r.stderr
    assert not (tmp_path / "ab.json").exists()
    r = run()
    assert r.returncode == 2 and "nothing to evaluate" in r.stderr


def test_replace_puts_a_later_runs_task_and_planner_in_place_of_an_earlier_ones(tmp_path):
    old = write(tmp_path / "old.json", [episode("rl", 1, "success"), episode("rl-crowd", 1, "collision"),
                                        episode("rl-crowd", 2, "collision")], "old run")
    new = write(tmp_path / "new.json", [episode("rl-crowd", 1, "success"), episode("rl-crowd", 3, "success")], "new")
    r = run("--merge", old, "--merge", new, "--out", str(tmp_path / "joined.json"))
    assert r.returncode != 0 and "found twice" in r.stderr  # without --replace: rl-crowd seed 1 twice
    r = run("--merge", old, "--merge", new, "--replace", "--out", str(tmp_path / "all.json"))
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "all.json").read_text())
    got = sorted((e["planner"], e["seed"], e["outcome"]) for e in doc["episodes"])
    assert got == [("rl", 1, "success"), ("rl-crowd", 1, "success"), ("rl-crowd", 3, "success")]
    assert doc["merged"][0]["replaced"] == ["corridor/rl-crowd"] and "replaced" not in doc["merged"][1]
    assert [m["command"] for m in doc["merged"]] == ["old run", "new"]
    assert doc["summary"]["corridor"]["rl-crowd"]["success"] == 1.0


def test_shield_settings_are_checked_before_anything_runs():
    model = os.path.join(REPO, "models", "ppo", "model.pt")
    for args, message in ((["--planners", "rl", "--shield-set", "margin=0.1"], "is for --planners rl-crowd"),
                          (["--planners", "rl-crowd", "--shield-set", "speed=2"], "unknown crowd shield settings"),
                          (["--planners", "rl-crowd", "--shield-set", "margin=-1"], "margin must be >= 0")):
        r = subprocess.run([sys.executable, SCRIPT, "--model", model, "--episodes", "1", *args],
                           capture_output=True, text=True)
        assert r.returncode == 2 and message in r.stderr, (args, r.stderr)


def test_merged_files_keep_their_provenance_and_other_code_is_named(tmp_path):
    a = write(tmp_path / "a.json", [episode("rl", 1, "success")])
    r = run("--merge", a, "--out", str(tmp_path / "a2.json"))
    assert r.returncode == 0, r.stderr
    first = json.loads((tmp_path / "a2.json").read_text())  # now with this checkout's provenance
    b = tmp_path / "b.json"
    doc = {"provenance": dict(first["provenance"], code_fingerprint="f" * 64, git_commit="e" * 40),
           "episodes": [asdict(episode("rl", 2, "collision"))]}
    b.write_text(json.dumps(doc))
    r = run("--merge", str(tmp_path / "a2.json"), "--merge", str(b), "--out", str(tmp_path / "ab.json"))
    assert r.returncode == 0, r.stderr
    assert "other code" in r.stderr and "b.json" in r.stderr and "f" * 12 in r.stderr and "a2.json:" not in r.stderr
    out = json.loads((tmp_path / "ab.json").read_text())
    assert [m["provenance"]["code_fingerprint"] for m in out["merged"]] == [first["provenance"]["code_fingerprint"],
                                                                           "f" * 64]
