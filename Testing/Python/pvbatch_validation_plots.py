"""The validation figures from two recordings (pvbatch, Scripts/validation_plots.py).

The bundled virtual subject, task B: its IMU recording through the default pipeline and its
30-marker optical recording through gap filling and marker angles, aligned by the claps
(both systems share the simulation's clock, so the lag found must be within one 60 Hz
sample of 0). Checks: metrics.csv has the elbows with r > 0.99 and the pipeline's known
accuracy with the offset removed (within 2 deg), figure6.png and bland_altman.png were
drawn (six charts each, pictures of more than 30 kB).
"""
import csv
import os

import imutest

vp = imutest.load_script("validation_plots")
check = imutest.Checker("pvbatch_validation_plots")
motion = os.path.join(imutest.SOURCE_DIR, "Data", "virtual-subject", "sub-01", "motion")
out = os.path.join(imutest.OUTPUT_DIR, "validation_plots")
rc = vp.main([os.path.join(motion, "sub-01_task-B_tracksys-imu_motion.tsv"),
              os.path.join(motion, "sub-01_task-B_tracksys-optical_motion.tsv"), out])
check.check(rc == 0, "the script ran (rc %d)" % rc)
rows = list(csv.DictReader(open(os.path.join(out, "metrics.csv"))))
check.check(len(rows) > 10, "metrics.csv: %d rows" % len(rows))
lag = float(rows[0]["lag"]) if rows else float("nan")
check.check(abs(lag) <= 1.0 / 60.0, "claps on a shared clock: lag %.4f s" % lag)
for side in ("left", "right"):
    r = [x for x in rows if x["joint"] == "elbow_" + side and x["component_index"] == "0"]
    ok = r and float(r[0]["pearson_r"]) > 0.99 and float(r[0]["rmse_offset_removed"]) < 2.0
    check.check(bool(ok), "elbow %s flexion: %s" % (side, {k: r[0][k] for k in ("rmse", "rmse_offset_removed", "pearson_r")} if r else "missing"))
for name in ("figure6.png", "bland_altman.png"):
    path = os.path.join(out, name)
    check.check(os.path.isfile(path) and os.path.getsize(path) > 30000, "%s drawn (%d bytes)" % (
        name, os.path.getsize(path) if os.path.isfile(path) else 0))
check.done()
