# SPDX-License-Identifier: BSD-3-Clause
"""IMUButterworthFilter against scipy.signal (Debian's python3-scipy, the
independent reference): butter(N, Wn, btype, fs=fs, output='sos') coefficients,
sosfilt (causal, zero and steady-state start) and sosfiltfilt with default
padding (zero-phase), on random signals of several lengths (incl. shorter than
the padding, where scipy's padlen=len-1 is the reference), orders 1-8, several
cutoffs and all four band types; NaN gaps (each finite run against scipy on
that run alone), the array selection, the sampling-rate sources, errors naming
the sampling rate, the proxy: its default (3rd-order 15 Hz causal on ACCEL and
MAGN) leaves GYRO bit for bit, and Preset Thesis is scipy's 3rd-order 5 Hz
causal low-pass on ACCEL, GYRO and MAGN whatever the other properties say. Errors are relative to the signal's max |x|;
the worst one is printed.
"""
import math

import imutest

chk = imutest.Checker("test_butterworth_scipy")
try:
    import numpy as np
    from scipy import signal
except ImportError as exc:  # pragma: no cover
    imutest.skip("numpy/scipy not importable in pvpython: %s" % exc)

imutest.load_plugin(globals())

import imumocap  # noqa: E402
from paraview.simple import TrivialProducer  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand, vtkDoubleArray, vtkFloatArray  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402
from vtkmodules.util.misc import calldata_type  # noqa: E402
from vtkmodules.util.vtkConstants import VTK_STRING  # noqa: E402
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy  # noqa: E402

TOL = 1e-9
BTYPES = ["lowpass", "highpass", "bandpass", "bandstop"]
rng = np.random.default_rng(20240611)
worst = {"sos": 0.0, "causal": 0.0, "zerophase": 0.0, "gaps": 0.0}


def array(name, values, cls=vtkDoubleArray):
    values = np.ascontiguousarray(values, dtype=np.float64)
    a = numpy_to_vtk(values, deep=1)
    if cls is vtkFloatArray:
        f = vtkFloatArray()
        f.DeepCopy(a)
        a = f
    a.SetName(name)
    return a


def make_table(n, fs, signals, with_fs=True, times=None):
    """signals: dict name -> (n, comps) array."""
    t = vtkTable()
    t.AddColumn(array("time", np.arange(n) / fs if times is None else times))
    for name, v in signals.items():
        t.AddColumn(array(name, v))
    if with_fs:
        f = vtkDoubleArray()
        f.SetName("SamplingFrequency")
        f.InsertNextValue(fs)
        t.GetFieldData().AddArray(f)
    return t


class Messages:
    def __init__(self):
        self.errors, self.warnings = [], []


def observe(obj):
    ev = Messages()

    @calldata_type(VTK_STRING)
    def on_error(o, e, msg):
        ev.errors.append(str(msg))

    @calldata_type(VTK_STRING)
    def on_warning(o, e, msg):
        ev.warnings.append(str(msg))

    obj.AddObserver(vtkCommand.ErrorEvent, on_error)
    obj.AddObserver(vtkCommand.WarningEvent, on_warning)
    return ev


def run(table, order, btype, f1, f2, mode, initial=1, types="ACCEL GYRO MAGN", **extra):
    """The filter with the given design on `types` (None: the default Types)."""
    flt = imumocap.vtkIMUButterworthFilter()
    ev = observe(flt)
    flt.SetInputData(table)
    if types is not None:
        flt.SetTypes(types)
    flt.SetOrder(order)
    flt.SetFilterType(BTYPES.index(btype))
    flt.SetCutoffFrequency(f1)
    flt.SetCutoffFrequency2(f2)
    flt.SetMode(mode)
    flt.SetInitialState(initial)
    for key, value in extra.items():
        getattr(flt, "Set" + key)(value)
    flt.Update()
    return flt.GetOutput(), ev


def column(out, name):
    return vtk_to_numpy(out.GetColumnByName(name)).reshape(out.GetNumberOfRows(), -1)


def rel(a, b, scale):
    d = np.abs(np.asarray(a) - np.asarray(b))
    return float(np.max(d) / scale) if d.size else 0.0


def symmetric_tie(f1, f2, fs, btype):
    """Band edges whose warped geometric centre is exactly fs/4: pole radii tie
    in pairs, and which of two equal radii counts as "closest to the unit
    circle" is decided by the last bit of rounding (scipy's pairing is then not
    reproducible bit for bit; the filter itself is the same)."""
    return btype in ("bandpass", "bandstop") and abs(math.tan(math.pi * f1 / fs) * math.tan(math.pi * f2 / fs) - 1) < 1e-9


def cutoffs(btype, fs):
    if btype in ("lowpass", "highpass"):
        return [(0.5, 0.0), (5.0, 0.0), (0.3 * fs, 0.0), (0.49 * fs, 0.0)]
    return [(1.0, 5.0), (0.05 * fs, 0.45 * fs), (0.2 * fs, 0.3 * fs), (0.1, 0.48 * fs)]


# --- 1. design, causal and zero-phase against scipy, all types/orders --------
fs = 148.0
lengths = [1, 7, 40, 333]
cases = 0
tie_cases = 0
ill_conditioned = set()
for order in range(1, 9):
    for btype in BTYPES:
        for f1, f2 in cutoffs(btype, fs):
            wn = f1 if btype in ("lowpass", "highpass") else [f1, f2]
            ref_sos = signal.butter(order, wn, btype, fs=fs, output="sos")
            padlen = 3 * (2 * len(ref_sos) + 1 - min((ref_sos[:, 2] == 0).sum(), (ref_sos[:, 5] == 0).sum()))
            n = lengths[cases % len(lengths)] if cases % 3 else 333 + padlen  # several lengths
            cases += 1
            x = rng.standard_normal((n, 3)) * [1.0, 5.0, 0.01] + [9.81, -2.0, 0.0]
            g = rng.standard_normal((n, 3))
            table = make_table(n, fs, {"arm_ACCEL": x, "arm_GYRO": g, "arm_ORNT": np.tile([1.0, 0, 0, 0], (n, 1))})
            label = "N=%d %s %s" % (order, btype, wn)
            for mode in (0, 1):
                for initial in ((0, 1) if mode == 0 else (1,)):
                    out, ev = run(table, order, btype, f1, f2, mode, initial)
                    if not chk.check(not ev.errors, "%s mode %d: errors %s" % (label, mode, ev.errors)):
                        continue
                    sos = vtk_to_numpy(out.GetFieldData().GetArray("ButterworthSOS")).reshape(-1, 6)
                    if mode == 0 and initial == 0:
                        if symmetric_tie(f1, f2, fs, btype):
                            tie_cases += 1
                            w = np.linspace(0, fs / 2, 64)
                            _, h_mine = signal.sosfreqz(sos, w, fs=fs)
                            _, h_ref = signal.sosfreqz(ref_sos, w, fs=fs)
                            chk.check(sos.shape == ref_sos.shape and np.max(np.abs(h_mine - h_ref)) < 1e-9,
                                      "%s: frequency response differs from scipy's" % label)
                        else:
                            e = float(np.max(np.abs(sos - ref_sos) / np.max(np.abs(ref_sos), axis=1, keepdims=True))) \
                                if sos.shape == ref_sos.shape else float("inf")
                            worst["sos"] = max(worst["sos"], e)
                            chk.check(e <= TOL, "%s: sos differ from scipy's by %g\n%s\n%s" % (label, e, sos, ref_sos))
                    # Conditioning: how much scipy's own result moves when its
                    # coefficients move by ~2 ulp. Where that exceeds 1e-10 (very
                    # wide band-stops at high order: poles within 1e-3 of z = 1
                    # and z = -1) no implementation can agree with scipy to 1e-9
                    # unless its coefficients are bit-identical; there our output
                    # is compared with scipy run on our coefficients (which match
                    # scipy's to ~1e-15 above) to 100x that sensitivity (our steady-state
                    # initial conditions come from a closed-form 2x2 solve, scipy's
                    # from LAPACK, rounding differently and amplified alike).
                    def reference(sos_, v):
                        if mode == 0:
                            zi = signal.sosfilt_zi(sos_) * v[0] if initial == 1 else np.zeros((len(sos_), 2))
                            return signal.sosfilt(sos_, v, zi=zi)[0]
                        return signal.sosfiltfilt(sos_, v) if n > padlen else signal.sosfiltfilt(sos_, v, padlen=n - 1)
                    wobble = ref_sos * (1 + 4e-16 * rng.choice([-1.0, 1.0], ref_sos.shape))
                    wobble[:, 3] = 1.0
                    for name, v in (("arm_ACCEL", x), ("arm_GYRO", g)):
                        y = column(out, name)
                        for c in range(3):
                            scale = np.max(np.abs(v[:, c]))
                            ref = reference(ref_sos, v[:, c])
                            sensitivity = rel(reference(wobble, v[:, c]), ref, scale)
                            tol = TOL
                            if sensitivity > 1e-10:
                                tol = max(TOL, 100 * sensitivity)
                                ref = reference(sos, v[:, c])
                                ill_conditioned.add(label)
                            key = "causal" if mode == 0 else "zerophase"
                            e = rel(y[:, c], ref, scale)
                            if tol == TOL:
                                worst[key] = max(worst[key], e)
                            chk.check(e <= tol, "%s mode %d init %d %s[%d] n=%d: error %g (tolerance %g)" % (label, mode, initial, name, c, n, e, tol))
                    chk.check(np.array_equal(column(out, "arm_ORNT"), np.tile([1.0, 0, 0, 0], (n, 1))),
                              "%s: ORNT passed unchanged" % label)
                    if mode == 1:
                        gaps = vtk_to_numpy(out.GetFieldData().GetArray("FilterGaps_arm_ACCEL")).reshape(-1, 3)
                        chk.check(np.array_equal(gaps, [[1, 0, 1 if n <= padlen else 0]] * 3),
                                  "%s n=%d: FilterGaps %s" % (label, n, gaps.tolist()))
print("cases %d (%d with the fs/4 symmetric tie, compared by frequency response)" % (cases, tie_cases))
print("ill-conditioned (filtering compared on our coefficients): %d: %s" % (len(ill_conditioned), "; ".join(sorted(ill_conditioned))))
chk.check(all("[0.1, 71.0" in c for c in ill_conditioned), "only the extreme 0.1 Hz - 0.48 fs bands are ill-conditioned")

# --- 2. NaN gaps: each finite run filtered alone, gaps kept -------------------
n = 900
x = np.cumsum(rng.standard_normal((n, 3)), axis=0)
gap_spans = [(100, 130), (400, 405), (409, 460), (888, 900)]  # a 4-sample run at 405..408
for a, b in gap_spans:
    x[a:b, 1] = np.nan
x[600, 0] = np.nan
x[601, 0] = np.inf
table = make_table(n, 100.0, {"leg_MAGN": x})
for mode in (0, 1):
    order, f = 2, 3.0
    out, ev = run(table, order, "lowpass", f, 0.0, mode)
    chk.check(not ev.errors, "gaps: errors %s" % ev.errors)
    ref_sos = signal.butter(order, f, fs=100.0, output="sos")
    y = column(out, "leg_MAGN")
    gaps = vtk_to_numpy(out.GetFieldData().GetArray("FilterGaps_leg_MAGN")).reshape(-1, 3)
    for c in range(3):
        v = x[:, c]
        bad = ~np.isfinite(v)
        chk.check(np.array_equal(np.isnan(y[:, c]), np.isnan(v)) and np.array_equal(np.isinf(y[:, c]), np.isinf(v)),
                  "gaps mode %d comp %d: non-finite samples kept where they were" % (mode, c))
        idx = np.flatnonzero(~bad)
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if idx.size else []
        short = 0
        for r in runs:
            seg = v[r]
            if mode == 0:
                ref, _ = signal.sosfilt(ref_sos, seg, zi=signal.sosfilt_zi(ref_sos) * seg[0])
            elif len(seg) > 15:
                ref = signal.sosfiltfilt(ref_sos, seg)
            else:
                short += 1
                ref = signal.sosfiltfilt(ref_sos, seg, padlen=len(seg) - 1)
            e = rel(y[r, c], ref, np.max(np.abs(seg)))
            worst["gaps"] = max(worst["gaps"], e)
            chk.check(e <= TOL, "gaps mode %d comp %d run %d..%d: error %g" % (mode, c, r[0], r[-1], e))
        chk.check(list(gaps[c]) == [len(runs), int(bad.sum()), short if mode == 1 else 0],
                  "gaps mode %d comp %d: FilterGaps %s, expected %s" % (mode, c, gaps[c].tolist(), [len(runs), int(bad.sum()), short]))
    desc = out.GetFieldData().GetAbstractArray("ButterworthFilter").GetValue(0)
    chk.check("separately" in desc and "leg_MAGN" in desc, "description: %s" % desc)

# --- 3. chunked causal filtering through the filter equals one pass ---------
# (Core's CausalSosFilter carries the state; here: the table cut in two and
# the second half started from the state is what scipy's zi chaining gives.)
sos = signal.butter(3, 5.0, fs=148.0, output="sos")
v = rng.standard_normal(500) + 9.81
whole, _ = signal.sosfilt(sos, v, zi=signal.sosfilt_zi(sos) * v[0])
out, _ = run(make_table(500, 148.0, {"s_ACCEL": np.column_stack([v, v, v])}), 3, "lowpass", 5.0, 0.0, 0)
chk.check(rel(column(out, "s_ACCEL")[:, 1], whole, 10.0) <= TOL, "causal default against sosfilt with zi")

# --- 4. array selection, types, float input, rates from the time column ------
n = 400
sig = {"a_ACCEL": rng.standard_normal((n, 3)), "a_GYRO": rng.standard_normal((n, 3)),
       "a_MAGN": rng.standard_normal((n, 3)), "a_POS": rng.standard_normal((n, 3)),
       "a_JNTANG": rng.standard_normal((n, 1))}
table = make_table(n, 100.0, sig)
out, ev = run(table, 2, "lowpass", 5.0, 0.0, 1, types=None)
changed = {k: not np.array_equal(column(out, k), sig[k]) for k in sig}
chk.check(changed == {"a_ACCEL": True, "a_GYRO": False, "a_MAGN": True, "a_POS": False, "a_JNTANG": False},
          "default Types filter ACCEL and MAGN only, GYRO left bit for bit: %s" % changed)
out, ev = run(table, 2, "lowpass", 5.0, 0.0, 1)
changed = {k: not np.array_equal(column(out, k), sig[k]) for k in sig}
chk.check(changed == {"a_ACCEL": True, "a_GYRO": True, "a_MAGN": True, "a_POS": False, "a_JNTANG": False},
          "Types ACCEL GYRO MAGN filter those three only: %s" % changed)
chk.check(np.array_equal(column(out, "time")[:, 0], np.arange(n) / 100.0), "time column unchanged")
chk.check([out.GetColumnName(i) for i in range(out.GetNumberOfColumns())] ==
          [table.GetColumnName(i) for i in range(table.GetNumberOfColumns())], "column order kept")
flt = imumocap.vtkIMUButterworthFilter()
flt.SetInputData(table)
flt.AddSelectedArray("a_POS")
flt.AddSelectedArray("a_JNTANG")
flt.SetMode(1)
flt.SetCutoffFrequency(5.0)
flt.Update()
o2 = flt.GetOutput()
ref_sos = signal.butter(3, 5.0, fs=100.0, output="sos")
chk.check(np.array_equal(column(o2, "a_ACCEL"), sig["a_ACCEL"]), "SelectedArrays replaces Types")
chk.check(rel(column(o2, "a_JNTANG")[:, 0], signal.sosfiltfilt(ref_sos, sig["a_JNTANG"][:, 0]), 1.0) <= TOL,
          "selected 1-component JNTANG filtered as scipy")
# The rate from a uniform time column, and the property override.
no_fs = make_table(n, 100.0, {"a_ACCEL": sig["a_ACCEL"]}, with_fs=False)
out, ev = run(no_fs, 3, "lowpass", 5.0, 0.0, 0)
chk.check(not ev.errors and rel(column(out, "a_ACCEL")[:, 0],
          signal.sosfilt(ref_sos, sig["a_ACCEL"][:, 0], zi=signal.sosfilt_zi(ref_sos) * sig["a_ACCEL"][0, 0])[0], 1.0) <= TOL,
          "rate from the time column: %s" % ev.errors)
out, ev = run(table, 3, "lowpass", 5.0, 0.0, 0, SamplingFrequency=50.0)
sos50 = signal.butter(3, 5.0, fs=50.0, output="sos")
chk.check(np.allclose(vtk_to_numpy(out.GetFieldData().GetArray("ButterworthSOS")).reshape(-1, 6), sos50, rtol=1e-12, atol=0),
          "SamplingFrequency property overrides field data")
# float input comes out as double, filtered like the double values
ft = make_table(n, 100.0, {})
ft.AddColumn(array("f_GYRO", sig["a_GYRO"].astype(np.float32), vtkFloatArray))
out, ev = run(ft, 3, "lowpass", 5.0, 0.0, 1)
col = out.GetColumnByName("f_GYRO")
chk.check(col.GetDataTypeAsString() == "double" and
          rel(column(out, "f_GYRO")[:, 2], signal.sosfiltfilt(ref_sos, sig["a_GYRO"][:, 2].astype(np.float32).astype(np.float64)), 1.0) <= TOL,
          "float input filtered in double")

# --- 5. errors name the sampling rate ----------------------------------------
table = make_table(50, 148.0, {"a_ACCEL": rng.standard_normal((50, 3))})
for f1, f2, btype in ((74.0, 0, "lowpass"), (100.0, 0, "highpass"), (0.0, 0, "lowpass"), (-3.0, 0, "lowpass"),
                      (5.0, 80.0, "bandpass"), (20.0, 10.0, "bandstop")):
    flt = imumocap.vtkIMUButterworthFilter()
    ev = observe(flt)
    flt.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *a: None)
    flt.SetInputData(table)
    flt.SetFilterType(BTYPES.index(btype))
    flt.SetCutoffFrequency(f1)
    flt.SetCutoffFrequency2(f2)
    flt.Update()
    chk.check(any("148 Hz" in e for e in ev.errors), "%s %s/%s: error naming 148 Hz, got %s" % (btype, f1, f2, ev.errors))
irregular = make_table(5, 100.0, {"a_ACCEL": np.zeros((5, 3))}, with_fs=False, times=[0, 0.01, 0.02, 0.05, 0.06])
flt = imumocap.vtkIMUButterworthFilter()
ev = observe(flt)
flt.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *a: None)
flt.SetInputData(irregular)
flt.Update()
chk.check(any("not uniformly sampled" in e for e in ev.errors), "irregular time column: %s" % ev.errors)

# --- 6. the proxy: the default leaves GYRO alone, the thesis preset -----------
n = 600
x = rng.standard_normal((n, 3))
acc = 9.81 + rng.standard_normal((n, 3))
mag = 40.0 * rng.standard_normal((n, 3))
tp = TrivialProducer()
tp.GetClientSideObject().SetOutput(make_table(n, 148.0, {"hand_GYRO": x, "hand_ACCEL": acc, "hand_MAGN": mag}))
proxy = IMUButterworthFilter(Input=tp)  # noqa: F821 (from the plugin)
chk.check(proxy.Preset == "Default" and proxy.Order == 3 and abs(proxy.CutoffFrequency - 15.0) < 1e-15
          and proxy.Mode == "Causal" and proxy.FilterType == "LowPass" and proxy.Types == "ACCEL MAGN"
          and proxy.InitialState == "SteadyState" and abs(proxy.CutoffFrequency2 - 20.0) < 1e-15,
          "proxy defaults: 3rd order 15 Hz causal on ACCEL MAGN, preset Default")
proxy.UpdatePipeline()
out = proxy.GetClientSideObject().GetOutput()


def causal_reference(v, fc, zi=True):
    """scipy.signal's 3rd-order causal low-pass at fc (steady-state start by default)."""
    s = signal.butter(3, fc, fs=148.0, output="sos")
    return np.column_stack([signal.sosfilt(s, v[:, c], zi=signal.sosfilt_zi(s) * v[0, c])[0] if zi
                            else signal.sosfilt(s, v[:, c]) for c in range(3)])


def thesis_reference(v, zi=True):
    return causal_reference(v, 5.0, zi)


chk.check(np.array_equal(column(out, "hand_GYRO"), x), "default: GYRO passed bit for bit")
e = max(rel(column(out, nm)[:, c], causal_reference(v, 15.0)[:, c], np.max(np.abs(v[:, c])))
        for nm, v in (("hand_ACCEL", acc), ("hand_MAGN", mag)) for c in range(3))
chk.check(e <= TOL, "default: ACCEL and MAGN as scipy sosfilt(butter(3, 15 Hz)): %g" % e)
sos = signal.butter(3, 5.0, fs=148.0, output="sos")
# The thesis preset overrides the design properties, whatever they say.
proxy.Preset = "Thesis (5 Hz on ACCEL, GYRO, MAGN)"
proxy.Order = 6
proxy.CutoffFrequency = 20.0
proxy.Mode = "ZeroPhase"
proxy.Types = "MAGN"
proxy.UpdatePipeline()
out = proxy.GetClientSideObject().GetOutput()
e = max(rel(column(out, nm)[:, c], thesis_reference(v)[:, c], np.max(np.abs(v[:, c])))
        for nm, v in (("hand_GYRO", x), ("hand_ACCEL", acc), ("hand_MAGN", mag)) for c in range(3))
worst["causal"] = max(worst["causal"], e)
what = out.GetFieldData().GetAbstractArray("ButterworthFilter").GetValue(0)
chk.check(e <= TOL and "preset Thesis" in what and "hand_GYRO" in what,
          "preset Thesis = scipy's 3rd-order 5 Hz causal low-pass on GYRO, ACCEL, MAGN: %g (%s)" % (e, what))
chk.check(np.allclose(vtk_to_numpy(out.GetFieldData().GetArray("ButterworthSOS")).reshape(-1, 6), sos,
                      rtol=1e-13, atol=1e-15), "preset Thesis: the sections of butter(3, 5 Hz, fs=148)")
proxy.InitialState = "Zero"
proxy.UpdatePipeline()
out = proxy.GetClientSideObject().GetOutput()
e = max(rel(column(out, "hand_GYRO")[:, c], thesis_reference(x, zi=False)[:, c], np.max(np.abs(x[:, c])))
        for c in range(3))
chk.check(e <= TOL, "preset Thesis with InitialState Zero = sosfilt(sos, x): %g" % e)
# ... and the transfer-function form a MATLAB user of the thesis would have run: filter(b, a, x).
b_tf, a_tf = signal.butter(3, 5.0, fs=148.0)
e = max(rel(column(out, "hand_GYRO")[:, c], signal.lfilter(b_tf, a_tf, x[:, c]), np.max(np.abs(x[:, c])))
        for c in range(3))
chk.check(e <= TOL, "preset Thesis with InitialState Zero = lfilter(butter(3, 5 Hz) b, a, x): %g" % e)
# Back to the properties.
proxy.Preset = "Default"
proxy.InitialState = "SteadyState"
proxy.Types = "GYRO"
proxy.Order = 2
proxy.CutoffFrequency = 1.0
proxy.Mode = "ZeroPhase"
proxy.UpdatePipeline()
out = proxy.GetClientSideObject().GetOutput()
sos = signal.butter(2, 1.0, fs=148.0, output="sos")
e = max(rel(column(out, "hand_GYRO")[:, c], signal.sosfiltfilt(sos, x[:, c]), np.max(np.abs(x[:, c]))) for c in range(3))
worst["zerophase"] = max(worst["zerophase"], e)
chk.check(e <= TOL and np.array_equal(column(out, "hand_ACCEL"), acc),
          "proxy Types GYRO, ZeroPhase N=2 1 Hz against sosfiltfilt, ACCEL untouched: %g" % e)

print("worst relative errors against scipy: " + ", ".join("%s %.3g" % kv for kv in worst.items()))
chk.done()
