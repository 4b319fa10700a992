# SPDX-License-Identifier: BSD-3-Clause
"""IMUOrientationFusion fuses the sensors of a recording side by side (vtkSMPTools): with the
STDThread backend on both cores, with Sequential one after another, and the orientations are
the same to the bit, for every method that runs offline and with and without magnetometers.
IMUCalibration calibrates its sensors side by side (the corrected arrays and the fitted
parameters in the field data the same to the bit), and IMUButterworthFilter filters its
arrays side by side the same way: zero-phase and causal, on
the recording and on one with gaps (n/a runs), the filtered arrays are the same to the bit.
Each run names its backend as a user does (VTK_SMP_BACKEND_IN_USE, which the stages' sensor
loops follow, see Common/vtkIMUSensorLoop.h). Prints the wall time of both (a figure, not a
check)."""
import os
import time

import imutest

import numpy as np

imutest.load_plugin(globals())
import imumocap  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonCore import vtkSMPTools  # noqa: E402

chk = imutest.Checker("test_fusion_parallel")


def use(backend):
    os.environ["VTK_SMP_BACKEND_IN_USE"] = backend
    vtkSMPTools.SetBackend(backend)


if not vtkSMPTools.SetBackend("STDThread"):
    imutest.skip("VTK has no STDThread SMP backend")
src = imumocap.vtkIMUVirtualSubject()
src.SetTask(5)
src.SetRepetitions(6)
src.SetSamplingRate(100.0)
src.Update(0)
table = src.GetOutputDataObject(0)


def run(backend, make):
    """The stage make() returns, run once with `backend`: its output table and wall time."""
    use(backend)
    f = make()
    t0 = time.perf_counter()
    f.Update()
    return f.GetOutputDataObject(0), time.perf_counter() - t0


def columns(out, wanted=lambda name: True):
    return {out.GetColumnName(i): vtk_to_numpy(out.GetColumn(i)).copy()
            for i in range(out.GetNumberOfColumns()) if wanted(out.GetColumnName(i))}


def fuse(backend, method, magnetometer):
    def make():
        f = imumocap.vtkIMUOrientationFusion()
        f.SetInputData(table)
        f.SetMethod(method)
        f.SetUseMagnetometer(magnetometer)
        return f
    out, dt = run(backend, make)
    return columns(out, lambda name: name.endswith("_ORNT")), dt


for method in range(0, 6):
    for mag in (0, 1):
        seq, t_seq = fuse("Sequential", method, mag)
        par, t_par = fuse("STDThread", method, mag)
        same = seq.keys() == par.keys() and len(seq) == 16 and all(
            np.array_equal(seq[k].view(np.uint64), par[k].view(np.uint64)) for k in seq)
        chk.check(same, "method %d, magnetometer %d: STDThread equals Sequential bit for bit (%d arrays)"
                  % (method, mag, len(seq)))
        print("method %d mag %d: Sequential %.3f s, STDThread (%d threads) %.3f s"
              % (method, mag, t_seq, vtkSMPTools.GetEstimatedNumberOfThreads(), t_par))


def butterworth(backend, source, mode):
    def make():
        f = imumocap.vtkIMUButterworthFilter()
        f.SetInputData(source)
        f.SetMode(mode)
        f.SetTypes("ACCEL GYRO MAGN")
        return f
    out, dt = run(backend, make)
    return columns(out), dt


# The same recording with gaps: a run of n/a in every third signal.
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402
gappy = vtkTable()
gappy.DeepCopy(table)
for i in range(0, gappy.GetNumberOfColumns(), 3):
    col = gappy.GetColumn(i)
    if gappy.GetColumnName(i) != "time":
        v = vtk_to_numpy(col)
        v[100 + 7 * i:160 + 7 * i] = np.nan
        col.Modified()
for name, source in (("recording", table), ("with gaps", gappy)):
    for mode in (0, 1):
        seq, t_seq = butterworth("Sequential", source, mode)
        par, t_par = butterworth("STDThread", source, mode)
        changed = [k for k in seq if k.endswith(("_ACCEL", "_GYRO", "_MAGN"))]
        same = seq.keys() == par.keys() and len(changed) == 48 and all(
            np.array_equal(seq[k].view(np.uint64), par[k].view(np.uint64)) for k in seq)
        chk.check(same, "Butterworth %s, mode %d: STDThread equals Sequential bit for bit (%d arrays)"
                  % (name, mode, len(changed)))
        print("Butterworth %s mode %d: Sequential %.3f s, STDThread %.3f s" % (name, mode, t_seq, t_par))


def calibrate(backend):
    def make():
        f = imumocap.vtkIMUCalibration()
        f.SetInputData(table)
        return f
    out, dt = run(backend, make)
    arrays = columns(out)
    fd = out.GetFieldData()
    fitted = {}
    for i in range(fd.GetNumberOfArrays()):
        a = fd.GetArray(i)
        if a is not None and a.GetName():
            fitted[a.GetName()] = vtk_to_numpy(a).copy()
    return arrays, fitted, dt


seq, seq_fit, t_seq = calibrate("Sequential")
par, par_fit, t_par = calibrate("STDThread")
same = seq.keys() == par.keys() and all(np.array_equal(seq[k].view(np.uint64), par[k].view(np.uint64)) for k in seq)
same_fit = len(seq_fit) > 16 and seq_fit.keys() == par_fit.keys() and all(
    np.array_equal(np.asarray(seq_fit[k], dtype=np.float64).view(np.uint64),
                   np.asarray(par_fit[k], dtype=np.float64).view(np.uint64)) for k in seq_fit)
chk.check(same and same_fit, "Calibration: STDThread equals Sequential bit for bit (%d arrays, %d fitted parameters)"
          % (len(seq), len(seq_fit)))
print("Calibration: Sequential %.3f s, STDThread %.3f s" % (t_seq, t_par))
use("Sequential")
chk.done()
