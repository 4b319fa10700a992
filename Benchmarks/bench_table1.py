# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark (not a test): the thesis's Table 1 end to end on the virtual subject, both
systems through their own pipelines and clocks.

For tasks A (shoulder abduction), B (elbow flexion), C (hip flexion; knee reported) of one
RandomSeed, with the default sensor errors, 2 mm marker noise... as the subject's defaults:

  IMU (60 Hz): IMUVirtualSubject port 0 -> IMUCalibration (its Task 4 trial) ->
               IMUButterworthFilter -> IMUOrientationFusion -> IMUSkeleton (defaults)
  optical (100 Hz, MarkerGapRate 0.2 gaps/s/marker of 0.1 s): IMUVirtualSubject port 3
               (the thesis's 30 markers), its clock moved by a random 1-10 s ->
               IMUGapFill (pelvis cluster) -> IMUMarkerAngles (Thesis30)
  IMUOpticalComparison (claps; the thesis's options: mean matching, IMU 1 Hz 4th-order
               zero-phase post-filter) -> the Table-1 rows

and prints the thesis's layout (left / right shoulder elevation, elbow flexion, knee
flexion; RMSE and r) beside the thesis's values, the lag the claps found against the truth,
and, with --plot DIR, a Figure-6-style plot (IMU and optical angle over time per joint) as
PNG, drawn by ParaView's line chart offscreen.

Run:
  PYTHONPATH=<build>/lib/python3/dist-packages IMU_BUILD_DIR=<build> \\
    xvfb-run -a pvpython Benchmarks/bench_table1.py [seed] [--plot DIR]
"""
import os
import random
import sys

from imumocap import pipeline as ip  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: F401,F403,E402

ARGS = [a for a in sys.argv[1:]]
PLOT = None
if "--plot" in ARGS:
    PLOT = ARGS[ARGS.index("--plot") + 1]
    del ARGS[ARGS.index("--plot"):ARGS.index("--plot") + 2]
SEED = int(ARGS[0]) if ARGS else 2017

#: The thesis's Table 1 (IMU vs optical): (RMSE deg, r).
THESIS = {
    ("shoulder", "left"): (2.56, 1.00), ("shoulder", "right"): (10.73, 0.95),
    ("elbow", "left"): (8.55, 0.99), ("elbow", "right"): (9.00, 0.99),
    ("knee", "left"): (5.58, 0.99), ("knee", "right"): (5.93, 0.99),
}
TASKS = [(1, "A", "shoulder", 1, "elevation"), (2, "B", "elbow", 0, "flexion"), (3, "C", "knee", 0, "flexion")]


def main():
    ns = globals()
    ip.load_plugin(ns)
    rng = random.Random(SEED)
    env = "PYTHONPATH=%s IMU_BUILD_DIR=%s " % (os.environ.get("PYTHONPATH", ""), os.environ.get("IMU_BUILD_DIR", ""))
    print("command:", env + "xvfb-run -a pvpython " + " ".join(sys.argv))
    rows = []
    for task, letter, joint, comp, cname in TASKS:
        opts = dict(RandomSeed=SEED, MarkerGapRate=0.2, MarkerGapMeanLength=0.1)
        subject = IMUVirtualSubject(Task=task, **opts)
        calib = IMUVirtualSubject(Task=4, RandomSeed=SEED)
        cal = IMUCalibration(Input=servermanager.OutputPort(subject, ip.PORT_IMU),
                             Calibration=servermanager.OutputPort(calib, ip.PORT_IMU))
        skeleton = IMUSkeleton(Input=IMUOrientationFusion(Input=IMUButterworthFilter(Input=cal)))
        lag = rng.uniform(1.0, 10.0)
        producer = ip.table_source(ns, ip.moved_clock(ip.fetch(subject, ip.PORT_MARKERS), lag))
        filled = IMUGapFill(Input=producer, Clusters="asis_left asis_right psis_left psis_right")
        angles = IMUMarkerAngles(Input=filled)
        raw = IMUOpticalComparison(Input=servermanager.OutputPort(skeleton, 1), Optical=servermanager.OutputPort(angles, 0))
        cmp = IMUOpticalComparison(Input=servermanager.OutputPort(skeleton, 1), Optical=servermanager.OutputPort(angles, 0),
                                   MeanMatching=1, IMULowPass=1.0)
        m, mr = ip.fetch(cmp, 0), ip.fetch(raw, 0)
        found = m.GetFieldData().GetArray("ComparisonLag").GetValue(0)
        for i in range(m.GetNumberOfRows()):
            j = m.GetColumnByName("joint").GetValue(i)
            if m.GetColumnByName("component_index").GetValue(i) != comp:
                continue
            for side in ("left", "right"):
                if j == "%s_%s" % (joint, side):
                    rows.append((letter, joint, side, cname, m.GetColumnByName("rmse").GetValue(i),
                                 m.GetColumnByName("pearson_r").GetValue(i),
                                 mr.GetColumnByName("rmse").GetValue(i), mr.GetColumnByName("rmse_offset_removed").GetValue(i),
                                 mr.GetColumnByName("pearson_r").GetValue(i), found, lag))
        if PLOT and task == 3:
            os.makedirs(PLOT, exist_ok=True)
            view = CreateView("XYChartView")
            view.ViewSize = [1100, 450]
            view.LeftAxisTitle = "knee flexion (deg)"
            view.BottomAxisTitle = "optical time (s)"
            view.ChartTitle = "Task C, seed %d: IMU (blue) and optical (orange) knee flexion, clocks aligned by the claps" % SEED
            d = Show(servermanager.OutputPort(cmp, 1), view)
            d.UseIndexForXAxis = 0
            d.XArrayName = "time"
            series = ["knee_left_imu_JNTANG_flexion", "knee_left_optical_JNTANG_flexion",
                      "knee_right_imu_JNTANG_flexion", "knee_right_optical_JNTANG_flexion"]
            d.SeriesVisibility = series
            d.SeriesColor = ip.series_colours(series, pair_sides=False)
            d.SeriesLineStyle = [series[2], "2", series[3], "2"]
            view.ChartTitle = "Task C (seed %d): knee flexion, IMU and optical, aligned by the claps" % SEED
            view.LegendLocation = "TopLeft"
            ip.style_chart(view)
            Render(view)
            SaveScreenshot(os.path.join(PLOT, "table1_knee.png"), view, ImageResolution=[1100, 450])
    print()
    print("Table 1 layout (IMU vs optical, both through their pipelines; the thesis's options: mean matching, "
          "IMU 1 Hz 4th-order zero-phase post-filter)")
    print("raw: no options (RMSE, RMSE with the mean offset removed, r)")
    print("%-4s %-9s %-6s %-10s | %8s %7s | %6s %6s %7s | %8s %7s | %9s %9s" % (
        "task", "joint", "side", "angle", "RMSE", "r", "raw", "raw-o", "raw r", "thesis", "th. r", "lag found", "lag true"))
    for letter, joint, side, cname, rmse, r, rr, ro, rp, found, lag in rows:
        tr, tp = THESIS[(joint, side)]
        print("%-4s %-9s %-6s %-10s | %8.2f %7.3f | %6.2f %6.2f %7.3f | %8.2f %7.2f | %9.4f %9.4f" % (
            letter, joint, side, cname, rmse, r, rr, ro, rp, tr, tp, found, lag))


if __name__ == "__main__":
    main()
