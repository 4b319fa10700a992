"""Data/virtual-subject is what Scripts/make_virtual_dataset.py makes: regenerate it
into a temporary folder with the plugin and compare every file byte for byte, then
read each IMU session back with the reader and check its shape."""
import filecmp
import os
import sys
import tempfile

import imutest

make_virtual_dataset = imutest.load_script("make_virtual_dataset")

check = imutest.Checker("test_virtual_dataset")
bundled = os.path.join(imutest.DATA_DIR, "virtual-subject")
if not os.path.isdir(bundled):
    check.check(False, "Data/virtual-subject is missing")
    check.done()

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402

with tempfile.TemporaryDirectory() as tmp:
    make_virtual_dataset.make(globals(), tmp)
    made = sorted(os.path.relpath(os.path.join(d, f), tmp) for d, _, fs in os.walk(tmp) for f in fs)
    have = sorted(os.path.relpath(os.path.join(d, f), bundled) for d, _, fs in os.walk(bundled) for f in fs)
    check.check(made == have, "same file list (made %d, bundled %d)" % (len(made), len(have)))
    for rel in made:
        if rel in have:
            same = filecmp.cmp(os.path.join(tmp, rel), os.path.join(bundled, rel), shallow=False)
            check.check(same, "regenerated %s equals the bundled file" % rel)

for task in "ABC":
    path = os.path.join(bundled, "sub-01", "motion", "sub-01_task-%s_tracksys-imu_motion.tsv" % task)
    table = servermanager.Fetch(MotionBIDSReader(FileName=path))  # noqa: F821
    check.check(table.GetNumberOfRows() > 60 * 30, "task %s: more than 30 s at 60 Hz" % task)
    for point in ("pelvis", "upper_arm_left", "foot_right"):
        for kind in ("ACCEL", "GYRO", "MAGN"):
            a = table.GetColumnByName("%s_%s" % (point, kind))
            check.check(a is not None and a.GetNumberOfComponents() == 3, "task %s has %s_%s" % (task, point, kind))
check.done()
