// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUTableWriter
 * @brief   Base of the writers: one contract table in, one file (set) out.
 *
 * What every writer of the plugin shares: the FileName, the input table converted to the
 * Core's imu::SignalTable (vtkIMUTableConversion::FromVTK), and the one way a write fails:
 * the message names the file (and what the Core says), goes to vtkErrorMacro, and the error
 * code is set (no file name: NoFileNameError; a table that is not a contract table:
 * UnknownError; the Core's refusal or a failed write: CannotOpenFileError). A writer
 * implements WriteTable, where the Core does the formatting.
 */
#ifndef vtkIMUTableWriter_h
#define vtkIMUTableWriter_h

#include "IMUReadersModule.h" // for export macro
#include "vtkWriter.h"

#include <string> // for WriteTable

class vtkTable;
namespace imu
{
struct SignalTable;
}

class IMUREADERS_EXPORT vtkIMUTableWriter : public vtkWriter
{
public:
  vtkTypeMacro(vtkIMUTableWriter, vtkWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The file to write.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  /// The input table.
  vtkTable* GetInput();

protected:
  vtkIMUTableWriter();
  ~vtkIMUTableWriter() override;

  /// Writes `table` to `fileName` (set, not empty); throws on failure (imu::Error or any
  /// std::exception). Progress through UpdateProgress.
  virtual void WriteTable(const imu::SignalTable& table, const std::string& fileName) = 0;

  void WriteData() override;
  int FillInputPortInformation(int port, vtkInformation* info) override;

  char* FileName = nullptr;

private:
  vtkIMUTableWriter(const vtkIMUTableWriter&) = delete;
  void operator=(const vtkIMUTableWriter&) = delete;
};

#endif
