"""Motion-BIDS writer proxy: write a table from pvpython and read it back.

The reference values are the numbers typed into the fixture (read with the
reader proxy) and a table built here by hand; the round trip must be
bit-identical (values, NaN positions, time, units, metadata)."""
import json
import math
import os
import shutil
import struct
import tempfile

import imutest
from imutest import Checker

imutest.load_plugin(globals())

from paraview import servermanager  # noqa: E402
import imumocap  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand, vtkDoubleArray, vtkStringArray  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402

c = Checker("test_motionbids_writer")
DS = os.path.join(imutest.SOURCE_DIR, "Testing", "Data", "motionbids", "ds1")
IMU = os.path.join(DS, "sub-01", "motion", "sub-01_task-walk_tracksys-imu_motion.tsv")
out_root = tempfile.mkdtemp(prefix="imu_bids_writer_", dir=imutest.OUTPUT_DIR if os.path.isdir(imutest.OUTPUT_DIR) else None)


def bits(v):
    return struct.pack("<d", v)


def same(a, b):
    return (math.isnan(a) and math.isnan(b)) or bits(a) == bits(b)


def columns(table):
    out = {}
    for i in range(table.GetNumberOfColumns()):
        a = table.GetColumn(i)
        out[a.GetName()] = [a.GetComponent(r, k) for r in range(a.GetNumberOfTuples())
                            for k in range(a.GetNumberOfComponents())]
    return out


def field_strings(table):
    fd = table.GetFieldData()
    out = {}
    for i in range(fd.GetNumberOfArrays()):
        a = fd.GetAbstractArray(i)
        if a.IsA("vtkStringArray") and a.GetNumberOfValues() == 1:
            out[a.GetName()] = a.GetValue(0)
    return out


# 1. Fixture -> writer proxy -> reader proxy.
src = MotionBIDSReader(FileName=IMU)
original = servermanager.Fetch(src)
target = os.path.join(out_root, "ds", "sub-01", "motion", "sub-01_task-walk_tracksys-imu_motion.tsv")
w = MotionBIDSWriter(Input=src, FileName=target)
w.UpdatePipeline()
c.check(os.path.isfile(target), "motion.tsv written")
sibling = target.replace("_motion.tsv", "_channels.tsv")
sidecar = target.replace("_motion.tsv", "_motion.json")
c.check(os.path.isfile(sibling) and os.path.isfile(sidecar), "channels.tsv and motion.json written")
dd = os.path.join(out_root, "ds", "dataset_description.json")
c.check(os.path.isfile(dd), "dataset_description.json written at the root")
if os.path.isfile(dd):
    d = json.load(open(dd))
    c.check(d.get("BIDSVersion") == "1.9.0" and d.get("DatasetType") == "raw" and "Name" in d,
            "dataset_description fields %s" % d)
meta = json.load(open(sidecar))
c.check(meta.get("SamplingFrequency") == 100 and meta.get("TaskName") == "walk", "sidecar %s" % meta)
c.check(meta.get("TrackingSystemName") == "Xsens MVN Awinda" and meta.get("Manufacturer") == "Xsens",
        "sidecar carries the metadata")
with open(sibling) as f:
    header = f.readline().rstrip("\n").split("\t")
    rows = [line.rstrip("\n").split("\t") for line in f]
c.check(header == ["name", "component", "type", "tracked_point", "units", "sampling_frequency"],
        "channels header %s" % header)
c.check(rows[0][:5] == ["latency", "n/a", "LATENCY", "n/a", "s"], "LATENCY channel first: %s" % rows[0])
c.check(["pelvis_ORNT_quat_w", "quat_w", "ORNT", "pelvis", "n/a", "100"] in rows, "quaternion channel row")
with open(target) as f:
    first = f.readline().rstrip("\n").split("\t")
c.check(len(first) == len(rows) and first[0] == "0", "no header row; first row %s" % first[:3])

back = servermanager.Fetch(MotionBIDSReader(FileName=target))
a, b = columns(original), columns(back)
c.check(sorted(a) == sorted(b), "same columns %s vs %s" % (sorted(a), sorted(b)))
for name in a:
    if name in b:
        c.check(len(a[name]) == len(b[name]) and all(same(x, y) for x, y in zip(a[name], b[name])),
                "%s bit-identical after the round trip" % name)
fa, fb = field_strings(original), field_strings(back)
for k, v in fa.items():
    if k != "SourceFile":
        c.check(fb.get(k) == v, "metadata %s: %r vs %r" % (k, v, fb.get(k)))
c.check(fb.get("SourceFile") == target, "SourceFile is the written file")

# 2. A table built by hand (irregular time, NaN sampling frequency, a 1-component
#    joint angle) written as a second tracking system of the same recording.
table = vtkTable()
time = vtkDoubleArray()
time.SetName("time")
for t in (0.0, 0.1, 0.1 + 1e-9, 0.35):
    time.InsertNextValue(t)
table.AddColumn(time)
knee = vtkDoubleArray()
knee.SetName("knee_left_JNTANG")
for v in (12.5, float("nan"), -3.0000000000000004, 1e-300):
    knee.InsertNextValue(v)
table.AddColumn(knee)
units = vtkStringArray()
units.SetName("Units")
units.SetNumberOfComponents(2)
for s in ("time", "s", "knee_left_JNTANG", "deg"):
    units.InsertNextValue(s)
table.GetFieldData().AddArray(units)
fs = vtkDoubleArray()
fs.SetName("SamplingFrequency")
fs.InsertNextValue(float("nan"))
table.GetFieldData().AddArray(fs)

writer = imumocap.vtkMotionBIDSWriter()
writer.SetInputData(table)
target2 = os.path.join(out_root, "ds", "sub-01", "motion", "sub-01_task-walk_tracksys-angles_motion.tsv")
writer.SetFileName(target2)
writer.SetTrackingSystemName("computed joint angles")
c.check(writer.Write() == 1 and writer.GetErrorCode() == 0, "vtkMotionBIDSWriter.Write() succeeds")
back2 = servermanager.Fetch(MotionBIDSReader(FileName=target2))
t2 = back2.GetColumnByName("time")
k2 = back2.GetColumnByName("knee_left_JNTANG")
c.check(t2 is not None and [bits(t2.GetValue(i)) for i in range(4)] == [bits(time.GetValue(i)) for i in range(4)],
        "irregular time bit-identical")
c.check(k2 is not None and k2.GetNumberOfComponents() == 1 and
        all(same(k2.GetValue(i), knee.GetValue(i)) for i in range(4)), "joint angle bit-identical, NaN kept")
c.check(math.isnan(back2.GetFieldData().GetArray("SamplingFrequency").GetValue(0)), "NaN sampling frequency kept")
c.check(field_strings(back2).get("TrackingSystemName") == "computed joint angles", "TrackingSystemName property")
mc = back2.GetFieldData().GetArray("MissingSamplesCount")
c.check(mc is not None and mc.GetNumberOfTuples() == 1 and mc.GetValue(0) == 1, "one missing sample counted")

# 3. Errors: a file name without tracksys, a table without time.
messages = []


def on_error(obj, event, data=None):
    messages.append(str(data))


on_error.CallDataType = "string0"
writer.AddObserver(vtkCommand.ErrorEvent, on_error)
writer.SetFileName(os.path.join(out_root, "sub-01_task-walk_motion.tsv"))
writer.Write()
c.check(any("tracksys" in m for m in messages) and writer.GetErrorCode() != 0,
        "missing tracksys entity reported: %r" % messages)
del messages[:]
notime = vtkTable()
notime.AddColumn(knee)
writer.SetInputData(notime)
writer.SetFileName(target2)
writer.Write()
c.check(any("time" in m for m in messages) and writer.GetErrorCode() != 0, "missing time column reported: %r" % messages)

shutil.rmtree(out_root, ignore_errors=True)
c.done()
