# SPDX-License-Identifier: BSD-3-Clause
"""Run inside the ParaView GUI by test_figure_defaults.py (paraview --script=...): a skeleton and
an unrelated polydata shown in a render view as a user's Show does it, the skeleton's joint
angles and the raw sensor table in a line chart; writes the properties their representations
got to $IMU_GUI_OUT/figure_defaults.json and a screenshot."""
import json
import os

from paraview.simple import *  # noqa: F401,F403

out = os.environ["IMU_GUI_OUT"]
subject = IMUVirtualSubject(Task=1, Repetitions=1)
skeleton = IMUSkeleton(Input=OutputPort(subject, 1), Mounting=0)
view = GetActiveViewOrCreate("RenderView")
figure = Show(skeleton, view)
other = Show(Sphere(Center=[1.0, 0.0, 1.0], Radius=0.2), view)
view.ViewTime = 2.0
Render(view)
# A chart of the joint angles, as a user makes one (a new Line Chart View, the eye of JointAngles).
chart = CreateView("XYChartView")
AssignViewToLayout(view=chart)
angles = Show(OutputPort(skeleton, 1), chart)
raw = Show(OutputPort(subject, 0), chart)
SaveScreenshot(os.path.join(out, "figure_defaults.png"), view, ImageResolution=[800, 600])
with open(os.path.join(out, "figure_defaults.json"), "w") as fh:
    json.dump({"figure": [figure.RenderLinesAsTubes, figure.LineWidth],
               "other": [other.RenderLinesAsTubes, other.LineWidth],
               "angles": list(angles.SeriesVisibility), "raw": list(raw.SeriesVisibility)}, fh)
