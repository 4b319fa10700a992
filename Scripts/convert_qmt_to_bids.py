#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Converts the qmt full-body example recording into a Motion-BIDS dataset.

Usage:  PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 Scripts/convert_qmt_to_bids.py SOURCE.mat OUTDIR

SOURCE.mat is `examples/full_body_example_data.mat` of the qmt toolbox
(dlaidig/qmt, (c) 2021 Bo Yang, MIT license): 16 IMUs on a real person, each a
MATLAB struct with fields `acc` (m/s^2), `gyr` (rad/s) and `quat`, plus the
time vector `t` (s, 100 Hz, 10,000 samples).

OUTDIR receives a BIDS 1.9 "motion" dataset (one subject, one task, one
tracking system "imu"); see OUTDIR/README. Numbers are written with Python's
shortest round-trip representation, so a reader obtains the identical doubles.
The output is deterministic: running the script twice gives identical files.

Needs scipy and numpy: run it with the system interpreter /usr/bin/python3.
"""
import hashlib
import os
import shutil
import sys

import numpy as np
import scipy.io

from imumocap.motionbids import cell as fmt, channel_name, write_json, write_motion_tsv, write_participants, \
    write_table_tsv, write_text

# Source struct name -> tracked point of the project's naming scheme
# (Core/include/imu/base/TrackedPoints.h), in the channel order of the output.
POINT_MAP = [
    ("hip", "pelvis"),
    ("lower_back", "lower_back"),
    ("upper_back", "sternum"),
    ("head", "head"),
    ("upper_arm_left", "upper_arm_left"),
    ("forearm_left", "forearm_left"),
    ("hand_left", "hand_left"),
    ("upper_arm_right", "upper_arm_right"),
    ("forearm_right", "forearm_right"),
    ("hand_right", "hand_right"),
    ("upper_leg_left", "upper_leg_left"),
    ("lower_leg_left", "lower_leg_left"),
    ("foot_left", "foot_left"),
    ("upper_leg_right", "upper_leg_right"),
    ("lower_leg_right", "lower_leg_right"),
    ("foot_right", "foot_right"),
]

# (source field, Motion-BIDS type, components, unit, reference frame level)
SIGNALS = [
    ("acc", "ACCEL", ["x", "y", "z"], "m/s^2", "sensor"),
    ("gyr", "GYRO", ["x", "y", "z"], "rad/s", "sensor"),
    ("quat", "ORNT", ["quat_w", "quat_x", "quat_y", "quat_z"], "n/a", "source_filter_earth"),
]

SAMPLING_FREQUENCY = 100.0
SUBJECT = "sub-01"
STEM = SUBJECT + "_task-fullbody_tracksys-imu"
SOURCE_NAME = "full_body_example_data.mat"

QMT_URL = "https://github.com/dlaidig/qmt"
SOURCE_URL = "https://github.com/dlaidig/qmt/blob/main/examples/full_body_example_data.mat"
COPYRIGHT = "Copyright (c) 2021 Bo Yang <b.yang@campus.tu-berlin.de>"

MIT_LICENSE = COPYRIGHT + """

Permission is hereby granted, free of charge, to any person obtaining a copy
of this software and associated documentation files (the "Software"), to deal
in the Software without restriction, including without limitation the rights
to use, copy, modify, merge, publish, distribute, sublicense, and/or sell
copies of the Software, and to permit persons to whom the Software is
furnished to do so, subject to the following conditions:

The above copyright notice and this permission notice shall be included in all
copies or substantial portions of the Software.

THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND, EXPRESS OR
IMPLIED, INCLUDING BUT NOT LIMITED TO THE WARRANTIES OF MERCHANTABILITY,
FITNESS FOR A PARTICULAR PURPOSE AND NONINFRINGEMENT. IN NO EVENT SHALL THE
AUTHORS OR COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM, DAMAGES OR OTHER
LIABILITY, WHETHER IN AN ACTION OF CONTRACT, TORT OR OTHERWISE, ARISING FROM,
OUT OF OR IN CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER DEALINGS IN THE
SOFTWARE.
"""

ORNT_NOTE = (
    "ORNT channels are the source's `quat` field copied unchanged (scalar first: w, x, y, z), the output of "
    "the source authors' orientation filter. The source does not document that filter or its reference frame "
    "(the qmt example scripts ignore this field and re-estimate orientations from acc and gyr with qmt.oriEstIMU, "
    "6D, z-up, arbitrary heading per sensor); treat them as the authors' values, not as verified "
    "sensor-to-earth orientations of this project's convention."
)


def fail(message):
    sys.stderr.write("convert_qmt_to_bids: " + message + "\n")
    sys.exit(1)


def load(source):
    try:
        mat = scipy.io.loadmat(source)
    except Exception as e:  # scipy raises several types for malformed files
        fail("%s: cannot read as a MATLAB file: %s" % (source, e))
    keys = sorted(k for k in mat if not k.startswith("__"))
    expected = sorted(["t"] + [s for s, _ in POINT_MAP])
    if keys != expected:
        fail("%s: unexpected variables %s (expected %s)" % (source, keys, expected))
    t = np.asarray(mat["t"], dtype=float).ravel()
    n = t.size
    if n < 2:
        fail("%s: time vector 't' has %d samples" % (source, n))
    dt = np.diff(t)
    if not np.all(np.isfinite(t)) or not np.allclose(dt, 1.0 / SAMPLING_FREQUENCY, rtol=0, atol=1e-9):
        fail("%s: 't' is not uniformly sampled at %g Hz" % (source, SAMPLING_FREQUENCY))
    signals = {}
    for src, _ in POINT_MAP:
        struct = mat[src]
        if struct.dtype.names is None or struct.shape != (1, 1):
            fail("%s: '%s' is not a 1x1 struct" % (source, src))
        for field, _, comps, _, _ in SIGNALS:
            if field not in struct.dtype.names:
                fail("%s: '%s' has no field '%s'" % (source, src, field))
            a = np.asarray(struct[field][0, 0], dtype=float)
            if a.shape != (n, len(comps)):
                fail("%s: '%s.%s' has shape %s, expected (%d, %d)" % (source, src, field, a.shape, n, len(comps)))
            signals[(src, field)] = a
    return t, signals


def convert(source, outdir):
    t, signals = load(source)
    n = t.size
    columns = []   # (name, component, type, point, unit, frame, values)
    for src, point in POINT_MAP:
        for field, btype, comps, unit, frame in SIGNALS:
            a = signals[(src, field)]
            for c, comp in enumerate(comps):
                # Channel name component: x, y, z (w, x, y, z for the quaternion).
                columns.append((channel_name(point, btype, comp), comp, btype, point, unit, frame, a[:, c]))
    nan_count = int(sum(np.isnan(col[6]).sum() for col in columns))

    motion_dir = os.path.join(outdir, SUBJECT, "motion")
    os.makedirs(motion_dir, exist_ok=True)
    os.makedirs(os.path.join(outdir, "sourcedata"), exist_ok=True)

    # _motion.tsv: no header row, one column per channels.tsv row.
    write_motion_tsv(os.path.join(motion_dir, STEM + "_motion.tsv"), [col[6] for col in columns],
                     on_error=lambda e: fail("%s: %s" % (source, e)))
    write_table_tsv(os.path.join(motion_dir, STEM + "_channels.tsv"),
                    ["name", "component", "type", "tracked_point", "units", "sampling_frequency", "reference_frame"],
                    [[name, comp, btype, point, unit, fmt(SAMPLING_FREQUENCY), frame]
                     for name, comp, btype, point, unit, frame, _ in columns])

    write_json(os.path.join(motion_dir, STEM + "_channels.json"), {
        "reference_frame": {
            "Description": "Frame in which the channel's values are expressed.",
            "Levels": {
                "sensor": {
                    "Description": "The sensor's own axes (accelerometer and gyroscope readings)."
                },
                "source_filter_earth": {
                    "Description": "The earth frame of the source authors' orientation filter; "
                                   "not documented by the source (see README).",
                },
            },
        },
    })

    # Effective rate from the source's own time vector (N-1 intervals).
    fs_eff = (n - 1) / (t[-1] - t[0])
    duration = n / SAMPLING_FREQUENCY
    count = {btype: sum(1 for col in columns if col[2] == btype) for _, btype, _, _, _ in SIGNALS}
    write_json(os.path.join(motion_dir, STEM + "_motion.json"), {
        "TaskName": "fullbody",
        "TaskDescription": (
            "Full-body movements of one person wearing 16 IMUs (pelvis, lower back, sternum/upper back, head, "
            "upper arms, forearms, hands, thighs, shanks, feet), from the qmt toolbox full-body example. "
            "Sample i is at i/100 s from the first sample; the source's time vector starts at %s s. "
            % (fmt(t[0])) + ORNT_NOTE),
        "SamplingFrequency": SAMPLING_FREQUENCY,
        "SamplingFrequencyEffective": round(float(fs_eff), 9),
        "TrackingSystemName": "IMU full-body suit (qmt full-body example)",
        "Manufacturer": "n/a",
        "ManufacturersModelName": "n/a",
        "RecordingType": "continuous",
        "RecordingDuration": duration,
        "TrackedPointsCount": len(POINT_MAP),
        "MotionChannelCount": len(columns),
        "ACCELChannelCount": count["ACCEL"],
        "GYROChannelCount": count["GYRO"],
        "MAGNChannelCount": 0,
        "ORNTChannelCount": count["ORNT"],
        "MissingValues": "n/a",
        "SubjectArtefactDescription": "n/a",
    })

    write_json(os.path.join(outdir, "dataset_description.json"), {
        "Name": "qmt full-body IMU example recording (Motion-BIDS conversion)",
        "BIDSVersion": "1.9.0",
        "DatasetType": "raw",
        "License": "MIT",
        "Authors": ["Bo Yang"],
        "Acknowledgements": "Recording published with the qmt toolbox by Daniel Laidig and co-authors "
                            "(TU Berlin, Control Systems Group).",
        "HowToAcknowledge": "Cite the qmt toolbox (%s) and keep the copyright line: %s." % (QMT_URL, COPYRIGHT),
        "ReferencesAndLinks": [QMT_URL, SOURCE_URL],
        "SourceDatasets": [{"URL": SOURCE_URL}],
        "GeneratedBy": [{
            "Name": "IMUMotionCapture Scripts/convert_qmt_to_bids.py",
            "Description": "Copies the source's values unchanged into Motion-BIDS files.",
        }],
    })

    write_participants(outdir, SUBJECT, "Subject label; the source gives no demographic information.")

    dest = os.path.join(outdir, "sourcedata", SOURCE_NAME)
    if os.path.abspath(dest) != os.path.abspath(source):
        shutil.copyfile(source, dest)
    with open(dest, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()

    mapping = "\n".join("| `%s` | `%s` |" % (s, p) for s, p in POINT_MAP)
    write_text(os.path.join(outdir, "README"), """\
qmt full-body IMU example recording, as Motion-BIDS
===================================================

What
----
One real person wearing 16 inertial measurement units (IMUs), 100 Hz, %d samples
(%s s). Per IMU: accelerometer (m/s^2), gyroscope (rad/s), both in sensor axes, and an
orientation quaternion; no magnetometer. Sample i is at time i/100 s from the first
sample (the source's time vector `t` starts at %s s).

Where from
----------
The qmt toolbox (Quaternion-based Motion Tracking, %s), file
`examples/full_body_example_data.mat`, %s, released under the MIT license
(text below). An unchanged copy is `sourcedata/%s`
(SHA-256 %s).
Converted by `Scripts/convert_qmt_to_bids.py` of the IMUMotionCapture project; values
are copied unchanged and written with the shortest text that round-trips to the same
IEEE double, so a reader obtains exactly the source's numbers; NaN would be `n/a`
(the source has %d).

Orientation channels
--------------------
%s

Mapping of names
----------------
Channels are named `<tracked_point>_<TYPE>_<component>` (TYPE: ACCEL, GYRO, ORNT;
component x, y, z, or w, x, y, z for ORNT whose `component` column is quat_w ... quat_z).
Tracked points follow the project's naming scheme (Core/include/imu/base/TrackedPoints.h):

| source struct | tracked_point |
|---|---|
%s

Source fields: `acc` -> ACCEL, `gyr` -> GYRO, `quat` -> ORNT.

License
-------
MIT License

%s""" % (n, fmt(duration), fmt(t[0]), QMT_URL, COPYRIGHT, SOURCE_NAME, digest, nan_count,
         ORNT_NOTE, mapping, MIT_LICENSE))
    return len(columns), n


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    channels, samples = convert(argv[1], argv[2])
    print("wrote %s: %d channels x %d samples" % (argv[2], channels, samples))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
