"""Benchmark (not a test): orientation accuracy on the BROAD trials through the ParaView pipeline.

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a pvpython Benchmarks/bench_broad.py \\
        [BROAD_DIR [CACHE_DIR]]

BROAD_DIR (default ../shared/data/broad, or $IMU_SHARED_DATA_DIR/broad) holds BROAD trials as
HDF5 files (D. Laidig, M. Caruso, A. Cereatti, T. Seel, "BROAD - A Benchmark for Robust
Inertial Orientation Estimation", Data 6(7), 2021, doi:10.3390/data6070072; CC-BY-4.0).
Each trial is converted once into Motion-BIDS in CACHE_DIR (default build/broad-bids) by
Scripts/convert_broad_to_bids.py (run with /usr/bin/python3, which has h5py), then for each
method (Trust, Madgwick, Mahony, VQF, VQF offline) the IMU tracking system runs through
MotionBIDSReader -> IMUOrientationFusion with the filter's default parameters (one parameter
set for all trials), and the `imu_ORNT` output is compared with the optical tracking
system's reference (read by a second MotionBIDSReader) as BROAD defines the errors:
    e = q_est (x) q_ref^-1 (earth frame), total = 2 acos|e_w|,
    heading = 2 atan|e_z / e_w|, inclination = 2 acos sqrt(e_w^2 + e_z^2),
RMSE over the samples of the movement mask (imu_MISC == 1, reference finite); a set of
trials is summarised by the mean of the per-trial RMSEs. Prints one table per metric
(trials x methods, degrees) and the seconds each method took.
"""
import glob
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.dirname(HERE)
from imumocap import pipeline as ip  # noqa: E402
from paraview.simple import Delete  # noqa: E402

METHODS = ["Trust", "Madgwick", "Mahony", "VQF", "VQFOffline"]


def convert_all(broad_dir, cache):
    """Converts every trial not yet in the cache; returns (trial, imu tsv, optical tsv) rows."""
    files = sorted(glob.glob(os.path.join(broad_dir, "*.hdf5")))
    if not files:
        sys.exit("bench_broad: no .hdf5 files in %s" % broad_dir)
    converter = os.path.join(SOURCE_DIR, "Scripts", "convert_broad_to_bids.py")
    motion = os.path.join(cache, "sub-01", "motion")
    out = []
    for f in files:
        trial = os.path.basename(f)[:-5]
        task = "".join(ch for ch in trial if ch.isalnum())
        stem = os.path.join(motion, "sub-01_task-%s_tracksys-" % task)
        imu, opt = stem + "imu_motion.tsv", stem + "optical_motion.tsv"
        if not (os.path.exists(imu) and os.path.exists(opt)
                and os.path.getmtime(imu) >= os.path.getmtime(f)):
            subprocess.run(["/usr/bin/python3", converter, f, cache], check=True,
                           stdout=subprocess.DEVNULL)
        out.append((trial, imu, opt))
    return out


def method_labels(fusion):
    """The proxy's label of each method (e.g. "Trust (Hahn & Marr 2017)" for Trust)."""
    available = list(fusion.GetProperty("Method").Available)
    labels = {}
    for m in METHODS:
        key = m.lower()
        hits = [a for a in available if a.lower() == key]
        if not hits:
            hits = [a for a in available if a.lower().startswith(key)
                    and ("offline" in a.lower()) == ("offline" in key)]
        if len(hits) != 1:
            sys.exit("bench_broad: IMUOrientationFusion has no unique Method for %r (has %s)" % (m, available))
        labels[m] = hits[0]
    return labels


def quaternions(table, name):
    return np.column_stack([ip.column(table, name, c) for c in range(4)])


def errors(q, ref, mask):
    """Total, heading and inclination RMSE (degrees) as BROAD defines them."""
    # e = q (x) ref^-1, ref^-1 = conjugate of a unit quaternion
    w1, x1, y1, z1 = q.T
    w2, x2, y2, z2 = ref[:, 0], -ref[:, 1], -ref[:, 2], -ref[:, 3]
    ew = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    ez = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
    with np.errstate(invalid="ignore", divide="ignore"):
        total = 2.0 * np.arccos(np.clip(np.abs(ew), 0.0, 1.0))
        heading = 2.0 * np.arctan(np.abs(ez / ew))
        incl = 2.0 * np.arccos(np.clip(np.sqrt(ew * ew + ez * ez), 0.0, 1.0))
    use = mask & np.isfinite(total) & np.isfinite(heading) & np.isfinite(incl)
    if not use.any():
        return (float("nan"),) * 3
    return tuple(float(np.degrees(np.sqrt(np.mean(e[use] ** 2)))) for e in (total, heading, incl))


def main():
    shared = os.environ.get("IMU_SHARED_DATA_DIR", os.path.join(SOURCE_DIR, "..", "shared", "data"))
    broad_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(shared, "broad")
    build = os.environ.get("IMU_BUILD_DIR", os.path.join(SOURCE_DIR, "build"))
    cache = sys.argv[2] if len(sys.argv) > 2 else os.path.join(build, "broad-bids")
    trials = convert_all(broad_dir, cache)

    ns = globals()
    ip.load_plugin(ns)
    results = {}  # (trial, method) -> (total, heading, incl)
    seconds = {m: 0.0 for m in METHODS}
    for trial, imu_path, opt_path in trials:
        opt = ns["MotionBIDSReader"](FileName=opt_path)
        opt_table = ip.fetch(opt)
        ref = quaternions(opt_table, "imu_ORNT")
        mask = ip.column(opt_table, "imu_MISC") > 0.5
        reader = ns["MotionBIDSReader"](FileName=imu_path)
        reader.UpdatePipeline()
        fusion = ns["IMUOrientationFusion"](Input=reader)
        # Every method with its magnetometer, as the published figures: the automatic
        # check would fuse trial 33 (a magnet on the sensor, |m| spread 18 %) 6D, with a
        # heading of its own that the optical reference does not share.
        fusion.MagnetometerUse = "Always"
        labels = method_labels(fusion)
        for method in METHODS:
            fusion.Method = labels[method]
            t0 = time.perf_counter()
            fusion.UpdatePipeline()
            seconds[method] += time.perf_counter() - t0
            q = quaternions(ip.fetch(fusion), "imu_ORNT")
            if q.shape != ref.shape:
                sys.exit("bench_broad: %s: %d estimated rows, %d reference rows"
                         % (trial, q.shape[0], ref.shape[0]))
            results[(trial, method)] = errors(q, ref, mask)
        Delete(fusion)
        Delete(reader)
        Delete(opt)

    width = max(len(t) for t, _, _ in trials) + 2
    for k, metric in enumerate(["total", "heading", "inclination"]):
        print("\nBROAD %s RMSE (deg), %d trials, default parameters" % (metric, len(trials)))
        print("| %-*s | " % (width, "trial") + " | ".join("%11s" % m for m in METHODS) + " |")
        print("|" + "-" * (width + 2) + "|" + "|".join("-" * 13 for _ in METHODS) + "|")
        for trial, _, _ in trials:
            print("| %-*s | " % (width, trial)
                  + " | ".join("%11.2f" % results[(trial, m)][k] for m in METHODS) + " |")
        means = [np.mean([results[(t, m)][k] for t, _, _ in trials]) for m in METHODS]
        print("| %-*s | " % (width, "**mean**") + " | ".join("%11.2f" % v for v in means) + " |")
    print("\nseconds per method over all trials (pipeline update): "
          + ", ".join("%s %.2f" % (m, seconds[m]) for m in METHODS))


if __name__ == "__main__":
    main()
