#!/usr/bin/env bash
# Sourced by main.sh and test.sh: gives the run its own virtual X display.
# Xvfb picks a free display number itself (-displayfd), so runs side by side
# never share or race for one (xvfb-run -a can, and then a renderer aborts
# with "bad X server connection" when the other run's server goes away).
imu_start_xvfb() {
  local screen="${1:-1920x1080x24}" numfile
  numfile="$(mktemp)"
  Xvfb -displayfd 9 -screen 0 "$screen" -nolisten tcp 9>"$numfile" >/dev/null 2>&1 &
  IMU_XVFB_PID=$!
  for _ in $(seq 100); do
    [ -s "$numfile" ] && break
    sleep 0.1
  done
  if [ ! -s "$numfile" ]; then
    echo "[xvfb] Xvfb did not start" >&2
    rm -f "$numfile"
    return 1
  fi
  export DISPLAY=":$(tr -d '[:space:]' < "$numfile")"
  rm -f "$numfile"
  trap 'kill "$IMU_XVFB_PID" 2>/dev/null || true' EXIT
  echo "[xvfb] virtual display $DISPLAY"
}
