"""Hostile input through the ParaView layer (issue 11): every case that used
to crash, hang or abort the process, each run in a pvpython process of its
own with a time limit, as an attacker or a careless user would meet it:

- IMUBaseStation starts that fail after the devices are known (Simulated at
  2000 Hz with a 3600 s window; a replay mapping two devices to one point; a
  replay of a 2000 Hz recording with a 3600 s window): used to segfault in
  LiveSession::window;
- replays of recordings whose SamplingFrequency is 1e300 (used to crash) or
  1e-300 (used to busy-loop a core after one sample);
- a SamplingFrequency nested 80,000 levels deep in a dataset-level sidecar
  (used to overflow the stack) through MotionBIDSReader and the replay driver;
- a 1e400 in a calibration file through IMUCalibration (used to abort);
- a FIFO named *_motion.tsv / *.xbuscap given to the readers (used to block
  File > Open forever).

Each must end normally, with the stage's error naming the file and what is
wrong (the expected words below), and the pipeline usable afterwards."""
import os
import shutil
import subprocess
import sys
import tempfile
import textwrap

import imutest

check = imutest.Checker("test_hostile_inputs")
work = tempfile.mkdtemp(prefix="imu_hostile_")
recording = os.path.join(imutest.DATA_DIR, "virtual-subject", "sub-01", "motion",
                         "sub-01_task-B_tracksys-imu_motion.tsv")
pvpython = os.environ.get("IMU_PVPYTHON") or shutil.which("pvpython") or sys.executable


def dataset(name, rate, sidecar_extra=None, rows=20, points=("pelvis", "sternum")):
    """A tiny Motion-BIDS recording of IMUs on `points` at `rate` Hz;
    `sidecar_extra` replaces the sidecar's text."""
    motion_dir = os.path.join(work, name, "sub-01", "motion")
    os.makedirs(motion_dir, exist_ok=True)
    stem = os.path.join(motion_dir, "sub-01_task-t_tracksys-imu_")
    with open(os.path.join(work, name, "dataset_description.json"), "w") as f:
        f.write('{"Name": "hostile", "BIDSVersion": "1.9.0"}\n')
    channels = ["name\tcomponent\ttype\ttracked_point\tunits"]
    for p in points:
        for t, u in (("ACCEL", "m/s^2"), ("GYRO", "rad/s")):
            for c in "xyz":
                channels.append("%s_%s_%s\t%s\t%s\t%s\t%s" % (p, t, c, c, t, p, u))
    with open(stem + "channels.tsv", "w") as f:
        f.write("\n".join(channels) + "\n")
    with open(stem + "motion.tsv", "w") as f:
        for i in range(rows):
            f.write("\t".join(["0.1", "0", "9.8", "0", "0", "0"] * len(points)) + "\n")
    with open(stem + "motion.json", "w") as f:
        f.write(sidecar_extra if sidecar_extra is not None else
                '{"TaskName": "t", "SamplingFrequency": %s}\n' % rate)
    return stem + "motion.tsv"


def run_case(label, body, expect, timeout=120):
    """Runs `body` in its own pvpython process; it prints the errors the
    stages reported. Passes when the process ends by itself with status 0
    and its output holds every expected fragment."""
    script = os.path.join(work, label.replace(" ", "_") + ".py")
    with open(script, "w") as f:
        f.write(textwrap.dedent("""
            import sys
            sys.path.insert(0, %r)
            import imutest
            imutest.load_plugin(globals())
            from paraview import servermanager
            def messages(proxy):
                return imutest.Messages(proxy.GetClientSideObject())
            """ % os.path.dirname(os.path.abspath(__file__))))
        f.write(textwrap.dedent(body))
        f.write("\nprint('CASE DONE')\n")
    try:
        r = subprocess.run([pvpython, "--force-offscreen-rendering", script], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, timeout=timeout, text=True, errors="replace")
    except subprocess.TimeoutExpired:
        check.check(False, "%s: ended within %d s (it hung)" % (label, timeout))
        return
    out = r.stdout
    ok = check.check(r.returncode == 0 and "CASE DONE" in out,
                     "%s: the process ended normally (status %d)" % (label, r.returncode))
    for e in expect:
        check.check(e in out, "%s: the output says %r" % (label, e))
    if not ok or any(e not in out for e in expect):
        print(out[-3000:])


STATION = """
src = IMUBaseStation(%s)
fus = IMUOrientationFusion(Input=src)
skel = IMUSkeleton(Input=fus)
ms = messages(src)
mf = messages(fus)
msk = messages(skel)
skel.UpdatePipeline()
src.UpdatePipeline()
t = src.GetClientSideObject().GetOutputDataObject(0)
print("station errors:", ms.errors)
print("stage errors:", mf.errors + msk.errors + mf.warnings + msk.warnings)
print("rows:", t.GetNumberOfRows(), "streaming:", src.GetClientSideObject().IsStreaming())
assert not (mf.errors + msk.errors + mf.warnings + msk.warnings), "the stages after the station complained"
# The pipeline stays usable: fix the setting, stream again.
%s
"""

run_case("simulated 2000 Hz 3600 s window",
         STATION % ("Driver=0, Rate=2000.0, WindowLength=3600.0",
                    "src.WindowLength = 1.0\nskel.UpdatePipeline()\n"
                    "print('restarted:', src.GetClientSideObject().IsStreaming())\n"
                    "src.Streaming = 0\nsrc.UpdatePipeline()\n"),
         ["would not fit in memory", "rows: 0 streaming: False", "restarted: True"])

run_case("replay mapping two devices to one point",
         STATION % ("Driver=3, ReplayFileName=%r, Mapping='pelvis=x;sternum=x'" % recording, ""),
         ["two devices would be tracked point", "rows: 0 streaming: False"])

fast = dataset("fast", 2000, points=["p%d" % i for i in range(16)])  # 16 devices, as a full body
run_case("replay 2000 Hz with a 3600 s window",
         STATION % ("Driver=3, ReplayFileName=%r, WindowLength=3600.0" % fast, ""),
         ["would not fit in memory", "rows: 0 streaming: False"])

for rate, words in (("1e300", "SamplingFrequency must be a number of Hz in [0.001, 1e+06]"),
                    ("1e-300", "SamplingFrequency must be a number of Hz in [0.001, 1e+06]")):
    path = dataset("rate" + rate, rate)
    run_case("replay with SamplingFrequency " + rate,
             STATION % ("Driver=3, ReplayFileName=%r" % path, ""), [words, "rows: 0 streaming: False"],
             timeout=60)

deep = dataset("deep", 100)
with open(os.path.join(work, "deep", "task-t_tracksys-imu_motion.json"), "w") as f:
    f.write('{"SamplingFrequency": ' + "[" * 80000 + "100" + "]" * 80000 + "}\n")
run_case("sidecar nested 80,000 levels at the dataset root (reader)", """
r = MotionBIDSReader(FileName=%r)
m = messages(r)
r.UpdatePipeline()
print("reader errors:", m.errors)
print("rows:", r.GetClientSideObject().GetOutputDataObject(0).GetNumberOfRows())
""" % deep, ["task-t_tracksys-imu_motion.json:1:", "nested deeper than 64 levels", "rows: 0"])
run_case("sidecar nested 80,000 levels at the dataset root (replay)",
         STATION % ("Driver=3, ReplayFileName=%r" % deep, ""), ["nested deeper than 64 levels",
                                                                 "rows: 0 streaming: False"])

cal = os.path.join(work, "cal.json")
with open(cal, "w") as f:
    f.write('{"format": "IMUMotionCapture calibration", "version": 1, "sensors": {"pelvis": {"GYRO": '
            '{"method": "AutoStill", "unit": "rad/s", "offset": [0, 1e400, 0]}}}}\n')
run_case("calibration file with 1e400", """
r = MotionBIDSReader(FileName=%r)
c = IMUCalibration(Input=r, CalibrationFile=%r)
m = messages(c)
c.UpdatePipeline()
print("calibration errors:", m.errors)
""" % (recording, cal), ["cal.json: line 1, column", "1e400 is out of the range of a double"])

fifo_dir = os.path.join(work, "fifo", "sub-01", "motion")
os.makedirs(fifo_dir)
fifo_tsv = os.path.join(fifo_dir, "sub-01_task-t_tracksys-imu_motion.tsv")
fifo_cap = os.path.join(work, "fifo", "session.xbuscap")
os.mkfifo(fifo_tsv)
os.mkfifo(fifo_cap)
run_case("FIFOs named like recordings", """
import imumocap
print("can read tsv:", imumocap.vtkMotionBIDSReader().CanReadFile(%r))
print("can read cap:", imumocap.vtkXBusCaptureReader().CanReadFile(%r))
r = MotionBIDSReader(FileName=%r)
m = messages(r)
r.UpdatePipeline()
x = XBusCaptureReader(FileName=%r)
mx = messages(x)
x.UpdatePipeline()
print("reader errors:", m.errors + mx.errors)
""" % (fifo_tsv, fifo_cap, fifo_tsv, fifo_cap),
         ["can read tsv: 0", "can read cap: 0", "is a FIFO (named pipe), not a file"], timeout=60)

shutil.rmtree(work, ignore_errors=True)
check.done()
