"""Motion-BIDS reader through the ParaView proxy and the wrapped VTK class.

Expected values are the numbers typed into Testing/Data/motionbids/ds1 (unit
factors from their definitions: 1 g = 9.80665 m/s^2, 1 deg = pi/180 rad)."""
import math
import os
import shutil
import tempfile

import imutest
from imutest import Checker

imutest.load_plugin(globals())

from paraview import servermanager  # noqa: E402
import imumocap  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand  # noqa: E402

c = Checker("test_motionbids_reader")
DS = os.path.join(imutest.SOURCE_DIR, "Testing", "Data", "motionbids", "ds1")
IMU = os.path.join(DS, "sub-01", "motion", "sub-01_task-walk_tracksys-imu_motion.tsv")
OPTICAL = os.path.join(DS, "sub-01", "motion", "sub-01_task-walk_tracksys-optical_motion.tsv")


def close(a, b, tol=1e-12):
    return abs(a - b) <= tol * max(1.0, abs(b))


def field_string(table, name):
    arr = table.GetFieldData().GetAbstractArray(name)
    return arr.GetValue(0) if arr is not None and arr.GetNumberOfValues() > 0 else None


# --- the proxy -------------------------------------------------------------
r = MotionBIDSReader(FileName=IMU)
r.UpdatePipeline()
t = servermanager.Fetch(r)
c.check(t.GetClassName() == "vtkTable", "output is a vtkTable (%s)" % t.GetClassName())
c.check(t.GetNumberOfRows() == 4, "4 rows (%d)" % t.GetNumberOfRows())
names = [t.GetColumnName(i) for i in range(t.GetNumberOfColumns())]
c.check(names == ["time", "pelvis_ACCEL", "pelvis_GYRO", "pelvis_MAGN", "pelvis_ORNT", "foot_left_ACCEL"],
        "columns %s" % names)
time = t.GetColumnByName("time")
c.check([time.GetValue(i) for i in range(4)] == [0 / 100.0, 1 / 100.0, 2 / 100.0, 3 / 100.0], "time = i / 100 Hz")

acc = t.GetColumnByName("pelvis_ACCEL")
c.check(acc.GetNumberOfComponents() == 3, "ACCEL has 3 components")
c.check(acc.GetComponent(0, 0) == 0.1 and acc.GetComponent(3, 2) == 9.82, "ACCEL values as typed")
c.check(math.isnan(acc.GetComponent(2, 1)), "n/a cell is NaN")

gyr = t.GetColumnByName("pelvis_GYRO")
c.check(close(gyr.GetComponent(0, 0), math.pi / 2) and close(gyr.GetComponent(0, 2), -math.pi / 4),
        "deg/s converted to rad/s (%r, %r)" % (gyr.GetComponent(0, 0), gyr.GetComponent(0, 2)))

q = t.GetColumnByName("pelvis_ORNT")
c.check(q.GetNumberOfComponents() == 4, "ORNT has 4 components")
c.check([q.GetComponentName(i) for i in range(4)] == ["w", "x", "y", "z"], "ORNT components w,x,y,z")
c.check([q.GetComponent(3, i) for i in range(4)] == [0.8, 0.0, 0.0, 0.6], "quat_x..quat_w reordered to w..z")

foot = t.GetColumnByName("foot_left_ACCEL")
c.check(close(foot.GetComponent(2, 2), -2 * 9.80665), "g converted with 9.80665 (%r)" % foot.GetComponent(2, 2))

fd = t.GetFieldData()
fs = fd.GetArray("SamplingFrequency")
c.check(fs is not None and fs.GetValue(0) == 100.0, "SamplingFrequency 100 in field data")
c.check(field_string(t, "TrackingSystemName") == "Xsens MVN Awinda", "TrackingSystemName from the subject json")
c.check(field_string(t, "Manufacturer") == "Xsens", "Manufacturer inherited from the root json")
c.check(field_string(t, "TaskName") == "walk", "TaskName")
units = fd.GetAbstractArray("Units")
unit_of = {units.GetValue(2 * i): units.GetValue(2 * i + 1) for i in range(units.GetNumberOfTuples())}
c.check(unit_of.get("pelvis_GYRO") == "rad/s" and unit_of.get("pelvis_MAGN") == "uT"
        and unit_of.get("foot_left_ACCEL") == "m/s^2", "units %s" % unit_of)
mn = fd.GetAbstractArray("MissingSamplesChannel")
mc = fd.GetArray("MissingSamplesCount")
missing = {mn.GetValue(i): int(mc.GetValue(i)) for i in range(mn.GetNumberOfValues())}
c.check(missing == {"pelvis_ACCEL_y": 1, "foot_left_ACCEL_y": 1}, "missing counts %s" % missing)

# The optical system: header row, LATENCY in ms, POS in mm, inherited channels.tsv.
r2 = MotionBIDSReader(FileName=OPTICAL)
t2 = servermanager.Fetch(r2)
time2 = t2.GetColumnByName("time")
c.check(t2.GetNumberOfRows() == 4, "optical: 4 rows")
c.check(close(time2.GetValue(1), 0.0085) and close(time2.GetValue(3), 0.025), "LATENCY ms -> time s")
pos = t2.GetColumnByName("heel_left_POS")
c.check(pos is not None and close(pos.GetComponent(1, 0), 1.0015), "POS mm -> m")
c.check(math.isnan(t2.GetFieldData().GetArray("SamplingFrequency").GetValue(0)), "SamplingFrequency n/a -> NaN")

# The ReaderFactory hint registers the reader for the Motion-BIDS file names.
factory = servermanager.vtkSMProxyManager.GetProxyManager().GetReaderFactory()
possible = factory.GetPossibleReaders(IMU, servermanager.ActiveConnection.Session)
possible = [possible.GetString(i) for i in range(possible.GetLength())]
c.check("MotionBIDSReader" in possible, "MotionBIDSReader offered for *_motion.tsv")

# --- the VTK class: bad input gives an error naming file and line, and an empty output
reader = imumocap.vtkMotionBIDSReader()
c.check(reader.CanReadFile(IMU) == 1, "CanReadFile(motion.tsv)")
c.check(reader.CanReadFile(IMU.replace("_motion.tsv", "_channels.tsv")) == 1, "CanReadFile(channels.tsv)")
c.check(reader.CanReadFile(os.path.join(DS, "dataset_description.json")) == 0, "CanReadFile(json) is 0")

messages = []


def on_error(obj, event, data=None):
    messages.append(str(data))


on_error.CallDataType = "string0"
reader.AddObserver(vtkCommand.ErrorEvent, on_error)
# The executive reports the failed request as well; keep it quiet.
reader.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *a: None)

tmp = tempfile.mkdtemp(prefix="imu_bids_py_")
CHANNELS = ("name\tcomponent\ttype\ttracked_point\tunits\n"
            "pelvis_ACCEL_x\tx\tACCEL\tpelvis\tm/s^2\n"
            "pelvis_ACCEL_y\ty\tACCEL\tpelvis\tm/s^2\n")
JSON = '{"TaskName": "t", "SamplingFrequency": 50}'
cases = [
    # (what, channels, motion, json, text expected in the message)
    ("non-numeric cell", CHANNELS, "1\t2\n3\tabc\n", JSON, "_motion.tsv:2:2: non-numeric value 'abc'"),
    ("column count", CHANNELS, "1\t2\n3\t4\t5\n", JSON, "_motion.tsv:2: row has 3 columns"),
    ("unknown unit", CHANNELS.replace("m/s^2\n", "parsec\n", 1), "1\t2\n", JSON,
     "_channels.tsv:2:5: unknown unit 'parsec'"),
    ("missing column", CHANNELS.replace("\tunits", "", 1), "1\t2\n", JSON, "_channels.tsv:1: missing required column"),
    ("sampling frequency", CHANNELS.replace("\tunits\n", "\tunits\tsampling_frequency\n", 1)
     .replace("m/s^2\n", "m/s^2\t50\n", 1).replace("pelvis\tm/s^2\n", "pelvis\tm/s^2\t25\n"),
     "1\t2\n", JSON, "_channels.tsv:3:6: sampling_frequency 25"),
    ("bad json", CHANNELS, "1\t2\n", '{"TaskName": "t",\n "SamplingFrequency": }', "_motion.json:2:"),
    ("empty motion", CHANNELS, "", JSON, "_motion.tsv:1: empty file"),
]
for what, channels, motion, sidecar, expected in cases:
    stem = os.path.join(tmp, "sub-01_task-t_tracksys-imu_")
    for suffix, text in (("channels.tsv", channels), ("motion.tsv", motion), ("motion.json", sidecar)):
        with open(stem + suffix, "w", newline="") as f:
            f.write(text)
    del messages[:]
    reader.SetFileName(stem + "motion.tsv")
    reader.Modified()
    reader.Update()
    out = reader.GetOutput()
    c.check(any(expected in m for m in messages), "%s: message %r contains %r" % (what, messages, expected))
    c.check(out.GetNumberOfColumns() == 0 and out.GetNumberOfRows() == 0,
            "%s: output is empty (%d columns)" % (what, out.GetNumberOfColumns()))
    c.check(expected in reader.GetLastError(), "%s: GetLastError %r" % (what, reader.GetLastError()))

# Missing sibling: the message names the expected path.
os.remove(os.path.join(tmp, "sub-01_task-t_tracksys-imu_channels.tsv"))
del messages[:]
reader.Modified()
reader.Update()
expected_path = os.path.join(tmp, "sub-01_task-t_tracksys-imu_channels.tsv")
c.check(any(expected_path in m for m in messages), "missing channels.tsv named: %r" % messages)
c.check(reader.GetOutput().GetNumberOfColumns() == 0, "missing sibling: empty output")

# After the errors a good file reads again.
del messages[:]
reader.SetFileName(IMU)
reader.Update()
c.check(not messages and reader.GetOutput().GetNumberOfRows() == 4, "recovers after errors")

shutil.rmtree(tmp, ignore_errors=True)
c.done()
