"""IMU Gap Fill on a real optical trial (pvpython), checked against scipy and the data.

walking2.c3d (Data/c3d-walking2): 1) every gap the filter fills by spline equals
scipy.interpolate.CubicSpline (its default not-a-knot end condition) through the same 10
seen samples on each side (gaps up to 2 s); 2) a stretch of 0.1 s cut out of a seen pelvis
marker in walking comes back within 6 mm by spline and by rigid body from the other three
pelvis markers (the truth is the cut-out data; measured 4.8 and 3.2 mm: the pelvis cluster
is not rigid on the skin; the exact cases are the Core tests); 3) gaps longer than MaximumGap stay NaN and GapFillReport names them.
"""
import math
import os

import numpy as np

import imutest
from imutest import Checker

imutest.load_plugin(globals())

try:
    from scipy.interpolate import CubicSpline
except ImportError:
    imutest.skip("scipy is not installed (python3-scipy)")

from paraview import servermanager  # noqa: E402
from paraview.simple import *  # noqa: F401,F403,E402
from imumocap import pipeline as ip  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkTable  # noqa: E402

c = Checker("test_gap_fill")
path = os.path.join(imutest.SOURCE_DIR, "Data", "c3d-walking2", "sourcedata", "walking2.c3d")
reader = C3DReader(FileName=path)
raw = ip.fetch(reader, 0)
t = np.array([raw.GetColumnByName("time").GetValue(i) for i in range(raw.GetNumberOfRows())])


def xyz(table, name):
    a = table.GetColumnByName(name)
    return np.array([[a.GetComponent(i, k) for k in range(3)] for i in range(table.GetNumberOfRows())])


# 1) spline fills against scipy: the trial's own interior gaps and stretches cut out of
# five markers (lengths 5-40 frames)
names = [raw.GetColumnName(i) for i in range(raw.GetNumberOfColumns()) if raw.GetColumnName(i).endswith("_POS")]
holes = vtkTable()
holes.DeepCopy(raw)
for m, (n, length) in enumerate(zip(names[:5], (5, 12, 20, 33, 40))):
    arr = holes.GetColumnByName(n)
    seen_n = np.isfinite(xyz(raw, n)[:, 0])
    idx = [i for i in range(len(t) - 60) if seen_n[i:i + length + 30].all()]
    if idx:
        i0 = idx[len(idx) // 2] + 15
        for i in range(i0, i0 + length):
            for k in range(3):
                arr.SetComponent(i, k, math.nan)
hp = ip.table_source(globals(), holes)
fill = IMUGapFill(Input=hp, MaximumGap=2.0, RigidBody=0)
out = ip.fetch(fill, 0)
checked, worst = 0, 0.0
for n in names:
    a, b = xyz(holes, n), xyz(out, n)
    seen = np.isfinite(a[:, 0])
    i = 0
    while i < len(t):
        if seen[i]:
            i += 1
            continue
        j = i
        while j < len(t) and not seen[j]:
            j += 1
        if i > 0 and j < len(t) and (j - i) * 0.004 <= 2.0 + 1e-12:
            before = [k for k in range(i - 1, -1, -1) if seen[k]][:10][::-1]
            after = [k for k in range(j, len(t)) if seen[k]][:10]
            sup = before + after
            if len(sup) >= 4:
                ref = CubicSpline(t[sup], a[sup])(t[i:j])
                worst = max(worst, float(np.max(np.abs(ref - b[i:j]))))
                checked += 1
        i = j
c.check(checked >= 5, "spline-filled gaps compared with scipy: %d" % checked)
c.check(worst < 1e-9, "spline fill equals scipy CubicSpline (worst %.2e m)" % worst)

# 2) cut 0.1 s out of a seen pelvis marker
pelvis = ["RASI", "LASI", "RPSI", "LPSI"]
cols = {n: xyz(raw, n + "_POS") for n in pelvis}
allseen = np.all([np.isfinite(cols[n][:, 0]) for n in pelvis], axis=0)
start = None
for i in range(100, len(t) - 200):
    if allseen[i - 20:i + 45].all():
        start = i
        break
c.check(start is not None, "a stretch where the four pelvis markers are seen")
if start is not None:
    cut = vtkTable()
    cut.DeepCopy(raw)
    arr = cut.GetColumnByName("RASI_POS")
    for i in range(start, start + 25):  # 0.1 s at 250 Hz
        for k in range(3):
            arr.SetComponent(i, k, math.nan)
    truth = cols["RASI"][start:start + 25]
    prod = ip.table_source(globals(), cut)
    for rigid, label in ((0, "spline"), (1, "rigid body")):
        f = IMUGapFill(Input=prod, RigidBody=rigid, Clusters="RASI LASI RPSI LPSI")
        got = xyz(ip.fetch(f, 0), "RASI_POS")[start:start + 25]
        err = float(np.max(np.linalg.norm(got - truth, axis=1)))
        c.check(err < 6e-3, "0.1 s cut out of RASI, %s fill within 6 mm of the data (%.2f mm)" % (label, err * 1e3))
        rep = ip.fetch(f, 0).GetFieldData().GetAbstractArray("GapFillReport").GetValue(0)
        c.check(("rigid body 1" if rigid else "spline 1") in rep, "%s: the report says so: %s" % (
            label, [l for l in rep.splitlines() if l.startswith("RASI")]))

# 3) long gaps are left and named
strict = IMUGapFill(Input=reader, MaximumGap=0.01)
st = ip.fetch(strict, 0)
rep = st.GetFieldData().GetAbstractArray("GapFillReport").GetValue(0)
left = [n for n in names if np.isnan(xyz(st, n)[:, 0]).any()]
c.check(len(left) > 0 and "longer than the maximum" in rep, "MaximumGap 0.01 s: %d markers keep gaps, reported" % len(left))
c.done()
