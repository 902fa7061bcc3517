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


def test_bench_episodes_are_the_benchmarks_own():
    # --bench runs rl2.eval.bench's episodes (its method, crowd variant and seeds, the particle
    # filter in the loop): the outcomes and the collisions' seeds are what the benchmark gives
    from rl2.eval import bench
    from rl2.learn.rl_policy import DEFAULT_MODEL
    first, n = 2, 3   # validation episodes of the randomized corridor that end within seconds
    r = subprocess.run([sys.executable, SCRIPT, "--bench", "rl2", "--crowd", "randomized", "--seeds", "validation",
                        "--first-episode", str(first), "--episodes", str(n), "--jobs", "1", "--list"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert "benchmark method rl2, crowd randomized" in out
    got = dict((k, int(v)) for v, k in (p.split(" ")[::-1] for p in
                                        re.search(r"^outcomes: (.*)$", out, re.M).group(1).split(", ")))
    hit = sorted(int(s) for s in re.findall(r"^  seed (\d+) t ", out, re.M))
    bench.init_worker(DEFAULT_MODEL)
    want, want_hit = {}, []
    for i in range(first, first + n):
        seed = bench.VALIDATION_SEED_BASE + i
        row, _ = bench.run_spec(bench.Spec("rl2", "corridor", 100, seed, crowd="randomized"))
        want[row["outcome"]] = want.get(row["outcome"], 0) + 1
        if row["outcome"] == "collision":
            want_hit.append(seed)
    assert got == want
    assert hit == want_hit and hit, out


def test_bad_bench_method_is_refused():
    r = subprocess.run([sys.executable, SCRIPT, "--bench", "nope"], capture_output=True, text=True)
    assert r.returncode != 0 and "unknown benchmark method" in r.stderr
