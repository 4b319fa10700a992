# SPDX-License-Identifier: BSD-3-Clause
"""The study runner (imumocap/study.py) on a small generated study, on 1 process and on 2 MPI
ranks (mpiexec -n 2 pvbatch --symmetric).

The study: the bundled virtual subject (tasks A, B, C with optical markers) as sub-01 and a
copy as sub-02 whose task C recording is broken. Checked:
- both runs finish, the broken trial is one "failed" row of the summary naming the file and
  line, and the five others are done;
- the 2-rank run writes exactly the files of the 1-process run, byte for byte (joint angles,
  plots, per-trial JSON, the summary), the ranks sharing the trials;
- the summary's range of motion and mean of a joint equal those computed here with numpy from
  the joint angles the run wrote, and the trials with an optical reference have RMSE and r
  (elbow flexion in task B within 3 deg, r > 0.99: the pipeline's known accuracy);
- the derivative folder has a BIDS dataset_description (DatasetType derivative);
- a configuration naming an unknown property stops the run with exit code 2 and its name.
Skipped (exit 77) without mpiexec or pvbatch.
"""
import csv
import hashlib
import json
import os
import shutil
import tempfile
import time

import imutest

import numpy as np

mpiexec, pvbatch = shutil.which("mpiexec"), shutil.which("pvbatch")
if not mpiexec or not pvbatch:
    imutest.skip("mpiexec or pvbatch not found")

chk = imutest.Checker("test_study_mpi")
STUDY = os.path.join(imutest.BUILD_DIR, "lib", "python3", "dist-packages", "imumocap", "study.py")
# pvpython initialised MPI as a singleton: its OMPI_/PMIX_ variables would make the child
# mpiexec believe it runs inside a job (it exits at once); the children get a clean environment.
env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_", "ORTE_", "OPAL_"))}
env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")


def files(root):
    out = {}
    for d, _, fs in os.walk(root):
        if ".ranks" in d.split(os.sep):
            continue
        for f in fs:
            p = os.path.join(d, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, root)] = hashlib.sha256(fh.read()).hexdigest()
    return out


with tempfile.TemporaryDirectory() as tmp:
    ds = os.path.join(tmp, "study")
    shutil.copytree(os.path.join(imutest.DATA_DIR, "virtual-subject"), ds)
    os.makedirs(os.path.join(ds, "sub-02", "motion"))
    for f in os.listdir(os.path.join(ds, "sub-01", "motion")):
        shutil.copy(os.path.join(ds, "sub-01", "motion", f),
                    os.path.join(ds, "sub-02", "motion", f.replace("sub-01_", "sub-02_")))
    broken = os.path.join(ds, "sub-02", "motion", "sub-02_task-C_tracksys-imu_motion.tsv")
    with open(broken, "w", encoding="utf-8") as fh:
        fh.write("garbage\tline\n")
    config = os.path.join(tmp, "config.json")
    with open(config, "w", encoding="utf-8") as fh:
        json.dump({"stages": [{"proxy": "IMUOrientationFusion", "properties": {}},
                              {"proxy": "IMUSkeleton", "properties": {}}],
                   "reference": {"tracksys": "optical"}}, fh)
    outs, times = {}, {}
    for ranks in (1, 2):
        out = os.path.join(tmp, "out%d" % ranks)
        cmd = [pvbatch, STUDY, ds, config, out] if ranks == 1 else \
            [mpiexec, "-n", "2", pvbatch, "--symmetric", STUDY, ds, config, out]
        t0 = time.time()
        run = imutest.run_display_retry(cmd, env=env, timeout=900)
        times[ranks] = time.time() - t0
        progress = [l for l in run.stdout.splitlines() if l.startswith("[study")]
        chk.check(run.returncode == 0, "%d rank(s): exit %d %s %s" % (ranks, run.returncode, run.stderr[-1500:],
                                                                   run.stdout[-500:]))
        chk.check(sum(": done (" in l for l in progress) == 5 and sum("FAILED" in l for l in progress) == 1,
                  "%d rank(s): one progress line per trial, 5 done, 1 failed: %s" % (ranks, progress))
        if ranks == 2:
            chk.check(any("rank 1/2" in l for l in progress) and any("rank 0/2" in l for l in progress),
                      "both ranks ran trials")
        outs[ranks] = out
    print("study wall time: 1 process %.1f s, 2 ranks %.1f s" % (times[1], times[2]))
    f1, f2 = files(outs[1]), files(outs[2])
    chk.check(f1 == f2 and len(f1) > 10, "2 ranks wrote exactly the files of 1 process (%d files)" % len(f1))

    with open(os.path.join(outs[1], "study_summary.tsv"), newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh, delimiter="\t"))
    failed = [r for r in rows if r["status"] == "failed"]
    chk.check(len(failed) == 1 and failed[0]["trial"].endswith("sub-02_task-C_tracksys-imu_motion.tsv")
              and "sub-02_task-C_tracksys-imu_motion.tsv:1:" in failed[0]["error"],
              "the broken trial is one failed row naming file and line: %s" % failed)
    # the summary against the written joint angles (numpy)
    trial = "sub-01/motion/sub-01_task-B_tracksys-imu_motion.tsv"
    stem = os.path.join(outs[1], "sub-01", "motion", "sub-01_task-B_tracksys-imu_desc-jointangles")
    with open(stem + "_motion.tsv", encoding="utf-8") as fh:
        data = np.array([[float("nan") if x == "n/a" else float(x) for x in l.rstrip("\n").split("\t")] for l in fh])
    with open(stem + "_channels.tsv", newline="", encoding="utf-8") as fh:
        channels = [r["name"] for r in csv.DictReader(fh, delimiter="\t")]
    col = data[:, channels.index("elbow_left_JNTANG_flexion")] if "elbow_left_JNTANG_flexion" in channels else None
    row = [r for r in rows if r["trial"] == trial and r["joint"] == "elbow_left" and r["component"] == "flexion"]
    if chk.check(col is not None and len(row) == 1, "elbow_left flexion in the angles and the summary (%s)" % channels[:6]):
        v = col[np.isfinite(col)]
        chk.check(abs(float(row[0]["range_of_motion_deg"]) - (v.max() - v.min())) < 1e-4 * max(1, v.max() - v.min())
                  and abs(float(row[0]["mean_deg"]) - v.mean()) < 1e-4 * max(1, abs(v.mean())),
                  "range of motion and mean as numpy computes them: %s vs %.4f, %.4f" % (row[0], v.max() - v.min(), v.mean()))
        chk.check(float(row[0]["rmse_offset_removed_deg"]) < 3.0 and float(row[0]["pearson_r"]) > 0.99,
                  "task B elbow flexion against the optical markers' angles: RMSE %s (%s with the offset removed), r %s"
                  % (row[0]["rmse_deg"], row[0]["rmse_offset_removed_deg"], row[0]["pearson_r"]))
    chk.check(os.path.exists(stem + ".png"), "the joint-angle plot")
    with open(os.path.join(outs[1], "dataset_description.json"), encoding="utf-8") as fh:
        chk.check(json.load(fh).get("DatasetType") == "derivative", "a BIDS derivative dataset")

    with open(config, "w", encoding="utf-8") as fh:
        json.dump({"stages": [{"proxy": "IMUSkeleton", "properties": {"NoSuchProperty": 1}}]}, fh)
    run = imutest.run_display_retry([pvbatch, STUDY, ds, config, os.path.join(tmp, "bad")], env=env, timeout=300)
    chk.check(run.returncode == 2 and "NoSuchProperty" in run.stderr, "a bad configuration: exit 2 naming it (%d, %s)"
              % (run.returncode, run.stderr[-300:]))
chk.done()
