#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The "IMU Session" dock panel in a real ParaView GUI (issue 17), driven as a user drives it.

Session 1, the bundled recording: a QtTesting script does File > Open on the qmt Motion-BIDS
file (the Motion-BIDS reader must be chosen without a dialog), presses the panel's "Build
standard pipeline" (no Apply, no typed value: three actions from File > Open), closes the
Output Messages, then presses "Calibration" for the selected sensor. Checked:
- the panel built MotionBIDSReader -> IMUCalibration -> IMUButterworthFilter ->
  IMUOrientationFusion -> IMUSkeleton for 16 sensors, and the calibration views (its printed
  lines), with no error;
- on a whole-screen screenshot after the build: the figure's tubes (their blue) in the left
  view, the chart's curves in the right one; the screenshot matches the baseline
  Testing/Baselines/gui_session_recording.png (downscaled 4x, at most 3 % of the pixels off by
  more than 48 grey levels), and the calibration layout's screenshot its baseline.
Session 2, the live simulated station (made by a --script, as Sources > IMU Base Station
would): "Build standard pipeline" must build the live pipeline and the figure must appear.
Session 2b, a live session built by a script with the magnetometer fit on and the gyroscope
bias off: the panel's Live session boxes must show that (QtTesting checks).
Session 3, the same file opened twice: after Build on the first reader, the panel's
"Calibration trial" set to the second (same name) and back; the saved states must show
IMUCalibration's second input on the second reader, then none; the first state, loaded again in a
new GUI, must show the trial and the ticked "Sensor axes" in the panel, whose Calibration button
acts on the reloaded pipeline.
Session 4, `paraview --state=Data/demo-live.py`: the live demo state must show the figure.
Session 1 also presses the camera toolbar's Left button and ticks "Sensor axes" (their actions
must run).

IMU_GUI_BASELINE_RESET=1 writes the baselines from this run (look at them before committing).
Screenshots go to IMU_GUI_TEST_OUTPUT (default build/Testing/output/session_panel).
Exit 77 (skip) when the GUI, Xvfb, numpy or Pillow is missing."""
import os
import shutil
import sys
import threading
import time
from xml.etree import ElementTree

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ.setdefault("IMU_GUI_TEST_OUTPUT", os.path.join(
    os.environ.get("IMU_BUILD_DIR", os.path.join(HERE, "..", "..", "build")), "Testing", "output",
    "session_panel"))
import test_live_gui as gui  # noqa: E402  (Xvfb, starting and ending a GUI session)
import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402

BASELINES = os.path.join(gui.SOURCE_DIR, "Testing", "Baselines")
RECORDING = os.path.join(gui.SOURCE_DIR, "Data", "qmt-full-body", "sub-01", "motion",
                         "sub-01_task-fullbody_tracksys-imu_motion.tsv")
PANEL = "pqClientMainWindow/pqIMUSessionPanel/SessionBody/"
SENSOR = PANEL + "SelectedSensor/"
FIGURE_BLUE = (51, 115, 204)  # the figure's colour, 0.2 0.45 0.8, lit: a band around it


def events(path, steps):
    with open(path, "w") as fh:
        fh.write('<?xml version="1.0" ?>\n<pqevents>\n')
        for obj, command, arguments in steps:
            if command.startswith("check:"):  # a QtTesting check of a Qt property's value
                fh.write('  <pqcheck object="%s" property="%s" arguments="%s" />\n'
                         % (obj, command[len("check:"):], arguments))
            else:
                fh.write('  <pqevent object="%s" command="%s" arguments="%s" />\n' % (obj, command, arguments))
        fh.write("</pqevents>\n")


def gui_script(name, *lines):
    """A --script for the GUI in OUT: paraview.simple's names, then `lines`; returns its path."""
    path = os.path.join(gui.OUT, name)
    with open(path, "w") as fh:
        fh.write("from paraview.simple import *\n" + "".join(line + "\n" for line in lines))
    return path


def wait(ms):
    return ("pqClientMainWindow", "process_events", str(ms))


def blue_mask(img):
    r, g, b = img[:, :, 0], img[:, :, 1], img[:, :, 2]
    return (b > 120) & (b > r + 60) & (b > g + 30) & (g > r)


def figure_and_chart(img):
    """(figure pixels in the left half of the session layout, coloured chart pixels right)."""
    h, w, _ = img.shape
    band = img[int(0.2 * h):int(0.95 * h)]
    left, right = band[:, int(0.19 * w):int(0.52 * w)], band[:, int(0.55 * w):int(0.80 * w)]
    grey = np.abs(right[:, :, 0] - right[:, :, 1]) + np.abs(right[:, :, 1] - right[:, :, 2])
    return int(blue_mask(left).sum()), int((grey > 80).sum())


def compare(img, name):
    """Fraction of pixels (4x downscaled, grey) more than 48 levels off the baseline."""
    gui.save(img, name)
    base = os.path.join(BASELINES, name)
    if os.environ.get("IMU_GUI_BASELINE_RESET"):
        os.makedirs(BASELINES, exist_ok=True)
        shutil.copy(os.path.join(gui.OUT, name), base)
        print("baseline written:", base)
    if not os.path.exists(base):
        gui.check(False, "baseline %s exists (IMU_GUI_BASELINE_RESET=1 makes it)" % base)
        return 1.0

    def small(a):
        g = np.asarray(Image.fromarray(a.astype(np.uint8)).convert("L"), dtype=np.float64)
        h, w = (g.shape[0] // 4) * 4, (g.shape[1] // 4) * 4
        return g[:h, :w].reshape(h // 4, 4, w // 4, 4).mean(axis=(1, 3))

    got, want = small(img), small(np.asarray(Image.open(base).convert("RGB")).astype(np.int16))
    if got.shape != want.shape:
        gui.check(False, "%s: screenshot %s, baseline %s" % (name, got.shape, want.shape))
        return 1.0
    off = float((np.abs(got - want) > 48).mean())
    gui.check(off <= 0.03, "%s matches its baseline: %.2f %% of the pixels off (at most 3 %%)" % (name, 100 * off))
    return off


def shoot_when(display, ready, timeout, settle=2.0):
    """The first screenshot for which ready(img) holds, taken again after `settle` s; None when
    none did within `timeout` s."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        img = gui.grab(display)[0]
        if ready(img):
            time.sleep(settle)
            return gui.grab(display)[0]
        time.sleep(0.5)
    return None


def run_session(tag, args, steps, shots, env, timeout=150):
    """Starts paraview with `args` and the QtTesting `steps`; `shots` is a list of
    (name, ready, timeout) taken in order while it runs. Returns (log text, images)."""
    xml = os.path.join(gui.OUT, tag + ".xml")
    events(xml, steps)
    proc, files = gui.start_paraview(args + ["--test-script=" + xml], env, tag)
    images = {}

    def take():
        for shot in shots:
            name, ready, limit = shot[:3]
            images[name] = shoot_when(env["DISPLAY"], ready, limit, *shot[3:])

    taker = threading.Thread(target=take)
    taker.start()
    text = gui.finish(proc, files, tag, timeout=timeout)
    taker.join()
    return text, images


def real_problems(text):
    # The functional calibration's notes on this recording are real findings, printed as warnings;
    # QtTesting reports an event it could not play as "critical".
    extra = [x for x in text.splitlines() if x.startswith("critical")]
    return [line for line in gui.problems(text) + extra if "functional calibration:" not in line]


def calibration_trial(path):
    """From a saved .pvsm: (the proxy id of IMUCalibration's Calibration input or None, the id
    of its Input, the ids of the MotionBIDSReaders); None when the file or the stage is missing."""
    if not os.path.exists(path):
        return None
    root = ElementTree.parse(path).getroot()
    readers = [p.get("id") for p in root.iter("Proxy") if p.get("type") == "MotionBIDSReader"]
    for proxy in root.iter("Proxy"):
        if proxy.get("type") != "IMUCalibration":
            continue
        found = {}
        for prop in proxy.findall("Property"):
            if prop.get("name") in ("Input", "Calibration"):
                value = prop.find("Proxy")
                found[prop.get("name")] = value.get("value") if value is not None else None
        return found.get("Calibration"), found.get("Input"), readers
    return None


def main():
    code = gui.ready_for_gui()
    if code is not None:
        return code
    built = lambda img: figure_and_chart(img)[0] > 1500 and figure_and_chart(img)[1] > 1500  # noqa: E731
    with gui.private_gui() as env:
        steps = [wait(2000),
                 ("pqClientMainWindow/menubar/menu_File", "activate", "actionFileOpen"),
                 ("pqClientMainWindow/FileOpenDialog", "filesSelected", RECORDING),
                 wait(1000),
                 (PANEL + "BuildPipeline", "activate", ""),
                 wait(3000),
                 ("pqClientMainWindow/outputWidgetDock/qt_dockwidget_closebutton", "activate", ""),
                 # Closed again: the window sometimes opens (for the skeleton's notes) after the
                 # first close; a click on the closed window's button does nothing.
                 wait(3000),
                 ("pqClientMainWindow/outputWidgetDock/qt_dockwidget_closebutton", "activate", ""),
                 wait(9000),
                 ("pqClientMainWindow/IMUCameraToolbar/Camera_left", "activate", ""),
                 wait(1000),
                 (PANEL + "SensorAxes", "set_boolean", "true"),
                 wait(1000),
                 (SENSOR + "CalibrationViews", "activate", ""),
                 wait(3000),
                 ("pqClientMainWindow/outputWidgetDock/qt_dockwidget_closebutton", "activate", ""),
                 wait(12000)]
        # Each shot 8 s after its picture first appears: after the Output Messages (opened by the
        # skeleton's notes) were closed, 3 s after each button.
        text, shots = run_session("recording", [], steps,
                                  [("gui_session_recording.png", built, 60, 8.0),
                                   ("gui_session_calibration.png",
                                    lambda img: not built(img) and figure_and_chart(img)[1] > 1500, 60, 8.0)],
                                  env)
        gui.check("IMU Session: built MotionBIDSReader -> IMUCalibration -> IMUButterworthFilter -> "
                  "IMUOrientationFusion -> IMUSkeleton for 16 sensors (recording)" in text,
                  "one click built the recording's pipeline (File > Open chose the Motion-BIDS reader)")
        gui.check("IMU Session: camera left" in text, "the camera toolbar's Left button moved the view")
        gui.check("IMU Session: sensor axes shown" in text, "the Sensor axes box drew the sensors' axes")
        gui.check("IMU Session: calibration views of foot_left" in text,
                  "the Calibration button made the selected sensor's calibration layout")
        bad = real_problems(text)
        gui.check(not bad, "no error in the session: %s" % bad[:5])
        img = shots["gui_session_recording.png"]
        if gui.check(img is not None, "the figure and the chart appeared"):
            figure, chart = figure_and_chart(img)
            gui.check(figure > 1500, "the figure's tubes are drawn in the 3D view (%d px)" % figure)
            gui.check(chart > 1500, "the joint-angle chart has curves (%d px)" % chart)
            compare(img, "gui_session_recording.png")
        img = shots["gui_session_calibration.png"]
        if gui.check(img is not None, "the calibration layout replaced the session layout on screen"):
            compare(img, "gui_session_calibration.png")

        script = gui_script("live_station.py", "station = IMUBaseStation(Driver=0, SimulatedTask=1)",
                            "SetActiveSource(station)")
        steps = [wait(3000), (PANEL + "BuildPipeline", "activate", ""), wait(3000),
                 ("pqClientMainWindow/outputWidgetDock/qt_dockwidget_closebutton", "activate", ""),
                 wait(10000)]
        text, shots = run_session("live", ["--script=" + script], steps,
                                  [("gui_session_live.png", lambda img: figure_and_chart(img)[0] > 1000, 40)],
                                  env)
        gui.check("IMU Session: built IMUBaseStation -> IMUCalibration -> IMUButterworthFilter -> "
                  "IMUOrientationFusion -> IMUSkeleton for 16 sensors (live)" in text,
                  "one click built the live station's pipeline")
        img = shots["gui_session_live.png"]
        if gui.check(img is not None, "the live figure is drawn"):
            gui.save(img, "gui_session_live.png")
        bad = real_problems(text)
        gui.check(not bad, "no error in the live session: %s" % bad[:5])

        # A live session built by a script with the magnetometer fit on and the gyroscope bias
        # off (the panel's boxes start the other way round): selected, the panel's boxes show
        # what its calibration stage does.
        script = gui_script("live_scripted.py", "from imumocap import session",
                            "station = IMUBaseStation(Driver=0, SimulatedTask=1)",
                            "s = session.build(station)",
                            "session.set_calibration(s, magnetometer=True, gyroscope=False)",
                            "SetActiveSource(s.skeleton)")
        steps = [wait(3000),
                 (PANEL + "LiveSession/MagCalib", "check:checked", "true"),
                 (PANEL + "LiveSession/GyroCalib", "check:checked", "false")]
        text, _ = run_session("live_scripted", ["--script=" + script], steps, [], env)
        bad = [line for line in real_problems(text) if line.startswith("critical")]
        gui.check(not bad, "the live boxes show the scripted session's calibration (magnetometer on, "
                  "gyroscope off): %s" % bad[:5])

        # The calibration trial: the same file opened twice (two readers of one name, as a user
        # gets by opening it again); Build on the first, then the panel's "Calibration trial"
        # set to the second, then back to the session's own recording, the state saved after
        # each choice.
        name = os.path.basename(RECORDING)
        script = gui_script("two_readers.py", "session = MotionBIDSReader(registrationName=%r, FileName=%r)"
                            % (name, RECORDING), "MotionBIDSReader(registrationName=%r, FileName=%r)"
                            % (name, RECORDING), "SetActiveSource(session)")
        states = [os.path.join(gui.OUT, "trial_%s.pvsm" % which) for which in ("chosen", "own")]
        for path in states:
            if os.path.exists(path):
                os.remove(path)
        save_state = [("pqClientMainWindow/menubar/menu_File", "activate", "actionFileSaveServerState")]
        steps = [wait(3000), (PANEL + "BuildPipeline", "activate", ""), wait(4000),
                 ("pqClientMainWindow/outputWidgetDock/qt_dockwidget_closebutton", "activate", ""),
                 wait(2000),
                 (PANEL + "SensorAxes", "set_boolean", "true"), wait(1000),
                 (PANEL + "CalibrationTrial", "set_string", name), wait(3000)] + save_state + [
                 ("pqClientMainWindow/FileSaveServerStateDialog", "filesSelected", states[0]), wait(1000),
                 (PANEL + "CalibrationTrial", "set_string", "(the session's own recording)"),
                 wait(2000)] + save_state + [
                 ("pqClientMainWindow/FileSaveServerStateDialog", "filesSelected", states[1]), wait(1000)]
        text, _ = run_session("trial", ["--script=" + script], steps, [], env)
        gui.check("IMU Session: the calibration uses the trial %s" % name in text,
                  "choosing the second reader in Calibration trial set it")
        gui.check("IMU Session: the calibration uses the session's own recording" in text,
                  "choosing the session's own recording again set it back")
        chosen = [calibration_trial(path) for path in states]
        gui.check(chosen[0] is not None and chosen[0][0] != chosen[0][1] and chosen[0][0] in chosen[0][2],
                  "the saved state: the calibration's trial is the second reader, not its input (%s)"
                  % (chosen[0],))
        gui.check(chosen[1] is not None and chosen[1][0] is None,
                  "the saved state: then no trial, the session's own recording (%s)" % (chosen[1],))
        bad = real_problems(text)
        gui.check(not bad, "no error choosing the calibration trial: %s" % bad[:5])

        # That state loaded again in a new GUI, its skeleton selected (as a click in the Pipeline
        # Browser does): the panel shows the session's trial and its sensor axes, and its
        # buttons act on the reloaded pipeline (imumocap.session.adopt).
        script = gui_script("reload_trial.py", "LoadState(%r)" % states[0],
                            "SetActiveSource(FindSource('Skeleton'))")
        steps = [wait(4000),
                 (PANEL + "CalibrationTrial", "check:currentText", name),
                 (PANEL + "SensorAxes", "check:checked", "true"),
                 (SENSOR + "CalibrationViews", "activate", ""), wait(3000),
                 (PANEL + "Status", "check:text", "calibration views of foot_left: done.")]
        text, _ = run_session("reloaded", ["--script=" + script], steps, [], env)
        gui.check("IMU Session: calibration views of foot_left" in text,
                  "the Calibration button acts on the reloaded session")
        bad = real_problems(text)
        gui.check(not bad, "the panel shows the reloaded trial and sensor axes, no error: %s" % bad[:5])

        # The live demo state (Data/demo-live.py), loaded as a user loads a Python state.
        text, shots = run_session("demo_live", ["--state=" + os.path.join(gui.SOURCE_DIR, "Data", "demo-live.py")],
                                  [wait(20000)],
                                  [("gui_demo_live.png", lambda img: figure_and_chart(img)[0] > 1000, 45)], env)
        img = shots["gui_demo_live.png"]
        if gui.check(img is not None, "the live demo state shows the moving figure"):
            gui.save(img, "gui_demo_live.png")
        bad = real_problems(text)
        gui.check(not bad, "no error loading the live demo state: %s" % bad[:5])
    return 1 if gui.failures else 0


if __name__ == "__main__":
    sys.exit(main())
