"""Soak benchmark of the whole live pipeline (issue #11; a benchmark that prints
figures, not a test):

    IMUBaseStation (Simulated driver: the virtual subject's 16 sensors, Rate 1000 Hz,
    every sample through the XBus encoder and decoder, recording on)
      -> IMUButterworthFilter (causal) -> IMUOrientationFusion (online VQF, the
      default for a live table) -> IMUSkeleton

polled the way Examples/live_stream.py does it (every 50 ms: GetNeedsUpdate on the
station, then MarkModified and UpdatePipeline of the skeleton), for HOURS of stream
time at SPEED times real time (SimulatedSpeed). Prints at every INTERVAL seconds of
wall time: stream time, rows received vs. expected from the driver's clock, how far
behind, samples dropped / late / missing cells, rows recorded / held / not recorded,
resident memory, open file descriptors (/proc/self/fd) and threads (/proc/self/task),
and the median / max wall time of one update. At the end: the totals, and the
recording read back (rows counted in motion.tsv, n/a cells counted, the sidecar's
RecordingDuration and counters; with --read-back also through MotionBIDSReader, for
short runs: a one-hour file does not fit in memory as a table).

    IMU_BUILD_DIR=build pvpython Benchmarks/bench_live_soak.py --hours 1 --speed 4 --out /tmp/soak

A SPEED is sustained when the rows stay within a fraction of a second of the
driver's clock with nothing dropped or late; the exit status is 0 only if no sample
was dropped, late or missing and the recording holds every row.
"""
import argparse
import json
import os
import shutil
import statistics
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("--hours", type=float, default=1.0, help="stream time to run, in hours")
ap.add_argument("--speed", type=float, default=4.0, help="real-time factor of the simulated station")
ap.add_argument("--rate", type=float, default=1000.0, help="sensor rate (Hz)")
ap.add_argument("--window", type=float, default=10.0, help="WindowLength of the station (s)")
ap.add_argument("--task", type=int, default=1, help="SimulatedTask (1 = A, shoulder abduction)")
ap.add_argument("--interval", type=float, default=60.0, help="seconds of wall time between two reports")
ap.add_argument("--out", required=True, help="recording directory (emptied first)")
ap.add_argument("--keep", action="store_true", help="keep the recording (it is removed at the end otherwise)")
ap.add_argument("--read-back", action="store_true", help="also read the recording with MotionBIDSReader")
ap.add_argument("--build", default=os.environ.get("IMU_BUILD_DIR", os.path.join(here, "..", "build")))
args = ap.parse_args()

sys.path.insert(0, os.path.join(args.build, "lib", "python3", "dist-packages"))
import imumocap  # noqa: E402,F401  (before any proxy, so client-side objects have their type)
from paraview.simple import LoadPlugin  # noqa: E402
LoadPlugin(os.environ.get("IMU_PLUGIN") or os.path.join(
    args.build, "lib", "paraview-plugins", "IMUMotionCapture", "IMUMotionCapture.so"), remote=False, ns=globals())
from paraview import servermanager  # noqa: E402

PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE / 2**20


def count(folder):
    return len(os.listdir(folder))


def field(table, name, default="0"):
    a = table.GetFieldData().GetAbstractArray(name) if table else None
    return a.GetValue(0) if a is not None and a.GetNumberOfValues() > 0 else default


shutil.rmtree(args.out, ignore_errors=True)
os.makedirs(args.out)
target_rows = int(round(args.hours * 3600.0 * args.rate))
print("soak: 16 sensors x %g Hz, %g h of stream time (%d rows) at %gx real time, window %g s, recording to %s"
      % (args.rate, args.hours, target_rows, args.speed, args.window, args.out))
print("machine: %d cores, load average %s" % (os.cpu_count(), open("/proc/loadavg").read().split()[:3]))

src = IMUBaseStation(Driver=0, Rate=args.rate, SimulatedTask=args.task, SimulatedSpeed=args.speed,  # noqa: F821
                     SimulatedLoop=1, WindowLength=args.window, RecordingDirectory=args.out, Task="soak",
                     Streaming=1)
flt = IMUButterworthFilter(Input=src, Mode=0)  # noqa: F821  causal
fus = IMUOrientationFusion(Input=flt)  # noqa: F821  Default = VQF online on a live table
skel = IMUSkeleton(Input=fus)  # noqa: F821
station = src.GetClientSideObject()
skel_obj = skel.GetClientSideObject()
cpu0 = os.times()
t_setup = time.time()
skel.UpdatePipeline()  # starts streaming (the trial is simulated first)
if not station.IsStreaming():
    sys.exit("the station did not start")
t_start = time.time()
print("set-up (trial simulated, first update): %.1f s; RSS %.1f MB, %d fds, %d threads"
      % (t_start - t_setup, rss_mb(), count("/proc/self/fd"), count("/proc/self/task")))

header = ("wall_s stream_s rows expected behind_s dropped late missing recorded held not_rec "
          "rss_MB fds threads upd_med_ms upd_max_ms updates")
print(header)
costs = []
updates = 0
first_row_wall = None
rows = 0
worst_behind = 0.0
samples = []  # (rss, fds, threads) at each report
next_report = time.time() + args.interval
while rows < target_rows:
    time.sleep(0.05)  # the GUI's live-source interval
    if station.GetNeedsUpdate():
        t0 = time.perf_counter()
        src.MarkModified(src)
        skel.UpdatePipeline()
        costs.append(time.perf_counter() - t0)
        updates += 1
    rows = station.GetSessionSamples()
    now = time.time()
    if first_row_wall is None and rows > 0:
        first_row_wall = now - rows / (args.rate * args.speed)
    expected = (now - first_row_wall) * args.rate * args.speed if first_row_wall else 0.0
    worst_behind = max(worst_behind, (expected - rows) / (args.rate * args.speed))
    if now >= next_report or rows >= target_rows:
        next_report = now + args.interval
        table = station.GetOutputDataObject(0)
        r, f, t = rss_mb(), count("/proc/self/fd"), count("/proc/self/task")
        samples.append((r, f, t))
        print("%6.0f %8.1f %9d %9.0f %7.3f %s %s %s %s %s %s %7.1f %4d %4d %7.2f %7.1f %6d" % (
            now - t_start, rows / args.rate, rows, expected, (expected - rows) / (args.rate * args.speed),
            field(table, "LiveSamplesDropped"), field(table, "LiveLateSamples"), field(table, "LiveMissingCells"),
            field(table, "LiveRowsRecorded"), field(table, "LiveRowsHeld"), field(table, "LiveRowsNotRecorded"),
            r, f, t, 1000 * statistics.median(costs) if costs else 0.0, 1000 * max(costs) if costs else 0.0,
            updates), flush=True)
        costs = costs[-2000:]  # the median over the recent updates

wall = time.time() - t_start
src.Streaming = 0  # stops the driver, completes the rows, finalises the recording
skel.UpdatePipeline()
cpu1 = os.times()
table = station.GetOutputDataObject(0)
angles = skel_obj.GetOutputDataObject(1)
total = station.GetSessionSamples()
received = int(field(table, "LiveSamplesReceived"))
dropped = int(field(table, "LiveSamplesDropped"))
late = int(field(table, "LiveLateSamples"))
missing = int(field(table, "LiveMissingCells"))
recorded = int(field(table, "LiveRowsRecorded"))
not_recorded = int(field(table, "LiveRowsNotRecorded"))
print()
print("streamed %.3f h of stream time in %.1f s of wall time (%.2fx real time asked %gx); %d updates"
      % (total / args.rate / 3600.0, wall, total / args.rate / wall, args.speed, updates))
print("CPU: user %.1f s, system %.1f s (%.2f cores on average)"
      % (cpu1.user - cpu0.user, cpu1.system - cpu0.system,
         (cpu1.user - cpu0.user + cpu1.system - cpu0.system) / wall))
print("rows %d, samples received %d (16 x rows = %d), dropped %d, late %d, missing cells %d, packet errors %s"
      % (total, received, 16 * total, dropped, late, missing, field(table, "LivePacketErrors")))
print("worst lag behind the driver's clock: %.3f s of stream time" % worst_behind)
print("skeleton joint-angle rows in the last window: %d" % angles.GetNumberOfRows())
if samples:
    rs, fs, ts = zip(*samples)
    print("RSS min / first / last / max: %.1f / %.1f / %.1f / %.1f MB" % (min(rs), rs[0], rs[-1], max(rs)))
    print("fds min / max: %d / %d; threads min / max: %d / %d" % (min(fs), max(fs), min(ts), max(ts)))

# The recording, read back without loading it: rows (lines), n/a cells, sidecar.
path = station.GetRecordingFile()
lines = na = 0
t_read = time.time()
with open(path, "rb") as f:
    for chunk in iter(lambda: f.read(1 << 24), b""):
        lines += chunk.count(b"\n")
        na += chunk.count(b"n/a")
size = os.path.getsize(path)
with open(path[:-4] + ".json") as f:
    sidecar = json.load(f)
# the project's counts BIDS has no key for sit beside the sidecar (imu::bids::write)
extras_path = path[:-len("_motion.tsv")] + "_imumocap.json"
if os.path.exists(extras_path):
    with open(extras_path) as f:
        sidecar.update({k: v for k, v in json.load(f).items() if k not in sidecar})
print("recording %s: %.2f GB, %d rows, %d n/a cells (read back in %.1f s)"
      % (os.path.basename(path), size / 1e9, lines, na, time.time() - t_read))
print("sidecar: RecordingDuration %s s, LiveRowsRecorded %s, LiveRowsNotRecorded %s, LiveSessionSamples %s"
      % (sidecar.get("RecordingDuration"), sidecar.get("LiveRowsRecorded"), sidecar.get("LiveRowsNotRecorded"),
         sidecar.get("LiveSessionSamples")))
ok = (dropped == 0 and late == 0 and missing == 0 and received == 16 * total and lines == total and
      recorded == total and not_recorded == 0 and na == 0)
if args.read_back:
    rec = servermanager.Fetch(MotionBIDSReader(FileName=path))  # noqa: F821
    print("MotionBIDSReader: %d rows, %d columns" % (rec.GetNumberOfRows(), rec.GetNumberOfColumns()))
    ok = ok and rec.GetNumberOfRows() == total
if not args.keep:
    shutil.rmtree(args.out, ignore_errors=True)
print("result:", "every sample received and recorded" if ok else "SAMPLES LOST (see above)")
sys.exit(0 if ok else 1)
