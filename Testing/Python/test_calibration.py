"""IMU Calibration through the ParaView proxy on virtual-subject data.

The virtual subject (IMUVirtualSubject) reports each sensor's true errors in
its IMU output's field data (<point>_MAGN_HARDIRON, <point>_MAGN_SOFTIRON,
<point>_GYRO_BIAS, MagneticFieldEarth). It has no calibration task (its sensors
sit on the body), so the calibration recording is made here with numpy/scipy,
independently of the code under test: per sensor 3 s still, then 60 s of
random rotations (scipy Rotation.random keyframes, Slerp), seen through the
subject's error model m = S (R^T m_earth) + h + noise, gyro = w + b_g + noise,
accel = R^T (0, 0, g) + b_a + noise. The filter's estimates are compared with
the truth; the corrected trial's magnetometer norm must be constant to within
the noise; the saved JSON calibration is applied to a second session."""
import json
import math
import os
import tempfile

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

import imutest
from imutest import Checker

imutest.load_plugin(globals())

from paraview import servermanager  # noqa: E402
import imumocap  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand, vtkDoubleArray, vtkStringArray  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy  # noqa: E402

c = Checker("test_calibration")
FS = 60.0
SEED = 5
tmp = tempfile.mkdtemp(prefix="imu_calibration_py_")


def field(table, name):
    a = table.GetFieldData().GetArray(name)
    if a is None:
        return None
    return np.array([a.GetComponent(0, i) for i in range(a.GetNumberOfComponents())])


def field_string(table, name):
    a = table.GetFieldData().GetAbstractArray(name)
    return a.GetValue(0) if a is not None and a.GetNumberOfValues() > 0 else None


def column(table, name):
    a = table.GetColumnByName(name)
    return None if a is None else vtk_to_numpy(a).reshape(a.GetNumberOfTuples(), -1).copy()


# --- session 1: the trial and the truth --------------------------------------
subject = IMUVirtualSubject(Task=1, Repetitions=2, RandomSeed=SEED, SamplingRate=FS)
subject.UpdatePipeline()
trial = servermanager.Fetch(subject, arg1=0)  # port 0: IMU
names = [trial.GetColumnName(i) for i in range(trial.GetNumberOfColumns())]
points = [n[:-5] for n in names if n.endswith("_MAGN")]
c.check(len(points) == 16, "16 sensors in the virtual subject (%d)" % len(points))
earth = field(trial, "MagneticFieldEarth")
c.check(earth is not None and abs(np.linalg.norm(earth) - 47.4) < 0.5, "earth field %s" % earth)
truth = {}
for p in points:
    truth[p] = dict(h=field(trial, p + "_MAGN_HARDIRON"), S=field(trial, p + "_MAGN_SOFTIRON").reshape(3, 3),
                    bg=field(trial, p + "_GYRO_BIAS"), ba=field(trial, p + "_ACCEL_BIAS"))

# --- the calibration recording (numpy/scipy) ----------------------------------
G = 9.80665
sg, sa, sm = 1.75e-4 * math.sqrt(FS), 2.0e-3 * math.sqrt(FS), 0.3  # the subject's default noise
STILL, TUMBLE = 3.0, 60.0


def recording(planar_points=()):
    rng = np.random.default_rng(1234)
    n = int((STILL + TUMBLE) * FS)
    t = np.arange(n) / FS
    table = vtkTable()
    tc = numpy_to_vtk(t, deep=1)
    tc.SetName("time")
    table.AddColumn(tc)
    for k, p in enumerate(points):
        if p in planar_points:  # turned about the vertical only
            ang = np.where(t < STILL, 0.0, 1.3 * (t - STILL))
            R = Rotation.from_rotvec(np.outer(ang, [0.0, 0.0, 1.0]))
        else:
            key_t = np.concatenate([[0.0], STILL + np.arange(0.0, TUMBLE + 1.5, 1.5)])
            keys = Rotation.random(len(key_t), random_state=100 + k)
            keys = Rotation.concatenate([keys[0], keys[0], keys[2:]])  # still: first two keys equal
            R = Slerp(key_t, keys)(np.minimum(t, key_t[-1]))
        Rm = R.as_matrix()
        w = (R[:-1].inv() * R[1:]).as_rotvec() * FS  # sensor axes
        w = np.vstack([w, w[-1:]])
        f = np.einsum("nji,j->ni", Rm, [0.0, 0.0, G])  # R^T (0, 0, g)
        m = np.einsum("nji,j->ni", Rm, earth) @ truth[p]["S"].T + truth[p]["h"]
        gyro = w + truth[p]["bg"] + sg * rng.standard_normal((n, 3))
        acc = f + truth[p]["ba"] + sa * rng.standard_normal((n, 3))
        mag = 0.15 * np.round((m + sm * rng.standard_normal((n, 3))) / 0.15)
        for typ, v in (("ACCEL", acc), ("GYRO", gyro), ("MAGN", mag)):
            a = numpy_to_vtk(np.ascontiguousarray(v), deep=1)
            a.SetName("%s_%s" % (p, typ))
            for i, cn in enumerate("xyz"):
                a.SetComponentName(i, cn)
            table.AddColumn(a)
    fs = vtkDoubleArray()
    fs.SetName("SamplingFrequency")
    fs.InsertNextValue(FS)
    table.GetFieldData().AddArray(fs)
    return table


cal_table = recording()
cal_source = servermanager.sources.TrivialProducer()
cal_source.GetClientSideObject().SetOutput(cal_table)

# --- calibrate through the proxy (2 inputs) -----------------------------------
saved = os.path.join(tmp, "calibration.json")
cal = IMUCalibration(Input=subject, Calibration=cal_source)
cal.MagnetometerMethod = "Ellipsoid"
cal.FieldMagnitude = float(np.linalg.norm(earth))
cal.GyroscopeBias = "AutoStill"
cal.SaveCalibrationFile = saved
cal.UpdatePipeline()
out = servermanager.Fetch(cal)
c.check(out.GetNumberOfRows() == trial.GetNumberOfRows(), "rows kept")
c.check([out.GetColumnName(i) for i in range(out.GetNumberOfColumns())] == names, "columns kept in order")
c.check(field_string(out, "CalibrationSource") == "the calibration input (input 1)",
        "source %s" % field_string(out, "CalibrationSource"))
c.check(field(out, points[0] + "_MAGN_HARDIRON") is not None, "input field data passed on")

worst = dict(off=0.0, mat=0.0, gyro=0.0)
for p in points:
    tr = truth[p]
    off, mat = field(out, p + "_MAGN_OFFSET"), field(out, p + "_MAGN_MATRIX")
    if not c.check(off is not None and mat is not None, p + ": magnetometer parameters in field data"):
        continue
    mat = mat.reshape(3, 3)
    d_off = np.abs(off - tr["h"]).max()
    d_mat = np.abs(mat - np.linalg.inv(tr["S"])).max()
    worst["off"], worst["mat"] = max(worst["off"], d_off), max(worst["mat"], d_mat)
    # Tolerances: 0.1 uT and 0.002 (0.2 %); noise / sqrt(N) is 0.005 uT.
    c.check(d_off < 0.1, "%s: hard iron within 0.1 uT of the truth (%.4f)" % (p, d_off))
    c.check(d_mat < 0.002, "%s: soft-iron correction within 0.002 of S^-1 (%.5f)" % (p, d_mat))
    c.check(field_string(out, p + "_MAGN_METHOD") == "Ellipsoid", p + ": method Ellipsoid")
    cov = field(out, p + "_MAGN_COVERAGE")[0]
    res = field(out, p + "_MAGN_FIT_RESIDUAL")[0]
    c.check(cov > 0.75, "%s: coverage %.3f > 0.75" % (p, cov))  # 40 random keyframes
    c.check(0.25 < res < 0.36, "%s: fit residual %.3f uT is the noise (0.3)" % (p, res))
    # Gyro bias: mean over about 2.75 s of still samples (N about 165).
    g = field(out, p + "_GYRO_OFFSET")
    win = field(out, p + "_GYRO_WINDOW")
    n_still = int(round((win[1] - win[0]) * FS)) + 1
    tol = 4.0 * sg / math.sqrt(n_still)
    d_g = np.abs(g - tr["bg"]).max()
    worst["gyro"] = max(worst["gyro"], d_g / tol)
    c.check(win[0] == 0.0 and 2.4 < win[1] <= 3.0, "%s: still window %s in the 3 s still start" % (p, win))
    c.check(d_g < tol, "%s: gyro bias within 4 sigma/sqrt(N) = %.2e of the truth (%.2e)" % (p, tol, d_g))

    # The corrected trial: |m| constant to within the noise, equal to |m_earth|.
    raw_m, cor_m = column(trial, p + "_MAGN"), column(out, p + "_MAGN")
    c.check(np.allclose(cor_m, (raw_m - off) @ mat.T, rtol=0, atol=1e-9), p + ": MAGN = S (m - b)")
    norm = np.linalg.norm(cor_m, axis=1)
    c.check(0.24 < norm.std() < 0.36, "%s: std of |m_corr| %.3f uT is the noise level" % (p, norm.std()))
    c.check(abs(norm.mean() - np.linalg.norm(earth)) < 0.1, "%s: mean |m_corr| %.3f uT" % (p, norm.mean()))
    raw_norm = np.linalg.norm(raw_m, axis=1)  # varies, or is off, unless the errors are tiny
    c.check(max(raw_norm.std(), abs(raw_norm.mean() - np.linalg.norm(earth))) > 1.0 or np.abs(tr["h"]).max() < 1.0,
            p + ": the raw magnetometer needed the correction")
    raw_g, cor_g = column(trial, p + "_GYRO"), column(out, p + "_GYRO")
    c.check(np.array_equal(cor_g, raw_g - g), p + ": GYRO = w - b_g")
    c.check(np.array_equal(column(out, p + "_ACCEL"), column(trial, p + "_ACCEL")), p + ": ACCEL untouched (None)")
print("worst: offset %.4f uT, matrix %.5f, gyro %.2f of its tolerance" % (worst["off"], worst["mat"], worst["gyro"]))

# --- the saved JSON ---------------------------------------------------------
c.check(os.path.exists(saved), "calibration saved")
with open(saved) as f:
    doc = json.load(f)
c.check(doc.get("format") == "IMUMotionCapture calibration" and doc.get("version") == 1, "format and version")
c.check(sorted(doc["sensors"].keys()) == sorted(points), "keyed by tracked point")
e = doc["sensors"][points[3]]
c.check(e["MAGN"]["method"] == "Ellipsoid" and e["MAGN"]["unit"] == "uT", "MAGN method and unit")
c.check(e["GYRO"]["method"] == "AutoStill" and e["GYRO"]["unit"] == "rad/s", "GYRO method and unit")
c.check(e["MAGN"]["offset"] == list(field(out, points[3] + "_MAGN_OFFSET")), "JSON offset = field data, exactly")

# --- session 2 (same sensors, other task) from the file ---------------------
subject2 = IMUVirtualSubject(Task=2, Repetitions=2, RandomSeed=SEED, SamplingRate=FS)
subject2.UpdatePipeline()
trial2 = servermanager.Fetch(subject2, arg1=0)
same = all(np.array_equal(field(trial2, p + "_MAGN_HARDIRON"), truth[p]["h"]) for p in points)
c.check(same, "session 2 has the same sensors (same truth)")
cal2 = IMUCalibration(Input=subject2, CalibrationFile=saved)
cal2.UpdatePipeline()
out2 = servermanager.Fetch(cal2)
c.check(field_string(out2, "CalibrationSource") == "file " + saved, "session 2 calibrated from the file")
for p in points:
    c.check(np.array_equal(field(out2, p + "_MAGN_MATRIX"), field(out, p + "_MAGN_MATRIX")) and
            np.array_equal(field(out2, p + "_GYRO_OFFSET"), field(out, p + "_GYRO_OFFSET")),
            p + ": loaded parameters equal the saved ones exactly")
    norm = np.linalg.norm(column(out2, p + "_MAGN"), axis=1)
    c.check(0.24 < norm.std() < 0.36, "session 2, %s: std of |m_corr| %.3f uT" % (p, norm.std()))

# --- the class: warnings and errors -------------------------------------------
messages = []


def on_message(obj, event, data=None):
    messages.append(str(data))


on_message.CallDataType = "string0"


def run(filter_, trial_table, cal_table_=None):
    del messages[:]
    filter_.SetInputData(0, trial_table)
    if cal_table_ is not None:
        filter_.SetInputData(1, cal_table_)
    filter_.Modified()
    filter_.Update()
    return filter_.GetOutput()


f = imumocap.vtkIMUCalibration()
f.AddObserver(vtkCommand.ErrorEvent, on_message)
f.AddObserver(vtkCommand.WarningEvent, on_message)
f.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *a: None)

# A sensor turned about the vertical only: low coverage, a warning naming it.
planar = points[5]
o = run(f, trial, recording(planar_points=(planar,)))
warned = [m for m in messages if planar in m]
c.check(len(warned) >= 1, "warning names the planar sensor %s: %s" % (planar, messages))
c.check(o.GetNumberOfRows() == trial.GetNumberOfRows(), "output produced despite the warning")
c.check(not any(points[0] + ":" in m for m in messages), "no warning for well-covered sensors")

# A recording without magnetometers: the same warning for every sensor is said once, in one
# message naming them all (not one message per sensor on every update).
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402
no_magn = vtkTable()
no_magn.ShallowCopy(trial)
for name in [no_magn.GetColumnName(i) for i in range(no_magn.GetNumberOfColumns())]:
    if name.endswith("_MAGN"):
        no_magn.RemoveColumnByName(name)
g = imumocap.vtkIMUCalibration()  # no calibration input: the trial calibrates itself
g.AddObserver(vtkCommand.WarningEvent, on_message)
o = run(g, no_magn)
magn_lines = [line for m in messages for line in m.splitlines() if "_MAGN signal" in line]
c.check(len(messages) == 1 and len(magn_lines) == 1 and "(%d sensors)" % len(points) in magn_lines[0]
        and all(p in magn_lines[0] for p in points),
        "one warning names the %d sensors without magnetometer: %s" % (len(points), messages))
c.check(o.GetNumberOfRows() == trial.GetNumberOfRows(), "and the output is produced")

# A gyroscope window in which the sensors moved is refused.
f.SetGyroscopeBias(f.GYROSCOPE_TIME_WINDOW)
f.SetGyroscopeWindow(1.0, 6.0)
o = run(f, trial, cal_table)
c.check(o.GetNumberOfColumns() == 0, "no output for a moved window")
c.check(any("moved" in m and "[1, 6] s" in m and "rad/s" in m for m in messages),
        "error names the window and the motion: %s" % messages)
f.SetGyroscopeWindow(0.5, 2.5)
o = run(f, trial, cal_table)
c.check(o.GetNumberOfColumns() > 0 and field_string(o, points[0] + "_GYRO_METHOD") == "TimeWindow",
        "a still window is accepted")

# Malformed file: an error naming the file and the position.
bad = os.path.join(imutest.SOURCE_DIR, "Testing", "Data", "calibration", "malformed.json")
f.SetCalibrationFile(bad)
o = run(f, trial)
c.check(o.GetNumberOfColumns() == 0, "no output for a malformed file")
c.check(any(bad + ": line 5, column 11" in m for m in messages), "error names file, line, column: %s" % messages)
f.SetCalibrationFile(os.path.join(tmp, "missing.json"))
o = run(f, trial)
c.check(any("missing.json" in m for m in messages), "missing file named: %s" % messages)

c.done()
