# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark: the real qmt recording (Data/qmt-full-body, 16 IMUs, no magnetometer, the
shank sensors worn 116-127 deg around the shanks) through the DEFAULT path
(MotionBIDSReader -> IMUOrientationFusion -> IMUSkeleton, every property at its default:
N-pose + functional mounting, reference window detected) beside the previous README
recipe (VQF offline 6D, N-pose with per-sensor heading over 1-2.5 s, functional knee axis)
and the thesis's mounting (IMUSkeleton Mounting Thesis, the old GUI default).

Knee and hip flexion and ab/adduction while walking (58-98 s), sitting (16-34 s) and
standing (45-48.5 s), the windows of Testing/Python/test_skeleton_knee_axis.py. No optical
reference exists for this recording: the figures are for plausibility (knee walking range
about 0-60/70 deg, sitting about 80-90 deg, standing near 0, small ab/adduction).

Run: PYTHONPATH=<build>/lib/python3/dist-packages IMU_BUILD_DIR=<build> \\
       xvfb-run -a pvpython Benchmarks/bench_qmt_default.py
"""
import os
import sys

import numpy as np

from imumocap import pipeline as ip

from paraview.simple import Delete  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
TSV = os.path.join(HERE, "..", "Data", "qmt-full-body", "sub-01", "motion",
                   "sub-01_task-fullbody_tracksys-imu_motion.tsv")
PHASES = {"walking": (58.0, 98.0), "sitting": (16.0, 34.0), "standing": (45.0, 48.5)}


def summary(table, name):
    t = np.asarray(ip.column(table, "time"), dtype=float)
    out = {}
    for joint in ("knee", "hip"):
        for side in ("left", "right"):
            a = np.asarray(ip.column(table, "%s_%s_JNTANG" % (joint, side)), dtype=float).reshape(-1, 3)
            w = (t >= PHASES["walking"][0]) & (t <= PHASES["walking"][1])
            s = (t >= PHASES["sitting"][0]) & (t <= PHASES["sitting"][1])
            st = (t >= PHASES["standing"][0]) & (t <= PHASES["standing"][1])
            out[(joint, side)] = (np.nanmin(a[w, 0]), np.nanmax(a[w, 0]), np.nanpercentile(a[w, 0], 99.5),
                                  np.nanpercentile(a[w, 1], 5), np.nanpercentile(a[w, 1], 95),
                                  np.nanmedian(a[s, 0]), np.nanmedian(a[s, 1]),
                                  np.nanmin(a[st, 0]), np.nanmax(a[st, 0]))
    return out


def main():
    print("command: PYTHONPATH=%s IMU_BUILD_DIR=%s xvfb-run -a pvpython %s" % (
        os.environ.get("PYTHONPATH", ""), os.environ.get("IMU_BUILD_DIR", ""), " ".join(sys.argv)))
    ns = globals()
    ip.load_plugin(ns)
    runs = {}
    reader = ns["MotionBIDSReader"](FileName=TSV)
    fusion = ns["IMUOrientationFusion"](Input=reader)
    default = ns["IMUSkeleton"](Input=fusion)
    runs["default path"] = ip.fetch(default, 1)
    notes = runs["default path"].GetFieldData().GetAbstractArray("CalibrationNotes").GetValue(0)
    warns = runs["default path"].GetFieldData().GetAbstractArray("CalibrationWarnings").GetValue(0)
    thesis = ns["IMUSkeleton"](Input=fusion, Mounting=0)
    runs["thesis mounting"] = ip.fetch(thesis, 1)
    r2, f2, old = ip.real_skeleton(ns, TSV)
    runs["previous recipe"] = ip.fetch(old, 1)
    print()
    print("%-16s %-11s | %-27s | %-17s | %-18s | %-14s" % (
        "path", "joint", "walking flexion min..max (P99.5)", "walking abd P5..P95", "sitting flex / abd",
        "standing flex"))
    for name, table in runs.items():
        for (joint, side), v in summary(table, name).items():
            print("%-16s %-11s | %6.1f .. %6.1f (%6.1f) deg | %6.1f .. %6.1f deg | %6.1f / %6.1f deg | %5.1f .. %5.1f"
                  % (name, joint + " " + side, *v))
    print()
    print("default path, warnings:\n  " + warns.replace("\n", "\n  "))
    print("default path, calibration notes:\n  " + notes.replace("\n", "\n  "))


if __name__ == "__main__":
    main()
