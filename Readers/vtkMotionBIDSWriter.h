// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkMotionBIDSWriter
 * @brief   Writes a contract vtkTable as one tracking system of a Motion-BIDS recording.
 *
 * FileName must end in `_motion.tsv` and hold the `task-` and `tracksys-`
 * entities (e.g. `sub-01/motion/sub-01_task-walk_tracksys-imu_motion.tsv`). The
 * writer produces the motion.tsv, channels.tsv and motion.json siblings (and a
 * minimal dataset_description.json at the dataset root when absent), with a
 * LATENCY channel carrying the time column so that times round-trip exactly.
 * Several tracking systems of one recording are several writes with the same
 * sub/task entities and different tracksys labels.
 *
 * The input is converted with vtkIMUTableConversion::FromVTK and written by
 * imu::bids::write (Core).
 */
#ifndef vtkMotionBIDSWriter_h
#define vtkMotionBIDSWriter_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUTableWriter.h"

class IMUREADERS_EXPORT vtkMotionBIDSWriter : public vtkIMUTableWriter
{
public:
  static vtkMotionBIDSWriter* New();
  vtkTypeMacro(vtkMotionBIDSWriter, vtkIMUTableWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// TrackingSystemName written to the sidecar when the table's field data has
  /// none (empty: the tracksys label of the file name).
  vtkSetStringMacro(TrackingSystemName);
  vtkGetStringMacro(TrackingSystemName);
  ///@}

  ///@{
  /// Write `<root>/dataset_description.json` when the file lies in
  /// `<root>/sub-<l>/[ses-<l>/]motion/` and the root has none (default on).
  vtkSetMacro(WriteDatasetDescription, bool);
  vtkGetMacro(WriteDatasetDescription, bool);
  vtkBooleanMacro(WriteDatasetDescription, bool);
  ///@}

  ///@{
  /// Significant digits of the written values: 0 (default) writes the shortest
  /// form that reads back bit-identically; 1..17 round (7 gives compact files at
  /// a resolution far finer than sensors have). The time column stays exact.
  vtkSetClampMacro(SignificantDigits, int, 0, 17);
  vtkGetMacro(SignificantDigits, int);
  ///@}

protected:
  vtkMotionBIDSWriter();
  ~vtkMotionBIDSWriter() override;

  void WriteTable(const imu::SignalTable& table, const std::string& fileName) override;

  char* TrackingSystemName = nullptr;
  bool WriteDatasetDescription = true;
  int SignificantDigits = 0;

private:
  vtkMotionBIDSWriter(const vtkMotionBIDSWriter&) = delete;
  void operator=(const vtkMotionBIDSWriter&) = delete;
};

#endif
