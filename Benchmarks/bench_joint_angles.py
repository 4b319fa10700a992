# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark (not a test): joint-angle accuracy of the full pipeline on the
virtual subject, next to the thesis's Table 1 (IMU against optical motion
capture).

For each of the virtual subject's tasks A (1, shoulder abduction), B (2, elbow
flexion) and C (3, hip flexion, knee flexion reported) with the DEFAULT sensor
errors and one RandomSeed, and its Task 4 ("Sensor calibration", off the body;
same seed => same sensor errors) as the calibration trial:

  IMUVirtualSubject(Task) port 0 --+
                                   +--> IMUCalibration (Ellipsoid, AutoStill)
  IMUVirtualSubject(Task=4) port 0 -+      --> IMUButterworthFilter (Preset Thesis: low-pass 3rd order 5 Hz causal, or none)
      --> IMUOrientationFusion (VQF offline, VQF, Trust)
      --> IMUSkeleton (Mounting Thesis) port 1
  against IMUVirtualSubject(Task) port 2 (ground-truth joint angles).

Primary joints: task A shoulder elevation (component 1 of shoulder_*_JNTANG),
task B elbow flexion (component 0 of elbow_*_JNTANG), task C knee flexion
(component 0 of knee_*_JNTANG). RMSE (deg) and Pearson r, raw and "as the
thesis did" (means shifted equal; IMU angles low-passed 1 Hz, 4th-order
zero-lag = scipy.signal.butter(2, 1 Hz) + filtfilt).

Run (after building; under xvfb-run since pvpython needs an X display):
  PYTHONPATH=<build>/lib/python3/dist-packages IMU_BUILD_DIR=<build> \\
    xvfb-run -a pvpython Benchmarks/bench_joint_angles.py [seed]
"""
import os
import sys
import time

import numpy as np
from scipy import signal

HERE = os.path.dirname(os.path.abspath(__file__))
from imumocap import pipeline as ip  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import Delete  # noqa: E402

SEED = int(sys.argv[1]) if len(sys.argv) > 1 else 1

#: The thesis's Table 1 (IMU vs optical, /work/shared/notes/anchors.md): (RMSE deg, r).
THESIS = {
    ("shoulder", "left"): (2.56, 1.00), ("shoulder", "right"): (10.73, 0.95),
    ("elbow", "left"): (8.55, 0.99), ("elbow", "right"): (9.00, 0.99),
    ("knee", "left"): (5.58, 0.99), ("knee", "right"): (5.93, 0.99),
}
#: task -> (joint, component, clinical name)
TASKS = {1: ("shoulder", 1, "elevation"), 2: ("elbow", 0, "flexion"), 3: ("knee", 0, "flexion")}
FUSION = [(5, "VQF offline"), (4, "VQF"), (1, "Trust")]
PREFILTER = [(True, "LP3 5Hz causal"), (False, "no filter")]


def command_line():
    env = "PYTHONPATH=%s IMU_BUILD_DIR=%s " % (os.environ.get("PYTHONPATH", ""),
                                               os.environ.get("IMU_BUILD_DIR", ""))
    return env + "xvfb-run -a pvpython " + " ".join(sys.argv)


def joint_column(table, joint, side, comp):
    return np.asarray(ip.column(table, "%s_%s_JNTANG" % (joint, side), comp), dtype=float)


def metrics(est, ref):
    """RMSE (deg) and Pearson r over the samples where both are finite."""
    ok = np.isfinite(est) & np.isfinite(ref)
    e, r = est[ok], ref[ok]
    if len(e) < 3:
        return float("nan"), float("nan"), int(np.count_nonzero(~ok))
    rmse = float(np.sqrt(np.mean((e - r) ** 2)))
    pr = float(np.corrcoef(e, r)[0, 1])
    return rmse, pr, int(np.count_nonzero(~ok))


def best_lag(est, ref, fs, max_seconds=0.3):
    """Delay (s) of est behind ref that minimises the RMSE (a diagnostic of
    filter lag; positive = the IMU angle lags)."""
    ok = np.isfinite(est) & np.isfinite(ref)
    e, r = np.where(ok, est, 0.0), np.where(ok, ref, 0.0)
    best, best_k = np.inf, 0
    for k in range(0, int(max_seconds * fs) + 1):
        d = e[k:] - r[:len(r) - k]
        m = ok[k:] & ok[:len(ok) - k]
        v = np.mean(d[m] ** 2) if np.any(m) else np.inf
        if v < best:
            best, best_k = v, k
    return best_k / fs


def thesis_style(est, ref, fs):
    """The thesis's post-processing: IMU angles low-passed 1 Hz, 4th-order
    zero-lag (2nd-order Butterworth run forward and backward), then the IMU
    mean shifted onto the reference mean."""
    ok = np.isfinite(est)
    out = np.full_like(est, np.nan)
    if np.count_nonzero(ok) > 20:
        b, a = signal.butter(2, 1.0, fs=fs)
        out[ok] = signal.filtfilt(b, a, est[ok])
    both = np.isfinite(out) & np.isfinite(ref)
    out += np.mean(ref[both]) - np.mean(out[both])
    return out


def main():
    print("command:", command_line())
    print("seed %d; default sensor errors; calibration trial: IMUVirtualSubject(Task=4) with the same seed" % SEED)
    # LoadPlugin treats an empty namespace as "none given" and fills
    # paraview.simple's own: hand it this module's (non-empty) globals.
    ns = globals()
    ip.load_plugin(ns)
    t_start = time.time()

    calib_subject = ns["IMUVirtualSubject"](Task=4, RandomSeed=SEED)
    rows = []  # (task, prefilter, fusion, side, raw rmse, raw r, th rmse, th r, nan count)
    for task, (joint, comp, cname) in TASKS.items():
        subject = ns["IMUVirtualSubject"](Task=task, RandomSeed=SEED)
        truth = ip.fetch(subject, ip.PORT_JOINT_ANGLES)
        t_truth = np.asarray(ip.column(truth, "time"), dtype=float)
        fs = 1.0 / np.median(np.diff(t_truth))
        calibration = ns["IMUCalibration"](
            Input=servermanager.OutputPort(subject, ip.PORT_IMU),
            Calibration=servermanager.OutputPort(calib_subject, ip.PORT_IMU))
        calibration.MagnetometerMethod = 2  # Ellipsoid
        calibration.GyroscopeBias = 1  # AutoStill
        calibration.UpdatePipeline()
        butter = ns["IMUButterworthFilter"](Input=calibration)
        butter.Preset = 1  # Thesis: low-pass 3rd order 5 Hz causal on ACCEL, GYRO, MAGN
        for use_filter, fname in PREFILTER:
            fusion_input = butter if use_filter else calibration
            for method, mname in FUSION:
                fusion = ns["IMUOrientationFusion"](Input=fusion_input, Method=method)
                skeleton = ns["IMUSkeleton"](Input=fusion, Mounting=0)
                got = ip.fetch(skeleton, 1)
                t_got = np.asarray(ip.column(got, "time"), dtype=float)
                if len(t_got) != len(t_truth) or np.max(np.abs(t_got - t_truth)) > 1e-9:
                    print("WARNING: task %d %s/%s: time columns differ (%d vs %d rows)"
                          % (task, fname, mname, len(t_got), len(t_truth)))
                for side in ("left", "right"):
                    ref = joint_column(truth, joint, side, comp)
                    est = joint_column(got, joint, side, comp)
                    if len(est) != len(ref):
                        est = np.interp(t_truth, t_got, est)
                    r_rmse, r_r, nans = metrics(est, ref)
                    t_rmse, t_r, _ = metrics(thesis_style(est, ref, fs), ref)
                    lag = best_lag(est, ref, fs)
                    rows.append((task, fname, mname, side, r_rmse, r_r, t_rmse, t_r, nans, lag))
                Delete(skeleton)
                Delete(fusion)
        Delete(butter)
        Delete(calibration)
        Delete(subject)

    print()
    print("Primary joint angles, IMU pipeline vs the virtual subject's ground truth (deg); "
          "thesis Table 1 = IMU vs optics")
    print("raw = pipeline output as is; th = as the thesis did (IMU low-passed 1 Hz 4th-order zero-lag, "
          "means shifted equal); lag = delay of the IMU angle minimising the raw RMSE")
    head = "%-4s %-14s %-11s %-24s | %8s %6s | %8s %6s | %6s | %8s %6s" % (
        "task", "prefilter", "fusion", "joint", "raw RMSE", "raw r", "th RMSE", "th r", "lag ms",
        "thesis", "th. r")
    print(head)
    print("-" * len(head))
    for task, fname, mname, side, r_rmse, r_r, t_rmse, t_r, nans, lag in rows:
        joint, _, cname = TASKS[task]
        ref_rmse, ref_r = THESIS[(joint, side)]
        label = "%s %s %s" % (side, joint, cname)
        print("%-4s %-14s %-11s %-24s | %8.2f %6.3f | %8.2f %6.3f | %6.0f | %8.2f %6.2f%s" % (
            ip.TASK_LABELS[task], fname, mname, label, r_rmse, r_r, t_rmse, t_r, 1000 * lag, ref_rmse, ref_r,
            ("  (%d NaN rows)" % nans) if nans else ""))

    print()
    print("Best pipeline per primary joint (raw RMSE), goal <= 2 deg and r >= 0.99:")
    for task, (joint, _, cname) in TASKS.items():
        for side in ("left", "right"):
            cand = [r for r in rows if r[0] == task and r[3] == side and np.isfinite(r[4])]
            if not cand:
                print("  %s %s: no finite result" % (side, joint))
                continue
            best = min(cand, key=lambda r: r[4])
            ok = best[4] <= 2.0 and best[5] >= 0.99
            print("  %-5s %-8s %-14s %-11s RMSE %.2f r %.3f  %s" % (
                side, joint, best[1], best[2], best[4], best[5], "meets goal" if ok else "MISSES goal"))
    for fname, _ in [(p[1], 0) for p in PREFILTER]:
        sel = [r for r in rows if r[1] == fname and r[2] == FUSION[0][1]]
        met = all(r[4] <= 2.0 and r[5] >= 0.99 for r in sel)
        print("Pipeline %s + %s: worst raw RMSE %.2f deg, lowest r %.3f, mean lag %.0f ms: %s" % (
            fname, FUSION[0][1], max(r[4] for r in sel), min(r[5] for r in sel),
            1000 * np.mean([r[9] for r in sel]),
            "every primary joint meets the goal" if met else "goal NOT met for every joint"))
    print("total %.1f s" % (time.time() - t_start))


main()
