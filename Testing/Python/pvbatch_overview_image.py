"""Offscreen regression image test (pvbatch under xvfb-run): the main job's overview
picture (virtual subject mid-task A with markers, the real recording's signals, the
ground-truth joint angles) against the baseline in Testing/Baselines/."""
import os
import sys

import imutest

main_job = imutest.load_script("main_job")
from paraview.simple import SaveScreenshot  # noqa: E402

check = imutest.Checker("pvbatch_overview_image")
imutest.load_plugin(globals())
layout, subject, reader, pose_time, views = main_job.build_overview(globals(), main_job.ip.QMT_MOTION_TSV)
png = os.path.join(imutest.OUTPUT_DIR, "overview.png")
SaveScreenshot(png, layout, ImageResolution=[1200, 700], FontScaling="Do not scale fonts")
check.check(os.path.getsize(png) > 10000, "the picture was written (%s)" % png)
ok, error = imutest.compare_image(png, "overview.png", threshold=0.15)
check.check(ok, "overview picture matches the baseline (error %.4f)" % error)
check.done()
