# SPDX-License-Identifier: BSD-3-Clause
"""Downstream stages on a live stream process only the new samples.

Live-like tables are built here (the live table contract: a `time` column, the
signal arrays, field data SamplingFrequency and the strings LiveStream = "1",
LiveSessionId, LiveFirstSample, LiveSessionSamples; a 10 s window that moves
forward by uneven hops and grows at the start) and fed to the filter objects
one update after the other, as the live source's updates would.

Checks:
1. IMUButterworthFilter (causal) on the windows equals scipy.signal.sosfilt
   over the whole session (the independent reference; steady-state start per
   run of finite samples, as the filter documents) and the filter's own batch
   run over the whole recorded (non-live) session, to 1e-12; every update
   filters exactly the new rows (LiveProcessedSamples); ZeroPhase on a live
   stream warns once and filters causally; a new session, a gap beyond the
   window, a window moving backwards and a changed cutoff reset the state
   (then the window is filtered from its first row, checked against scipy on
   the window); malformed live fields are errors naming the field.
2. IMUOrientationFusion, every online method (Trust, Madgwick, Mahony, VQF),
   9D and 6D: the windows' ORNT equal the batch run over the concatenated
   session to 1e-12 (NaN rows where samples were lost); VQF offline asked for
   on a live stream warns once and gives online VQF.
4. IMUSkeleton (N-pose and thesis mounting): calibrated once per session when
   the window holds the reference window (nothing computed before), then only
   the new rows; the joint angles of every window equal the batch skeleton over
   the session to 1e-12 and the figure of the newest row equals the batch
   figure at that time; a reference window that left the live window is an
   error.
3. Work per update: sessions of 10 s, 100 s and 1000 s streamed with the same
   hop through the Butterworth filter, the fusion and the skeleton; each update computes
   exactly the new rows, every session sample is computed once, and the rows
   computed per update do not grow with the session length. Counts, not times.
"""
import imutest

chk = imutest.Checker("test_live_incremental")
try:
    import numpy as np
    from scipy import signal
except ImportError as exc:  # pragma: no cover
    imutest.skip("numpy/scipy not importable in pvpython: %s" % exc)

import imumocap  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand, vtkDoubleArray, vtkStringArray  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402
from vtkmodules.util.misc import calldata_type  # noqa: E402
from vtkmodules.util.vtkConstants import VTK_STRING  # noqa: E402
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy  # noqa: E402

FS = 100.0
WINDOW = 1000  # rows: 10 s
POINTS = ["pelvis", "upper_leg_left"]
rng = np.random.default_rng(6)


def butterworth():
    """The filter on every signal type at 5 Hz: these checks follow GYRO too,
    which the default (Types ACCEL MAGN, 15 Hz) leaves alone."""
    f = imumocap.vtkIMUButterworthFilter()
    f.SetTypes("ACCEL GYRO MAGN")
    f.SetCutoffFrequency(5.0)
    return f


def make_session(n, seed):
    """Two sensors turning about fixed axes by angle(t): the body rate is
    angle'(t) * axis exactly, the accelerometer reads gravity plus a linear
    acceleration in sensor axes, the magnetometer the ENU field (Rodrigues'
    rotation, vectorised). Noise on every channel; a few lost samples."""
    r = np.random.default_rng(seed)
    t = np.arange(n) / FS
    data = {}
    for i, p in enumerate(POINTS):
        axis = np.array([1.0, 2.0 + i, 3.0 - 2 * i])
        axis /= np.linalg.norm(axis)
        ang = 0.8 * np.sin(0.9 * t + i) + 0.4 * np.sin(2.3 * t)
        rate = 0.8 * 0.9 * np.cos(0.9 * t + i) + 0.4 * 2.3 * np.cos(2.3 * t)

        def to_sensor(v):
            # R(ang)^T v for the rotation by ang about axis (Rodrigues with -ang).
            c, s = np.cos(-ang)[:, None], np.sin(-ang)[:, None]
            k = axis[None, :]
            return v * c + np.cross(k, v) * s + k * (k @ v.T).T * (1 - c)

        g = np.tile([0.0, 0.0, 9.81], (n, 1)) + 0.3 * np.column_stack(
            [np.sin(3 * t), np.zeros(n), np.cos(2 * t)])
        data[p + "_GYRO"] = rate[:, None] * axis[None, :] + 0.01 * r.standard_normal((n, 3)) + [0.01, -0.02, 0.0]
        data[p + "_ACCEL"] = to_sensor(g) + 0.05 * r.standard_normal((n, 3))
        data[p + "_MAGN"] = to_sensor(np.tile([0.0, 22.0, -42.0], (n, 1))) + 0.5 * r.standard_normal((n, 3))
    for k in (123, 124, 2000):
        if k < n:
            data["upper_leg_left_GYRO"][k] = np.nan
            data["upper_leg_left_ACCEL"][k] = np.nan
    return t, data


def vtk_array(name, values):
    a = numpy_to_vtk(np.ascontiguousarray(values, dtype=np.float64), deep=1)
    a.SetName(name)
    return a


def field_string(fd, name, value):
    s = vtkStringArray()
    s.SetName(name)
    s.InsertNextValue(value)
    fd.AddArray(s)


def table(t, data, first, end, session=None, produced=None):
    """Rows [first, end) of the session; live fields when `session` is given."""
    tab = vtkTable()
    tab.AddColumn(vtk_array("time", t[first:end]))
    for name, v in data.items():
        tab.AddColumn(vtk_array(name, v[first:end]))
    fd = tab.GetFieldData()
    f = vtkDoubleArray()
    f.SetName("SamplingFrequency")
    f.InsertNextValue(FS)
    fd.AddArray(f)
    if session is not None:
        field_string(fd, "LiveStream", "1")
        field_string(fd, "LiveSessionId", session)
        field_string(fd, "LiveFirstSample", str(first))
        field_string(fd, "LiveSessionSamples", str(end if produced is None else produced))
    return tab


def windows(n, hops):
    """(first, end) of the live windows as the session grows by the given hops."""
    end, out, i = 0, [], 0
    while end < n:
        end = min(n, end + hops[i % len(hops)])
        out.append((max(0, end - WINDOW), end))
        i += 1
    return out


class Events:
    def __init__(self, obj):
        self.errors, self.warnings = [], []

        @calldata_type(VTK_STRING)
        def on_error(o, e, msg):
            self.errors.append(str(msg))

        @calldata_type(VTK_STRING)
        def on_warning(o, e, msg):
            self.warnings.append(str(msg))

        obj.AddObserver(vtkCommand.ErrorEvent, on_error)
        obj.AddObserver(vtkCommand.WarningEvent, on_warning)
        obj.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *a: None)


def run(flt, tab):
    flt.SetInputData(tab)
    flt.Update()
    return flt.GetOutput()


def column(out, name):
    a = out.GetColumnByName(name)
    return None if a is None else vtk_to_numpy(a).reshape(out.GetNumberOfRows(), -1)


def fd_string(out, name):
    a = out.GetFieldData().GetAbstractArray(name)
    return a.GetValue(0) if a is not None and a.GetNumberOfValues() > 0 else None


def processed(out):
    v = fd_string(out, "LiveProcessedSamples")
    return int(v) if v is not None else -1


def scipy_causal(sos, x):
    """sosfilt per run of finite samples from the steady state of its first
    sample (the filter's documented causal rule); NaN stays NaN."""
    y = np.full_like(x, np.nan)
    finite = np.isfinite(x)
    i = 0
    while i < len(x):
        if not finite[i]:
            i += 1
            continue
        j = i
        while j < len(x) and finite[j]:
            j += 1
        y[i:j], _ = signal.sosfilt(sos, x[i:j], zi=signal.sosfilt_zi(sos) * x[i])
        i = j
    return y


def max_diff(a, b):
    """Largest |a - b|; inf when the NaN patterns differ."""
    if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
        return float("inf")
    m = np.isfinite(a)
    return float(np.max(np.abs(a[m] - b[m]))) if m.any() else 0.0


# --- 1. Butterworth -----------------------------------------------------------
N = 6000
t, data = make_session(N, 1)
sos = signal.butter(3, 5.0, btype="lowpass", fs=FS, output="sos")
reference = {name: np.column_stack([scipy_causal(sos, v[:, k]) for k in range(3)]) for name, v in data.items()}
batch_flt = butterworth()
batch_out = run(batch_flt, table(t, data, 0, N))
chk.check(fd_string(batch_out, "LiveProcessedSamples") is None, "recorded table: no LiveProcessedSamples")
batch = {name: column(batch_out, name).copy() for name in data}
chk.check(all(max_diff(batch[n], reference[n]) <= 1e-12 for n in data), "batch run equals scipy")

flt = butterworth()
ev = Events(flt)
worst_scipy = worst_batch = 0.0
counts_ok = True
prev_end = 0
for first, end in windows(N, [37, 250, 1, 500, 120, 0, 999]):
    out = run(flt, table(t, data, first, end, "bw-1"))
    counts_ok &= processed(out) == end - prev_end
    prev_end = end
    for name in data:
        y = column(out, name)
        worst_scipy = max(worst_scipy, max_diff(y, reference[name][first:end]))
        worst_batch = max(worst_batch, max_diff(y, batch[name][first:end]))
print("Butterworth live windows: worst |difference| to scipy %.3g, to the batch run %.3g" % (worst_scipy, worst_batch))
chk.check(worst_scipy <= 1e-12, "live Butterworth equals scipy sosfilt over the session (%.3g)" % worst_scipy)
chk.check(worst_batch <= 1e-12, "live Butterworth equals the batch filter over the session (%.3g)" % worst_batch)
chk.check(counts_ok, "each update filters exactly the new rows")
chk.check(not ev.errors and not ev.warnings, "no error or warning: %s %s" % (ev.errors, ev.warnings))
gaps = vtk_to_numpy(out.GetFieldData().GetArray("FilterGaps_upper_leg_left_GYRO"))
chk.check(gaps.shape == (3, 3) and list(gaps[0]) == [3, 3, 0], "session gap counts of upper_leg_left_GYRO: %s" % gaps)

# Zero-phase asked for: a warning once per session, causal used, state kept.
flt.SetMode(1)
out = run(flt, table(t, data, N - 900, N, "bw-1"))
out = run(flt, table(t, data, N - 800, N, "bw-1"))  # a second update: no second warning
chk.check(len(ev.warnings) == 1 and "causal" in ev.warnings[0], "one warning for ZeroPhase: %s" % ev.warnings)
chk.check(max_diff(column(out, "pelvis_ACCEL"), reference["pelvis_ACCEL"][N - 800:N]) <= 1e-12,
          "ZeroPhase on the live stream filters causally (state kept)")
chk.check("ZeroPhase requested, causal used" in fd_string(out, "ButterworthFilter"), "description says causal used")
flt.SetMode(0)

# Resets: each filters the window from its first row (scipy on the window).
def check_reset(what, tab, first, end, flt=flt):
    out = run(flt, tab)
    desc = fd_string(out, "ButterworthFilter") or ""
    y = column(out, "pelvis_GYRO")
    ref = np.column_stack([scipy_causal(sos, data["pelvis_GYRO"][first:end, k]) for k in range(3)])
    chk.check(processed(out) == end - first and "state reset" in desc,
              "%s: reset, the whole window filtered (%d rows; %s)" % (what, processed(out), desc[-120:]))
    chk.check(max_diff(y, ref) <= 1e-12, "%s: the window filtered from its first row" % what)


check_reset("new session", table(t, data, 3000, 4000, "bw-2"), 3000, 4000)
check_reset("gap beyond the window", table(t, data, 5001, 5500, "bw-2"), 5001, 5500)
check_reset("window moved backwards", table(t, data, 4800, 5400, "bw-2"), 4800, 5400)
flt.SetCutoffFrequency(4.0)
sos4 = signal.butter(3, 4.0, btype="lowpass", fs=FS, output="sos")
out = run(flt, table(t, data, 4800, 5450, "bw-2"))
ref4 = signal.sosfilt(sos4, data["pelvis_GYRO"][4800:5450, 1], zi=signal.sosfilt_zi(sos4) * data["pelvis_GYRO"][4800, 1])[0]
chk.check(processed(out) == 650 and max_diff(column(out, "pelvis_GYRO")[:, 1], ref4) <= 1e-12,
          "changed cutoff: reset and refiltered (%d rows)" % processed(out))
flt.SetCutoffFrequency(5.0)

# Malformed live fields: an error naming the field, empty output.
for field, value in (("LiveFirstSample", "12x"), ("LiveSessionSamples", ""), ("LiveSessionId", "")):
    bad = table(t, data, 100, 200, "bw-3")
    field_string(bad.GetFieldData(), field, value)  # replaces the good one
    bad_flt = butterworth()
    bev = Events(bad_flt)
    out = run(bad_flt, bad)
    chk.check(any(field in e for e in bev.errors) and out.GetNumberOfRows() == 0,
              "malformed %s: error naming it (%s)" % (field, bev.errors))

# Flagged live but without window fields: filtered as a whole, no state.
flagged = table(t, data, 0, 700)
field_string(flagged.GetFieldData(), "LiveStream", "1")
out = run(butterworth(), flagged)
chk.check(processed(out) == -1 and max_diff(column(out, "pelvis_ACCEL"), reference["pelvis_ACCEL"][:700]) <= 1e-12,
          "LiveStream without window fields: filtered as a whole")

# --- 2. Orientation fusion, every online method --------------------------------
N = 3000
t, data = make_session(N, 2)
hops = [400, 1, 73, 0, 250, 600]
for method, label in ((1, "Trust"), (2, "Madgwick"), (3, "Mahony"), (4, "VQF")):
    for use_mag in (True, False):
        b = imumocap.vtkIMUOrientationFusion()
        b.SetMethod(method)
        b.SetUseMagnetometer(use_mag)
        bout = run(b, table(t, data, 0, N))
        ref = {p: column(bout, p + "_ORNT").copy() for p in POINTS}
        norms = np.linalg.norm(ref["pelvis"], axis=1)
        chk.check(np.all(np.abs(norms - 1) < 1e-9), "%s batch: unit quaternions" % label)
        f = imumocap.vtkIMUOrientationFusion()
        f.SetMethod(method)
        f.SetUseMagnetometer(use_mag)
        fev = Events(f)
        worst, counts_ok, prev_end = 0.0, True, 0
        for first, end in windows(N, hops):
            out = run(f, table(t, data, first, end, "fusion-%d" % method))
            counts_ok &= processed(out) == end - prev_end
            prev_end = end
            for p in POINTS:
                worst = max(worst, max_diff(column(out, p + "_ORNT"), ref[p][first:end]))
        mode = "9D" if use_mag else "6D"
        chk.check(worst <= 1e-12, "%s %s: live windows equal the batch run over the session (%.3g)" % (label, mode, worst))
        chk.check(counts_ok, "%s %s: each update fuses exactly the new rows" % (label, mode))
        chk.check(np.isnan(column(out, "upper_leg_left_ORNT")[2000 - (N - WINDOW)]).all(), "%s: lost sample is NaN" % label)
        chk.check(not fev.errors and not fev.warnings, "%s: no error or warning %s %s" % (label, fev.errors, fev.warnings))
        chk.check(fd_string(out, "OrientationMethod") == label, "%s: OrientationMethod" % label)

# VQF offline asked for on a live stream: one warning, online VQF.
b = imumocap.vtkIMUOrientationFusion()
b.SetMethod(4)
vqf_ref = column(run(b, table(t, data, 0, N)), "pelvis_ORNT").copy()
f = imumocap.vtkIMUOrientationFusion()
f.SetMethod(5)
fev = Events(f)
worst = 0.0
for first, end in windows(N, [700, 333]):
    out = run(f, table(t, data, first, end, "fusion-offline"))
    worst = max(worst, max_diff(column(out, "pelvis_ORNT"), vqf_ref[first:end]))
chk.check(worst <= 1e-12 and fd_string(out, "OrientationMethod") == "VQF", "VQF offline on live: online VQF (%.3g)" % worst)
chk.check(len(fev.warnings) == 1 and "online VQF" in fev.warnings[0], "one warning for VQF offline: %s" % fev.warnings)
# VQF waits for its first step: a one-row first window is not fused yet, then is.
f = imumocap.vtkIMUOrientationFusion()
f.SetMethod(4)
out = run(f, table(t, data, 0, 1, "fusion-one"))
chk.check(processed(out) == 0 and np.isnan(column(out, "pelvis_ORNT")).all(), "VQF: one row, no step yet: NaN, 0 fused")
out = run(f, table(t, data, 0, 300, "fusion-one"))
chk.check(processed(out) == 300 and max_diff(column(out, "pelvis_ORNT"), vqf_ref[:300]) <= 1e-12,
          "VQF: the held-back row fused with the next update")

# --- 4. Skeleton: calibrated once, new rows only --------------------------------
SIXTEEN = ["pelvis", "sternum", "shoulder_left", "shoulder_right", "upper_arm_left", "upper_arm_right",
           "forearm_left", "forearm_right", "hand_left", "hand_right", "upper_leg_left", "upper_leg_right",
           "lower_leg_left", "lower_leg_right", "foot_left", "foot_right"]


def orientation_session(n, seed):
    """16 sensors turning smoothly (rotation vectors of sines; still in the first
    second, the N-pose reference), a sensor lost for a while."""
    r = np.random.default_rng(seed)
    t = np.arange(n) / FS
    ramp = np.clip(t - 1.0, 0.0, None)
    data = {}
    for p in SIXTEEN:
        a, w, ph = r.uniform(0.1, 0.8, 3), r.uniform(0.3, 2.0, 3), r.uniform(0, 6, 3)
        base = r.uniform(-0.3, 0.3, 3)
        v = base[None, :] + a[None, :] * np.sin(w[None, :] * ramp[:, None] + ph[None, :]) - a * np.sin(ph)
        ang = np.linalg.norm(v, axis=1)
        axis = v / np.maximum(ang, 1e-12)[:, None]
        data[p + "_ORNT"] = np.column_stack([np.cos(ang / 2), axis * np.sin(ang / 2)[:, None]])
    data["forearm_left_ORNT"][700:760] = np.nan
    return t, data


def skeleton(mounting):
    s = imumocap.vtkIMUSkeleton()
    s.SetMounting(mounting)
    s.SetReferenceWindow(0.0, 1.0)
    return s


N = 2500
t, data = orientation_session(N, 4)
for mounting, label in ((1, "N-pose"), (0, "thesis")):
    b = skeleton(mounting)
    bev = Events(b)
    b.SetInputData(table(t, data, 0, N))
    b.Update()
    bangles = b.GetOutputDataObject(1)
    names = [bangles.GetColumnName(i) for i in range(bangles.GetNumberOfColumns()) if bangles.GetColumnName(i) != "time"]
    ref = {name: column(bangles, name).copy() for name in names}
    chk.check(len(names) == 26 and not bev.errors, "%s batch: 13 joints x 2 angle arrays (%d) %s" % (label, len(names), bev.errors))
    chk.check(np.isfinite(ref["knee_left_JNTANG"]).all() and np.isnan(ref["elbow_left_JNTANG"][700:760]).all(),
              "%s batch: knee angles everywhere, elbow NaN while the forearm sensor is lost" % label)
    live = skeleton(mounting)
    lev = Events(live)
    worst, counts_ok, prev_final, calibrated_at = 0.0, True, 0, None
    hops = [30, 45, 400, 1, 0, 333]
    expected_at = 30 if mounting == 0 else next(e for f, e in windows(N, hops) if t[e - 1] >= 1.0)
    for first, end in windows(N, hops):
        live.SetInputData(table(t, data, first, end, "skeleton-%d" % mounting))
        live.Update()
        out = live.GetOutputDataObject(1)
        if column(out, "knee_left_JNTANG") is None:  # waiting for the reference window
            counts_ok &= mounting == 1 and t[end - 1] < 1.0 and processed(out) == 0
            continue
        if calibrated_at is None:
            calibrated_at = end
            counts_ok &= processed(out) == end - first  # the whole window at the calibration
        else:
            counts_ok &= processed(out) == end - prev_final
        prev_final = end
        for name in names:
            worst = max(worst, max_diff(column(out, name), ref[name][first:end]))
    chk.check(worst <= 1e-12, "%s live: joint angles of every window equal the batch run (%.3g)" % (label, worst))
    chk.check(counts_ok, "%s live: nothing computed before the calibration, then exactly the new rows" % label)
    chk.check(calibrated_at == expected_at, "%s live: calibrated with the first window holding the reference "
              "window (N-pose) or the first window (thesis): at %s, expected %s" % (label, calibrated_at, expected_at))
    chk.check(not lev.errors, "%s live: no error %s" % (label, lev.errors))
    # The figure follows the newest row: the batch figure at that time.
    b.UpdateTimeStep(t[N - 1])
    fig_b, fig_l = b.GetOutputDataObject(0), live.GetOutputDataObject(0)
    pts_b = vtk_to_numpy(fig_b.GetPoints().GetData())
    pts_l = vtk_to_numpy(fig_l.GetPoints().GetData()) if fig_l.GetPoints() else np.zeros((0, 3))
    chk.check(pts_b.shape == pts_l.shape and pts_b.shape[0] > 10 and np.max(np.abs(pts_b - pts_l)) <= 1e-12,
              "%s live: the figure of the newest row equals the batch figure at %.2f s" % (label, t[N - 1]))

# Online VQF holds its first row back (no step yet): the skeleton downstream does
# not take that NaN row as final (LiveFinalSamples) and computes it next time.
tq, dq = make_session(400, 5)
fb = imumocap.vtkIMUOrientationFusion()
fb.SetMethod(4)
sb = skeleton(0)
sb.SetInputConnection(fb.GetOutputPort())
Events(sb)
fb.SetInputData(table(tq, dq, 0, 400))
sb.Update()
hip_ref = column(sb.GetOutputDataObject(1), "hip_left_JNTANG").copy()
fl = imumocap.vtkIMUOrientationFusion()
fl.SetMethod(4)
sl = skeleton(0)
sl.SetInputConnection(fl.GetOutputPort())
Events(sl)
fl.SetInputData(table(tq, dq, 0, 1, "vqf-skeleton"))
sl.Update()
a1 = sl.GetOutputDataObject(1)
chk.check(fd_string(fl.GetOutput(), "LiveFinalSamples") == "0" and processed(a1) == 0 and
          fd_string(a1, "LiveFinalSamples") == "0", "VQF held its first row back: the skeleton computed nothing")
fl.SetInputData(table(tq, dq, 0, 400, "vqf-skeleton"))
sl.Update()
a2 = sl.GetOutputDataObject(1)
chk.check(processed(a2) == 400 and fd_string(a2, "LiveFinalSamples") == "400" and
          max_diff(column(a2, "hip_left_JNTANG"), hip_ref) <= 1e-12 and np.isfinite(hip_ref).mean() > 0.99,
          "then every row, equal to the batch pipeline (processed %d)" % processed(a2))
# The Butterworth filter honours the bound too: rows after it NaN, filtered next time.
bwf = butterworth()
held = table(tq, dq, 0, 300, "bw-held")
field_string(held.GetFieldData(), "LiveFinalSamples", "250")
out = run(bwf, held)
g = column(out, "pelvis_GYRO")
gref = np.column_stack([scipy_causal(sos, dq["pelvis_GYRO"][:, k]) for k in range(3)])
chk.check(processed(out) == 250 and np.isnan(g[250:]).all() and max_diff(g[:250], gref[:250]) <= 1e-12 and
          fd_string(out, "LiveFinalSamples") == "250", "Butterworth: rows after LiveFinalSamples not filtered yet")
out = run(bwf, table(tq, dq, 0, 320, "bw-held"))
chk.check(processed(out) == 70 and max_diff(column(out, "pelvis_GYRO"), gref[:320]) <= 1e-12,
          "Butterworth: the held rows filtered with the next update (%d)" % processed(out))

# The reference window left the live window before it could be used: an error naming it.
late = skeleton(1)
lev = Events(late)
late.SetInputData(table(t, data, 500, 1500, "skeleton-late"))
late.Update()
chk.check(any("reference window" in e for e in lev.errors), "N-pose, reference window gone: error %s" % lev.errors)

# --- 3. Work per update does not grow with the session length -----------------
HOP = 200
last_counts = {}
for seconds in (10, 100, 1000):
    n = int(seconds * FS)
    t, data = make_session(n, 3)
    bw = butterworth()
    fu = imumocap.vtkIMUOrientationFusion()
    fu.SetMethod(1)
    fu.SetInputConnection(bw.GetOutputPort())
    sk = imumocap.vtkIMUSkeleton()
    sk.SetMounting(0)  # the thesis's mounting: calibrated with the first window
    sk.SetInputConnection(fu.GetOutputPort())
    Events(sk)  # the segments without a sensor are warned about at the calibration
    per_update, totals, ok, prev_end = [], [0, 0, 0], True, 0
    for first, end in windows(n, [HOP]):
        bw.SetInputData(table(t, data, first, end, "length-%d" % seconds))
        sk.Update()
        counts = (processed(bw.GetOutput()), processed(fu.GetOutput()), processed(sk.GetOutputDataObject(1)))
        ok &= counts == (end - prev_end,) * 3
        for k in range(3):
            totals[k] += counts[k]
        per_update.append(counts)
        prev_end = end
    hip = column(sk.GetOutputDataObject(1), "hip_left_JNTANG")
    chk.check(hip is not None and np.isfinite(hip).mean() > 0.99, "%d s session: hip angles of the window" % seconds)
    last_counts[seconds] = per_update[-1]
    print("session %4d s: %d updates, rows computed per update (Butterworth, fusion, skeleton): first %s, last %s; "
          "output rows %d" % (seconds, len(per_update), per_update[0], per_update[-1], fu.GetOutput().GetNumberOfRows()))
    chk.check(ok, "%d s session: every update computes exactly the new rows" % seconds)
    chk.check(totals == [n, n, n], "%d s session: each sample computed once (%s of %d)" % (seconds, totals, n))
    chk.check(fu.GetOutput().GetNumberOfRows() == min(n, WINDOW), "%d s session: output is the window" % seconds)
chk.check(last_counts[10] == last_counts[100] == last_counts[1000] == (HOP, HOP, HOP),
          "rows computed per update independent of the session length: %s" % last_counts)

chk.done()
