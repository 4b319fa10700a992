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

namespace
{
/// The package beside the plugin's build, or where `cmake --install` put it.
QStringList packageDirs()
{
  QStringList dirs;
  for (const char* dir : { IMU_PYTHON_BUILD_DIR, IMU_PYTHON_INSTALL_DIR })
  {
    if (QDir(QString(dir) + "/imumocap").exists())
    {
      dirs << dir;
    }
  }
  return dirs;
}
bool pathSet = false;
}

void prepare()
{
  if (pathSet)
  {
    return;
  }
  const QStringList dirs = packageDirs();
  if (!vtkPythonInterpreter::IsInitialized())
  {
    // Not started yet (ParaView starts Python on first use): its search path from the
    // environment then, so state files and the Python shell find imumocap too.
    QStringList path = dirs;
    const QString current = qEnvironmentVariable("PYTHONPATH");
    if (!current.isEmpty())
    {
      path << current;
    }
    qputenv("PYTHONPATH", path.join(':').toUtf8());
  }
  else
  {
    QStringList quoted;
    for (const auto& d : dirs)
    {
      quoted << literal(d);
    }
    const QString code = "import sys\nfor _d in [" + quoted.join(", ") +
      "]:\n    if _d not in sys.path:\n        sys.path.insert(0, _d)\n";
    vtkPythonInterpreter::RunSimpleString(code.toUtf8().constData());
  }
  pathSet = true;
}

bool run(const QString& statement)
{
  prepare();
  vtkPythonInterpreter::Initialize();
  const QString code = "try:\n    import imumocap.gui as gui\n    " + statement +
    "\n    _imu_ok = True\nexcept Exception:\n    import traceback\n    _imu_ok = False\n"
    "    traceback.print_exc()\n"
    "if not _imu_ok:\n    raise RuntimeError('IMU Session: the action failed (see above)')\n";
  return vtkPythonInterpreter::RunSimpleString(code.toUtf8().constData()) == 0;
}
}
