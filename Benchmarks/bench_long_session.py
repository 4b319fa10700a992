# SPDX-License-Identifier: BSD-3-Clause
"""One long session on one machine (issue 16): wall time and peak memory per stage.

For each length (default 1, 10 and 60 minutes) the virtual subject (task A, 16 sensors,
148 Hz, seed 2017) is written as Motion-BIDS with full-precision values, then a fresh
process runs the main job's pipeline on the file with the plugin's VTK classes -- read
(MotionBIDSReader), Butterworth (IMUButterworthFilter, defaults), fusion
(IMUOrientationFusion, default method), skeleton (IMUSkeleton, defaults) -- printing per stage
the wall time and the peak resident memory reached in it (VmHWM, reset before each stage
through /proc/self/clear_refs), the reader's MB/s and the fusion's samples per second.
The same once more with each stage's output released after the next stage read it (VTK's
ReleaseDataFlag, as the study runner does: a trial runs once). Then the time a new figure
costs when scrubbing (IMUSkeleton.UpdateTimeStep at 200 times
spread over the trial, the joint-angle table not recomputed), IMUCalibration (defaults) on
the trial (not a stage of the main job: its sensor loop's figure), and the reader once more on
the same session written with SignificantDigits 7 (the compact form).
Not a test; the figures go to the README's results table.

Run: IMU_BUILD_DIR=build PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 \\
       Benchmarks/bench_long_session.py [minutes ...]
(The stages run their sensors on every core unless VTK_SMP_BACKEND_IN_USE names a backend:
VTK_SMP_BACKEND_IN_USE=Sequential for one core.)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

RATE = 148.0


def vm(key):
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0  # MiB
    return float("nan")


def reset_peak():
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    except OSError:
        pass


def generate(minutes, folder, digits=0):
    import imumocap
    src = imumocap.vtkIMUVirtualSubject()
    src.SetTask(1)
    src.SetSamplingRate(RATE)
    src.SetRandomSeed(2017)
    src.SetRepetitions(max(1, int(round(minutes * 60.0 / 4.0))))
    task = "long" if digits == 0 else "long%d" % digits
    path = os.path.join(folder, "sub-01", "motion", "sub-01_task-%s_tracksys-imu_motion.tsv" % task)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    w = imumocap.vtkMotionBIDSWriter()
    w.SetInputConnection(src.GetOutputPort(0))
    w.SetFileName(path)
    w.SetSignificantDigits(digits)
    w.Write()
    return path


def run(path, released=False):
    import imumocap
    from vtkmodules.vtkCommonCore import vtkSMPTools
    # The stages' sensor loops (Common/vtkIMUSensorLoop.h): the user's VTK_SMP_BACKEND_IN_USE,
    # else STDThread on every core.
    backend = os.environ.get("VTK_SMP_BACKEND_IN_USE") or "STDThread"
    vtkSMPTools.SetBackend(backend)
    out = {"file_MB": os.path.getsize(path) / 1e6, "smp": "sensor loops %s, %d threads" % (
        backend, vtkSMPTools.GetEstimatedNumberOfThreads())}
    stages = []
    reader = imumocap.vtkMotionBIDSReader()
    reader.SetFileName(path)
    stages.append(("read", reader, 0))
    bw = imumocap.vtkIMUButterworthFilter()
    bw.SetInputConnection(reader.GetOutputPort())
    stages.append(("butterworth", bw, 0))
    fus = imumocap.vtkIMUOrientationFusion()
    fus.SetInputConnection(bw.GetOutputPort())
    stages.append(("fusion", fus, 0))
    sk = imumocap.vtkIMUSkeleton()
    sk.SetInputConnection(fus.GetOutputPort())
    stages.append(("skeleton", sk, 1))
    if released:
        # The study runner's way (one pass per trial): each stage's output is released once
        # the next stage has read it (VTK's ReleaseDataFlag).
        for alg in (reader, bw, fus):
            alg.SetReleaseDataFlag(1)
    total = 0.0
    for name, alg, port in stages:
        reset_peak()
        t0 = time.perf_counter()
        alg.Update(port)
        dt = time.perf_counter() - t0
        total += dt
        out[name + "_s"] = dt
        out[name + "_peak_MiB"] = vm("VmHWM")
    table = sk.GetOutputDataObject(1)
    out["rows"] = table.GetNumberOfRows()
    out["total_s"] = total
    out["read_MB_per_s"] = out["file_MB"] / out["read_s"]
    out["fusion_Msamples_per_s"] = out["rows"] * 16 / out["fusion_s"] / 1e6
    out["peak_MiB"] = max(out[n + "_peak_MiB"] for n, _, _ in stages)
    if released:
        return out  # a released chain is read again for a new time: no scrubbing there
    # Scrubbing: a new time on the figure's port, as the GUI's time slider asks.
    t_last = table.GetColumnByName("time").GetValue(out["rows"] - 1)
    steps = [t_last * (k + 0.5) / 200.0 for k in range(200)]
    per = []
    for t in steps:
        t0 = time.perf_counter()
        sk.UpdateTimeStep(t)
        per.append(time.perf_counter() - t0)
    per.sort()
    out["scrub_ms_median"] = per[len(per) // 2] * 1e3
    out["scrub_ms_max"] = per[-1] * 1e3
    # Not a stage of the main job: IMUCalibration (defaults) on the same trial, for its
    # sensor loop's figure.
    cal = imumocap.vtkIMUCalibration()
    cal.SetInputConnection(reader.GetOutputPort())
    t0 = time.perf_counter()
    cal.Update()
    out["calibration_s"] = time.perf_counter() - t0
    return out


def main(argv):
    if len(argv) > 2 and argv[1] in ("--run", "--run-released"):
        print("RESULT " + json.dumps(run(argv[2], argv[1] == "--run-released")), flush=True)
        return
    if len(argv) > 2 and argv[1] == "--read":
        import imumocap
        reader = imumocap.vtkMotionBIDSReader()
        reader.SetFileName(argv[2])
        reset_peak()
        t0 = time.perf_counter()
        reader.Update()
        dt = time.perf_counter() - t0
        print("RESULT " + json.dumps({"read_s": dt, "file_MB": os.path.getsize(argv[2]) / 1e6,
                                      "peak_MiB": vm("VmHWM")}), flush=True)
        return
    minutes = [float(a) for a in argv[1:]] or [1.0, 10.0, 60.0]
    rows = []
    for m in minutes:
        work = tempfile.mkdtemp(prefix="imu_long_")
        try:
            t0 = time.time()
            path = generate(m, work)
            gen = time.time() - t0
            res = subprocess.run([sys.executable if "pvpython" not in sys.executable else sys.executable,
                                  os.path.abspath(__file__), "--run", path], capture_output=True, text=True)
            line = [l for l in res.stdout.splitlines() if l.startswith("RESULT ")]
            if not line:
                print("%.0f min: the run failed: %s" % (m, res.stderr[-2000:]))
                continue
            r = json.loads(line[0][7:])
            r["minutes"] = m
            r["generate_s"] = gen
            rows.append(r)
            res = subprocess.run([sys.executable, os.path.abspath(__file__), "--run-released", path],
                                 capture_output=True, text=True)
            line = [l for l in res.stdout.splitlines() if l.startswith("RESULT ")]
            rel = json.loads(line[0][7:]) if line else None
            compact = generate(m, work, digits=7)
            res = subprocess.run([sys.executable, os.path.abspath(__file__), "--read", compact],
                                 capture_output=True, text=True)
            line = [l for l in res.stdout.splitlines() if l.startswith("RESULT ")]
            sig = json.loads(line[0][7:]) if line else None
            print("%5.0f min, %7d rows, %7.0f MB file: read %6.2f s (%5.0f MB/s, peak %5.0f MiB), "
                  "Butterworth %5.2f s (%5.0f MiB), fusion %6.2f s (%.2f M samples/s, %5.0f MiB), "
                  "skeleton %5.2f s (%5.0f MiB); total %6.2f s, peak %5.0f MiB [SMP %s]; "
                  "a new figure %.3f ms (median, max %.3f); IMUCalibration %.2f s"
                  % (m, r["rows"], r["file_MB"], r["read_s"], r["read_MB_per_s"], r["read_peak_MiB"],
                     r["butterworth_s"], r["butterworth_peak_MiB"], r["fusion_s"], r["fusion_Msamples_per_s"],
                     r["fusion_peak_MiB"], r["skeleton_s"], r["skeleton_peak_MiB"], r["total_s"], r["peak_MiB"],
                     r["smp"], r["scrub_ms_median"], r["scrub_ms_max"], r["calibration_s"]),
                  flush=True)
            if rel:
                print("        released after use (study runner): total %6.2f s, peak %5.0f MiB "
                      "(read %5.0f, Butterworth %5.0f, fusion %5.0f, skeleton %5.0f MiB)"
                      % (rel["total_s"], rel["peak_MiB"], rel["read_peak_MiB"], rel["butterworth_peak_MiB"],
                         rel["fusion_peak_MiB"], rel["skeleton_peak_MiB"]), flush=True)
            if sig:
                print("        SignificantDigits 7: %7.0f MB file read in %.2f s (%5.0f MB/s, peak %5.0f MiB)"
                      % (sig["file_MB"], sig["read_s"], sig["file_MB"] / sig["read_s"], sig["peak_MiB"]),
                      flush=True)
        finally:
            shutil.rmtree(work, ignore_errors=True)
    if len(rows) > 1:
        a, b = rows[0], rows[-1]
        print("growth %.0f -> %.0f min: rows x%.1f, total time x%.1f, peak memory x%.1f"
              % (a["minutes"], b["minutes"], b["rows"] / a["rows"], b["total_s"] / a["total_s"],
                 b["peak_MiB"] / a["peak_MiB"]))


if __name__ == "__main__":
    main(sys.argv)
