"""IMU Optical Comparison end to end (pvpython), on the virtual subject.

Task B (elbow flexion, claps at start and end): the IMU side is the default pipeline
(IMUOrientationFusion -> IMUSkeleton) at 60 Hz; the optical side is the subject's true
joint angles sampled at 100 Hz with its clock moved by a known 4.25 s. The claps must find
that lag within one 60 Hz sample, the metrics must show the pipeline's known accuracy
(elbow flexion within 2 deg, r > 0.99), the aligned port must hold both angles, and two
tables without overlap must be refused with an error saying so.
"""
import os

import imutest
from imutest import Checker

imutest.load_plugin(globals())

from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: F401,F403,E402
from imumocap import pipeline as ip  # noqa: E402

c = Checker("test_optical_comparison")
LAG = 4.25
subject = IMUVirtualSubject(Task=2, Repetitions=4, RandomSeed=5)
fusion = IMUOrientationFusion(Input=servermanager.OutputPort(subject, ip.PORT_IMU))
skeleton = IMUSkeleton(Input=fusion)
optical100 = IMUVirtualSubject(Task=2, Repetitions=4, RandomSeed=5, SamplingRate=100.0)
producer = ip.table_source(globals(), ip.moved_clock(ip.fetch(optical100, ip.PORT_JOINT_ANGLES), LAG))

cmp = IMUOpticalComparison(Input=servermanager.OutputPort(skeleton, 1), Optical=producer)
metrics = ip.fetch(cmp, 0)
aligned = ip.fetch(cmp, 1)
lag = metrics.GetFieldData().GetArray("ComparisonLag").GetValue(0)
c.check(abs(lag - LAG) <= 1.0 / 60.0, "claps: lag %.4f s (truth %.2f s, one 60 Hz sample %.4f s)" % (lag, LAG, 1 / 60))
sync = metrics.GetFieldData().GetAbstractArray("ComparisonSync").GetValue(0)
c.check(sync.startswith("claps"), "ComparisonSync: %s" % sync)
rows = {}
for i in range(metrics.GetNumberOfRows()):
    rows[(metrics.GetColumnByName("joint").GetValue(i), metrics.GetColumnByName("component_index").GetValue(i))] = i
c.check(("elbow_left", 0) in rows and ("elbow_right", 0) in rows, "metrics rows for both elbows (%d rows)" % len(rows))
for side in ("left", "right"):
    i = rows.get(("elbow_" + side, 0))
    if i is None:
        continue
    rmse = metrics.GetColumnByName("rmse").GetValue(i)
    r = metrics.GetColumnByName("pearson_r").GetValue(i)
    lo = metrics.GetColumnByName("bland_altman_lower").GetValue(i)
    hi = metrics.GetColumnByName("bland_altman_upper").GetValue(i)
    rom = metrics.GetColumnByName("rom_optical").GetValue(i)
    c.check(rmse < 2.0 and r > 0.99, "elbow %s flexion: RMSE %.2f deg, r %.4f" % (side, rmse, r))
    c.check(lo < hi and rom > 60.0, "elbow %s: limits of agreement %.2f..%.2f deg, optical ROM %.1f deg" % (side, lo, hi, rom))
c.check(aligned.GetColumnByName("elbow_left_imu_JNTANG") is not None and aligned.GetColumnByName("elbow_left_optical_JNTANG") is not None,
        "aligned port: elbow_left_imu_JNTANG and elbow_left_optical_JNTANG")

bad = IMUOpticalComparison(Input=servermanager.OutputPort(skeleton, 1), Optical=producer, Synchronization="Manual", ManualOffset=1000.0)
msgs = imutest.Messages(bad.GetClientSideObject())
bad.UpdatePipeline()
c.check(any("do not overlap" in e for e in msgs.errors), "no overlap: %s" % (msgs.errors[:1],))
c.done()
