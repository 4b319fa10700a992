"""IMU Marker Angles with Plug-in-Gait (pvpython), against Vicon's own Plug-in-Gait.

C3D.ORG's Vicon Workstation trial (Data/c3d-samples/sample09/PlugInC3D.c3d) holds the
Plug-in-Gait lower-body markers and, beside them, the joint centres and angles Vicon's
Plug-in-Gait computed (LKneeAngles, LFEO, ...). C3D Reader -> IMU Marker Angles
(PlugInGaitLower, Davis hip) must follow Vicon's hip and knee flexion (r > 0.999, RMSE
< 4 deg: the subject's knee and ankle widths and leg length are not in the file, so typical
values and the markers' leg length are used, and the notes say so) and its knee centres
within 25 mm. A mapping file renames the set's markers: the same markers under a subject
prefix with a mapping file give the same angles; a mapping file line that is not
'name=label' is an error naming the file and line.
"""
import os
import tempfile

import numpy as np

import imutest
from imutest import Checker

imutest.load_plugin(globals())

from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: F401,F403,E402
from imumocap import pipeline as ip  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402

c = Checker("test_marker_angles_plugingait")
c3dfile = os.path.join(imutest.SOURCE_DIR, "Data", "c3d-samples", "sourcedata", "sample09", "PlugInC3D.c3d")
reader = C3DReader(FileName=c3dfile)
markers = ip.fetch(reader, 0)
angles = IMUMarkerAngles(Input=reader, MarkerSet="PlugInGaitLower", HipRegression="Davis")
got = ip.fetch(angles, 0)
centres = ip.fetch(angles, 1)
c.check(got.GetNumberOfRows() == markers.GetNumberOfRows(), "one angle row per frame (%d)" % got.GetNumberOfRows())
for side, s in (("left", "L"), ("right", "R")):
    for joint, vicon in (("hip", "HipAngles"), ("knee", "KneeAngles")):
        a = np.asarray(ip.column(got, "%s_%s_JNTANG" % (joint, side), 0), dtype=float)
        # Vicon stores angles as points in degrees; the reader scales points mm -> m
        b = 1000.0 * np.asarray(ip.column(markers, s + vicon + "_POS", 0), dtype=float)
        ok = np.isfinite(a) & np.isfinite(b)
        rmse = float(np.sqrt(np.mean((a[ok] - b[ok]) ** 2)))
        r = float(np.corrcoef(a[ok], b[ok])[0, 1])
        c.check(ok.sum() > 100 and r > 0.999 and rmse < 4.0,
                "%s %s flexion vs Vicon's Plug-in-Gait: RMSE %.2f deg, r %.5f (%d frames)" % (side, joint, rmse, r, ok.sum()))
    k = np.asarray(ip.column(centres, "knee_%s_POS" % side), dtype=float)
    v = np.asarray(ip.column(markers, s + "FEO_POS"), dtype=float)
    d = np.linalg.norm(k - v, axis=1)
    d = d[np.isfinite(d)]
    c.check(len(d) > 100 and d.mean() < 0.025, "%s knee centre %.1f mm from Vicon's" % (side, 1000 * d.mean()))
notes = got.GetFieldData().GetAbstractArray("MarkerAnglesNotes")
text = notes.GetValue(0) if notes is not None else ""
c.check("knee width not given" in text and "leg length not given" in text and "SACR" in text,
        "the notes say what was assumed: %s" % text[:160])

# Plug-in-Gait full body on a Qualisys recording (QTM, walking): every frame gives angles, and
# they are a walk's (knee flexion from near 0 to 55-85 deg, hip flexion within -25..55 deg).
qtm = os.path.join(imutest.SOURCE_DIR, "Data", "c3d-samples", "sourcedata", "qualisys", "Gait - CGM2 1.c3d")
full = ip.fetch(IMUMarkerAngles(Input=C3DReader(FileName=qtm), MarkerSet="PlugInGaitFull", HipRegression="Davis"), 0)
for joint, lo, hi in (("knee_left", (-10, 15), (55, 85)), ("knee_right", (-10, 15), (55, 85)),
                      ("hip_left", (-25, 5), (25, 55)), ("hip_right", (-25, 5), (25, 55))):
    v = np.asarray(ip.column(full, joint + "_JNTANG", 0), dtype=float)
    c.check(np.isfinite(v).all() and lo[0] < v.min() < lo[1] and hi[0] < v.max() < hi[1],
            "Qualisys walk, %s flexion %.1f .. %.1f deg" % (joint, np.nanmin(v), np.nanmax(v)))
for joint in ("elbow_left", "elbow_right", "shoulder_left", "shoulder_right", "trunk"):
    v = np.asarray(ip.column(full, joint + "_JNTANG"), dtype=float)
    c.check(np.isfinite(v).all(), "Qualisys walk, full body: %s in every frame" % joint)

# The same markers under a subject prefix, with a mapping file.
prefixed = vtkTable()
for i in range(markers.GetNumberOfColumns()):
    col = markers.GetColumn(i)
    name = col.GetName()
    copy = col.NewInstance()
    copy.DeepCopy(col)
    copy.SetName("Subject1:" + name if name.endswith("_POS") else name)
    prefixed.AddColumn(copy)
prefixed.GetFieldData().ShallowCopy(markers.GetFieldData())
tmp = tempfile.mkdtemp()
mapfile = os.path.join(tmp, "subject1.txt")
with open(mapfile, "w") as f:
    f.write("# Plug-in-Gait names -> this lab's labels\n")
    for m in ("LASI", "RASI", "SACR", "LTHI", "RTHI", "LKNE", "RKNE", "LTIB", "RTIB",
              "LANK", "RANK", "LHEE", "RHEE", "LTOE", "RTOE"):
        f.write("%s=Subject1:%s\n" % (m, m))
src = ip.table_source(globals(), prefixed)
mapped = ip.fetch(IMUMarkerAngles(Input=src, MarkerSet="PlugInGaitLower", HipRegression="Davis", MappingFile=mapfile), 0)
same = all(np.array_equal(np.asarray(ip.column(mapped, n), dtype=float), np.asarray(ip.column(got, n), dtype=float), equal_nan=True)
           for n in ("knee_left_JNTANG", "hip_right_JNTANG", "ankle_left_JNTANG"))
c.check(same, "a mapping file to prefixed labels gives the same angles")
badfile = os.path.join(tmp, "bad.txt")
with open(badfile, "w") as f:
    f.write("LASI=Subject1:LASI\nRASI Subject1:RASI\n")
bad = IMUMarkerAngles(Input=src, MarkerSet="PlugInGaitLower", MappingFile=badfile)
msgs = imutest.Messages(bad.GetClientSideObject())
bad.UpdatePipeline()
c.check(any("bad.txt:2" in e for e in msgs.errors), "a bad mapping line is named: %s" % (msgs.errors[:1],))
c.done()
