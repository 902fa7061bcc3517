"""tools/studies/paired_outcomes compares two benchmark runs seed by seed."""

import os
import subprocess
import sys

from conftest import REPO

SCRIPT = os.path.join(REPO, "tools", "studies", "paired_outcomes")
HEAD = "method,scenario,pedestrians,seed,outcome,time\n"


def run(tmp_path, before, after):
    (tmp_path / "a.csv").write_text(HEAD + before)
    (tmp_path / "b.csv").write_text(HEAD + after)
    return subprocess.run([sys.executable, SCRIPT, str(tmp_path / "a.csv"), str(tmp_path / "b.csv")],
                          capture_output=True, text=True)


def test_counts_changes_gains_and_losses_per_cell(tmp_path):
    before = ("rl2,corridor,100,1,success,1\nrl2,corridor,100,2,collision,1\nrl2,corridor,100,3,frozen,1\n"
              "rl2,corridor,100,4,success,1\nrl,airport,100,1,success,1\nrl2,corridor,100,9,success,1\n")
    after = ("rl2,corridor,100,1,collision,1\nrl2,corridor,100,2,success,1\nrl2,corridor,100,3,lost,1\n"
             "rl2,corridor,100,4,success,1\nrl,airport,100,1,success,1\nrl2,corridor,150,1,success,1\n")
    r = run(tmp_path, before, after)
    assert r.returncode == 0, r.stderr
    rows = [line.split() for line in r.stdout.strip().splitlines()[1:]]
    # seed 9 and the 150-pedestrian episode are in one run only: not compared
    assert rows == [["rl", "airport", "100", "1", "0", "0", "0"],
                    ["rl2", "corridor", "100", "4", "3", "1", "1"]]


def test_runs_without_shared_episodes_are_refused(tmp_path):
    r = run(tmp_path, "rl2,corridor,100,1,success,1\n", "rl2,corridor,100,2,success,1\n")
    assert r.returncode == 2 and "share no episode" in r.stderr
    r = run(tmp_path, "", "")
    assert r.returncode == 2
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n")
    r = subprocess.run([sys.executable, SCRIPT, str(tmp_path / "bad.csv"), str(tmp_path / "bad.csv")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "not a benchmark episodes.csv" in r.stderr


def test_two_planners_of_one_evaluation_are_paired(tmp_path):
    import json
    eps = [{"task": "corridor", "planner": p, "seed": s, "outcome": o}
           for p, s, o in [("rl", 1, "success"), ("rl", 2, "collision"), ("rl", 3, "frozen"),
                           ("rl-crowd", 1, "collision"), ("rl-crowd", 2, "success"), ("rl-crowd", 3, "success"),
                           ("dwa", 1, "frozen")]]
    path = tmp_path / "eval.json"
    path.write_text(json.dumps({"episodes": eps}))
    r = subprocess.run([sys.executable, SCRIPT, str(path), str(path), "--pair", "rl,rl-crowd"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = [line.split() for line in r.stdout.strip().splitlines()[1:]]
    assert rows == [["rl->rl-crowd", "corridor", "0", "3", "3", "2", "1"]]
    r = subprocess.run([sys.executable, SCRIPT, str(path), str(path), "--pair", "rl"], capture_output=True, text=True)
    assert r.returncode == 2 and "--pair wants A,B" in r.stderr
