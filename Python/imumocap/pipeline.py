# SPDX-License-Identifier: BSD-3-Clause
"""Pipeline building blocks shared by the main job, the dataset scripts, the
benchmarks and the tests: ``from imumocap import pipeline``.

Runs inside pvpython or pvbatch (paraview.simple). Every function takes and returns
ParaView proxies, so the same lines work in the GUI's Python shell.
"""
import os

from paraview import servermanager
from paraview.simple import (
    ColorBy, CreateView, GetColorTransferFunction, GetDisplayProperties, GetActiveViewOrCreate, Glyph,
    LoadPlugin, Show, Text, Tube, UpdatePipeline)

from . import _build

#: The project's source tree (its Data/) and build tree (the plugin), as the
#: build that made this package knows them; IMU_SOURCE_DIR and IMU_BUILD_DIR
#: point elsewhere.
SOURCE_DIR = os.environ.get("IMU_SOURCE_DIR", _build.SOURCE_DIR)
BUILD_DIR = os.environ.get("IMU_BUILD_DIR", _build.BUILD_DIR)

#: The qmt full-body recording, converted to Motion-BIDS (see Data/README.md).
QMT_MOTION_TSV = os.path.join(
    SOURCE_DIR, "Data", "qmt-full-body", "sub-01", "motion",
    "sub-01_task-fullbody_tracksys-imu_motion.tsv")

#: Lines of the stick figure drawn from the virtual subject's joint centres
#: (the thesis's chain, ch. IV: from the pelvis out to toes, fingers and head).
SKELETON_SEGMENTS = ",".join([
    "pelvis:hip_left", "hip_left:knee_left", "knee_left:ankle_left", "ankle_left:toe_left",
    "pelvis:hip_right", "hip_right:knee_right", "knee_right:ankle_right", "ankle_right:toe_right",
    "pelvis:neck", "neck:head_top",
    "neck:shoulder_left", "shoulder_left:elbow_left", "elbow_left:wrist_left", "wrist_left:finger_left",
    "neck:shoulder_right", "shoulder_right:elbow_right", "elbow_right:wrist_right",
    "wrist_right:finger_right",
])

#: Lines of the optical stick figure (IMUMarkerAngles' Centres: no fingers, no head top).
OPTICAL_SEGMENTS = ",".join([
    "pelvis:hip_left", "hip_left:knee_left", "knee_left:ankle_left", "ankle_left:toe_left",
    "pelvis:hip_right", "hip_right:knee_right", "knee_right:ankle_right", "ankle_right:toe_right",
    "pelvis:neck", "neck:shoulder_left", "shoulder_left:elbow_left", "elbow_left:wrist_left",
    "neck:shoulder_right", "shoulder_right:elbow_right", "elbow_right:wrist_right",
])

#: Output ports of IMUVirtualSubject.
PORT_IMU, PORT_ORIENTATION, PORT_JOINT_ANGLES, PORT_MARKERS, PORT_JOINT_CENTRES = range(5)

TASK_NAMES = {0: "quiet standing", 1: "A: shoulder abduction", 2: "B: elbow flexion", 3: "C: hip flexion"}
TASK_LABELS = {0: "standing", 1: "A", 2: "B", 3: "C"}


def default_plugin_path():
    return os.environ.get("IMU_PLUGIN", os.path.join(
        BUILD_DIR, "lib", "paraview-plugins", "IMUMotionCapture", "IMUMotionCapture.so"))


def load_plugin(ns, path=None):
    """Imports the wrapped VTK classes, then loads the plugin's proxies into `ns`."""
    import imumocap  # noqa: F401  (before any proxy, so client-side objects get their class)
    LoadPlugin(path or default_plugin_path(), remote=False, ns=ns)


def fetch(proxy, port=0):
    """The data object of one output port, on the client."""
    return servermanager.Fetch(proxy, idx=port)


def table_source(ns, table):
    """A pipeline source that holds a vtkTable built on the client (PVTrivialProducer)."""
    producer = ns["PVTrivialProducer"]()
    producer.GetClientSideObject().SetOutput(table)
    return producer


def moved_clock(table, seconds):
    """A deep copy of a contract table with its time column moved by `seconds`: the same
    recording as another system with its own clock would have it."""
    from vtkmodules.vtkCommonDataModel import vtkTable
    out = vtkTable()
    out.DeepCopy(table)
    t = out.GetColumnByName("time")
    for i in range(t.GetNumberOfTuples()):
        t.SetValue(i, t.GetValue(i) + seconds)
    return out


def column(table, name, component=None):
    """A column of a fetched vtkTable as a numpy array (component picks one)."""
    from vtk.util.numpy_support import vtk_to_numpy
    arr = table.GetColumnByName(name)
    if arr is None:
        raise KeyError("table has no column %r" % name)
    values = vtk_to_numpy(arr)
    return values if component is None else values[:, component]


def peak_time(angles_table, joint, component, first_fraction=0.5):
    """Time of the largest |angle| in the first part of the trial (a mid-task pose)."""
    import numpy as np
    t = column(angles_table, "time")
    a = np.abs(column(angles_table, joint + "_JNTANG", component))
    n = max(1, int(len(t) * first_fraction))
    return float(t[int(np.nanargmax(a[:n]))])


#: N-pose reference window of the qmt recording (s): still, after its authors' filter
#: settled and before the right thigh moves at 2.3 s (see Testing/Python/test_skeleton.py).
QMT_REFERENCE_WINDOW = [0.5, 2.25]

#: Phases of the qmt recording (s), read off its signals (the recording has no events
#: file): standing still 0-4, sitting down 8-12, sitting still 14-36 (thigh accelerometers
#: horizontal), standing up 38-42, standing 42-55 (a step at 43-44 s and at 49 s),
#: walking 55-100 (leg gyroscopes 4-6 rad/s). The windows below stay clear of them.
QMT_WALKING = [58.0, 98.0]
QMT_SITTING = [16.0, 34.0]
QMT_STANDING = [45.0, 48.5]


def real_skeleton(ns, motion_tsv, window=QMT_REFERENCE_WINDOW, functional_knee_axis=True, knee_window=None):
    """The whole pipeline on a recorded session without magnetometer:
    MotionBIDSReader -> IMUOrientationFusion (VQF offline, 6D) -> IMUSkeleton
    (N-pose calibration with per-sensor heading, lowest point on the ground, and by
    default the functional knee axis fitted over knee_window, None: the whole trial
    outside the reference window; the qmt shank sensors are worn turned about 115 deg
    around the shank, which the N-pose alone cannot see).
    Returns (reader, fusion, skeleton); skeleton port 0 is the figure, port 1 the angles."""
    reader = ns["MotionBIDSReader"](FileName=motion_tsv)
    fusion = ns["IMUOrientationFusion"](Input=reader)
    fusion.Method = 5            # VQF offline: a recorded trial may use the future too
    fusion.UseMagnetometer = 0   # the recording has none
    skeleton = ns["IMUSkeleton"](Input=fusion)
    skeleton.Mounting = 2        # N-pose calibration, per-sensor heading
    skeleton.ReferenceWindow = list(window)
    skeleton.Root = 1            # lowest point on the ground (thesis, for gait)
    skeleton.FunctionalKneeAxis = 1 if functional_knee_axis else 0
    if knee_window is not None:
        skeleton.KneeAxisWindow = list(knee_window)
    return reader, fusion, skeleton


def white_view(width, height):
    """A render view for pictures: the given size, white background, no orientation axes."""
    view = CreateView("RenderView")
    view.ViewSize = [width, height]
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    return view


def show_segments(figure, view, radius=0.02):
    """Tubes along a skeleton's segments, coloured by segment_id (Rainbow Uniform over the 17
    segments), no scalar bar: the regression pictures' look."""
    tube = Tube(Input=figure, Radius=radius, NumberofSides=12)
    d = Show(tube, view)
    ColorBy(d, ("CELLS", "segment_id"))
    lut = GetColorTransferFunction("segment_id")
    lut.ApplyPreset("Rainbow Uniform", True)
    lut.RescaleTransferFunction(0.0, 16.0)
    d.SetScalarBarVisibility(view, False)
    return tube


def show_figure(figure, view, colour=(0.2, 0.45, 0.8)):
    """Tubes along the lines and spheres at the points of a stick-figure polydata."""
    tube = Tube(Input=figure)
    tube.Radius = 0.022
    tube.NumberofSides = 16
    d = Show(tube, view)
    d.ColorArrayName = ["POINTS", ""]
    d.DiffuseColor = list(colour)
    d.AmbientColor = list(colour)
    joints = Glyph(Input=figure, GlyphType="Sphere")
    joints.ScaleArray = ["POINTS", "No scale array"]
    joints.ScaleFactor = 0.06
    joints.GlyphMode = "All Points"
    dj = Show(joints, view)
    dj.ColorArrayName = ["POINTS", ""]
    dj.DiffuseColor = [0.85, 0.85, 0.9]
    return tube


def show_skeleton(ns, subject, view, colour=(0.2, 0.45, 0.8)):
    """Stick figure (tubes and joint spheres) from the subject's joint-centre port."""
    points = ns["IMUPointsFromTable"](Input=servermanager.OutputPort(subject, PORT_JOINT_CENTRES))
    points.Segments = SKELETON_SEGMENTS
    show_figure(points, view, colour)
    return points


def show_markers(ns, subject, view, colour=(1.0, 0.55, 0.1)):
    """The optical markers as orange spheres."""
    markers = ns["IMUPointsFromTable"](Input=servermanager.OutputPort(subject, PORT_MARKERS))
    d = Show(markers, view)
    d.SetRepresentationType("Points")
    d.ColorArrayName = ["POINTS", ""]
    d.DiffuseColor = list(colour)
    d.AmbientColor = list(colour)
    d.PointSize = 9
    d.RenderPointsAsSpheres = 1
    return markers


#: Colours for chart series, in order (colour-blind safe, Okabe & Ito 2008).
PALETTE = [(0.0, 0.45, 0.70), (0.84, 0.37, 0.0), (0.0, 0.62, 0.45), (0.8, 0.47, 0.65),
           (0.94, 0.89, 0.26), (0.34, 0.71, 0.91), (0.9, 0.62, 0.0), (0.0, 0.0, 0.0)]


def series_colours(series, pair_sides=True):
    """SeriesColor list for a chart: one colour per series; with pair_sides, a
    left/right pair of the same joint (names differing only in _left/_right) share it."""
    out, keys = [], []
    for name in series:
        key = name.replace("_right", "_left") if pair_sides else name
        if key not in keys:
            keys.append(key)
        r, g, b = PALETTE[keys.index(key) % len(PALETTE)]
        out += [name, str(r), str(g), str(b)]
    return out


def style_chart(chart, title_size=20, axis_title_size=17, label_size=15):
    """Readable font sizes for a chart saved at print size."""
    chart.ChartTitleFontSize = title_size
    chart.LeftAxisTitleFontSize = axis_title_size
    chart.BottomAxisTitleFontSize = axis_title_size
    chart.LegendFontSize = label_size


def body_camera(view, skeleton, preset="default", distance=0.0):
    """Sets `view`'s camera to one of the thesis's views relative to the subject's own facing
    (vtkIMUBodyCamera: "front", "back", "left", "right", "top", "default"). `skeleton` is the
    IMUSkeleton proxy (its figure at the view's time, port 0) or a figure vtkPolyData."""
    import imumocap
    figure = skeleton
    if hasattr(skeleton, "GetClientSideObject"):
        skeleton.UpdatePipeline(view.ViewTime)
        figure = skeleton.GetClientSideObject().GetOutputDataObject(0)
    cam = imumocap.vtkIMUBodyCamera()
    cam.SetPreset(preset)
    cam.SetDistance(distance)
    if not cam.Compute(figure):
        raise ValueError("no camera for preset %r" % preset)
    view.CameraFocalPoint = list(cam.GetFocalPoint())
    view.CameraPosition = list(cam.GetPosition())
    view.CameraViewUp = list(cam.GetViewUp())
    view.CameraParallelProjection = 0
    return cam


def front_camera(view, heading_deg=0.0, distance=3.6, height=1.0):
    """The thesis's default model view "E": in front of the subject, slightly to
    its right and above, looking at the trunk (the subject faces North, +y)."""
    import math
    h = math.radians(heading_deg)
    forward = (math.sin(h), math.cos(h))
    right = (math.cos(h), -math.sin(h))
    view.CameraFocalPoint = [0.0, 0.0, height]
    view.CameraPosition = [distance * (forward[0] + 0.45 * right[0]),
                           distance * (forward[1] + 0.45 * right[1]), height + 0.9]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelProjection = 0
    view.ResetCamera(False)
    view.GetActiveCamera().Dolly(1.25)
