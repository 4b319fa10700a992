// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkXsensMTReader
 * @brief   Reads an Xsens MT Manager trial (one `.txt` export per sensor) into the contract table.
 *
 * FileName is any one sensor file of the trial; the trial is every `.txt` in its folder
 * with the same name prefix (`MT_012005D6_009-001_00B421E6.txt`: prefix
 * `MT_012005D6_009-001`, device id `00B421E6`). All parsing is imu::xsens (Core,
 * imu/io/XsensMT.h): tab, comma, semicolon or space delimited; the old and the 2022
 * header; the packet counter as the shared clock (gaps kept as NaN rows, wraps
 * unwrapped). The output: a `time` column (s) and per sensor `<point>_ACCEL` (m/s^2),
 * `_GYRO` (rad/s), `_MAGN` (a.u.), `_ORNT` (w, x, y, z, sensor to ENU earth) and
 * `_MISC` (free acceleration) as far as the files have them. The point is the
 * MappingFile's name for the device id (`id=point` lines or OpenSense's
 * myIMUMappings.xml), else the id. Field data: the rate and metadata of the contract,
 * `XsensTrialFiles` and `XsensUnknownColumns` (strings; also a warning).
 *
 * Bad input (a malformed file, files that disagree in rate, a mapping naming an unknown
 * sensor or tracked point) gives an error naming the file and line, and an empty output.
 */
#ifndef vtkXsensMTReader_h
#define vtkXsensMTReader_h

#include "IMUReadersModule.h" // for export macro
#include "vtkIMUSensorFileReader.h"

#include <string>

class IMUREADERS_EXPORT vtkXsensMTReader : public vtkIMUSensorFileReader
{
public:
  static vtkXsensMTReader* New();
  vtkTypeMacro(vtkXsensMTReader, vtkIMUSensorFileReader);

  /// 1 for a regular file whose column line names Xsens columns.
  int CanReadFile(const char* fname) override;

protected:
  vtkXsensMTReader();
  ~vtkXsensMTReader() override = default;

  void ReadFile(const std::string& fileName, vtkTable* output) override;

private:
  vtkXsensMTReader(const vtkXsensMTReader&) = delete;
  void operator=(const vtkXsensMTReader&) = delete;
};

#endif
