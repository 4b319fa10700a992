#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Units and values in use in the Properties panel of a real ParaView GUI (issue 17).

ParaView 5.11 makes a property's Python name from its label, so the unit is not in the XML
label: the plugin's widget (Plugin/Qt/pqIMUUnitWidget) puts it on the label as shown. Three
GUI sessions, each with one stage selected as a user would have it, checked by QtTesting's own
<pqcheck> on the widgets' text:
- IMUButterworthFilter on the bundled qmt recording: "Cutoff Frequency (Hz)", and the sampling
  rate in use beside SamplingFrequency (0 = from the table) is 100, the recording's rate as its
  Data/qmt-full-body/README.md states;
- IMUOrientationFusion with the Trust method: "Gyro Full Scale (°/s)";
- IMUVirtualSubject: its own "Gyro Full Scale (rad/s)" (the two full scales the issue found
  unlabelled in different units);
- a skeleton built by hand on the recording (3000 time steps): the time toolbar shows its time
  field (seconds), not the list of every step (Plugin/Qt/pqIMUDisplayDefaults::makeTimeUsable).
A wrong expectation fails the session (QtTesting reports the value it found).
Exit 77 (skip) when the GUI or Xvfb is missing."""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ.setdefault("IMU_GUI_TEST_OUTPUT", os.path.join(
    os.environ.get("IMU_BUILD_DIR", os.path.join(HERE, "..", "..", "build")), "Testing", "output",
    "panel_units"))
import test_live_gui as gui  # noqa: E402
import test_session_panel as panel  # noqa: E402

PROXY_PANEL = ("pqClientMainWindow/propertiesDock/propertiesPanel/scrollArea/qt_scrollarea_viewport/"
               "scrollAreaWidgetContents/PropertiesFrame/ProxyPanel/")
TIME = "pqClientMainWindow/currentTimeToolbar/AnimationTimeWidget/"
SESSIONS = {
    "butterworth": ("r = MotionBIDSReader(FileName=%r)\nstage = IMUButterworthFilter(Input=r)\n" % panel.RECORDING,
                    [(PROXY_PANEL + "CutoffFrequencyLabel", "text", "<p>Cutoff Frequency (Hz)</p>"),
                     (PROXY_PANEL + "SamplingFrequency/InUse", "text", "in use: 100")]),
    "fusion": ("s = IMUVirtualSubject(Task=1, Repetitions=1)\n"
               "stage = IMUOrientationFusion(Input=OutputPort(s, 0), Method=1)\n",
               [(PROXY_PANEL + "GyroFullScaleLabel", "text", "<p>Gyro Full Scale (\u00b0/s)</p>")]),
    "subject": ("stage = IMUVirtualSubject(Task=1, Repetitions=1)\n",
                [(PROXY_PANEL + "GyroFullScaleLabel", "text", "<p>Gyro Full Scale (rad/s)</p>")]),
    # A skeleton built by hand on the recording (3000 time steps): the time toolbar takes a time
    # in seconds (its line edit), not a list of every step (its combo box).
    "time": ("r = MotionBIDSReader(FileName=%r)\nSetActiveSource(r)\n" % panel.RECORDING,
             [(TIME + "timeValue", "visible", "true"), (TIME + "timeValueComboBox", "visible", "false")]),
}
# The "time" skeleton is made through the GUI as a user makes it (Apply sets ParaView's scene
# to the data's steps, "Snap To TimeSteps"): with the recording selected, Filters > IMU Motion
# Capture > IMU Skeleton (on the recording's own orientations), Apply.
USER_STEPS = {
    "time": [("pqClientMainWindow/menubar/menuFilters/IMU Motion Capture", "activate", "IMUSkeleton"),
             ("pqClientMainWindow/propertiesDock/propertiesPanel/Accept", "activate", ""),
             ("pqClientMainWindow", "process_events", "6000")],
}


def main():
    code = gui.ready_for_gui()
    if code is not None:
        return code
    with gui.private_gui() as env:
        for tag, (code, checks) in SESSIONS.items():
            args = []
            if code:
                script = os.path.join(gui.OUT, tag + ".py")
                show = "" if tag in USER_STEPS else "Show(stage)\nSetActiveSource(stage)\nRender()\n"
                with open(script, "w", encoding="utf-8") as fh:
                    fh.write("from paraview.simple import *\n" + code + show)
                args.append("--script=" + script)
            xml = os.path.join(gui.OUT, tag + ".xml")
            with open(xml, "w", encoding="utf-8") as fh:
                fh.write('<?xml version="1.0" ?>\n<pqevents>\n'
                         '  <pqevent object="pqClientMainWindow" command="process_events" arguments="4000" />\n')
                for obj, command, arguments in USER_STEPS.get(tag, []):
                    fh.write('  <pqevent object="%s" command="%s" arguments="%s" />\n' % (obj, command, arguments))
                for obj, prop, value in checks:
                    fh.write('  <pqcheck object="%s" property="%s" arguments="%s" />\n'
                             % (obj, prop, value.replace("<", "&lt;").replace(">", "&gt;")))
                fh.write("</pqevents>\n")
            proc, files = gui.start_paraview(args + ["--test-script=" + xml], env, tag)
            text = gui.finish(proc, files, tag, timeout=90)
            found = [line for line in text.splitlines() if "property value is" in line or "Couldn't find" in line]
            gui.check(proc.returncode == 0 and not found,
                      "%s: %s (%s)" % (tag, "; ".join("%s %s = %r" % (o.split("/")[-1], p, v) for o, p, v in checks),
                                       found or "as expected"))
    return 1 if gui.failures else 0


if __name__ == "__main__":
    sys.exit(main())
