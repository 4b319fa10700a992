// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTRCReader
 * @brief   Reads an OpenSim / Motion Analysis `.trc` marker file into the contract table.
 *
 * The output: a `time` column in seconds (the file's Time column) and one
 * `<marker>_POS` array (x, y, z in m, NaN where the marker was not seen) per marker;
 * the rate and the file's units in field data. All parsing is imu::trc::read (Core);
 * a malformed file gives an error naming file, line and column, and an empty output.
 * Output port 1: the markers as points at the animation time (vtkIMUMarkerFileReader).
 */
#ifndef vtkTRCReader_h
#define vtkTRCReader_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUMarkerFileReader.h"

#include <string>

class IMUREADERS_EXPORT vtkTRCReader : public vtkIMUMarkerFileReader
{
public:
  static vtkTRCReader* New();
  vtkTypeMacro(vtkTRCReader, vtkIMUMarkerFileReader);

  /// 1 for an existing regular `*.trc` file (the content is checked on reading).
  int CanReadFile(const char* fname) override;

protected:
  vtkTRCReader();
  ~vtkTRCReader() override = default;

  void ReadFile(const std::string& fileName, vtkTable* output) override;

private:
  vtkTRCReader(const vtkTRCReader&) = delete;
  void operator=(const vtkTRCReader&) = delete;
};

#endif
