# SPDX-License-Identifier: BSD-3-Clause
"""IMUPointsFromTable: positions at sample times and between samples, NaN
handling (valid flags and fallback positions), segment lines, time
information, field data, error handling and the proxy in ParaView.

Expected positions are analytic: the test table's positions are linear in
time inside each sample interval by construction (samples of a + b*t, or
hand-written values whose interpolation is worked out below), so the
expected value at any time is written down without the code under test.
"""
import math

import imutest

chk = imutest.Checker("test_points_from_table")
imutest.load_plugin(globals())

import imumocap  # noqa: E402
from paraview import servermanager  # noqa: E402
from paraview.simple import TrivialProducer  # noqa: E402
from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkFloatArray, vtkCommand  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP  # noqa: E402
from vtkmodules.util.misc import calldata_type  # noqa: E402
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase  # noqa: E402
from vtkmodules.util.vtkConstants import VTK_STRING  # noqa: E402

NAN = float("nan")
TIMES = [0.0, 0.5, 1.0, 2.0]  # non-uniform on purpose


def hip(t):
    """hip_POS = (1 + 2 t, -t, 0.5): linear in t, so interpolation is exact."""
    return (1.0 + 2.0 * t, -t, 0.5)


# knee_POS: hand-written samples (not linear overall).
KNEE = [(0.0, 0.0, 0.0), (1.0, 2.0, 3.0), (1.0, 0.0, -1.0), (4.0, 4.0, 4.0)]
# ankle_POS: NaN at the sample t = 1.0 (row 2).
ANKLE = [(0.0, 1.0, 0.0), (0.0, 2.0, 0.0), (NAN, NAN, NAN), (0.0, 5.0, 1.0)]


def column(name, rows, cls=vtkDoubleArray, comps=3):
    a = cls()
    a.SetName(name)
    a.SetNumberOfComponents(comps)
    for r in rows:
        a.InsertNextTuple(r)
    return a


def make_table(times=TIMES, with_time=True):
    table = vtkTable()
    if with_time:
        table.AddColumn(column("time", [(t,) for t in times], comps=1))
    table.AddColumn(column("hip_POS", [hip(t) for t in times]))
    table.AddColumn(column("hip_ACCEL", [(0.0, 0.0, 9.81)] * len(times)))  # not a position
    table.AddColumn(column("knee_POS", KNEE[:len(times)], cls=vtkFloatArray))  # float: converted
    table.AddColumn(column("ankle_POS", ANKLE[:len(times)]))
    table.AddColumn(column("flat_POS", [(1.0, 2.0)] * len(times), comps=2))  # skipped: 2 components
    fs = vtkDoubleArray()
    fs.SetName("SamplingFrequency")
    fs.InsertNextValue(NAN)
    table.GetFieldData().AddArray(fs)
    return table


class Messages:
    def __init__(self):
        self.errors, self.warnings = [], []


def observe(obj):
    """Records the error and warning messages of a VTK object instead of printing them."""
    ev = Messages()

    @calldata_type(VTK_STRING)
    def on_error(o, e, msg):
        ev.errors.append(str(msg))

    @calldata_type(VTK_STRING)
    def on_warning(o, e, msg):
        ev.warnings.append(str(msg))

    obj.AddObserver(vtkCommand.ErrorEvent, on_error)
    obj.AddObserver(vtkCommand.WarningEvent, on_warning)
    return ev


def points_by_name(poly):
    names = poly.GetPointData().GetAbstractArray("name")
    valid = poly.GetPointData().GetArray("valid")
    out = {}
    for i in range(poly.GetNumberOfPoints()):
        out[names.GetValue(i)] = (poly.GetPoint(i), int(valid.GetValue(i)), i)
    return out


def lines_of(poly):
    names = poly.GetPointData().GetAbstractArray("name")
    lines = poly.GetLines()
    result = []
    ids = lines.NewIterator()
    ids.GoToFirstCell()
    while not ids.IsDoneWithTraversal():
        cell = ids.GetCurrentCell()
        result.append(tuple(names.GetValue(cell.GetId(k)) for k in range(cell.GetNumberOfIds())))
        ids.GoToNextCell()
    return sorted(result)


def close(a, b, tol=1e-12):
    return all(abs(x - y) <= tol * max(1.0, abs(y)) for x, y in zip(a, b))


def lerp(p, q, w):
    return tuple(pi + w * (qi - pi) for pi, qi in zip(p, q))


# ---------------------------------------------------------------- the VTK class
f = imumocap.vtkIMUPointsFromTable()
ev = observe(f)
f.SetInputData(make_table())
f.SetSegments(" hip:knee , knee:ankle,hip:nosuch, broken ,")

# Time information from the time column.
f.UpdateInformation()
info = f.GetOutputInformation(0)
chk.check(info.Has(SDDP.TIME_RANGE()) and tuple(info.Get(SDDP.TIME_RANGE())) == (0.0, 2.0),
          "TIME_RANGE is [0, 2]")
chk.check(info.Has(SDDP.TIME_STEPS()) and list(info.Get(SDDP.TIME_STEPS())) == TIMES,
          "TIME_STEPS are the time column when short enough")

# Expectations at sample times and between samples (w = position in the interval).
cases = {
    # time: {point: (expected position, valid)}
    0.0: {"knee": (KNEE[0], 1), "ankle": (ANKLE[0], 1)},
    0.25: {"knee": (lerp(KNEE[0], KNEE[1], 0.5), 1), "ankle": (lerp(ANKLE[0], ANKLE[1], 0.5), 1)},
    0.5: {"knee": (KNEE[1], 1), "ankle": (ANKLE[1], 1)},
    # between row 1 and the NaN row 2: invalid, placed at row 1 (nearest finite before)
    0.75: {"knee": (lerp(KNEE[1], KNEE[2], 0.5), 1), "ankle": (ANKLE[1], 0)},
    1.0: {"knee": (KNEE[2], 1), "ankle": (ANKLE[1], 0)},
    # w = (1.5 - 1) / (2 - 1) = 0.5 ; ankle: NaN row 2 takes part -> fallback row 1
    1.5: {"knee": (lerp(KNEE[2], KNEE[3], 0.5), 1), "ankle": (ANKLE[1], 0)},
    # w = (1.9 - 1) / 1 = 0.9
    1.9: {"knee": (lerp(KNEE[2], KNEE[3], 0.9), 1), "ankle": (ANKLE[1], 0)},
    2.0: {"knee": (KNEE[3], 1), "ankle": (ANKLE[3], 1)},
    -5.0: {"knee": (KNEE[0], 1), "ankle": (ANKLE[0], 1)},  # clamped at the start
    7.0: {"knee": (KNEE[3], 1), "ankle": (ANKLE[3], 1)},  # clamped at the end
}
for when, expected in sorted(cases.items()):
    f.UpdateTimeStep(when)
    out = f.GetOutput()
    pts = points_by_name(out)
    chk.check(sorted(pts) == ["ankle", "hip", "knee"], "t=%g: points %s" % (when, sorted(pts)))
    if sorted(pts) != ["ankle", "hip", "knee"]:
        continue
    clamped = min(max(when, 0.0), 2.0)
    chk.check(close(pts["hip"][0], hip(clamped)), "t=%g: hip at %s, expected %s" % (when, pts["hip"][0], hip(clamped)))
    chk.check(pts["hip"][1] == 1, "t=%g: hip valid" % when)
    for name in ("knee", "ankle"):
        pos, valid = expected[name]
        # knee is stored as float32: compare against the float32-rounded samples
        tol = 1e-6 if name == "knee" else 1e-12
        chk.check(close(pts[name][0], pos, tol), "t=%g: %s at %s, expected %s" % (when, name, pts[name][0], pos))
        chk.check(pts[name][1] == valid, "t=%g: %s valid=%d, expected %d" % (when, name, pts[name][1], valid))
    chk.check(all(math.isfinite(c) for p in pts.values() for c in p[0]), "t=%g: all positions finite" % when)
    n_valid = sum(p[1] for p in pts.values())
    chk.check(out.GetNumberOfVerts() == n_valid, "t=%g: %d vertices for %d valid points"
              % (when, out.GetNumberOfVerts(), n_valid))
    want_lines = [("hip", "knee")] + ([("knee", "ankle")] if expected["ankle"][1] else [])
    chk.check(lines_of(out) == sorted(want_lines), "t=%g: lines %s, expected %s" % (when, lines_of(out), want_lines))
    chk.check(out.GetFieldData().GetArray("SamplingFrequency") is not None, "t=%g: field data copied" % when)
    stamp = out.GetInformation().Get(out.DATA_TIME_STEP())
    chk.check(stamp == when, "t=%g: DATA_TIME_STEP %s" % (when, stamp))

# Warnings: the unknown name and the malformed entry are reported, once; the
# 2-component array ending in _POS too.
seg_warnings = [w for w in ev.warnings if "nosuch" in w]
chk.check(len(seg_warnings) == 1, "one warning naming the unknown point, got %s" % ev.warnings)
chk.check(any("'broken'" in w for w in seg_warnings), "the malformed entry is named: %s" % seg_warnings)
chk.check(len([w for w in ev.warnings if "flat_POS" in w]) == 1, "the 2-component array is named once")
chk.check(not ev.errors, "no errors on a good table: %s" % ev.errors)

# Decimated time steps (MaximumTimeSteps) keep first and last.
f.SetMaximumTimeSteps(2)
f.UpdateInformation()
chk.check(list(f.GetOutputInformation(0).Get(SDDP.TIME_STEPS())) == [0.0, 2.0], "2 time steps: first and last")
chk.check(tuple(f.GetOutputInformation(0).Get(SDDP.TIME_RANGE())) == (0.0, 2.0), "range unchanged")
f.SetMaximumTimeSteps(0)
f.UpdateInformation()
chk.check(not f.GetOutputInformation(0).Has(SDDP.TIME_STEPS()), "0: no TIME_STEPS")
chk.check(f.GetOutputInformation(0).Has(SDDP.TIME_RANGE()), "0: TIME_RANGE kept")

# PointSuffix: other arrays can be turned into points.
g = imumocap.vtkIMUPointsFromTable()
g.SetInputData(make_table())
g.SetPointSuffix("_ACCEL")
g.Update()
pts = points_by_name(g.GetOutput())
chk.check(list(pts) == ["hip"] and pts["hip"][0] == (0.0, 0.0, 9.81), "PointSuffix _ACCEL: %s" % pts)


# The upstream table is produced once, however many times are requested.
class CountingTable(VTKPythonAlgorithmBase):
    def __init__(self):
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=0, nOutputPorts=1, outputType="vtkTable")
        self.runs = 0

    def RequestData(self, request, inInfo, outInfo):
        self.runs += 1
        self.GetOutputData(outInfo, 0).ShallowCopy(make_table())
        return 1


src = CountingTable()
h = imumocap.vtkIMUPointsFromTable()
h.SetInputConnection(src.GetOutputPort())
for when in (0.1, 0.6, 1.2, 0.1, 2.0):
    h.UpdateTimeStep(when)
chk.check(src.runs == 1, "the source table ran %d times for 5 time requests" % src.runs)
chk.check(close(points_by_name(h.GetOutput())["hip"][0], hip(2.0)), "last request honoured")

# Bad input: no time column, decreasing time, NaN time -> an error naming the
# problem (and the row), no crash, no points, no time range.
for label, table, needle in (("no time column", make_table(with_time=False), "'time' column"),
                             ("decreasing time", make_table(times=[0.0, 1.0, 0.5, 2.0]), "row 2"),
                             ("NaN time", make_table(times=[0.0, NAN, 1.0, 2.0]), "row 1")):
    b = imumocap.vtkIMUPointsFromTable()
    bev = observe(b)
    b.GetExecutive().AddObserver(vtkCommand.ErrorEvent, lambda *a: None)  # keep the log quiet
    b.SetInputData(table)
    b.Update()
    chk.check(any(needle in e for e in bev.errors), "%s: error naming %s, got %s" % (label, needle, bev.errors))
    chk.check(b.GetOutput().GetNumberOfPoints() == 0, "%s: no points" % label)
    chk.check(not b.GetOutputInformation(0).Has(SDDP.TIME_RANGE()), "%s: no time range" % label)

# An empty table (time column, no rows): every point invalid at the origin.
e = imumocap.vtkIMUPointsFromTable()
e.SetInputData(make_table(times=[]))
e.Update()
pts = points_by_name(e.GetOutput())
chk.check(sorted(pts) == ["ankle", "hip", "knee"] and all(p[1] == 0 and p[0] == (0.0, 0.0, 0.0) for p in pts.values()),
          "empty table: invalid points at the origin: %s" % pts)
chk.check(e.GetOutput().GetNumberOfVerts() == 0, "empty table: no vertices")

# ---------------------------------------------------------------- the proxy
tp = TrivialProducer()
tp.GetClientSideObject().SetOutput(make_table())
proxy = IMUPointsFromTable(Input=tp, Segments="hip:knee,knee:ankle")  # noqa: F821 (from the plugin)
chk.check(proxy.PointSuffix == "_POS" and proxy.MaximumTimeSteps == 3000, "proxy defaults")
proxy.UpdatePipelineInformation()
chk.check(list(proxy.TimestepValues) == TIMES, "proxy TimestepValues %s" % list(proxy.TimestepValues))
time_range = proxy.SMProxy.GetProperty("TimeRange")  # information-only: not a Python attribute
chk.check([time_range.GetElement(0), time_range.GetElement(1)] == [0.0, 2.0], "proxy TimeRange")
proxy.UpdatePipeline(0.25)
poly = servermanager.Fetch(proxy)
pts = points_by_name(poly)
chk.check(close(pts["hip"][0], hip(0.25)), "proxy: hip at t=0.25")
chk.check(close(pts["knee"][0], lerp(KNEE[0], KNEE[1], 0.5), 1e-6), "proxy: knee at t=0.25")
chk.check(lines_of(poly) == sorted([("hip", "knee"), ("knee", "ankle")]), "proxy: two lines")
proxy.UpdatePipeline(1.5)
poly = servermanager.Fetch(proxy)
pts = points_by_name(poly)
chk.check(pts["ankle"][1] == 0 and lines_of(poly) == [("hip", "knee")], "proxy: ankle invalid at t=1.5")

chk.done()
