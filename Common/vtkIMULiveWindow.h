// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMULiveWindow
 * @brief   The live-window bookkeeping of an incremental filter, once for all.
 *
 * A filter that carries state along a live stream (causal Butterworth, online
 * fusion, the skeleton) owns one vtkIMULiveWindow. On each RequestData it:
 *  1. Read()s its input: an idle station table (nothing to do), a recorded
 *     table (not live: the filter computes the whole table and calls Clear()),
 *     or a live window (imu/base/LiveWindow.h) read from the field data;
 *  2. asks Plan() which rows come from its previous output (CopyCachedRows)
 *     and which it computes now, continuing its state, or whether it starts
 *     afresh;
 *  3. Commit()s the rows that now hold their final output and writes
 *     LiveProcessedSamples / LiveFinalSamples on its output (WriteProgress).
 * The algorithm itself stays in the filter (and below it in the Core); this
 * class only moves rows and field data. Field names: imu/base/LiveFields.h.
 */
#ifndef vtkIMULiveWindow_h
#define vtkIMULiveWindow_h

#include "IMUCommonModule.h" // for export macro

#include "imu/base/LiveWindow.h"

#include <cstddef>
#include <string>

class vtkDoubleArray;
class vtkFieldData;
class vtkTable;

class IMUCOMMON_EXPORT vtkIMULiveWindow
{
public:
  enum class Input
  {
    Recorded, ///< not a live window: compute the whole table
    Idle,     ///< a station without a session: pass it on unchanged
    Live      ///< a live window: Window() says where it lies
  };

  /// What `table` is; for a live window, reads it (Window()). Throws
  /// std::invalid_argument naming the field and its value when a live
  /// table's fields are malformed.
  Input Read(vtkTable* table);
  const imu::stream::LiveWindow& Window() const { return this->W; }

  /// The plan of this update for the filter's configuration key (any string
  /// that changes when its parameters or channel set change) and the input's
  /// time column (Window().rows values; nullptr skips the time check).
  imu::stream::UpdatePlan Plan(const std::string& configKey, const double* time) const;
  /// Rows [0, finalRows) of the window now hold their final output.
  void Commit(const std::string& configKey, std::size_t finalRows, const double* time);
  /// Forgets the state (the next Plan() is a reset).
  void Clear();
  const imu::stream::IncrementalTracker& Tracker() const { return this->T; }

  /// Copies the plan's cached rows of `previous` (the filter's last output
  /// array) to the start of `out` (same components, Window().rows tuples).
  static void CopyCachedRows(
    const imu::stream::UpdatePlan& plan, vtkDoubleArray* previous, vtkDoubleArray* out);
  /// LiveProcessedSamples (`processedRows`) and LiveFinalSamples (the
  /// session index after `finalRows`) on the output's field data.
  void WriteProgress(vtkFieldData* fd, std::size_t processedRows, std::size_t finalRows) const;

private:
  imu::stream::LiveWindow W;
  imu::stream::IncrementalTracker T;
};

#endif
