"""Offscreen regression images of IMUSkeleton (pvbatch under xvfb-run).

The virtual subject's true orientations (ideal sensors, seed 1) through
IMUSkeleton in the anatomical pose (t = 0) and mid-task A, B and C (t = 5.7 s,
the hold of the first repetition), each from the thesis's front view (like
camera "E", facing the subject) and side view "B" (the model's right side).
Compared with Testing/Baselines/skeleton_<pose>_<view>.png (vtkImageDifference);
IMU_UPDATE_BASELINES=1 rewrites them.
"""
import os
import sys

import imutest
from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())
from imumocap import pipeline as ip  # noqa: E402

c = imutest.Checker("pvbatch_skeleton_images")
os.makedirs(imutest.OUTPUT_DIR, exist_ok=True)
poses = [("anatomical", 1, 0.0), ("taskA", 1, 5.7), ("taskB", 2, 5.7), ("taskC", 3, 5.7)]
views = {"front": ([0.0, 4.0, 1.0], [0.0, 0.0, 1.0]), "side": ([4.0, 0.0, 1.0], [0.0, 0.0, 1.0])}
vs = IMUVirtualSubject(Task=1, Repetitions=2, IdealSensors=1)
sk = IMUSkeleton(Input=OutputPort(vs, 1))
view = ip.white_view(480, 480)
ip.show_segments(sk, view)
joints = Glyph(Input=sk, GlyphType="Sphere", ScaleArray=["POINTS", "No scale array"], ScaleFactor=0.06,
               GlyphMode="All Points")
jdisp = Show(joints, view)
jdisp.ColorArrayName = ["POINTS", ""]
jdisp.AmbientColor = jdisp.DiffuseColor = [0.2, 0.2, 0.2]
floor = Plane(Origin=[-0.8, -0.8, 0.0], Point1=[0.8, -0.8, 0.0], Point2=[-0.8, 0.8, 0.0])
fdisp = Show(floor, view)
fdisp.DiffuseColor = [0.85, 0.85, 0.85]
Render(view)  # the first render resets the camera; the views below set it explicitly
for name, task, t in poses:
    vs.Task = task
    for vname, (pos, focal) in views.items():
        view.ViewTime = t
        view.CameraPosition = pos
        view.CameraFocalPoint = focal
        view.CameraParallelProjection = 1
        view.CameraViewUp = [0.0, 0.0, 1.0]
        view.CameraParallelProjection = 1
        view.CameraParallelScale = 1.15
        Render(view)
        png = os.path.join(imutest.OUTPUT_DIR, "skeleton_%s_%s.png" % (name, vname))
        SaveScreenshot(png, view, ImageResolution=[480, 480])
        ok, err = imutest.compare_image(png, "skeleton_%s_%s.png" % (name, vname))
        c.check(ok, "%s %s differs from its baseline (%.4f)" % (name, vname, err))
Delete(view)
del view
c.done()
