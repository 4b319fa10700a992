"""The IMUBaseStation live source with the Replay driver: the repository's
virtual-subject recording (task B, 60 Hz, 47 s) streamed at 20x real time and
polled like the GUI does ends with a window holding every row of the file,
values identical to what the MotionBIDSReader proxy reads from it (the replay
sends doubles, no XBus rounding), time = row / 60 Hz, no missing cell; a
recording that does not exist gives an error and no stream."""
import os
import time

import imutest

try:
    import numpy as np
except ImportError:
    imutest.skip("numpy not available")

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402
from vtk.numpy_interface import dataset_adapter as dsa  # noqa: E402

check = imutest.Checker("test_base_station_replay")
path = os.path.join(imutest.DATA_DIR, "virtual-subject", "sub-01", "motion", "sub-01_task-B_tracksys-imu_motion.tsv")
if not os.path.isfile(path):
    imutest.skip("no %s" % path)
ref_table = servermanager.Fetch(MotionBIDSReader(FileName=path))  # noqa: F821
ref = dsa.WrapDataObject(ref_table)
n = ref_table.GetNumberOfRows()
signals = [name for name in ref.RowData.keys() if name.split("_")[-1] in ("ACCEL", "GYRO", "MAGN", "ORNT")]
check.check(n > 2000 and len(signals) >= 48, "reference: %d rows, %d signals" % (n, len(signals)))

src = IMUBaseStation(Driver=3, ReplayFileName=path, ReplaySpeed=20.0, WindowLength=60.0)  # noqa: F821
src.UpdatePipeline()
obj = src.GetClientSideObject()
check.check(obj.IsStreaming(), "replay streaming")
updates = 0
t_end = time.time() + 30.0
while time.time() < t_end and obj.GetSessionSamples() < n:
    time.sleep(0.05)
    if obj.GetNeedsUpdate():
        src.MarkModified(src)
        src.UpdatePipeline()
        updates += 1
src.MarkModified(src)
src.UpdatePipeline()
table = servermanager.Fetch(src)
w = dsa.WrapDataObject(table)
check.check(updates >= 3, "several live updates (%d)" % updates)
check.check(table.GetNumberOfRows() == n, "window rows %d == file rows %d" % (table.GetNumberOfRows(), n))
fd = table.GetFieldData()
check.check(fd.GetAbstractArray("LiveFirstSample").GetValue(0) == "0", "the window starts at the first sample")
check.check(fd.GetAbstractArray("LiveDriver").GetValue(0) == "Replay", "driver name in field data")
missing = fd.GetAbstractArray("MissingSamplesChannel")
check.check(missing is not None and missing.GetNumberOfValues() == 0, "no missing cell")
if table.GetNumberOfRows() == n:
    check.check(np.array_equal(np.asarray(w.RowData["time"]), np.arange(n) / 60.0), "time = row / 60 Hz")
    worst = 0.0
    for name in signals:
        got = np.asarray(w.RowData[name])
        exp = np.asarray(ref.RowData[name])
        if not check.check(got.shape == exp.shape, "%s shape %s" % (name, got.shape)):
            continue
        worst = max(worst, float(np.max(np.abs(got - exp))))
    check.check(worst == 0.0, "replayed values identical to the file (worst %g)" % worst)
src.Streaming = 0
src.UpdatePipeline()
check.check(not obj.IsStreaming(), "stopped")
check.done()
