"""tools/studies/tracker_report --errors: the tracker against the simulated people, by track age."""

import os
import subprocess
import sys

from conftest import REPO

SCRIPT = os.path.join(REPO, "tools", "studies", "tracker_report")


def test_errors_table_by_track_age():
    r = subprocess.run([sys.executable, SCRIPT, "--scenes", "corridor", "--errors", "60"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = [line.split("|")[1:-1] for line in r.stdout.splitlines() if line.startswith("| ") and "---" not in line]
    assert [c.strip() for c in rows[0]][:2] == ["track age (sightings)", "share"]
    body = {c[0].strip(): [x.strip() for x in c[1:]] for c in rows[1:]}
    assert list(body) == ["all", "1", "2-4", "5-9", "10+"]
    found = float(body["all"][1].rstrip(" %"))
    assert 50 <= found <= 100                      # most people within 3 m have a track
    median_pos = float(body["all"][2].split("/")[0])
    assert 0.0 < median_pos < 0.2                  # within a body radius of the truth


def test_bad_arguments_are_refused():
    r = subprocess.run([sys.executable, SCRIPT, "--errors", "-1"], capture_output=True, text=True)
    assert r.returncode != 0 and "--errors" in r.stderr


def test_fit_bodies_errors_table_and_its_refusal_without_errors():
    r = subprocess.run([sys.executable, SCRIPT, "--scenes", "corridor", "--errors", "60", "--fit-bodies"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "(bodies by circle fits)" in r.stdout
    rows = [line.split("|")[1:-1] for line in r.stdout.splitlines() if line.startswith("| all")]
    assert 0.0 < float(rows[0][3].split("/")[0]) < 0.2   # median position error, within a body radius
    r = subprocess.run([sys.executable, SCRIPT, "--fit-bodies"], capture_output=True, text=True)
    assert r.returncode != 0 and "--fit-bodies is for --errors" in r.stderr


def test_linear_velocity_table_against_the_alpha_beta_filter():
    r = subprocess.run([sys.executable, SCRIPT, "--scenes", "corridor", "--linear-velocity", "120"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = {c[0].strip(): c[1].strip() for c in
            (line.split("|")[1:-1] for line in r.stdout.splitlines() if line.startswith("| ") and "---" not in line)}
    names = [n for n in rows if n != "velocity from"]
    assert names == ["the tracker's alpha-beta filter"] + [
        f"least-squares FIR over the last {k} positions" for k in (2, 4, 6, 8, 10)]
    for name in names:
        median, p90 = (float(v) for v in rows[name].split("/"))
        assert 0.0 < median <= p90 < 2.0, (name, median, p90)   # m/s: walkers' velocities, roughly right
    # the two-point difference (a plain finite difference) is the noisiest: longer filters average its noise out
    fir = lambda k: float(rows[f"least-squares FIR over the last {k} positions"].split("/")[0])  # noqa: E731
    assert fir(10) < fir(2)


def test_linear_velocity_and_errors_are_one_report_at_a_time():
    r = subprocess.run([sys.executable, SCRIPT, "--errors", "10", "--linear-velocity", "10"],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "one at a time" in r.stderr
    r = subprocess.run([sys.executable, SCRIPT, "--linear-velocity", "-5"], capture_output=True, text=True)
    assert r.returncode != 0 and "--linear-velocity" in r.stderr
