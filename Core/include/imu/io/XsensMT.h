// SPDX-License-Identifier: BSD-3-Clause
// Reading Xsens MT Manager / MT Software Suite text exports (`.txt`): one file per sensor,
// a trial being the files that share a name prefix (`MT_012005D6_009-001_00B421E6.txt`:
// prefix `MT_012005D6_009-001`, device id `00B421E6`). Written by hand: no packaged library
// reads them.
//
// A file is comment lines starting with `//` (the header), one line of column names and
// one line per sample, the fields separated by one delimiter: tab, comma, semicolon or
// space (found from the column line); an empty field or `NaN` is not a number. Headers:
//   old (MT Manager 4.x):  `// Update Rate: 100.0Hz`, `// Filter Profile: ...`;
//   2022 and later:        `// General information:`, `//  DeviceId: 00B42D4B`,
//                          `// Coordinate system: ENU` (or NED, NWU), no rate line.
// Columns used (others are listed in the result's `unknown` and a warning):
//   PacketCounter (16 bits, wraps), SampleTimeFine (100 us ticks, 32 bits, wraps);
//   Acc_X/Y/Z (m/s^2) -> ACCEL; Gyr_X/Y/Z (rad/s) -> GYRO; Mag_X/Y/Z (a.u., the field
//   normalised at the sensor's calibration) -> MAGN; FreeAcc_X/Y/Z or FreeAcc_E/N/U (m/s^2,
//   earth frame, gravity removed) -> MISC (components free_acc_x/y/z);
//   orientation, sensor-to-earth, in this order of preference: Quat_q0..q3 (w, x, y, z);
//   Mat[i][j] (the rotation matrix, listed column by column: Mat[1][1], Mat[2][1], ...);
//   Roll/Pitch/Yaw (deg, R = Rz(yaw) Ry(pitch) Rx(roll)) -> ORNT, turned into the ENU
//   earth frame when the header names NED or NWU.
// Date and UTC columns (Year, Month, Day, Second, UTC_*) are known and not used.
// Time: the sample index comes from PacketCounter (unwrapped; a gap becomes that many NaN
// rows, never closed up), else the row; the rate from the options, else the header's
// Update Rate, else the median SampleTimeFine step; time = index / rate from the trial's
// first counter. The counter is the recording's shared clock: files that start or stop at
// other counters are aligned by it, NaN where a sensor has no sample (Awinda sensors stop
// at different packets). Files that disagree in rate, do not overlap, or (without
// counters) differ in length are an error naming them. Sensors map to tracked points by
// device id through `mapping` (a text file of `id=point` lines, or OpenSense's
// XsensDataReaderSettings XML with
// ExperimentalSensor name="_<id>" / name_in_model); OpenSense frame names (pelvis_imu,
// femur_r_imu, ...) become the project's (imu::canonicalTrackedPoint). Unmapped sensors
// are named by their id.
#ifndef imu_XsensMT_h
#define imu_XsensMT_h

#include "imu/base/Error.h"
#include "imu/base/SignalTable.h"
#include "imu/io/SensorMapping.h"

#include <map>
#include <string>
#include <vector>

namespace imu
{
namespace xsens
{

/// Device ids to tracked points (imu/io/SensorMapping.h).
using Mapping = io::SensorMapping;

struct ReadOptions
{
  double samplingRate = 0.0; ///< Hz; 0: the header's, else from SampleTimeFine
  /// every id must be one of the trial's sensors (else an error naming the mapping line)
  Mapping mapping;
};

struct Trial
{
  SignalTable table;
  std::vector<std::string> files;          ///< the sensor files, in device-id order
  std::vector<std::string> unknownColumns; ///< column names not read, "file: name, ..."
  std::vector<std::string> notes;          ///< rate source, counter gaps and wraps, ...
};

/// True when `path` is a regular file whose first line after the `//` header names Xsens
/// columns (reads at most 64 KiB; never opens a FIFO or a device).
bool isExport(const std::string& path);

/// The files of the trial `anyFile` belongs to (same folder, same prefix, `.txt`).
std::vector<std::string> trialFiles(const std::string& anyFile);

/// Reads the sensor files into one table (see the header). Throws imu::Error naming the
/// file and line.
Trial readTrial(const std::vector<std::string>& files, const ReadOptions& options = {});

/// A mapping file (io::readSensorMapping): `id=point` lines or OpenSense's XML.
inline Mapping readMapping(const std::string& path)
{
  return io::readSensorMapping(path);
}

} // namespace xsens
} // namespace imu

#endif
