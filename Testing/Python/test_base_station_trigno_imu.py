# SPDX-License-Identifier: BSD-3-Clause
"""The live Delsys Trigno path with the 9-axis data of Trigno IM / Avanti sensors, to the
skeleton (pvpython).

The Trigno Control Utility emulator (<build>/bin/imu_trigno_emulator) serves the IM auxiliary
port (--imu: acceleration, rate of turn and magnetic field per sensor) with the virtual subject
doing task A (--subject) on 16 paired slots. IMUBaseStation (Driver 2, TrignoIMU on, the
default) -> IMUOrientationFusion -> IMUSkeleton, polled as the GUI does. Checked:
- the window has ACCEL, GYRO and MAGN for the 16 thesis points, no NaN, in the units of the
  contract: |ACCEL| about g and |GYRO| small in the still start, and every value the virtual
  subject's own (its IMUVirtualSubject proxy with the emulator's options) to float32 precision,
  through g, deg/s and uT on the wire;
- the skeleton calibrates from the still start once the session has run 8 s and then shows its
  18 points, as the USB and simulated paths do.
The legacy accelerometer port (TrignoIMU off) is test_base_station_trigno's.
"""
import os
import re
import select
import subprocess
import time

import imutest

import numpy as np

EMULATOR = os.path.join(imutest.BUILD_DIR, "bin", "imu_trigno_emulator")
if not os.access(EMULATOR, os.X_OK):
    imutest.skip("no emulator binary at %s" % EMULATOR)

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

chk = imutest.Checker("test_base_station_trigno_imu")
RATE = 100.0
POINTS = ["pelvis", "sternum", "shoulder_left", "shoulder_right", "upper_arm_left", "upper_arm_right",
          "forearm_left", "forearm_right", "hand_left", "hand_right", "upper_leg_left", "upper_leg_right",
          "lower_leg_left", "lower_leg_right", "foot_left", "foot_right"]

proc = subprocess.Popen([EMULATOR, "--watch-stdin", "--imu", "--subject", "--paired", "1-16", "--rate", str(RATE)],
                        stdin=subprocess.PIPE, stdout=subprocess.PIPE, universal_newlines=True)
try:
    ready, _, _ = select.select([proc.stdout], [], [], 30.0)
    line = proc.stdout.readline() if ready else ""
    m = re.match(r"^command (\d+) aux (\d+) emg (\d+)$", line.strip())
    if not chk.check(m is not None, "the emulator printed its ports: %r" % line):
        chk.done()
    cmd_port, aux_port = int(m.group(1)), int(m.group(2))
    out_dir = os.path.join(imutest.OUTPUT_DIR, "base_station_trigno_imu")
    src = IMUBaseStation(Driver=2, TrignoCommandPort=cmd_port, TrignoDataPort=aux_port,  # noqa: F821
                         RecordingDirectory=out_dir, Streaming=1)
    chk.check(src.TrignoIMU == 1, "TrignoIMU is on by default")
    fus = IMUOrientationFusion(Input=src)  # noqa: F821
    sk = IMUSkeleton(Input=fus)  # noqa: F821
    obj = src.GetClientSideObject()
    figure_points, first_table, calibrated_at = [], None, None
    t_end = time.time() + 60.0
    while time.time() < t_end:
        if not obj.GetNeedsUpdate():
            time.sleep(0.05)
            continue
        src.MarkModified(src)
        src.UpdatePipeline()
        sk.UpdatePipeline()
        table = obj.GetOutputDataObject(0)
        n = table.GetNumberOfRows()
        if first_table is None and n > 100:
            first_table = servermanager.Fetch(src)
        figure = sk.GetClientSideObject().GetOutputDataObject(0)
        if figure.GetNumberOfPoints() > 0:
            if calibrated_at is None:
                calibrated_at = table.GetColumnByName("time").GetValue(n - 1)
            figure_points.append(figure.GetNumberOfPoints())
            if len(figure_points) >= 5:
                break
    src.Streaming = 0
    src.UpdatePipeline()

    if chk.check(first_table is not None, "the live window filled"):
        t = first_table
        names = [t.GetColumnName(i) for i in range(t.GetNumberOfColumns())]
        for p in POINTS:
            for typ in ("ACCEL", "GYRO", "MAGN"):
                chk.check(p + "_" + typ in names, "%s_%s streamed" % (p, typ))
        acc = vtk_to_numpy(t.GetColumnByName("pelvis_ACCEL"))
        gyr = vtk_to_numpy(t.GetColumnByName("pelvis_GYRO"))
        mag = vtk_to_numpy(t.GetColumnByName("upper_arm_left_MAGN"))
        chk.check(np.isfinite(acc).all() and np.isfinite(gyr).all() and np.isfinite(mag).all(), "no NaN")
        chk.check(abs(np.linalg.norm(acc, axis=1).mean() - 9.81) < 0.3, "|ACCEL| about g at the still start")
        chk.check(np.linalg.norm(gyr, axis=1).max() < 0.2, "|GYRO| small at the still start (rad/s)")
        # the reference: the virtual subject itself (its proxy, the emulator's options: task A,
        # 10 repetitions, seed 2017, the rate), sample k = session sample k, to float32 precision
        vs = IMUVirtualSubject(Task=1, Repetitions=10, SamplingRate=RATE, RandomSeed=2017)  # noqa: F821
        ref = servermanager.Fetch(vs)
        rows = t.GetNumberOfRows()
        for p, typ in (("pelvis", "ACCEL"), ("pelvis", "GYRO"), ("upper_arm_left", "MAGN"), ("foot_right", "GYRO")):
            got = vtk_to_numpy(t.GetColumnByName(p + "_" + typ))
            want = vtk_to_numpy(ref.GetColumnByName(p + "_" + typ))[:rows]
            err = np.abs(got - want).max() / max(1e-9, np.abs(want).max())
            chk.check(err < 1e-5, "%s_%s equals the virtual subject's to float precision (relative %.1e)" % (p, typ, err))
    chk.check(calibrated_at is not None and 8.0 <= calibrated_at < 10.5,
              "the skeleton calibrated once the session ran 8 s (at %s s)" % calibrated_at)
    chk.check(len(figure_points) >= 5 and all(p == 18 for p in figure_points),
              "the figure follows the stream with its 18 points: %s" % figure_points)

finally:
    try:
        proc.stdin.close()
        proc.wait(timeout=10)
    except Exception:  # noqa: BLE001
        proc.kill()
chk.done()
