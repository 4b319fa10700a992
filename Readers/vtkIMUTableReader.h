// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUTableReader
 * @brief   Base of the readers of recordings: one file in, one contract table out.
 *
 * What every reader of the plugin shares: the FileName, the LastError of the
 * last read (empty after a successful one), PrintSelf, and the one way a read
 * fails: the output is emptied (never a partial table), the message names the
 * file (and line or byte where the Core knows them: imu::Error), and it goes
 * to vtkErrorMacro and LastError. A reader implements ReadFile (the Core does
 * the parsing) and CanReadFile, which must never block (a FIFO, a device).
 */
#ifndef vtkIMUTableReader_h
#define vtkIMUTableReader_h

#include "IMUReadersModule.h" // for export macro
#include "vtkTableAlgorithm.h"

#include <string> // for LastError

class IMUREADERS_EXPORT vtkIMUTableReader : public vtkTableAlgorithm
{
public:
  vtkTypeMacro(vtkIMUTableReader, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The file to read.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  /// Returns 1 when this reader can read `fname` (never opens anything that
  /// could block: a FIFO or a device is refused by looking at it first).
  virtual int CanReadFile(const char* fname) = 0;

  /// The message of the last failed read (empty after a successful one).
  const char* GetLastError() const { return this->LastError.c_str(); }

protected:
  vtkIMUTableReader();
  ~vtkIMUTableReader() override;

  /// Reads FileName (set, not empty) into `output`; throws on failure
  /// (imu::Error or any std::exception). Progress through UpdateProgress.
  virtual void ReadFile(const std::string& fileName, vtkTable* output) = 0;

  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  char* FileName = nullptr;
  std::string LastError;

private:
  vtkIMUTableReader(const vtkIMUTableReader&) = delete;
  void operator=(const vtkIMUTableReader&) = delete;
};

#endif
