# SPDX-License-Identifier: BSD-3-Clause
"""Whole studies: every trial of a Motion-BIDS dataset through one pipeline, on MPI ranks.

Run with pvbatch, on one process or on N MPI ranks (ParaView's own parallel engine; each
rank runs its share of the trials with its own local pipeline, ``--symmetric``)::

    pvbatch build/lib/python3/dist-packages/imumocap/study.py DATASET CONFIG.json [OUT]
    mpiexec -n 4 pvbatch --symmetric build/lib/python3/dist-packages/imumocap/study.py DATASET CONFIG.json [OUT]

On a cluster the same command runs under the scheduler's launcher (``srun pvbatch
--symmetric ...`` under Slurm) with as many ranks as wanted; OUT must be on a file system
every rank sees (rank 0 gathers the per-trial results from it).

Trials: every ``sub-*/[ses-*/]motion/*_tracksys-<imu>_motion.tsv`` of DATASET (``imu`` by
default, ``"tracksys"`` in the configuration), sorted by path; trial i goes to rank
i mod N. Per trial the configuration's stages run in order from the MotionBIDSReader (each
``{"proxy": "<proxy name>", "properties": {...}}``, e.g. IMUCalibration,
IMUButterworthFilter, IMUOrientationFusion, IMUSkeleton, with the properties of the GUI);
the last stage must be IMUSkeleton. When the trial has an optical reference (the same
entities with ``tracksys-<reference.tracksys>``, ``optical`` by default) and the
configuration has ``"reference"``, IMUMarkerAngles on it (its ``properties``) and
IMUOpticalComparison (``comparison``) give RMSE and Pearson r per joint component.

Written into OUT (default DATASET/derivatives/imumocap-study): per trial, under the
trial's ``sub-*/[ses-*/]motion/``, the joint angles as a Motion-BIDS derivative
(``<entities>_desc-jointangles_motion.tsv``), a joint-angle plot (``_desc-jointangles.png``)
and ``_desc-summary.json``; at the top ``study_summary.tsv`` (one row per trial, joint and
component: range of motion, mean, and RMSE and r where an optical reference is present;
RMSE with the mean offset removed; a failed trial is one row with its error, and does not
stop the others) and
``dataset_description.json`` (a BIDS derivative). Progress is one line per trial on
standard output.
"""
import glob
import json
import math
import os
import re
import sys
import time
import traceback

SUMMARY_COLUMNS = ["trial", "status", "joint", "component", "range_of_motion_deg", "mean_deg",
                   "rmse_deg", "rmse_offset_removed_deg", "pearson_r", "error"]


class ConfigError(ValueError):
    """A configuration that cannot be used (the message names the entry)."""


def load_config(path):
    try:
        with open(path, encoding="utf-8") as fh:
            cfg = json.load(fh)
    except (OSError, ValueError) as e:
        raise ConfigError("%s: %s" % (path, e))
    if not isinstance(cfg, dict) or not isinstance(cfg.get("stages"), list) or not cfg["stages"]:
        raise ConfigError("%s: needs a non-empty \"stages\" list" % path)
    for i, st in enumerate(cfg["stages"]):
        if not isinstance(st, dict) or not isinstance(st.get("proxy"), str):
            raise ConfigError("%s: stages[%d] needs a \"proxy\" name" % (path, i))
        if not isinstance(st.get("properties", {}), dict):
            raise ConfigError("%s: stages[%d].properties must be an object" % (path, i))
    if cfg["stages"][-1]["proxy"] != "IMUSkeleton":
        raise ConfigError("%s: the last stage must be IMUSkeleton (its joint angles are the study's)" % path)
    return cfg


def find_trials(dataset, tracksys="imu"):
    pattern = re.compile(r"^sub-[^_/]+(_ses-[^_/]+)?_.*_tracksys-%s(_[^/]*)?_motion\.tsv$" % re.escape(tracksys))
    found = []
    for path in glob.glob(os.path.join(dataset, "sub-*", "**", "motion", "*_motion.tsv"), recursive=True):
        rel = os.path.relpath(path, dataset)
        if "derivatives" in rel.split(os.sep):
            continue
        if pattern.match(os.path.basename(path)):
            found.append(path)
    return sorted(found)


def reference_of(trial, tracksys, reference):
    path = trial.replace("_tracksys-%s" % tracksys, "_tracksys-%s" % reference)
    return path if path != trial and os.path.exists(path) else None


def _apply(proxy, props, where):
    for name, value in props.items():
        if not hasattr(proxy, name) or proxy.GetProperty(name) is None:
            raise ConfigError("%s: no property %s" % (where, name))
        try:
            setattr(proxy, name, value)
        except Exception as e:  # noqa: BLE001 (ParaView raises ValueError or TypeError)
            raise ConfigError("%s: %s = %r: %s" % (where, name, value, e))


def _messages(proxy):
    """Errors the proxy's VTK object reports (VTK does not raise them into Python)."""
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.util.vtkConstants import VTK_STRING
    errors = []

    @calldata_type(VTK_STRING)
    def on_error(caller, event, text):
        # "ERROR: In <file>, line <n>\n<class> (<address>): <message>": the message alone;
        # the executive's "returned failure for request" adds nothing
        text = str(text)
        if "returned failure for request" in text:
            return
        m = re.search(r"\(0x[0-9a-fA-F]+\): (.*)", text, re.S)
        errors.append((m.group(1) if m else text).strip().split("\n")[0])

    obj = proxy.GetClientSideObject()
    obj.AddObserver("ErrorEvent", on_error)
    obj.GetExecutive().AddObserver("ErrorEvent", on_error)
    return errors, on_error


def validate(ns, cfg):
    """Every proxy and property of the configuration exists (checked on every rank before
    any trial, so that a bad configuration stops all ranks alike; on the proxies'
    prototypes, nothing is created)."""
    from paraview import servermanager as sm
    pxm = sm.ProxyManager().SMProxyManager

    def check(group, name, props, where):
        if name not in ns:
            raise ConfigError("%s: no proxy %s" % (where, name))
        proto = pxm.GetPrototypeProxy(group, name)
        if proto is None:
            raise ConfigError("%s: no proxy %s in group %s" % (where, name, group))
        for p in props:
            if proto.GetProperty(p) is None:
                raise ConfigError("%s: no property %s" % (where, p))

    for i, st in enumerate(cfg["stages"]):
        check("filters", st["proxy"], st.get("properties", {}), "stages[%d] (%s)" % (i, st["proxy"]))
    if "reference" in cfg:
        ref = cfg["reference"]
        if not isinstance(ref, dict):
            raise ConfigError("reference must be an object")
        check("filters", "IMUMarkerAngles", ref.get("properties", {}), "reference (IMUMarkerAngles)")
        check("filters", "IMUOpticalComparison", ref.get("comparison", {}), "reference.comparison (IMUOpticalComparison)")


def _trial_name(dataset, path):
    return os.path.relpath(path, dataset)


def _plot(angles, png, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from vtkmodules.util.numpy_support import vtk_to_numpy
    t = vtk_to_numpy(angles.GetColumnByName("time"))
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    for joint in ("hip_left", "hip_right", "knee_left", "knee_right", "elbow_left", "elbow_right"):
        a = angles.GetColumnByName(joint + "_JNTANG")
        if a is not None:
            ax.plot(t, vtk_to_numpy(a)[:, 0], label=joint + " " + (a.GetComponentName(0) or ""), linewidth=1.0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("angle (deg)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def _finite(values):
    return [v for v in values if v == v and not math.isinf(v)]


def run_trial(ns, dataset, out, trial, cfg):
    """Runs one trial; returns its summary rows (dicts). Raises on failure."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    tracksys = cfg.get("tracksys", "imu")
    errors_of = []
    reader = ns["MotionBIDSReader"](FileName=trial)
    errors, _keep = _messages(reader)
    stage = reader
    chain = [reader]
    keep = [_keep]
    for i, st in enumerate(cfg["stages"]):
        stage = ns[st["proxy"]](Input=stage)
        chain.append(stage)
        _apply(stage, st.get("properties", {}), "stages[%d] (%s)" % (i, st["proxy"]))
        e, k = _messages(stage)
        keep.append(k)
        errors_of.append(e)
    # A trial runs once: each stage's output is released once the next stage has read it
    # (VTK's ReleaseDataFlag), so a long trial never holds the raw table, the filtered one
    # and the fused one at once; the last stage's outputs are kept for the writers below.
    for p in chain[:-1]:
        p.GetClientSideObject().SetReleaseDataFlag(1)
    # The local VTK pipeline, not the proxy's parallel update: under --symmetric every rank
    # runs whole trials of its own, so no request may split a trial into pieces.
    sk = stage.GetClientSideObject()
    sk.Update(1)
    angles = sk.GetOutputDataObject(1)
    messages = errors + [m for e in errors_of for m in e]
    if messages or angles is None or angles.GetNumberOfRows() == 0:
        raise RuntimeError("; ".join(messages) or "the skeleton gave no joint angles")
    rel = os.path.relpath(os.path.dirname(trial), dataset)
    stem = os.path.basename(trial)[: -len("_motion.tsv")]
    folder = os.path.join(out, rel)
    os.makedirs(folder, exist_ok=True)
    angles_tsv = os.path.join(folder, stem + "_desc-jointangles_motion.tsv")
    import imumocap
    writer = imumocap.vtkMotionBIDSWriter()
    writer.SetInputConnection(sk.GetOutputPort(1))
    writer.SetFileName(angles_tsv)
    writer.SetWriteDatasetDescription(False)
    writer.SetSignificantDigits(int(cfg.get("significant_digits", 9)))
    if not writer.Write():
        raise RuntimeError("%s: the joint angles could not be written" % angles_tsv)
    _plot(angles, os.path.join(folder, stem + "_desc-jointangles.png"), _trial_name(dataset, trial))
    metrics = {}
    ref = reference_of(trial, tracksys, cfg.get("reference", {}).get("tracksys", "optical")) \
        if "reference" in cfg else None
    if ref:
        optical = ns["MotionBIDSReader"](FileName=ref)
        marker = ns["IMUMarkerAngles"](Input=optical)
        _apply(marker, cfg["reference"].get("properties", {}), "reference (IMUMarkerAngles)")
        cmp = ns["IMUOpticalComparison"](Input=ns["OutputPort"](stage, 1), Optical=ns["OutputPort"](marker, 0))
        _apply(cmp, cfg["reference"].get("comparison", {}), "reference.comparison (IMUOpticalComparison)")
        e, k = _messages(cmp)
        keep.append(k)
        cobj = cmp.GetClientSideObject()
        cobj.Update(0)
        table = cobj.GetOutputDataObject(0)
        if e or table is None or table.GetNumberOfRows() == 0:
            raise RuntimeError("optical comparison with %s: %s" % (os.path.basename(ref), "; ".join(e) or "no rows"))
        for i in range(table.GetNumberOfRows()):
            key = (table.GetColumnByName("joint").GetValue(i), int(table.GetColumnByName("component_index").GetValue(i)))
            metrics[key] = (table.GetColumnByName("rmse").GetValue(i),
                            table.GetColumnByName("rmse_offset_removed").GetValue(i),
                            table.GetColumnByName("pearson_r").GetValue(i))
    rows = []
    name = _trial_name(dataset, trial)
    for c in range(angles.GetNumberOfColumns()):
        col = angles.GetColumn(c)
        cname = angles.GetColumnName(c)
        if not cname.endswith("_JNTANG") or cname.endswith("_included_JNTANG"):
            continue
        joint = cname[: -len("_JNTANG")]
        data = vtk_to_numpy(col)
        data = data.reshape(len(data), -1)
        for k in range(data.shape[1]):
            v = _finite(data[:, k].tolist())
            rmse, rmse0, r = metrics.get((joint, k), (float("nan"),) * 3)
            rows.append({"trial": name, "status": "ok", "joint": joint,
                         "component": col.GetComponentName(k) or str(k),
                         "range_of_motion_deg": (max(v) - min(v)) if v else float("nan"),
                         "mean_deg": (sum(v) / len(v)) if v else float("nan"),
                         "rmse_deg": rmse, "rmse_offset_removed_deg": rmse0, "pearson_r": r, "error": ""})
    with open(os.path.join(folder, stem + "_desc-summary.json"), "w", encoding="utf-8") as fh:
        json.dump({"trial": name, "reference": os.path.basename(ref) if ref else None, "rows": rows}, fh,
                  indent=1, sort_keys=True, allow_nan=True)
    for p in ([cmp, marker, optical] if ref else []):
        ns["Delete"](p)
    return rows


def _fmt(v):
    if isinstance(v, float):
        return "n/a" if v != v else "%.6g" % v
    return str(v).replace("\t", " ").replace("\n", " ")


def write_summary(out, results):
    path = os.path.join(out, "study_summary.tsv")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("\t".join(SUMMARY_COLUMNS) + "\n")
        for trial in sorted(results):
            for row in results[trial]:
                fh.write("\t".join(_fmt(row.get(c, "")) for c in SUMMARY_COLUMNS) + "\n")
    with open(os.path.join(out, ".bidsignore"), "w", encoding="utf-8") as fh:
        fh.write("study_summary.tsv\n*_desc-jointangles.png\n*_desc-summary.json\n")
    with open(os.path.join(out, "dataset_description.json"), "w", encoding="utf-8") as fh:
        json.dump({"Name": "imumocap study", "BIDSVersion": "1.9.0", "DatasetType": "derivative",
                   "GeneratedBy": [{"Name": "imumocap study runner", "CodeURL": "Python/imumocap/study.py"}]},
                  fh, indent=2)
    return path


def run(dataset, config_path, out=None):
    from paraview import servermanager as sm
    from paraview import simple
    from imumocap import pipeline
    ns = {}
    ns.update({k: getattr(simple, k) for k in dir(simple) if not k.startswith("_")})
    pipeline.load_plugin(ns)
    pm = sm.vtkProcessModule.GetProcessModule()
    rank, size = pm.GetPartitionId(), max(1, pm.GetNumberOfLocalPartitions())
    cfg = load_config(config_path)
    validate(ns, cfg)
    out = out or os.path.join(dataset, "derivatives", "imumocap-study")
    trials = find_trials(dataset, cfg.get("tracksys", "imu"))
    mine = [t for i, t in enumerate(trials) if i % size == rank]
    os.makedirs(os.path.join(out, ".ranks"), exist_ok=True)
    results = {}
    for n, trial in enumerate(mine):
        name = _trial_name(dataset, trial)
        t0 = time.time()
        try:
            results[name] = run_trial(ns, dataset, out, trial, cfg)
            state = "done"
        except ConfigError:
            raise
        except Exception as e:  # noqa: BLE001 (a failed trial does not stop the others)
            results[name] = [{"trial": name, "status": "failed", "error": str(e) or traceback.format_exc(limit=1)}]
            state = "FAILED: %s" % e
        print("[study rank %d/%d] trial %d/%d %s: %s (%.1f s)" % (rank, size, n + 1, len(mine), name, state,
                                                                  time.time() - t0), flush=True)
    with open(os.path.join(out, ".ranks", "rank-%d.json" % rank), "w", encoding="utf-8") as fh:
        json.dump(results, fh, allow_nan=True)
    if size > 1:
        from vtkmodules.vtkParallelCore import vtkMultiProcessController
        vtkMultiProcessController.GetGlobalController().Barrier()
    if rank != 0:
        return None
    merged = {}
    for r in range(size):
        with open(os.path.join(out, ".ranks", "rank-%d.json" % r), encoding="utf-8") as fh:
            merged.update(json.load(fh))
    path = write_summary(out, merged)
    failed = sum(1 for rows in merged.values() if rows and rows[0].get("status") == "failed")
    print("[study] %d trials on %d rank(s), %d failed: %s" % (len(merged), size, failed, path), flush=True)
    return path


def main(argv):
    # the package's own folder on the path: pvbatch runs this file as a script
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    if len(argv) < 3 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    try:
        run(argv[1], argv[2], argv[3] if len(argv) > 3 else None)
    except ConfigError as e:
        print("study: configuration: %s" % e, file=sys.stderr, flush=True)
        return 2
    return 0


if __name__ == "__main__":
    # sys.exit(0) would end a pvbatch rank before ParaView finalises MPI (mpiexec then reports
    # an abnormal termination): exit explicitly only with an error code
    _code = main(sys.argv)
    if _code:
        sys.exit(_code)
