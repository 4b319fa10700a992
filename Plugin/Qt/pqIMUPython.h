// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file    pqIMUPython.h
 * @brief   Runs one line of the project's Python (imumocap.gui) in the ParaView GUI's
 *          interpreter, for the plugin's Qt widgets.
 *
 * The widgets stay thin: what a button does is a function of imumocap.gui / imumocap.session,
 * the same code a pvpython script calls. prepare() (called when the panel is made) puts the
 * package's folder (the build tree's or the installed one, whichever exists) on the path. A Python
 * exception is printed to ParaView's Output Messages with its traceback and reported as false.
 */
#ifndef pqIMUPython_h
#define pqIMUPython_h

#include <QString>

namespace pqIMUPython
{
/// Puts the package's folder on Python's search path (PYTHONPATH when the interpreter has not
/// started yet, so a Python state file or the shell finds it too; sys.path otherwise).
void prepare();
/// Runs `statement` after "import imumocap.gui as gui"; false when it raised.
bool run(const QString& statement);
/// A Python string literal of `text` (quotes and backslashes escaped).
QString literal(const QString& text);
}

#endif
