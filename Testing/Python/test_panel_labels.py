# SPDX-License-Identifier: BSD-3-Clause
"""The panels of IMUOrientationFusion (issue 17), checked on the proxies as ParaView loads
them (pvpython):
- a method's parameters are shown only for that method: the visibility decorators on Method
  give, for each method, exactly the parameters its documentation names (Trust:
  GyroFullScale; Madgwick: MadgwickBeta; Mahony: MahonyKp, MahonyKi; VQF, VQF offline and
  Default: the VQF* properties);
- the scripting names stay the property names: ParaView 5.11 makes a property's Python name
  from its label, so a label that adds a unit ("Sampling rate (Hz)") renames the attribute
  every script uses (SamplingRate -> SamplingrateHz). Units are therefore a <Unit> hint shown
  beside the editor by the plugin's widget, not in the labels, for every proxy of the plugin;
  each hint agrees with the unit its documentation states, and every number whose
  documentation states a unit has one.
"""
import re

import imutest

from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403

imutest.load_plugin(globals())

c = imutest.Checker("test_panel_labels")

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

# Scripting names: the Python attribute of each property is its XML name, for every proxy of
# the plugin's XML (sources, filters, readers, writers).
import glob  # noqa: E402
import os  # noqa: E402
import xml.etree.ElementTree as ET  # noqa: E402
renamed = []
proxies = 0
for path in glob.glob(os.path.join(imutest.SOURCE_DIR, "*", "*.xml")):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        continue
    for group in root.iter("ProxyGroup"):
        for proxy in group:
            name = proxy.get("name")
            if name is None or proxy.tag.endswith("Property"):
                continue
            proxies += 1
            for prop in proxy:
                if not prop.tag.endswith("Property") or prop.get("name") is None:
                    continue
                label = prop.get("label")
                if label is not None and servermanager._make_name_valid(label) != prop.get("name"):
                    renamed.append("%s.%s (label %r)" % (name, prop.get("name"), label))
c.check(proxies >= 15 and not renamed,
        "%d proxies: every labelled property keeps its name for scripts: %s" % (proxies, renamed))

# Units in the panel (Plugin/Qt/pqIMUUnitWidget): a number's unit is a <Unit> hint shown beside
# its editor (panel_widget="imu_unit"), never in the label. Each hint must agree with the unit
# the property's documentation states (so the fusion's deg/s and the virtual subject's rad/s
# full scales cannot be swapped), and a number whose documentation states a unit must carry one.
SPELLED = {"s": ["s", "seconds", "second"], "deg": ["deg", "degrees"], "m": ["m", "metres"],
           "x real time": ["real-time factor"], "1/s": ["per marker and second"]}
UNIT_WORD = re.compile(r"(?:\bin |\(|; |, )(Hz|s|m|deg|degrees|seconds|rad/s|uT|m/s\^2)\b")
mismatch, missing, hinted = [], [], 0
for path in glob.glob(os.path.join(imutest.SOURCE_DIR, "*", "*.xml")):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        continue
    for prop in root.iter("DoubleVectorProperty"):
        if prop.get("information_only") == "1":
            continue
        doc_el = prop.find("Documentation")
        doc = " ".join((doc_el.text or "").split()) if doc_el is not None else ""
        flat = doc.replace("(", "").replace(")", "")
        unit_el = prop.find("Hints/Unit")
        where = "%s %s" % (os.path.basename(path), prop.get("name"))
        if unit_el is None:
            if UNIT_WORD.search(doc):
                missing.append(where)
            continue
        hinted += 1
        unit = unit_el.get("text")
        words = SPELLED.get(unit, [unit])
        if prop.get("panel_widget") != "imu_unit" or not any(
                re.search(r"(?<![\w/^])%s(?![\w^])" % re.escape(w), flat, re.I) for w in words):
            mismatch.append("%s [%s]" % (where, unit))
c.check(hinted >= 80 and not mismatch, "%d numbers carry a unit their documentation states: %s" % (hinted, mismatch))
c.check(not missing, "every number whose documentation states a unit shows it: %s" % missing)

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
