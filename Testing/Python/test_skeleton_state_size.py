"""A ParaView state file of a ONE-HOUR trial through IMUSkeleton stays small (pvpython).

The virtual subject's quiet standing for 900 x 4 s (3607.6 s with the claps and
still phases) at RATE Hz (30 to keep the test fast; IMU_STATE_TEST_RATE=60, the
thesis's rate, gives 216,456 rows and the same state size): 16 sensor orientations ->
IMUSkeleton (thesis mounting) shown in a render view, the animation scene set to
the data's time steps, SaveState. IMUSkeleton advertises TIME_RANGE and at most
MaximumTimeSteps (3000) TIME_STEPS, never one per row (ParaView's .pvsm stores
the list twice; 500,000 steps made a 50 MB state here, see
../shared/notes/paraview-5.11-debian.md). Checks: the skeleton's time range is the
trial's, at most 3000 steps advertised, the .pvsm is below 1 MB (printed), a
request in the middle of the hour returns that time's figure, and with
MaximumTimeSteps = 0 the state is smaller still.
"""
import os
import time

import imutest
from imutest import Checker

from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())

c = Checker("test_skeleton_state_size")
os.makedirs(imutest.OUTPUT_DIR, exist_ok=True)

RATE = float(os.environ.get("IMU_STATE_TEST_RATE", "30"))
start = time.time()
vs = IMUVirtualSubject(Task=0, Repetitions=900, SamplingRate=RATE, MarkerRate=1)
sk = IMUSkeleton(Input=OutputPort(vs, 1), Mounting=0)  # the thesis mounting (as documented above)
sk.UpdatePipeline(1800.0)
built = time.time() - start
orient = vs.GetClientSideObject().GetOutputDataObject(1)
rows = orient.GetNumberOfRows()
duration = orient.GetColumnByName("time").GetValue(rows - 1)
print("one-hour trial at %g Hz: %d rows, %.1f s, simulated and skeleton built in %.1f s" % (RATE, rows, duration, built))
c.check(duration >= 3600.0, "the trial lasts an hour: %.1f s" % duration)
from paraview.vtk import vtkStreamingDemandDrivenPipeline as sddp  # noqa: E402
info = sk.GetClientSideObject().GetOutputInformation(0)
tr = [info.Get(sddp.TIME_RANGE(), k) for k in range(2)]
c.check(abs(tr[0]) < 1e-9 and abs(tr[1] - duration) < 1e-6, "time range %s" % (list(tr),))
steps = sk.TimestepValues
c.check(0 < len(steps) <= 3000, "%d time steps advertised (<= 3000)" % len(steps))
pd = sk.GetClientSideObject().GetOutputDataObject(0)
when = pd.GetInformation().Get(pd.DATA_TIME_STEP())
c.check(abs(when - 1800.0) < 1e-9 and pd.GetNumberOfPoints() == 18, "figure at t = 1800 s: %s, %d points"
        % (when, pd.GetNumberOfPoints()))

view = CreateView("RenderView")
Show(sk, view)
scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.AnimationTime = 1800.0
Render(view)
sizes = {}
for maximum in (3000, 0):
    sk.MaximumTimeSteps = maximum
    sk.UpdatePipelineInformation()
    scene.UpdateAnimationUsingDataTimeSteps()
    path = os.path.join(imutest.OUTPUT_DIR, "skeleton_one_hour_%d.pvsm" % maximum)
    SaveState(path)
    sizes[maximum] = os.path.getsize(path)
    print("state file with MaximumTimeSteps = %d: %d bytes (%.3f MB)" % (maximum, sizes[maximum], sizes[maximum] / 1e6))
c.check(sizes[3000] < 1_000_000, "state file %d bytes < 1 MB" % sizes[3000])
c.check(sizes[0] < sizes[3000], "TIME_RANGE only is smaller: %d < %d bytes" % (sizes[0], sizes[3000]))
Delete(view)  # before exit: a view torn down at interpreter exit loses its GLX context
del view
c.done()
