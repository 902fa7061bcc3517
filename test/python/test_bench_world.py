"""tools/studies/bench_world runs and prints every section (a smoke run, not a timing test)."""

import json
import os
import subprocess
import sys

from conftest import REPO


def test_bench_world_quick():
    script = os.path.join(REPO, "tools", "studies", "bench_world")
    out = subprocess.run([sys.executable, script, "--quick", "--pedestrians", "50"], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    for section in ("# map ray casting", "# full scan", "# World step", "# World step with recorded people",
                    "# memory of an airport World"):
        assert section in out.stdout
    assert out.stdout.count("x ") >= 3  # ratios printed


def test_bench_world_writes_its_figures_with_provenance(tmp_path):
    script = os.path.join(REPO, "tools", "studies", "bench_world")
    path = tmp_path / "figures" / "models.txt"
    out = subprocess.run([sys.executable, script, "--quick", "--models-only", "--out", str(path)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert path.read_text() == out.stdout and "# World step by crowd model" in out.stdout  # the same text, both places
    side = json.load(open(str(path) + ".provenance.json"))
    assert side["file"] == "models.txt"
    assert side["provenance"]["argv"][-2:] == ["--out", str(path)] and "bench_world" in side["provenance"]["command"]
