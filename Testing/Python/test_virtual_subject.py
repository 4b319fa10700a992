"""The IMUVirtualSubject proxy: runs with defaults and non-defaults; the five
outputs carry the documented arrays, row counts (duration x rate), metadata
and the error-model truth; the physics is spot-checked with numpy against
independent relations (gravity at rest, hard/soft iron, marker rigidity)."""
import math
import sys

import imutest

try:
    import numpy as np
except ImportError:
    imutest.skip("numpy not available")

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402
from vtk.numpy_interface import dataset_adapter as dsa  # noqa: E402

check = imutest.Checker("test_virtual_subject")

SENSORS = ["pelvis", "sternum", "shoulder_left", "shoulder_right", "upper_arm_left", "upper_arm_right",
           "forearm_left", "forearm_right", "hand_left", "hand_right", "upper_leg_left", "upper_leg_right",
           "lower_leg_left", "lower_leg_right", "foot_left", "foot_right"]
JOINTS = ["shoulder_left", "shoulder_right", "elbow_left", "elbow_right", "wrist_left", "wrist_right",
          "hip_left", "hip_right", "knee_left", "knee_right", "ankle_left", "ankle_right", "trunk"]
LANDMARKS = ["pelvis", "hip_left", "hip_right", "knee_left", "knee_right", "ankle_left", "ankle_right",
             "toe_left", "toe_right", "neck", "shoulder_left", "shoulder_right", "elbow_left", "elbow_right",
             "wrist_left", "wrist_right", "finger_left", "finger_right", "head_top"]
MARKERS = []
for side in ("left", "right"):
    for m in ("toe", "heel", "malleolus_lateral", "malleolus_medial", "condyle_lateral", "condyle_medial",
              "trochanter", "asis", "psis", "acromion", "epicondyle_lateral", "epicondyle_medial",
              "styloid_ulnar", "styloid_radial"):
        MARKERS.append("%s_%s" % (m, side))
MARKERS += ["c7", "t10"]
PORTS = ["IMU", "Orientation", "JointAngles", "Markers", "JointCentres"]


def fetch(proxy, port):
    table = servermanager.Fetch(proxy, idx=port)
    return table, dsa.WrapDataObject(table)


def field_string(table, name):
    a = table.GetFieldData().GetAbstractArray(name)
    return a.GetValue(0) if a is not None and a.GetNumberOfValues() > 0 else None


def field_tuple(table, name):
    a = table.GetFieldData().GetArray(name)
    if a is None:
        return None
    return np.array([a.GetComponent(0, c) for c in range(a.GetNumberOfComponents())])


def expected_rows(duration, rate):
    return int(math.floor(duration * rate + 1e-9))


def check_outputs(proxy, label, rate, marker_rate, sensors, joints):
    tables = {}
    for port, name in enumerate(PORTS):
        tables[name] = fetch(proxy, port)
    imu_table, imu = tables["IMU"]
    duration = float(field_string(imu_table, "Duration"))
    n = expected_rows(duration, rate)
    check.check(duration > 10.0, "%s: plausible duration %g" % (label, duration))
    for name in ("IMU", "Orientation", "JointAngles", "JointCentres"):
        t, _ = tables[name]
        check.check(t.GetNumberOfRows() == n, "%s %s rows %d == %d" % (label, name, t.GetNumberOfRows(), n))
        check.check(t.GetColumnByName("time") is not None, "%s %s has time" % (label, name))
    mt, _ = tables["Markers"]
    check.check(mt.GetNumberOfRows() == expected_rows(duration, marker_rate),
                "%s Markers rows %d" % (label, mt.GetNumberOfRows()))
    time = imu.RowData["time"]
    check.check(abs(time[1] - time[0] - 1.0 / rate) < 1e-12, "%s time step 1/rate" % label)
    check.check(abs(imu_table.GetFieldData().GetArray("SamplingFrequency").GetValue(0) - rate) < 1e-12,
                "%s SamplingFrequency" % label)
    for s in sensors:
        for typ in ("ACCEL", "GYRO", "MAGN"):
            a = imu_table.GetColumnByName("%s_%s" % (s, typ))
            check.check(a is not None and a.GetNumberOfComponents() == 3, "%s %s_%s 3 comps" % (label, s, typ))
        o = tables["Orientation"][0].GetColumnByName(s + "_ORNT")
        check.check(o is not None and o.GetNumberOfComponents() == 4 and o.GetComponentName(0) == "w",
                    "%s %s_ORNT w,x,y,z" % (label, s))
        for truth, ncomp in (("GYRO_BIAS", 3), ("ACCEL_BIAS", 3), ("MAGN_HARDIRON", 3), ("MAGN_SOFTIRON", 9),
                             ("MOUNTING_MISALIGNMENT", 4)):
            v = field_tuple(imu_table, "%s_%s" % (s, truth))
            check.check(v is not None and len(v) == ncomp, "%s field data %s_%s (%d values)" % (label, s, truth, ncomp))
    check.check(len(sensors) * 3 + 1 == imu_table.GetNumberOfColumns(),
                "%s IMU columns %d" % (label, imu_table.GetNumberOfColumns()))
    for j in joints:
        a = tables["JointAngles"][0].GetColumnByName(j + "_JNTANG")
        check.check(a is not None and a.GetNumberOfComponents() == 3, "%s %s_JNTANG" % (label, j))
    for lm in LANDMARKS:
        check.check(tables["JointCentres"][0].GetColumnByName(lm + "_POS") is not None, "%s %s_POS" % (label, lm))
    for m in MARKERS:
        check.check(mt.GetColumnByName(m + "_POS") is not None, "%s marker %s_POS" % (label, m))
    check.check(mt.GetNumberOfColumns() == 31, "%s 30 markers + time" % label)
    check.check(field_string(imu_table, "TrackingSystemName") == "IMUVirtualSubject", "%s IMU system name" % label)
    check.check(field_string(imu_table, "Manufacturer") == "simulated", "%s manufacturer" % label)
    check.check(field_string(mt, "TrackingSystemName") == "optical", "%s markers system name" % label)
    return tables, duration


# 1. Defaults: task A, 10 repetitions, 60 Hz IMU, 100 Hz markers, realistic errors.
src = IMUVirtualSubject()
defaults = {"Task": 1, "Repetitions": 10, "Speed": 1.0, "RandomSeed": 1, "SamplingRate": 60.0, "IncludeHead": 0,
            "BodyHeight": 1.75, "IdealSensors": 0, "GyroFullScale": 2000.0 * math.pi / 180.0, "MarkerRate": 100.0,
            "MagneticFieldHorizontal": 22.0, "MagneticInclination": 62.35, "MagDisturbance": [0.0, 0.0, 0.0]}
for name, value in defaults.items():
    prop = src.SMProxy.GetProperty(name)
    got = [prop.GetElement(i) for i in range(prop.GetNumberOfElements())]
    check.check(np.allclose(got, value, rtol=1e-12, atol=1e-12), "default %s = %s (got %s)" % (name, value, got))
props = set(src.ListProperties())
for name in ("Task", "Repetitions", "Speed", "RandomSeed", "SamplingRate", "HeadingDeg", "IncludeHead",
             "AmplitudeVariation", "TimingVariation", "NaturalMotion", "BodyHeight", "PelvisWidth", "TrunkLength",
             "ShoulderLength", "UpperArmLength", "ForearmLength", "HandLength", "ThighLength", "ShankLength",
             "FootLength", "HeadLength", "IdealSensors", "MountingMisalignment", "GyroNoiseDensity", "GyroBiasStd",
             "GyroBiasRandomWalk", "GyroFullScale", "GyroLSB", "AccelNoiseDensity", "AccelBiasStd",
             "AccelFullScale", "AccelLSB", "MagHardIronStd", "MagSoftIronStd", "MagNoiseStd", "MagFullScale",
             "MagLSB", "MagneticFieldHorizontal", "MagneticInclination", "MagneticDeclination", "MagDisturbance",
             "MagDisturbanceCenter", "MagDisturbanceRadius", "MagDisturbanceStart", "MagDisturbanceEnd",
             "MarkerRate", "MarkerNoiseStd", "MarkerGapRate", "MarkerGapMeanLength", "CalibrationStillBefore",
             "CalibrationRotation", "CalibrationStillAfter"):
    check.check(name in props, "property %s exposed" % name)
src.UpdatePipeline()
tables, duration = check_outputs(src, "defaults", 60.0, 100.0, SENSORS, JOINTS)
imu_table, imu = tables["IMU"]
check.check(field_string(imu_table, "TaskName") == "ShoulderAbduction", "TaskName")
check.check(abs(float(field_string(imu_table, "GyroBiasStd")) - 0.0087) < 1e-12, "error model in metadata")
check.check(30.0 < duration < 70.0, "10 repetitions of about 4 s: %g s" % duration)
bias = field_tuple(imu_table, "pelvis_GYRO_BIAS")
check.check(np.all(np.abs(bias) > 0) and np.all(np.abs(bias) < 0.1), "realistic random gyro bias %s" % bias)
# The pelvis is still: its gyro averages to the reported bias (noise 0.00135 rad/s/sample, drift small).
g = imu.RowData["pelvis_GYRO"]
check.check(np.max(np.abs(g[:120].mean(axis=0) - bias)) < 1e-3, "pelvis gyro mean = truth bias")
# Peak shoulder elevation near 90 deg on both sides.
ang = tables["JointAngles"][1]
for side in ("left", "right"):
    peak = np.max(ang.RowData["shoulder_%s_JNTANG" % side][:, 1])
    check.check(80.0 < peak < 100.0, "shoulder_%s elevation peak %g" % (side, peak))

# 2. Non-defaults: task C, ideal sensors except hard/soft iron, head, 100 Hz,
#    heading 90, taller subject, marker gaps.
src2 = IMUVirtualSubject()
src2.Task = 3
src2.Repetitions = 4
src2.Speed = 2.0
src2.SamplingRate = 100.0
src2.MarkerRate = 150.0
src2.IncludeHead = 1
src2.HeadingDeg = 90.0
src2.BodyHeight = 1.90
src2.ThighLength = 0.50
src2.RandomSeed = 5
src2.IdealSensors = 0
src2.GyroNoiseDensity = 0.0
src2.GyroBiasStd = 0.0
src2.GyroBiasRandomWalk = 0.0
src2.GyroLSB = 0.0
src2.AccelNoiseDensity = 0.0
src2.AccelBiasStd = 0.0
src2.AccelLSB = 0.0
src2.MagNoiseStd = 0.0
src2.MagLSB = 0.0
src2.MagHardIronStd = 12.0
src2.MagSoftIronStd = 0.05
src2.MarkerNoiseStd = 0.0
src2.MarkerGapRate = 1.0
src2.MarkerGapMeanLength = 0.1
src2.UpdatePipeline()
tables2, duration2 = check_outputs(src2, "task C", 100.0, 150.0, SENSORS + ["head"], JOINTS + ["neck"])
imu2_table, imu2 = tables2["IMU"]
ornt2 = tables2["Orientation"][1]
check.check(field_string(imu2_table, "TaskName") == "HipFlexion", "TaskName HipFlexion")
m_earth = field_tuple(imu2_table, "MagneticFieldEarth")
check.check(np.allclose(m_earth, [0.0, 22.0, -42.0], atol=0.02), "earth field %s" % m_earth)


def rotation_matrices(q):
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    R = np.empty((len(q), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


for s in ("pelvis", "lower_leg_right", "head"):
    R = rotation_matrices(np.asarray(ornt2.RowData[s + "_ORNT"]))
    S = field_tuple(imu2_table, s + "_MAGN_SOFTIRON").reshape(3, 3)
    h = field_tuple(imu2_table, s + "_MAGN_HARDIRON")
    expect = np.einsum("ij,njk,k->ni", S, np.transpose(R, (0, 2, 1)), m_earth) + h
    err = np.max(np.abs(np.asarray(imu2.RowData[s + "_MAGN"]) - expect))
    check.check(err < 1e-9, "%s magnetometer = S R^T m + h (err %g)" % (s, err))
    # At rest (first 1.5 s) the accelerometer reads R^T (0, 0, g).
    acc = np.asarray(imu2.RowData[s + "_ACCEL"])[:150]
    expect_acc = np.einsum("nji,j->ni", R[:150], np.array([0.0, 0.0, 9.80665]))
    check.check(np.max(np.abs(acc - expect_acc)) < 1e-6, "%s at rest reads gravity" % s)
# Heading 90: the subject faces East, so the pelvis sensor's x (to the right) points South.
R0 = rotation_matrices(np.asarray(ornt2.RowData["pelvis_ORNT"])[:1])[0]
check.check(np.allclose(R0[:, 0], [0, -1, 0], atol=1e-9), "pelvis x points South when facing East")
# Markers: gaps are NaN runs, counted in the field data.
mt2, m2 = tables2["Markers"]
names = mt2.GetFieldData().GetAbstractArray("MissingSamplesChannel")
counts = mt2.GetFieldData().GetArray("MissingSamplesCount")
total_nan = sum(int(np.isnan(np.asarray(m2.RowData[m + "_POS"])[:, 0]).sum()) for m in MARKERS)
reported = sum(counts.GetValue(i) for i in range(counts.GetNumberOfTuples())) if counts else 0
check.check(total_nan > 0 and total_nan == reported, "marker gaps %d reported %d" % (total_nan, reported))
check.check(names is not None and names.GetNumberOfValues() > 0, "missing channels named")
# Rigid markers: lateral malleolus to ankle-knee distances constant (noise 0; skip NaNs).
jc = tables2["JointCentres"][1]
# Joint centres at 100 Hz, markers at 150 Hz: compare at common times t = k / 50.
mk = np.asarray(m2.RowData["malleolus_lateral_right_POS"])[::3]
kn = np.asarray(jc.RowData["knee_right_POS"])[::2]
n = min(len(mk), len(kn))
d = np.linalg.norm(mk[:n] - kn[:n], axis=1)
d = d[~np.isnan(d)]
check.check(len(d) > 10 and np.ptp(d) < 1e-9, "malleolus rigid to the knee (spread %g)" % np.ptp(d))
check.check(abs(np.linalg.norm(kn[0] - np.asarray(jc.RowData["hip_right_POS"])[0]) - 0.50) < 1e-9,
            "ThighLength override")
# Knee flexion about 90 on both legs.
a2 = tables2["JointAngles"][1]
for side in ("left", "right"):
    peak = np.max(a2.RowData["knee_%s_JNTANG" % side][:, 0])
    check.check(75.0 < peak < 105.0, "knee_%s flexion peak %g" % (side, peak))

# 3. Determinism by seed through the proxy.
src3 = IMUVirtualSubject()
src3.Task = 3
src3.Repetitions = 4
src3.Speed = 2.0
src3.SamplingRate = 100.0
src3.MarkerRate = 150.0
src3.IncludeHead = 1
src3.HeadingDeg = 90.0
src3.BodyHeight = 1.90
src3.ThighLength = 0.50
src3.RandomSeed = 5
src3.UpdatePipeline()
_, i3 = fetch(src3, 0)
src3.RandomSeed = 6
src3.UpdatePipeline()
_, i4 = fetch(src3, 0)
check.check(not np.array_equal(np.asarray(i3.RowData["pelvis_GYRO"])[:5], np.asarray(i4.RowData["pelvis_GYRO"])[:5]),
            "another seed gives other noise")
src3.RandomSeed = 5
src3.UpdatePipeline()
_, i5 = fetch(src3, 0)
check.check(np.array_equal(np.asarray(i3.RowData["hand_left_ACCEL"]), np.asarray(i5.RowData["hand_left_ACCEL"])),
            "same seed gives identical output")

# 4. Task 4, sensor calibration (thesis ch. V): the sensors off the body on a
#    table, still 10 s, rotated 40 s, still 5 s; the subject stands still.
TRUTHS = (("GYRO_BIAS", 3), ("ACCEL_BIAS", 3), ("MAGN_HARDIRON", 3), ("MAGN_SOFTIRON", 9),
          ("MOUNTING_MISALIGNMENT", 4))
domain = src.SMProxy.GetProperty("Task").FindDomain("vtkSMEnumerationDomain")
check.check(domain is not None and domain.GetNumberOfEntries() == 6 and domain.GetEntryValue(4) == 4,
            "Task enumeration offers 4 (sensor calibration)")
for name, value in (("CalibrationStillBefore", 10.0), ("CalibrationRotation", 40.0), ("CalibrationStillAfter", 5.0)):
    check.check(abs(src.SMProxy.GetProperty(name).GetElement(0) - value) < 1e-12, "default %s = %g" % (name, value))
cal = IMUVirtualSubject(Task=4, RandomSeed=3, MagSoftIronStd=0.05)  # noqa: F821
cal.UpdatePipeline()
tables4, duration4 = check_outputs(cal, "task 4", 60.0, 100.0, SENSORS, JOINTS)
imu4_table, imu4 = tables4["IMU"]
check.check(abs(duration4 - 55.0) < 1e-12, "task 4 lasts 10 + 40 + 5 s (%g)" % duration4)
check.check(field_string(imu4_table, "TaskName") == "SensorCalibration", "TaskName SensorCalibration")
ang4 = tables4["JointAngles"][1]
check.check(max(np.max(np.abs(np.asarray(ang4.RowData[j + "_JNTANG"]))) for j in JOINTS) < 1e-9,
            "the subject stands still in the anatomical pose")
# The same true errors as task A with the same seed (a calibration carries over).
ref = IMUVirtualSubject(Task=1, RandomSeed=3, MagSoftIronStd=0.05, Repetitions=3)  # noqa: F821
ref.UpdatePipeline()
ref_table = servermanager.Fetch(ref, idx=0)
same = all(np.array_equal(field_tuple(imu4_table, "%s_%s" % (s, t)), field_tuple(ref_table, "%s_%s" % (s, t)))
           for s in SENSORS for t, _ in TRUTHS)
check.check(same, "task 4 truth equals task A truth for the same seed")
m4 = field_tuple(imu4_table, "MagneticFieldEarth")
for s in SENSORS:
    gyro = np.asarray(imu4.RowData[s + "_GYRO"])
    bias = field_tuple(imu4_table, s + "_GYRO_BIAS")
    # Gyroscope zero offset: the mean of the still sensor over the first 10 s.
    err = np.max(np.abs(gyro[:599].mean(axis=0) - bias))
    check.check(err < 5e-4, "%s still gyro mean = bias (err %.2g rad/s)" % (s, err))
    check.check(np.max(np.linalg.norm(gyro[700:2900], axis=1)) > 1.5, "%s is rotated" % s)
    # Ellipsoid fit by linear least squares (numpy, independent of the plugin):
    # x^T A x + b^T x = 1; centre -A^-1 b / 2 is the hard iron, and the shape
    # (x - h)^T (S S^T)^-1 (x - h) = |m|^2 gives the soft iron.
    x = np.asarray(imu4.RowData[s + "_MAGN"]).astype(float)
    D = np.column_stack([x[:, 0] ** 2, x[:, 1] ** 2, x[:, 2] ** 2, 2 * x[:, 0] * x[:, 1], 2 * x[:, 0] * x[:, 2],
                         2 * x[:, 1] * x[:, 2], x[:, 0], x[:, 1], x[:, 2]])
    p = np.linalg.lstsq(D, np.ones(len(x)), rcond=None)[0]
    A = np.array([[p[0], p[3], p[4]], [p[3], p[1], p[5]], [p[4], p[5], p[2]]])
    centre = -0.5 * np.linalg.solve(A, p[6:9])
    A = A / (1.0 + centre @ A @ centre)
    h = field_tuple(imu4_table, s + "_MAGN_HARDIRON")
    S = field_tuple(imu4_table, s + "_MAGN_SOFTIRON").reshape(3, 3)
    shape = np.linalg.inv(S @ S.T) / float(m4 @ m4)
    check.check(np.max(np.abs(centre - h)) < 0.1, "%s ellipsoid centre = hard iron (err %.3f uT)"
                % (s, np.max(np.abs(centre - h))))
    check.check(np.max(np.abs(A - shape)) < 0.01 * np.max(np.abs(shape)), "%s ellipsoid shape = soft iron" % s)

# 4b. Task 5 (walking) with sensors anywhere on the limbs, tilted, wobbling on
#     the soft tissue, and a magnetic disturbance near the floor.
check.check(domain.GetEntryValue(5) == 5 and domain.GetEntryText(5) == "Walking", "Task enumeration offers 5 (walking)")
pdomain = src.SMProxy.GetProperty("Placement").FindDomain("vtkSMEnumerationDomain")
check.check(pdomain is not None and [pdomain.GetEntryText(i) for i in range(pdomain.GetNumberOfEntries())]
            == ["Thesis", "Front", "Lateral", "Posterior", "Random"], "Placement enumeration")
for name, value in (("Placement", [0]), ("PlacementTilt", [0.0]), ("SoftTissue", [0.0]),
                    ("MagFloorDisturbance", [0.0, 0.0, 0.0]), ("MagFloorDisturbanceHeight", [0.2])):
    prop = src.SMProxy.GetProperty(name)
    got = [prop.GetElement(i) for i in range(prop.GetNumberOfElements())]
    check.check(np.allclose(got, value, atol=1e-15), "default %s = %s (got %s)" % (name, value, got))
common = dict(Task=5, Repetitions=6, SamplingRate=100.0, MarkerRate=100.0, IdealSensors=1, RandomSeed=2,
              Placement=4, PlacementTilt=10.0, MagFloorDisturbance=[0.0, 20.0, -38.0])
walk = IMUVirtualSubject(SoftTissue=3.0, **common)  # noqa: F821
walk.UpdatePipeline()
tables5, duration5 = check_outputs(walk, "task 5", 100.0, 100.0, SENSORS, JOINTS)
imu5_table, imu5 = tables5["IMU"]
check.check(abs(duration5 - (4.0 + 6 * 1.1)) < 1e-9, "walking lasts 2 + 6 x 1.1 + 2 s (%g)" % duration5)
check.check(field_string(imu5_table, "TaskName") == "Walking", "TaskName Walking")
check.check(field_string(imu5_table, "Placement") == "Random", "Placement in the metadata")
pelvis = np.asarray(tables5["JointCentres"][1].RowData["pelvis_POS"])
# Heading 0 faces North (+y); 6 strides of 1.32 m, the first and last blended (half each).
check.check(abs(pelvis[-1, 1] - pelvis[0, 1] - 1.2 * 1.1 * 5) < 1e-6 and abs(pelvis[-1, 0] - pelvis[0, 0]) < 1e-9,
            "the pelvis walks 6.6 m North (%.4f)" % (pelvis[-1, 1] - pelvis[0, 1]))
knee = np.asarray(tables5["JointAngles"][1].RowData["knee_right_JNTANG"])[:, 0]
check.check(55.0 < knee.max() < 65.0, "knee flexion peaks at %.1f deg in swing" % knee.max())
orn5 = tables5["Orientation"][1]
m5 = field_tuple(imu5_table, "MagneticFieldEarth")
# At rest (first 1.5 s): the thigh sensor is where the reported mounting says:
# R = (body frame) (thesis mounting: x = -Y, z = +Z) q, heading 0: X = +y, Y = +z, Z = +x.
q = field_tuple(imu5_table, "upper_leg_right_MOUNTING_MISALIGNMENT")
w, x, y, z = q
Q = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
              [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
              [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
M0 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # columns x, y, z in ENU
o = np.asarray(orn5.RowData["upper_leg_right_ORNT"])[10]
w, x, y, z = o
R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
              [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
              [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
check.check(np.max(np.abs(R - M0 @ Q)) < 1e-9, "placed thigh sensor = thesis mounting x reported misalignment")
check.check(np.degrees(np.arccos(min(1.0, abs(q[0])))) * 2 > 1.0, "the random placement moved the thigh sensor")
acc = np.asarray(imu5.RowData["upper_leg_right_ACCEL"])[10]
check.check(np.max(np.abs(acc - R.T @ np.array([0, 0, 9.80665]))) < 1e-6, "at rest the accelerometer reads R^T(-g)")
# The floor disturbance: the foot's field is strongly disturbed, the sternum's hardly.
def field_error(point):
    o = np.asarray(orn5.RowData[point + "_ORNT"])[10]
    w, x, y, z = o
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    return np.linalg.norm(np.asarray(imu5.RowData[point + "_MAGN"])[10] - R.T @ m5)
check.check(field_error("foot_left") > 35.0, "foot sees the floor disturbance (%.1f uT)" % field_error("foot_left"))
check.check(field_error("sternum") < 0.2, "sternum hardly (%.3f uT)" % field_error("sternum"))
# The soft tissue moves the sensors, not the segments.
still = IMUVirtualSubject(SoftTissue=0.0, **common)  # noqa: F821
still.UpdatePipeline()
ang_still = servermanager.Fetch(still, idx=2)
imu_still = dsa.WrapDataObject(servermanager.Fetch(still, idx=0))
check.check(all(np.array_equal(np.asarray(tables5["JointAngles"][1].RowData[j + "_JNTANG"]),
                               np.asarray(dsa.WrapDataObject(ang_still).RowData[j + "_JNTANG"])) for j in JOINTS),
            "soft tissue leaves the joint angles unchanged")
dg = np.max(np.abs(np.asarray(imu5.RowData["lower_leg_left_GYRO"]) - np.asarray(imu_still.RowData["lower_leg_left_GYRO"])))
check.check(dg > 1.0, "soft tissue shakes the shank's gyroscope (%.2f rad/s)" % dg)

# 5. Bad options: an error event naming the problem, empty outputs, no crash.
import imumocap  # noqa: E402

alg = imumocap.vtkIMUVirtualSubject()
errors = []
alg.AddObserver("ErrorEvent", lambda obj, event: errors.append(event))
alg.SetRepetitions(1000)
alg.SetSamplingRate(10000.0)
alg.Update()
check.check(len(errors) == 1, "too long a trial reports an error (%d)" % len(errors))
check.check(alg.GetOutput(0).GetNumberOfRows() == 0, "no output after the error")
check.check("SamplingRate: 10000" in str(alg), "PrintSelf lists the properties")
check.check("CalibrationRotation: 40" in str(alg), "PrintSelf lists the calibration durations")
check.check("Placement: 0 (Thesis)" in str(alg) and "MagFloorDisturbanceHeight: 0.2" in str(alg),
            "PrintSelf lists the placement and the floor disturbance")

check.done()
