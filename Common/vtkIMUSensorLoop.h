// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUSensorLoop
 * @brief   Runs a stage's independent per-sensor (or per-array) work on every core.
 *
 * The sensors of a recording are independent in calibration, filtering and fusion, and each
 * one's arithmetic does not depend on the thread that does it, so running them side by side
 * gives the same bits as one after another (tested: Testing/Python/test_fusion_parallel.py).
 * Debian's VTK starts with the Sequential SMP backend; unless the user named a backend with
 * VTK_SMP_BACKEND_IN_USE (then that one is used as VTK would), these loops run on VTK's
 * STDThread backend (vtkSMPTools::LocalScope), one thread per core. Call only from the
 * pipeline's thread (LocalScope is not thread safe); the body must not call VTK pipeline
 * methods (UpdateProgress, events): report progress between calls.
 */
#ifndef vtkIMUSensorLoop_h
#define vtkIMUSensorLoop_h

#include "vtkSMPTools.h"

#include <cstdlib>
#include <string>

class vtkIMUSensorLoop
{
public:
  /// The backend the loops use: the user's VTK_SMP_BACKEND_IN_USE when set, else STDThread.
  static std::string Backend()
  {
    const char* chosen = std::getenv("VTK_SMP_BACKEND_IN_USE");
    return chosen && *chosen ? std::string(vtkSMPTools::GetBackend()) : std::string("STDThread");
  }

  /// body(begin, end) over [first, last), split between the threads.
  template <typename Body>
  static void For(vtkIdType first, vtkIdType last, Body&& body)
  {
    vtkSMPTools::LocalScope(
      vtkSMPTools::Config(Backend()), [&]() { vtkSMPTools::For(first, last, body); });
  }

  /// The number of threads For() uses.
  static int Threads()
  {
    int n = 1;
    vtkSMPTools::LocalScope(
      vtkSMPTools::Config(Backend()), [&]() { n = vtkSMPTools::GetEstimatedNumberOfThreads(); });
    return n;
  }
};

#endif
