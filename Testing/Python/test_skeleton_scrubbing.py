# SPDX-License-Identifier: BSD-3-Clause
"""Scrubbing time through IMUSkeleton recomputes nothing but the figure (pvpython).

The virtual subject (task A, 16 sensor orientations, 60 Hz) -> IMUSkeleton, driven as the
GUI's time slider drives it (UpdateTimeStep on the figure's port). Checks:
- a new time gives the figure of that time (DATA_TIME_STEP) and leaves the joint-angle
  table as it was: the same array objects, not modified (their MTime), so nothing was
  recomputed;
- the joint centres (port 2) are not made for a request of the figure or the angles
  (the port is left empty: DATA_NOT_GENERATED), are made for a request of port 2, and are
  kept after that (the same arrays at the next time);
- the figure follows the joint centres: at a row's time its points are that row's
  `<landmark>_POS` (the two outputs come from one model, computed once).
The time per new figure is printed (a figure, not a check: Benchmarks/bench_long_session.py
measures it on one hour).
"""
import time

import imutest

import numpy as np

imutest.load_plugin(globals())
import imumocap  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp  # noqa: E402

chk = imutest.Checker("test_skeleton_scrubbing")
src = imumocap.vtkIMUVirtualSubject()
src.SetTask(1)
src.SetRepetitions(3)
src.SetSamplingRate(60.0)
sk = imumocap.vtkIMUSkeleton()
sk.SetInputConnection(src.GetOutputPort(1))
sk.SetMounting(0)  # the thesis mounting: the virtual subject wears the sensors as it says
sk.UpdateInformation()
info = sk.GetOutputInformation(0)
t_end = info.Get(sddp.TIME_RANGE(), 1)
sk.UpdateTimeStep(1.0)
angles = sk.GetOutputDataObject(1)
centres = sk.GetOutputDataObject(2)
rows = angles.GetNumberOfRows()
chk.check(rows > 100 and angles.GetNumberOfColumns() > 10,
          "joint angles: %d rows, %d columns" % (rows, angles.GetNumberOfColumns()))
chk.check(centres.GetNumberOfRows() == 0 and centres.GetNumberOfColumns() == 0,
          "the joint centres are not made for a request of the figure (%d rows)" % centres.GetNumberOfRows())
columns = [angles.GetColumn(i) for i in range(angles.GetNumberOfColumns())]
mtimes = [a.GetMTime() for a in columns]

times = np.linspace(0.5, t_end - 0.5, 60)
t0 = time.perf_counter()
ok_time = True
for t in times:
    sk.UpdateTimeStep(float(t))
    pd = sk.GetOutputDataObject(0)
    ok_time = ok_time and abs(pd.GetInformation().Get(pd.DATA_TIME_STEP()) - t) < 1e-12
per_step = (time.perf_counter() - t0) / len(times)
print("a new time: %.3f ms per figure (%d rows)" % (per_step * 1e3, rows))
chk.check(ok_time, "each new time gives the figure of that time")
angles = sk.GetOutputDataObject(1)
same = angles.GetNumberOfColumns() == len(columns) and all(
    angles.GetColumn(i) is columns[i] and columns[i].GetMTime() == mtimes[i] for i in range(len(columns)))
chk.check(same, "the joint-angle table is not recomputed for a new time (same arrays, unmodified)")
chk.check(sk.GetOutputDataObject(2).GetNumberOfRows() == 0, "nor are the joint centres made")

sk.Update(2)
centres = sk.GetOutputDataObject(2)
chk.check(centres.GetNumberOfRows() == rows and centres.GetColumnByName("pelvis_POS") is not None,
          "a request of port 2 makes the joint centres: %d rows" % centres.GetNumberOfRows())
pos = centres.GetColumnByName("knee_left_POS")
sk.UpdateTimeStep(2.0)
chk.check(sk.GetOutputDataObject(2).GetColumnByName("knee_left_POS") is pos,
          "once made, the joint centres are kept for the next time (the same array)")

# The figure at a row's own time has that row's joint centres as its points.
tcol = vtk_to_numpy(centres.GetColumnByName("time"))
row = int(0.37 * rows)
sk.UpdateTimeStep(float(tcol[row]))
pd = sk.GetOutputDataObject(0)
names = pd.GetPointData().GetAbstractArray("name")
worst = 0.0
found = 0
for i in range(pd.GetNumberOfPoints()):
    col = centres.GetColumnByName(names.GetValue(i) + "_POS")
    if col is None:
        continue
    found += 1
    worst = max(worst, float(np.max(np.abs(np.array(pd.GetPoint(i)) - vtk_to_numpy(col)[row]))))
chk.check(found >= 10 and worst < 1e-9,
          "the figure at row %d's time is that row's joint centres (%d points, worst %.2g m)" % (row, found, worst))
chk.done()
