// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUSensorFileReader
 * @brief   Base of the readers of other systems' IMU files (Xsens MT Manager, APDM).
 *
 * What they share beyond vtkIMUTableReader: a SamplingRate that overrides the file's (0:
 * the file's), and a MappingFile from the systems' sensor ids or labels to the project's
 * tracked points (imu::io::readSensorMapping: `id=point` lines or OpenSense's XML), and a
 * warning plus a field-data string array listing the columns the reader did not know.
 */
#ifndef vtkIMUSensorFileReader_h
#define vtkIMUSensorFileReader_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUTableReader.h"

#include <string> // for the unknown columns
#include <vector> // for the unknown columns

class IMUREADERS_EXPORT vtkIMUSensorFileReader : public vtkIMUTableReader
{
public:
  vtkTypeMacro(vtkIMUSensorFileReader, vtkIMUTableReader);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Hz; 0 (the default): the file's rate.
  vtkSetClampMacro(SamplingRate, double, 0.0, 1.0e6);
  vtkGetMacro(SamplingRate, double);
  ///@}

  ///@{
  /// Sensor ids or labels to tracked points; empty: the reader's default names.
  vtkSetStringMacro(MappingFile);
  vtkGetStringMacro(MappingFile);
  ///@}

protected:
  vtkIMUSensorFileReader();
  ~vtkIMUSensorFileReader() override;

  /// Adds the string array `arrayName` of `unknown` to the output's field data and, when
  /// there are any, a warning naming the file and them.
  void ReportUnknownColumns(vtkTable* output, const std::string& fileName, const char* arrayName,
    const std::vector<std::string>& unknown);

  double SamplingRate = 0.0;
  char* MappingFile = nullptr;

private:
  vtkIMUSensorFileReader(const vtkIMUSensorFileReader&) = delete;
  void operator=(const vtkIMUSensorFileReader&) = delete;
};

#endif
