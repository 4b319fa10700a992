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

from imumocap import pipeline as ip  # noqa: E402
from paraview import servermanager  # noqa: E402

SEED = 2017  # the thesis's year: any fixed value makes the dataset reproducible

README = """Virtual subject: the thesis's tasks A, B and C (Hahn & Marr 2017, ch. VI)
=========================================================================

Simulated with IMUMotionCapture's IMUVirtualSubject (default body: 1.75 m, Winter's
segment proportions; default sensor errors; random seed %d) and written with its
MotionBIDSWriter (7 significant digits). Regenerate with
    pvpython Scripts/make_virtual_dataset.py Data/virtual-subject
(the test pvpython.test_virtual_dataset checks that this reproduces these files).

task-A  bilateral shoulder abduction/adduction to 90 deg, 10 repetitions
task-B  bilateral elbow flexion/extension to 90 deg, 10 repetitions
task-C  hip flexion/extension to 90 deg (knee flexing with it), alternating legs,
        right first, 5 per leg
Each starts and ends in the anatomical pose with a clap.

sub-01/motion/*_tracksys-imu_*       16 IMUs, 60 Hz: ACCEL (m/s^2), GYRO (rad/s), MAGN (uT),
                                     sensor frames as the thesis mounts them (x along the
                                     segment, z away from the body)
sub-01/motion/*_tracksys-optical_*   the thesis's 30 markers, 100 Hz, POS (m), earth frame
                                     East-North-Up, subject facing North
sub-01/motion/*_imumocap.json        the simulation's settings BIDS has no sidecar key for
                                     (typed JSON): the sensor error model (noise densities,
                                     bias spreads, full scales and resolutions, hard and soft
                                     iron spreads), task timing, seed; listed in .bidsignore,
                                     read back by the MotionBIDSReader with the sidecar
derivatives/groundtruth/             the exact sensor orientations (ORNT, sensor-to-earth,
                                     w x y z), ISB joint angles (JNTANG, deg), and per task
                                     *_sensorerrors.json: each sensor's true gyroscope and
                                     accelerometer bias, magnetometer hard iron (uT) and soft
                                     iron (3x3, row-major), mounting misalignment, and the
                                     earth field (uT, ENU)

License: BSD-3-Clause, like the project that generated it (see LICENSE at the
repository root). No person was recorded.
""" % SEED


TRUTH_SUFFIXES = ("_GYRO_BIAS", "_ACCEL_BIAS", "_MAGN_HARDIRON", "_MAGN_SOFTIRON",
                  "_MOUNTING_MISALIGNMENT")


def truth_errors(subject, path):
    """The simulated sensors' true errors (field data of the IMU port) as JSON."""
    subject.UpdatePipeline()
    fd = ip.fetch(subject, ip.PORT_IMU).GetFieldData()
    sensors, extra = {}, {}
    for i in range(fd.GetNumberOfArrays()):
        a = fd.GetArray(i)
        if a is None or a.GetName() is None:
            continue
        name = a.GetName()
        values = [float("%.10g" % a.GetComponent(t, c)) for t in range(a.GetNumberOfTuples())
                  for c in range(a.GetNumberOfComponents())]
        for suffix in TRUTH_SUFFIXES:
            if name.endswith(suffix):
                sensors.setdefault(name[:-len(suffix)], {})[suffix[1:]] = values
                break
        else:
            if name == "MagneticFieldEarth":
                extra[name] = values
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump({"Description": "true per-sensor errors of the simulation (units: GYRO rad/s, "
                                  "ACCEL m/s^2, MAGN uT; SOFTIRON row-major 3x3)",
                   "sensors": sensors, **extra}, f, indent=1, sort_keys=True)
        f.write("\n")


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
    truth_errors(subject, os.path.join(truth, base + "_tracksys-imu_sensorerrors.json"))
    for port, path in outputs:
        w = ns["MotionBIDSWriter"](Input=servermanager.OutputPort(subject, port), FileName=path)
        # 7 significant digits: far below the simulated sensors' quantisation and the
        # markers' noise, and a third of the exact form's size
        w.SignificantDigits = 7
        w.UpdatePipeline()
        print("wrote", path)


def make(ns, root):
    """Writes the whole dataset into `root` (the plugin's proxies must be in `ns`)."""
    for task, label in ((1, "A"), (2, "B"), (3, "C")):
        write_task(ns, root, task, label)
    with open(os.path.join(root, "README"), "w") as f:
        f.write(README)
    description = os.path.join(root, "derivatives", "groundtruth", "dataset_description.json")
    with open(description, "w") as f:
        json.dump({"Name": "Virtual subject ground truth", "BIDSVersion": "1.9.0",
                   "DatasetType": "derivative",
                   "GeneratedBy": [{"Name": "IMUMotionCapture IMUVirtualSubject",
                                    "Description": "exact orientations and ISB joint angles of the simulation"}]},
                  f, indent=2)
        f.write("\n")


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ip.SOURCE_DIR, "Data", "virtual-subject")
    ns = globals()
    ip.load_plugin(ns)
    make(ns, root)


if __name__ == "__main__":
    main()
