"""The IMUBaseStation live source with the Simulated driver, polled the way
ParaView's GUI does (GetNeedsUpdate on the client-side object, then
MarkModified + UpdatePipeline, since pvpython does not poll live sources):
the window's rows, time column and LiveFirstSample move forward; every value
equals the virtual subject's (the IMUVirtualSubject proxy with the same
options, an independent computation) within float32 (the XBus link's
precision); the live pipeline source -> IMUButterworthFilter (causal) ->
IMUOrientationFusion -> IMUSkeleton updates on every poll; the recording,
read back by the MotionBIDSReader proxy, holds every row of the session."""
import os
import shutil
import time

import imutest

try:
    import numpy as np
except ImportError:
    imutest.skip("numpy not available")

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402
from vtk.numpy_interface import dataset_adapter as dsa  # noqa: E402

check = imutest.Checker("test_base_station")
RATE = 100.0
out_dir = os.path.join(imutest.OUTPUT_DIR, "base_station")
shutil.rmtree(out_dir, ignore_errors=True)

# The reference: the same trial simulated by the IMUVirtualSubject proxy.
vs = IMUVirtualSubject(Task=2, Repetitions=1, SamplingRate=RATE)  # noqa: F821
ref_imu = dsa.WrapDataObject(servermanager.Fetch(vs, idx=0))
ref_ornt = dsa.WrapDataObject(servermanager.Fetch(vs, idx=1))
n_ref = len(ref_imu.RowData["time"])
points = sorted({name[:-6] for name in ref_imu.RowData.keys() if name.endswith("_ACCEL")})
check.check(len(points) == 16, "16 simulated sensors")


def f32(a):
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def field(table, name):
    a = table.GetFieldData().GetAbstractArray(name)
    return a.GetValue(0) if a is not None and a.GetNumberOfValues() > 0 else None


def compare(table, label):
    """Max deviation of the window from the reference beyond float32 rounding."""
    w = dsa.WrapDataObject(table)
    first = int(field(table, "LiveFirstSample"))
    rows = table.GetNumberOfRows()
    idx = (first + np.arange(rows)) % n_ref
    worst = 0.0
    for p in points:
        for typ in ("ACCEL", "GYRO", "MAGN"):
            got = np.asarray(w.RowData[p + "_" + typ])
            exp = f32(np.asarray(ref_imu.RowData[p + "_" + typ])[idx])
            worst = max(worst, float(np.max(np.abs(got - exp))) if rows else 0.0)
        q = np.asarray(w.RowData[p + "_ORNT"])
        qe = np.asarray(ref_ornt.RowData[p + "_ORNT"])[idx]
        qe = qe * np.where(qe[:, :1] < 0, -1.0, 1.0)  # the XBus decoder keeps w >= 0
        worst = max(worst, float(np.max(np.abs(q - f32(qe)))) if rows else 0.0)
    return worst


src = IMUBaseStation(Driver=0, Rate=RATE, SimulatedTask=2, SimulatedRepetitions=1,  # noqa: F821
                     SimulatedSpeed=1.0, SimulatedLoop=1, WindowLength=1.0,
                     RecordingDirectory=out_dir, Task="elbow", Streaming=1)
flt = IMUButterworthFilter(Input=src, Mode=0, CutoffFrequency=10.0)  # noqa: F821
fus = IMUOrientationFusion(Input=flt)  # noqa: F821
skel = IMUSkeleton(Input=fus, Mounting=0)  # noqa: F821  (thesis: calibrated at once)
src.UpdatePipeline()
obj = src.GetClientSideObject()
check.check(obj.IsStreaming(), "streaming after the first update")
session_id = obj.GetSessionId()

updates = 0
last_first = -1
last_total = 0
worst = 0.0
skeleton_ok = True
# Stream about 2 s of samples (bounded at 20 s of wall time on a busy machine).
t_end = time.time() + 20.0
while time.time() < t_end and (last_total < 2 * RATE or updates < 5):
    time.sleep(0.05)
    if not obj.GetNeedsUpdate():
        continue
    src.MarkModified(src)
    src.UpdatePipeline()
    skel.UpdatePipeline()
    updates += 1
    table = servermanager.Fetch(src)
    first = int(field(table, "LiveFirstSample"))
    total = int(field(table, "LiveSessionSamples"))
    rows = table.GetNumberOfRows()
    check.check(field(table, "LiveStream") == "1", "LiveStream flag")
    check.check(field(table, "LiveSessionId") == session_id, "one session id while streaming")
    check.check(first >= last_first and total >= last_total, "the window only moves forward")
    check.check(rows == total - first and rows <= 100, "rows %d = %d - %d, at most 1 s" % (rows, total, first))
    tcol = np.asarray(dsa.WrapDataObject(table).RowData["time"])
    if rows:
        check.check(np.allclose(tcol, (first + np.arange(rows)) / RATE, rtol=0, atol=1e-12),
                    "time = sample index / rate")
    worst = max(worst, compare(table, "update %d" % updates))
    last_first, last_total = first, total
    fused = servermanager.Fetch(fus)
    angles = servermanager.Fetch(skel, idx=1)
    if fused.GetNumberOfRows() != rows or angles.GetNumberOfRows() != rows or \
            fused.GetColumnByName("pelvis_ORNT") is None or angles.GetColumnByName("elbow_left_JNTANG") is None:
        skeleton_ok = False

check.check(updates >= 5, "at least 5 live updates (got %d)" % updates)
check.check(last_first > 0, "the window moved on (LiveFirstSample %d)" % last_first)
check.check(last_total >= 2 * RATE, "2 s of rows streamed (%d)" % last_total)
check.check(worst == 0.0, "window equals the simulation at float32 (worst %g)" % worst)
check.check(skeleton_ok, "Butterworth -> fusion -> skeleton followed every update")

# Stop: the recording is finalised and holds the whole session.
src.Streaming = 0
src.UpdatePipeline()
check.check(not obj.IsStreaming(), "stopped")
total = obj.GetSessionSamples()
path = obj.GetRecordingFile()
check.check(os.path.isfile(path), "recording file %s" % path)
reader = MotionBIDSReader(FileName=path)  # noqa: F821
rec_table = servermanager.Fetch(reader)
rec = dsa.WrapDataObject(rec_table)
check.check(rec_table.GetNumberOfRows() == total, "recording rows %d == session %d" % (rec_table.GetNumberOfRows(), total))
idx = np.arange(rec_table.GetNumberOfRows()) % n_ref
dev = 0.0
for p in points:
    for typ in ("ACCEL", "GYRO", "MAGN"):
        dev = max(dev, float(np.max(np.abs(np.asarray(rec.RowData[p + "_" + typ]) -
                                           f32(np.asarray(ref_imu.RowData[p + "_" + typ])[idx])))))
check.check(dev == 0.0, "recorded values equal the simulation at float32 (worst %g)" % dev)
check.check(np.allclose(np.asarray(rec.RowData["time"]), np.arange(total) / RATE, rtol=0, atol=1e-12),
            "recorded time = index / rate")

# A bad setting gives an error and Streaming off, not a crash.
bad = IMUBaseStation(Driver=3, ReplayFileName=os.path.join(out_dir, "sub-01_task-none_tracksys-imu_motion.tsv"))  # noqa: F821
bad.UpdatePipeline()
check.check(not bad.GetClientSideObject().IsStreaming(), "a missing replay file does not stream")
check.check(not bad.GetClientSideObject().GetNeedsUpdate(), "nothing to update")
check.done()
