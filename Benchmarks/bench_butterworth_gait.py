# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark (not a test): what a Butterworth prefilter in front of fusion does
to the joint angles of real walking (issue 13).

The bundled real recording Data/qmt-full-body (16 IMUs at 100 Hz, no
magnetometer; standing, sitting, walking) runs through the README's recipe
for it (imumocap.pipeline.real_skeleton: MotionBIDSReader -> IMUOrientationFusion
(VQF offline, 6D) -> IMUSkeleton (N-pose with per-sensor heading, lowest point
on the ground, functional knee axis)) with an IMUButterworthFilter between the
reader and the fusion, for each setting:

  none                     no prefilter
  thesis causal            the thesis's incoming filter: 3rd order, 5 Hz, causal, ACCEL GYRO MAGN
  thesis zero-phase        the same, forward-backward
  ACCEL 5 Hz causal        3rd order, 5 Hz, causal on ACCEL only
  all types 15 Hz causal   3rd order, 15 Hz, causal on ACCEL GYRO MAGN
  default                  IMUButterworthFilter with its default properties

and prints per setting the walking (imumocap.pipeline.QMT_WALKING) minimum and
maximum of knee and hip flexion (ISB, component 0), both sides. Then a
spectrum of the leg gyroscopes while walking: the fraction of the angular-rate
signal's energy (mean removed) above 3, 5, 10 and 15 Hz, and the RMS of what the
thesis's 5 Hz causal filter removes from them (rad/s).

Run (after building; pvpython needs an X display):
  PYTHONPATH=<build>/lib/python3/dist-packages IMU_BUILD_DIR=<build> \\
    xvfb-run -a pvpython Benchmarks/bench_butterworth_gait.py
"""
import numpy as np
from scipy import signal

from imumocap import pipeline as ip  # noqa: E402

from paraview import servermanager  # noqa: E402,F401
from paraview.simple import Delete  # noqa: E402,F401

ns = globals()
ip.load_plugin(ns)

SETTINGS = [
    ("none", None),
    ("thesis causal", dict(Preset=1)),
    ("thesis zero-phase", dict(Types="ACCEL GYRO MAGN", Order=3, CutoffFrequency=5.0, Mode=1)),
    ("ACCEL 5 Hz causal", dict(Types="ACCEL", Order=3, CutoffFrequency=5.0, Mode=0)),
    ("ACCEL MAGN 5 Hz zero-phase", dict(Types="ACCEL MAGN", Order=3, CutoffFrequency=5.0, Mode=1)),
    ("ACCEL MAGN 10 Hz causal", dict(Types="ACCEL MAGN", Order=3, CutoffFrequency=10.0, Mode=0)),
    ("ACCEL MAGN 15 Hz causal", dict(Types="ACCEL MAGN", Order=3, CutoffFrequency=15.0, Mode=0)),
    ("ACCEL MAGN 20 Hz causal", dict(Types="ACCEL MAGN", Order=3, CutoffFrequency=20.0, Mode=0)),
    ("all types 10 Hz causal", dict(Types="ACCEL GYRO MAGN", Order=3, CutoffFrequency=10.0, Mode=0)),
    ("all types 15 Hz causal", dict(Types="ACCEL GYRO MAGN", Order=3, CutoffFrequency=15.0, Mode=0)),
    ("default", dict()),
]
JOINTS = [("knee", "left"), ("knee", "right"), ("hip", "left"), ("hip", "right")]


def run(props):
    reader, fusion, skeleton = ip.real_skeleton(ns, ip.QMT_MOTION_TSV)
    if props is not None:
        flt = ns["IMUButterworthFilter"](Input=reader)
        for key, value in props.items():
            setattr(flt, key, value)
        fusion.Input = flt
    skeleton.UpdatePipeline()
    table = skeleton.GetClientSideObject().GetOutputDataObject(1)
    t = ip.column(table, "time")
    walk = (t >= ip.QMT_WALKING[0]) & (t <= ip.QMT_WALKING[1])
    out = {}
    for joint, side in JOINTS:
        flex = ip.column(table, "%s_%s_JNTANG" % (joint, side), 0)[walk]
        out[(joint, side)] = (float(np.min(flex)), float(np.max(flex)))
    return out


header = "%-28s" % "setting" + "".join("%22s" % ("%s %s min..max" % js) for js in JOINTS)
print("walking %.0f-%.0f s, flexion in degrees" % tuple(ip.QMT_WALKING))
print(header)
for name, props in SETTINGS:
    r = run(props)
    print("%-28s" % name + "".join("%22s" % ("%.1f .. %.1f" % r[js]) for js in JOINTS))

# The spectrum argument: how much of the leg gyroscopes' signal lies above a cutoff.
reader = ns["MotionBIDSReader"](FileName=ip.QMT_MOTION_TSV)
reader.UpdatePipeline()
table = reader.GetClientSideObject().GetOutput()
t = ip.column(table, "time")
fs = 1.0 / np.median(np.diff(t))
walk = (t >= ip.QMT_WALKING[0]) & (t <= ip.QMT_WALKING[1])
sos = signal.butter(3, 5.0, fs=fs, output="sos")
print("\nleg sensors while walking (fs %.0f Hz): energy above 3 / 5 / 10 / 15 Hz, "
      "RMS removed by the 5 Hz causal filter, peak |w|" % fs)
for point, typ in [(p, t) for t in ("GYRO", "ACCEL") for p in (
        "upper_leg_left", "upper_leg_right", "lower_leg_left", "lower_leg_right", "foot_left", "foot_right")]:
    g = ip.column(table, point + "_" + typ)
    w = g[walk] - g[walk].mean(axis=0)
    f, p = signal.welch(w, fs=fs, nperseg=512, axis=0)
    p = p.sum(axis=1)
    share = [100.0 * p[f > fc].sum() / p.sum() for fc in (3.0, 5.0, 10.0, 15.0)]
    filtered = np.column_stack([signal.sosfilt(sos, g[:, k], zi=signal.sosfilt_zi(sos) * g[0, k])[0] for k in range(3)])
    removed = np.sqrt(np.mean(np.sum((g[walk] - filtered[walk]) ** 2, axis=1)))
    unit = "rad/s" if typ == "GYRO" else "m/s2"
    print("%-22s %5.1f%% %5.1f%% %5.2f%% %5.2f%%   %.2f %s   %.1f %s"
          % (point + "_" + typ, share[0], share[1], share[2], share[3], removed, unit, np.max(np.linalg.norm(g[walk], axis=1)), unit))
