# SPDX-License-Identifier: BSD-3-Clause
# ParaView Python state: the complete IMU Session demo on the bundled real recording (qmt
# full-body, 16 IMUs, 100 s; licence and attribution in Data/qmt-full-body/README.md).
# Open it with File > Load State (Python state file), `paraview --state=Data/demo-recording.py`,
# or run it in pvpython with PYTHONPATH=build/lib/python3/dist-packages. It does what the IMU
# Session panel's "Build standard pipeline" does after File > Open of the recording.
import os

from paraview import simple
from imumocap import pipeline, session

if not hasattr(simple, "IMUSkeleton"):
    pipeline.load_plugin(vars(simple))  # pvpython: the plugin from the build tree
reader = simple.MotionBIDSReader(
    registrationName="sub-01_task-fullbody_tracksys-imu_motion.tsv",
    FileName=os.path.join(pipeline.SOURCE_DIR, "Data", "qmt-full-body", "sub-01", "motion",
                          "sub-01_task-fullbody_tracksys-imu_motion.tsv"))
demo = session.build(reader)
