"""A base station without a session - never started, its start failed, or
brought back stopped by a state file - gives the idle live table, and every
stage after it (Butterworth, calibration, fusion, skeleton, points from
table) passes it on quietly: no error, no warning, one informative line from
the station, empty outputs. A state saved while streaming reloads stopped
(vtkSMIMUBaseStationProxy) and streams once Streaming is set again. A start
that fails after the devices are known (Simulated at 2000 Hz with a 3600 s
window: "would not fit in memory") is one error from the station and no
crash (it used to read the buffers the failed start never allocated)."""
import os
import time

import imutest

imutest.load_plugin(globals())
from paraview.simple import LoadState, SaveState, FindSource, GetSources, Delete  # noqa: E402

check = imutest.Checker("test_base_station_idle")
out_dir = os.path.join(imutest.OUTPUT_DIR, "base_station_idle")
os.makedirs(out_dir, exist_ok=True)


def field(table, name):
    a = table.GetFieldData().GetAbstractArray(name) if table else None
    return a.GetValue(0) if a is not None and a.GetNumberOfValues() > 0 else None


def pipeline(**station):
    src = IMUBaseStation(**station)  # noqa: F821
    stages = {
        "butterworth": IMUButterworthFilter(Input=src),  # noqa: F821
        "calibration": IMUCalibration(Input=src),  # noqa: F821
    }
    stages["fusion"] = IMUOrientationFusion(Input=stages["butterworth"])  # noqa: F821
    stages["skeleton"] = IMUSkeleton(Input=stages["fusion"], Mounting=0)  # noqa: F821
    stages["points"] = IMUPointsFromTable(Input=src)  # noqa: F821
    return src, stages


def check_quiet(label, src, stages, text, expect_station_errors=0):
    """Updates everything and checks the idle table went through quietly;
    `text` captured the output window since before the pipeline (or the
    state) was made, which already updates the station."""
    msgs = {name: imutest.Messages(p.GetClientSideObject()) for name, p in stages.items()}
    station_msgs = imutest.Messages(src.GetClientSideObject())
    try:
        for p in stages.values():
            p.UpdatePipeline()
    finally:
        text.close()
    for name, m in msgs.items():
        check.check(not m.errors and not m.warnings,
                    "%s: %s passes the idle table quietly (%s)" % (label, name, m.errors + m.warnings))
    check.check(len(station_msgs.errors) == expect_station_errors and not station_msgs.warnings,
                "%s: the station reports %d error(s) (%s)" % (label, expect_station_errors, station_msgs.errors))
    notices = [l for l in text.lines() if "IMU Base Station: not streaming" in l]
    check.check(len(notices) == 1, "%s: one informative line (%s)" % (label, notices))
    table = src.GetClientSideObject().GetOutputDataObject(0)
    check.check(table.GetNumberOfRows() == 0 and field(table, "LiveStream") == "1" and
                field(table, "LiveSessionId") is None and field(table, "LiveStatus"),
                "%s: the station's output is the idle table (0 rows, LiveStream 1, no session, LiveStatus)" % label)
    for name in ("butterworth", "calibration", "fusion"):
        t = stages[name].GetClientSideObject().GetOutputDataObject(0)
        check.check(t.GetNumberOfRows() == 0 and field(t, "LiveStream") == "1" and field(t, "LiveSessionId") is None,
                    "%s: %s gives the idle table on" % (label, name))
    sk = stages["skeleton"].GetClientSideObject()
    check.check(sk.GetOutputDataObject(0).GetNumberOfPoints() == 0, "%s: no figure" % label)
    angles = sk.GetOutputDataObject(1)
    check.check(angles.GetNumberOfRows() == 0 and field(angles, "LiveStream") == "1",
                "%s: the joint-angle table is idle too (stages after it pass it on)" % label)
    check.check(stages["points"].GetClientSideObject().GetOutputDataObject(0).GetNumberOfPoints() == 0,
                "%s: points from table: none" % label)
    # A second update: still quiet, and no second informative line.
    text = imutest.TextCapture()
    try:
        src.MarkModified(src)
        for p in stages.values():
            p.UpdatePipeline()
    finally:
        text.close()
    check.check(not [l for l in text.lines() if "not streaming" in l], "%s: the line is not repeated" % label)
    return notices[0] if notices else ""


# 1. Never started.
text = imutest.TextCapture()
src, stages = pipeline(Streaming=0)
line = check_quiet("never started", src, stages, text)
check.check("Tick Streaming and press Apply" in line, "the line says what to do: %r" % line)
check.check(not src.GetClientSideObject().IsStreaming(), "not streaming")

# 2. A start that fails after the devices are known (one error, no crash).
src.Rate = 2000.0
src.WindowLength = 3600.0
src.Streaming = 1
line = check_quiet("failed start", src, stages, imutest.TextCapture(), expect_station_errors=1)
check.check("would not fit in memory" in line, "the line names why the start failed: %r" % line)
check.check(not src.GetClientSideObject().IsStreaming() and src.GetClientSideObject().GetSessionSamples() == 0,
            "no session after the failed start")

# 3. Streaming, saved, reloaded: comes back stopped, streams again on request.
src.Rate = 60.0
src.WindowLength = 2.0
src.SimulatedSpeed = 4.0
src.Streaming = 1
stages["skeleton"].UpdatePipeline()
obj = src.GetClientSideObject()
t_end = time.time() + 20
while time.time() < t_end and obj.GetSessionSamples() < 60:
    time.sleep(0.05)
    obj.GetNeedsUpdate()
check.check(obj.IsStreaming() and obj.GetSessionSamples() >= 60, "streaming before the state is saved")
state = os.path.join(out_dir, "station.pvsm")
SaveState(state)
src.Streaming = 0
src.UpdatePipeline()
for p in list(GetSources().values()):
    Delete(p)
with open(state) as f:
    check.check('name="Streaming"' in f.read(), "the state file holds the Streaming property")
text = imutest.TextCapture()
LoadState(state)
src = FindSource("IMUBaseStation1")
check.check(src is not None and int(src.Streaming[0] if hasattr(src.Streaming, "__len__") else src.Streaming) == 0,
            "after LoadState the station's Streaming is off")
stages = {"butterworth": FindSource("IMUButterworthFilter1"), "calibration": FindSource("IMUCalibration1"),
          "fusion": FindSource("IMUOrientationFusion1"), "skeleton": FindSource("IMUSkeleton1"),
          "points": FindSource("IMUPointsFromTable1")}
check.check(all(stages.values()), "the whole pipeline reloaded")
if not all(stages.values()):
    text.close()
else:
    check_quiet("reloaded state", src, stages, text)
    obj = src.GetClientSideObject()
    check.check(not obj.IsStreaming(), "the reloaded station did not start by itself")
    src.Streaming = 1  # what Apply with Streaming ticked sends
    stages["skeleton"].UpdatePipeline()
    t_end = time.time() + 20
    while time.time() < t_end and obj.GetSessionSamples() < 30:
        time.sleep(0.05)
        obj.GetNeedsUpdate()
    src.MarkModified(src)
    stages["skeleton"].UpdatePipeline()
    angles = stages["skeleton"].GetClientSideObject().GetOutputDataObject(1)
    check.check(obj.IsStreaming() and angles.GetNumberOfRows() > 0,
                "with Streaming on again it streams into the skeleton (%d rows)" % angles.GetNumberOfRows())
    src.Streaming = 0
    src.UpdatePipeline()
check.done()
