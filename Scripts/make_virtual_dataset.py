"""Writes the virtual subject's tasks A, B and C as one Motion-BIDS dataset.

Run in pvpython (the plugin's own source and writer do the work):
    pvpython Scripts/make_virtual_dataset.py [OUTDIR]   (default: Data/virtual-subject)

Per task: the IMU tracking system (16 sensors, 60 Hz, default sensor errors) and the
optical one (30 markers, 100 Hz) as raw data, and the ground truth (sensor
orientations, joint angles) under derivatives/groundtruth. The seed is fixed, so the
output is the same on every run and machine.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import imupipeline as ip  # noqa: E402
from paraview import servermanager  # noqa: E402

SEED = 2017  # the thesis's year: any fixed value makes the dataset reproducible


def write_task(ns, root, task, label):
    subject = ns["IMUVirtualSubject"]()
    subject.Task = task
    subject.RandomSeed = SEED
    base = "sub-01_task-%s" % label
    raw = os.path.join(root, "sub-01", "motion")
    truth = os.path.join(root, "derivatives", "groundtruth", "sub-01", "motion")
    outputs = [
        (ip.PORT_IMU, os.path.join(raw, base + "_tracksys-imu_motion.tsv")),
        (ip.PORT_MARKERS, os.path.join(raw, base + "_tracksys-optical_motion.tsv")),
        (ip.PORT_ORIENTATION, os.path.join(truth, base + "_tracksys-imu_desc-orientation_motion.tsv")),
        (ip.PORT_JOINT_ANGLES, os.path.join(truth, base + "_tracksys-imu_desc-jointangles_motion.tsv")),
    ]
    for port, path in outputs:
        w = ns["MotionBIDSWriter"](Input=servermanager.OutputPort(subject, port), FileName=path)
        w.UpdatePipeline()
        print("wrote", path)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ip.SOURCE_DIR, "Data", "virtual-subject")
    ns = globals()
    ip.load_plugin(ns)
    for task, label in ((1, "A"), (2, "B"), (3, "C")):
        write_task(ns, root, task, label)
    description = os.path.join(root, "derivatives", "groundtruth", "dataset_description.json")
    with open(description, "w") as f:
        json.dump({"Name": "Virtual subject ground truth", "BIDSVersion": "1.9.0",
                   "DatasetType": "derivative",
                   "GeneratedBy": [{"Name": "IMUMotionCapture IMUVirtualSubject",
                                    "Description": "exact orientations and ISB joint angles of the simulation"}]},
                  f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
