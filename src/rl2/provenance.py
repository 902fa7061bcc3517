"""Where a results file came from: the code, the command and the machine that made it.

    from rl2.provenance import provenance
    doc = {"provenance": provenance(), ...}            (JSON results: a top-level object)
    write_sidecar("runs/x/episodes.csv", provenance())  (CSV results: episodes.csv.provenance.json)
    with recorded_output("docs/bench/x.txt"): ...       (printed figures: the text and its sidecar)
    python -m rl2.provenance                            (prints this checkout's provenance)
    python -m rl2.provenance --into model.json --key finalize -- tools/finalize_model.sh RUN DWA

provenance() gives
- git_commit: HEAD's full hash (None outside a git checkout, or where git is missing);
- git_dirty: whether tracked files differ from HEAD (`git status --porcelain
  --untracked-files=no` is not empty; None outside git); git_modified lists them (at most
  MAX_LISTED). Untracked files do not make a tree dirty, but those under the covered paths
  are in the fingerprint and listed in untracked;
- code_fingerprint: sha256 over the covered files as they are in the working tree (so it
  also sees uncommitted changes): every file git would commit (tracked, or untracked and
  not ignored) under include/, src/, scripts/, tools/ (the studies), config/, maps/, cfg/
  and CMakeLists.txt, and the weights under models/ (*.pt, *.safetensors; not models/'s
  model.json, eval.json or CSVs, which are results). Each file enters as its path relative to the repository
  root and the sha256 of its bytes, in sorted path order; a deleted file drops out. Not
  covered: the build (compiled libraries: rl2.eval.bench's code_sha256 hashes those for its
  resume log), a --model outside models/ (writers record its sha256 apart), data read from
  ../shared/data, installed packages (their versions are in machine). Outside git the
  same paths are walked (hidden names, __pycache__ and *.pyc left out);
- command: the full command line as a shell-quoted string, argv the same as a list, cwd
  the directory it ran in (relative to the repository root when inside it);
  `python -m rl2.eval.bench ...` is written as such whatever the interpreter's path, a script
  inside the repository by its path from the root (scripts/bench_report ...);
- machine: hostname, CPU model, logical and usable cores, architecture, OS, Python, numpy
  and torch versions (read from the package metadata: torch is not imported);
- time: when, UTC, ISO 8601; repo_root: the checkout (found from this file's path, not
  the working directory).

The git calls take no optional locks (`git --no-optional-locks`), so they never hold
.git/index.lock against a `git add` running beside them.

compare() and check_same_code() tell whether results came from the same code;
scripts/bench_report refuses to join files whose code differs unless told to.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import shlex
import socket
import subprocess
import sys
from datetime import datetime, timezone
from importlib.metadata import PackageNotFoundError, version
from typing import Dict, List, Optional, Sequence, Tuple

VERSION = 1  # of this dictionary's layout
COVERED = ("include", "src", "scripts", "tools", "config", "maps", "cfg", "CMakeLists.txt")  # every file under these
MODEL_DIR = "models"  # only the weights under it (the rest are results)
MODEL_WEIGHTS = (".pt", ".safetensors")
MAX_LISTED = 20  # git_modified / untracked list at most this many paths
SIDECAR = ".provenance.json"  # a CSV's provenance: <file>.provenance.json beside it


class MixedCodeError(ValueError):
    """Results to be joined came from different code, or some do not say where they came from."""


# ---------------------------------------------------------------- the checkout

def repo_root() -> Optional[str]:
    """The repository this module belongs to (src/rl2/provenance.py -> the root), or None
    when the package is installed elsewhere (no package.xml and CMakeLists.txt two levels up)."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
    if os.path.isfile(os.path.join(root, "package.xml")) and os.path.isfile(os.path.join(root, "CMakeLists.txt")):
        return root
    return None


def _git(root: str, *args: str) -> Optional[str]:
    """git's stdout in `root`, None where git is missing or fails (not a checkout, or one git
    will not read)."""
    try:
        r = subprocess.run(["git", "--no-optional-locks", "-C", root, *args], capture_output=True, timeout=20)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.decode("utf-8", "surrogateescape") if r.returncode == 0 else None


def _covered(path: str) -> bool:
    """Whether a path (relative to the root, '/'-separated) is in the fingerprint."""
    top = path.split("/", 1)[0]
    if top == MODEL_DIR:
        return path.endswith(MODEL_WEIGHTS)
    return top in COVERED


def _walk(root: str) -> List[str]:
    """The covered files without git: every file under the covered paths but hidden ones,
    __pycache__ and *.pyc."""
    out = []
    for top in COVERED + (MODEL_DIR,):
        p = os.path.join(root, top)
        if os.path.isfile(p):
            out.append(top)
        for d, dirs, names in os.walk(p):
            dirs[:] = sorted(x for x in dirs if not x.startswith(".") and x != "__pycache__")
            for n in names:
                if not n.startswith(".") and not n.endswith(".pyc"):
                    out.append(os.path.relpath(os.path.join(d, n), root).replace(os.sep, "/"))
    return out


def covered_files(root: str) -> Tuple[List[str], List[str]]:
    """(the fingerprint's files, relative to root and sorted; those of them git does not track)."""
    listed = _git(root, "ls-files", "-z", "-t", "--cached", "--others", "--exclude-standard", "--",
                  *COVERED, MODEL_DIR)
    if listed is None:
        return sorted(p for p in _walk(root) if _covered(p)), []
    entries = [(e[0], e[2:]) for e in listed.split("\0") if len(e) > 2]  # "<tag> <path>"; "?": untracked
    files = sorted({p for _, p in entries if _covered(p)})
    return files, sorted({p for tag, p in entries if tag == "?" and _covered(p)})


def _file_digest(path: str) -> Optional[str]:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        return None  # listed by git but deleted in the working tree
    return h.hexdigest()


def file_sha256(path: Optional[str]) -> str:
    """The sha256 of a file's bytes ("" for no path): a model a results file names."""
    if not path:
        return ""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def code_fingerprint(root: Optional[str] = None, files: Optional[Sequence[str]] = None) -> Optional[str]:
    """sha256 over the covered files of the working tree at `root` (default: this checkout;
    None when there is none): each file's relative path and content digest, in path order."""
    root = root or repo_root()
    if root is None:
        return None
    if files is None:
        files, _ = covered_files(root)
    h = hashlib.sha256()
    for rel in files:
        digest = _file_digest(os.path.join(root, rel))
        if digest is not None:
            h.update(rel.encode("utf-8", "surrogateescape") + b"\0" + digest.encode() + b"\n")
    return h.hexdigest()


def git_state(root: Optional[str] = None) -> dict:
    """{git_commit, git_dirty, git_modified}: HEAD and the tracked files that differ from it
    (None, None, [] outside a git checkout)."""
    root = root or repo_root()
    head = _git(root, "rev-parse", "--verify", "HEAD") if root else None
    if head is None:
        return {"git_commit": None, "git_dirty": None, "git_modified": []}
    status = _git(root, "status", "--porcelain", "--untracked-files=no") or ""
    modified = [line[3:] for line in status.splitlines() if line.strip()]
    return {"git_commit": head.strip(), "git_dirty": bool(modified), "git_modified": _capped(modified)}


def _capped(paths: List[str]) -> List[str]:
    return paths if len(paths) <= MAX_LISTED else paths[:MAX_LISTED] + [f"... {len(paths) - MAX_LISTED} more"]


# ---------------------------------------------------------------- the command and the machine

def command_line(argv: Optional[Sequence[str]] = None) -> List[str]:
    """The command line as a list: argv itself when given (program first), else sys.argv
    with `python -m MODULE` for a module run with -m and a script inside the repository by
    its path from the root."""
    if argv is not None:
        return [str(a) for a in argv]
    args = list(sys.argv)
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    name = getattr(spec, "name", None)
    if name:
        if name.endswith(".__main__"):
            name = name[: -len(".__main__")]
        return ["python", "-m", name, *args[1:]]
    if not args:
        return ["python"]
    prog, root = args[0], repo_root()
    if prog and prog != "-c" and root is not None:
        real = os.path.realpath(prog)
        if real.startswith(root + os.sep):
            prog = os.path.relpath(real, root)
    return [prog, *args[1:]] if prog not in ("", "-c") else ["python", *([prog] if prog else []), *args[1:]]


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo (platform.processor() where it has none)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith(("model name", "Model", "cpu model")):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _version(package: str) -> Optional[str]:
    mod = sys.modules.get(package)
    if mod is not None and isinstance(getattr(mod, "__version__", None), str):
        return str(mod.__version__)  # a plain str (torch's is a TorchVersion, which torch.load(weights_only) refuses)
    try:
        return version(package)
    except (ImportError, PackageNotFoundError, ValueError):
        return None


def machine() -> dict:
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    return {"hostname": socket.gethostname(), "cpu": cpu_model(), "logical_cpus": os.cpu_count(),
            "usable_cpus": usable, "arch": platform.machine(), "os": platform.platform(),
            "python": platform.python_version(), "numpy": _version("numpy"), "torch": _version("torch")}


# ---------------------------------------------------------------- the record

def provenance(argv: Optional[Sequence[str]] = None) -> dict:
    """Where results made now come from (see the module's docstring). argv: the command line,
    program first (default: this process's, see command_line())."""
    root = repo_root()
    cmd = command_line(argv)
    cwd = os.getcwd()
    if root is not None and (cwd == root or cwd.startswith(root + os.sep)):
        cwd = os.path.relpath(cwd, root)
    out = {"provenance_version": VERSION}
    out.update(git_state(root) if root else {"git_commit": None, "git_dirty": None, "git_modified": []})
    if root is not None:
        files, untracked = covered_files(root)
        out["code_fingerprint"] = code_fingerprint(root, files)
        out["untracked"] = _capped(untracked)
    else:
        out["code_fingerprint"], out["untracked"] = None, []
    out.update({"command": shlex.join(cmd), "argv": cmd, "cwd": cwd, "machine": machine(),
                "time": datetime.now(timezone.utc).isoformat(timespec="seconds"), "repo_root": root})
    return json.loads(json.dumps(out))  # plain JSON types only (it also goes into torch checkpoints)


def short(prov: Optional[dict]) -> str:
    """One line for messages: "code 1a2b3c4d5e6f, commit 0123abcd (dirty) on HOST"."""
    if not prov:
        return "no provenance"
    commit = prov.get("git_commit")
    state = "" if prov.get("git_dirty") is None else (" (dirty)" if prov.get("git_dirty") else " (clean)")
    host = (prov.get("machine") or {}).get("hostname")
    return (f"code {str(prov.get('code_fingerprint'))[:12]}, commit {commit[:10] if commit else 'unknown'}{state}"
            + (f" on {host}" if host else ""))


def markdown_footer(prov: dict, sources: Optional[Sequence[Tuple[str, Optional[dict]]]] = None) -> str:
    """The lines a markdown table written by code ends with: commit, dirty, fingerprint and
    command (and, for a table of joined runs, each source's code)."""
    dirty = {True: "dirty tree", False: "clean tree", None: "no git"}[prov.get("git_dirty")]
    lines = [f"Provenance: commit {prov.get('git_commit') or 'unknown'} ({dirty}), code fingerprint "
             f"{prov.get('code_fingerprint')}, {prov.get('machine', {}).get('cpu', '?')}, {prov.get('time')}; "
             f"`{prov.get('command')}`."]
    for name, p in sources or ():
        lines.append(f"Source {name}: " + (f"{short(p)}; `{p.get('command')}`." if p else "no provenance."))
    return "\n".join(lines) + "\n"


def png_metadata(prov: dict) -> Dict[str, str]:
    """savefig(..., metadata=png_metadata(prov)): the provenance as a PNG text chunk."""
    return {"Comment": "rl2 provenance " + json.dumps(prov, separators=(",", ":"))}


# ---------------------------------------------------------------- files

def sidecar_path(path: str) -> str:
    return path + SIDECAR


def write_sidecar(path: str, prov: dict, **extra) -> str:
    """Writes <path>.provenance.json: {"file": the file's name, "provenance": prov, **extra}
    (for CSV results, which keep their plain header so every csv reader goes on working)."""
    out = sidecar_path(path)
    with open(out, "w") as f:
        json.dump({"file": os.path.basename(path), "provenance": prov, **extra}, f, indent=1)
    return out


class recorded_output:
    """`with recorded_output(path):` copies what the block prints to stdout into `path` and, at
    the end, writes its sidecar (write_sidecar) with this process's provenance: for benchmark
    scripts whose results are the figures they print. path None or empty: does nothing."""

    def __init__(self, path: Optional[str], argv: Optional[Sequence[str]] = None):
        self.path, self.argv, self.file, self.stdout = path, argv, None, None

    def write(self, text: str) -> int:
        self.stdout.write(text)
        return self.file.write(text)

    def flush(self) -> None:
        self.stdout.flush()
        self.file.flush()

    def __enter__(self):
        if self.path:
            os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
            self.file, self.stdout = open(self.path, "w"), sys.stdout
            sys.stdout = self
        return self

    def __exit__(self, *exc) -> None:
        if self.file is not None:
            sys.stdout = self.stdout
            self.file.close()
            write_sidecar(self.path, provenance(self.argv))


def read_record(path: str) -> Optional[dict]:
    """The provenance record of a results file: a JSON file's own top level (when it has a
    "provenance" object), else its sidecar's content; None when it has neither."""
    side = sidecar_path(path)
    if os.path.isfile(side):
        with open(side) as f:
            return json.load(f)
    if path.endswith(".json"):
        try:
            with open(path) as f:
                doc = json.load(f)
        except (OSError, ValueError):
            return None
        if isinstance(doc, dict) and isinstance(doc.get("provenance"), dict):
            return doc
    return None


def code_of(record: Optional[dict], name: str = "") -> List[dict]:
    """The code that made a record's results, as [{"file", "provenance", ...}]: its sources (a
    file of joined runs lists them in "sources", with whatever else they recorded; its own
    provenance is only the joiner's), else [{"file": name, "provenance": its own}]; the
    provenance is None for a record without one."""
    if not record or not isinstance(record.get("provenance"), dict):
        return [{"file": name, "provenance": None}]
    sources = record.get("sources")
    if isinstance(sources, list) and sources and all(isinstance(s, dict) for s in sources):
        out = []
        for s in sources:
            sub = f"{name} <- {s.get('file', '?')}" if name else str(s.get("file", "?"))
            inner = code_of(s, sub)
            if len(inner) == 1 and inner[0]["provenance"] is None and "sources" not in s:
                inner = [{**s, "file": sub, "provenance": None}]  # a source without provenance keeps its other keys
            elif len(inner) == 1:
                inner = [{**s, **inner[0]}]
            out += inner
        return out
    return [{"file": name, "provenance": record["provenance"]}]


def compare(a: Optional[dict], b: Optional[dict]) -> Dict[str, Tuple[object, object]]:
    """{field: (a's, b's)} of what differs between two provenances among code_fingerprint,
    git_commit, git_dirty and the machine's cpu (a missing provenance differs in all)."""
    a, b = a or {}, b or {}
    out = {}
    for k in ("code_fingerprint", "git_commit", "git_dirty"):
        if a.get(k) != b.get(k) or (k == "code_fingerprint" and a.get(k) is None):
            out[k] = (a.get(k), b.get(k))
    ca, cb = (a.get("machine") or {}).get("cpu"), (b.get("machine") or {}).get("cpu")
    if ca != cb:
        out["cpu"] = (ca, cb)
    return out


def check_same_code(provs: Sequence[Optional[dict]], names: Sequence[str]) -> None:
    """Raises MixedCodeError naming the files when some have no provenance (or no code
    fingerprint) or their code fingerprints differ; returns None when they all share one."""
    missing = [n for n, p in zip(names, provs) if not p or not p.get("code_fingerprint")]
    groups: Dict[str, List[Tuple[str, dict]]] = {}
    for n, p in zip(names, provs):
        if p and p.get("code_fingerprint"):
            groups.setdefault(p["code_fingerprint"], []).append((n, p))
    problems = []
    if missing:
        problems.append("no provenance (written before provenance was recorded, or its .provenance.json sidecar "
                        "was not copied along): " + ", ".join(missing))
    if len(groups) > 1:
        problems.append(f"{len(groups)} different code fingerprints: " + "; ".join(
            f"{', '.join(n for n, _ in members)}: {short(members[0][1])}" for members in groups.values()))
    if problems:
        raise MixedCodeError("; ".join(problems))


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--into", default="", help="add the provenance to this JSON file (under --key) instead of printing it")
    ap.add_argument("--key", default="provenance", help="the key under which --into records it")
    ap.add_argument("command", nargs=argparse.REMAINDER,
                    help="after --: the command line to record (e.g. a shell script's); default: this one")
    a = ap.parse_args(argv)
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    prov = provenance(cmd or None)
    if not a.into:
        print(json.dumps(prov, indent=1))
        return 0
    with open(a.into) as f:
        doc = json.load(f)
    doc[a.key] = prov
    with open(a.into + ".tmp", "w") as f:
        json.dump(doc, f, indent=2)
    os.replace(a.into + ".tmp", a.into)
    return 0


if __name__ == "__main__":
    sys.exit(main())
