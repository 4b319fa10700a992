"""A recording fault while the IMUBaseStation streams (issue #11): the
file-size limit (RLIMIT_FSIZE, set on this pvpython process itself) is
reached mid-session. The process lives on (the recorder blocks SIGXFSZ, whose
default action would end it), the station reports the fault once as a
warning naming the cause, and the whole live pipeline - station -> causal
IMUButterworthFilter -> IMUOrientationFusion -> IMUSkeleton - keeps updating
on every poll, the station's field data counting the held rows. When the
limit is raised again the recording resumes (one more warning); after the
stop the MotionBIDSReader proxy reads a recording that holds every row of the
session with the virtual subject's values (float32, the XBus link's
precision), computed independently by the IMUVirtualSubject proxy."""
import os
import resource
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

check = imutest.Checker("test_base_station_recording_fault")
RATE = 100.0
LIMIT = 1 << 20  # bytes: about 450 rows of 16 sensors with orientation
out_dir = os.path.join(imutest.OUTPUT_DIR, "base_station_recording_fault")
shutil.rmtree(out_dir, ignore_errors=True)

vs = IMUVirtualSubject(Task=2, Repetitions=1, SamplingRate=RATE)  # noqa: F821
ref_imu = dsa.WrapDataObject(servermanager.Fetch(vs, idx=0))
n_ref = len(ref_imu.RowData["time"])
points = sorted({name[:-6] for name in ref_imu.RowData.keys() if name.endswith("_ACCEL")})


def field(table, name):
    a = table.GetFieldData().GetAbstractArray(name)
    return a.GetValue(0) if a is not None and a.GetNumberOfValues() > 0 else None


src = IMUBaseStation(Driver=0, Rate=RATE, SimulatedTask=2, SimulatedRepetitions=1,  # noqa: F821
                     SimulatedSpeed=4.0, SimulatedLoop=1, WindowLength=2.0,
                     RecordingDirectory=out_dir, Task="fault", Streaming=0)
flt = IMUButterworthFilter(Input=src, Mode=0, CutoffFrequency=10.0)  # noqa: F821
fus = IMUOrientationFusion(Input=flt)  # noqa: F821
skel = IMUSkeleton(Input=fus, Mounting=0)  # noqa: F821  (thesis: calibrated at once)
obj = src.GetClientSideObject()
station = imutest.Messages(obj)
stages = {name: imutest.Messages(p.GetClientSideObject())
          for name, p in (("butterworth", flt), ("fusion", fus), ("skeleton", skel))}

soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
updates = []  # (session samples, skeleton angle rows, last angle time) per update


def update():
    """One live poll, as Examples/live_stream.py does it."""
    time.sleep(0.05)
    if not obj.GetNeedsUpdate():
        return False
    src.MarkModified(src)
    skel.UpdatePipeline()
    angles = servermanager.Fetch(skel, idx=1)
    t = angles.GetColumnByName("time")
    updates.append((obj.GetSessionSamples(), angles.GetNumberOfRows(),
                    t.GetValue(t.GetNumberOfTuples() - 1) if t is not None and t.GetNumberOfTuples() else -1.0))
    return True


def warnings_with(word):
    return [w for w in station.warnings if word in w]


def stream_until(done, seconds):
    end = time.time() + seconds
    while time.time() < end and not done():
        update()
    return done()


try:
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT, hard))
    src.Streaming = 1
    skel.UpdatePipeline()
    check.check(obj.IsStreaming(), "streaming")
    check.check(stream_until(lambda: warnings_with("RecordingFault"), 60.0),
                "the file-size limit is reported as a warning (warnings: %s)" % station.warnings)
    at_fault = len(updates)
    samples_at_fault = obj.GetSessionSamples()
    # The pipeline keeps updating while the recording is paused.
    stream_until(lambda: len(updates) >= at_fault + 10, 30.0)
    during = updates[at_fault:]
    check.check(len(during) >= 10, "10 live updates after the fault (got %d)" % len(during))
    check.check(obj.GetSessionSamples() > samples_at_fault + 50,
                "the session goes on (%d -> %d samples)" % (samples_at_fault, obj.GetSessionSamples()))
    check.check(all(b[0] > a[0] and b[2] > a[2] for a, b in zip(during, during[1:])),
                "every update after the fault brought new rows through to the skeleton's joint angles")
    check.check(all(u[1] > 0 for u in during), "the skeleton's joint angles are never empty")
    table = servermanager.Fetch(src)
    check.check(field(table, "LiveRecordingFaults") == "1", "LiveRecordingFaults = 1 (%s)" % field(table, "LiveRecordingFaults"))
    held = int(field(table, "LiveRowsHeld") or 0)
    check.check(held > 0, "rows held while the file cannot grow (%d)" % held)
    check.check(os.path.getsize(obj.GetRecordingFile()) <= LIMIT, "the file stays within the limit")
    check.check(obj.IsStreaming(), "still streaming during the fault")
finally:
    resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))  # the space returns

check.check(stream_until(lambda: warnings_with("RecordingResumed"), 30.0),
            "the resumption is reported (warnings: %s)" % station.warnings)
stream_until(lambda: False, 1.0)
src.Streaming = 0
skel.UpdatePipeline()
check.check(not obj.IsStreaming(), "stopped")

for w in station.warnings:
    print("station warning:", " ".join(w.split()))
faults = warnings_with("RecordingFault")
check.check(len(faults) == 1, "one fault warning (%s)" % faults)
check.check(faults and "File too large" in faults[0] and "RLIMIT_FSIZE" in faults[0],
            "the warning names the cause: %s" % faults)
check.check(len(warnings_with("RecordingResumed")) == 1, "one resumption warning")
check.check(not station.errors, "no error from the station (%s)" % station.errors)
for name, m in stages.items():
    check.check(not m.errors and not m.warnings, "%s is quiet (%s)" % (name, m.errors + m.warnings))

# The recording: every row of the session, each the simulation's (float32).
total = obj.GetSessionSamples()
rec_table = servermanager.Fetch(MotionBIDSReader(FileName=obj.GetRecordingFile()))  # noqa: F821
rec = dsa.WrapDataObject(rec_table)
check.check(rec_table.GetNumberOfRows() == total,
            "recording rows %d == session samples %d" % (rec_table.GetNumberOfRows(), total))
idx = np.arange(rec_table.GetNumberOfRows()) % n_ref
worst = 0.0
for p in points:
    for typ in ("ACCEL", "GYRO", "MAGN"):
        got = np.asarray(rec.RowData[p + "_" + typ])
        exp = np.asarray(ref_imu.RowData[p + "_" + typ])[idx].astype(np.float32).astype(np.float64)
        d = np.abs(got - exp)
        worst = float("inf") if np.isnan(d).any() else max(worst, float(np.max(d)))  # n/a: a lost row
check.check(worst == 0.0, "recorded values equal the simulation at float32 (worst %g)" % worst)
check.check(np.allclose(np.asarray(rec.RowData["time"]), np.arange(total) / RATE, rtol=0, atol=1e-12),
            "recorded time = index / rate")
check.done()
