"""IMUMarkerAngles' Plug-in-Gait sets against Vicon's own Plug-in-Gait (pvpython).

For each C3D file that holds Vicon's Plug-in-Gait outputs beside its markers (LHipAngles,
LKneeAngles, LAnkleAngles, ..., the joint centres LFEP/LFEO/LTIO, ...): C3D Reader ->
IMU Marker Angles (PlugInGaitLower, Davis hip; the subject measures from the file's
PROCESSING group when there, else the fallbacks the notes name) and, per joint and
component, the RMSE and Pearson r against Vicon's angle (Plug-in-Gait's second component,
adduction / varus / inversion, is the negative of ISB abduction / eversion), and the mean
distance of the joint centres from Vicon's.

    IMU_BUILD_DIR=build PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a pvpython \\
        Benchmarks/bench_plugingait.py Data/c3d-samples/sourcedata/sample09/PlugInC3D.c3d [more.c3d]
"""
import os
import sys

import numpy as np

from imumocap import pipeline as ip
from paraview.simple import *  # noqa: F401,F403


def main(files):
    ns = globals()
    ip.load_plugin(ns)
    print("command: IMU_BUILD_DIR=%s PYTHONPATH=%s xvfb-run -a pvpython %s" % (
        os.environ.get("IMU_BUILD_DIR", ""), os.environ.get("PYTHONPATH", ""), " ".join(sys.argv)))
    for path in files:
        reader = C3DReader(FileName=path)
        markers = ip.fetch(reader, 0)
        angles = IMUMarkerAngles(Input=reader, MarkerSet="PlugInGaitLower", HipRegression="Davis")
        got, centres = ip.fetch(angles, 0), ip.fetch(angles, 1)
        notes = got.GetFieldData().GetAbstractArray("MarkerAnglesNotes")
        print("\n%s" % os.path.basename(path))
        print("  notes: %s" % (notes.GetValue(0) if notes else "(none)"))
        for side, s in (("left", "L"), ("right", "R")):
            for joint, vicon in (("hip", "HipAngles"), ("knee", "KneeAngles"), ("ankle", "AnkleAngles")):
                name = None
                for candidate in (s + vicon + "_POS", s + vicon + "V_POS"):
                    if markers.GetColumnByName(candidate) is not None:
                        name = candidate
                if name is None:
                    print("  %s %s: no Vicon angles in the file" % (side, joint))
                    continue
                a = np.asarray(ip.column(got, "%s_%s_JNTANG" % (joint, side)), dtype=float)
                b = 1000.0 * np.asarray(ip.column(markers, name), dtype=float)  # deg stored as mm
                b[:, 1] = -b[:, 1]
                parts = []
                for k in range(3):
                    ok = np.isfinite(a[:, k]) & np.isfinite(b[:, k])
                    if ok.sum() < 10:
                        parts.append("n/a")
                        continue
                    rmse = float(np.sqrt(np.mean((a[ok, k] - b[ok, k]) ** 2)))
                    r = float(np.corrcoef(a[ok, k], b[ok, k])[0, 1])
                    parts.append("%.2f deg r %.4f" % (rmse, r))
                print("  %-5s %-5s flexion %s | ab/adduction %s | rotation %s" % (side, joint, *parts))
            for joint, vicon in (("hip", "FEP"), ("knee", "FEO"), ("ankle", "TIO")):
                if markers.GetColumnByName(s + vicon + "_POS") is None:
                    continue
                d = np.linalg.norm(np.asarray(ip.column(centres, "%s_%s_POS" % (joint, side)), dtype=float)
                                   - np.asarray(ip.column(markers, s + vicon + "_POS"), dtype=float), axis=1)
                d = d[np.isfinite(d)]
                print("  %-5s %-5s centre %.1f mm from Vicon's (%d frames)" % (side, joint, 1000 * d.mean(), len(d)))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
