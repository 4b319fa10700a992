# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark (not a test): zero-phase Butterworth filtering of 16 sensors x 9
channels (ACCEL, GYRO, MAGN, 3 components each) x 1 hour at 148 Hz
(16 * 9 * 532800 = 76.7 million values) with imumocap.vtkIMUButterworthFilter
(the whole VTK filter: de-interleaving, padding, both passes, output arrays),
next to scipy.signal.sosfiltfilt on the same data in the same run, both on one
core. Also checks that the two results agree.

Run (after building, PYTHONPATH pointing at the build's wrapped modules):
  PYTHONPATH=<build>/lib/python3/dist-packages /usr/bin/python3 Benchmarks/bench_butterworth.py [order] [cutoff_hz]
Defaults: order 2, 1 Hz (the thesis's 4th-order zero-lag post-processing filter).
"""
import sys
import time

import numpy as np
from scipy import signal

import imumocap
from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkCommonDataModel import vtkTable
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

order = int(sys.argv[1]) if len(sys.argv) > 1 else 2
cutoff = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
fs = 148.0
rows = int(3600 * fs)
sensors = 16
types = ("ACCEL", "GYRO", "MAGN")
print("data: %d sensors x %d channels x %d samples = %.1f M values; Butterworth order %d, %g Hz, zero-phase"
      % (sensors, 3 * len(types), rows, sensors * 9 * rows / 1e6, order, cutoff))

rng = np.random.default_rng(1)
# One (rows, 144) block, each array a (rows, 3) interleaved view, as in the table.
data = np.cumsum(rng.standard_normal((rows, sensors * 9)), axis=0) * 0.01 + rng.standard_normal((rows, sensors * 9))
table = vtkTable()
time_col = numpy_to_vtk(np.arange(rows) / fs, deep=1)
time_col.SetName("time")
table.AddColumn(time_col)
names = []
for s in range(sensors):
    for j, t in enumerate(types):
        a = numpy_to_vtk(np.ascontiguousarray(data[:, (s * 3 + j) * 3:(s * 3 + j) * 3 + 3]), deep=1)
        a.SetName("sensor%02d_%s" % (s, t))
        table.AddColumn(a)
        names.append(a.GetName())
f = vtkDoubleArray()
f.SetName("SamplingFrequency")
f.InsertNextValue(fs)
table.GetFieldData().AddArray(f)

flt = imumocap.vtkIMUButterworthFilter()
flt.SetInputData(table)
flt.SetOrder(order)
flt.SetCutoffFrequency(cutoff)
flt.SetMode(1)
sos = signal.butter(order, cutoff, fs=fs, output="sos")
channels = np.ascontiguousarray(data.T)  # (144, rows): scipy's fastest layout, filtering along the last axis

# Alternate the two, three runs each, and keep each one's best: on a shared
# machine the load changes during a run and would favour whichever ran alone.
runs_ours, runs_scipy = [], []
for _ in range(3):
    flt.Modified()
    t0 = time.perf_counter()
    flt.Update()
    runs_ours.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    ref = signal.sosfiltfilt(sos, channels, axis=-1)
    runs_scipy.append(time.perf_counter() - t0)
t_ours, t_scipy = min(runs_ours), min(runs_scipy)
out = flt.GetOutput()

worst = 0.0
for i, name in enumerate(names):
    y = vtk_to_numpy(out.GetColumnByName(name)).reshape(rows, 3)
    worst = max(worst, float(np.max(np.abs(y - ref[3 * i:3 * i + 3].T)) / np.max(np.abs(channels[3 * i:3 * i + 3]))))
print("imumocap.vtkIMUButterworthFilter: %.3f s (best of %s)" % (t_ours, ", ".join("%.3f" % t for t in runs_ours)))
print("scipy.signal.sosfiltfilt:         %.3f s (best of %s)" % (t_scipy, ", ".join("%.3f" % t for t in runs_scipy)))
print("speed-up: %.2fx (goal >= 3x); worst relative difference %.2e" % (t_scipy / t_ours, worst))
