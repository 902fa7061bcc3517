"""tools/test_summary.py counts every kind and fails on failures and missing kinds."""

import os
import subprocess
import sys

from conftest import REPO

SCRIPT = os.path.join(REPO, "tools", "test_summary.py")

PASS2 = '<testsuite tests="2"><testcase classname="a" name="x"/><testcase classname="a" name="y"/></testsuite>'
FAIL1 = '<testsuite tests="2"><testcase classname="b" name="x"><failure>boom</failure></testcase>' \
        '<testcase classname="b" name="s"><skipped/></testcase></testsuite>'
WRAPPER_OK = '<testsuite tests="1"><testcase classname="rostest.runner.RosTest" name="t"/></testsuite>'


def run(tmp_path, files, expect=("gtest", "rostest", "pytest")):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    args = [sys.executable, SCRIPT, str(tmp_path)] + [a for k in expect for a in ("--expect", k)]
    return subprocess.run(args, capture_output=True, text=True)


def test_all_pass(tmp_path):
    r = run(tmp_path, {"gtest-a.xml": PASS2, "rostest-t.xml": WRAPPER_OK, "rosunit-t.xml": PASS2, "pytest-p.xml": PASS2})
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.strip().splitlines()[-1] == "6 passed, 0 failed, 0 skipped"


def test_failure_and_skip_counted(tmp_path):
    r = run(tmp_path, {"gtest-a.xml": PASS2, "rosunit-t.xml": FAIL1, "pytest-p.xml": PASS2})
    assert r.returncode == 1
    assert r.stdout.strip().splitlines()[-1] == "4 passed, 1 failed, 1 skipped"
    assert "FAILED rostest: b.x" in r.stdout


def test_missing_kind_fails(tmp_path):
    r = run(tmp_path, {"gtest-a.xml": PASS2, "pytest-p.xml": PASS2})
    assert r.returncode == 1
    assert "rostest: no results" in r.stderr


def test_unparsable_file_fails(tmp_path):
    r = run(tmp_path, {"gtest-a.xml": "<testsuite", "rosunit-t.xml": PASS2, "pytest-p.xml": PASS2})
    assert r.returncode == 1
