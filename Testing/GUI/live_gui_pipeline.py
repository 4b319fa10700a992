"""Run inside the ParaView GUI (`paraview --script=live_gui_pipeline.py`), as a
user would type it into View > Python Shell: the simulated base station ->
orientation fusion -> skeleton, the figure in the 3D view (front camera,
right upper arm red, right forearm yellow) beside a chart of the right
shoulder's elevation over a spreadsheet of the fusion's output,
then the state saved for the reload test. Used by test_live_gui.py.

Environment: IMU_GUI_OUT (folder for render.log and live.pvsm).
The render log has one JSON line per finished render of either view: the
wall time and the newest joint-angle row the skeleton held then, so the
screenshots can be matched with what was drawn.
"""
import json
import math
import os
import time

import imumocap  # noqa: F401 (the plugin's classes, so client-side objects have their type)
from paraview.simple import *  # noqa: F401,F403 (the GUI's own paraview.simple)

out = os.environ["IMU_GUI_OUT"]
log = open(os.path.join(out, "render.log"), "w", buffering=1)

station = IMUBaseStation(Driver=0, SimulatedTask=1, Rate=60.0, SimulatedSpeed=1.0, WindowLength=5.0)
# 6D fusion and the N-pose calibration with per-sensor heading over the still
# start (the simulated sensors' magnetometers carry uncalibrated hard and soft
# iron, which would turn each segment's heading: the figure is read as a
# projection here).
fusion = IMUOrientationFusion(Input=station, UseMagnetometer=0)
skeleton = IMUSkeleton(Input=fusion, Mounting=2, ReferenceWindow=[0.5, 1.5])

# The camera faces the figure: wait for the first rows (as the live timer
# would), then look along the body's forward axis (hips' line x up).
algo = station.GetClientSideObject()
deadline = time.time() + 30.0
while algo.GetSessionSamples() < 120 and time.time() < deadline:  # past the reference window
    algo.GetNeedsUpdate()
    time.sleep(0.05)
skeleton.UpdatePipeline()
figure = skeleton.GetClientSideObject().GetOutputDataObject(0)
names = figure.GetPointData().GetAbstractArray("name")
where = {names.GetValue(i): figure.GetPoint(i) for i in range(figure.GetNumberOfPoints())}
hl, hr = where["hip_left"], where["hip_right"]
right = (hr[0] - hl[0], hr[1] - hl[1])
norm = math.hypot(*right) or 1.0
right = (right[0] / norm, right[1] / norm)
forward = (-right[1], right[0])  # ISB: anterior = superior x right (z up)
bounds = figure.GetBounds()
centre = (0.5 * (hl[0] + hr[0]), 0.5 * (hl[1] + hr[1]), 0.5 * (bounds[4] + bounds[5]) + 0.1)

layout = GetLayout()
view = GetActiveViewOrCreate("RenderView")
view.OrientationAxesVisibility = 0
view.UseColorPaletteForBackground = 0
view.Background = [0.32, 0.34, 0.43]
shown = Show(OutputPort(skeleton, 0), view)
shown.SetRepresentationType("Wireframe")
shown.LineWidth = 6.0
shown.RenderLinesAsTubes = 1
ColorBy(shown, ("CELLS", "segment_id"))
lut = GetColorTransferFunction("segment_id")
lut.InterpretValuesAsCategories = 1
segments = [str(i) for i in range(16)]
lut.Annotations = sum(([s, s] for s in segments), [])
special = {5: [1.0, 0.0, 0.0], 7: [1.0, 0.85, 0.0]}  # upper_arm_right red, forearm_right yellow
lut.IndexedColors = sum((special.get(i, [0.92, 0.92, 0.92]) for i in range(16)), [])
shown.SetScalarBarVisibility(view, False)
Render(view)  # the first render resets the camera; ours comes after it
view.CameraParallelProjection = 1
view.CameraFocalPoint = list(centre)
view.CameraPosition = [centre[0] + 5.0 * forward[0], centre[1] + 5.0 * forward[1], centre[2]]
view.CameraViewUp = [0.0, 0.0, 1.0]
view.CameraParallelScale = 1.25

layout.SplitHorizontal(0, 0.5)
chart = CreateView("XYChartView")
AssignViewToLayout(view=chart, layout=layout, hint=2)
curve = Show(OutputPort(skeleton, 1), chart)
curve.UseIndexForXAxis = 0
curve.XArrayName = "time"
curve.SeriesVisibility = ["shoulder_right_JNTANG_elevation"]
curve.SeriesColor = ["shoulder_right_JNTANG_elevation", "1", "0", "0"]
curve.SeriesLineThickness = ["shoulder_right_JNTANG_elevation", "3"]
chart.ShowLegend = 0
chart.LeftAxisUseCustomRange = 1
chart.LeftAxisRangeMinimum = -20.0
chart.LeftAxisRangeMaximum = 200.0
chart.LeftAxisColor = [0.0, 1.0, 0.0]
chart.BottomAxisColor = [0.0, 1.0, 0.0]
chart.ShowLeftAxisGrid = 0
chart.ShowBottomAxisGrid = 0
chart.LeftAxisTitle = "right shoulder elevation (deg)"
chart.BottomAxisTitle = "time (s)"
# A spreadsheet of the fusion's output under the chart (a third kind of view
# downstream of the station).
layout.SplitVertical(2, 0.6)
sheet = CreateView("SpreadSheetView")
AssignViewToLayout(view=sheet, layout=layout, hint=6)
Show(fusion, sheet)
SetActiveView(view)
SetActiveSource(station)


def newest_row():
    angles = skeleton.GetClientSideObject().GetOutputDataObject(1)
    n = angles.GetNumberOfRows() if angles else 0
    col = angles.GetColumnByName("shoulder_right_JNTANG") if n else None
    if not col:
        return None, None
    return angles.GetColumnByName("time").GetValue(n - 1), col.GetComponent(n - 1, 1)


def logger(which):
    def on_render(obj, event):
        t, elevation = newest_row()
        log.write(json.dumps({"view": which, "wall": time.time(), "t": t, "elevation": elevation}) + "\n")
    return on_render


view.GetRenderWindow().AddObserver("EndEvent", logger("3d"))
chart.GetRenderWindow().AddObserver("EndEvent", logger("chart"))
Render(view)
Render(chart)
SaveState(os.path.join(out, "live.pvsm"))
log.write(json.dumps({"view": "script-done", "wall": time.time()}) + "\n")
