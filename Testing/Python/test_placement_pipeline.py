"""The default pipeline on sensors worn anywhere (pvpython; Benchmarks/bench_placement.py).

The virtual subject walks with every sensor at a random place around its segment, tilted
up to 30 deg, with 2 deg soft-tissue wobble and a disturbed field near the floor (100 Hz):
IMUCalibration -> IMUButterworthFilter -> IMUOrientationFusion -> IMUSkeleton, every
property at its default (the fusion also with UseMagnetometer off). Checks, for seeds
1-10, against the subject's true joint angles: with magnetometers every joint's worst
component within 1.5 deg RMSE and r >= 0.995; without, within 2.0 deg and r >= 0.995, or
one of the joint's sensors named in the skeleton's warnings (a turn on its segment the walk
could not determine is said, not silently wrong).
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
c.done()
