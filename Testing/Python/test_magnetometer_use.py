# SPDX-License-Identifier: BSD-3-Clause
"""IMUOrientationFusion's per-sensor magnetometer decision (MagnetometerUse, issue 13).

The virtual subject (task C, hip flexion: the feet leave the floor and come
back; calibrated magnetometers: no hard or soft iron) in the earth's field and
with a strong local disturbance around the feet only (40 uT east within
0.35 m of a point 0.25 m below the floor: the feet are inside when on the
floor, no other sensor ever is). Which sensors are disturbed is taken from the
data, independently of the check: a sensor whose field, turned into the earth
frame with its true orientation, ever differs from the earth's field by more
than 10 uT (noise: 0.3 uT).

Checks:
- clean field, Automatic: every sensor's magnetometer is used (field data
  MagnetometerUse "used: ..." for all 16, ORNT_MODE 9D), no warning;
- disturbed, Automatic: exactly the disturbed sensors are "not used" (6D) and
  one warning names them; the others stay 9D;
- the feet's orientation against the truth, after the best constant heading
  offset (a 6D estimate has a heading of its own; a constant offset is no
  error of the foot's motion): with Madgwick and Mahony, which follow the
  field, Automatic (6D feet) better than Always (9D in the disturbed field),
  and Always worse than in the clean field; with the default VQF offline, which
  rejects the disturbed samples itself, Automatic not worse;
- Always and Never do what they say.
"""
import imutest
from imutest import Checker

from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())
import numpy as np  # noqa: E402
from paraview import servermanager  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand  # noqa: E402
from vtkmodules.util.misc import calldata_type  # noqa: E402
from vtkmodules.util.vtkConstants import VTK_STRING  # noqa: E402

c = Checker("test_magnetometer_use")
if "IMUOrientationFusion" not in globals():
    imutest.skip("the plugin has no IMUOrientationFusion")

FEET = ["foot_left", "foot_right"]
# Default (VQF offline, which rejects disturbed samples itself), Madgwick and Mahony
# (which do not).
METHODS = {0: "Default", 2: "Madgwick", 3: "Mahony"}


def subject(disturbed):
    extra = dict(MagDisturbance=[40.0, 0.0, 0.0], MagDisturbanceCenter=[0.0, 0.0, -0.25],
                 MagDisturbanceRadius=0.35) if disturbed else {}
    return IMUVirtualSubject(Task=3, Repetitions=3, SamplingRate=60.0, HeadingDeg=25.0,  # noqa: F405
                             RandomSeed=2, MagHardIronStd=0.0, MagSoftIronStd=0.0, **extra)


def column(table, name):
    a = table.GetColumnByName(name)
    from vtkmodules.util.numpy_support import vtk_to_numpy
    return vtk_to_numpy(a).reshape(a.GetNumberOfTuples(), -1).astype(float)


def qmul(a, b):
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.column_stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def rotate(q, v):
    """v (n, 3) rotated by the unit quaternions q (n, 4): q v q^-1."""
    qv = np.column_stack([np.zeros(len(v)), v])
    conj = q * [1, -1, -1, -1]
    return qmul(qmul(q, qv), conj)[:, 1:]


def aligned_error_deg(q_est, q_true):
    """RMSE (deg) of q_est against q_true after the best constant rotation about
    the earth's vertical: e = q_true q_est^-1, heading offset = circular mean of
    its twist about z."""
    e = qmul(q_true, q_est * [1, -1, -1, -1])
    twist = 2.0 * np.arctan2(e[:, 3], e[:, 0])
    psi = np.arctan2(np.mean(np.sin(twist)), np.mean(np.cos(twist)))
    rz = np.tile([np.cos(psi / 2), 0.0, 0.0, np.sin(psi / 2)], (len(q_est), 1))
    corrected = qmul(rz, q_est)
    w = np.abs(np.sum(corrected * q_true, axis=1)).clip(0.0, 1.0)
    return float(np.sqrt(np.mean(np.degrees(2.0 * np.arccos(w)) ** 2)))


def fuse(src, use, method=0):
    fusion = IMUOrientationFusion(Input=OutputPort(src, 0), MagnetometerUse=use, Method=method)  # noqa: F405
    warnings = []

    @calldata_type(VTK_STRING)
    def on_warning(o, e, msg):
        warnings.append(str(msg))

    fusion.GetClientSideObject().AddObserver(vtkCommand.WarningEvent, on_warning)
    fusion.UpdatePipeline()
    warnings = [w for w in warnings if "Magnetometer not used" in w]
    table = servermanager.Fetch(fusion)
    decisions = {}
    arr = table.GetFieldData().GetAbstractArray("MagnetometerUse")
    if arr is not None:
        for t in range(arr.GetNumberOfTuples()):
            decisions[arr.GetValue(2 * t)] = arr.GetValue(2 * t + 1)
    modes = {p: table.GetFieldData().GetAbstractArray(p + "_ORNT_MODE").GetValue(0) for p in decisions}
    Delete(fusion)  # noqa: F405
    return table, decisions, modes, warnings


results = {}
for disturbed in (False, True):
    src = subject(disturbed)
    imu = servermanager.Fetch(src, idx=0)
    truth = servermanager.Fetch(src, idx=1)
    points = [imu.GetColumnName(i)[:-5] for i in range(imu.GetNumberOfColumns())
              if imu.GetColumnName(i).endswith("_GYRO")]
    earth = np.array(imu.GetFieldData().GetArray("MagneticFieldEarth").GetTuple(0), dtype=float)
    # The independent reference: which sensors were ever in a field that is not the earth's.
    truly = sorted(p for p in points
                   if np.max(np.linalg.norm(rotate(column(truth, p + "_ORNT"), column(imu, p + "_MAGN")) - earth,
                                            axis=1)) > 10.0)
    for method in METHODS:
        for use in ("Automatic", "Always", "Never"):
            table, decisions, modes, warnings = fuse(src, use, method)
            errors = {p: aligned_error_deg(column(table, p + "_ORNT"), column(truth, p + "_ORNT")) for p in FEET}
            results[(disturbed, use, method)] = (decisions, modes, warnings, errors)
            print("%s, %s, %s: feet error (heading aligned) %s; not used: %s; warnings %d"
                  % ("disturbed" if disturbed else "clean", METHODS[method], use,
                     {p: round(v, 2) for p, v in errors.items()},
                     sorted(p for p, d in decisions.items() if d.startswith("not used")), len(warnings)))
    print("disturbed sensors (from the truth): %s" % truly)
    if disturbed:
        c.check(truly == FEET, "the disturbance reaches exactly the feet: %s" % truly)
        dist_truth = truly
    else:
        c.check(truly == [], "clean field: no sensor disturbed: %s" % truly)
    c.check(len(points) == 16, "16 sensors")
    for p in points:
        print("  %-16s %s" % (p, results[(disturbed, "Automatic", 0)][0].get(p)))
    Delete(src)  # noqa: F405

# Clean field: Automatic keeps every magnetometer.
decisions, modes, warnings, errors = results[(False, "Automatic", 0)]
c.check(len(decisions) == 16 and all(d.startswith("used: |m| median") for d in decisions.values()),
        "clean, Automatic: all 16 used with the figures")
c.check(all(m == "9D" for m in modes.values()) and not warnings, "clean, Automatic: all 9D, no warning")
# Disturbed: exactly the disturbed sensors fall back, named in one warning.
decisions, modes, warnings, errors = results[(True, "Automatic", 0)]
dropped = sorted(p for p, d in decisions.items() if d.startswith("not used"))
c.check(dropped == dist_truth, "disturbed, Automatic: exactly the disturbed sensors dropped: %s" % dropped)
c.check(all(modes[p] == ("6D" if p in dropped else "9D") for p in modes), "disturbed: feet 6D, others 9D")
c.check(all(("from the sensors' median" in decisions[p] or "spread" in decisions[p]) for p in dropped),
        "the reason has the figures: %s" % [decisions[p] for p in dropped])
c.check(len(warnings) == 1 and all(p in warnings[0] for p in dropped)
        and not any(q in warnings[0] for q in set(decisions) - set(dropped)),
        "one warning naming exactly the dropped sensors: %s" % warnings)
# Better feet with Automatic than with Always where the method follows the field
# (Madgwick, Mahony); not worse with VQF offline, whose own rejection already copes.
for method in (2, 3):
    auto_err = results[(True, "Automatic", method)][3]
    always_err = results[(True, "Always", method)][3]
    clean_err = results[(False, "Always", method)][3]
    for p in FEET:
        c.check(auto_err[p] < always_err[p], "%s, %s: Automatic %.2f deg < Always %.2f deg"
                % (METHODS[method], p, auto_err[p], always_err[p]))
        c.check(always_err[p] > clean_err[p] + 1.0, "%s, %s: the disturbance hurts with Always (%.2f vs clean %.2f deg)"
                % (METHODS[method], p, always_err[p], clean_err[p]))
auto_err = results[(True, "Automatic", 0)][3]
always_err = results[(True, "Always", 0)][3]
c.check(all(auto_err[p] <= always_err[p] + 0.05 for p in FEET), "VQF offline: Automatic not worse: %s vs %s"
        % (auto_err, always_err))
# Always and Never.
decisions, modes, warnings, errors = results[(True, "Always", 0)]
c.check(all(m == "9D" for m in modes.values()) and all("Always" in d for d in decisions.values()) and not warnings,
        "Always: every magnetometer, unchecked")
decisions, modes, warnings, errors = results[(True, "Never", 0)]
c.check(all(m == "6D" for m in modes.values()) and all("Never" in d for d in decisions.values()),
        "Never: 6D for all")
c.done()
