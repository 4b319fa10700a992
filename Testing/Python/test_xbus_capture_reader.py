"""XBus capture reader (*.xbuscap) through the ParaView proxy and the wrapped class.

The capture bytes are written here with struct, and the XBus framing (preamble,
length, checksum) and MTData2 items are encoded by this test itself from the
protocol facts, independently of the C++ codec. Values are multiples of 1/8
(exact in float32 and fixed 12.20), so the decoded table must equal them."""
import json
import math
import os
import shutil
import struct
import tempfile

import imutest
from imutest import Checker

imutest.load_plugin(globals())

from paraview import servermanager  # noqa: E402
import imumocap  # noqa: E402
from vtkmodules.vtkCommonCore import vtkCommand  # noqa: E402

c = Checker("test_xbus_capture_reader")
RATE = 100.0
PACKETS = 60


def xbus_frame(mid, payload):
    """FA FF MID LEN payload CS; CS makes BID..CS sum to 0 mod 256."""
    if len(payload) < 255:
        body = bytes([0xFF, mid, len(payload)]) + payload
    else:
        body = bytes([0xFF, mid, 0xFF, len(payload) >> 8, len(payload) & 0xFF]) + payload
    return b"\xfa" + body + bytes([(-sum(body)) % 256])


def item(data_id, data):
    return struct.pack(">HB", data_id, len(data)) + data


def value(device, packet, comp):
    return device * 10.0 + packet * 0.125 + comp * 0.5 - 4.0


def mtdata2(device, packet, counter, fixed=False, quat=None):
    acc = [value(device, packet, k) for k in range(3)]
    gyr = [value(device, packet, k + 3) for k in range(3)]
    mag = [value(device, packet, k + 6) for k in range(3)]
    p = item(0x1020, struct.pack(">H", counter))
    if fixed:
        # Acceleration as fixed-point 12.20 (id low bits 01): int32 of value * 2^20.
        p += item(0x4021, struct.pack(">3i", *[int(round(v * 2 ** 20)) for v in acc]))
    else:
        p += item(0x4020, struct.pack(">3f", *acc))
    p += item(0x8020, struct.pack(">3f", *gyr))
    p += item(0xC020, struct.pack(">3f", *mag))
    if quat is not None:
        p += item(0x2010, struct.pack(">4f", *quat))
    return xbus_frame(0x36, p)


def record(device, host_time, data):
    return struct.pack("<HdI", device, host_time, len(data)) + data


def capture_header(devices):
    header = {"format": "xbuscap", "version": 1, "rate": RATE, "magUnit": "a.u.", "sessionStart": 500.0,
              "devices": devices}
    return b"XBUSCAP 1\n" + json.dumps(header).encode() + b"\n"


DEVICES = [{"id": "00B41001", "point": "pelvis", "product": "MTi-30"},
           {"id": "00B41002", "point": "foot_left", "product": "MTi-3"}]
QUAT = (0.5, -0.5, 0.5, 0.5)
BAD_PACKET = 17       # device 0: this frame's checksum is broken
LOST = (30, 31)       # device 1: these packets never sent (counter gap of 2)


def build_capture():
    out = bytearray(capture_header(DEVICES))
    records = []
    for p in range(PACKETS):
        t = 500.0 + p / RATE
        f0 = bytearray(mtdata2(0, p, (65530 + p) % 65536, quat=QUAT))  # counter wraps at 65535
        if p == BAD_PACKET:
            f0[-1] ^= 0x5A
        # Split device 0's frame over two records, as USB transfers may.
        records.append(record(0, t, bytes(f0[:9])))
        records.append(record(0, t, bytes(f0[9:])))
        if p not in LOST:
            records.append(record(1, t, mtdata2(1, p, 1000 + p, fixed=True)))
    for r in records:
        out += r
    return bytes(out), len(records[-1])


tmp = tempfile.mkdtemp(prefix="imu_xbuscap_py_")
PATH = os.path.join(tmp, "session.xbuscap")
data, last_record = build_capture()
with open(PATH, "wb") as f:
    f.write(data)

# --- the proxy -------------------------------------------------------------
r = XBusCaptureReader(FileName=PATH)
r.UpdatePipeline()
t = servermanager.Fetch(r)
c.check(t.GetClassName() == "vtkTable", "output is a vtkTable")
c.check(t.GetNumberOfRows() == PACKETS, "%d rows (%d)" % (PACKETS, t.GetNumberOfRows()))
names = [t.GetColumnName(i) for i in range(t.GetNumberOfColumns())]
c.check(names == ["time", "pelvis_ACCEL", "pelvis_GYRO", "pelvis_MAGN", "pelvis_ORNT",
                  "foot_left_ACCEL", "foot_left_GYRO", "foot_left_MAGN"], "columns %s" % names)
time = t.GetColumnByName("time")
c.check(all(time.GetValue(i) == i / RATE for i in range(PACKETS)), "time = row / 100 Hz")

ok = True
for d, point in enumerate(["pelvis", "foot_left"]):
    cols = [t.GetColumnByName(point + s) for s in ("_ACCEL", "_GYRO", "_MAGN")]
    for p in range(PACKETS):
        gone = (d == 0 and p == BAD_PACKET) or (d == 1 and p in LOST)
        for k, col in enumerate(cols):
            for j in range(3):
                v = col.GetComponent(p, j)
                if gone:
                    ok = ok and math.isnan(v)
                else:
                    ok = ok and v == value(d, p, 3 * k + j)
c.check(ok, "every decoded value equals the value encoded (NaN where lost or corrupted)")
q = t.GetColumnByName("pelvis_ORNT")
c.check([q.GetComponentName(i) for i in range(4)] == ["w", "x", "y", "z"], "ORNT w,x,y,z")
c.check(tuple(q.GetComponent(5, i) for i in range(4)) == QUAT, "quaternion as sent")

fd = t.GetFieldData()
c.check(fd.GetArray("SamplingFrequency").GetValue(0) == RATE, "SamplingFrequency")
units = fd.GetAbstractArray("Units")
unit_of = {units.GetValue(2 * i): units.GetValue(2 * i + 1) for i in range(units.GetNumberOfTuples())}
c.check(unit_of.get("pelvis_MAGN") == "a.u." and unit_of.get("foot_left_GYRO") == "rad/s", "units %s" % unit_of)
pts = fd.GetAbstractArray("XBusDecoderPoints")
counters = fd.GetArray("XBusDecoderCounters")
comp = {counters.GetComponentName(i): i for i in range(counters.GetNumberOfComponents())}
c.check(pts.GetValue(0) == "pelvis" and pts.GetValue(1) == "foot_left", "decoder points")


def counter(device, name):
    return int(counters.GetComponent(device, comp[name]))


c.check(counter(0, "badChecksum") == 1, "the corrupted frame counted (%d)" % counter(0, "badChecksum"))
c.check(counter(0, "samples") == PACKETS - 1 and counter(1, "samples") == PACKETS - 2, "samples per device")
c.check(counter(0, "records") == 2 * PACKETS, "records of device 0")
c.check(counter(1, "badChecksum") == 0 and counter(1, "malformedData") == 0, "device 1 clean")
asm = fd.GetArray("XBusAssemblerCounters")
# gaps: 1 on device 0 (the dropped frame), 2 on device 1.
c.check(int(asm.GetComponent(0, 0)) == 3, "gapSamples 3 (%d)" % asm.GetComponent(0, 0))
c.check(int(asm.GetComponent(0, 2)) == 3, "missingCells 3")
c.check(fd.GetArray("XBusCaptureCutOff").GetValue(0) == 0, "not cut off")
mn = fd.GetAbstractArray("MissingSamplesChannel")
mc = fd.GetArray("MissingSamplesCount")
missing = {mn.GetValue(i): int(mc.GetValue(i)) for i in range(mn.GetNumberOfValues())}
c.check(missing.get("foot_left_ACCEL_x") == 2 and missing.get("foot_left_MAGN_z") == 2
        and missing.get("pelvis_ORNT_w") == 1 and "pelvis_ORNT_x" in missing, "missing %s" % missing)

factory = servermanager.vtkSMProxyManager.GetProxyManager().GetReaderFactory()
possible = factory.GetPossibleReaders(PATH, servermanager.ActiveConnection.Session)
possible = [possible.GetString(i) for i in range(possible.GetLength())]
c.check("XBusCaptureReader" in possible, "XBusCaptureReader offered for *.xbuscap (%s)" % possible)

# --- a capture killed mid-record: read up to the last whole record ----------
CUT = os.path.join(tmp, "killed.xbuscap")
with open(CUT, "wb") as f:
    f.write(data[:len(data) - last_record + 7])  # 7 bytes into the last record's header
reader = imumocap.vtkXBusCaptureReader()
reader.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *a: None)
warnings = []


def on_warning(obj, event, data=None):
    warnings.append(str(data))


on_warning.CallDataType = "string0"
reader.AddObserver(vtkCommand.WarningEvent, on_warning)
reader.SetFileName(CUT)
reader.Update()
out = reader.GetOutput()
c.check(out.GetNumberOfRows() == PACKETS, "cut capture: rows %d" % out.GetNumberOfRows())
c.check(out.GetFieldData().GetArray("XBusCaptureCutOff").GetValue(0) == 1, "cut capture flagged")
c.check(math.isnan(out.GetColumnByName("foot_left_ACCEL").GetComponent(PACKETS - 1, 0)),
        "the last (cut) record's sample is missing")
c.check(out.GetColumnByName("pelvis_ACCEL").GetComponent(PACKETS - 1, 0) == value(0, PACKETS - 1, 0),
        "the whole records before it are read")
c.check(any("last whole record" in w for w in warnings), "warning about the cut: %r" % warnings)

# --- damaged files: an error naming file and byte offset, empty output -------
messages = []


def on_error(obj, event, data=None):
    messages.append(str(data))


on_error.CallDataType = "string0"
reader.AddObserver(vtkCommand.ErrorEvent, on_error)
header = capture_header(DEVICES)
cases = [
    ("bad magic", b"XBUSCAQ 1\n" + header[10:], "byte 0: not an XBus capture"),
    ("bad json", b"XBUSCAP 1\n{\"format\": \"xbuscap\", ]\n", "byte 32: bad header JSON"),
    ("record length", header + struct.pack("<HdI", 0, 500.0, 0xFFFFFF00) + b"\0" * 8,
     "byte %d: record length %d" % (len(header) + 10, 0xFFFFFF00)),
    ("device index", header + record(7, 500.0, b"\xfa"), "byte %d: record of device 7" % len(header)),
]
for what, content, expected in cases:
    bad = os.path.join(tmp, "bad.xbuscap")
    with open(bad, "wb") as f:
        f.write(content)
    del messages[:]
    reader.SetFileName(bad)
    reader.Modified()
    reader.Update()
    out = reader.GetOutput()
    c.check(any(bad in m and expected in m for m in messages), "%s: message %r has %r" % (what, messages, expected))
    c.check(out.GetNumberOfColumns() == 0 and out.GetNumberOfRows() == 0, "%s: empty output" % what)
    c.check(expected in reader.GetLastError(), "%s: GetLastError %r" % (what, reader.GetLastError()))

c.check(reader.CanReadFile(PATH) == 1, "CanReadFile(capture)")
with open(os.path.join(tmp, "other.xbuscap"), "wb") as f:
    f.write(b"XBUSCAQ 1\n")
c.check(reader.CanReadFile(os.path.join(tmp, "other.xbuscap")) == 0, "CanReadFile(wrong magic) is 0")
del messages[:]
reader.SetFileName(PATH)
reader.Modified()
reader.Update()
c.check(not messages and reader.GetOutput().GetNumberOfRows() == PACKETS, "recovers after errors")

shutil.rmtree(tmp, ignore_errors=True)
c.done()
