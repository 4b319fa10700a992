"""The default pipeline on sensors worn anywhere (pvpython; Benchmarks/bench_placement.py).

The virtual subject walks with every sensor at a random place around its segment, tilted
up to 30 deg, with 2 deg soft-tissue wobble and a disturbed field near the floor (100 Hz):
IMUCalibration -> IMUButterworthFilter -> IMUOrientationFusion -> IMUSkeleton, every
property at its default (the fusion also with UseMagnetometer off). Checks, for seeds
1-10, against the subject's true joint angles: with magnetometers every joint's worst
component within 1.5 deg RMSE and r >= 0.995; without, the same (measured 1.37 deg), or
one of the joint's sensors named in the skeleton's warnings (a turn on its segment the walk
could not determine is said, not silently wrong). The same with a T-pose reference (seeds 1-5,
with magnetometers within 2.0 deg).
"""
import importlib.util
import os

import imutest
from imutest import Checker

from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())
spec = importlib.util.spec_from_file_location(
    "bench_placement", os.path.join(imutest.SOURCE_DIR, "Benchmarks", "bench_placement.py"))
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)

c = Checker("test_placement_pipeline")
seeds = list(range(1, 11))
results, warnings = bench.evaluate(globals(), seeds)
for with_mag, seed, joint, rmse, r, ok, named in bench.verdicts(results, warnings, seeds):
    what = "with" if with_mag else "without"
    if with_mag:
        c.check(ok, "%s magnetometers, seed %d, %s: %.2f deg, r %.4f" % (what, seed, joint, rmse, r))
    else:
        c.check(ok or named, "%s magnetometers, seed %d, %s: %.2f deg, r %.4f%s" % (
            what, seed, joint, rmse, r, "" if ok else (" (named in a warning)" if named else
                                                      " and no warning names its sensors")))
worst = {m: max(v[0] for s in seeds for v in results[m][s].values()) for m in (True, False)}
print("worst joint RMSE: %.2f deg with magnetometers, %.2f without" % (worst[True], worst[False]))

# A T-pose reference (IMUVirtualSubject TPose, IMUSkeleton ReferencePose T-pose), seeds 1-5:
# with magnetometers every joint within 2.0 deg, r >= 0.995 (measured at most 1.82 deg over
# seeds 1-10, see the README); without, the arms' turn is not determined by a T-pose: a
# warning names their sensors for every joint above the bar.
tseeds = list(range(1, 6))
tres, twarn = bench.evaluate(globals(), tseeds, tpose=True)
for with_mag, seed, joint, rmse, r, ok, named in bench.verdicts(tres, twarn, tseeds):
    if with_mag:
        c.check(rmse <= 2.0 and r >= 0.995, "T-pose, with magnetometers, seed %d, %s: %.2f deg, r %.4f" % (
            seed, joint, rmse, r))
    else:
        c.check(ok or named, "T-pose, without magnetometers, seed %d, %s: %.2f deg%s" % (
            seed, joint, rmse, "" if ok or named else " and no warning names its sensors"))
for seed in tseeds:
    c.check("T-pose can use" in twarn[False][seed], "T-pose, 6D, seed %d: the warning says why" % seed)
c.done()
