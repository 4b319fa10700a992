"""The live station into IMUSkeleton with its defaults (pvpython).

IMUBaseStation (simulated, task A) -> IMUOrientationFusion -> IMUSkeleton, no property set:
the N-pose + functional calibration with a detected reference window waits until the
session has run 8 s (the default 10 s live window then still holds the still start),
says so while waiting, then calibrates once: the still start is found in the window, the
figure appears and follows the stream, and every later update computes only new rows."""
import os
import shutil
import time

import imutest
from imutest import Checker

from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())
c = Checker("test_live_default_skeleton")
out = os.path.join(imutest.OUTPUT_DIR, "live_default_skeleton")
shutil.rmtree(out, ignore_errors=True)
src = IMUBaseStation(RecordingDirectory=out, Streaming=1)  # noqa: F821
fus = IMUOrientationFusion(Input=src)  # noqa: F821
sk = IMUSkeleton(Input=fus)  # noqa: F821
obj = src.GetClientSideObject()


def live_message():
    a = sk.GetClientSideObject().GetOutputDataObject(1).GetFieldData().GetAbstractArray("SkeletonLive")
    return a.GetValue(0) if a is not None else ""


waited, calibrated_at, notes, later = False, None, "", []
t_end = time.time() + 40.0
while time.time() < t_end:
    if not obj.GetNeedsUpdate():
        time.sleep(0.05)
        continue
    src.MarkModified(src)
    src.UpdatePipeline()
    sk.UpdatePipeline()
    table = src.GetClientSideObject().GetOutputDataObject(0)
    n = table.GetNumberOfRows()
    t1 = table.GetColumnByName("time").GetValue(n - 1) if n else 0.0
    figure = sk.GetClientSideObject().GetOutputDataObject(0)
    msg = live_message()
    if calibrated_at is None:
        if figure.GetNumberOfPoints() == 0:
            waited = waited or msg.startswith("waiting for the reference window")
            c.check(t1 < 8.0 + 0.5, "no figure only while the session is shorter than 8 s (%.2f s)" % t1)
        else:
            calibrated_at = t1
            fd = sk.GetClientSideObject().GetOutputDataObject(1).GetFieldData()
            notes = fd.GetAbstractArray("CalibrationNotes").GetValue(0)
    else:
        later.append((figure.GetNumberOfPoints(), msg))
        if len(later) >= 5:
            break
src.Streaming = 0
src.UpdatePipeline()

c.check(waited, "while waiting, SkeletonLive says it waits for the reference window")
c.check(calibrated_at is not None and 8.0 <= calibrated_at < 9.5,
        "calibrated once the session ran 8 s (at %s s)" % calibrated_at)
c.check("reference window detected" in notes, "the still start was found in the live window: "
        + notes.split("\n")[0])
c.check(len(later) >= 5 and all(p == 18 for p, _ in later), "the figure follows the stream after it")
c.check(all(m.startswith("calibrated from the live window starting at session sample 0") for _, m in later),
        "calibrated once, from the session's start: %s" % (later[-1][1] if later else ""))
c.done()
