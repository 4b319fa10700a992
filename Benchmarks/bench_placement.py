# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark: the DEFAULT pipeline on the virtual subject wearing its sensors anywhere.

For each seed, the virtual subject walks (Task 5, 12 strides after 2 s standing still in
the anatomical pose) with every sensor placed at random around its segment and tilted up
to 30 deg (Placement Random, PlacementTilt 30), soft-tissue wobble of 2 deg at heel
strike, a magnetic disturbance near the floor (20 uT at z = 0, falling off within 0.2 m)
and the default sensor errors, sampled at 100 Hz (the rate of the Xsens recordings in
Data/ and ../shared/data; at the thesis's 60 Hz the 14-19 Hz wobble, sampled point-wise as
the virtual subject does, is integrated wrongly by every fusion filter: hip axial rotation
drifts by 3-6 deg in 17 s, where a real sensor integrates internally at a high rate); its
Task 4 with the same seed is the sensor-calibration trial:

  IMUVirtualSubject(Task 5) port 0 --+
                                     +--> IMUCalibration (defaults: ellipsoid, auto still)
  IMUVirtualSubject(Task 4) port 0 --+      --> IMUButterworthFilter (defaults)
      --> IMUOrientationFusion (defaults; "without magnetometers": UseMagnetometer off)
      --> IMUSkeleton (defaults: N-pose + functional, reference window detected) port 1
  against IMUVirtualSubject(Task 5) port 2 (the true joint angles).

Every property not named above keeps its default: this is what a user gets. Per joint the
worst component's RMSE (deg; the shoulder's plane of elevation and axial rotation only
where the elevation exceeds 20 deg, as ISB's Y-X-Y is singular at 0) and the Pearson r of
its largest-range component (where that range exceeds 10 deg).

Run (after building):
  PYTHONPATH=<build>/lib/python3/dist-packages IMU_BUILD_DIR=<build> \\
    xvfb-run -a pvpython Benchmarks/bench_placement.py [seeds, default 1-10] [--check] [--tpose]
With --tpose the subject stands in a T-pose for its first 2 s (IMUVirtualSubject TPose), lowers
the arms, then walks, and IMUSkeleton gets ReferencePose T-pose.
With --check it exits 1 unless every joint meets the bars (with magnetometers 1.5 deg and
r 0.995, without the same, issue 13's bar for both) or, without magnetometers, one of its sensors is named
in the skeleton's warnings (a turn the walk could not determine). The test
pvpython.test_placement_pipeline runs evaluate() and asserts the same.
"""
import os
import sys
import time

import numpy as np

from imumocap import pipeline as ip  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import Delete  # noqa: E402

CHECK = "--check" in sys.argv
TPOSE = "--tpose" in sys.argv
ARGS = [a for a in sys.argv[1:] if a not in ("--check", "--tpose")]
SEEDS = [int(a) for a in ARGS] if ARGS else list(range(1, 11))
#: The bars (--check): with magnetometers (one earth frame), without (each sensor's own heading).
BARS = {True: (1.5, 0.995), False: (1.5, 0.995)}


def joint_errors(got, truth):
    out = {}
    names = [truth.GetColumnName(i) for i in range(truth.GetNumberOfColumns())]
    for name in names:
        if not name.endswith("_JNTANG") or "_included_" in name:
            continue
        ref = np.asarray(ip.column(truth, name), dtype=float).reshape(-1, 3)
        est = np.asarray(ip.column(got, name), dtype=float).reshape(-1, 3)
        n = min(len(ref), len(est))
        ref, est = ref[:n], est[:n]
        worst, best_range, r = 0.0, -1.0, 1.0
        for c in range(3):
            ok = np.isfinite(ref[:, c]) & np.isfinite(est[:, c])
            if name.startswith("shoulder") and c != 1:
                ok &= np.abs(ref[:, 1]) >= 20.0
            if np.count_nonzero(ok) < 3:
                continue
            d = np.remainder(est[ok, c] - ref[ok, c] + 180.0, 360.0) - 180.0
            worst = max(worst, float(np.sqrt(np.mean(d ** 2))))
            span = float(np.ptp(ref[ok, c]))
            if span > best_range:
                best_range = span
                r = float(np.corrcoef(est[ok, c], ref[ok, c])[0, 1]) if span > 10.0 else 1.0
        out[name[:-len("_JNTANG")]] = (worst, r)
    return out


def evaluate(ns, seeds, tpose=False):
    """results[with_mag][seed][joint] = (worst RMSE, r); warnings[with_mag][seed] = text.
    tpose: the subject starts in a T-pose (TPose) and the skeleton is told so (ReferencePose)."""
    results = {True: {}, False: {}}
    warnings = {True: {}, False: {}}
    for seed in seeds:
        options = dict(SamplingRate=100.0, RandomSeed=seed, Placement=4, PlacementTilt=30.0, SoftTissue=2.0,
                       MagFloorDisturbance=[0.0, 20.0, 0.0], MagFloorDisturbanceHeight=0.2)
        subject = ns["IMUVirtualSubject"](Task=5, Repetitions=12, TPose=1 if tpose else 0, **options)
        calib = ns["IMUVirtualSubject"](Task=4, **options)
        truth = ip.fetch(subject, ip.PORT_JOINT_ANGLES)
        calibration = ns["IMUCalibration"](Input=servermanager.OutputPort(subject, ip.PORT_IMU),
                                           Calibration=servermanager.OutputPort(calib, ip.PORT_IMU))
        butter = ns["IMUButterworthFilter"](Input=calibration)
        for with_mag in (True, False):
            fusion = ns["IMUOrientationFusion"](Input=butter, UseMagnetometer=1 if with_mag else 0)
            skeleton = ns["IMUSkeleton"](Input=fusion, ReferencePose="T-pose" if tpose else "N-pose")
            got = ip.fetch(skeleton, 1)
            results[with_mag][seed] = joint_errors(got, truth)
            fd = got.GetFieldData().GetAbstractArray("CalibrationWarnings")
            warnings[with_mag][seed] = fd.GetValue(0) if fd is not None and fd.GetNumberOfValues() else ""
            Delete(skeleton)
            Delete(fusion)
        for proxy in (butter, calibration, calib, subject):
            Delete(proxy)
    return results, warnings


#: Parent and child tracked points of each joint (the default mapping).
JOINT_POINTS = {
    "trunk": ("pelvis", "sternum"),
    "shoulder_left": ("sternum", "upper_arm_left"), "shoulder_right": ("sternum", "upper_arm_right"),
    "elbow_left": ("upper_arm_left", "forearm_left"), "elbow_right": ("upper_arm_right", "forearm_right"),
    "wrist_left": ("forearm_left", "hand_left"), "wrist_right": ("forearm_right", "hand_right"),
    "hip_left": ("pelvis", "upper_leg_left"), "hip_right": ("pelvis", "upper_leg_right"),
    "knee_left": ("upper_leg_left", "lower_leg_left"), "knee_right": ("upper_leg_right", "lower_leg_right"),
    "ankle_left": ("lower_leg_left", "foot_left"), "ankle_right": ("lower_leg_right", "foot_right"),
}


def verdicts(results, warnings, seeds):
    """(with_mag, seed, joint, rmse, r, ok, named) for every joint."""
    out = []
    for with_mag in (True, False):
        bar_rmse, bar_r = BARS[with_mag]
        for s in seeds:
            for j, (e, r) in results[with_mag][s].items():
                ok = e <= bar_rmse and r >= bar_r
                named = any("'%s'" % p in warnings[with_mag][s] for p in JOINT_POINTS.get(j, ()))
                out.append((with_mag, s, j, e, r, ok, named))
    return out


def main():
    env = "PYTHONPATH=%s IMU_BUILD_DIR=%s " % (os.environ.get("PYTHONPATH", ""),
                                               os.environ.get("IMU_BUILD_DIR", ""))
    print("command:", env + "xvfb-run -a pvpython " + " ".join(sys.argv))
    ns = globals()
    ip.load_plugin(ns)
    start = time.time()
    results, warnings = evaluate(ns, SEEDS, TPOSE)
    failed = any(not ok and (with_mag or not named)
                 for with_mag, _, _, _, _, ok, named in verdicts(results, warnings, SEEDS))
    for with_mag in (True, False):
        label = "with magnetometers" if with_mag else "without magnetometers (6D)"
        bar_rmse, bar_r = BARS[with_mag]
        joints = sorted(next(iter(results[with_mag].values())).keys())
        print()
        print("Walking%s, random placements, %s: worst-component RMSE (deg) per joint over seeds %s"
              % (" from a T-pose" if TPOSE else "", label, SEEDS))
        print("%-16s %8s %8s %8s %8s" % ("joint", "mean", "max", "min r", "seed(max)"))
        for j in joints:
            e = [results[with_mag][s][j][0] for s in SEEDS]
            r = [results[with_mag][s][j][1] for s in SEEDS]
            worst_seed = SEEDS[int(np.argmax(e))]
            ok = max(e) <= bar_rmse and min(r) >= bar_r
            print("%-16s %8.2f %8.2f %8.4f %8d%s" % (j, np.mean(e), max(e), min(r), worst_seed,
                                                     "" if ok else "   ABOVE THE BAR"))
        allmax = max(max(v[0] for v in results[with_mag][s].values()) for s in SEEDS)
        allr = min(min(v[1] for v in results[with_mag][s].values()) for s in SEEDS)
        print("all joints, all seeds: worst RMSE %.2f deg, lowest r %.4f (bar %.1f deg, r %.3f)"
              % (allmax, allr, bar_rmse, bar_r))
        for s in SEEDS:
            if warnings[with_mag][s]:
                print("  seed %d warnings: %s" % (s, warnings[with_mag][s].replace("\n", " | ")))
    print("total %.1f s" % (time.time() - start))
    if CHECK and failed:
        sys.exit(1)


if __name__ == "__main__":
    main()
