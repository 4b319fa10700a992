# SPDX-License-Identifier: BSD-3-Clause
"""imumocap.session, what the IMU Session panel runs (issue 17), in pvpython:

- on the bundled qmt recording (accelerometers and gyroscopes, no magnetometer, recorded):
  calibration without the magnetometer fit, zero-phase Butterworth on ACCEL only, VQF offline
  without the magnetometer, the skeleton; a layout "IMU Session" with a 3D view (figure as
  8 px tubes, joint spheres) and a chart whose visible series are the main joints' primary
  angles (written out by hand); the animation in Sequence mode over the recording's seconds;
- on the virtual subject's sensors (with magnetometers): the magnetometer fit and its use in
  the fusion;
- the calibration text of a sensor: its raw min/max equal numpy's of the fetched raw columns;
  the per-sensor layout has a chart of signal + norm and one of the unit vector per signal;
- the unit-vector Calculator's output has norm 1 (numpy) where the signal is not zero;
- record only refuses a recording; the demo state file builds the same pipeline;
- a table outside the data contract is a clear error, not a pipeline;
- the skeleton's lengths and mapping in use (what the panel's tables show) against Winter's
  fractions written out here."""
import os
import runpy
import tempfile

import imutest

import numpy as np

from paraview.simple import *  # noqa: F401,F403
from paraview import servermanager

imutest.load_plugin(globals())
from imumocap import pipeline as ip, session  # noqa: E402

c = imutest.Checker("test_session")

reader = MotionBIDSReader(FileName=ip.QMT_MOTION_TSV)
s = session.build(reader)
names = [p.GetXMLName() for p in s.stages()]
c.check(names == ["MotionBIDSReader", "IMUCalibration", "IMUButterworthFilter", "IMUOrientationFusion",
                  "IMUSkeleton"], "the standard pipeline on the recording: %s" % names)
c.check(s.calibration.MagnetometerMethod == "None" and s.calibration.GyroscopeBias == "AutoStill",
        "no magnetometer fit without magnetometers, gyroscope bias from the still stretches (%s, %s)"
        % (s.calibration.MagnetometerMethod, s.calibration.GyroscopeBias))
c.check(list(s.filtering.Types) == ["ACCEL"] or s.filtering.Types == "ACCEL",
        "filtering on ACCEL only (%s)" % s.filtering.Types)
c.check(s.filtering.Mode == "ZeroPhase", "a recording is filtered zero-phase (%s)" % s.filtering.Mode)
c.check(s.fusion.Method == "VQFOffline" and s.fusion.UseMagnetometer == 0,
        "VQF offline without the magnetometer (%s, %s)" % (s.fusion.Method, s.fusion.UseMagnetometer))
c.check(s.info["sensors"] and len(s.info["sensors"]) == 16 and not s.info["live"],
        "16 recorded sensors (%s)" % s.info["sensors"])

# The layout: a render view and a chart.
c.check(s.layout.GetViewLocation(s.render_view) >= 0 and s.layout.GetViewLocation(s.chart_view) >= 0,
        "the figure and the chart are in the layout %r" % session.LAYOUT_NAME)
figure = GetDisplayProperties(OutputPort(s.skeleton, 0), s.render_view)
c.check(figure.RenderLinesAsTubes == 1 and abs(figure.LineWidth - 8.0) < 1e-9, "the figure drawn as tubes")
spheres = GetDisplayProperties(s.joints, s.render_view)
c.check(spheres.Visibility == 1 and s.joints.GlyphType.SMProxy.GetXMLName() == "SphereSource",
        "joint spheres shown (%s)" % s.joints.GlyphType.SMProxy.GetXMLName())
angles = GetDisplayProperties(OutputPort(s.skeleton, 1), s.chart_view)
main = sorted("%s_%s_JNTANG_%s" % (joint, side, angle) for side in ("left", "right")
              for joint, angle in (("hip", "flexion"), ("knee", "flexion"), ("ankle", "dorsiflexion"),
                                   ("shoulder", "elevation"), ("elbow", "flexion")))
c.check(sorted(angles.SeriesVisibility) == main, "the chart shows the main primary angles: %s"
        % list(angles.SeriesVisibility))
scene = GetAnimationScene()
raw = servermanager.Fetch(reader)
t = ip.column(raw, "time")
c.check(scene.PlayMode == "Sequence" and abs(scene.StartTime - t[0]) < 1e-9 and abs(scene.EndTime - t[-1]) < 1e-9,
        "the animation spans the recording in seconds (%s %.2f..%.2f)" % (scene.PlayMode, scene.StartTime,
                                                                        scene.EndTime))
cam = s.render_view.CameraPosition
focal = s.render_view.CameraFocalPoint
c.check(cam[2] > focal[2], "the default camera looks at the body from above (%s -> %s)" % (cam, focal))

# The selected sensor's calibration: raw min/max against numpy, the layout, the unit vector.
sensor = "upper_leg_right"
text = session.calibration_summary(s, sensor)
gyro = ip.column(raw, sensor + "_GYRO")
expected = ", ".join("%.3g..%.3g" % (gyro[:, k].min(), gyro[:, k].max()) for k in range(3))
c.check(expected in text, "raw gyroscope min/max of %s as numpy has them (%s) in:\n%s" % (sensor, expected, text))
c.check("offset:" in text and "MAGN" not in text, "the gyroscope offset is reported, no magnetometer")
layout = session.sensor_views(s, sensor, "calibration")
views = [v for v in GetViews() if layout.GetViewLocation(v) >= 0]
charts = [v for v in views if v.GetXMLName() == "XYChartView"]
c.check(len(charts) == 4 and len(views) == 5, "two charts per signal (GYRO, ACCEL) and the text: %d, %d"
        % (len(charts), len(views)))
unit = FindSource("%s_ACCEL unit vector (calibration)" % sensor)
u = ip.column(servermanager.Fetch(unit), sensor + "_ACCEL_unit")
norms = np.linalg.norm(u, axis=1)
c.check(np.allclose(norms, 1.0, atol=1e-9), "the unit vector has norm 1 (%.3g..%.3g)" % (norms.min(), norms.max()))
for stage in ("raw", "filtered"):
    c.check(session.sensor_views(s, sensor, stage) is not None, "the %s layout of %s" % (stage, sensor))
try:
    session.sensor_views(s, "no_such_sensor", "raw")
    c.check(False, "an unknown sensor is an error")
except ValueError as e:
    c.check("upper_leg_right" in str(e), "an unknown sensor names the session's sensors: %s" % str(e)[:80])
try:
    session.record_only(reader)
    c.check(False, "record only refuses a recording")
except ValueError as e:
    c.check("live source" in str(e), "record only is for a live source: %s" % e)

# With magnetometers (the virtual subject's sensors): the magnetometer is calibrated and used.
subject = IMUVirtualSubject(Task=1, Repetitions=1)
v = session.build(OutputPort(subject, 0), layout_name="IMU Session (virtual)", port=0)
c.check(v.calibration.MagnetometerMethod == "Ellipsoid" and v.fusion.UseMagnetometer == 1,
        "with magnetometers: ellipsoid fit and the fusion uses them (%s, %s)"
        % (v.calibration.MagnetometerMethod, v.fusion.UseMagnetometer))
c.check(list(v.filtering.Types) == ["ACCEL", "MAGN"] or v.filtering.Types == "ACCEL MAGN",
        "ACCEL and MAGN filtered (%s)" % v.filtering.Types)

# Outside the data contract: a clear error.
table = PVTrivialProducer()
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402
from vtkmodules.vtkCommonCore import vtkDoubleArray  # noqa: E402
tab = vtkTable()
col = vtkDoubleArray()
col.SetName("time")
col.InsertNextValue(0.0)
tab.AddColumn(col)
table.GetClientSideObject().SetOutput(tab)
try:
    session.build(table)
    c.check(False, "a table without sensors is refused")
except ValueError as e:
    c.check("data contract" in str(e), "a table without sensors: %s" % e)

# The measures and mapping in use, which the panel's body and sensor tables show: a given length
# as given, a 0 as Winter's fraction of the height (shank 0.246 H, Fig. 4.1, written out here).
body = IMUSkeleton(Input=OutputPort(subject, 1), Mounting=0, BodyHeight=1.8, ThighLength=0.43,
                   Mapping="thigh_left=upper_leg_right")
fd = servermanager.Fetch(body, idx=1).GetFieldData()
used = dict((n, fd.GetArray(n).GetValue(0)) for n in ("ThighLengthUsed", "ShankLengthUsed", "BodyHeightUsed"))
c.check(abs(used["ThighLengthUsed"] - 0.43) < 1e-12 and abs(used["ShankLengthUsed"] - 0.246 * 1.8) < 1e-12
        and abs(used["BodyHeightUsed"] - 1.8) < 1e-12, "lengths in use: %s" % used)
# A subject file (the body table's first row) replaces the properties: its height, and its
# shank over the typed 0 (the rest from its height: thigh 0.245 H, Fig. 4.1).
subject_json = os.path.join(tempfile.mkdtemp(), "subject.json")
with open(subject_json, "w") as fh:
    fh.write('{"height": 1.82, "shank": 0.44}\n')
from_file = IMUSkeleton(Input=OutputPort(subject, 1), Mounting=0, BodyHeight=1.8, SubjectFile=subject_json)
ffd = servermanager.Fetch(from_file, idx=1).GetFieldData()
used_file = dict((n, ffd.GetArray(n).GetValue(0)) for n in ("ShankLengthUsed", "BodyHeightUsed", "ThighLengthUsed"))
c.check(abs(used_file["ShankLengthUsed"] - 0.44) < 1e-12 and abs(used_file["BodyHeightUsed"] - 1.82) < 1e-12
        and abs(used_file["ThighLengthUsed"] - 0.245 * 1.82) < 1e-12,
        "the subject file's measures in use: %s" % used_file)
entries = fd.GetAbstractArray("MappingUsed").GetValue(0).split(",")
c.check("thigh_left=upper_leg_right" in entries and "pelvis=pelvis" in entries and
        not any(e.startswith("head=") for e in entries), "the mapping in use: %s" % entries)

# The camera toolbar's action (imumocap.gui.camera_active) on the active 3D view: the front
# camera sits in front of the subject, the back one behind it, both level with its centre.
from imumocap import gui  # noqa: E402
SetActiveView(s.render_view)
s.render_view.ViewTime = 2.0
pos = {}
for preset in ("front", "back"):
    gui.camera_active(preset)
    pos[preset] = np.asarray(s.render_view.CameraPosition) - np.asarray(s.render_view.CameraFocalPoint)
c.check(np.dot(pos["front"], pos["back"]) < -0.9 * np.linalg.norm(pos["front"]) * np.linalg.norm(pos["back"]),
        "front and back cameras face each other across the body (%s, %s)" % (pos["front"], pos["back"]))

# The panel's "Calibration trial": the session's calibration computed from another recording
# of the same sensors (IMUCalibration's second input), then from its own again.
SetActiveSource(s.skeleton)
trial = MotionBIDSReader(registrationName="calibration trial", FileName=ip.QMT_MOTION_TSV)
c.check("calibration trial" in gui.calibration_trials(), "the trial is offered: %s" % gui.calibration_trials())
SetActiveSource(s.skeleton)
gui.set_calibration_trial_active("calibration trial")
c.check(s.calibration.Calibration is not None and s.calibration.Calibration.SMProxy == trial.SMProxy,
        "the calibration takes its trial from the chosen recording")
s.calibration.UpdatePipeline()
c.check(s.calibration.GetDataInformation().GetNumberOfRows() == 10000, "and still corrects the session")
gui.set_calibration_trial_active("")
c.check(s.calibration.Calibration is None, "back to the session's own recording")

# One view per source: ParaView's preferred view of each port (what Apply opens).
ctrl = servermanager.vtkSMParaViewPipelineControllerWithRendering()
subject_views = [ctrl.GetPreferredViewType(subject.SMProxy, port) for port in range(5)]
skeleton_views = [ctrl.GetPreferredViewType(s.skeleton.SMProxy, port) for port in range(3)]
c.check(subject_views == ["None", "None", "XYChartView", "None", "None"],
        "Apply on the virtual subject opens one chart (its joint angles): %s" % subject_views)
c.check(skeleton_views[1:] == ["None", "None"] and skeleton_views[0] != "None",
        "Apply on the skeleton opens its figure only: %s" % skeleton_views)

# Live: record only (no model, the station records), and the calibration's warnings said once
# per kind for the session, not at every tick.
import time  # noqa: E402
record_dir = tempfile.mkdtemp(prefix="imu-record-only-")
try:
    session.record_only(IMUBaseStation(Driver=0, Streaming=0))
    c.check(False, "record only without a Recording Directory is refused")
except ValueError as e:
    c.check("Recording Directory" in str(e), "record only needs a directory: %s" % e)
station = IMUBaseStation(Driver=0, Rate=60.0, SimulatedTask=1, WindowLength=2.0, Streaming=1,
                         RecordingDirectory=record_dir)
rec = session.record_only(station)
rep = GetDisplayProperties(station, rec.chart_view)
c.check(rec.skeleton is None and rec.fusion is None and len(rep.SeriesVisibility) == 16 and
        all(n.endswith("_ACCEL_Magnitude") for n in rep.SeriesVisibility),
        "record only: no model, one acceleration norm per sensor (%d series)" % len(rep.SeriesVisibility))
live = session.build(station, layout_name="IMU Session (live)")
c.check(live.info["live"] and live.fusion.Method == "VQF" and live.filtering.Mode == "Causal",
        "live: causal filtering and online VQF (%s, %s)" % (live.fusion.Method, live.filtering.Mode))
messages = imutest.Messages(live.calibration.GetClientSideObject())
obj = station.GetClientSideObject()
ticks = 0
t_end = time.time() + 4.0
while time.time() < t_end:
    time.sleep(0.05)
    if not obj.GetNeedsUpdate():
        continue
    station.MarkModified(station)
    live.calibration.UpdatePipeline()
    ticks += 1
kinds = len(messages.warnings)
# The still start left the 2 s window long ago: the bias found there is kept for the session.
fields = servermanager.Fetch(live.calibration).GetFieldData()
methods = dict((p, fields.GetAbstractArray(p + "_GYRO_METHOD").GetValue(0)) for p in ("upper_arm_left", "pelvis"))
c.check(all(m == "AutoStill" for m in methods.values()),
        "after 4 s of a 2 s window every gyroscope keeps the bias of the still start: %s" % methods)
c.check(ticks >= 10 and kinds <= 4, "%d live ticks gave %d calibration warnings (each kind once): %s"
        % (ticks, kinds, [w[:80] for w in messages.warnings]))
station.Streaming = 0
station.UpdatePipeline()
recorded = obj.GetRecordingFile()
c.check(bool(recorded) and os.path.isfile(recorded) and recorded.startswith(record_dir),
        "the station recorded the session to %s" % recorded)

# Sensor axes on the figure against the simulator's true sensor orientations: the skeleton on
# the virtual subject's true orientations (N-pose mounting from the still start), mid-task; the
# figure's sensor_axis_x/y/z of a segment must be the columns of the true sensor-to-earth
# rotation of the sensor mapped to it (the subject faces North, the figure's frame is the earth's).
truth = IMUSkeleton(Input=OutputPort(subject, 1), Mounting=1)
t_mid = 2.0
truth.UpdatePipeline(t_mid)
fig = truth.GetClientSideObject().GetOutputDataObject(0)
orient = servermanager.Fetch(subject, idx=1)
times = ip.column(orient, "time")
row = int(np.argmin(np.abs(times - t_mid)))
worst = 0.0
checked = 0
segment_names = fig.GetCellData().GetAbstractArray("segment_name")
for seg, point in (("thigh_left", "upper_leg_left"), ("upper_arm_right", "upper_arm_right"), ("pelvis", "pelvis")):
    cell = [i for i in range(segment_names.GetNumberOfValues()) if segment_names.GetValue(i) == seg][0]
    w, x, y, z = ip.column(orient, point + "_ORNT")[row]
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    for k, axis in enumerate("xyz"):
        got = np.asarray(fig.GetCellData().GetArray("sensor_axis_" + axis).GetTuple3(cell))
        worst = max(worst, np.degrees(np.arccos(np.clip(np.dot(got, R[:, k]), -1.0, 1.0))))
    checked += 1
print("sensor axes against the truth: worst %.3f deg over %d segments" % (worst, checked))
c.check(checked == 3 and worst < 2.0, "the figure's sensor axes follow the true sensors (worst %.3f deg)" % worst)
axes = session.sensor_axes(s)
c.check(len(axes) == 3 and all(GetDisplayProperties(a, s.render_view).Visibility for a in axes),
        "sensor axes glyphs shown on the session's figure")
session.sensor_axes(s, False)
c.check(not any(GetDisplayProperties(a, s.render_view).Visibility for a in axes), "and hidden again")

# A sensor carrying several segments (the sternum: thorax and both scapulae) is named once in a
# warning: the skeleton straight on the recording's own filter quaternions, which drift in the
# still start, warns once per drifting sensor.
direct = IMUSkeleton(Input=reader)
heard = imutest.Messages(direct.GetClientSideObject())
direct.UpdatePipeline()
sternum = [w for w in heard.warnings if "sensor 'sternum': its orientation turns" in w]
c.check(len(sternum) == 1, "the sternum's drift is said once, not per segment it carries (%d)" % len(sternum))

# The demo state file builds the same pipeline.
demo = runpy.run_path(os.path.join(ip.SOURCE_DIR, "Data", "demo-recording.py"))["demo"]
c.check([p.GetXMLName() for p in demo.stages()] == names and demo.settings == s.settings,
        "Data/demo-recording.py builds the panel's pipeline")

# A session saved as a .pvsm state and loaded again in a new ParaView session (nothing of it in
# session.SESSIONS): the panel's actions find its stages, figure views and sensor axes again.
ResetSession()
session.SESSIONS.clear()
first = MotionBIDSReader(registrationName="session", FileName=ip.QMT_MOTION_TSV)
saved = session.build(first)
session.sensor_axes(saved)
MotionBIDSReader(registrationName="another trial", FileName=ip.QMT_MOTION_TSV)
state = os.path.join(tempfile.mkdtemp(), "session.pvsm")
SaveState(state)
ResetSession()
session.SESSIONS.clear()
LoadState(state)
SetActiveSource(FindSource("Skeleton"))
got, root = gui._active_session()
c.check(got is not None and [p.GetXMLName() for p in got.stages()] == names and root.SMProxy == FindSource("session").SMProxy,
        "a reloaded state's pipeline is found again: %s" % ([p.GetXMLName() for p in got.stages()] if got else None))
c.check(got is not None and got.render_view is not None and got.chart_view is not None and got.joints is not None
        and len(got.axes or []) == 3, "with its figure view, chart, joint spheres and the three sensor axes glyphs")
gui.sensor_axes_active(False)
c.check(got is not None and not any(GetDisplayProperties(a, got.render_view).Visibility for a in got.axes),
        "Sensor axes off hides the reloaded axes")
gui.set_calibration_trial_active("another trial")
c.check(got.calibration.Calibration is not None and got.calibration.Calibration.SMProxy == FindSource("another trial").SMProxy,
        "Calibration trial sets the reloaded calibration's trial")
gui.sensor_view_active("pelvis", "calibration")
c.check(len(GetLayouts()) >= 2, "the Calibration views of the reloaded session open")
c.done()
