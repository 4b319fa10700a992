# SPDX-License-Identifier: BSD-3-Clause
"""Writing Motion-BIDS files from Python, as the project's converters do
(Scripts/convert_*_to_bids.py): values as the shortest text that reads back to
the same IEEE double, NaN as ``n/a``, infinities refused, LF line ends and
UTF-8 on every platform, so a converted dataset is byte-identical wherever it
is made. Pure Python and numpy (no ParaView needed)."""
import json
import math

import numpy as np


def cell(v):
    """Shortest round-trip text of a double; BIDS ``n/a`` for NaN; an
    infinite value raises ValueError."""
    v = float(v)
    if math.isnan(v):
        return "n/a"
    if math.isinf(v):
        raise ValueError("infinite value")
    return repr(v)


def write_text(path, text):
    """Writes `text` as UTF-8 with LF line ends (identical bytes everywhere)."""
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)


def write_json(path, obj):
    """A sidecar: two-space indented JSON, non-ASCII kept, final new line."""
    write_text(path, json.dumps(obj, indent=2, ensure_ascii=False) + "\n")


def channel_name(point, btype, component):
    """``<point>_<TYPE>_<suffix>``: the suffix is the component (x, y, z) or,
    for a quaternion component ``quat_w``, ``w``; a component ``n/a`` (a
    one-value channel) gives ``<point>_<TYPE>``."""
    if component == "n/a":
        return "%s_%s" % (point, btype)
    suffix = component[len("quat_"):] if component.startswith("quat_") else component
    return "%s_%s_%s" % (point, btype, suffix)


def write_motion_tsv(path, columns, on_error=None):
    """``_motion.tsv``: no header row, one column per array in `columns` (one
    per channels.tsv row, all of the same length). A value that cannot be
    written calls on_error(message) when given (else raises ValueError)."""
    data = np.column_stack(columns)
    lines = []
    for row in data:
        try:
            lines.append("\t".join(cell(v) for v in row))
        except ValueError as e:
            if on_error is None:
                raise
            on_error(str(e))
    write_text(path, "\n".join(lines) + "\n")


def write_table_tsv(path, header, rows):
    """A TSV with a header row (channels.tsv, participants.tsv): every row a
    list of strings, in the order of `header`."""
    write_text(path, "\n".join("\t".join(r) for r in [header] + list(rows)) + "\n")


def write_participants(outdir, subject, description):
    """participants.tsv with one subject and its participants.json."""
    import os
    write_text(os.path.join(outdir, "participants.tsv"), "participant_id\n" + subject + "\n")
    write_json(os.path.join(outdir, "participants.json"), {"participant_id": {"Description": description}})
