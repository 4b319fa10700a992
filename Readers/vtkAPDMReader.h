// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkAPDMReader
 * @brief   Reads an APDM Opal CSV export (Motion Studio / Mobility Lab) into the contract table.
 *
 * APDM's native HDF5 (.h5, imu::apdm::readH5) and both CSV layouts APDM writes: the labelled one
 * (`Test Name:`, `Sample Rate:`, `Time,<sensor>/<quantity>/<axis>` and a units line) and `Format=7`
 * (sensor ids and labels, quantity and axis lines, time in microseconds). All parsing is imu::apdm
 * (Core, imu/io/APDM.h). The output: a `time` column (s) and per sensor
 * `<point>_ACCEL` (m/s^2), `_GYRO` (rad/s), `_MAGN` (uT) and `_ORNT` (w, x, y, z, sensor
 * to ENU earth, turned from APDM's north-west-up). The point is the MappingFile's name
 * for the label or id, else APDM's label as a tracked point (Lumbar: pelvis, Right
 * Ankle: lower_leg_right, ...), else the label. Field data: the rate, the contract's
 * metadata and `APDMUnknownColumns` (also a warning). A malformed file gives an error
 * naming file, line and column, and an empty output.
 */
#ifndef vtkAPDMReader_h
#define vtkAPDMReader_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUSensorFileReader.h"

#include <string>

class IMUREADERS_EXPORT vtkAPDMReader : public vtkIMUSensorFileReader
{
public:
  static vtkAPDMReader* New();
  vtkTypeMacro(vtkAPDMReader, vtkIMUSensorFileReader);

  /// 1 for a regular file that starts like an APDM CSV export.
  int CanReadFile(const char* fname) override;

protected:
  vtkAPDMReader();
  ~vtkAPDMReader() override = default;

  void ReadFile(const std::string& fileName, vtkTable* output) override;

private:
  vtkAPDMReader(const vtkAPDMReader&) = delete;
  void operator=(const vtkAPDMReader&) = delete;
};

#endif
