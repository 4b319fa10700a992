"""CSV of any output table through ParaView's own writer (SaveData, vtkCSVWriter): the
virtual subject's IMU table and IMUSkeleton's joint angles written as CSV read back with
Python's csv module (an independent reader) to the table's values."""
import csv
import os
import tempfile

import numpy as np

import imutest

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: F401,F403,E402
from imumocap import pipeline as ip  # noqa: E402

c = imutest.Checker("test_csv_export")
tmp = tempfile.mkdtemp(prefix="imu_csv_")
subject = IMUVirtualSubject(Task=2, Repetitions=1)
skeleton = IMUSkeleton(Input=servermanager.OutputPort(subject, ip.PORT_ORIENTATION))
for what, proxy, index, column in (("IMU", subject, ip.PORT_IMU, "pelvis_GYRO"),
                                   ("joint angles", skeleton, 1, "elbow_left_JNTANG")):
    path = os.path.join(tmp, what.replace(" ", "_") + ".csv")
    SaveData(path, proxy=servermanager.OutputPort(proxy, index), Precision=17)
    table = ip.fetch(proxy, index)
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    want = np.asarray(ip.column(table, column), dtype=float)
    got = np.array([[float(r[header.index("%s:%d" % (column, k))]) for k in range(3)] for r in rows[1:]])
    t = np.array([float(r[header.index("time")]) for r in rows[1:]])
    c.check(len(rows) - 1 == table.GetNumberOfRows() and np.allclose(got, want, rtol=1e-12, atol=1e-12, equal_nan=True)
            and np.allclose(t, ip.column(table, "time"), rtol=0, atol=1e-12),
            "%s CSV: %d rows, %s:0..2 and time read back" % (what, len(rows) - 1, column))
c.done()
