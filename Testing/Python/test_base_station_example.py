"""Runs Examples/live_stream.py (the issue's pvpython example) for 2 s with the
Simulated driver in a separate pvpython and checks that it exits cleanly and
leaves a Motion-BIDS recording the MotionBIDSReader proxy reads, with as
many rows as the example reports and time = row / 60 Hz."""
import os
import re
import shutil
import subprocess
import sys

import imutest

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402

check = imutest.Checker("test_base_station_example")
pvpython = shutil.which("pvpython")
if pvpython is None:
    imutest.skip("pvpython not found")
out_dir = os.path.join(imutest.OUTPUT_DIR, "live_stream_example")
shutil.rmtree(out_dir, ignore_errors=True)
script = os.path.join(imutest.SOURCE_DIR, "Examples", "live_stream.py")
run = subprocess.run([pvpython, "--force-offscreen-rendering", script, "--seconds", "2", "--out", out_dir,
                      "--build", imutest.BUILD_DIR], capture_output=True, text=True, timeout=120)
sys.stdout.write(run.stdout)
sys.stdout.write(run.stderr)
check.check(run.returncode == 0, "the example exits 0 (got %d)" % run.returncode)
m = re.search(r"recorded (\d+) samples to (\S+)", run.stdout)
if check.check(m is not None, "the example reports its recording"):
    rows, path = int(m.group(1)), m.group(2)
    check.check(rows > 0, "samples were recorded (%d)" % rows)
    check.check(os.path.isfile(path) and path.startswith(out_dir), "recording inside --out: %s" % path)
    table = servermanager.Fetch(MotionBIDSReader(FileName=path))  # noqa: F821
    check.check(table.GetNumberOfRows() == rows, "file rows %d == reported %d" % (table.GetNumberOfRows(), rows))
    t = table.GetColumnByName("time")
    check.check(t is not None and abs(t.GetValue(rows - 1) - (rows - 1) / 60.0) < 1e-12, "time = row / 60 Hz")
    check.check(table.GetColumnByName("pelvis_ACCEL") is not None, "the 16 points' signals (pelvis_ACCEL)")
check.done()
