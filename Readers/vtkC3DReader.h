// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkC3DReader
 * @brief   Reads a C3D file (Vicon, Qualisys, Motion Analysis, BTS, Optotrak, ...).
 *
 * Output port 0, the markers as the contract table: a `time` column in seconds
 * ((frame - 1) / POINT:RATE, from the file's first frame) and one `<label>_POS`
 * array (x, y, z in m from POINT:UNITS, NaN where the point is not seen: a negative
 * residual word) per 3D point. Output port 1, the analog channels at their own rate
 * (ANALOG:RATE): one `<label>_MISC` array per channel, scaled by SCALE, OFFSET and
 * GEN_SCALE. Field data: the rates, first frame, units, processor format, storage
 * and the events (C3DEvents: "context|label|time in s;...").
 *
 * The parsing (imu::c3d, Core/src/io/C3D.cpp) is written by hand: no packaged
 * library reads C3D. Intel, DEC and MIPS processor formats, integer and float
 * storage. A truncated or inconsistent file gives an error naming the file and what
 * is wrong, and empty outputs. Output port 2: the markers as points at the animation
 * time (vtkIMUMarkerFileReader).
 */
#ifndef vtkC3DReader_h
#define vtkC3DReader_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUMarkerFileReader.h"
#include "vtkNew.h" // for the analog table

#include <string>

class vtkTable;

class IMUREADERS_EXPORT vtkC3DReader : public vtkIMUMarkerFileReader
{
public:
  static vtkC3DReader* New();
  vtkTypeMacro(vtkC3DReader, vtkIMUMarkerFileReader);

  /// 1 for an existing regular `*.c3d` file (the content is checked on reading).
  int CanReadFile(const char* fname) override;

protected:
  vtkC3DReader();
  ~vtkC3DReader() override;

  void ReadFile(const std::string& fileName, vtkTable* output) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  void ClearExtra() override;

  vtkNew<vtkTable> Analog; ///< cached with the markers

private:
  vtkC3DReader(const vtkC3DReader&) = delete;
  void operator=(const vtkC3DReader&) = delete;
};

#endif
