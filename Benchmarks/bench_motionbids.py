"""Benchmark (not a test): Motion-BIDS write and read speed on a long session.

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a pvpython Benchmarks/bench_motionbids.py [MINUTES]

Simulates the virtual subject in quiet standing for MINUTES (default 10) at 60 Hz with
the default sensor errors (16 sensors x 9 channels), writes it with MotionBIDSWriter
(exact and 7-digit forms) and reads it back with MotionBIDSReader, and prints rows,
file size, seconds and values per second for each step (best of 3 runs).
"""
import os
import sys
import tempfile
import time

from imumocap import pipeline as ip  # noqa: E402
from paraview import servermanager  # noqa: E402


def best_of(n, f):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    minutes = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
    ns = globals()
    ip.load_plugin(ns)
    subject = ns["IMUVirtualSubject"]()
    subject.Task = 0
    # quiet standing lasts Repetitions x 4 s (plus the claps and pauses around it)
    subject.Repetitions = max(1, min(1000, int(round(minutes * 60.0 / 4.0))))
    t_sim = best_of(1, subject.UpdatePipeline)
    table = ip.fetch(subject)
    rows = table.GetNumberOfRows()
    values = rows * (table.GetNumberOfColumns() - 1) * 3
    print("session: %d rows (%.1f min at 60 Hz), %d values; simulated in %.2f s"
          % (rows, rows / 3600.0, values, t_sim))
    with tempfile.TemporaryDirectory() as tmp:
        for digits in (0, 7):
            path = os.path.join(tmp, "d%d" % digits, "sub-01_task-bench_tracksys-imu_motion.tsv")
            writer = ns["MotionBIDSWriter"](Input=subject, FileName=path, SignificantDigits=digits)

            def write():
                writer.GetClientSideObject().Modified()  # re-execute, not a cached no-op
                writer.UpdatePipeline()
            t_w = best_of(3, write)
            size = os.path.getsize(path) / 1e6
            import imumocap
            reader = imumocap.vtkMotionBIDSReader()  # the VTK class itself, as the proxy runs it
            reader.SetFileName(path)

            def read():
                reader.Modified()
                reader.Update()
                assert reader.GetOutput().GetNumberOfRows() == rows
            t_r = best_of(3, read)
            print("SignificantDigits=%d: file %.1f MB; write %.3f s (%.1f M values/s); read %.3f s (%.1f M values/s, %.0f MB/s)"
                  % (digits, size, t_w, values / t_w / 1e6, t_r, values / t_r / 1e6, size / t_r))


if __name__ == "__main__":
    main()
