"""The IMUBaseStation live source with the Delsys Trigno driver (Driver = 2),
end to end through ParaView: the command-line Trigno Control Utility emulator
(<build>/bin/imu_trigno_emulator) runs as a separate process on loopback, the
proxy connects to the ports it prints, and the source is polled the way
ParaView's GUI does (GetNeedsUpdate on the client-side object, then
MarkModified + UpdatePipeline).

Checked:
- the tool: --help says what it is for, a bad option exits 2;
- the window's columns are exactly time + <point>_ACCEL of the paired slots,
  mapped by the Mapping property (trigno3=forearm_left) and by order onto the
  thesis's points; every cell equals the emulator's documented generator,
  re-implemented here from imu/live/trigno/Trigno.h (frame k, slot n: x = (k mod 4096)/64,
  y = n/16, z = -1 g, sent as float32, times 9.80665 in double), frame k being
  session sample k; time = index / rate; SamplingFrequency = the rate;
- a connection dropped by the emulator (--drop-after) is a DeviceLost warning
  and, after the reconnection, a DeviceRejoined warning, never an error: the
  source keeps streaming, the frames before the drop are exact, the time away
  is missing cells (NaN), and after the rejoin each row is the next generated
  frame;
- fixed ports through the tool's relay (--port N: command N, EMG N+1, aux
  N+2), with a 1.6 s stall: one Timeout warning naming the data port, no
  error, and every row is the generated frame across the stall (the
  emulator's frame clock pauses); the emulator exits 0 on SIGTERM;
- a port nobody listens on: an error naming host:port, Streaming off, no update;
- the emulator exits 0 when its stdin closes (it is killed in `finally` anyway).
"""
import os
import re
import select
import signal
import socket
import subprocess
import time

import imutest

try:
    import numpy as np
except ImportError:
    imutest.skip("numpy not available")

EMULATOR = os.path.join(imutest.BUILD_DIR, "bin", "imu_trigno_emulator")
if not os.access(EMULATOR, os.X_OK):
    imutest.skip("no emulator binary at %s" % EMULATOR)

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402
from vtk.numpy_interface import dataset_adapter as dsa  # noqa: E402
from vtkmodules.util.misc import calldata_type  # noqa: E402
from vtkmodules.util.vtkConstants import VTK_STRING  # noqa: E402

check = imutest.Checker("test_base_station_trigno")
RATE = 100.0
G = 9.80665  # standard gravity: the Trigno accelerometers report g
out_dir = os.path.join(imutest.OUTPUT_DIR, "base_station_trigno")


def expected_acc(frames, slot):
    """The emulator's default generator, from its documentation in imu/live/trigno/Trigno.h:
    x = (k mod 4096) / 64, y = sensor / 16, z = -1 (g), as float32 on the wire;
    the driver converts the float32 value to m/s^2 in double precision."""
    k = np.asarray(frames, dtype=np.int64)
    g = np.empty((k.size, 3), dtype=np.float32)
    g[:, 0] = (k % 4096).astype(np.float32) / np.float32(64.0)
    g[:, 1] = np.float32(slot) / np.float32(16.0)
    g[:, 2] = np.float32(-1.0)
    return g.astype(np.float64) * G


def field(table, name):
    a = table.GetFieldData().GetAbstractArray(name)
    if a is None or a.GetNumberOfTuples() == 0:
        return None
    return a.GetValue(0) if hasattr(a, "GetValue") and a.GetNumberOfComponents() == 1 else a.GetTuple(0)


class Messages:
    """Collects a VTK object's warnings and errors (its Warning/ErrorEvent
    observers receive the message text; with an observer VTK does not print it)."""

    def __init__(self, obj):
        self.warnings = []
        self.errors = []

        @calldata_type(VTK_STRING)
        def on_warning(caller, event, text):
            self.warnings.append(text)

        @calldata_type(VTK_STRING)
        def on_error(caller, event, text):
            self.errors.append(text)

        # Keep the callables alive as long as the observers.
        self._callbacks = (on_warning, on_error)
        obj.AddObserver("WarningEvent", on_warning)
        obj.AddObserver("ErrorEvent", on_error)


running = []


def start_emulator(*args):
    """Starts the emulator, returns (process, command port, aux port, emg port)."""
    proc = subprocess.Popen([EMULATOR, "--watch-stdin"] + list(args), stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, universal_newlines=True)
    running.append(proc)
    ready, _, _ = select.select([proc.stdout], [], [], 10.0)
    line = proc.stdout.readline() if ready else ""
    m = re.match(r"^command (\d+) aux (\d+) emg (\d+)$", line.strip())
    if not m:
        raise RuntimeError("the emulator printed %r instead of its ports" % line)
    return proc, int(m.group(1)), int(m.group(2)), int(m.group(3))


def stop_emulator(proc):
    """Closes the emulator's stdin (it exits); returns its exit code."""
    try:
        proc.stdin.close()
        return proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        return None


def poll(src, obj, until, seconds=20.0):
    """Polls like the GUI until `until(table)` or `seconds` of wall time; calls
    `each(table)` on every update. Returns the number of updates."""
    updates = 0
    t_end = time.time() + seconds
    while time.time() < t_end:
        time.sleep(0.05)
        if not obj.GetNeedsUpdate():
            if not obj.IsStreaming():
                break
            continue
        src.MarkModified(src)
        src.UpdatePipeline()
        updates += 1
        table = servermanager.Fetch(src)
        if until(table, updates):
            break
    return updates


try:
    # --- the tool itself ---------------------------------------------------
    h = subprocess.run([EMULATOR, "--help"], stdout=subprocess.PIPE, universal_newlines=True, timeout=10)
    check.check(h.returncode == 0 and "without the hardware" in h.stdout and "--drop-after" in h.stdout,
                "--help explains the tool (exit %d)" % h.returncode)
    b = subprocess.run([EMULATOR, "--paired", "17"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       universal_newlines=True, timeout=10)
    check.check(b.returncode == 2 and "--paired" in b.stderr, "a bad option exits 2 naming it (%d)" % b.returncode)

    # --- streaming: three paired slots at 100 Hz -----------------------------
    slots = (1, 3, 5)
    # trigno3 by the mapping; the others by order onto the thesis's points.
    points = {1: "pelvis", 3: "forearm_left", 5: "shoulder_left"}
    proc, cmd_port, aux_port, emg_port = start_emulator("--paired", "1,3,5", "--rate", "%g" % RATE)
    check.check(len({cmd_port, aux_port, emg_port}) == 3, "three distinct ports")
    src = IMUBaseStation(Driver=2, TrignoIMU=0, TrignoHost="127.0.0.1", TrignoCommandPort=cmd_port,  # noqa: F821
                         TrignoDataPort=aux_port, Mapping="trigno3=forearm_left", WindowLength=1.0,
                         MaxLag=1.0, Streaming=1)
    obj = src.GetClientSideObject()
    msgs = Messages(obj)
    src.UpdatePipeline()
    check.check(obj.IsStreaming(), "streaming after the first update (errors: %s)" % msgs.errors)
    session_id = obj.GetSessionId()
    state = {"last_first": -1, "last_total": 0, "bad_values": 0, "bad_time": 0, "rows_checked": 0,
             "columns": None}

    def check_window(table, updates):
        w = dsa.WrapDataObject(table)
        first = int(field(table, "LiveFirstSample"))
        total = int(field(table, "LiveSessionSamples"))
        rows = table.GetNumberOfRows()
        names = sorted(table.GetColumnName(i) for i in range(table.GetNumberOfColumns()))
        if state["columns"] is None:
            state["columns"] = names
        check.check(names == state["columns"], "the same columns on every update")
        check.check(field(table, "LiveStream") == "1", "LiveStream flag")
        check.check(field(table, "LiveSessionId") == session_id, "one session id while streaming")
        check.check(first >= state["last_first"] and total >= state["last_total"], "the window only moves forward")
        check.check(rows == total - first and rows <= 100, "rows %d = %d - %d, at most 1 s" % (rows, total, first))
        fs = field(table, "SamplingFrequency")
        fs = fs[0] if isinstance(fs, tuple) else fs
        check.check(fs is not None and abs(float(fs) - RATE) <= 1e-9 * RATE, "SamplingFrequency %s" % (fs,))
        if rows:
            idx = first + np.arange(rows)
            if not np.allclose(np.asarray(w.RowData["time"]), idx / RATE, rtol=0, atol=1e-12):
                state["bad_time"] += 1
            for s in slots:
                name = points[s] + "_ACCEL"
                if name not in w.RowData.keys():
                    continue  # the column check reports it
                got = np.asarray(w.RowData[name])
                # Frame k of the emulator is session sample k (the first
                # connection starts at frame 0; TCP loses nothing).
                state["bad_values"] += int(np.count_nonzero(np.any(got != expected_acc(idx, s), axis=1)))
            state["rows_checked"] += rows * len(slots)
        state["last_first"], state["last_total"] = first, total
        return total >= 2 * RATE and updates >= 5

    updates = poll(src, obj, check_window)
    print("streaming: %d updates, %d rows, %d point-rows compared" % (updates, state["last_total"], state["rows_checked"]))
    # time and <point>_ACCEL for the three mapped points; the session may add
    # <point>_GYRO / _MAGN columns (the contract's layout), which must then be
    # entirely missing: a Trigno sends no gyroscope or magnetometer.
    cols = state["columns"] or []
    accel = sorted(c for c in cols if c.endswith("_ACCEL"))
    check.check("time" in cols and accel == sorted(points[s] + "_ACCEL" for s in slots),
                "columns: time + %s (got %s)" % (accel, cols))
    extra = [c for c in cols if c != "time" and not c.endswith("_ACCEL")]
    check.check(all(c.rsplit("_", 1)[0] in points.values() and c.rsplit("_", 1)[1] in ("GYRO", "MAGN")
                    for c in extra), "no other columns than GYRO/MAGN of the points (%s)" % extra)
    last_table = servermanager.Fetch(src)
    check.check(all(np.all(np.isnan(np.asarray(dsa.WrapDataObject(last_table).RowData[c]))) for c in extra),
                "GYRO/MAGN are missing cells, never invented (%s)" % extra)
    check.check(updates >= 5, "at least 5 live updates (got %d)" % updates)
    check.check(state["last_total"] >= 2 * RATE, "2 s of rows streamed (%d)" % state["last_total"])
    check.check(state["last_first"] > 0, "the window moved on (LiveFirstSample %d)" % state["last_first"])
    check.check(state["rows_checked"] > 0 and state["bad_values"] == 0,
                "every cell equals the emulator's generator (%d bad of %d point-rows)"
                % (state["bad_values"], state["rows_checked"]))
    check.check(state["bad_time"] == 0, "time = sample index / rate")
    check.check(not msgs.errors and not msgs.warnings, "no warning or error while streaming (%s %s)"
                % (msgs.warnings, msgs.errors))
    src.Streaming = 0
    src.UpdatePipeline()
    check.check(not obj.IsStreaming(), "stopped")
    check.check(stop_emulator(proc) == 0, "the emulator exits 0 when its stdin closes")

    # --- a dropped connection: a warning, then streaming again ---------------
    drop_after = 60
    proc, cmd_port, aux_port, _ = start_emulator("--paired", "2,4", "--rate", "%g" % RATE,
                                                 "--drop-after", str(drop_after))
    src2 = IMUBaseStation(Driver=2, TrignoIMU=0, TrignoCommandPort=cmd_port, TrignoDataPort=aux_port,  # noqa: F821
                          WindowLength=10.0, MaxLag=0.25, Streaming=1)
    obj2 = src2.GetClientSideObject()
    msgs2 = Messages(obj2)
    src2.UpdatePipeline()
    check.check(obj2.IsStreaming(), "drop scenario: streaming (errors: %s)" % msgs2.errors)
    last = {"table": None}

    def until_rejoined(table, updates):
        last["table"] = table
        if not any("DeviceRejoined" in m for m in msgs2.warnings) or table.GetNumberOfRows() <= drop_after + 1:
            return False
        # Until 120 complete rows arrived after the rejoin, however long the gap.
        acc = np.asarray(dsa.WrapDataObject(table).RowData["sternum_ACCEL"])[drop_after + 1:]
        return int(np.count_nonzero(~np.any(np.isnan(acc), axis=1))) >= 120

    poll(src2, obj2, until_rejoined)
    lost = [m for m in msgs2.warnings if "DeviceLost" in m]
    back = [m for m in msgs2.warnings if "DeviceRejoined" in m]
    check.check(len(lost) == 1 and "127.0.0.1:%d" % cmd_port in lost[0],
                "one DeviceLost warning naming the station (%s)" % msgs2.warnings)
    check.check(len(back) == 1, "one DeviceRejoined warning (%s)" % msgs2.warnings)
    check.check(not msgs2.errors, "a dropped connection is no error (%s)" % msgs2.errors)
    check.check(obj2.IsStreaming(), "still streaming after the drop")
    table = last["table"]
    check.check(table is not None and int(field(table, "LiveFirstSample")) == 0, "the 10 s window holds the session")
    if table is not None:
        w = dsa.WrapDataObject(table)
        rows = table.GetNumberOfRows()
        for s, p in ((2, "pelvis"), (4, "sternum")):
            got = np.asarray(w.RowData[p + "_ACCEL"])
            before = got[:drop_after + 1]
            check.check(np.array_equal(before, expected_acc(np.arange(drop_after + 1), s)),
                        "%s: frames 0..%d before the drop are exact" % (p, drop_after))
            filled = ~np.any(np.isnan(got), axis=1)
            # The time away (reconnection after 0.5 s) is missing, not invented:
            # the rows right after the drop are NaN, then the stream resumes.
            after = np.flatnonzero(filled[drop_after + 1:]) + drop_after + 1
            r0 = int(after[0]) if after.size else rows
            print("%s: frames 0..%d, then %d missing rows, then %d rows from frame %s"
                  % (p, drop_after, r0 - (drop_after + 1), (int(after[-1]) + 1 - r0) if after.size else 0,
                     int(round(got[r0, 0] / G * 64.0)) if after.size else None))
            check.check(r0 - (drop_after + 1) >= 10, "%s: %d missing rows after the drop"
                        % (p, r0 - (drop_after + 1)))
            # Up to the last filled row every row after the rejoin is the next
            # generated frame (TCP loses nothing; the frame number is read from x,
            # an exact multiple of 1/64 g).
            r1 = int(after[-1]) + 1 if after.size else rows
            check.check(r1 - r0 >= 100 and bool(np.all(filled[r0:r1])),
                        "%s: %d rows after the rejoin, none missing" % (p, r1 - r0))
            if r1 > r0:
                k0 = int(round(got[r0, 0] / G * 64.0))
                check.check(k0 > drop_after and np.array_equal(got[r0:r1], expected_acc(k0 + np.arange(r1 - r0), s)),
                            "%s: after the rejoin every row is the next frame (from frame %d)" % (p, k0))
    src2.Streaming = 0
    src2.UpdatePipeline()
    check.check(not obj2.IsStreaming(), "drop scenario: stopped")
    check.check(stop_emulator(proc) == 0, "the emulator exits 0 after the drop scenario")

    # --- fixed ports (the tool's relay, --port) and a stall ------------------
    # Three consecutive ports below the ephemeral range, free when probed.
    proc = None
    for base in (23040, 24040, 25040, 26040, 27040):
        try:
            probes = []
            for q in range(3):
                sk = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
                probes.append(sk)
                sk.bind(("127.0.0.1", base + q))
        except OSError:
            continue
        finally:
            for sk in probes:
                sk.close()
        try:
            proc, cmd_port, aux_port, emg_port = start_emulator(
                "--port", str(base), "--paired", "7", "--rate", "%g" % RATE,
                "--stall-after", "30", "--stall-seconds", "1.6")
            break
        except RuntimeError:
            proc = None  # taken meanwhile: try the next base
    check.check(proc is not None, "the emulator listens on fixed ports")
    if proc is not None:
        check.check((cmd_port, aux_port, emg_port) == (base, base + 2, base + 1),
                    "fixed ports: command N, EMG N+1, aux N+2 (%d %d %d)" % (cmd_port, aux_port, emg_port))
        src3 = IMUBaseStation(Driver=2, TrignoIMU=0, TrignoCommandPort=cmd_port, TrignoDataPort=aux_port,  # noqa: F821
                              WindowLength=10.0, Streaming=1)
        obj3 = src3.GetClientSideObject()
        msgs3 = Messages(obj3)
        src3.UpdatePipeline()
        check.check(obj3.IsStreaming(), "relayed: streaming (errors: %s)" % msgs3.errors)
        last3 = {"table": None}

        def until_resumed(table, updates):
            last3["table"] = table
            return any("Timeout" in m for m in msgs3.warnings) and \
                int(field(table, "LiveSessionSamples")) >= 30 + 50

        poll(src3, obj3, until_resumed)
        timeouts = [m for m in msgs3.warnings if "Timeout" in m]
        check.check(len(timeouts) == 1 and "127.0.0.1:%d" % aux_port in timeouts[0],
                    "a stall of 1.6 s is one Timeout warning naming the data port (%s)" % msgs3.warnings)
        check.check(not msgs3.errors and obj3.IsStreaming(), "a stall is no error (%s)" % msgs3.errors)
        t3 = last3["table"]
        if t3 is not None:
            got = np.asarray(dsa.WrapDataObject(t3).RowData["pelvis_ACCEL"])
            n3 = int(np.flatnonzero(~np.any(np.isnan(got), axis=1))[-1]) + 1 if t3.GetNumberOfRows() else 0
            print("relayed with a stall: %d rows" % n3)
            # The frame clock pauses during the stall: no frame is lost, the
            # rows go on with the next frame through the relay.
            check.check(n3 >= 80 and int(field(t3, "LiveFirstSample")) == 0 and
                        np.array_equal(got[:n3], expected_acc(np.arange(n3), 7)),
                        "relayed: every row is the generated frame, across the stall (%d rows)" % n3)
        src3.Streaming = 0
        src3.UpdatePipeline()
        proc.send_signal(signal.SIGTERM)
        try:
            rc = proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            rc = None
        check.check(rc == 0, "the emulator exits 0 on SIGTERM (%s)" % rc)

    # --- a refused port: an error naming it, Streaming off -------------------
    probe = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    probe.bind(("127.0.0.1", 0))
    free_port = probe.getsockname()[1]
    probe.close()  # nothing listens there now
    bad = IMUBaseStation(Driver=2, TrignoIMU=0, TrignoCommandPort=free_port, TrignoDataPort=free_port)  # noqa: F821
    bad_obj = bad.GetClientSideObject()
    bad_msgs = Messages(bad_obj)
    bad.UpdatePipeline()
    check.check(len(bad_msgs.errors) == 1 and "127.0.0.1:%d" % free_port in bad_msgs.errors[0]
                and "Cannot start streaming" in bad_msgs.errors[0],
                "a refused port is an error naming host:port (%s)" % bad_msgs.errors)
    check.check(not bad_obj.IsStreaming() and bad_obj.GetStreaming(),
                "not streaming after the refusal; Streaming stays requested (the next Apply tries again)")
    check.check(not bad_obj.GetNeedsUpdate(), "nothing to update")
    check.check(servermanager.Fetch(bad).GetNumberOfRows() == 0, "an empty table")
finally:
    for p in running:
        if p.poll() is None:
            p.kill()
            p.wait()

check.done()
