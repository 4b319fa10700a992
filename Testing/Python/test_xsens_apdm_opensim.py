# SPDX-License-Identifier: BSD-3-Clause
"""Other systems' recordings in, OpenSim's files out, through the plugin's proxies.

1. XsensMTReader on OpenSense's 8-sensor lower-body example (MT_012005D6_009-001_*, 100 Hz,
   accelerations and rotation matrices only, with its myIMUMappings.xml): the trial found from
   one file, the OpenSense frame names turned into tracked points, every value equal to the
   file's matrix turned into a quaternion here with numpy (an independent conversion).
2. The orientations straight into IMUSkeleton (no gyroscopes in the files): a physical check of
   the result, as a walking trial must look (knees flex 40-120 deg, stay within 25 deg of
   ab/adduction; the pelvis above the ankles in every frame), and a picture of the skeleton
   compared with its baseline (Testing/Baselines/xsens_opensense_skeleton.png).
3. The OpenSim writers: OpenSenseOrientationsWriter (.sto) and OpenSimMotionWriter (.mot) read
   back with a parser written here after OpenSim's rules; their header keys are those of
   OpenSim's own files (Data/opensim-examples) and the values those of the tables.
4. APDMReader on both APDM CSV layouts (Data/apdm).
5. Bad input through the proxies: a mapping naming a sensor that is not in the trial is an
   error naming the mapping file's line, and the output is empty.
"""
import os
import tempfile

import imutest

import numpy as np

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402
import imumocap  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from imumocap import pipeline as ip  # noqa: E402

chk = imutest.Checker("test_xsens_apdm_opensim")
XS = os.path.join(imutest.DATA_DIR, "xsens-mtmanager", "sourcedata")
OS = os.path.join(imutest.DATA_DIR, "opensim-examples")
AP = os.path.join(imutest.DATA_DIR, "apdm", "sourcedata")
MAP = {"00B42268": "sternum", "00B42279": "pelvis", "00B4227D": "lower_leg_right", "00B4227C": "upper_leg_right",
       "00B421ED": "lower_leg_left", "00B421EE": "upper_leg_left", "00B421EF": "foot_right", "00B421E6": "foot_left"}
OPENSENSE = {"sternum": "torso_imu", "pelvis": "pelvis_imu", "lower_leg_right": "tibia_r_imu",
             "upper_leg_right": "femur_r_imu", "lower_leg_left": "tibia_l_imu", "upper_leg_left": "femur_l_imu",
             "foot_right": "calcn_r_imu", "foot_left": "calcn_l_imu"}


def column(table, name):
    a = table.GetColumnByName(name)
    return None if a is None else vtk_to_numpy(a)


def quat_from_matrix(m):
    """w, x, y, z of a rotation matrix (Shepperd's method), w >= 0."""
    t = np.trace(m)
    if t > 0:
        s = 2.0 * np.sqrt(1.0 + t)
        q = np.array([0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = np.zeros(4)
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    return q if q[0] >= 0 else -q


def read_storage(path):
    """OpenSim's Storage text: header to 'endheader' (key=value lines), a tab-separated column
    line, tab-separated rows."""
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().splitlines()
    end = [i for i, l in enumerate(lines) if l.strip() == "endheader"][0]
    keys = dict(l.split("=", 1) for l in lines[:end] if "=" in l)
    labels = [c.strip() for c in lines[end + 1].split("\t") if c.strip()]
    rows = [[c.strip() for c in l.split("\t")] for l in lines[end + 2:] if l.strip()]
    return lines[:end], keys, labels, rows


# ------------------------------------------------------------------ 1. Xsens
reader = XsensMTReader(FileName=os.path.join(XS, "MT_012005D6_009-001_00B42268.txt"),  # noqa: F821
                       MappingFile=os.path.join(XS, "myIMUMappings.xml"))
msgs = imutest.Messages(reader.GetClientSideObject())
reader.UpdatePipeline()
table = servermanager.Fetch(reader)
chk.check(table.GetNumberOfRows() == 2976 - 472 + 1, "rows %d (counters 472 to 2976)" % table.GetNumberOfRows())
files = table.GetFieldData().GetAbstractArray("XsensTrialFiles")
chk.check(files is not None and files.GetNumberOfValues() == 8, "the 8 sensor files of the trial")
chk.check(not msgs.errors and not msgs.warnings, "no warning or error: %s %s" % (msgs.warnings, msgs.errors))
time = column(table, "time")
chk.check(np.allclose(np.diff(time), 0.01), "time steps of 0.01 s")
for dev, point in MAP.items():
    path = os.path.join(XS, "MT_012005D6_009-001_%s.txt" % dev)
    with open(path, encoding="utf-8") as fh:
        rows = [l.rstrip("\n").split("\t") for l in fh if not l.startswith("//")]
    head, data = rows[0], rows[1:]
    mi = [head.index("Mat[%d][%d]" % (i, j)) for j in (1, 2, 3) for i in (1, 2, 3)]
    ornt = column(table, point + "_ORNT")
    acc = column(table, point + "_ACCEL")
    if not chk.check(ornt is not None and acc is not None, "%s (%s) has ORNT and ACCEL" % (point, dev)):
        continue
    worst = 0.0
    for r, row in enumerate(data):
        k = int(row[0]) - 472
        m = np.array([float(row[c]) for c in mi]).reshape(3, 3).T  # listed column by column
        u, _, vt = np.linalg.svd(m)
        q = quat_from_matrix(u @ vt)
        worst = max(worst, min(np.abs(q - ornt[k]).max(), np.abs(q + ornt[k]).max()))
    chk.check(worst < 1e-9, "%s: ORNT equals the file's matrices (worst %.2e)" % (point, worst))
    last = int(data[-1][0]) - 472
    chk.check(last == len(time) - 1 or np.isnan(ornt[last + 1:]).all(),
              "%s: NaN after its file's last sample, never filled" % point)

# ------------------------------------------------------------------ 2. skeleton
skeleton = IMUSkeleton(Input=reader)  # noqa: F821
skeleton.UpdatePipeline()
angles = servermanager.Fetch(skeleton, idx=1)
centres = servermanager.Fetch(skeleton, idx=2)
for side in ("left", "right"):
    knee = column(angles, "knee_%s_JNTANG" % side)
    ok = knee is not None and np.isfinite(knee[:, 0]).sum() > 2000
    if chk.check(ok, "knee_%s angles over the trial" % side):
        flex, add = knee[:, 0], knee[:, 1]
        chk.check(40 < np.nanmax(flex) < 120 and np.nanmin(flex) > -20,
                  "knee_%s flexion %.1f..%.1f deg (walking)" % (side, np.nanmin(flex), np.nanmax(flex)))
        chk.check(np.nanmax(np.abs(add)) < 25, "knee_%s ab/adduction within 25 deg (%.1f)" % (side, np.nanmax(np.abs(add))))
pelvis = column(centres, "pelvis_POS")
for side in ("left", "right"):
    ankle = column(centres, "ankle_%s_POS" % side)
    if chk.check(pelvis is not None and ankle is not None, "pelvis and ankle_%s centres" % side):
        good = np.isfinite(pelvis[:, 2]) & np.isfinite(ankle[:, 2])
        chk.check(good.sum() > 2000 and (pelvis[good, 2] - ankle[good, 2] > 0.6).all(),
                  "the pelvis stays 0.6 m above the %s ankle (min %.2f m)"
                  % (side, np.min(pelvis[good, 2] - ankle[good, 2]) if good.any() else float("nan")))

view = ip.white_view(480, 480)
ip.show_segments(skeleton, view)
view.ViewTime = 12.0
Render(view)
view.CameraFocalPoint = [0.0, 0.0, 0.9]
view.CameraPosition = [3.0, -3.0, 1.6]
view.CameraViewUp = [0.0, 0.0, 1.0]
view.CameraParallelProjection = 1
view.CameraParallelScale = 1.1
skeleton.UpdatePipeline(12.0)
poly = servermanager.Fetch(skeleton)
pts = vtk_to_numpy(poly.GetPoints().GetData()) if poly.GetPoints() else np.zeros((0, 3))
if len(pts):
    c = pts[np.isfinite(pts).all(1)].mean(0)
    view.CameraFocalPoint = [c[0], c[1], 0.9]
    view.CameraPosition = [c[0] + 3.0, c[1] - 3.0, 1.6]
Render(view)
os.makedirs(imutest.OUTPUT_DIR, exist_ok=True)
png = os.path.join(imutest.OUTPUT_DIR, "xsens_opensense_skeleton.png")
SaveScreenshot(png, view, ImageResolution=[480, 480])
ok, err = imutest.compare_image(png, "xsens_opensense_skeleton.png")
chk.check(ok, "the skeleton picture differs from its baseline (%.4f)" % err)
Delete(view)
del view

# ------------------------------------------------------------------ 3. OpenSim writers
ref_sto = read_storage(os.path.join(OS, "orientation_quats.sto"))
ref_mot = read_storage(os.path.join(OS, "leg69_IK_swing.mot"))
with tempfile.TemporaryDirectory() as tmp:
    sto = os.path.join(tmp, "orientations.sto")
    w = OpenSenseOrientationsWriter(Input=reader, FileName=sto)  # noqa: F821
    w.UpdatePipeline()
    head, keys, labels, rows = read_storage(sto)
    chk.check(set(ref_sto[1]) <= set(keys), "the .sto has OpenSim's header keys %s: %s" % (sorted(ref_sto[1]), sorted(keys)))
    chk.check(keys.get("DataType") == "Quaternion" and keys.get("DataRate") == "100.000000", "DataType, DataRate")
    chk.check(labels[0] == "time" and set(labels[1:]) == set(OPENSENSE.values()),
              "the columns are OpenSense's frames: %s" % labels)
    chk.check(len(rows) == table.GetNumberOfRows(), "one row per sample")
    worst = 0.0
    for label in labels[1:]:
        point = [p for p, f in OPENSENSE.items() if f == label][0]
        want = column(table, point + "_ORNT")
        got = np.array([[float(v) for v in r[labels.index(label)].split(",")] for r in rows])
        same = np.isnan(want) == np.isnan(got)
        chk.check(same.all(), "%s: NaN where the table has NaN" % label)
        worst = max(worst, np.nanmax(np.abs(got - want)))
    chk.check(worst == 0.0, "the .sto quaternions equal the table's (worst %.2e)" % worst)

    mot = os.path.join(tmp, "angles.mot")
    w = OpenSimMotionWriter(Input=OutputPort(skeleton, 1), FileName=mot)  # noqa: F821
    w.UpdatePipeline()
    head, keys, labels, rows = read_storage(mot)
    chk.check(set(ref_mot[1]) <= set(keys), "the .mot has OpenSim's header keys %s: %s" % (sorted(ref_mot[1]), sorted(keys)))
    chk.check(keys.get("inDegrees") == "yes" and int(keys["nRows"]) == len(rows)
              and int(keys["nColumns"]) == len(labels), "inDegrees, nRows, nColumns as counted")
    chk.check("knee_right_flexion" in labels and "hip_left_abduction" in labels and "knee_right_included" in labels,
              "joint-angle columns named joint_component: %s" % labels[:8])
    k = labels.index("knee_right_flexion")
    got = np.array([float(r[k]) for r in rows])
    want = column(angles, "knee_right_JNTANG")[:, 0]
    chk.check(np.array_equal(np.isnan(got), np.isnan(want)) and np.nanmax(np.abs(got - want)) == 0.0,
              "knee_right_flexion equals the JointAngles column")

# ------------------------------------------------------------------ 4. APDM
apdm = APDMReader(FileName=os.path.join(AP, "imuData01.csv"))  # noqa: F821
apdm.UpdatePipeline()
t = servermanager.Fetch(apdm)
chk.check(t.GetNumberOfRows() == 1024, "APDM pendulum: 1024 rows")
for p in ("static", "upper", "middle", "lower"):
    chk.check(column(t, p + "_ORNT") is not None and column(t, p + "_GYRO") is not None, "APDM %s ORNT, GYRO" % p)
chk.check(abs(t.GetFieldData().GetArray("SamplingFrequency").GetValue(0) - 128.0) < 1e-12, "128 Hz")
apdm7 = APDMReader(FileName=os.path.join(AP, "apdm_format7.csv"))  # noqa: F821
apdm7.UpdatePipeline()
t7 = servermanager.Fetch(apdm7)
chk.check(t7.GetNumberOfRows() == 3 and column(t7, "pelvis_ORNT") is not None and column(t7, "foot_right_ACCEL") is not None,
          "APDM Format=7: 3 rows, Lumbar as pelvis, Right Foot as foot_right")

# APDM's native HDF5: the pendulum written here in the layout APDM's .h5 files have (as public
# readers use it: /Sensors/<id>/Accelerometer, Gyroscope, Magnetometer, Time in microseconds,
# the label in Configuration's "Label 0", /Processed/<id>/Orientation) with h5py, read through
# the same proxy: the same table as from the CSV. (No APDM-written .h5 is at hand: the only
# public one found, scikit-digital-health's test file, is not in the stored snapshot.)
try:
    import h5py
except ImportError:
    h5py = None
if chk.check(h5py is not None, "h5py (python3-h5py) for the APDM .h5 check"):
    import csv as _csv
    with open(os.path.join(AP, "imuData01.csv"), newline="", encoding="utf-8") as fh:
        rows = list(_csv.reader(fh))
    head = rows[2]
    data = np.array([[float(x) for x in r] for r in rows[4:]])
    with tempfile.TemporaryDirectory() as tmp:
        h5 = os.path.join(tmp, "pendulum.h5")
        with h5py.File(h5, "w") as f:
            f.attrs["FileFormatVersion"] = 5
            us = np.round((data[:, 0] - data[0, 0]) * 1e6).astype(np.uint64) + np.uint64(1550879504438281)
            for k, label in enumerate(("Static", "Upper", "Middle", "Lower")):
                sid = "XI-%06d" % (1000 + k)
                g = f.create_group("Sensors/" + sid)
                g.create_group("Configuration").attrs["Label 0"] = np.bytes_(label)
                g["Time"] = us
                for ds, q in (("Accelerometer", "Acceleration"), ("Gyroscope", "Angular Velocity"),
                              ("Magnetometer", "Magnetic Field")):
                    g[ds] = data[:, [head.index("%s/%s/%s" % (label, q, c)) for c in "XYZ"]]
                f["Processed/%s/Orientation" % sid] = data[:, [head.index("%s/Orientation/%s" % (label, c))
                                                              for c in ("Scalar", "X", "Y", "Z")]]
        chk.check(imumocap.vtkAPDMReader().CanReadFile(h5) == 1, "CanReadFile: an APDM .h5")
        other = os.path.join(tmp, "other.h5")
        with h5py.File(other, "w") as f:
            f["data"] = np.zeros(3)
        chk.check(imumocap.vtkAPDMReader().CanReadFile(other) == 0, "CanReadFile: not any HDF5 file")
        rh = APDMReader(FileName=h5)  # noqa: F821
        mh = imutest.Messages(rh.GetClientSideObject())
        rh.UpdatePipeline()
        th = servermanager.Fetch(rh)
        chk.check(not mh.errors, "the .h5 reads: %s" % mh.errors)
        chk.check(th.GetNumberOfRows() == t.GetNumberOfRows(), "the .h5 has the CSV's rows")
        for p in ("static", "upper", "middle", "lower"):
            for typ in ("ACCEL", "GYRO", "MAGN", "ORNT"):
                a, b = column(th, p + "_" + typ), column(t, p + "_" + typ)
                chk.check(a is not None and b is not None and np.allclose(a, b, atol=1e-12),
                          "%s_%s from the .h5 equals the CSV's" % (p, typ))
        # a damaged file: the error names the dataset
        with h5py.File(h5, "a") as f:
            del f["Sensors/XI-001001/Time"]
            f["Sensors/XI-001001/Time"] = np.arange(5, dtype=np.uint64)
        rb = APDMReader(FileName=h5)  # noqa: F821
        mb = imutest.Messages(rb.GetClientSideObject())
        rb.UpdatePipeline()
        chk.check(any("/Sensors/XI-001001/Time differs from /Sensors/XI-001000/Time" in e for e in mb.errors),
                  "a sensor recorded apart is an error naming its dataset: %s" % mb.errors)

# ------------------------------------------------------------------ 5. bad input
with tempfile.TemporaryDirectory() as tmp:
    bad = os.path.join(tmp, "mapping.txt")
    with open(bad, "w", encoding="utf-8") as fh:
        fh.write("00B42279=pelvis\n# the right thigh\n00B4FFFF=upper_leg_right\n")
    r2 = XsensMTReader(FileName=os.path.join(XS, "MT_012005D6_009-001_00B42268.txt"), MappingFile=bad)  # noqa: F821
    m2 = imutest.Messages(r2.GetClientSideObject())
    r2.UpdatePipeline()
    out = servermanager.Fetch(r2)
    chk.check(any((bad + ":3:") in e and "00B4FFFF" in e for e in m2.errors), "error names the mapping line: %s" % m2.errors)
    chk.check(out.GetNumberOfColumns() == 0, "and the output is empty")

# ------------------------------------------------------------------ 6. the README's example
import re  # noqa: E402

with open(os.path.join(imutest.SOURCE_DIR, "README.md"), encoding="utf-8") as fh:
    blocks = [b for b in re.findall(r"```python\n(.*?)```", fh.read(), re.S) if "XsensMTReader" in b]
if chk.check(len(blocks) == 1, "README has the Xsens example"):
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.symlink(imutest.DATA_DIR, os.path.join(tmp, "Data"))
        os.makedirs(os.path.join(tmp, "build", "lib"))
        os.symlink(os.path.dirname(os.path.dirname(imutest.plugin_path())),
                   os.path.join(tmp, "build", "lib", "paraview-plugins"))
        os.chdir(tmp)
        try:
            exec(compile(blocks[0], "README.md Xsens example", "exec"), {})
            for name, first in (("orientations.sto", "DataRate=100.000000"), ("angles.mot", "Coordinates"),
                                ("motion.bvh", "HIERARCHY")):
                with open(os.path.join(tmp, name), encoding="utf-8") as fh:
                    chk.check(fh.readline().strip() == first, "the README example wrote " + name)
        finally:
            os.chdir(here)

chk.done()
