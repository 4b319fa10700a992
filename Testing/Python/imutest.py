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
