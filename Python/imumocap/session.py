# SPDX-License-Identifier: BSD-3-Clause
"""The IMU Session: the standard pipeline for a recording or a live source in one call.

What the plugin's "IMU Session" dock panel runs (Plugin/Qt/pqIMUSessionPanel), and the same
lines in pvpython or the GUI's Python shell::

    from imumocap import session
    s = session.build(reader)          # calibration -> Butterworth -> fusion -> skeleton
    session.camera(s, "front")         # the thesis's views, relative to the body's facing
    session.sensor_views(s, "pelvis", "raw")

`build` looks at what the source delivers (its arrays, live or recorded) and picks the
recommended settings:

- IMUCalibration when there is a gyroscope or a magnetometer: gyroscope bias from the still
  stretches, the magnetometer ellipsoid fit only where there are magnetometers (live: only
  after the calibration rotation, set_calibration);
- IMUButterworthFilter on ACCEL and MAGN: zero-phase for a recording, causal live;
- IMUOrientationFusion: VQF offline for a recording (it may use the future), VQF live; the
  magnetometer only where the input has one (live: once calibrated); skipped when the input already has orientations
  (ORNT) and no gyroscope;
- IMUSkeleton with its defaults: the functional N-pose calibration, its still reference
  window detected (the first still second; without one it falls back to the thesis mounting
  and says so).

The result is a layout "IMU Session": the figure as tubes with joint spheres in a 3D view seen
from the subject's front-right (the thesis's default view), beside a line chart of the main
joints' primary angles; the animation steps through the recording at 25 frames per second and its
time field takes a time in seconds.
"""
from paraview import servermanager
from paraview import simple

#: Motion-BIDS types of the data contract.
SIGNAL_TYPES = ("ACCEL", "GYRO", "MAGN", "ORNT", "POS")
#: Sources that stream (their pipeline is live: causal filtering, online fusion).
LIVE_SOURCES = ("IMUBaseStation",)
#: The thesis's camera presets (vtkIMUBodyCamera), in the toolbar's order.
CAMERA_PRESETS = ("default", "front", "back", "left", "right", "top")
#: The layout the session builds.
LAYOUT_NAME = "IMU Session"
#: Joint spheres' diameter (m) and the figure's tube width (px).
JOINT_SPHERE = 0.06
TUBE_WIDTH = 8.0
#: Animation frames per second of a recording (Sequence mode).
PLAYBACK_FPS = 25


#: The sessions built in this ParaView session, by their source's proxy (a later build on the
#: same source replaces it): the GUI panel's buttons find a session built from a script or a
#: state file too.
SESSIONS = {}


#: The standard pipeline's stages after the source, in order: (Session attribute, proxy).
STAGES = (("calibration", "IMUCalibration"), ("filtering", "IMUButterworthFilter"),
          ("fusion", "IMUOrientationFusion"), ("skeleton", "IMUSkeleton"))


class Session(object):
    """The proxies of one built session (None where a stage was not needed)."""

    def __init__(self, source):
        self.source = source
        self.calibration = None
        self.filtering = None
        self.fusion = None
        self.skeleton = None
        self.joints = None
        self.axes = None
        self.layout = None
        self.render_view = None
        self.chart_view = None
        self.info = None
        self.settings = {}

    def stages(self):
        return [p for p in (self.source, self.calibration, self.filtering, self.fusion, self.skeleton)
                if p is not None]


def _constructor(name):
    """A proxy constructor from paraview.simple (the plugin's proxies once it is loaded)."""
    ctor = getattr(simple, name, None)
    if ctor is None:
        # Loaded with LoadPlugin(ns=globals()) (pipeline.load_plugin): paraview.simple's own
        # constructors are refreshed from the proxy definitions (no plugin is loaded again).
        simple.LoadPlugins()
        ctor = getattr(simple, name, None)
    if ctor is None:
        raise RuntimeError("%s is not available: load the IMUMotionCapture plugin first" % name)
    return ctor


def _xml_name(proxy):
    return proxy.GetXMLName() if hasattr(proxy, "GetXMLName") else proxy.SMProxy.GetXMLName()


def describe(source, port=0, wait=5.0):
    """What a source delivers, from ParaView's data information (no data is copied):
    {"live", "sensors" (point names in column order), "types" (point -> set of types),
    "has" (type -> number of points), "rows", "time_range"}. Updates the source; a live source
    is given up to `wait` s for its first samples (as the GUI's live timer would)."""
    import time
    live = _xml_name(source) in LIVE_SOURCES
    source.UpdatePipeline()
    deadline = time.time() + wait
    while live and source.GetDataInformation(port).GetNumberOfRows() == 0 and time.time() < deadline:
        time.sleep(0.05)
        if source.GetClientSideObject().GetNeedsUpdate():
            source.MarkModified(source)
            source.UpdatePipeline()
    info = source.GetDataInformation(port)
    rows = info.GetRowDataInformation()
    sensors, types = [], {}
    for i in range(rows.GetNumberOfArrays()):
        name = rows.GetArrayInformation(i).GetName()
        point, _, kind = name.rpartition("_")
        if not point or kind not in SIGNAL_TYPES:
            continue
        if point not in types:
            sensors.append(point)
            types[point] = set()
        types[point].add(kind)
    has = dict((t, sum(1 for p in sensors if t in types[p])) for t in SIGNAL_TYPES)
    time = rows.GetArrayInformation("time")
    return {"live": live, "sensors": sensors, "types": types, "has": has,
            "rows": info.GetNumberOfRows(),
            "time_range": tuple(time.GetComponentRange(0)) if time is not None else (0.0, 0.0)}


def recommend(info):
    """The recommended stages and settings for a source's description (see the module text);
    a dict of stage name -> {property: value}, a stage absent when it is not needed."""
    has, live = info["has"], info["live"]
    if not info["sensors"]:
        raise ValueError("the source has no <point>_ACCEL/GYRO/MAGN/ORNT columns (the data contract)")
    out = {}
    # Live, the magnetometers are fitted and used only after the thesis's calibration rotation
    # ("Mag Calib", set_calibration): a live window of ordinary movement covers too little of
    # the sphere for the fit, and uncorrected magnetometers turn the heading while the online
    # filter converges (the reference pose then looks as if the subject moved).
    magnetometer = has["MAGN"] > 0 and not live
    if has["GYRO"] or has["MAGN"]:
        out["IMUCalibration"] = {"GyroscopeBias": 1 if has["GYRO"] else 0,
                                 "MagnetometerMethod": 2 if magnetometer else 0}
    if has["ACCEL"] or has["MAGN"]:
        types = [t for t in ("ACCEL", "MAGN") if has[t]]
        out["IMUButterworthFilter"] = {"Types": " ".join(types), "Mode": 0 if live else 1}
    if has["GYRO"] and has["ACCEL"]:
        out["IMUOrientationFusion"] = {"Method": 4 if live else 5, "UseMagnetometer": 1 if magnetometer else 0}
    elif not has["ORNT"]:
        raise ValueError("the source has neither orientations (ORNT) nor gyroscopes with accelerometers")
    out["IMUSkeleton"] = {}
    return out


def _apply(proxy, settings):
    for key, value in settings.items():
        setattr(proxy, key, value)


def build(source, layout_name=LAYOUT_NAME, port=0):
    """Builds the standard pipeline on `source` (a reader, a live source or any table of the
    data contract) and shows it in a new layout; returns the Session."""
    s = Session(source)
    s.info = describe(source, port)
    s.settings = recommend(s.info)
    upstream = servermanager.OutputPort(source, port) if port else source
    for attr, name in STAGES:
        if name not in s.settings:
            continue
        stage = _constructor(name)(registrationName=name.replace("IMU", "", 1), Input=upstream)
        _apply(stage, s.settings[name])
        setattr(s, attr, stage)
        upstream = stage
    show(s, layout_name)
    SESSIONS[source.SMProxy] = s
    return s


def _consumers(proxy):
    """The pipeline proxies fed by `proxy` (any of its ports), as paraview.simple proxies."""
    sm = proxy.SMProxy if hasattr(proxy, "SMProxy") else proxy
    found = []
    for i in range(sm.GetNumberOfConsumers()):
        consumer = sm.GetConsumerProxy(i)
        if consumer.GetXMLGroup() == "sources" or consumer.GetXMLGroup() == "filters":
            py = servermanager._getPyProxy(consumer)
            if py is not None and all(py.SMProxy != f.SMProxy for f in found):
                found.append(py)
    return found


def _visible_inputs(view):
    """(server-manager proxy, output port) of each visible representation in `view`."""
    for rep in view.Representations:
        inp = getattr(rep, "Input", None)
        if inp is not None and rep.Visibility:
            yield (inp.SMProxy if hasattr(inp, "SMProxy") else inp), (inp.Port if hasattr(inp, "Port") else 0)


def _shown_in(proxy, port, view_type):
    """The first view of `view_type` in which `proxy`'s output `port` is visible, or None."""
    for view in simple.GetViews():
        if view.GetXMLName() == view_type and (proxy.SMProxy, port) in _visible_inputs(view):
            return view
    return None


def adopt(source):
    """The Session of a standard pipeline that already exists below `source` (made by the panel
    or a script in an earlier ParaView session and reloaded from a .pvsm state, or built by
    hand): its calibration, filtering, fusion and skeleton stages found downstream in that
    order (a stage may be missing), the figure's joints and sensor axes glyphs, and the views
    showing the figure and the joint angles. Registered in SESSIONS; None (and not registered)
    when no stage is found below `source`."""
    s = Session(source)
    upstream = source
    for attr, name in STAGES:
        stage = next((c for c in _consumers(upstream) if _xml_name(c) == name), None)
        if stage is not None:
            setattr(s, attr, stage)
            upstream = stage
    if s.skeleton is not None:
        below = _consumers(s.skeleton)
        s.joints = next((c for c in below if _xml_name(c) == "Glyph"), None)
        sites = [g for c in below if _xml_name(c) == "CellCenters"
                 for t in _consumers(c) if _xml_name(t) == "Threshold" for g in _consumers(t)
                 if _xml_name(g) == "Glyph"]
        if len(sites) == 3:
            s.axes = sorted(sites, key=lambda g: str(g.OrientationArray[1]))
        s.render_view = _shown_in(s.skeleton, 0, "RenderView")
        s.chart_view = _shown_in(s.skeleton, 1, "XYChartView")
    if len(s.stages()) == 1:
        return None
    s.info = describe(source)
    SESSIONS[source.SMProxy] = s
    return s


def show(s, layout_name=LAYOUT_NAME):
    """The session's layout: the figure in a 3D view (tubes, joint spheres, the default camera)
    beside a chart of the main joints' primary angles."""
    from . import pipeline
    layout = simple.CreateLayout(layout_name)
    view = simple.CreateView("RenderView")
    layout.SplitHorizontal(0, 0.55)
    simple.AssignViewToLayout(view=view, layout=layout, hint=1)
    chart = simple.CreateView("XYChartView")
    simple.AssignViewToLayout(view=chart, layout=layout, hint=2)
    s.layout, s.render_view, s.chart_view = layout, view, chart

    figure = simple.Show(servermanager.OutputPort(s.skeleton, 0), view)
    figure.RenderLinesAsTubes = 1
    figure.LineWidth = TUBE_WIDTH
    figure.ColorArrayName = ["POINTS", ""]
    figure.AmbientColor = figure.DiffuseColor = [0.2, 0.45, 0.8]
    s.joints = simple.Glyph(registrationName="Joints", Input=servermanager.OutputPort(s.skeleton, 0),
                            GlyphType="Sphere")
    s.joints.ScaleArray = ["POINTS", "No scale array"]
    s.joints.ScaleFactor = JOINT_SPHERE
    s.joints.GlyphMode = "All Points"
    spheres = simple.Show(s.joints, view)
    spheres.ColorArrayName = ["POINTS", ""]
    spheres.AmbientColor = spheres.DiffuseColor = [0.85, 0.85, 0.9]

    angles = simple.Show(servermanager.OutputPort(s.skeleton, 1), chart)
    main_angles(angles)
    chart.ChartTitle = "Joint angles"
    chart.LeftAxisTitle = "angle (deg)"
    chart.BottomAxisTitle = "time (s)"

    if not s.info["live"]:
        # A recording plays as recorded and its time field takes seconds (not a step list).
        scene = simple.GetAnimationScene()
        scene.UpdateAnimationUsingDataTimeSteps()
        t0, t1 = s.info["time_range"]
        if t1 > t0:
            # Sequence mode: the time field takes seconds; PLAYBACK_FPS frames per second of the
            # recording (ParaView 5.11's "Real Time" mode is deprecated and asks about it).
            scene.PlayMode = "Sequence"
            scene.StartTime, scene.EndTime = t0, t1
            scene.NumberOfFrames = int(round((t1 - t0) * PLAYBACK_FPS)) + 1
        scene.AnimationTime = t0
        view.ViewTime = chart.ViewTime = t0
    simple.SetActiveView(view)
    simple.SetActiveSource(s.skeleton)
    simple.Render(view)  # a first render resets the camera; the body's view is set after it
    try:
        camera(s, "default")
    except ValueError:
        # No figure yet (a live session waits for its still reference window): the thesis's
        # view for a subject facing North until the camera toolbar is used.
        pipeline.front_camera(view)
        simple.Render(view)
    return s


#: Sensor axes glyphs: arrow length (m) and colours of x, y, z (red, green, blue).
AXIS_LENGTH = 0.12
AXIS_COLOURS = {"x": (0.85, 0.15, 0.15), "y": (0.15, 0.7, 0.2), "z": (0.15, 0.3, 0.9)}


def sensor_axes(s, visible=True):
    """Shows (or hides) each sensor's axes on the figure: three arrows (x red, y green, z blue)
    at the centre of the segment carrying it, along the sensor's axes as the calibration placed
    it on the segment (IMUSkeleton's sensor_axis_x/y/z cell arrays). Made on first use, then
    only shown or hidden; returns the three Glyph proxies."""
    if s.render_view is None:
        raise ValueError("the session's figure is not shown in a 3D view (show it first)")
    if not s.axes:
        centres = simple.CellCenters(registrationName="Sensor sites",
                                     Input=servermanager.OutputPort(s.skeleton, 0))
        centres.VertexCells = 1
        # Segments without a sensor of their own (has_sensor 0) get no arrows.
        sites = simple.Threshold(registrationName="Segments with a sensor", Input=centres)
        sites.Scalars = ["POINTS", "has_sensor"]
        sites.LowerThreshold, sites.UpperThreshold = 1, 1
        s.axes = []
        for axis in ("x", "y", "z"):
            # The panel (pqIMUSessionPanel::refresh) knows the axes by these names.
            glyph = simple.Glyph(registrationName="Sensor %s axes" % axis, Input=sites, GlyphType="Arrow")
            glyph.OrientationArray = ["POINTS", "sensor_axis_" + axis]
            glyph.ScaleArray = ["POINTS", "No scale array"]
            glyph.ScaleFactor = AXIS_LENGTH
            glyph.GlyphMode = "All Points"
            s.axes.append(glyph)
    for axis, glyph in zip(("x", "y", "z"), s.axes):
        rep = simple.Show(glyph, s.render_view) if visible else simple.GetDisplayProperties(glyph, s.render_view)
        if visible:
            rep.ColorArrayName = ["POINTS", ""]
            rep.AmbientColor = rep.DiffuseColor = list(AXIS_COLOURS[axis])
        else:
            simple.Hide(glyph, s.render_view)
    simple.Render(s.render_view)
    return s.axes


def main_angles(chart_representation):
    """Shows only the main joints' primary angles (vtkIMUSkeleton::IsMainPrimaryAngle: hip,
    knee and elbow flexion, ankle dorsiflexion, shoulder elevation, both sides) of a chart
    representation of a joint-angle table, left and right of a joint in one colour; returns
    the series shown."""
    import imumocap
    from . import pipeline
    prop = chart_representation.GetProperty("SeriesVisibility")
    names = list(prop.Available) if hasattr(prop, "Available") else []
    shown = []
    for name in names:
        joint, sep, component = name.partition("_JNTANG_")
        if sep and imumocap.vtkIMUSkeleton.IsMainPrimaryAngle(joint, component):
            shown.append(name)
    chart_representation.SeriesVisibility = shown
    chart_representation.SeriesLabel = [x for n in shown for x in (n, n.replace("_JNTANG_", " "))]
    chart_representation.SeriesColor = pipeline.series_colours(shown)
    chart_representation.SeriesLineStyle = [x for n in shown for x in (n, "2" if "_left" in n else "1")]
    return shown


def camera(s, preset="default"):
    """Points the session's 3D view (or a given render view when `s` is one) at the subject
    from one of CAMERA_PRESETS, relative to the subject's own facing."""
    from . import pipeline
    view = s.render_view if isinstance(s, Session) else s
    skeleton = s.skeleton if isinstance(s, Session) else _skeleton_in(view)
    if skeleton is None:
        raise ValueError("no IMUSkeleton is shown in the view")
    skeleton.UpdatePipeline(view.ViewTime)
    if skeleton.GetDataInformation(0).GetNumberOfPoints() == 0:
        raise ValueError("the figure has no points yet (a live session waits for its still reference window)")
    pipeline.body_camera(view, skeleton, preset)
    view.ResetCamera(False)  # the same direction, fitted to the view's size and aspect
    simple.Render(view)


def _skeleton_in(view):
    """The IMUSkeleton whose figure is shown in `view`, or None."""
    for proxy, _ in _visible_inputs(view):
        if proxy.GetXMLName() == "IMUSkeleton":
            return servermanager._getPyProxy(proxy)
    return None


#: The thesis's three tabs for a selected sensor.
SENSOR_STAGES = ("raw", "filtered", "calibration")
#: Signals drawn per sensor, in the thesis's order (gyroscope, accelerometer, magnetometer).
SENSOR_SIGNALS = ("GYRO", "ACCEL", "MAGN")
UNITS = {"GYRO": "rad/s", "ACCEL": "m/s^2", "MAGN": "field units"}


def _split_columns(layout, cell, n):
    """Splits a layout cell into n equal columns; returns their cell indices."""
    cells = []
    for k in range(n - 1):
        layout.SplitHorizontal(cell, 1.0 / (n - k))
        cells.append(2 * cell + 1)
        cell = 2 * cell + 2
    return cells + [cell]


def _stage_output(s, stage):
    if stage == "raw":
        return s.source
    if stage == "filtered":
        return s.filtering or s.calibration or s.source
    if stage == "calibration":
        if s.calibration is None:
            raise ValueError("the session has no calibration stage (no gyroscope or magnetometer)")
        return s.calibration
    raise ValueError("stage must be one of %s, not %r" % (", ".join(SENSOR_STAGES), stage))


def sensor_views(s, sensor, stage="raw"):
    """The thesis's per-sensor tab as a layout "IMU <sensor> <stage>": for each of the sensor's
    gyroscope, accelerometer and magnetometer, a chart of the signal's components with its norm
    and, below, a chart of its unit vector; for "calibration" the calibrated signals and a text of
    the sensor's calibration (raw min/max, offsets, fit residual, coverage). Returns the layout."""
    if sensor not in s.info["types"]:
        raise ValueError("no sensor %r; the session's sensors: %s" % (sensor, ", ".join(s.info["sensors"])))
    proxy = _stage_output(s, stage)
    active = simple.GetActiveSource()
    signals = [t for t in SENSOR_SIGNALS if t in s.info["types"][sensor]]
    layout = simple.CreateLayout("IMU %s %s" % (sensor, stage))
    charts_cell = 0
    if stage == "calibration":
        layout.SplitVertical(0, 0.78)
        charts_cell = 1
    layout.SplitVertical(charts_cell, 0.55)
    charts = []
    top = _split_columns(layout, 2 * charts_cell + 1, len(signals))
    bottom = _split_columns(layout, 2 * charts_cell + 2, len(signals))
    for kind, top_cell, bottom_cell in zip(signals, top, bottom):
        column = "%s_%s" % (sensor, kind)
        chart = simple.CreateView("XYChartView")
        simple.AssignViewToLayout(view=chart, layout=layout, hint=top_cell)
        rep = simple.Show(proxy, chart)
        shown = [n for n in rep.GetProperty("SeriesVisibility").Available if n.startswith(column + "_")]
        rep.SeriesVisibility = shown
        rep.SeriesLabel = _short_labels(shown, column + "_")
        _small_chart(chart, "%s %s (%s)" % (sensor, kind, UNITS[kind]))
        unit = simple.Calculator(registrationName="%s unit vector (%s)" % (column, stage), Input=proxy)
        unit.AttributeType = "Row Data"
        unit.ResultArrayName = column + "_unit"
        unit.Function = "norm(%s)" % column
        unit_chart = simple.CreateView("XYChartView")
        simple.AssignViewToLayout(view=unit_chart, layout=layout, hint=bottom_cell)
        urep = simple.Show(unit, unit_chart)
        shown = [n for n in urep.GetProperty("SeriesVisibility").Available
                 if n.startswith(column + "_unit_") and not n.endswith("_Magnitude")]
        urep.SeriesVisibility = shown
        urep.SeriesLabel = _short_labels(shown, column + "_unit_")
        _small_chart(unit_chart, "%s %s unit vector" % (sensor, kind))
        unit_chart.LeftAxisUseCustomRange = 1
        unit_chart.LeftAxisRangeMinimum, unit_chart.LeftAxisRangeMaximum = -1.05, 1.05
        charts += [chart, unit_chart]
    if stage == "calibration":
        text = simple.Text(registrationName="%s calibration" % sensor)
        text.Text = calibration_summary(s, sensor)
        view = simple.CreateView("RenderView")
        view.OrientationAxesVisibility = 0
        simple.AssignViewToLayout(view=view, layout=layout, hint=2)
        shown = simple.Show(text, view)
        shown.FontSize = 14
        shown.Justification = "Left"
        shown.WindowLocation = "Upper Left Corner"
        charts.append(view)
    for view in charts:  # the GUI draws a new chart before its data; draw them with it
        simple.Render(view)
    simple.SetActiveView(charts[0])
    simple.SetActiveSource(active)
    return layout


def _short_labels(series, prefix):
    """SeriesLabel pairs: "x", "y", "z" for the components, "norm" for the magnitude."""
    out = []
    for name in series:
        label = name[len(prefix):].lower()
        out += [name, "norm" if label == "magnitude" else label]
    return out


def _small_chart(chart, title):
    chart.ChartTitle = title
    chart.ChartTitleFontSize = 13
    chart.LegendFontSize = 11
    chart.BottomAxisTitle = "time (s)"
    chart.BottomAxisTitleFontSize = 11
    chart.LeftAxisLabelFontSize = chart.BottomAxisLabelFontSize = 10


def _ranges(array_info):
    return [array_info.GetComponentRange(c) for c in range(array_info.GetNumberOfComponents())]


def calibration_summary(s, sensor):
    """The calibration of one sensor as text: per signal the raw min/max of each axis, then
    what the calibration found (offsets, fit residual, coverage), from ParaView's data
    information of the raw and the calibrated outputs (no data copied)."""
    raw = s.source.GetDataInformation().GetRowDataInformation()
    s.calibration.UpdatePipeline()
    fields = s.calibration.GetDataInformation().GetFieldDataInformation()
    lines = ["Calibration of %s" % sensor]
    for kind in SENSOR_SIGNALS:
        arr = raw.GetArrayInformation("%s_%s" % (sensor, kind))
        if arr is None:
            continue
        span = ", ".join("%.3g..%.3g" % r for r in _ranges(arr))
        lines.append("%s raw min..max (x, y, z): %s %s" % (kind, span, UNITS[kind]))
        for key, label in (("OFFSET", "offset"), ("FIT_RESIDUAL", "fit residual"),
                           ("COVERAGE", "coverage of the sphere"), ("NOISE_STD", "noise std")):
            field = fields.GetArrayInformation("%s_%s_%s" % (sensor, kind, key))
            if field is None:
                continue
            values = ", ".join("%.4g" % r[0] for r in _ranges(field))
            lines.append("    %s: %s" % (label, values))
    return "\n".join(lines)


def set_calibration(s, magnetometer=True, gyroscope=True):
    """The thesis's "Mag Calib" / "Gyr Calib": whether the session's IMUCalibration fits the
    magnetometers (ellipsoid; the fusion then uses them, 9D) and removes the gyroscopes' bias
    (from the still stretches). Tick the magnetometer after turning the sensors through all
    directions at the start of a live session, as the thesis's procedure does."""
    if s.calibration is None:
        raise ValueError("the session has no calibration stage")
    use = bool(magnetometer and s.info["has"]["MAGN"])
    s.calibration.MagnetometerMethod = 2 if use else 0
    s.calibration.GyroscopeBias = 1 if gyroscope and s.info["has"]["GYRO"] else 0
    if s.fusion is not None:
        s.fusion.UseMagnetometer = 1 if use else 0


def record_only(source, layout_name="IMU Recording"):
    """The thesis's "Data Collect Only" for a live source: no model, the station records (to its
    RecordingDirectory, which must be set) and a chart shows every sensor's acceleration norm
    as it arrives. Returns the Session (only its source and chart view set)."""
    if _xml_name(source) not in LIVE_SOURCES:
        raise ValueError("record only is for a live source (IMUBaseStation); a recording is already recorded")
    directory = source.RecordingDirectory
    if not directory:
        raise ValueError("set the station's Recording Directory first: record only would keep nothing")
    s = Session(source)
    s.info = describe(source)
    s.settings = {"RecordingDirectory": directory}
    s.layout = simple.CreateLayout(layout_name)
    s.chart_view = simple.CreateView("XYChartView")
    simple.AssignViewToLayout(view=s.chart_view, layout=s.layout, hint=0)
    rep = simple.Show(source, s.chart_view)
    rep.SeriesVisibility = ["%s_ACCEL_Magnitude" % p for p in s.info["sensors"] if "ACCEL" in s.info["types"][p]]
    s.chart_view.ChartTitle = "Recording: acceleration norm per sensor (m/s^2)"
    s.chart_view.BottomAxisTitle = "time (s)"
    simple.SetActiveView(s.chart_view)
    SESSIONS[source.SMProxy] = s
    return s
