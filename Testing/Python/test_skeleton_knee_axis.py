"""IMUSkeleton's functional knee axis on the real qmt recording (pvpython).

Data/qmt-full-body: 16 IMUs without magnetometer; its shank sensors are worn
turned about 110-120 deg around the shank from where the N-pose with
per-sensor heading assumes them (sensor z lateral), so without the knee-axis
calibration the walking knee flexion swings through about -58..48 deg (the
wrong-side reading 2 x thigh rotation - flexion, see Core/include/imu/body/Skeleton.h).
The pipeline is imumocap.pipeline.real_skeleton: MotionBIDSReader ->
IMUOrientationFusion (VQF offline, 6D) -> IMUSkeleton (N-pose, per-sensor heading,
reference window QMT_REFERENCE_WINDOW) with FunctionalKneeAxis.

Phases (imumocap.pipeline.QMT_*, read off the accelerometers and gyroscopes; the
recording has no events file): walking 58-98 s, sitting 16-34 s, standing
45-48.5 s and the reference window. Checks, both knees (ISB flexion):
- with the knee axis: walking flexion >= -10 deg and its maximum (the 99.5th
  percentile: single samples at heel strike reach about 85 deg, and every
  sample stays below 90) in 55..85 deg (adult gait: about 60-70 deg in swing),
  sitting median in 70..95 deg, standing and reference window |flexion| <
  10 deg; walking ab/adduction (5th-95th percentile) within +-22 deg (measured
  about -17..18, since the offline smoother starts upright -16..20: soft tissue and
  the remaining axis error of this older recipe; the default path reads -12.5..14.2,
  Benchmarks/bench_qmt_default.py); the field data
  KneeAxisLeft/Right report a turned shank mounting;
- without it (same pipeline) the walking minimum is below -30 deg: the defect
  the option removes is there, so the checks above can fail.
"""
import os
import sys

import imutest
from imutest import Checker

from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())
import numpy as np  # noqa: E402

from imumocap import pipeline as ip  # noqa: E402

c = Checker("test_skeleton_knee_axis")
tsv = os.path.join(imutest.DATA_DIR, "qmt-full-body", "sub-01", "motion",
                   "sub-01_task-fullbody_tracksys-imu_motion.tsv")
if not os.path.exists(tsv):
    imutest.skip("qmt data missing")
if "IMUOrientationFusion" not in globals():
    imutest.skip("the plugin has no IMUOrientationFusion")


def angles_of(skeleton):
    skeleton.UpdatePipeline()
    table = skeleton.GetClientSideObject().GetOutputDataObject(1)
    t = ip.column(table, "time")
    return t, table


def window(t, w):
    return (t >= w[0]) & (t <= w[1])


reader, fusion, sk = ip.real_skeleton(globals(), tsv)
t, table = angles_of(sk)
fd = table.GetFieldData()
for side in ("left", "right"):
    arr = fd.GetAbstractArray("KneeAxis" + side.capitalize())
    msg = arr.GetValue(0) if arr is not None else ""
    print(msg)
    c.check("shank mounting turned" in msg, "knee axis %s applied: %r" % (side, msg))
    flex = ip.column(table, "knee_%s_JNTANG" % side, 0)
    abd = ip.column(table, "knee_%s_JNTANG" % side, 1)
    walk = flex[window(t, ip.QMT_WALKING)]
    sit = float(np.median(flex[window(t, ip.QMT_SITTING)]))
    stand = flex[window(t, ip.QMT_STANDING)]
    ref = flex[window(t, ip.QMT_REFERENCE_WINDOW)]
    wabd = abd[window(t, ip.QMT_WALKING)]
    print("knee %s with the knee axis: walking %.1f..%.1f deg (99.5th percentile %.1f; ab/adduction 5-95%% %.1f..%.1f), sitting %.1f, "
          "standing %.1f..%.1f, reference %.1f..%.1f"
          % (side, walk.min(), walk.max(), np.percentile(walk, 99.5), np.percentile(wabd, 5), np.percentile(wabd, 95), sit,
             stand.min(), stand.max(), ref.min(), ref.max()))
    c.check(walk.min() >= -10.0, "knee %s walking minimum %.1f deg >= -10" % (side, walk.min()))
    top = float(np.percentile(walk, 99.5))
    c.check(55.0 <= top <= 85.0, "knee %s walking maximum (99.5th percentile) %.1f deg in 55..85" % (side, top))
    c.check(walk.max() < 90.0, "knee %s walking: every sample below 90 deg (%.1f)" % (side, walk.max()))
    c.check(70.0 <= sit <= 95.0, "knee %s sitting %.1f deg in 70..95" % (side, sit))
    c.check(np.abs(stand).max() < 10.0, "knee %s standing |flexion| %.1f < 10" % (side, np.abs(stand).max()))
    c.check(np.abs(ref).max() < 10.0, "knee %s reference |flexion| %.1f < 10" % (side, np.abs(ref).max()))
    c.check(np.percentile(wabd, 5) > -22.0 and np.percentile(wabd, 95) < 22.0,
            "knee %s walking ab/adduction within +-22 deg" % side)

# The same pipeline without the knee axis shows the defect.
sk.FunctionalKneeAxis = 0
t, table = angles_of(sk)
for side in ("left", "right"):
    flex = ip.column(table, "knee_%s_JNTANG" % side, 0)[window(t, ip.QMT_WALKING)]
    print("knee %s without: walking %.1f..%.1f deg" % (side, flex.min(), flex.max()))
    c.check(flex.min() < -30.0, "knee %s without the knee axis: walking minimum %.1f deg < -30" % (side, flex.min()))
c.check(table.GetFieldData().GetAbstractArray("KneeAxisLeft") is None, "no knee-axis report when off")
c.done()
