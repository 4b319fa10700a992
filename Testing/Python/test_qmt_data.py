# SPDX-License-Identifier: BSD-3-Clause
"""The bundled qmt full-body recording (Data/qmt-full-body) against its source.

1. The Motion-BIDS files themselves: re-running Scripts/convert_qmt_to_bids.py
   on the bundled source copy reproduces them byte for byte; channels.tsv and
   the sidecars say what the spec and the README promise.
2. Read through the plugin's MotionBIDSReader proxy and fetched: all 16
   tracked points with ACCEL (3), GYRO (3), ORNT (4, w,x,y,z), 10,000 rows,
   time = i/100 s, SamplingFrequency 100 in field data, and every value equal
   (bit for bit) to the .mat file loaded with scipy (the independent reference).

Part 2 is skipped (exit 77, after part 1 has passed) only when the plugin has
no MotionBIDSReader proxy.
"""
import csv
import filecmp
import hashlib
import json
import os
import tempfile

import imutest

import numpy as np
import scipy.io

chk = imutest.Checker("test_qmt_data")

DATASET = os.path.join(imutest.DATA_DIR, "qmt-full-body")
MOTION_DIR = os.path.join(DATASET, "sub-01", "motion")
STEM = "sub-01_task-fullbody_tracksys-imu"
MOTION_TSV = os.path.join(MOTION_DIR, STEM + "_motion.tsv")
SOURCE = os.path.join(DATASET, "sourcedata", "full_body_example_data.mat")

# Source struct -> tracked point (the README's table, written out here again).
POINTS = {
    "hip": "pelvis", "lower_back": "lower_back", "upper_back": "sternum", "head": "head",
    "upper_arm_left": "upper_arm_left", "forearm_left": "forearm_left", "hand_left": "hand_left",
    "upper_arm_right": "upper_arm_right", "forearm_right": "forearm_right", "hand_right": "hand_right",
    "upper_leg_left": "upper_leg_left", "lower_leg_left": "lower_leg_left", "foot_left": "foot_left",
    "upper_leg_right": "upper_leg_right", "lower_leg_right": "lower_leg_right", "foot_right": "foot_right",
}
FIELDS = {"ACCEL": ("acc", 3, "m/s^2"), "GYRO": ("gyr", 3, "rad/s"), "ORNT": ("quat", 4, "n/a")}

mat = scipy.io.loadmat(SOURCE)
N = mat["t"].size
chk.check(N == 10000, "source has %d samples" % N)

# ------------------------------------------------------------------ 1. files
shared = os.path.join(imutest.SHARED_DATA_DIR, "qmt-full-body", "full_body_example_data.mat")
if os.path.exists(shared):
    chk.check(filecmp.cmp(shared, SOURCE, shallow=False), "sourcedata copy equals the shared original")
with open(SOURCE, "rb") as fh:
    digest = hashlib.sha256(fh.read()).hexdigest()
with open(os.path.join(DATASET, "README"), encoding="utf-8") as fh:
    readme = fh.read()
chk.check(digest in readme, "README quotes the source's SHA-256")
chk.check("MIT License" in readme and "Copyright (c) 2021 Bo Yang" in readme
          and "THE SOFTWARE IS PROVIDED \"AS IS\"" in readme, "README carries the MIT license text")

# The committed output is what the converter makes (deterministic, up to date).
converter = imutest.load_script("convert_qmt_to_bids")
with tempfile.TemporaryDirectory() as tmp:
    converter.convert(SOURCE, tmp)
    made = sorted(os.path.relpath(os.path.join(d, f), tmp) for d, _, fs in os.walk(tmp) for f in fs)
    bundled = sorted(os.path.relpath(os.path.join(d, f), DATASET) for d, _, fs in os.walk(DATASET) for f in fs)
    chk.check(made == bundled, "converter makes exactly the bundled files: %s vs %s" % (made, bundled))
    for rel in made:
        chk.check(filecmp.cmp(os.path.join(tmp, rel), os.path.join(DATASET, rel), shallow=False),
                  "re-converted %s is byte-identical" % rel)

with open(os.path.join(MOTION_DIR, STEM + "_channels.tsv"), newline="", encoding="utf-8") as fh:
    channels = list(csv.DictReader(fh, delimiter="\t"))
chk.check(len(channels) == 160, "160 channels, got %d" % len(channels))
for col in ("name", "component", "type", "tracked_point", "units", "sampling_frequency"):
    chk.check(channels and col in channels[0], "channels.tsv has column %s" % col)
expected_rows = []
for src, point in POINTS.items():
    for btype, (_, nc, unit) in FIELDS.items():
        comps = ["quat_w", "quat_x", "quat_y", "quat_z"] if btype == "ORNT" else ["x", "y", "z"]
        for comp in comps:
            expected_rows.append(("%s_%s_%s" % (point, btype, comp.replace("quat_", "")), comp, btype, point, unit))
got_rows = [(c["name"], c["component"], c["type"], c["tracked_point"], c["units"]) for c in channels]
chk.check(sorted(got_rows) == sorted(expected_rows), "channel names/components/types/points/units as specified")
chk.check(all(c["sampling_frequency"] == "100.0" for c in channels), "every channel at 100 Hz")

with open(os.path.join(MOTION_DIR, STEM + "_motion.json"), encoding="utf-8") as fh:
    sidecar = json.load(fh)
for key, value in (("SamplingFrequency", 100), ("MotionChannelCount", 160), ("ACCELChannelCount", 48),
                   ("GYROChannelCount", 48), ("ORNTChannelCount", 64), ("TrackedPointsCount", 16),
                   ("RecordingDuration", 100), ("SamplingFrequencyEffective", 100), ("TaskName", "fullbody")):
    chk.check(sidecar.get(key) == value, "motion.json %s = %r, expected %r" % (key, sidecar.get(key), value))
for key in ("TrackingSystemName", "Manufacturer", "TaskDescription"):
    chk.check(bool(sidecar.get(key)), "motion.json has %s" % key)
with open(os.path.join(DATASET, "dataset_description.json"), encoding="utf-8") as fh:
    description = json.load(fh)
chk.check(description.get("License") == "MIT" and description.get("DatasetType") == "raw"
          and description.get("BIDSVersion", "").startswith("1.9"), "dataset_description License/DatasetType/BIDSVersion")
chk.check(any("dlaidig/qmt" in str(s) for s in description.get("SourceDatasets", [])), "SourceDatasets cites qmt")

# ------------------------------------------------------------------ 2. reader
imutest.load_plugin(globals())
import imumocap  # noqa: E402

# A plugin built without the Readers module may still carry its XML; creating
# the proxy would then abort, so the wrapped class is checked as well.
if "MotionBIDSReader" not in globals() or not hasattr(imumocap, "vtkMotionBIDSReader"):
    print("test_qmt_data: %d file checks, %d failed" % (chk.count, chk.failures))
    if chk.failures:
        chk.done()
    imutest.skip("the plugin has no MotionBIDSReader proxy (the reader is not built)")

from paraview import servermanager  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

reader = MotionBIDSReader(FileName=MOTION_TSV)  # noqa: F821 (defined by the plugin)
reader.UpdatePipeline()
table = servermanager.Fetch(reader)
chk.check(table is not None and table.IsA("vtkTable"), "the reader gives a vtkTable")

rows = table.GetNumberOfRows()
chk.check(rows == N, "row count %d, expected %d" % (rows, N))
time = table.GetColumnByName("time")
if chk.check(time is not None and time.GetNumberOfComponents() == 1, "1-component time column"):
    t = vtk_to_numpy(time).astype(float)
    expected_t = np.arange(N) / 100.0
    err = np.max(np.abs(t - expected_t)) if t.size == N else float("inf")
    # i/100 computed by the reader may differ from numpy's in the last bit only.
    chk.check(err <= 1e-12, "time = i/100 (max deviation %g s)" % err)

fs = table.GetFieldData().GetArray("SamplingFrequency")
chk.check(fs is not None and fs.GetValue(0) == 100.0, "field data SamplingFrequency = 100")

names = {table.GetColumnName(i) for i in range(table.GetNumberOfColumns())}
chk.check(not any(n.endswith("_MAGN") for n in names), "no MAGN arrays (the source has no magnetometer)")
for src, point in POINTS.items():
    for btype, (field, nc, _) in FIELDS.items():
        name = "%s_%s" % (point, btype)
        arr = table.GetColumnByName(name)
        if not chk.check(arr is not None, "array %s present" % name):
            continue
        if not chk.check(arr.GetNumberOfComponents() == nc, "%s has %d components" % (name, nc)):
            continue
        if btype == "ORNT":
            comps = [arr.GetComponentName(c) for c in range(4)]
            chk.check(comps in ([None] * 4, ["w", "x", "y", "z"]), "%s component names %s" % (name, comps))
        got = vtk_to_numpy(arr).reshape(-1, nc)
        ref = mat[src][0, 0][field]
        same = got.shape == ref.shape and got.dtype == np.float64 and np.array_equal(got, ref)
        if not same and got.shape == ref.shape:
            bad = np.argwhere(got != ref)
            detail = "first difference at row %d comp %d: %r vs %r" % (
                bad[0][0], bad[0][1], got[tuple(bad[0])], ref[tuple(bad[0])]) if len(bad) else "dtype %s" % got.dtype
        else:
            detail = "shape %s vs %s" % (got.shape, ref.shape)
        chk.check(same, "%s equals the .mat's %s.%s exactly (%s)" % (name, src, field, "" if same else detail))

chk.done()
