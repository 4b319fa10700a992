# SPDX-License-Identifier: BSD-3-Clause
"""Camera presets relative to the body (issue 17; the thesis's front, back, left, right, top and
default views), checked against the virtual subject's known facing (pvpython, offscreen):
the subject stands facing HeadingDeg clockwise from North (30 and 120 degrees here), so the
front camera must sit along (sin h, cos h) from the figure's centre, the back one opposite,
the left one along the subject's left (cos h rotated: (-cos h, sin h)), the top one above
with the subject's front up in the picture; the default one in front, to the right, above.
`imumocap.pipeline.body_camera` sets a render view to them (the view's camera is read back).
An unknown preset is an error, not a camera."""
import math

import imutest

import numpy as np

from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())
import imumocap  # noqa: E402
from imumocap import pipeline as ip  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand  # noqa: E402

c = imutest.Checker("test_body_camera")


def angle_deg(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return math.degrees(math.acos(max(-1.0, min(1.0, a.dot(b) / np.linalg.norm(a) / np.linalg.norm(b)))))


view = CreateView("RenderView")
for heading in (30.0, 120.0):
    vs = IMUVirtualSubject(Task=0, Repetitions=1, HeadingDeg=heading)
    sk = IMUSkeleton(Input=OutputPort(vs, 1), Mounting=0)  # the thesis mounting the subject wears
    view.ViewTime = 1.0
    h = math.radians(heading)
    forward = np.array([math.sin(h), math.cos(h), 0.0])
    left = np.array([-math.cos(h), math.sin(h), 0.0])
    expect = {"front": forward, "back": -forward, "left": left, "right": -left,
              "top": np.array([0.0, 0.0, 1.0])}
    for preset, direction in expect.items():
        ip.body_camera(view, sk, preset)
        d = np.array(view.CameraPosition) - np.array(view.CameraFocalPoint)
        c.check(angle_deg(d, direction) < 2.0, "heading %g, %s: camera along %s (%.2f deg off)"
                % (heading, preset, np.round(direction, 3), angle_deg(d, direction)))
        up = np.array(view.CameraViewUp)
        want_up = forward if preset == "top" else np.array([0.0, 0.0, 1.0])
        c.check(angle_deg(up, want_up) < 2.0, "heading %g, %s: view up %s" % (heading, preset, np.round(up, 3)))
    ip.body_camera(view, sk, "default")
    d = np.array(view.CameraPosition) - np.array(view.CameraFocalPoint)
    c.check(d.dot(forward) > 0 and d.dot(-left) > 0 and d[2] > 0,
            "heading %g, default: in front, to the right, above (%s)" % (heading, np.round(d, 2)))
    Delete(sk)
    Delete(vs)

cam = imumocap.vtkIMUBodyCamera()
errors = []
cam.AddObserver(vtkCommand.ErrorEvent, lambda *a: errors.append(1))
cam.SetPreset("isometric")
from vtkmodules.vtkCommonDataModel import vtkPolyData  # noqa: E402
c.check(not cam.Compute(vtkPolyData()) and errors, "an unknown preset is an error")
Delete(view)
del view
c.done()
