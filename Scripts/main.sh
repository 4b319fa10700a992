#!/usr/bin/env bash
# Command 1 of the README, the main job: set-up (Debian packages if missing,
# configure, build into build/), then the plugin in pvbatch on the bundled real
# 16-sensor recording and the virtual subject. Output folder: $1 (default output/).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/Scripts/setup.sh"
build="${IMU_BUILD_DIR:-$here/build}"
out="${1:-$here/output}"
mkdir -p "$out"
export PYTHONPATH="$build/lib/python3/dist-packages${PYTHONPATH:+:$PYTHONPATH}"
export IMU_BUILD_DIR="$build"
# Debian's ParaView renders through GLX only: give it a virtual display when there is none.
if [ -z "${DISPLAY:-}" ]; then
  source "$here/Scripts/xvfb.sh"
  imu_start_xvfb 1920x1080x24
fi
pvbatch --force-offscreen-rendering "$here/Scripts/main_job.py" --output "$out"
echo "[main] results in $out"
