#!/usr/bin/env python3
"""The live pipeline in the ParaView GUI, checked on whole-window screenshots.

Two real GUI sessions on a private Xvfb display, as a user would have them:

1. `paraview --script=live_gui_pipeline.py`: the simulated base station ->
   IMUOrientationFusion -> IMUSkeleton, the figure in a 3D view (front camera,
   right upper arm red) beside a line chart of the right shoulder elevation;
   and a spreadsheet of the fusion's output under the chart; the GUI then
   runs on its own (a QtTesting script only keeps the event loop going,
   nothing polls or updates the pipeline by hand).
2. `paraview --state=live.pvsm` (the state the first session saved): the
   station must come back stopped, the stages after it quiet (no error, no
   warning, one informative line), nothing drawn; then QtTesting does what a
   user does: select the station, tick Streaming, press Apply.

While streaming, several screenshots of the whole screen are taken about a
second apart. On each, the figure's right arm elevation is measured from the
red pixels (front view: the angle of the upper arm from the downward
vertical) and the chart's last value from the red curve's right end, mapped
through the chart's green axis lines (custom range -20..200 deg); the two
must agree (they show the same newest sample), and between the first and the
last screenshot the figure's and the chart's pixels must change, and in
session 1 the spreadsheet's. In
session 1 the GUI-side script also logs every finished render with the newest
joint-angle row: both views must redraw at least 3 times a second (the live
source's interval is 50 ms), and each screenshot's figure must match a sample
that was being drawn around it.

Screenshots of session 1 go to IMU_GUI_TEST_OUTPUT (default
build/Testing/output/live_gui/), the last one also as live_gui.png for the
README (Documentation/live_gui.png is a copy of it).
Exit 77 (skip) when the ParaView GUI, Xvfb or Pillow is missing.
"""
import contextlib
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

SKIP = 77
HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.environ.get("IMU_SOURCE_DIR", os.path.join(HERE, "..", ".."))
BUILD_DIR = os.environ.get("IMU_BUILD_DIR", os.path.join(SOURCE_DIR, "build"))
OUT = os.environ.get("IMU_GUI_TEST_OUTPUT", os.path.join(BUILD_DIR, "Testing", "output", "live_gui"))
PLUGIN_DIR = os.path.join(BUILD_DIR, "lib", "paraview-plugins", "IMUMotionCapture")
BACKGROUND = (82, 87, 110)  # the render view's background, 0.32 0.34 0.43
SHOTS = 6
WINDOW = 5.0  # s: the station's WindowLength in live_gui_pipeline.py (the chart spans it once full)
# The views redraw at their own pace (here the chart about every 0.1 s, the 3D
# view every 0.2 s, slower while other tests load the machine), so the figure
# may show a sample some ticks older than the chart's last point, or one the
# chart has not drawn yet: it must equal a value of the curve's last TAIL
# seconds in the screenshot, or of the curve FOLLOW s later (its last
# TAIL + FOLLOW s), within MARGIN (pixel reading: about 1 deg).
TAIL = 1.0
FOLLOW = 0.4
MARGIN = 3.0

try:
    import numpy as np
    from PIL import Image, ImageGrab
except ImportError as e:
    print("SKIP: numpy and Pillow (python3-pil) are needed:", e)
    sys.exit(SKIP)

failures = []


def check(ok, message):
    print(("ok:   " if ok else "FAIL: ") + message)
    if not ok:
        failures.append(message)
    return ok


def start_xvfb():
    """A display of our own (-displayfd picks a free number)."""
    if not shutil.which("Xvfb"):
        print("SKIP: Xvfb not installed")
        sys.exit(SKIP)
    rfd, wfd = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(wfd), "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                            pass_fds=(wfd,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(wfd)
    number = b""
    deadline = time.time() + 20
    while not number.endswith(b"\n") and time.time() < deadline:
        chunk = os.read(rfd, 16)
        if not chunk:
            break
        number += chunk
    os.close(rfd)
    if not number.strip():
        proc.kill()
        print("FAIL: Xvfb did not start")
        sys.exit(1)
    return proc, ":" + number.decode().strip()


def grab(display):
    """A screenshot of the whole display: (image, start, end). Each grab is a new X connection,
    which this Xvfb refuses now and then under load (Testing/display_retry.py): tried again."""
    for attempt in range(5):
        t0 = time.time()
        try:
            image = np.asarray(ImageGrab.grab(xdisplay=display).convert("RGB")).astype(np.int16)
            return image, t0, time.time()
        except OSError as e:
            if attempt == 4:
                raise
            print("[grab] the X server refused the connection (%s); trying again" % e)
            time.sleep(0.2)


def save(img, name):
    Image.fromarray(img.astype(np.uint8)).save(os.path.join(OUT, name))


def render_view_box(img):
    """Bounding box (x0, y0, x1, y1) of the render view: its background pixels."""
    bg = np.all(np.abs(img - np.array(BACKGROUND)) <= 2, axis=2)
    rows = np.where(bg.sum(axis=1) > 50)[0]
    cols = np.where(bg.sum(axis=0) > 50)[0]
    if len(rows) == 0 or len(cols) == 0:
        return None
    return cols[0], rows[0], cols[-1] + 1, rows[-1] + 1


def red_mask(img):
    return (img[:, :, 0] > 170) & (img[:, :, 1] < 70) & (img[:, :, 2] < 70)


def figure_elevation(img, box):
    """Right shoulder elevation (deg) of the figure in the 3D view: the red
    upper arm's direction from its shoulder end (the end away from the yellow
    forearm) against the downward vertical. None when no figure is drawn."""
    x0, y0, x1, y1 = box
    view = img[y0:y1, x0:x1]
    ys, xs = np.nonzero(red_mask(view))
    fy, fx = np.nonzero((view[:, :, 0] > 140) & (view[:, :, 1] > 110) & (view[:, :, 2] < 60))  # lit or shaded
    if len(xs) < 40 or len(fx) < 20:
        return None
    pts = np.stack([xs, ys], axis=1).astype(float)
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre, full_matrices=False)
    axis = vt[0]
    s = (pts - centre) @ axis
    ends = [centre + s.min() * axis, centre + s.max() * axis]
    forearm = np.array([fx.mean(), fy.mean()])
    elbow, shoulder = sorted(ends, key=lambda e: np.hypot(*(e - forearm)))
    v = elbow - shoulder
    return math.degrees(math.acos(max(-1.0, min(1.0, v[1] / (np.hypot(*v) or 1.0)))))


def chart_curve(img, box, tail_s=TAIL):
    """The chart's curve read from its pixels: (last value, (lowest, highest)
    value over its last `tail_s` seconds), mapped through the green left axis
    (custom range -20..200 deg); the time scale is the curve's width over the
    full window (WINDOW s). (None, None) without a curve; the axes' position as
    third item (None without a chart). The chart is right of the 3D view `box`."""
    _, top, right_of, bottom = box
    region = img[top:bottom, right_of:]
    green = (region[:, :, 1] > 200) & (region[:, :, 0] < 60) & (region[:, :, 2] < 60)
    if green.sum() < 100:
        return None, None, None
    axis_x = int(np.argmax(green.sum(axis=0)))
    run = np.nonzero(green[:, axis_x])[0]
    y_top, y_bottom = run.min(), run.max()
    red = red_mask(region)
    red[:, : axis_x + 2] = False
    red[: max(0, y_top - 5)] = False
    red[y_bottom + 5:] = False
    ys, xs = np.nonzero(red)
    axes = (axis_x, y_top + top, y_bottom + top)
    if len(xs) < 5 or y_bottom - y_top < 100:
        return None, None, axes

    def value(y):
        return -20.0 + (y_bottom - y) / (y_bottom - y_top) * 220.0

    first, last = xs.min(), xs.max()
    px_per_s = (last - first) / WINDOW
    tail = ys[xs >= last - tail_s * px_per_s]
    return value(ys[xs >= last - 1].mean()), (value(tail.max()), value(tail.min())), axes


def read_log(path):
    entries = []
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                try:
                    entries.append(json.loads(line))
                except ValueError:
                    pass
    return entries


def problems(text):
    """Error and warning lines in a GUI session's console output (ParaView's log
    marks them "ERR|" and "WARN|"; VTK's output window "Error"/"Warning")."""
    bad = []
    for line in text.splitlines():
        low = line.lower()
        if ("err|" in low or "error" in low or "warning" in low or "warn|" in low or "wrn|" in low) \
                and "xdg_runtime_dir" not in low:
            bad.append(line)
    return bad


def ready_for_gui():
    """For the other GUI tests: SKIP when there is no ParaView GUI, 1 when the plugin is not
    built, else None after emptying OUT."""
    if not shutil.which("paraview"):
        print("SKIP: the ParaView GUI (paraview) is not installed")
        return SKIP
    if not os.path.isdir(PLUGIN_DIR):
        print("FAIL: plugin not built in", PLUGIN_DIR)
        return 1
    shutil.rmtree(OUT, ignore_errors=True)
    os.makedirs(OUT)
    return None


@contextlib.contextmanager
def private_gui(extra=None):
    """A private Xvfb and a fresh home (no user settings) for paraview; yields its environment
    (the plugin on PV_PLUGIN_PATH, plus `extra`) and removes both afterwards."""
    xvfb, display = start_xvfb()
    home = tempfile.mkdtemp(prefix="imu-gui-home-")
    os.chmod(home, 0o700)
    env = dict(os.environ)
    env.update({"DISPLAY": display, "HOME": home, "XDG_CONFIG_HOME": os.path.join(home, ".config"),
                "XDG_RUNTIME_DIR": home, "PV_PLUGIN_PATH": PLUGIN_DIR})
    env.update(extra or {})
    try:
        yield env
    finally:
        xvfb.kill()
        shutil.rmtree(home, ignore_errors=True)


sys.path.insert(0, os.path.join(HERE, ".."))
#: What a GUI that the X server refused at its start prints.
from display_retry import SIGNS as REFUSED  # noqa: E402


def start_paraview(args, env, tag):
    """Starts the GUI; started again (at most twice) when the X server refused its connection,
    which it does at once (this Xvfb refuses about 3 in 100 new connections under load)."""
    cmd = [shutil.which("paraview"), "--dr", "-geometry", "1600x1000+0+0"] + args + ["--exit"]
    out, err = os.path.join(OUT, tag + ".stdout"), os.path.join(OUT, tag + ".stderr")
    for attempt in range(3):
        stdout, stderr = open(out, "w"), open(err, "w")
        print("running:", " ".join(cmd))
        proc = subprocess.Popen(cmd, env=env, stdout=stdout, stderr=stderr)
        try:
            proc.wait(timeout=3.0)
        except subprocess.TimeoutExpired:
            return proc, (stdout, stderr)
        stdout.close()
        stderr.close()
        with open(out) as a, open(err) as b:
            text = a.read() + b.read()
        if attempt == 2 or not any(sign in text for sign in REFUSED):
            return proc, (open(out, "a"), open(err, "a"))
        print("[%s] the X server refused the GUI's connection; starting it again" % tag)


def finish(proc, files, tag, timeout=90):
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        check(False, "%s: the GUI ended by itself within %d s" % (tag, timeout))
    for f in files:
        f.close()
    with open(os.path.join(OUT, tag + ".stdout")) as a, open(os.path.join(OUT, tag + ".stderr")) as b:
        text = a.read() + b.read()
    if "could not connect to display" in text:
        print("%s: could not connect to display (the X server refused the connection)" % tag)
    return text


def stream_shots(display, tag):
    """Takes SHOTS screenshots about a second apart while the GUI streams and
    checks each (figure vs chart) and the first against the last. Returns
    [(image, grab start, grab end, view box, figure elevation)]."""
    shots = []
    for i in range(SHOTS):
        img, t0, t1 = grab(display)
        save(img, "%s_%d.png" % (tag, i))
        box = render_view_box(img)
        if not check(box is not None, "%s shot %d: the 3D view is on screen" % (tag, i)):
            return shots
        fig = figure_elevation(img, box)
        last, tail, _ = chart_curve(img, box)
        shots.append((img, t0, t1, box, fig))
        time.sleep(FOLLOW)
        later, _, t2 = grab(display)
        save(later, "%s_%d_later.png" % (tag, i))
        _, later_tail, _ = chart_curve(later, box, TAIL + (t2 - t0))
        if check(fig is not None and last is not None, "%s shot %d: figure and curve drawn" % (tag, i)):
            near_now = tail[0] - MARGIN <= fig <= tail[1] + MARGIN
            near_later = later_tail is not None and later_tail[0] - MARGIN <= fig <= later_tail[1] + MARGIN
            check(near_now or near_later,
                  "%s shot %d: the figure's arm elevation %.1f is among the chart's newest values "
                  "(last %.1f; last %.1f s: %.1f..%.1f; %.1f s later, last %.1f s: %s)"
                  % (tag, i, fig, last, TAIL, tail[0], tail[1], t2 - t0, TAIL + (t2 - t0),
                     "%.1f..%.1f" % later_tail if later_tail else "no curve"))
        time.sleep(max(0.0, 1.1 - FOLLOW))
    if len(shots) >= 2:
        first, final = shots[0], shots[-1]
        x0, y0, x1, y1 = first[3]
        fig_changed = int(np.any(first[0][y0:y1, x0:x1] != final[0][y0:y1, x0:x1], axis=2).sum())
        chart_changed = int(np.any(first[0][y0:y1, x1:] != final[0][y0:y1, x1:], axis=2).sum())
        check(fig_changed > 200, "%s: the figure's pixels changed between the first and the last screenshot (%d px)"
              % (tag, fig_changed))
        check(chart_changed > 200, "%s: the chart's pixels changed between the first and the last screenshot (%d px)"
              % (tag, chart_changed))
        _, _, axes = chart_curve(final[0], final[3])
        # Session 2's spreadsheet shows Field Data: when a reloaded state makes
        # it visible over the idle table (no rows), ParaView picks the first
        # non-empty attribute (vtkSMSpreadSheetViewProxy), and its columns stay.
        if tag == "session1" and check(axes is not None, "%s: the chart's axes found" % tag):
            below = axes[2] + 40  # under the chart's time labels: the spreadsheet of the fusion's output
            sheet_changed = int(np.any(first[0][below:y1, x1:] != final[0][below:y1, x1:], axis=2).sum())
            check(sheet_changed > 200, "%s: the spreadsheet's pixels changed between the first and the last "
                  "screenshot (%d px)" % (tag, sheet_changed))
        figs = [f[4] for f in shots if f[4] is not None]
        check(len(figs) >= 2 and max(figs) - min(figs) >= 10.0,
              "%s: the arm moved across the screenshots (%s deg)" % (tag, ", ".join("%.0f" % f for f in figs)))
    return shots


def wait_for_figure(display, timeout):
    deadline = time.time() + timeout
    while time.time() < deadline:
        img, _, _ = grab(display)
        box = render_view_box(img)
        if box is not None and figure_elevation(img, box) is not None:
            return True
        time.sleep(0.3)
    return False


def main():
    code = ready_for_gui()
    if code is not None:
        return code
    xvfb, display = start_xvfb()
    home = tempfile.mkdtemp(prefix="imu-gui-home-")
    env = dict(os.environ)
    env.update({
        "DISPLAY": display,
        "HOME": home,  # no user settings: every run starts as a new user
        "XDG_CONFIG_HOME": os.path.join(home, ".config"),
        "XDG_RUNTIME_DIR": home,
        "PV_PLUGIN_PATH": PLUGIN_DIR,  # the plugin is loaded at start, as after Tools > Manage Plugins > Auto Load
        "PYTHONPATH": os.path.join(BUILD_DIR, "lib", "python3", "dist-packages") +
        (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else ""),
        "IMU_GUI_OUT": OUT,
    })
    try:
        # --- Session 1: the pipeline built in the GUI, then left to the GUI.
        log_path = os.path.join(OUT, "render.log")
        proc, files = start_paraview(["--script=" + os.path.join(HERE, "live_gui_pipeline.py"),
                                      "--test-script=" + os.path.join(HERE, "live_gui_wait.xml")], env, "session1")
        deadline = time.time() + 60
        while time.time() < deadline and proc.poll() is None and \
                not any(e.get("view") == "script-done" for e in read_log(log_path)):
            time.sleep(0.2)
        check(any(e.get("view") == "script-done" for e in read_log(log_path)), "session 1: the pipeline was built")
        check(wait_for_figure(display, 20), "session 1: the figure appears in the 3D view")
        # The chart's time scale is its curve's width once the window is full.
        while time.time() < deadline and not any((e.get("t") or 0) > WINDOW + 0.5 for e in read_log(log_path)):
            time.sleep(0.2)
        check(any((e.get("t") or 0) > WINDOW + 0.5 for e in read_log(log_path)),
              "session 1: the views kept redrawing the stream by themselves (%.0f s of it drawn)" % WINDOW)
        shots = stream_shots(display, "session1")
        check_against_log(shots, read_log(log_path))
        text = finish(proc, files, "session1")
        bad = problems(text)
        check(not bad, "session 1: no error or warning in the GUI's output (%s)" % "; ".join(bad[:3]))
        if shots:
            save(shots[-1][0], "live_gui.png")

        # --- Session 2: the saved state reloaded; streaming only after the user's Apply.
        state = os.path.join(OUT, "live.pvsm")
        if check(os.path.isfile(state), "session 1 saved its state"):
            proc, files = start_paraview(["--state=" + state,
                                          "--test-script=" + os.path.join(HERE, "live_gui_reload.xml")], env, "session2")
            # The reload XML waits 5 s before it touches anything: look at the idle GUI meanwhile.
            deadline = time.time() + 60
            box = None
            while time.time() < deadline and box is None:
                time.sleep(0.3)
                box = render_view_box(grab(display)[0])
            time.sleep(1.5)
            img, _, _ = grab(display)
            box = render_view_box(img)
            save(img, "session2_idle.png")
            if check(box is not None, "session 2: the reloaded 3D view is on screen"):
                check(figure_elevation(img, box) is None, "session 2: nothing streams before Apply (no figure)")
                last, _, axes = chart_curve(img, box)
                check(axes is not None and last is None, "session 2: the chart is there, with no curve before Apply")
            check(wait_for_figure(display, 25), "session 2: after Streaming + Apply the figure appears")
            time.sleep(WINDOW + 0.5)  # the window fills
            stream_shots(display, "session2")
            text = finish(proc, files, "session2")
            bad = problems(text)
            check(not bad, "session 2: the reload and the start gave no error or warning (%s)" % "; ".join(bad[:3]))
            idle = [l for l in text.splitlines() if l.startswith("IMU Base Station: not streaming")]
            check(len(idle) == 1, "session 2: one informative line about the stopped station (%d)" % len(idle))
    finally:
        xvfb.kill()
        shutil.rmtree(home, ignore_errors=True)
    print("test_live_gui: %d failed" % len(failures))
    return 1 if failures else 0


def check_against_log(shots, log):
    """Session 1: the GUI-side log of finished renders. Both views redraw by
    themselves while streaming, and each screenshot's figure is one of the
    samples the 3D view drew in the second before it."""
    if not shots:
        return
    t_start, t_end = shots[0][1], shots[-1][2]
    for which in ("3d", "chart"):
        n = sum(1 for e in log if e.get("view") == which and t_start <= e["wall"] <= t_end)
        rate = n / max(t_end - t_start, 1e-9)
        check(rate >= 1.0, "session 1: the %s view redrew %.1f times a second by itself (>= 1)" % (which, rate))
    for i, (img, t0, t1, box, fig) in enumerate(shots):
        if fig is None:
            continue
        drawn = [e["elevation"] for e in log if e.get("view") == "3d" and e.get("elevation") is not None
                 and t0 - 1.0 <= e["wall"] <= t1]
        near = min((abs(fig - d) for d in drawn), default=float("inf"))
        check(near <= MARGIN + 1.0, "session 1 shot %d: the figure is a sample the 3D view drew in the second before "
              "(nearest %.1f deg off, %d renders)" % (i, near, len(drawn)))
    with open(os.path.join(OUT, "session1_shots.json"), "w") as f:
        json.dump([{"grab": [s[1], s[2]], "figure": s[4]} for s in shots], f)


if __name__ == "__main__":
    sys.exit(main())
