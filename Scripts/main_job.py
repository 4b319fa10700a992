"""The main job (README command 1), run by Scripts/main.sh in pvbatch.

Reads the bundled real 16-IMU recording (Data/qmt-full-body, Motion-BIDS) with the
plugin's reader, simulates the thesis's task A with the virtual subject, and writes
into the output folder:
  imumocap_overview.png   the recording's signals, the virtual subject's skeleton and
                          markers mid-task, and its ground-truth joint angles
  qmt_skeleton.png        the real recording through the whole pipeline (orientation
                          fusion, N-pose calibration, functional knee axis, chain from
                          the pelvis): the skeleton while walking and the knee and hip
                          angles
  qmt-full-body/...       the recording as a Motion-BIDS dataset, its joint angles (type
                          JNTANG) under derivatives/imumocap/ (a BIDS derivative)
  virtual-subject/        the simulated session as a Motion-BIDS dataset (IMU and
                          optical tracking systems) plus its ground truth
  qmt_summary.tsv         per sensor of the real recording: duration, rates and ranges
"""
import argparse
import os
import sys

from imumocap import pipeline as ip  # noqa: E402
from paraview import servermanager  # noqa: E402
from paraview.simple import (  # noqa: E402
    AssignViewToLayout, CreateLayout, CreateView, Plane, SaveScreenshot, Show, Text)


def write_subject_dataset(ns, subject, root, task_label):
    """Writes the subject's IMU and optical tracking systems (raw) and its ground truth
    (derivatives) as one Motion-BIDS dataset; returns the written _motion.tsv paths."""
    base = "sub-01_task-%s" % task_label
    raw = os.path.join(root, "sub-01", "motion")
    truth = os.path.join(root, "derivatives", "groundtruth", "sub-01", "motion")
    targets = [
        (ip.PORT_IMU, os.path.join(raw, base + "_tracksys-imu_motion.tsv")),
        (ip.PORT_MARKERS, os.path.join(raw, base + "_tracksys-optical_motion.tsv")),
        (ip.PORT_ORIENTATION, os.path.join(truth, base + "_tracksys-imu_desc-orientation_motion.tsv")),
        (ip.PORT_JOINT_ANGLES, os.path.join(truth, base + "_tracksys-imu_desc-jointangles_motion.tsv")),
        (ip.PORT_JOINT_CENTRES, os.path.join(truth, base + "_tracksys-imu_desc-jointcentres_motion.tsv")),
    ]
    written = []
    for port, path in targets:
        writer = ns["MotionBIDSWriter"](Input=servermanager.OutputPort(subject, port), FileName=path)
        writer.UpdatePipeline()
        written.append(path)
    return written


def qmt_summary(table, path):
    """A small per-sensor table a person can read: what the recording holds."""
    import numpy as np
    t = ip.column(table, "time")
    rows = ["tracked_point\tsamples\tduration_s\tmax_gyro_rad_s\tmean_accel_norm_m_s2"]
    names = sorted({table.GetColumnName(i)[:-len("_GYRO")] for i in range(table.GetNumberOfColumns())
                    if table.GetColumnName(i).endswith("_GYRO")})
    for name in names:
        g = np.linalg.norm(ip.column(table, name + "_GYRO"), axis=1)
        a = np.linalg.norm(ip.column(table, name + "_ACCEL"), axis=1)
        rows.append("%s\t%d\t%.2f\t%.3f\t%.3f" % (name, len(t), t[-1] - t[0], np.nanmax(g), np.nanmean(a)))
    with open(path, "w") as f:
        f.write("\n".join(rows) + "\n")
    return names


def build_overview(ns, qmt_path, task=1, size=(1800, 1000)):
    """Builds the overview layout; returns (layout, subject, reader, pose_time)."""
    reader = ns["MotionBIDSReader"](FileName=qmt_path)
    subject = ns["IMUVirtualSubject"]()
    subject.Task = task
    subject.UpdatePipeline()
    angles = ip.fetch(subject, ip.PORT_JOINT_ANGLES)
    pose_time = ip.peak_time(angles, "shoulder_left", 1) if task == 1 else \
        ip.peak_time(angles, "elbow_left" if task == 2 else "knee_right", 0)

    layout = CreateLayout("IMU Motion Capture")
    render = CreateView("RenderView")
    render.OrientationAxesVisibility = 1
    render.Background = [1.0, 1.0, 1.0]
    render.UseColorPaletteForBackground = 0
    render.ViewSize = [int(size[0] * 0.42), size[1]]
    AssignViewToLayout(view=render, layout=layout, hint=0)
    ip.show_skeleton(ns, subject, render)
    ip.show_markers(ns, subject, render)
    title = Text(Text="Virtual subject, task %s\nt = %.2f s (IMU 60 Hz, markers 100 Hz)"
                 % (ip.TASK_NAMES[task], pose_time))
    td = Show(title, render)
    td.FontSize = 20
    td.Color = [0.1, 0.1, 0.1]
    td.WindowLocation = "Upper Left Corner"
    floor = Plane(Origin=[-0.6, -0.5, 0.0], Point1=[0.6, -0.5, 0.0], Point2=[-0.6, 0.5, 0.0])
    fd = Show(floor, render)
    fd.DiffuseColor = [0.82, 0.82, 0.8]
    fd.AmbientColor = [0.82, 0.82, 0.8]
    render.ViewTime = pose_time
    ip.front_camera(render)

    layout.SplitHorizontal(0, 0.42)
    signals = CreateView("XYChartView")
    signals.ChartTitle = "Real recording (qmt full body, 16 IMUs, 100 Hz): gyroscope norm"
    signals.LeftAxisTitle = "angular rate (rad/s)"
    signals.BottomAxisTitle = "time (s)"
    signals.LegendLocation = "TopLeft"
    layout.AssignView(2, signals)
    sd = Show(reader, signals)
    sd.UseIndexForXAxis = 0
    sd.XArrayName = "time"
    series = ["upper_leg_left_GYRO_Magnitude", "lower_leg_left_GYRO_Magnitude",
              "upper_arm_left_GYRO_Magnitude", "pelvis_GYRO_Magnitude"]
    sd.SeriesVisibility = series
    sd.SeriesColor = ip.series_colours(series)

    layout.SplitVertical(2, 0.5)
    joint = CreateView("XYChartView")
    joint.ChartTitle = "Virtual subject, task %s: ground-truth joint angles" % ip.TASK_NAMES[task]
    joint.LeftAxisTitle = "angle (deg)"
    joint.BottomAxisTitle = "time (s)"
    joint.LegendLocation = "TopRight"
    layout.AssignView(6, joint)
    jd = Show(servermanager.OutputPort(subject, ip.PORT_JOINT_ANGLES), joint)
    jd.UseIndexForXAxis = 0
    jd.XArrayName = "time"
    jseries = ["shoulder_left_JNTANG_elevation", "shoulder_right_JNTANG_elevation",
               "elbow_left_JNTANG_flexion", "elbow_right_JNTANG_flexion"]
    jd.SeriesVisibility = jseries
    jd.SeriesColor = ip.series_colours(jseries)
    # left and right coincide in the simulated bilateral task: dash the right side
    jd.SeriesLineStyle = [jseries[1], "2", jseries[3], "2"]
    jd.SeriesLineThickness = [name for s in jseries for name in (s, "2")]
    for chart in (signals, joint):
        ip.style_chart(chart)
    return layout, subject, reader, pose_time, (signals, joint, render)


def build_real_skeleton(ns, qmt_path, pose_time=70.0):
    """The real recording's skeleton and joint angles; returns (layout, skeleton)."""
    # The default path: every stage at its defaults (the calibration finds each sensor's
    # place from the still start and the movements), feet on the ground for gait.
    reader = ns["MotionBIDSReader"](FileName=qmt_path)
    fusion = ns["IMUOrientationFusion"](Input=reader)
    skeleton = ns["IMUSkeleton"](Input=fusion, Root=1)
    layout = CreateLayout("Real recording")
    render = CreateView("RenderView")
    render.OrientationAxesVisibility = 1
    render.Background = [1.0, 1.0, 1.0]
    render.UseColorPaletteForBackground = 0
    AssignViewToLayout(view=render, layout=layout, hint=0)
    ip.show_figure(skeleton, render)
    title = Text(Text="Real recording (qmt full body, 16 IMUs, no magnetometer)\n"
                      "default path: VQF offline -> calibration for any placement\n"
                      "-> chain from the pelvis, t = %.1f s" % pose_time)
    td = Show(title, render)
    td.FontSize = 18
    td.Color = [0.1, 0.1, 0.1]
    td.WindowLocation = "Upper Left Corner"
    render.ViewTime = pose_time
    skeleton.UpdatePipeline(pose_time)
    report = ip.fetch(skeleton, 1).GetFieldData()
    for name in ("KneeAxisLeft", "KneeAxisRight"):
        arr = report.GetAbstractArray(name)
        if arr is not None:
            print(arr.GetValue(0))
    bounds = ip.fetch(skeleton).GetBounds()
    centre = [(bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2, (bounds[4] + bounds[5]) / 2]
    render.CameraFocalPoint = centre
    render.CameraPosition = [centre[0] + 2.6, centre[1] - 2.6, centre[2] + 0.9]
    render.CameraViewUp = [0.0, 0.0, 1.0]
    render.ResetCamera(False)

    layout.SplitHorizontal(0, 0.42)
    chart = CreateView("XYChartView")
    chart.ChartTitle = "Real recording: joint angles (ISB, degrees)"
    chart.LeftAxisTitle = "angle (deg)"
    chart.BottomAxisTitle = "time (s)"
    chart.LegendLocation = "TopLeft"
    ip.style_chart(chart)
    layout.AssignView(2, chart)
    cd = Show(servermanager.OutputPort(skeleton, 1), chart)
    cd.UseIndexForXAxis = 0
    cd.XArrayName = "time"
    series = ["knee_left_JNTANG_flexion", "knee_right_JNTANG_flexion",
              "hip_left_JNTANG_flexion", "hip_right_JNTANG_flexion"]
    cd.SeriesVisibility = series
    cd.SeriesColor = ip.series_colours(series)
    cd.SeriesLineStyle = [series[1], "2", series[3], "2"]
    return layout, skeleton


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--output", default=os.path.join(ip.SOURCE_DIR, "output"))
    parser.add_argument("--plugin", default=None)
    parser.add_argument("--data", default=ip.QMT_MOTION_TSV)
    args = parser.parse_args()
    os.makedirs(args.output, exist_ok=True)

    ns = globals()
    ip.load_plugin(ns, args.plugin)
    layout, subject, reader, pose_time, views = build_overview(ns, args.data)
    reader.UpdatePipeline()
    table = ip.fetch(reader)
    names = qmt_summary(table, os.path.join(args.output, "qmt_summary.tsv"))
    print("read %s: %d samples of %d tracked points" % (args.data, table.GetNumberOfRows(), len(names)))

    png = os.path.join(args.output, "imumocap_overview.png")
    SaveScreenshot(png, layout, ImageResolution=[1800, 1000], FontScaling="Do not scale fonts")
    written = write_subject_dataset(ns, subject, os.path.join(args.output, "virtual-subject"), "A")

    real_layout, skeleton = build_real_skeleton(ns, args.data)
    real_png = os.path.join(args.output, "qmt_skeleton.png")
    SaveScreenshot(real_png, real_layout, ImageResolution=[1800, 900], FontScaling="Do not scale fonts")
    # The real recording as a BIDS dataset with its joint angles as a derivative (BIDS keeps
    # computed data under derivatives/<pipeline>/, a dataset of its own).
    qmt_root = os.path.join(args.output, "qmt-full-body")
    ns["MotionBIDSWriter"](Input=reader, FileName=os.path.join(
        qmt_root, "sub-01", "motion", "sub-01_task-fullbody_tracksys-imu_motion.tsv")).UpdatePipeline()
    angles_tsv = os.path.join(qmt_root, "derivatives", "imumocap", "sub-01", "motion",
                              "sub-01_task-fullbody_tracksys-imu_desc-jointangles_motion.tsv")
    ns["MotionBIDSWriter"](Input=servermanager.OutputPort(skeleton, 1), FileName=angles_tsv).UpdatePipeline()
    print("wrote picture:", png)
    print("wrote picture of the real recording's skeleton and joint angles:", real_png)
    print("wrote the real recording's joint angles (Motion-BIDS, JNTANG):", angles_tsv)
    print("wrote per-sensor summary of the real recording:", os.path.join(args.output, "qmt_summary.tsv"))
    print("wrote virtual-subject dataset (Motion-BIDS):")
    for path in written:
        print("   ", path)


if __name__ == "__main__":
    main()
