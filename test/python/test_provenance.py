"""rl2.provenance: what a results file records of the code, command and machine that made it."""

import json
import os
import re
import shutil
import subprocess
import sys
import time
import types

import pytest

from conftest import REPO
from rl2 import provenance as P


def test_fields_are_present_and_typed():
    P.provenance()  # warm (the first git call of a process, the page cache)
    t0 = time.perf_counter()
    p = P.provenance(["python", "-m", "rl2.eval.bench", "--episodes", "100", "--out", "runs/a b"])
    assert time.perf_counter() - t0 < 1.0
    assert p["repo_root"] == os.path.realpath(REPO)
    head = subprocess.run(["git", "-C", REPO, "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    assert p["git_commit"] == head and re.fullmatch(r"[0-9a-f]{40}", p["git_commit"])
    assert isinstance(p["git_dirty"], bool) and isinstance(p["git_modified"], list)
    assert p["git_dirty"] == bool(p["git_modified"])
    assert re.fullmatch(r"[0-9a-f]{64}", p["code_fingerprint"])
    assert p["argv"] == ["python", "-m", "rl2.eval.bench", "--episodes", "100", "--out", "runs/a b"]
    assert p["command"] == "python -m rl2.eval.bench --episodes 100 --out 'runs/a b'"  # shell-quoted
    m = p["machine"]
    assert m["hostname"] and m["cpu"] and m["logical_cpus"] >= 1 and 1 <= m["usable_cpus"] <= m["logical_cpus"]
    assert m["python"].count(".") == 2 and m["numpy"] and m["os"] and m["arch"]
    assert p["time"].endswith("+00:00") and p["time"][:4].isdigit()
    json.dumps(p)  # plain JSON


def test_no_torch_and_no_ros_import():
    code = "import sys, rl2.provenance as p; p.provenance(); print('torch' in sys.modules, 'rospy' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", "False"]


def test_command_line_reconstructs_module_and_script_runs(monkeypatch):
    main = types.ModuleType("__main__")
    main.__spec__ = types.SimpleNamespace(name="rl2.eval.bench")
    monkeypatch.setitem(sys.modules, "__main__", main)
    monkeypatch.setattr(sys, "argv", ["/some/where/src/rl2/eval/bench.py", "--episodes", "3"])
    assert P.command_line() == ["python", "-m", "rl2.eval.bench", "--episodes", "3"]
    main.__spec__ = types.SimpleNamespace(name="pytest.__main__")
    assert P.command_line()[:3] == ["python", "-m", "pytest"]
    main.__spec__ = None
    monkeypatch.setattr(sys, "argv", [os.path.join(REPO, "scripts", "bench_report"), "a.csv", "--out", "o"])
    assert P.command_line() == ["scripts/bench_report", "a.csv", "--out", "o"]  # from the root, whatever the cwd
    monkeypatch.setattr(sys, "argv", ["/usr/bin/elsewhere", "x"])
    assert P.command_line() == ["/usr/bin/elsewhere", "x"]
    assert P.command_line(["tools/finalize_model.sh", "RUN"]) == ["tools/finalize_model.sh", "RUN"]


def _git(root, *args):
    subprocess.run(["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t", *args],
                   check=True, capture_output=True)


@pytest.fixture
def fake_repo(tmp_path):
    """A tiny checkout: covered files, uncovered ones, results under models/, an ignored file."""
    root = tmp_path / "repo"
    files = {"package.xml": "<package/>", "CMakeLists.txt": "project(x)", "src/rl2/a.py": "A = 1\n",
             "include/x.h": "int x;", "config/c.yaml": "k: 1\n", "maps/m.yaml": "res: 0.1\n",
             "scripts/s": "#!/bin/sh\n", "tools/studies/r": "#!/bin/sh\n", "cfg/C.cfg": "gen\n", "docs/d.md": "doc\n",
             "README.md": "readme\n",
             "test/t.py": "t\n", "models/ppo/model.pt": "weights", "models/ppo/model.safetensors": "st",
             "models/ppo/model.json": "{}", "models/ppo/eval.json": "{}", ".gitignore": "/runs/\n*.pyc\n"}
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    _git(root, "init", "-q")
    _git(root, "add", ".")
    _git(root, "commit", "-q", "-m", "init")
    return root


def test_fingerprint_follows_the_covered_files_only(fake_repo):
    root = str(fake_repo)
    files, untracked = P.covered_files(root)
    assert files == ["CMakeLists.txt", "cfg/C.cfg", "config/c.yaml", "include/x.h", "maps/m.yaml",
                     "models/ppo/model.pt", "models/ppo/model.safetensors", "scripts/s", "src/rl2/a.py",
                     "tools/studies/r"]
    assert untracked == []
    base = P.code_fingerprint(root)
    assert P.code_fingerprint(root) == base  # deterministic
    # not covered: docs, README, tests, results beside the model, ignored files, package.xml
    for rel in ("docs/d.md", "README.md", "test/t.py", "models/ppo/model.json", "models/ppo/eval.json",
                "package.xml"):
        (fake_repo / rel).write_text("changed\n")
    (fake_repo / "runs").mkdir()
    (fake_repo / "runs" / "out.json").write_text("{}")
    (fake_repo / "src" / "rl2" / "a.pyc").write_bytes(b"\0")
    assert P.code_fingerprint(root) == base
    # covered: each kind of file, a new untracked one, a deleted one
    for rel in ("src/rl2/a.py", "include/x.h", "config/c.yaml", "maps/m.yaml", "scripts/s", "tools/studies/r",
                "cfg/C.cfg", "CMakeLists.txt", "models/ppo/model.pt", "models/ppo/model.safetensors"):
        before = P.code_fingerprint(root)
        with open(fake_repo / rel, "a") as f:
            f.write(" ")
        assert P.code_fingerprint(root) != before, rel
    before = P.code_fingerprint(root)
    (fake_repo / "src" / "rl2" / "b.py").write_text("B = 2\n")
    assert P.code_fingerprint(root) != before
    assert P.covered_files(root)[1] == ["src/rl2/b.py"]
    before = P.code_fingerprint(root)
    (fake_repo / "include" / "x.h").unlink()
    assert P.code_fingerprint(root) != before


def test_without_git_the_same_paths_are_walked(fake_repo, tmp_path):
    with_git = P.code_fingerprint(str(fake_repo))
    plain = tmp_path / "plain"
    shutil.copytree(fake_repo, plain, ignore=shutil.ignore_patterns(".git"))
    assert P.covered_files(str(plain))[0] == P.covered_files(str(fake_repo))[0]
    assert P.code_fingerprint(str(plain)) == with_git
    assert P.git_state(str(plain)) == {"git_commit": None, "git_dirty": None, "git_modified": []}


def test_dirty_means_tracked_files_changed(fake_repo):
    root = str(fake_repo)
    s = P.git_state(root)
    assert s["git_dirty"] is False and re.fullmatch(r"[0-9a-f]{40}", s["git_commit"])
    (fake_repo / "src" / "rl2" / "new.py").write_text("x\n")  # untracked: not dirty
    assert P.git_state(root)["git_dirty"] is False
    (fake_repo / "docs" / "d.md").write_text("edited\n")  # tracked, though not in the fingerprint
    s = P.git_state(root)
    assert s["git_dirty"] is True and s["git_modified"] == ["docs/d.md"]


def test_provenance_of_the_fake_checkout_through_the_module_path(fake_repo, monkeypatch):
    monkeypatch.setattr(P, "__file__", str(fake_repo / "src" / "rl2" / "provenance.py"))
    p = P.provenance(["x"])
    assert p["repo_root"] == os.path.realpath(fake_repo) and p["git_dirty"] is False
    assert p["code_fingerprint"] == P.code_fingerprint(str(fake_repo))
    monkeypatch.setattr(P, "__file__", "/nowhere/lib/python3/dist-packages/rl2/provenance.py")
    p = P.provenance(["x"])
    assert p["repo_root"] is None and p["git_commit"] is None and p["code_fingerprint"] is None


def test_check_same_code_names_the_files_and_their_code():
    a = {"code_fingerprint": "a" * 64, "git_commit": "1" * 40, "git_dirty": False, "machine": {"cpu": "X"}}
    b = {"code_fingerprint": "b" * 64, "git_commit": "2" * 40, "git_dirty": True, "machine": {"cpu": "X"}}
    assert P.check_same_code([a, dict(a)], ["one.csv", "two.csv"]) is None
    with pytest.raises(P.MixedCodeError) as e:
        P.check_same_code([a, b], ["one.csv", "two.csv"])
    msg = str(e.value)
    assert "one.csv" in msg and "two.csv" in msg and "a" * 12 in msg and "b" * 12 in msg
    assert "1" * 10 in msg and "(dirty)" in msg
    with pytest.raises(P.MixedCodeError, match="no provenance.*old.csv"):
        P.check_same_code([a, None], ["one.csv", "old.csv"])
    assert P.compare(a, dict(a)) == {}
    assert set(P.compare(a, b)) == {"code_fingerprint", "git_commit", "git_dirty"}
    assert "code_fingerprint" in P.compare(a, None)


def test_records_of_joined_files_point_at_their_sources(tmp_path):
    own = {"code_fingerprint": "j" * 64}
    src1, src2 = {"code_fingerprint": "a" * 64}, {"code_fingerprint": "b" * 64}
    csv_path = tmp_path / "episodes.csv"
    csv_path.write_text("method\n")
    P.write_sidecar(str(csv_path), own, sources=[{"file": "x.csv", "provenance": src1},
                                                 {"file": "y.csv", "provenance": src2}])
    record = P.read_record(str(csv_path))
    assert record["file"] == "episodes.csv" and record["provenance"] == own
    assert P.code_of(record, "j.csv") == [{"file": "j.csv <- x.csv", "provenance": src1},
                                          {"file": "j.csv <- y.csv", "provenance": src2}]
    P.write_sidecar(str(csv_path), own, sources=[{"file": "x.csv", "provenance": src1, "model_sha256": "m"},
                                                 {"file": "old.csv", "provenance": None, "model_sha256": ""}])
    assert P.code_of(P.read_record(str(csv_path)), "j.csv") == [
        {"file": "j.csv <- x.csv", "provenance": src1, "model_sha256": "m"},
        {"file": "j.csv <- old.csv", "provenance": None, "model_sha256": ""}]
    js = tmp_path / "r.json"
    js.write_text(json.dumps({"provenance": src1, "x": 1}))
    assert P.code_of(P.read_record(str(js)), "r.json") == [{"file": "r.json", "provenance": src1}]
    (tmp_path / "old.json").write_text("{}")
    assert P.read_record(str(tmp_path / "old.json")) is None
    assert P.code_of(None, "old.json") == [{"file": "old.json", "provenance": None}]


def test_markdown_footer_and_png_metadata():
    p = P.provenance(["python", "-m", "rl2.eval.bench"])
    footer = P.markdown_footer(p)
    assert p["git_commit"] in footer and p["code_fingerprint"] in footer and "`python -m rl2.eval.bench`" in footer
    assert ("dirty tree" if p["git_dirty"] else "clean tree") in footer
    two = P.markdown_footer(p, [("a.csv", p), ("old.csv", None)])
    assert "Source a.csv: code " in two and "Source old.csv: no provenance." in two
    meta = P.png_metadata(p)
    assert json.loads(meta["Comment"].split(" ", 2)[2]) == p


def test_command_line_tool_records_into_a_json(tmp_path):
    f = tmp_path / "model.json"
    f.write_text(json.dumps({"seed": 1}))
    r = subprocess.run([sys.executable, "-m", "rl2.provenance", "--into", str(f), "--key", "finalize", "--",
                        "tools/finalize_model.sh", "runs/x", "dwa.json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    doc = json.loads(f.read_text())
    assert doc["seed"] == 1 and doc["finalize"]["argv"] == ["tools/finalize_model.sh", "runs/x", "dwa.json"]
    assert re.fullmatch(r"[0-9a-f]{64}", doc["finalize"]["code_fingerprint"])
    r = subprocess.run([sys.executable, "-m", "rl2.provenance"], capture_output=True, text=True)
    assert r.returncode == 0 and json.loads(r.stdout)["command"] == "python -m rl2.provenance"


def test_plain_types_that_a_weights_only_checkpoint_accepts():
    """model.pt keeps model.json's meta, provenance included: torch.load(weights_only=True) must
    read it (torch.__version__ is a TorchVersion, which it refuses)."""
    import io
    torch = pytest.importorskip("torch")
    p = P.provenance()
    assert type(p["machine"]["torch"]) is str
    buf = io.BytesIO()
    torch.save({"meta": {"provenance": p}}, buf)
    buf.seek(0)
    assert torch.load(buf, weights_only=True)["meta"]["provenance"] == p
