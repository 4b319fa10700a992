#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""IMUSkeleton's body-measures and sensor-mapping tables in a real ParaView GUI (issue 17).

A --script makes a skeleton on the virtual subject's orientations (ThighLength 0.43 m,
Mapping "head="), as the Pipeline Browser would; QtTesting then does what a user does in the
Properties panel: types a subject file's path in the body table's first row, 0.45 in its thigh
row, picks upper_leg_right as the
sensor of thigh_left in the mapping table, presses Apply and saves the state (File > Save
State). The saved state must hold the subject file, ThighLength 0.45 and a Mapping with thigh_left=upper_leg_right
that kept the typed head= entry; the body height is untouched. The screenshot of the panel
goes to IMU_GUI_TEST_OUTPUT. Exit 77 (skip) when the GUI, Xvfb or Pillow is missing."""
import os
import sys
import time
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
os.environ.setdefault("IMU_GUI_TEST_OUTPUT", os.path.join(
    os.environ.get("IMU_BUILD_DIR", os.path.join(HERE, "..", "..", "build")), "Testing", "output",
    "body_widgets"))
import test_live_gui as gui  # noqa: E402
import test_session_panel as panel  # noqa: E402

PROPS = ("pqClientMainWindow/propertiesDock/propertiesPanel/scrollArea/qt_scrollarea_viewport/"
         "scrollAreaWidgetContents/PropertiesFrame/ProxyPanel/")


def main():
    code = gui.ready_for_gui()
    if code is not None:
        return code
    script = panel.gui_script("skeleton.py", "subject = IMUVirtualSubject(Task=1, Repetitions=1)",
                              "skeleton = IMUSkeleton(Input=OutputPort(subject, 1), Mounting=0, ThighLength=0.43,"
                              " Mapping='head=')", "Show(skeleton)", "SetActiveSource(skeleton)", "Render()")
    state = os.path.join(gui.OUT, "body.pvsm")
    subject = os.path.join(gui.OUT, "subject.json")
    with open(subject, "w") as fh:
        fh.write('{"height": 1.82, "shank": 0.44}\n')
    steps = [panel.wait(3000),
             (PROPS + "imu_body_measures/BodyMeasures/qt_scrollarea_viewport/SubjectFile/Path", "set_string", subject),
             (PROPS + "imu_body_measures/BodyMeasures/qt_scrollarea_viewport/ThighLength", "set_double", "0.45"),
             (PROPS + "Mapping/SensorMapping/qt_scrollarea_viewport/thigh_left", "set_string", "upper_leg_right"),
             ("pqClientMainWindow/propertiesDock/propertiesPanel/Accept", "activate", ""),
             panel.wait(3000),
             ("pqClientMainWindow/menubar/menu_File", "activate", "actionFileSaveServerState"),
             ("pqClientMainWindow/FileSaveServerStateDialog", "filesSelected", state),
             panel.wait(3000)]
    seen = []

    def applied(img):
        # The window is up (not the black root window) and the edits and Apply (about 4 s of
        # events) are done: 6 s after it first appeared.
        if img.mean() > 100 and not seen:
            seen.append(time.time())
        return bool(seen) and time.time() - seen[0] > 6.0

    with gui.private_gui() as env:
        text, shots = panel.run_session("body", ["--script=" + script], steps,
                                        [("body_widgets.png", applied, 40)], env, timeout=120)
    if shots.get("body_widgets.png") is not None:
        gui.save(shots["body_widgets.png"], "body_widgets.png")
    bad = panel.real_problems(text)
    gui.check(not bad, "no error in the session: %s" % bad[:5])
    if not gui.check(os.path.exists(state), "the state was saved (%s)" % state):
        print(text[-3000:])
        return 1
    values = {}
    for proxy in ET.parse(state).getroot().iter("Proxy"):
        if proxy.get("type") == "IMUSkeleton":
            for prop in proxy.iter("Property"):
                values[prop.get("name")] = [e.get("value") for e in prop.findall("Element")]
    gui.check(values.get("ThighLength") == ["0.45"], "the body table set ThighLength (%s)" % values.get("ThighLength"))
    gui.check(values.get("BodyHeight") == ["1.75"], "the body height is untouched (%s)" % values.get("BodyHeight"))
    gui.check(values.get("SubjectFile") == [subject], "the body table's first row set the subject file (%s)"
              % values.get("SubjectFile"))
    mapping = (values.get("Mapping") or [""])[0].split(",")
    gui.check("thigh_left=upper_leg_right" in mapping and "head=" in mapping,
              "the mapping table set thigh_left and kept the typed head= (%s)" % mapping)
    return 1 if gui.failures else 0


if __name__ == "__main__":
    sys.exit(main())
