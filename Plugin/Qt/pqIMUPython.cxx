// SPDX-License-Identifier: BSD-3-Clause
#include "pqIMUPython.h"

#include "vtkPythonInterpreter.h"

#include <QDir>
#include <QStringList>

namespace pqIMUPython
{
QString literal(const QString& text)
{
  QString out = text;
  out.replace("\\", "\\\\").replace("'", "\\'").replace("\n", "\\n");
  return "'" + out + "'";
}

bool run(const QString& statement)
{
  vtkPythonInterpreter::Initialize();
  static bool pathSet = false;
  if (!pathSet)
  {
    // The package beside the plugin's build, or where `cmake --install` put it.
    QStringList dirs;
    for (const char* dir : { IMU_PYTHON_BUILD_DIR, IMU_PYTHON_INSTALL_DIR })
    {
      if (QDir(QString(dir) + "/imumocap").exists())
      {
        dirs << literal(dir);
      }
    }
    const QString code = "import sys\nfor _d in [" + dirs.join(", ") +
      "]:\n    if _d not in sys.path:\n        sys.path.insert(0, _d)\n";
    vtkPythonInterpreter::RunSimpleString(code.toUtf8().constData());
    pathSet = true;
  }
  const QString code = "try:\n    import imumocap.gui as gui\n    " + statement +
    "\n    _imu_ok = True\nexcept Exception:\n    import traceback\n    _imu_ok = False\n"
    "    traceback.print_exc()\n"
    "if not _imu_ok:\n    raise RuntimeError('IMU Session: the action failed (see above)')\n";
  return vtkPythonInterpreter::RunSimpleString(code.toUtf8().constData()) == 0;
}
}
