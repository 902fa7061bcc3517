#!/usr/bin/env python3
"""Summarizes JUnit XML results of every test kind (gtest, rostest, pytest) in one line.

Prints a per-kind count and a final line `N passed, N failed, N skipped`; exits 1 when a
test failed or errored, when a results file cannot be parsed, or when an --expect'ed kind
produced no results at all (a test binary that never ran counts as a failure).
"""

import argparse
import glob
import os
import sys
import xml.etree.ElementTree as ET

KINDS = {"gtest": ("gtest-",), "rostest": ("rosunit-", "rostest-"), "pytest": ("pytest-",)}


def kind_of(filename: str) -> str:
    for kind, prefixes in KINDS.items():
        if filename.startswith(prefixes):
            return kind
    return ""


def count_file(path: str):
    """Returns (passed, failed, skipped, failed test names) for one JUnit file."""
    root = ET.parse(path).getroot()
    passed = failed = skipped = 0
    names = []
    for case in root.iter("testcase"):
        name = f"{case.get('classname', '')}.{case.get('name', '')}"
        if case.find("failure") is not None or case.find("error") is not None:
            failed += 1
            names.append(name)
        elif case.find("skipped") is not None:
            skipped += 1
        else:
            passed += 1
    # A suite-level error with no test cases (e.g. a crashed binary) is a failure too.
    if passed + failed + skipped == 0:
        errors = sum(int(s.get("errors", 0) or 0) + int(s.get("failures", 0) or 0) for s in root.iter("testsuite"))
        if errors or root.get("errors") not in (None, "0"):
            failed += max(errors, 1)
            names.append(os.path.basename(path))
    return passed, failed, skipped, names


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("results_dir")
    ap.add_argument("--expect", action="append", default=[], choices=sorted(KINDS),
                    help="a kind that must have produced results")
    args = ap.parse_args()

    totals = {k: [0, 0, 0] for k in KINDS}
    failures = []
    bad_files = []
    for path in sorted(glob.glob(os.path.join(args.results_dir, "**", "*.xml"), recursive=True)):
        kind = kind_of(os.path.basename(path))
        if not kind:
            continue
        try:
            p, f, s, names = count_file(path)
        except ET.ParseError as e:
            bad_files.append(f"{path}: {e}")
            continue
        if os.path.basename(path).startswith("rostest-"):
            # rostest-*.xml holds one wrapper case per <test> tag; the real cases are in the
            # rosunit-*.xml files its test nodes write. Count only failing wrappers (a test
            # node that crashed or timed out before writing results).
            p = s = 0
        totals[kind][0] += p
        totals[kind][1] += f
        totals[kind][2] += s
        failures += [f"{kind}: {n}" for n in names]

    ok = True
    for kind, (p, f, s) in totals.items():
        print(f"  {kind:8s} {p} passed, {f} failed, {s} skipped")
    for kind in args.expect:
        if sum(totals[kind]) == 0:
            print(f"  {kind}: no results found in {args.results_dir}", file=sys.stderr)
            ok = False
    for b in bad_files:
        print(f"  unreadable result file {b}", file=sys.stderr)
        ok = False
    for name in failures:
        print(f"  FAILED {name}")
    passed = sum(t[0] for t in totals.values())
    failed = sum(t[1] for t in totals.values()) + len(bad_files)
    skipped = sum(t[2] for t in totals.values())
    if not ok and failed == 0:
        failed = 1  # a missing kind counts as a failure
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    return 0 if ok and failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
