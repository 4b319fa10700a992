#!/usr/bin/env bash
# Command 2 of the README: the same set-up as the main job, then every test
# (ctest: C++ unit tests, and the pvpython/pvbatch tests under xvfb-run).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/Scripts/setup.sh"
build="${IMU_BUILD_DIR:-$here/build}"
cd "$build"
# One X server of its own for the whole run; the pvpython/pvbatch tests need GLX
# (Debian's ParaView has no EGL or OSMesa, see the README).
source "$here/Scripts/xvfb.sh"
imu_start_xvfb 1280x1024x24
ctest --output-on-failure -j 2 "$@"
