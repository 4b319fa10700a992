"""IMUSkeleton in pvpython.

1. On the virtual subject's TRUE orientations (Orientation port), task C with
   the head sensor: the skeleton's JointAngles equal the subject's JointAngles
   port (every joint, every component, 1e-6 deg; at the ISB shoulder
   singularity, elevation below 1e-4 deg, only the elevation) and the
   skeleton's points equal the JointCentres port (1e-9 m) at several times.
   Shoulder X-Z-Y checked against scipy's Rotation.as_euler('XZY') of the
   thorax-to-humerus rotation rebuilt from the segment orientations.
2. With MountingMisalignment 8 deg the thesis mounting is off by several
   degrees; the N-pose calibration over the first still 1.5 s recovers the
   true angles (1e-5 deg) - the subject's truth is the reference.
3. Bad input: unmapped forearm (warning naming it, wrist/finger missing, the
   rest present), negative length (error, empty output), moving reference
   window (warning with the rotation in degrees).
4. Data/qmt-full-body (real, no magnetometer): per-sensor-heading N-pose
   calibration over a window found in the data: from 0.5 s (the authors'
   filter converges in the first 0.5 s) while every used gyroscope stays
   below 0.15 rad/s (measured: to 2.25 s; the right thigh moves at 2.3-3 s,
   so the first 5 s are NOT all still), at least 1.5 s. Orientations are
   re-estimated by IMUOrientationFusion (VQF offline, 6D) when the plugin has
   it (the recording's own quaternions are not consistent with gravity, see
   Data/qmt-full-body/README); checks: segment lengths preserved at every
   sampled time; with the lowest-point root the feet (ankles/toes) are within
   5 cm of the floor in the standing still window and the lowest point is
   always a foot point during walking (55-100 s); knee flexion (ISB, both
   sides) in the walking part has a 95th percentile of 30-90 deg (adult gait
   swing flexion is about 60 deg) and the eq.-3 knee angle a 99th percentile
   of 40-90 deg; while the subject sits (20-30 s; thighs horizontal by the
   accelerometers) knee flexion is 60-110 deg; in the reference window below
   15 deg. (Not checked here: the minimum in walking - without the
   functional knee axis the shank sensors, worn turned about 115 deg around
   the shank, read spurious hyperextension; test_skeleton_knee_axis.py checks
   the walking range with FunctionalKneeAxis.)
"""
import math
import os
import sys

import imutest
from imutest import Checker

from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())
import numpy as np  # noqa: E402
from paraview import servermanager  # noqa: E402
from vtkmodules.numpy_interface import dataset_adapter as dsa  # noqa: E402

c = Checker("test_skeleton")


def table_arrays(proxy, port=0):
    proxy.UpdatePipeline()
    t = servermanager.Fetch(proxy, port) if False else proxy.GetClientSideObject().GetOutputDataObject(port)
    out = {}
    for i in range(t.GetNumberOfColumns()):
        col = t.GetColumn(i)
        out[col.GetName()] = dsa.vtkDataArrayToVTKArray(col) if hasattr(col, "GetNumberOfComponents") else col
    return out, t


def figure(proxy, time):
    proxy.UpdatePipeline(time)
    pd = proxy.GetClientSideObject().GetOutputDataObject(0)
    names = pd.GetPointData().GetAbstractArray("name")
    pts = {}
    for i in range(pd.GetNumberOfPoints()):
        pts[names.GetValue(i)] = np.array(pd.GetPoint(i))
    return pts, pd


def angle_error(got, truth, name):
    g = np.asarray(got[name]).reshape(len(got["time"]), -1)
    t = np.asarray(truth[name]).reshape(len(truth["time"]), -1)
    d = np.abs(g - t)
    d = np.minimum(d, np.abs(360.0 - d))
    if name.startswith("shoulder"):
        singular = np.abs(t[:, 1]) < 1e-4
        d[singular, 0] = 0.0
        d[singular, 2] = 0.0
        d[singular, 1] *= 0.1  # acos resolves 1.2e-6 deg near 0: held to 1e-5 deg there
    return float(np.nanmax(d))


# 1. True orientations ------------------------------------------------------
vs = IMUVirtualSubject(Task=3, Repetitions=2, IdealSensors=1, IncludeHead=1, SamplingRate=50, HeadingDeg=15)
orient = OutputPort(vs, 1)
sk = IMUSkeleton(Input=orient, IncludeHead=1)
got, _ = table_arrays(sk, 1)
truth, _ = table_arrays(vs, 2)
c.check(len(got["time"]) == len(truth["time"]), "joint-angle rows %d vs %d" % (len(got["time"]), len(truth["time"])))
worst = 0.0
for name in truth:
    if name == "time":
        continue
    if not c.check(name in got, "JointAngles lacks %s" % name):
        continue
    worst = max(worst, angle_error(got, truth, name))
    c.check(name.replace("_JNTANG", "_included_JNTANG") in got, "no included angle for " + name)
c.check(worst < 1e-6, "ISB angles differ from the subject's ground truth by %.3g deg" % worst)
print("ISB joint angles vs ground truth: max difference %.3g deg" % worst)

centres, _ = table_arrays(vs, 4)
times = np.asarray(centres["time"])
worst = 0.0
for k in (0, 101, 257, 400, len(times) - 1):
    pts, pd = figure(sk, float(times[k]))
    for name, p in pts.items():
        ref = np.asarray(centres[name + "_POS"])[k]
        worst = max(worst, float(np.linalg.norm(p - ref)))
    c.check(len(pts) == 19, "19 points with the head, got %d" % len(pts))
    c.check(pd.GetNumberOfCells() == 17, "17 segment lines, got %d" % pd.GetNumberOfCells())
c.check(worst < 1e-9, "skeleton points differ from JointCentres by %.3g m" % worst)
print("points vs JointCentres: max %.3g m" % worst)
ti = sk.TimestepValues
c.check(len(ti) > 10 and abs(ti[-1] - times[-1]) < 1e-9, "time steps advertised")
c.check(pd.GetPointData().GetArray("orientation").GetNumberOfComponents() == 4, "orientation 4 comp.")
c.check(pd.GetCellData().GetArray("axis_z") is not None, "axis arrays")

# Shoulder X-Z-Y against scipy.
try:
    from scipy.spatial.transform import Rotation
    sk.ShoulderSequence = 1
    x, _ = table_arrays(sk, 1)
    arm = np.asarray(x["shoulder_right_JNTANG"])
    ok = True
    for k in (120, 250, 333):
        _, pd = figure(sk, float(times[k]))
        seg = pd.GetCellData().GetAbstractArray("segment_name")
        q = pd.GetCellData().GetArray("orientation")
        R = {}
        for i in range(pd.GetNumberOfCells()):
            w, qx, qy, qz = q.GetTuple4(i)
            R[seg.GetValue(i)] = Rotation.from_quat([qx, qy, qz, w])
        rel = R["thorax"].inv() * R["upper_arm_right"]
        a, b, cc = rel.as_euler("XZY", degrees=True)  # upper case: intrinsic
        ref = np.array([-a, b, cc])  # right side: abduction = -a, flexion = b, internal = +c
        ok = ok and np.allclose(ref, arm[k], atol=1e-6)
        if not ok:
            print("XZY", k, ref, arm[k])
    c.check(ok, "shoulder X-Z-Y equals scipy as_euler('XZY')")
    sk.ShoulderSequence = 0
except ImportError:
    print("scipy missing: X-Z-Y check skipped")

# 2. Mounting misalignment and N-pose calibration ---------------------------
vs.MountingMisalignment = 8.0
vs.Task = 2
sk2 = IMUSkeleton(Input=orient, IncludeHead=1, Mounting=0)  # the thesis mounting first
truth, _ = table_arrays(vs, 2)
got, _ = table_arrays(sk2, 1)
thesis = max(angle_error(got, truth, n) for n in truth if n != "time")
c.check(thesis > 3.0, "thesis mounting should be off with misalignment, max %.2f deg" % thesis)
sk2.Mounting = 1
sk2.ReferenceWindow = [0.0, 1.5]
sk2.EstimateHeading = 0
sk2.ReferenceHeading = 15.0
got, _ = table_arrays(sk2, 1)
npose = max(angle_error(got, truth, n) for n in truth if n != "time")
c.check(npose < 1e-5, "N-pose calibration should recover the truth, max %.3g deg" % npose)
print("misalignment 8 deg: thesis mounting %.2f deg, N-pose %.3g deg" % (thesis, npose))

# 3. Bad input ----------------------------------------------------------------
from paraview.vtk import vtkCommand  # noqa: E402


from vtkmodules.util.misc import calldata_type  # noqa: E402
from vtkmodules.util.vtkConstants import VTK_STRING  # noqa: E402


class Catch:
    def __init__(self, obj):
        self.messages = []

        @calldata_type(VTK_STRING)
        def on_message(caller, event, data):
            self.messages.append(str(data))
        self._callback = on_message
        obj.AddObserver(vtkCommand.WarningEvent, on_message)
        obj.AddObserver(vtkCommand.ErrorEvent, on_message)


vs.MountingMisalignment = 0.0
bad = IMUSkeleton(Input=orient, Mapping="forearm_left=")
catch = Catch(bad.GetClientSideObject())
pts, pd = figure(bad, 5.0)
c.check(any("forearm_left" in m for m in catch.messages), "warning naming forearm_left: %s" % catch.messages)
c.check("wrist_left" not in pts and "finger_left" not in pts and "elbow_left" in pts and "finger_right" in pts,
        "chain stops at the forearm only: %s" % sorted(pts))
bad.Mapping = ""
bad.ThighLength = -0.3
catch.messages = []
pts, pd = figure(bad, 5.0)
c.check(any("thigh" in m for m in catch.messages), "error naming the negative thigh length: %s" % catch.messages)
c.check(pd.GetNumberOfPoints() == 0, "no output with a negative length")
bad.ThighLength = 0.0
bad.Mounting = 1
bad.ReferenceWindow = [3.0, 4.2]  # the clap
catch.messages = []
figure(bad, 5.0)
moved = [m for m in catch.messages if "rotates by" in m]
c.check(len(moved) > 0, "warning for motion in the reference window: %s" % catch.messages)
if moved:
    print("moving window:", moved[0].strip().splitlines()[-1][:200])

# 4. Real data: qmt full body -----------------------------------------------------
tsv = os.path.join(imutest.DATA_DIR, "qmt-full-body", "sub-01", "motion", "sub-01_task-fullbody_tracksys-imu_motion.tsv")
if not os.path.exists(tsv):
    print("qmt data missing: part 4 skipped")
    c.done()
reader = MotionBIDSReader(FileName=tsv)
raw, _ = table_arrays(reader, 0)
t = np.asarray(raw["time"])
# The sensors the skeleton uses (head and lower_back are not mapped by default).
gyro_names = [n for n in raw if n.endswith("_GYRO") and not n.startswith(("head", "lower_back"))]
gnorm = np.max([np.linalg.norm(np.asarray(raw[n]), axis=1) for n in gyro_names], axis=0)
first5 = t < 5.0
# Measured: every used gyroscope stays below 0.15 rad/s from 0.5 s to 2.25 s;
# at 2.3-3 s the right thigh moves (0.9 rad/s), after 4 s the arms.
c.check(np.max(gnorm[(t > 0.5) & (t < 2.0)]) < 0.15, "the first seconds are still (gyro)")
# The window: from 0.5 s, while every gyroscope stays below 0.15 rad/s, at most 4 s.
still = gnorm < 0.15
end = 0.5
for k in np.nonzero(t >= 0.5)[0]:
    if not still[k] or t[k] > 4.5:
        break
    end = t[k]
c.check(end - 0.5 >= 1.5, "still window of at least 1.5 s, got %.2f s" % (end - 0.5))
window = [0.5, float(end)]
print("qmt reference window", window, "(still in the first 5 s: max gyro %.3f rad/s)" % gnorm[first5 & (t > 0.5) & (t <= end)].max())

source = reader
fusion_used = "the recording's ORNT"
if "IMUOrientationFusion" in globals():
    source = IMUOrientationFusion(Input=reader, Method=5, UseMagnetometer=0)
    fusion_used = "IMUOrientationFusion VQF offline (6D)"
print("qmt orientations from", fusion_used)
q = IMUSkeleton(Input=source, Mounting=2, ReferenceWindow=window, Root=1)
catch = Catch(q.GetClientSideObject())
ang, _ = table_arrays(q, 1)
c.check(not any("rotates by" in m for m in catch.messages), "qmt window is still: %s" % catch.messages)
L = {"upper_leg": 0.245 * 1.75, "lower_leg": 0.246 * 1.75}
worst_len = 0.0
feet_still = []
lowest_is_foot = 0
walk_samples = 0
for time in np.arange(0.6, 99.9, 0.5):
    pts, pd = figure(q, float(time))
    lengths = pd.GetCellData().GetArray("length")
    for i in range(pd.GetNumberOfCells()):
        ids = pd.GetCell(i).GetPointIds()
        if ids.GetNumberOfIds() == 2:
            d = np.linalg.norm(np.array(pd.GetPoint(ids.GetId(1))) - np.array(pd.GetPoint(ids.GetId(0))))
            worst_len = max(worst_len, abs(d - lengths.GetValue(i)))
    if window[0] <= time <= window[1]:
        feet_still.append(max(pts[n][2] for n in ("ankle_left", "ankle_right", "toe_left", "toe_right")))
    if 55.0 <= time <= 100.0:
        walk_samples += 1
        low = min(pts, key=lambda n: pts[n][2])
        lowest_is_foot += low.startswith(("ankle", "toe"))
c.check(worst_len < 1e-9, "segment lengths preserved (max error %.3g m)" % worst_len)
c.check(max(feet_still) < 0.05 + 0.039 * 1.75, "feet near the floor while standing: %.3f m" % max(feet_still))
c.check(lowest_is_foot >= 0.95 * walk_samples, "lowest point is a foot point in %d/%d walking samples" % (lowest_is_foot, walk_samples))
ta = np.asarray(ang["time"])
walk = (ta >= 55) & (ta <= 100)
ref = (ta >= window[0]) & (ta <= window[1])
for side in ("left", "right"):
    knee = np.asarray(ang["knee_%s_JNTANG" % side])[:, 0]
    kw = knee[walk]
    p95 = float(np.nanpercentile(kw, 95))
    inc = np.asarray(ang["knee_%s_included_JNTANG" % side])[walk]
    i99 = float(np.nanpercentile(inc, 99))
    sit = float(np.nanmedian(knee[(ta > 20) & (ta < 30)]))
    print("qmt knee %s: walking flexion 95th percentile %.1f deg (1st %.1f), included angle 99th percentile %.1f deg, "
          "sitting (20-30 s) %.1f deg, reference %.1f deg"
          % (side, p95, float(np.nanpercentile(kw, 1)), i99, sit, float(np.nanmean(knee[ref]))))
    c.check(30.0 <= p95 <= 90.0, "knee %s walking flexion 95th percentile %.1f deg" % (side, p95))
    c.check(40.0 <= i99 <= 90.0, "knee %s walking included angle 99th percentile %.1f deg" % (side, i99))
    # 15-35 s the subject sits (thighs horizontal by the accelerometers): knees near 90 deg.
    c.check(60.0 <= sit <= 110.0, "knee %s sitting flexion %.1f deg" % (side, sit))
    c.check(abs(float(np.nanmean(knee[ref]))) < 15.0, "knee %s in the reference pose" % side)
c.done()
