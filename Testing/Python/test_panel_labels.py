# SPDX-License-Identifier: BSD-3-Clause
"""Panels a biomechanist reads without the README (issue 17), checked on the proxies as
ParaView loads them (pvpython):
- a property whose documentation gives its unit ("in rad/s", "seconds", "(deg/s)", ...) has
  a label that ends with that unit in parentheses: IMUOrientationFusion and IMUVirtualSubject
  ("Gyro Full Scale" is deg/s in one and rad/s in the other: the labels say so);
- IMUOrientationFusion shows a method's parameters only for that method: the visibility
  decorators on Method give, for each method, exactly the parameters its documentation names
  (Trust: GyroFullScale; Madgwick: MadgwickBeta; Mahony: MahonyKp, MahonyKi; VQF, VQF offline
  and Default: the VQF* properties).
"""
import re

import imutest

from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())

c = imutest.Checker("test_panel_labels")

# Unit spellings in the documentation -> the unit a label shows.
UNITS = [
    (r"rad/s/sqrt\(Hz\)", "rad/s/sqrt(Hz)"), (r"rad/s/sqrt\(s\)", "rad/s/sqrt(s)"),
    (r"m/s\^2/sqrt\(Hz\)", "m/s^2/sqrt(Hz)"), (r"rad/s\^2", "rad/s^2"), (r"rad/s", "rad/s"),
    (r"deg/s", "deg/s"), (r"m/s\^2", "m/s^2"), (r"uT", "uT"), (r"Hz", "Hz"),
    (r"degrees|deg", "deg"), (r"seconds|s", "s"), (r"m", "m"),
]


def documented_unit(doc):
    """The unit the documentation gives first: "in <unit>", "(<unit>)" or "<unit> of"."""
    for pattern, unit in UNITS:
        if re.search(r"(?:\bin |\()(?:%s)(?=[\s,.;):]|$)" % pattern, doc) or \
                re.match(r"\s*(?:%s) (?:of|the|ramp)" % pattern, doc):
            return unit
    return None


def documentation(prop):
    d = prop.SMProperty.GetDocumentation()
    return " ".join(d.GetDescription().split()) if d and d.GetDescription() else ""


def properties(proxy):
    it = proxy.SMProxy.NewPropertyIterator()
    it.Begin()
    while not it.IsAtEnd():
        yield it.GetKey(), servermanager._make_name_valid(it.GetKey()), it.GetProperty()
        it.Next()


fusion = IMUOrientationFusion(Input=IMUVirtualSubject())
subject = IMUVirtualSubject()
for name, proxy in (("IMUOrientationFusion", fusion), ("IMUVirtualSubject", subject)):
    checked = 0
    for key, _, smprop in properties(proxy):
        doc = documentation(proxy.GetProperty(key))
        unit = documented_unit(doc)
        if unit is None or smprop.GetInformationOnly() or not smprop.IsA("vtkSMVectorProperty"):
            continue
        checked += 1
        label = smprop.GetXMLLabel() or ""
        c.check(label.endswith("(%s)" % unit),
                "%s.%s: label %r names the documented unit %s" % (name, key, label, unit))
    c.check(checked >= (8 if name == "IMUOrientationFusion" else 20),
            "%s: %d properties with a documented unit" % (name, checked))

# Method-specific parameters: what the Method documentation names per method.
method_doc = documentation(fusion.GetProperty("Method"))
names = {k for k, _, _ in properties(fusion)}
expected = {
    1: {"GyroFullScale"},
    2: set(re.findall(r"Madgwick: [^.]*\((\w+)\)", method_doc)),
    3: set(re.findall(r"\b(Mahony\w+)", method_doc)),
    4: {n for n in names if n.startswith("VQF")} if "VQF* properties" in method_doc else set(),
}
expected[5] = expected[0] = expected[4]
c.check(expected[2] == {"MadgwickBeta"} and expected[3] == {"MahonyKp", "MahonyKi"} and len(expected[4]) == 5,
        "the Method documentation names each method's parameters: %s" % expected)
shown = {m: set() for m in range(6)}
for key, _, smprop in properties(fusion):
    hints = smprop.GetHints()
    deco = hints.FindNestedElementByName("PropertyWidgetDecorator") if hints else None
    if deco is None or deco.GetAttribute("property") != "Method":
        continue
    values = (deco.GetAttribute("values") or deco.GetAttribute("value") or "").split()
    for v in values:
        shown[int(v)].add(key)
for m in range(6):
    c.check(shown[m] == expected[m], "Method %d shows exactly %s: %s" % (m, sorted(expected[m]), sorted(shown[m])))
c.done()
