#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Converts one trial of the BROAD benchmark (HDF5) into a Motion-BIDS dataset.

Usage:  PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 Scripts/convert_broad_to_bids.py IN.hdf5 OUTDIR

IN.hdf5 is one trial of BROAD (D. Laidig, M. Caruso, A. Cereatti, T. Seel,
"BROAD - A Benchmark for Robust Inertial Orientation Estimation", Data 6(7), 2021,
doi:10.3390/data6070072; CC-BY-4.0): datasets imu_gyr (rad/s), imu_acc (m/s^2),
imu_mag (uT), opt_quat (sensor-to-ENU, w, x, y, z), opt_pos (m), movement (bool),
attribute sampling_rate (Hz).

OUTDIR receives a BIDS 1.9 "motion" dataset, one subject, one task per trial
(the trial name without non-alphanumerics, e.g. task-02undisturbedslowrotationB),
two tracking systems of the one tracked point `imu` (the IMU board):
  tracksys-imu      imu_ACCEL_x..z, imu_GYRO_x..z, imu_MAGN_x..z
  tracksys-optical  imu_ORNT_w..z (quat_w..quat_z), imu_POS_x..z, imu_MISC
                    (the `movement` mask: 1 = part of the evaluated movement phase)
Numbers are written with Python's shortest round-trip text (the reader obtains
the identical doubles), NaN as n/a. Deterministic output. Several trials may be
converted into the same OUTDIR (they share the dataset files).

Needs numpy and h5py: run it with the system interpreter /usr/bin/python3.
"""
import math
import os
import re
import sys

import numpy as np

from imumocap.motionbids import cell as fmt, channel_name, write_json, write_motion_tsv, write_participants, \
    write_table_tsv, write_text

try:
    import h5py
except ImportError:  # pragma: no cover - depends on the interpreter
    sys.stderr.write("convert_broad_to_bids: needs h5py (use /usr/bin/python3)\n")
    sys.exit(1)

SUBJECT = "sub-01"
POINT = "imu"
CITATION = ("D. Laidig, M. Caruso, A. Cereatti, T. Seel, \"BROAD - A Benchmark for Robust Inertial "
            "Orientation Estimation\", Data 6(7), 2021, doi:10.3390/data6070072")
BROAD_URL = "https://github.com/dlaidig/broad"
DOI_URL = "https://doi.org/10.3390/data6070072"

# (dataset, type, components, unit, system)
SIGNALS = [
    ("imu_acc", "ACCEL", ["x", "y", "z"], "m/s^2", "imu"),
    ("imu_gyr", "GYRO", ["x", "y", "z"], "rad/s", "imu"),
    ("imu_mag", "MAGN", ["x", "y", "z"], "uT", "imu"),
    ("opt_quat", "ORNT", ["quat_w", "quat_x", "quat_y", "quat_z"], "n/a", "optical"),
    ("opt_pos", "POS", ["x", "y", "z"], "m", "optical"),
    ("movement", "MISC", ["n/a"], "n/a", "optical"),
]


def fail(message):
    sys.stderr.write("convert_broad_to_bids: " + message + "\n")
    sys.exit(1)


def load(source):
    try:
        f = h5py.File(source, "r")
    except Exception as e:  # h5py raises several types for malformed files
        fail("%s: cannot read as HDF5: %s" % (source, e))
    with f:
        if "sampling_rate" not in f.attrs:
            fail("%s: attribute 'sampling_rate' missing" % source)
        fs = float(np.asarray(f.attrs["sampling_rate"]).ravel()[0])
        if not (math.isfinite(fs) and fs > 0):
            fail("%s: sampling_rate %r is not a positive number" % (source, fs))
        data = {}
        n = None
        for name, _, comps, _, _ in SIGNALS:
            if name not in f:
                fail("%s: dataset '%s' missing" % (source, name))
            a = np.asarray(f[name])
            if name == "movement":
                if a.ndim != 1:
                    fail("%s: 'movement' has shape %s, expected (N,)" % (source, a.shape))
                a = a.astype(float).reshape(-1, 1)
            else:
                a = np.asarray(a, dtype=float)
            if a.ndim != 2 or a.shape[1] != len(comps):
                fail("%s: '%s' has shape %s, expected (N, %d)" % (source, name, a.shape, len(comps)))
            if n is None:
                n = a.shape[0]
            elif a.shape[0] != n:
                fail("%s: '%s' has %d rows, others %d" % (source, name, a.shape[0], n))
            if np.isinf(a).any():
                fail("%s: '%s' holds infinite values" % (source, name))
            data[name] = a
        if n is None or n < 2:
            fail("%s: fewer than 2 samples" % source)
        info = f.attrs.get("info", "")
        if isinstance(info, bytes):
            info = info.decode("utf-8", "replace")
    return fs, n, data, str(info)


def trial_name(source):
    base = os.path.basename(source)
    if base.lower().endswith(".hdf5"):
        base = base[:-5]
    return base


def convert(source, outdir):
    fs, n, data, info = load(source)
    trial = trial_name(source)
    task = re.sub(r"[^A-Za-z0-9]", "", trial)
    if not task:
        fail("%s: no task label can be made from the file name" % source)
    motion_dir = os.path.join(outdir, SUBJECT, "motion")
    os.makedirs(motion_dir, exist_ok=True)
    description = ""
    m = re.search(r"Trial: [^\n]*\n([^\n]*)", info)
    if m:
        description = m.group(1).strip()
    for system in ("imu", "optical"):
        stem = "%s_task-%s_tracksys-%s" % (SUBJECT, task, system)
        columns = []
        for name, btype, comps, unit, sysname in SIGNALS:
            if sysname != system:
                continue
            a = data[name]
            for c, comp in enumerate(comps):
                columns.append((channel_name(POINT, btype, comp), comp, btype, unit, a[:, c]))
        write_motion_tsv(os.path.join(motion_dir, stem + "_motion.tsv"), [col[4] for col in columns])
        write_table_tsv(os.path.join(motion_dir, stem + "_channels.tsv"),
                        ["name", "component", "type", "tracked_point", "units", "sampling_frequency"],
                        [[chan, comp, btype, POINT, unit, fmt(fs)] for chan, comp, btype, unit, _ in columns])
        counts = {}
        for col in columns:
            counts[col[2]] = counts.get(col[2], 0) + 1
        sidecar = {
            "TaskName": task,
            "TaskDescription": "BROAD trial %s: %s. Sample i is at i/%s s." % (trial, description, fmt(fs)),
            "SamplingFrequency": fs,
            "TrackingSystemName": ("IMU myon aktos-t" if system == "imu"
                                   else "Optical motion capture (OptiTrack, eight Flex13 cameras)"),
            "Manufacturer": "myon AG" if system == "imu" else "NaturalPoint, Inc.",
            "RecordingType": "continuous",
            "RecordingDuration": n / fs,
            "TrackedPointsCount": 1,
            "MotionChannelCount": len(columns),
            "MissingValues": "n/a",
            "SourceDataset": "BROAD (%s), %s, CC-BY-4.0" % (DOI_URL, trial),
        }
        for t, c in sorted(counts.items()):
            sidecar[t + "ChannelCount"] = c
        if system == "optical":
            sidecar["ORNTDescription"] = ("Sensor-to-earth orientation of the IMU board from the optical "
                                          "system, earth frame East-North-Up, scalar first (w, x, y, z).")
            sidecar["MISCDescription"] = ("imu_MISC is BROAD's `movement` mask: 1 for samples of the "
                                          "movement phase over which errors are evaluated, else 0.")
        write_json(os.path.join(motion_dir, stem + "_motion.json"), sidecar)

    write_json(os.path.join(outdir, "dataset_description.json"), {
        "Name": "BROAD - Berlin Robust Orientation Estimation Assessment Dataset (Motion-BIDS conversion)",
        "BIDSVersion": "1.9.0",
        "DatasetType": "raw",
        "License": "CC-BY-4.0",
        "Authors": ["Daniel Laidig", "Marco Caruso", "Andrea Cereatti", "Thomas Seel"],
        "HowToAcknowledge": "Cite " + CITATION + ".",
        "ReferencesAndLinks": [DOI_URL, BROAD_URL],
        "SourceDatasets": [{"URL": BROAD_URL, "DOI": "doi:10.3390/data6070072"}],
        "GeneratedBy": [{
            "Name": "IMUMotionCapture Scripts/convert_broad_to_bids.py",
            "Description": "Copies the source's values unchanged into Motion-BIDS files.",
        }],
    })
    write_participants(outdir, SUBJECT, "The IMU board of the BROAD recordings (no human subject data).")
    write_text(os.path.join(outdir, "README"), """\
BROAD trials as Motion-BIDS
===========================

Trials of the Berlin Robust Orientation Estimation Assessment Dataset (BROAD):
one IMU (myon aktos-t; accelerometer m/s^2, gyroscope rad/s, magnetometer uT) with
an optical reference orientation (OptiTrack, sensor-to-ENU quaternion w, x, y, z),
%s Hz. Each trial is one task; tracking system `imu` holds the IMU channels,
tracking system `optical` the reference orientation (ORNT), position (POS) and the
movement mask (MISC: 1 = sample of the movement phase that errors are evaluated
on, as BROAD defines it).

Source and license
------------------
%s.
Repository %s. Licensed under the Creative Commons Attribution 4.0 International
license (CC-BY-4.0, https://creativecommons.org/licenses/by/4.0/); this
conversion keeps that license and this attribution. Values are copied unchanged
(shortest round-trip decimal text; NaN as n/a) by Scripts/convert_broad_to_bids.py
of the IMUMotionCapture project.
""" % (fmt(fs), CITATION, BROAD_URL))
    return task, n


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    task, n = convert(argv[1], argv[2])
    print("wrote %s: task-%s, %d samples" % (argv[2], task, n))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
