"""IMU Marker Angles (pvpython): joint angles from the virtual subject's 30 markers.

Task C (hip flexion): knee and hip flexion from the markers against the subject's true
angles at the same 100 Hz samples, after removing the mean offset (the marker frames are
anatomical definitions, not the model's): within 2.5 deg, r > 0.999 (measured 1.9 deg:
the knee centre from the tibial condyles rides on the shank); the joint-centre port holds
the hip centres; a Mapping to a label the table lacks is an error naming it.
"""
import numpy as np

import imutest
from imutest import Checker

imutest.load_plugin(globals())

from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: F401,F403,E402
from imumocap import pipeline as ip  # noqa: E402

c = Checker("test_marker_angles")
subject = IMUVirtualSubject(Task=3, Repetitions=4, RandomSeed=3, SamplingRate=100.0)
angles = IMUMarkerAngles(Input=servermanager.OutputPort(subject, ip.PORT_MARKERS))
got = ip.fetch(angles, 0)
truth = ip.fetch(subject, ip.PORT_JOINT_ANGLES)
c.check(got.GetNumberOfRows() == truth.GetNumberOfRows(), "one angle row per marker frame (%d)" % got.GetNumberOfRows())
for joint in ("knee_left", "knee_right", "hip_left", "hip_right"):
    a = np.asarray(ip.column(got, joint + "_JNTANG", 0), dtype=float)
    b = np.asarray(ip.column(truth, joint + "_JNTANG", 0), dtype=float)
    ok = np.isfinite(a) & np.isfinite(b)
    d = a[ok] - b[ok]
    rmse = float(np.sqrt(np.mean((d - d.mean()) ** 2)))
    r = float(np.corrcoef(a[ok], b[ok])[0, 1])
    c.check(rmse < 2.5 and r > 0.999, "%s flexion from markers: %.2f deg offset removed, r %.5f" % (joint, rmse, r))
centres = ip.fetch(angles, 1)
c.check(centres.GetColumnByName("hip_left_POS") is not None, "joint-centre port: hip_left_POS")
bad = IMUMarkerAngles(Input=servermanager.OutputPort(subject, ip.PORT_MARKERS), Mapping="c7=C7_missing")
msgs = imutest.Messages(bad.GetClientSideObject())
bad.UpdatePipeline()
c.check(any("C7_missing" in e for e in msgs.errors), "a missing marker is named: %s" % (msgs.errors[:1],))
c.done()
