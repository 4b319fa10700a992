"""The optical stick figure over the IMU skeleton in one 3D view (pvbatch, offscreen image).

The virtual subject (task A, shoulder abduction, seed 7) through the IMU pipeline
(IMUOrientationFusion -> IMUSkeleton, its JointCentres port) and its 30 optical markers moved
into a lab as optical systems have one: y up, turned 30 deg about the vertical, its origin
2 m away, on a clock 3 s behind. IMUGapFill -> IMUMarkerAngles (Centres) -> IMUOpticalOverlay,
with the lag from IMUOpticalComparison's claps. The overlay must find the lab's vertical (+Y),
its heading (the turn back, -30 deg, within 2 deg: the fused skeleton's own heading error),
the lag (3 s within a 60 Hz sample) and put the optical landmarks within 6 cm RMS of the IMU's
(the two systems' joint centres are defined differently). The two figures at mid-task are
compared with Testing/Baselines/optical_overlay.png (IMU_UPDATE_BASELINES=1 rewrites it).
"""
import math
import os

import numpy as np

import imutest
from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())

from imumocap import pipeline as ip  # noqa: E402
from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy  # noqa: E402

c = imutest.Checker("pvbatch_optical_overlay")
os.makedirs(imutest.OUTPUT_DIR, exist_ok=True)
subject = IMUVirtualSubject(Task=1, Repetitions=3, RandomSeed=7)
skeleton = IMUSkeleton(Input=IMUOrientationFusion(Input=servermanager.OutputPort(subject, ip.PORT_IMU)))

# The markers in a lab: p_lab = L (p - shift), L = (z up -> y up) * turn(-30 deg) about z.
heading, lag = 30.0, 3.0
h = math.radians(-heading)
turn = np.array([[math.cos(h), -math.sin(h), 0.0], [math.sin(h), math.cos(h), 0.0], [0.0, 0.0, 1.0]])
y_up = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
L, shift = y_up @ turn, np.array([2.0, -1.0, 0.0])
markers = ip.moved_clock(ip.fetch(subject, ip.PORT_MARKERS), lag)
for name in [markers.GetColumnName(i) for i in range(markers.GetNumberOfColumns())]:
    if name.endswith("_POS"):
        p = vtk_to_numpy(markers.GetColumnByName(name)).astype(float)
        new = numpy_to_vtk(np.ascontiguousarray((p - shift) @ L.T), deep=1)
        new.SetName(name)
        markers.RemoveColumnByName(name)
        markers.AddColumn(new)
lab = ip.table_source(globals(), markers)
filled = IMUGapFill(Input=lab, Clusters="asis_left asis_right psis_left psis_right")
angles = IMUMarkerAngles(Input=filled)
cmp = IMUOpticalComparison(Input=servermanager.OutputPort(skeleton, 1), Optical=servermanager.OutputPort(angles, 0))
overlay = IMUOpticalOverlay(Input=servermanager.OutputPort(angles, 1), IMU=servermanager.OutputPort(skeleton, 2),
                            Comparison=servermanager.OutputPort(cmp, 0))
out = ip.fetch(overlay, 0)
fd = out.GetFieldData()


def field(name):
    a = fd.GetAbstractArray(name)
    return a.GetValue(0) if a is not None else ""


found_lag = ip.fetch(cmp, 0).GetFieldData().GetArray("ComparisonLag").GetValue(0)
c.check(abs(found_lag - lag) < 1.0 / 60.0, "lag from the claps %.4f s (true %.1f s)" % (found_lag, lag))
c.check(field("OverlayVertical") == "+Y", "the lab's vertical found: %s" % field("OverlayVertical"))
got_heading = float(field("OverlayHeadingDeg") or "nan")
c.check(abs(got_heading - heading) < 2.0, "heading %.2f deg (the lab turned by -%.0f deg)" % (got_heading, heading))
rms = float(field("OverlayRMS") or "nan")
c.check(rms < 0.06, "optical landmarks %.1f mm RMS from the IMU's after the overlay" % (1000 * rms))
print("notes:", field("OverlayNotes"))

view = ip.white_view(640, 560)
ip.show_figure(skeleton, view, colour=(0.2, 0.45, 0.8))
optical = IMUPointsFromTable(Input=overlay, Segments=ip.OPTICAL_SEGMENTS)
ip.show_figure(optical, view, colour=(0.95, 0.5, 0.1))
floor = Plane(Origin=[-0.8, -0.8, 0.0], Point1=[0.8, -0.8, 0.0], Point2=[-0.8, 0.8, 0.0])
fdisp = Show(floor, view)
fdisp.DiffuseColor = [0.88, 0.88, 0.88]
Render(view)
view.ViewTime = ip.peak_time(ip.fetch(skeleton, 1), "shoulder_left", 1)
ip.front_camera(view)
Render(view)
png = os.path.join(imutest.OUTPUT_DIR, "optical_overlay.png")
SaveScreenshot(png, view, ImageResolution=[640, 560])
ok, err = imutest.compare_image(png, "optical_overlay.png")
c.check(ok, "the overlay picture differs from its baseline (%.4f)" % err)
Delete(view)
del view
c.done()
