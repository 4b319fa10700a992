"""C3D and TRC reader proxies (pvpython): the optical data as optical systems write it.

walking2.c3d (opensim-core test data, Data/c3d-walking2) and the TRC OpenSim wrote from it
must give the same marker positions at the same times (to the TRC's printed 5 significant
digits, plus the C3D's float32 rounding); the C3D's analog channels come out at their own
rate on the second port; IMU Points From Table turns the markers into points at the
animation time; a truncated C3D and a broken TRC give an error naming the file and empty
outputs.
"""
import math
import os
import shutil
import tempfile

import imutest
from imutest import Checker

imutest.load_plugin(globals())

from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: F401,F403,E402
from imumocap import pipeline as ip  # noqa: E402

c = Checker("test_optical_readers")
src = os.path.join(imutest.SOURCE_DIR, "Data", "c3d-walking2", "sourcedata")
c3dfile = os.path.join(src, "walking2.c3d")
trcfile = os.path.join(src, "std_walking2_markers.trc")

reader = C3DReader(FileName=c3dfile)
markers = ip.fetch(reader, 0)
analog = ip.fetch(reader, 1)
trc = ip.fetch(TRCReader(FileName=trcfile), 0)


def names(t):
    return [t.GetColumnName(i) for i in range(t.GetNumberOfColumns())]


c.check(markers.GetNumberOfRows() == 1249, "C3D: 1249 frames (%d)" % markers.GetNumberOfRows())
pos = [n for n in names(markers) if n.endswith("_POS")]
c.check(len(pos) == 44, "C3D: 44 <marker>_POS arrays (%d)" % len(pos))
c.check(analog.GetNumberOfRows() == 1249 * 8, "C3D analog port: 1249 x 8 samples (%d)" % analog.GetNumberOfRows())
c.check(len([n for n in names(analog) if n.endswith("_MISC")]) == 12, "C3D analog port: 12 channels")
fd = markers.GetFieldData().GetAbstractArray("C3DProcessor")
c.check(fd is not None and fd.GetValue(0) == "Intel", "field data C3DProcessor Intel")

mt = markers.GetColumnByName("time")
tt = trc.GetColumnByName("time")
worst, compared = 0.0, 0
for r in range(trc.GetNumberOfRows()):
    k = int(round(tt.GetValue(r) * 250.0))
    if abs(mt.GetValue(k) - tt.GetValue(r)) > 1e-9:
        c.check(False, "TRC row %d at %g s has no C3D frame at that time" % (r, tt.GetValue(r)))
        break
    for n in pos:
        a, b = markers.GetColumnByName(n), trc.GetColumnByName(n)
        for i in range(3):
            x, y = a.GetComponent(k, i) * 1000.0, b.GetComponent(r, i) * 1000.0
            if math.isnan(y) or math.isnan(x):
                c.check(math.isnan(x) and math.isnan(y), "%s row %d: NaN in one file only" % (n, r)) if math.isnan(x) != math.isnan(y) else None
                continue
            half = 0.5 * 10 ** (math.floor(math.log10(abs(y))) - 4) if y != 0 else 5e-5
            err = abs(x - y)
            worst = max(worst, err / (half + abs(y) * 1.2e-7))
            compared += 1
c.check(compared > 8000 and worst <= 1.0, "C3D vs TRC: %d coordinates, worst %.3f of the printed half digit" % (compared, worst))

points = IMUPointsFromTable(Input=servermanager.OutputPort(reader, 0))
points.UpdatePipeline(2.0)
poly = servermanager.Fetch(points)
c.check(poly.GetNumberOfPoints() > 0, "IMU Points From Table: markers at t = 2 s (%d points)" % poly.GetNumberOfPoints())

# The readers' own Points port: the markers at the animation time (frame 501 at 2 s).
c.check(len(reader.TimestepValues) > 1000 and abs(reader.TimestepValues[-1] - mt.GetValue(1248)) < 1e-9,
        "C3D Reader advertises the frames as time steps (%d)" % len(reader.TimestepValues))
for who, proxy, port, table in (("C3D", reader, 2, markers), ("TRC", TRCReader(FileName=trcfile), 1, trc)):
    proxy.UpdatePipeline(2.0)
    pts = ip.fetch(proxy, port)
    t = table.GetColumnByName("time")
    row = min(range(table.GetNumberOfRows()), key=lambda r: abs(t.GetValue(r) - 2.0))
    c.check(abs(t.GetValue(row) - 2.0) < 1e-9, "%s has a frame at 2 s" % who)
    nm = pts.GetPointData().GetAbstractArray("name")
    valid = pts.GetPointData().GetArray("valid")
    same, seen = True, 0
    for i in range(pts.GetNumberOfPoints()):
        col = table.GetColumnByName(nm.GetValue(i) + "_POS")
        if valid.GetValue(i):
            seen += 1
            same = same and all(abs(pts.GetPoint(i)[k] - col.GetComponent(row, k)) < 1e-12 for k in range(3))
    c.check(pts.GetNumberOfPoints() == len(pos) and seen > 30 and same,
            "%s Reader Points port at 2 s: %d markers, %d seen, at the table's positions" % (who, pts.GetNumberOfPoints(), seen))

tmp = tempfile.mkdtemp(prefix="imu_optical_")
bad = os.path.join(tmp, "truncated.c3d")
with open(c3dfile, "rb") as f:
    data = f.read()
with open(bad, "wb") as f:
    f.write(data[: len(data) // 2])
broken = C3DReader(FileName=bad)
msgs = imutest.Messages(broken.GetClientSideObject())
broken.UpdatePipeline()
err = broken.GetClientSideObject().GetLastError()
c.check("truncated.c3d" in err and "data section" in err, "truncated C3D: %r" % err)
c.check(ip.fetch(broken, 0).GetNumberOfRows() == 0 and ip.fetch(broken, 1).GetNumberOfRows() == 0,
        "truncated C3D: empty outputs")
badtrc = os.path.join(tmp, "broken.trc")
with open(trcfile) as f:
    lines = f.read().splitlines()
lines[10] = lines[10].replace("\t", "\tx", 1)
with open(badtrc, "w") as f:
    f.write("\n".join(lines) + "\n")
br = TRCReader(FileName=badtrc)
br.UpdatePipeline()
err = br.GetClientSideObject().GetLastError()
c.check("broken.trc:11" in err, "broken TRC names file and line: %r" % err)
shutil.rmtree(tmp, ignore_errors=True)
c.done()
