"""IMU Orientation Fusion through the ParaView proxy on virtual-subject data.

The virtual subject (IMUVirtualSubject, shoulder abduction, 60 Hz, consumer
sensor errors with the magnetometer's hard/soft iron off: none of the methods
calibrates it) gives the IMU table (port 0) and the true sensor orientations
(port 1). Every method runs through the IMUOrientationFusion proxy; its
<point>_ORNT is compared with the truth by the rotation angle of
q_est^-1 q_true computed here with scipy's Rotation (independent of the code
under test). Thresholds are the RMSE values measured when the test was written
with a margin. Then, on the client-side class: the default method and the
live-stream switch, a point without GYRO (warning, skipped), a point without
ACCEL (error naming it), a lost-sample gap (NaN rows, held, recovered),
non-uniform time stamps (every third row dropped), an input ORNT replaced."""
import math

import numpy as np
from scipy.spatial.transform import Rotation

import imutest
from imutest import Checker

imutest.load_plugin(globals())

from paraview import servermanager  # noqa: E402
from paraview.simple import OutputPort  # noqa: E402
import imumocap  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand, vtkStringArray  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy  # noqa: E402

c = Checker("test_orientation_fusion")
FS = 60.0

# Total RMSE (deg, all 16 sensors) measured when the test was written: Trust 16.45
# (the thesis's method leans on the accelerometer/magnetometer orientation, which
# the claps' accelerations spoil), Madgwick 1.77, Mahony 2.24, VQF 1.14, VQF
# offline 0.85. Limits: those with a margin of about 20-30 %.
LIMITS = {1: 19.5, 2: 2.2, 3: 2.7, 4: 1.5, 5: 1.15}
NAMES = {1: "Trust", 2: "Madgwick", 3: "Mahony", 4: "VQF", 5: "VQFOffline"}


def column(table, name):
    a = table.GetColumnByName(name)
    return None if a is None else vtk_to_numpy(a).reshape(a.GetNumberOfTuples(), -1).copy()


def field_string(table, name):
    a = table.GetFieldData().GetAbstractArray(name)
    return a.GetValue(0) if a is not None and a.GetNumberOfValues() > 0 else None


def angles_deg(q_est, q_true):
    """Per-row rotation angle between two (n, 4) w,x,y,z quaternion arrays (NaN rows -> NaN)."""
    out = np.full(len(q_est), np.nan)
    ok = np.all(np.isfinite(q_est), axis=1) & np.all(np.isfinite(q_true), axis=1)
    re = Rotation.from_quat(q_est[ok][:, [1, 2, 3, 0]])
    rt = Rotation.from_quat(q_true[ok][:, [1, 2, 3, 0]])
    out[ok] = np.degrees((re.inv() * rt).magnitude())
    return out


subject = IMUVirtualSubject(Task=1, Repetitions=3, SamplingRate=FS, HeadingDeg=25.0, RandomSeed=3,
                            MagHardIronStd=0.0, MagSoftIronStd=0.0)
subject.UpdatePipeline()
trial = servermanager.Fetch(subject, idx=0)
truth = servermanager.Fetch(subject, idx=1)
names = [trial.GetColumnName(i) for i in range(trial.GetNumberOfColumns())]
points = [n[:-5] for n in names if n.endswith("_GYRO")]
c.check(len(points) == 16, "16 sensors: %s" % points)
truth_q = {p: column(truth, p + "_ORNT") for p in points}

# --- every method through the proxy -------------------------------------------
fusion = IMUOrientationFusion(Input=OutputPort(subject, 0))
measured = {}
for method in sorted(LIMITS):
    fusion.Method = method
    fusion.UpdatePipeline()
    out = servermanager.Fetch(fusion)
    c.check(field_string(out, "OrientationMethod") == NAMES[method],
            "OrientationMethod %s for Method=%d" % (field_string(out, "OrientationMethod"), method))
    errs = []
    for p in points:
        q = column(out, p + "_ORNT")
        if not c.check(q is not None and q.shape == (trial.GetNumberOfRows(), 4), "%s_ORNT present" % p):
            continue
        c.check(np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-9), "%s %s unit quaternions" % (NAMES[method], p))
        errs.append(angles_deg(q, truth_q[p]))
    rmse = float(np.sqrt(np.nanmean(np.concatenate(errs) ** 2)))
    measured[method] = rmse
    print("%-10s total RMSE %.2f deg (limit %.1f)" % (NAMES[method], rmse, LIMITS[method]))
    c.check(rmse < LIMITS[method], "%s RMSE %.2f < %.1f deg" % (NAMES[method], rmse, LIMITS[method]))

a = out.GetColumnByName(points[0] + "_ORNT")
c.check([a.GetComponentName(i) for i in range(4)] == ["w", "x", "y", "z"], "component names w, x, y, z")
units = out.GetFieldData().GetAbstractArray("Units")
pairs = {units.GetValue(2 * i): units.GetValue(2 * i + 1) for i in range(units.GetNumberOfTuples())}
c.check(pairs.get(points[0] + "_ORNT") == "n/a" and pairs.get(points[0] + "_GYRO") == "rad/s",
        "Units lists ORNT (n/a) and keeps the others")

# --- the client-side class: default, live stream, bad input --------------------
messages = []


def on_message(obj, event, data=None):
    messages.append(str(data))


on_message.CallDataType = "string0"

f = imumocap.vtkIMUOrientationFusion()
f.AddObserver(vtkCommand.ErrorEvent, on_message)
f.AddObserver(vtkCommand.WarningEvent, on_message)
f.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *a: None)


def run(table, method=0):
    del messages[:]
    f.SetMethod(method)
    f.SetInputData(table)
    f.Modified()
    f.Update()
    o = vtkTable()
    o.ShallowCopy(f.GetOutput())
    return o


def copy_without(table, drop=()):
    t = vtkTable()
    t.ShallowCopy(table)
    for n in drop:
        t.RemoveColumnByName(n)
    return t


def total_rmse(out, rows=None, tq=truth_q):
    errs = []
    for p in points:
        q = column(out, p + "_ORNT")
        e = angles_deg(q, tq[p] if rows is None else tq[p][rows])
        errs.append(e)
    return float(np.sqrt(np.nanmean(np.concatenate(errs) ** 2)))


o = run(trial)
c.check(field_string(o, "OrientationMethod") == "VQFOffline", "default for a recorded trial: VQF offline (%s)"
        % field_string(o, "OrientationMethod"))
live = copy_without(trial)
live_fd = live.GetFieldData().NewInstance()
live_fd.ShallowCopy(trial.GetFieldData())
flag = vtkStringArray()
flag.SetName("LiveStream")
flag.InsertNextValue("1")
live_fd.AddArray(flag)
live.SetFieldData(live_fd)
o = run(live)
c.check(field_string(o, "OrientationMethod") == "VQF", "default for a live stream: online VQF (%s)"
        % field_string(o, "OrientationMethod"))

# Missing GYRO: warning naming the point, the point skipped, the rest fused.
p0, p1 = points[3], points[7]
o = run(copy_without(trial, [p0 + "_GYRO"]), 2)
c.check(any(p0 in m and "GYRO" in m for m in messages), "warning names %s without GYRO: %s" % (p0, messages))
c.check(o.GetColumnByName(p0 + "_ORNT") is None and o.GetColumnByName(p1 + "_ORNT") is not None,
        "point without GYRO skipped, the others fused")

# Missing ACCEL: error naming it, empty output.
o = run(copy_without(trial, [p1 + "_ACCEL"]), 2)
c.check(any(p1 in m and "ACCEL" in m for m in messages), "error names %s without ACCEL: %s" % (p1, messages))
c.check(o.GetNumberOfColumns() == 0, "no output without ACCEL")

# Non-increasing time: error naming the row.
bad = copy_without(trial, ["time"])
tcol = column(trial, "time").ravel().copy()
tcol[40] = tcol[39]
ta = numpy_to_vtk(tcol, deep=1)
ta.SetName("time")
bad.AddColumn(ta)
o = run(bad, 1)
c.check(any("sample 40" in m for m in messages) and o.GetNumberOfColumns() == 0,
        "non-increasing time: error naming row 40: %s" % messages)

# Lost samples: rows 200..229 (0.5 s) of one sensor's gyroscope are NaN.
gap = copy_without(trial, [p1 + "_GYRO"])
g = column(trial, p1 + "_GYRO")
g[200:230] = np.nan
ga = numpy_to_vtk(g, deep=1)
ga.SetName(p1 + "_GYRO")
gap.AddColumn(ga)
for method in sorted(LIMITS):
    o = run(gap, method)
    q = column(o, p1 + "_ORNT")
    e = angles_deg(q, truth_q[p1])
    ref = angles_deg(column(run(trial, method), p1 + "_ORNT"), truth_q[p1])
    c.check(np.all(np.isnan(q[200:230])) and np.all(np.isfinite(q[:200])) and np.all(np.isfinite(q[230:])),
            "%s: exactly the gap rows are NaN" % NAMES[method])
    after = float(np.sqrt(np.mean(e[290:] ** 2)))    # from 1 s after the gap
    normal = float(np.sqrt(np.mean(ref[290:] ** 2)))
    print("%-10s after a 0.5 s gap: RMSE %.2f deg (without the gap %.2f)" % (NAMES[method], after, normal))
    c.check(after < 1.5 * normal + 1.0, "%s recovers after the gap: %.2f vs %.2f deg" % (NAMES[method], after, normal))

# Non-uniform time stamps: every third row dropped (steps of 1/60 and 2/60 s).
keep = np.array([i for i in range(trial.GetNumberOfRows()) if i % 3 != 2])
uneven = vtkTable()
for n in names:
    arr = column(trial, n)[keep]
    va = numpy_to_vtk(arr if arr.shape[1] > 1 else arr.ravel(), deep=1)
    va.SetName(n)
    uneven.AddColumn(va)
for method in sorted(LIMITS):
    o = run(uneven, method)
    rmse = total_rmse(o, keep)
    print("%-10s non-uniform time stamps: RMSE %.2f deg (uniform %.2f)" % (NAMES[method], rmse, measured[method]))
    # Taking every step as 1/60 s instead of the actual dt gave Madgwick 7.2 deg
    # on these rows (measured with the Core function); 40 Hz on average instead
    # of 60 costs a little accuracy.
    c.check(rmse < 2.0 * measured[method] + 1.0, "%s with non-uniform time: %.2f vs %.2f deg"
            % (NAMES[method], rmse, measured[method]))

# An input that already has ORNT: replaced, and said so.
o1 = run(trial, 2)
o2 = run(o1, 1)
rep = o2.GetFieldData().GetAbstractArray("OrientationReplaced")
c.check(rep is not None and rep.GetNumberOfValues() == 16, "OrientationReplaced lists the 16 replaced arrays")
c.check(field_string(o2, "OrientationMethod") == "Trust", "second run's method recorded")
c.check(not np.allclose(column(o2, p0 + "_ORNT"), column(o1, p0 + "_ORNT")), "ORNT replaced by the new method")

# A time column that goes back or is not finite: an error naming the row (it
# used to give NaN orientations from there on without a word).
for bad_row, value, says in ((5, None, "time decreases at row 5"), (7, float("inf"), "time in row 7 is not a finite")):
    t = copy_without(trial)
    times = column(trial, "time").ravel().copy()
    times[bad_row] = times[bad_row - 2] if value is None else value
    ta = numpy_to_vtk(times, deep=1)
    ta.SetName("time")
    t.RemoveColumnByName("time")
    t.AddColumn(ta)
    o = run(t, 0)
    c.check(any(says in m for m in messages) and o.GetNumberOfRows() == 0,
            "a bad time column is an error saying %r (%s)" % (says, messages[:1]))

c.done()
