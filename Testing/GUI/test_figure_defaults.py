#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The skeleton's figure is drawn as tubes from its first Show in the ParaView GUI (issue 17):
a real GUI session on a private Xvfb (the machinery of test_live_gui.py) runs
figure_defaults_script.py, which shows IMUSkeleton's figure and an unrelated sphere in a render
view. The plugin's auto-start component (Plugin/Qt/pqIMUFigureDefaults) must have set the
figure's representation to RenderLinesAsTubes with an 8 px LineWidth and left the sphere's at
ParaView's defaults (no tubes, 1 px), and a new chart of the joint angles must show only the
main joints' primary angles (a chart of the raw table keeps ParaView's defaults); the session
must end without errors. The screenshot goes
to IMU_GUI_TEST_OUTPUT. Exit 77 (skip) when the GUI, Xvfb or Pillow is missing."""
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import test_live_gui as gui  # noqa: E402  (Xvfb, starting and ending a GUI session)


def main():
    code = gui.ready_for_gui()
    if code is not None:
        return code
    extra = {"IMU_GUI_OUT": gui.OUT, "PYTHONPATH": os.path.join(gui.BUILD_DIR, "lib", "python3", "dist-packages")}
    with gui.private_gui(extra) as env:
        proc, files = gui.start_paraview(["--script=" + os.path.join(HERE, "figure_defaults_script.py")],
                                         env, "figure")
        text = gui.finish(proc, files, "figure", timeout=120)
    path = os.path.join(gui.OUT, "figure_defaults.json")
    if not gui.check(os.path.exists(path), "the GUI-side script ran (%s)" % path):
        print(text[-3000:])
        return 1
    with open(path) as fh:
        got = json.load(fh)
    gui.check(got["figure"][0] == 1 and abs(got["figure"][1] - 8.0) < 1e-9,
              "the skeleton's figure: tubes, 8 px (%s)" % got["figure"])
    gui.check(got["other"][0] == 0 and abs(got["other"][1] - 1.0) < 1e-9,
              "another polydata keeps ParaView's defaults (%s)" % got["other"])
    # The clinical primary angle of each main joint, both sides (written out by hand: hip, knee
    # and elbow flexion, ankle dorsiflexion, ISB shoulder elevation).
    main = sorted("%s_%s_JNTANG_%s" % (joint, side, angle) for side in ("left", "right")
                  for joint, angle in (("hip", "flexion"), ("knee", "flexion"), ("ankle", "dorsiflexion"),
                                       ("shoulder", "elevation"), ("elbow", "flexion")))
    gui.check(sorted(got["angles"]) == main,
              "a new joint-angle chart shows the main joints' primary angles only (%s)" % got["angles"])
    gui.check(any(n.endswith("_ACCEL_Magnitude") for n in got["raw"]) and
              not any("JNTANG" in n for n in got["raw"]),
              "a chart of a raw sensor table keeps ParaView's defaults (%d series)" % len(got["raw"]))
    bad = gui.problems(text)
    gui.check(not bad, "no error or warning in the session: %s" % bad[:5])
    return 1 if gui.failures else 0


if __name__ == "__main__":
    sys.exit(main())
