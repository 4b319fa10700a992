"""Helpers shared by the pvpython/pvbatch tests (paths, plugin loading, checks)."""
import os
import sys

SOURCE_DIR = os.environ.get("IMU_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD_DIR = os.environ.get("IMU_BUILD_DIR", os.path.join(SOURCE_DIR, "build"))
SHARED_DATA_DIR = os.environ.get("IMU_SHARED_DATA_DIR", os.path.join(SOURCE_DIR, "..", "shared", "data"))
OUTPUT_DIR = os.environ.get("IMU_TEST_OUTPUT", os.path.join(BUILD_DIR, "Testing", "output"))
DATA_DIR = os.path.join(SOURCE_DIR, "Data")
SKIP = 77


def plugin_path():
    path = os.environ.get("IMU_PLUGIN")
    if not path:
        path = os.path.join(BUILD_DIR, "lib", "paraview-plugins", "IMUMotionCapture", "IMUMotionCapture.so")
    return path


def load_plugin(ns):
    """Imports the wrapped classes (so client-side objects have their real type)
    and loads the plugin's proxies into the namespace `ns` (usually globals())."""
    import imumocap  # noqa: F401  (must come before proxies are created)
    from paraview.simple import LoadPlugin
    LoadPlugin(plugin_path(), remote=False, ns=ns)


def load_script(name):
    """Scripts/<name>.py as a module (the scripts are programs, not a package)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(name, os.path.join(SOURCE_DIR, "Scripts", name + ".py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


DISPLAY_SIGNS = ("bad X server connection", "cannot open display", "could not connect to display")


def run_display_retry(cmd, **kwargs):
    """subprocess.run(cmd, capture_output=True, text=True, **kwargs), run again (at most twice
    more) when it failed only because the X server refused the connection, as
    Testing/display_retry.py does for whole tests (Xvfb under load closes about 3 in 100 new
    connections at once): for the pvbatch processes a test starts itself."""
    import subprocess
    for attempt in range(3):
        r = subprocess.run(cmd, capture_output=True, text=True, errors="replace", **kwargs)
        if r.returncode == 0 or not any(sign in (r.stdout or "") + (r.stderr or "") for sign in DISPLAY_SIGNS):
            return r
        print("[run_display_retry] the X server refused the connection (attempt %d of 3); running again"
              % (attempt + 1), flush=True)
    return r


def skip(reason):
    print("SKIP:", reason)
    sys.exit(SKIP)


class Checker:
    """Counts failed checks; `done()` prints a summary and exits non-zero on any failure."""

    def __init__(self, name):
        self.name = name
        self.failures = 0
        self.count = 0

    def check(self, condition, message):
        self.count += 1
        if not condition:
            self.failures += 1
            print("FAIL:", message)
        return condition

    def done(self):
        print("%s: %d passed, %d failed" % (self.name, self.count - self.failures, self.failures))
        sys.exit(1 if self.failures else 0)


BASELINE_DIR = os.path.join(SOURCE_DIR, "Testing", "Baselines")


def compare_image(image_path, baseline_name, threshold=0.05):
    """Compares a rendered PNG with Testing/Baselines/<baseline_name> using VTK's
    vtkImageDifference (the metric of VTK's own regression tests: averaged
    thresholded error per pixel, tolerant to 1-pixel shifts). Returns (ok, error).
    With IMU_UPDATE_BASELINES=1 in the environment the baseline is (re)written
    from the image instead, for a developer who changed the picture on purpose."""
    import shutil
    from paraview.vtk.vtkIOImage import vtkPNGReader
    from paraview.vtk.vtkImagingCore import vtkImageDifference  # noqa: F401
    baseline = os.path.join(BASELINE_DIR, baseline_name)
    if os.environ.get("IMU_UPDATE_BASELINES") == "1":
        os.makedirs(BASELINE_DIR, exist_ok=True)
        shutil.copyfile(image_path, baseline)
        print("baseline written:", baseline)
    if not os.path.exists(baseline):
        print("no baseline", baseline, "(run with IMU_UPDATE_BASELINES=1 to create it)")
        return False, float("inf")
    readers = []
    for path in (image_path, baseline):
        r = vtkPNGReader()
        r.SetFileName(path)
        r.Update()
        readers.append(r)
    dims = [r.GetOutput().GetDimensions() for r in readers]
    if dims[0] != dims[1]:
        print("image size", dims[0], "differs from the baseline's", dims[1])
        return False, float("inf")
    diff = vtkImageDifference()
    diff.SetInputConnection(readers[0].GetOutputPort())
    diff.SetImageConnection(readers[1].GetOutputPort())
    diff.Update()
    error = diff.GetThresholdedError()
    print("image difference against %s: %.4f (threshold %.4f)" % (baseline_name, error, threshold))
    return error <= threshold, error


class Messages:
    """Collects a VTK object's warnings and errors (its WarningEvent /
    ErrorEvent observers receive the message text; with an observer VTK does
    not print it). The executive's own "algorithm failed" error is kept too."""

    def __init__(self, obj):
        from vtkmodules.util.misc import calldata_type
        from vtkmodules.util.vtkConstants import VTK_STRING
        self.warnings = []
        self.errors = []

        @calldata_type(VTK_STRING)
        def on_warning(caller, event, text):
            self.warnings.append(str(text))

        @calldata_type(VTK_STRING)
        def on_error(caller, event, text):
            self.errors.append(str(text))

        self._callbacks = (on_warning, on_error)  # alive as long as the observers
        obj.AddObserver("WarningEvent", on_warning)
        obj.AddObserver("ErrorEvent", on_error)
        if hasattr(obj, "GetExecutive"):
            obj.GetExecutive().AddObserver("ErrorEvent", on_error)


class TextCapture:
    """Replaces VTK's output window so the text lines (vtkOutputWindowDisplayText)
    can be counted; `close()` puts the previous one back."""

    def __init__(self):
        from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow
        self._previous = vtkOutputWindow.GetInstance()
        self._previous.Register(None)
        self.window = vtkStringOutputWindow()
        vtkOutputWindow.SetInstance(self.window)

    def lines(self):
        return [l for l in self.window.GetOutput().splitlines() if l.strip()]

    def close(self):
        from vtkmodules.vtkCommonCore import vtkOutputWindow
        vtkOutputWindow.SetInstance(self._previous)
