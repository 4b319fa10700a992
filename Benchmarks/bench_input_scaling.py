"""How reading grows with the size of hostile-but-valid inputs (issue 11's
quadratic cases): a channels.tsv of N tracked points, a sidecar of N keys and
an IMUSkeleton mapping file of N lines, for N = 10k and 100k. Linear code
takes about 10x longer for 10x the input; the quadratic code took 137 s,
122 s and 36 s at 100k. Prints one line per case; not a test.

Run: PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 Benchmarks/bench_input_scaling.py
"""
import os
import shutil
import sys
import tempfile
import time

import imumocap

work = tempfile.mkdtemp(prefix="imu_scaling_")


def recording(name, points, keys):
    d = os.path.join(work, name, "sub-01", "motion")
    os.makedirs(d)
    stem = os.path.join(d, "sub-01_task-t_tracksys-imu_")
    with open(stem + "channels.tsv", "w") as f:
        f.write("name\tcomponent\ttype\ttracked_point\tunits\n")
        for i in range(points):
            f.write("p%d_ACCEL_x\tx\tACCEL\tp%d\tm/s^2\n" % (i, i))
    with open(stem + "motion.tsv", "w") as f:
        for r in range(3):
            f.write("\t".join(["1.5"] * points) + "\n")
    with open(stem + "motion.json", "w") as f:
        f.write('{"TaskName": "t", "SamplingFrequency": 100')
        for k in range(keys):
            f.write(', "Key%d": "v"' % k)
        f.write("}\n")
    return stem + "motion.tsv"


def read(path):
    r = imumocap.vtkMotionBIDSReader()
    r.SetFileName(path)
    t0 = time.perf_counter()
    r.Update()
    dt = time.perf_counter() - t0
    out = r.GetOutput()
    return dt, out.GetNumberOfColumns(), out.GetFieldData().GetNumberOfArrays()


def mapping(lines):
    # A recording the skeleton can use, and a mapping file of `lines` entries.
    path = os.path.join(imumocap_data, "virtual-subject", "derivatives", "groundtruth", "sub-01", "motion",
                        "sub-01_task-B_tracksys-imu_desc-orientation_motion.tsv")
    reader = imumocap.vtkMotionBIDSReader()
    reader.SetFileName(path)
    reader.Update()
    mf = os.path.join(work, "mapping%d.txt" % lines)
    with open(mf, "w") as f:
        for i in range(lines):
            f.write("pelvis=pelvis  # line %d\n" % i)
    sk = imumocap.vtkIMUSkeleton()
    sk.SetInputData(reader.GetOutput())
    sk.SetMappingFile(mf)
    t0 = time.perf_counter()
    sk.Update()
    return time.perf_counter() - t0


imumocap_data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Data")
print("machine: %d cores; times are one run each" % os.cpu_count())
for n in (10000, 100000):
    dt, cols, _ = read(recording("points%d" % n, n, 0))
    print("channels.tsv with %6d tracked points: %6.2f s (%d columns)" % (n, dt, cols))
for n in (10000, 100000):
    dt, _, fields = read(recording("keys%d" % n, 2, n))
    print("sidecar with %6d keys:                %6.2f s (%d field arrays)" % (n, dt, fields))
base = mapping(1)
for n in (10000, 100000):
    print("mapping file of %6d lines:           %6.2f s (skeleton of a 2 s trial: %.2f s of it)"
          % (n, mapping(n), base))
shutil.rmtree(work, ignore_errors=True)
sys.exit(0)
