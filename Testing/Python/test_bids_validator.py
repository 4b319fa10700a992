"""Every Motion-BIDS dataset the project writes or bundles passes the official BIDS
validator (npm `bids-validator` 1.15, installed by Scripts/setup.sh into the build tree)
with zero errors:
  - the bundled Data/qmt-full-body and Data/virtual-subject;
  - what MotionBIDSWriter writes (the virtual subject's IMU and optical systems, and a
    computed table under derivatives/<pipeline>/);
  - a live recording of IMUBaseStation (Simulated driver, raw capture on);
  - the main job's output (Scripts/main_job.py in pvbatch): its virtual-subject dataset and
    the real recording with its joint angles as a derivative.
Skips (exit 77) with a message when the validator is not installed (no npm).
"""
import json
import os
import shutil
import subprocess
import tempfile
import time

import imutest

VALIDATOR = os.path.join(imutest.BUILD_DIR, "bids-validator", "node_modules", ".bin", "bids-validator")
if not os.access(VALIDATOR, os.X_OK):
    imutest.skip("the BIDS validator is not installed (%s): Scripts/setup.sh installs it with npm" % VALIDATOR)

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402
from imumocap import pipeline as ip  # noqa: E402

c = imutest.Checker("test_bids_validator")


def validate(root, what):
    """Runs the validator; checks zero errors and prints them (and the warnings' keys)."""
    r = subprocess.run([VALIDATOR, root, "--json"], capture_output=True, text=True, timeout=600)
    try:
        report = json.loads(r.stdout)
    except ValueError:
        c.check(False, "%s: the validator's output is not JSON (rc %d): %s %s"
                % (what, r.returncode, r.stdout[:300], r.stderr[:300]))
        return
    errors = report["issues"]["errors"]
    for e in errors:
        files = [f["file"]["relativePath"] for f in e.get("files", []) if f.get("file")][:3]
        print("  %s error %s: %s %s" % (what, e["key"], e.get("reason", "")[:120], files))
    warnings = sorted({w["key"] for w in report["issues"]["warnings"]})
    c.check(not errors, "%s: %d errors (warnings: %s)" % (what, len(errors), ", ".join(warnings) or "none"))


tmp = tempfile.mkdtemp(prefix="imu_bids_")
try:
    validate(os.path.join(imutest.DATA_DIR, "qmt-full-body"), "Data/qmt-full-body")
    validate(os.path.join(imutest.DATA_DIR, "virtual-subject"), "Data/virtual-subject")

    # The writer: two tracking systems of a virtual subject, and a computed table as a derivative.
    subject = IMUVirtualSubject(Task=2, Repetitions=1)  # noqa: F821
    root = os.path.join(tmp, "written")
    for port, name in ((ip.PORT_IMU, "sub-01_task-B_tracksys-imu_motion.tsv"),
                       (ip.PORT_MARKERS, "sub-01_task-B_tracksys-optical_motion.tsv")):
        MotionBIDSWriter(Input=servermanager.OutputPort(subject, port),  # noqa: F821
                         FileName=os.path.join(root, "sub-01", "motion", name)).UpdatePipeline()
    MotionBIDSWriter(Input=servermanager.OutputPort(subject, ip.PORT_JOINT_ANGLES),  # noqa: F821
                     FileName=os.path.join(root, "derivatives", "imumocap", "sub-01", "motion",
                                           "sub-01_task-B_tracksys-imu_desc-jointangles_motion.tsv")).UpdatePipeline()
    with open(os.path.join(root, "derivatives", "imumocap", "dataset_description.json")) as f:
        dd = json.load(f)
    c.check(dd.get("DatasetType") == "derivative" and dd.get("GeneratedBy"),
            "a table written under derivatives/imumocap is a derivative dataset: %s" % dd)
    validate(root, "MotionBIDSWriter output")

    # A live recording with its raw capture.
    live_dir = os.path.join(tmp, "live")
    station = IMUBaseStation(Driver=0, Rate=100.0, SimulatedTask=2, SimulatedRepetitions=1,  # noqa: F821
                             RecordingDirectory=live_dir, RawCapture=1, Streaming=1)
    obj = station.GetClientSideObject()
    station.UpdatePipeline()
    end = time.time() + 1.5
    while time.time() < end:
        if obj.GetNeedsUpdate():
            station.MarkModified(station)
            station.UpdatePipeline()
        time.sleep(0.05)
    station.Streaming = 0
    station.UpdatePipeline()
    names = sorted(os.listdir(os.path.join(live_dir, "sub-01", "motion")))
    c.check(any(n.endswith("_raw.xbuscap") for n in names) and any("_tracksys-imu_run-1_motion.tsv" in n for n in names),
            "the live recording: %s" % names)
    validate(live_dir, "live recording")

    # The main job's output.
    out = os.path.join(tmp, "main")
    env = dict(os.environ)
    r = imutest.run_display_retry(["pvbatch", "--force-offscreen-rendering",
                                   os.path.join(imutest.SOURCE_DIR, "Scripts", "main_job.py"), "--output", out],
                                  env=env, timeout=900)
    c.check(r.returncode == 0, "the main job ran (rc %d) %s" % (r.returncode, r.stderr[-400:] if r.returncode else ""))
    if r.returncode == 0:
        validate(os.path.join(out, "virtual-subject"), "main job: virtual-subject")
        validate(os.path.join(out, "qmt-full-body"), "main job: qmt-full-body (raw + derivatives)")
        c.check(os.path.exists(os.path.join(out, "qmt-full-body", "derivatives", "imumocap", "sub-01", "motion",
                                            "sub-01_task-fullbody_tracksys-imu_desc-jointangles_motion.tsv")),
                "main job: the joint angles are a derivative")
finally:
    shutil.rmtree(tmp, ignore_errors=True)
c.done()
