# SPDX-License-Identifier: BSD-3-Clause
"""BVH checked with a real client: Blender imports what BVHWriter wrote.

IMU Skeleton's JointCentres of (1) the virtual subject walking (true orientations, full
body with the head) and (2) OpenSense's real Xsens lower-body trial are written as .bvh
(centimetres) through the BVHWriter proxy; Blender (Debian's `blender`, background mode)
imports each with its default axes (BVH y up to Blender z up) and a scale of 0.01, and
reports its bones' world positions at several frames. Every bone's head must be the
skeleton's joint centre and every leaf bone's tail the end landmark (toe, finger, head top),
within 1 mm. Skipped (exit 77) when blender is not installed (Scripts/setup.sh installs it).
"""
import json
import os
import shutil
import subprocess
import tempfile

import imutest

import numpy as np

blender = shutil.which("blender")
if not blender:
    imutest.skip("blender is not installed (Scripts/setup.sh installs Debian's blender)")

imutest.load_plugin(globals())
from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: E402,F401,F403
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

chk = imutest.Checker("test_bvh_blender")
HEAD = {"pelvis": "pelvis", "thorax": "pelvis", "thigh_left": "hip_left", "shank_left": "knee_left",
        "foot_left": "ankle_left", "thigh_right": "hip_right", "shank_right": "knee_right",
        "foot_right": "ankle_right", "head": "neck", "scapula_left": "neck", "upper_arm_left": "shoulder_left",
        "forearm_left": "elbow_left", "hand_left": "wrist_left", "scapula_right": "neck",
        "upper_arm_right": "shoulder_right", "forearm_right": "elbow_right", "hand_right": "wrist_right"}
TAIL = {"foot_left": "toe_left", "foot_right": "toe_right", "hand_left": "finger_left",
        "hand_right": "finger_right", "head": "head_top"}

BLENDER_SCRIPT = r"""
import bpy, json, sys
args = json.loads(sys.argv[sys.argv.index("--") + 1])
bpy.ops.wm.read_factory_settings(use_empty=True)
# Debian 12's Blender 3.4 runs on Python 3.11, where open() no longer takes mode "rU", and its
# BVH importer still passes it (Blender's own builds bundle an older Python): its open() drops the
# "U", nothing else changes.
import builtins, addon_utils
addon_utils.enable("io_anim_bvh")
import io_anim_bvh.import_bvh as _imp
_imp.open = lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k)
bpy.ops.import_anim.bvh(filepath=args["bvh"], global_scale=0.01, frame_start=1, use_fps_scale=False,
                        rotate_mode="NATIVE", axis_forward="-Z", axis_up="Y")
arm = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"][0]
out = {"frames": {}, "leaves": [b.name for b in arm.data.bones if not b.children]}
for f in args["frames"]:
    bpy.context.scene.frame_set(f + 1)
    out["frames"][str(f)] = {pb.name: {"head": list(arm.matrix_world @ pb.head), "tail": list(arm.matrix_world @ pb.tail)}
                             for pb in arm.pose.bones}
print("IMU_BLENDER_JSON " + json.dumps(out))
"""


def check_with_blender(name, skeleton, expect_joints):
    centres = servermanager.Fetch(skeleton, idx=2)
    rows = centres.GetNumberOfRows()
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, name + ".bvh")
        w = BVHWriter(Input=OutputPort(skeleton, 2), FileName=path)  # noqa: F821
        w.UpdatePipeline()
        if not chk.check(os.path.exists(path), "%s: the BVH was written" % name):
            return
        frames = sorted({0, rows // 4, rows // 2, (3 * rows) // 4, rows - 1})
        script = os.path.join(tmp, "import.py")
        with open(script, "w", encoding="utf-8") as fh:
            fh.write(BLENDER_SCRIPT)
        run = subprocess.run([blender, "-b", "--factory-startup", "--python", script, "--",
                              json.dumps({"bvh": path, "frames": frames})],
                             capture_output=True, text=True, timeout=300)
        line = [l for l in run.stdout.splitlines() if l.startswith("IMU_BLENDER_JSON ")]
        if not chk.check(run.returncode == 0 and line, "%s: blender imported the BVH (rc %d): %s"
                         % (name, run.returncode, run.stderr[-2000:] + run.stdout[-2000:])):
            return
        got = json.loads(line[0].split(" ", 1)[1])
    bones = set(got["frames"][str(frames[0])])
    chk.check(bones == set(expect_joints), "%s: Blender's bones are the joints: %s" % (name, sorted(bones)))
    worst, where = 0.0, ""
    for f in frames:
        for bone, pos in got["frames"][str(f)].items():
            pairs = [("head", HEAD.get(bone))]
            if bone in got["leaves"] and bone in TAIL:
                pairs.append(("tail", TAIL[bone]))
            for end, landmark in pairs:
                if landmark is None:
                    continue
                want = vtk_to_numpy(centres.GetColumnByName(landmark + "_POS"))[f]
                d = np.linalg.norm(np.array(pos[end]) - want)
                if d > worst:
                    worst, where = d, "%s %s (%s) frame %d" % (bone, end, landmark, f)
    chk.check(worst < 1e-3, "%s: Blender's joints within 1 mm of the skeleton's (worst %.3g m at %s)"
              % (name, worst, where))
    print("%s: %d frames, worst %.2e m" % (name, len(frames), worst))


# 1. the virtual subject walking, full body with the head
vs = IMUVirtualSubject(Task=5, Repetitions=2, IdealSensors=1, IncludeHead=1)  # noqa: F821
sk = IMUSkeleton(Input=OutputPort(vs, 1), IncludeHead=1)  # noqa: F821
sk.UpdatePipeline()
check_with_blender("virtual_walking", sk, list(HEAD))

# 2. OpenSense's Xsens lower-body trial (a real recording; no arm sensors)
xs = os.path.join(imutest.DATA_DIR, "xsens-mtmanager", "sourcedata")
trial = XsensMTReader(FileName=os.path.join(xs, "MT_012005D6_009-001_00B42268.txt"),  # noqa: F821
                      MappingFile=os.path.join(xs, "myIMUMappings.xml"))
sk2 = IMUSkeleton(Input=trial)  # noqa: F821
sk2.UpdatePipeline()
check_with_blender("xsens_opensense", sk2, ["pelvis", "thorax", "thigh_left", "shank_left", "foot_left",
                                           "thigh_right", "shank_right", "foot_right", "scapula_left",
                                           "scapula_right"])
chk.done()
