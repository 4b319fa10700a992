"""Stream from an IMU base station, record N seconds as Motion-BIDS, stop.

    pvpython Examples/live_stream.py --seconds 10 --out /tmp/live [--driver simulated|usb|trigno|replay]
             [--replay FILE_motion.tsv] [--rate 60] [--build BUILD_DIR]

pvpython does not poll live sources the way the GUI does, so this script is
the poll loop: every 50 ms it asks the source whether samples arrived
(GetNeedsUpdate on the client-side object) and, if so, marks the proxy
modified and updates the pipeline, here source -> causal Butterworth.
"""
import argparse
import os
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("--seconds", type=float, default=10.0, help="how long to stream and record")
ap.add_argument("--out", required=True, help="root folder of the Motion-BIDS dataset to record into")
ap.add_argument("--driver", choices=["simulated", "usb", "trigno", "replay"], default="simulated")
ap.add_argument("--replay", default="", help="the _motion.tsv to replay (--driver replay)")
ap.add_argument("--rate", type=float, default=60.0, help="sensor rate in Hz (simulated, usb)")
ap.add_argument("--build", default=os.environ.get("IMU_BUILD_DIR", os.path.join(here, "..", "build")))
args = ap.parse_args()

# The plugin and its Python package (imported first, so client-side objects
# come back as vtkIMUBaseStation and not as their base class).
sys.path.insert(0, os.path.join(args.build, "lib", "python3", "dist-packages"))
import imumocap  # noqa: E402,F401
from paraview.simple import LoadPlugin  # noqa: E402
plugin = os.environ.get("IMU_PLUGIN") or os.path.join(
    args.build, "lib", "paraview-plugins", "IMUMotionCapture", "IMUMotionCapture.so")
LoadPlugin(plugin, remote=False, ns=globals())

drivers = {"simulated": 0, "usb": 1, "trigno": 2, "replay": 3}
src = IMUBaseStation(Driver=drivers[args.driver], Rate=args.rate,  # noqa: F821 (from the plugin)
                     ReplayFileName=args.replay, RecordingDirectory=args.out, Streaming=1)
smooth = IMUButterworthFilter(Input=src, Mode=0)  # noqa: F821 causal: only new samples are filtered
smooth.UpdatePipeline()  # the first update starts streaming
station = src.GetClientSideObject()
if not station.IsStreaming():
    sys.exit("the base station did not start (see the error above)")
print("streaming session", station.GetSessionId())

t_end = time.time() + args.seconds
next_report = time.time() + 1.0
while time.time() < t_end:
    time.sleep(0.05)  # the GUI's live-source interval
    if station.GetNeedsUpdate():  # drains the queue; True when rows arrived
        src.MarkModified(src)
        smooth.UpdatePipeline()
    if time.time() >= next_report:
        next_report += 1.0
        print("  %d samples so far" % station.GetSessionSamples())

src.Streaming = 0  # stops the driver and finalises the recording
smooth.UpdatePipeline()
print("recorded %d samples to %s" % (station.GetSessionSamples(), station.GetRecordingFile()))
