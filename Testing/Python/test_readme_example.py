"""The pvpython example in README.md runs as printed (from a scratch folder, with the
repository's Data/ and build/ reachable under the same relative names)."""
import os
import re
import tempfile

import imutest

check = imutest.Checker("test_readme_example")
with open(os.path.join(imutest.SOURCE_DIR, "README.md")) as f:
    blocks = re.findall(r"```python\n(.*?)```", f.read(), re.S)
check.check(len(blocks) >= 1, "README.md has a python example")
code = blocks[0]
with tempfile.TemporaryDirectory() as tmp:
    os.symlink(os.path.join(imutest.SOURCE_DIR, "Data"), os.path.join(tmp, "Data"))
    os.makedirs(os.path.join(tmp, "build", "lib"))
    plugin_dir = os.path.dirname(imutest.plugin_path())
    os.symlink(os.path.dirname(plugin_dir), os.path.join(tmp, "build", "lib", "paraview-plugins"))
    os.chdir(tmp)
    scope = {}
    exec(compile(code, "README.md example", "exec"), scope)
    written = os.path.join(tmp, "out", "sub-01", "motion")
    for name in ("sub-01_task-A_tracksys-imu_motion.tsv", "sub-01_task-A_tracksys-imu_channels.tsv",
                 "sub-01_task-A_tracksys-imu_motion.json", "sub-01_task-A_tracksys-optical_motion.tsv",
                 os.path.join("..", "..", "derivatives", "imumocap", "sub-01", "motion",
                              "sub-01_task-fullbody_tracksys-imu_desc-jointangles_motion.tsv")):
        check.check(os.path.exists(os.path.join(written, name)), "the example wrote " + name)
    table = scope.get("table")
    check.check(table is not None and table.GetNumberOfRows() == 10000, "the example read the 10,000 samples")
    figure = scope["servermanager"].Fetch(scope["figure"])
    check.check(figure.GetNumberOfPoints() >= 3 and figure.GetNumberOfLines() == 2,
                "the stick figure has its points and 2 lines")
    os.chdir(imutest.SOURCE_DIR)
check.done()
