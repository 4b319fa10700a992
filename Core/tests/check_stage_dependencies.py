#!/usr/bin/env python3
"""Checks the layering of the Core: a file of a stage includes headers of its
own stage and of the stages below it only (Core/README.md). The tests of a
stage may also use the virtual subject (imu/sim/) as their reference signal:
it is the project's test bench, built from the body model with analytic
signals, not from the stage under test. Exits 1 naming every include that
goes up, 0 when there is none.

Usage: check_stage_dependencies.py <Core folder>
"""
import os
import re
import sys

# Bottom to top; a stage may use every stage before it in this list.
ORDER = ["base", "io", "conditioning", "fusion", "body", "optical", "sim", "live", "live/usb", "testing"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"imu/([a-z/]+)/[A-Za-z0-9_]+\.h"', re.M)


def stage_of(relative):
    """The stage of a path below include/imu/, src/ or tests/ (longest match)."""
    best = None
    for s in ORDER:
        if relative == s or relative.startswith(s + "/"):
            if best is None or len(s) > len(best):
                best = s
    return best


def main(core):
    problems = []
    checked = 0
    for top in ("include/imu", "src", "tests"):
        root = os.path.join(core, top)
        for folder, _, files in os.walk(root):
            relative = os.path.relpath(folder, root)
            stage = stage_of(relative.replace(os.sep, "/"))
            if stage is None:
                continue  # tests/ itself: shared test support
            for f in files:
                if not f.endswith((".h", ".cpp")):
                    continue
                path = os.path.join(folder, f)
                with open(path, encoding="utf-8", errors="replace") as fh:
                    text = fh.read()
                checked += 1
                for m in INCLUDE.finditer(text):
                    used = stage_of(m.group(1))
                    if used is None:
                        problems.append("%s: includes imu/%s/, which is no stage" % (path, m.group(1)))
                    elif top == "tests" and used == "sim":
                        continue  # the reference signal of the tests
                    elif ORDER.index(used) > ORDER.index(stage):
                        problems.append("%s (stage %s) includes imu/%s/ (stage %s, above it)"
                                        % (path, stage, m.group(1), used))
    for p in problems:
        print("FAIL:", p)
    print("check_stage_dependencies: %d files, %d includes going up" % (checked, len(problems)))
    return 1 if problems or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")))
