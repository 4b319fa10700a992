# SPDX-License-Identifier: BSD-3-Clause
"""IMU against optical motion capture from two recordings, written as figures (pvbatch).

  pvbatch Scripts/validation_plots.py IMU OPTICAL OUTDIR [--sync Claps|CrossCorrelation|Manual|HardwareTrigger]
          [--offset S] [--thesis]

IMU: a Motion-BIDS *_motion.tsv of the IMUs (ACCEL, GYRO[, MAGN]); it goes through the default
pipeline (IMUOrientationFusion -> IMUSkeleton). OPTICAL: a C3D, a TRC or a Motion-BIDS marker
recording of the thesis's 30 markers (IMUGapFill -> IMUMarkerAngles). IMUOpticalComparison
aligns them (claps by default; --thesis: mean matching and the 1 Hz post-filter) and this
writes, into OUTDIR:
  figure6.png        IMU and optical angle over time per joint (the thesis's Figure 6 layout:
                     shoulder elevation, elbow and knee flexion, left and right);
  bland_altman.png   per angle, the difference against the mean of the two systems for every
                     sample (dots), with its bias (black) and 95 % limits of agreement (LoA,
                     orange dashed);
  metrics.csv        the Metrics port (per joint and component: RMSE, RMSE offset removed,
                     Pearson r, ranges of motion, mean offset, Bland-Altman, lag).
Charts are ParaView's XY chart views rendered offscreen.
"""
import argparse
import csv
import os
import sys

from imumocap import pipeline as ip  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: F401,F403,E402

#: The thesis's Figure 6 angles: (joint, component, label).
ANGLES = [("shoulder_left", 1, "shoulder elev. left"), ("shoulder_right", 1, "shoulder elev. right"),
          ("elbow_left", 0, "elbow flexion left"), ("elbow_right", 0, "elbow flexion right"),
          ("knee_left", 0, "knee flexion left"), ("knee_right", 0, "knee flexion right")]


def optical_reader(ns, path):
    low = path.lower()
    if low.endswith(".c3d"):
        return ns["C3DReader"](FileName=path)
    if low.endswith(".trc"):
        return ns["TRCReader"](FileName=path)
    return ns["MotionBIDSReader"](FileName=path)


def build(ns, imu_path, optical_path, sync="Claps", offset=0.0, thesis=False):
    """The comparison proxy of the two recordings."""
    imu = ns["MotionBIDSReader"](FileName=imu_path)
    skeleton = ns["IMUSkeleton"](Input=ns["IMUOrientationFusion"](Input=imu))
    markers = optical_reader(ns, optical_path)
    angles = ns["IMUMarkerAngles"](Input=ns["IMUGapFill"](Input=servermanager.OutputPort(markers, 0),
                                                          Clusters="asis_left asis_right psis_left psis_right"))
    return ns["IMUOpticalComparison"](Input=servermanager.OutputPort(skeleton, 1), Optical=servermanager.OutputPort(angles, 0),
                                      Synchronization=sync, ManualOffset=offset,
                                      MeanMatching=1 if thesis else 0, IMULowPass=1.0 if thesis else 0.0)


def present(table, joint, comp):
    name = joint + "_imu_JNTANG"
    a = table.GetColumnByName(name)
    return a is not None and a.GetNumberOfComponents() > comp


def grid(ns, views, path, size):
    """The views in a two-column grid, saved as one picture."""
    layout = ns["CreateLayout"]("validation")
    rows = (len(views) + 1) // 2
    cell, row_cells = 0, []
    for r in range(rows - 1):
        layout.SplitVertical(cell, 1.0 / (rows - r))
        row_cells.append(2 * cell + 1)
        cell = 2 * cell + 2
    row_cells.append(cell)
    slots = []
    for rc in row_cells:
        layout.SplitHorizontal(rc, 0.5)
        slots += [2 * rc + 1, 2 * rc + 2]
    for view, slot in zip(views, slots):
        layout.AssignView(slot, view)
    ns["SaveScreenshot"](path, layout, ImageResolution=list(size))


def component_name(aligned, joint, comp):
    return aligned.GetColumnByName(joint + "_imu_JNTANG").GetComponentName(comp) or str(comp)


def figure6(ns, comparison, path, size=(1200, 900)):
    """One chart per angle present, IMU against optical over time (the thesis's Figure 6)."""
    aligned = ip.fetch(comparison, 1)
    views = []
    for joint, comp, label in [a for a in ANGLES if present(aligned, a[0], a[1])]:
        view = ns["CreateView"]("XYChartView")
        view.ChartTitle = label
        view.LeftAxisTitle = "deg"
        view.BottomAxisTitle = "time (s)"
        d = ns["Show"](servermanager.OutputPort(comparison, 1), view)
        d.UseIndexForXAxis = 0
        d.XArrayName = "time"
        cn = component_name(aligned, joint, comp)
        series = ["%s_imu_JNTANG_%s" % (joint, cn), "%s_optical_JNTANG_%s" % (joint, cn)]
        d.SeriesVisibility = series
        d.SeriesColor = ip.series_colours(series, pair_sides=False)
        d.SeriesLabel = [series[0], "IMU", series[1], "optical"]
        ip.style_chart(view, title_size=14, axis_title_size=12, label_size=11)
        views.append(view)
    grid(ns, views, path, size)
    return len(views)


def bland_altman(ns, comparison, path, size=(1200, 900)):
    """Per angle: the difference (IMU - optical) against the mean of the two for every sample,
    with the bias and 95 % limits of agreement of the Metrics port as lines."""
    from vtkmodules.vtkCommonCore import vtkDoubleArray
    from vtkmodules.vtkCommonDataModel import vtkTable
    aligned = ip.fetch(comparison, 1)
    metrics = ip.fetch(comparison, 0)
    limits = {}
    for i in range(metrics.GetNumberOfRows()):
        key = (metrics.GetColumnByName("joint").GetValue(i), metrics.GetColumnByName("component_index").GetValue(i))
        limits[key] = tuple(metrics.GetColumnByName(c).GetValue(i)
                            for c in ("bland_altman_bias", "bland_altman_lower", "bland_altman_upper"))
    views, shown = [], 0
    for joint, comp, label in [a for a in ANGLES if present(aligned, a[0], a[1])]:
        if (joint, comp) not in limits:
            continue
        a = aligned.GetColumnByName(joint + "_imu_JNTANG")
        b = aligned.GetColumnByName(joint + "_optical_JNTANG")
        pts = []
        for i in range(aligned.GetNumberOfRows()):
            x, y = a.GetComponent(i, comp), b.GetComponent(i, comp)
            if x == x and y == y:
                pts.append((0.5 * (x + y), x - y))
        pts.sort()  # by the mean, so the limit lines run straight
        bias, lo, hi = limits[(joint, comp)]
        t = vtkTable()
        cols = [vtkDoubleArray() for _ in range(5)]
        for c, n in zip(cols, ("mean", "difference", "bias", "lower limit", "upper limit")):
            c.SetName(n)
            t.AddColumn(c)
        for m, d in pts:
            for c, v in zip(cols, (m, d, bias, lo, hi)):
                c.InsertNextValue(v)
        view = ns["CreateView"]("XYChartView")
        view.ChartTitle = "%s: bias %.1f, LoA %.1f .. %.1f" % (label, bias, lo, hi)
        view.ShowLegend = 0  # dots: samples; black: the bias; orange dashed: the limits
        view.LeftAxisTitle = "IMU - optical (deg)"
        view.BottomAxisTitle = "mean of the two (deg)"
        d = ns["Show"](ip.table_source(ns, t), view)
        d.UseIndexForXAxis = 0
        d.XArrayName = "mean"
        d.SeriesVisibility = ["difference", "bias", "lower limit", "upper limit"]
        d.SeriesColor = ["difference", "0.0", "0.45", "0.70", "bias", "0.2", "0.2", "0.2",
                         "lower limit", "0.84", "0.37", "0.0", "upper limit", "0.84", "0.37", "0.0"]
        d.SeriesLineStyle = ["difference", "0", "bias", "1", "lower limit", "2", "upper limit", "2"]
        d.SeriesMarkerStyle = ["difference", "4"]
        d.SeriesMarkerSize = ["difference", "3"]
        ip.style_chart(view, title_size=12, axis_title_size=12, label_size=10)
        views.append(view)
        shown += len(pts)
    grid(ns, views, path, size)
    return len(views), shown


def write_metrics(comparison, path):
    m = ip.fetch(comparison, 0)
    names = [m.GetColumnName(i) for i in range(m.GetNumberOfColumns())]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for r in range(m.GetNumberOfRows()):
            w.writerow([m.GetColumn(i).GetValue(r) for i in range(len(names))])
    return m.GetNumberOfRows()


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("imu")
    p.add_argument("optical")
    p.add_argument("outdir")
    p.add_argument("--sync", default="Claps")
    p.add_argument("--offset", type=float, default=0.0)
    p.add_argument("--thesis", action="store_true")
    a = p.parse_args(argv)
    ns = globals()
    ip.load_plugin(ns)
    os.makedirs(a.outdir, exist_ok=True)
    cmp = build(ns, a.imu, a.optical, a.sync, a.offset, a.thesis)
    rows = write_metrics(cmp, os.path.join(a.outdir, "metrics.csv"))
    n = figure6(ns, cmp, os.path.join(a.outdir, "figure6.png"))
    nb, samples = bland_altman(ns, cmp, os.path.join(a.outdir, "bland_altman.png"))
    lag = ip.fetch(cmp, 0).GetFieldData().GetArray("ComparisonLag").GetValue(0)
    print("%d metric rows, %d angle charts, %d Bland-Altman charts over %d samples; lag %.4f s"
          % (rows, n, nb, samples, lag))
    close_views(ns)
    return 0


def close_views(ns):
    """Layouts and views removed before pvbatch exits (left to the interpreter's exit they
    end in an X GLXBadContext error on this ParaView, seen here)."""
    for layout in list(ns["GetLayouts"]().values()):
        ns["RemoveLayout"](layout)
    for view in list(ns["GetViews"]()):
        ns["Delete"](view)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
