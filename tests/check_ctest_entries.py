#!/usr/bin/env python3
"""Every CTest entry of a doctest binary runs exactly one doctest case, and every case has its entry.

A test name that CMake or doctest mangles (a ';' splits it into several CTest entries, a ',' into
several doctest filters) registers entries that select no case; doctest then runs nothing and exits
0, and CTest reports a pass. This check fails with the names of such entries. It also checks that
every case of the doctest test suite "slow" carries the CTest label "slow" (a comma in a name once
lost it), and lists the entries that are not doctest cases.

Usage: check_ctest_entries.py BUILD_DIR [CTEST]
"""
import collections
import json
import subprocess
import sys


def listed(command):
    """The case names that `command --list-test-cases` prints (doctest's framing lines dropped)."""
    out = subprocess.run(command + ["--list-test-cases"], capture_output=True, text=True, check=True).stdout
    return [line for line in out.splitlines() if line.strip() and not line.startswith(("[doctest]", "===="))]


def main(build_dir, ctest="ctest"):
    shown = subprocess.run([ctest, "--test-dir", build_dir, "--show-only=json-v1"], capture_output=True,
                           text=True, check=True).stdout
    tests = json.loads(shown).get("tests", [])
    problems = []
    entries = collections.defaultdict(list)  # binary -> [(entry name, selected cases, labels)]
    others = []
    for test in tests:
        command = test.get("command") or []
        if not any(arg.startswith("--test-case=") for arg in command):
            others.append(test["name"])
            continue
        labels = next((p["value"] for p in test.get("properties", []) if p["name"] == "LABELS"), [])
        selected = listed(command)
        entries[command[0]].append((test["name"], selected, labels))
        if len(selected) != 1:
            problems.append(f"CTest entry '{test['name']}' selects {len(selected)} doctest cases, not 1")
    cases_total = 0
    for binary, rows in sorted(entries.items()):
        cases = listed([binary])
        cases_total += len(cases)
        covered = collections.Counter(name for _, selected, _ in rows for name in selected)
        for case in cases:
            if covered[case] != 1:
                problems.append(f"{binary}: doctest case '{case}' is run by {covered[case]} CTest entries, not 1")
        slow = set(listed([binary, "--test-suite=slow"]))
        for name, selected, labels in rows:
            if len(selected) == 1 and selected[0] in slow and "slow" not in labels:
                problems.append(f"CTest entry '{name}' is in the doctest suite 'slow' but lacks the label 'slow'")
        if len(rows) != len(cases):
            problems.append(f"{binary}: {len(rows)} CTest entries for {len(cases)} doctest cases")
    doctest_entries = sum(len(rows) for rows in entries.values())
    print(f"{doctest_entries} CTest entries for {cases_total} doctest cases in {len(entries)} binaries, "
          f"{len(others)} other entries: {', '.join(others)}")
    for problem in problems:
        print("error:", problem)
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: check_ctest_entries.py BUILD_DIR [CTEST]")
    sys.exit(main(*sys.argv[1:]))
