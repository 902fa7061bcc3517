"""scripts/paired_outcomes compares two benchmark runs seed by seed."""

import os
import subprocess
import sys

from conftest import REPO

SCRIPT = os.path.join(REPO, "scripts", "paired_outcomes")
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
