"""tools/studies/collision_report: the circumstances of a planner's collisions, where they happen and
which way the people hit wanted to go."""

import os
import re
import subprocess
import sys

from conftest import REPO

SCRIPT = os.path.join(REPO, "tools", "studies", "collision_report")


def test_where_and_which_way_of_dwa_corridor_collisions():
    # DWA in the corridor at 100 people collides early in most episodes (a few seconds each)
    r = subprocess.run([sys.executable, SCRIPT, "--planner", "dwa", "--task", "corridor", "--first-episode", "30",
                        "--episodes", "6", "--jobs", "1", "--where", "4", "--list"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = r.stdout
    n = int(re.search(r"^collisions: (\d+)", out, re.M).group(1))
    assert n >= 1
    # the --where table counts every collision once, by the robot's x in 4 m bins
    bins = [(float(a), float(b), int(c)) for a, b, c in
            re.findall(r"^  x +([\d.]+) - +([\d.]+) m: (\d+)$", out, re.M)]
    assert sum(c for _, _, c in bins) == n
    assert all(b - a == 4.0 for a, b, _ in bins)
    lines = [line for line in out.splitlines() if line.startswith("  seed ")]
    assert len(lines) == n
    for line in lines:
        x = float(re.search(r" at \(([\d.]+), [\d.]+\)", line).group(1))
        assert any(a <= x < b for a, b, _ in bins)
        if ": pedestrian," in line:
            assert re.search(r"wanting (oncoming|same way|across|none)$", line)
    # the summary splits the people hit by which way they wanted to go
    ways = re.findall(r"against the robot's heading (\d+), its way (\d+), across (\d+)", out)
    people = [int(k) for k in re.findall(r"^  (?:robot into a person|a person into the robot): (\d+);", out, re.M)]
    assert len(ways) == len(people)
    for (a, b, c), k in zip(ways, people):
        assert int(a) + int(b) + int(c) <= k   # "none" (no intent) is the rest


def test_bad_where_is_refused():
    r = subprocess.run([sys.executable, SCRIPT, "--where", "-1"], capture_output=True, text=True)
    assert r.returncode != 0 and "--where" in r.stderr
