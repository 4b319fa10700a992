// SPDX-License-Identifier: BSD-3-Clause
// Reading APDM Opal recordings: the native HDF5 (.h5, with the HDF5 library, see readH5) and
// the CSV exports (Motion Studio / Mobility Lab), written by hand: no packaged library reads
// them. Two CSV layouts:
//   labelled (Motion Studio): `Test Name:,...` / `Sample Rate:,128,Hz` lines, then the
//     column line `Time,<label>/<quantity>/<component>,...` and a units line
//     (`s,m/s^2,...`); time in s;
//   format 7: `Format=7,<sensor id>,,,<label>,...` (the id at a sensor's first column, its
//     label three columns on), a quantity line (Accelerometer, Gyroscope, Magnetometer,
//     Barometer, Orientation, each named once over its columns) and a component line
//     (X, Y, Z; S for the scalar); time in microseconds since 1970, no units (APDM's SI:
//     m/s^2, rad/s, uT).
// Quantities: Acceleration/Accelerometer -> ACCEL (m/s^2; g converted), Angular Velocity/
// Gyroscope -> GYRO (rad/s; deg/s converted), Magnetic Field/Magnetometer -> MAGN (uT),
// Orientation (Scalar|S, X, Y, Z: sensor to APDM's earth frame, x magnetic north, y west,
// z up) -> ORNT turned into ENU. Temperature, Pressure and Barometer are known and not
// read (notes); anything else is listed in `unknownColumns`. The rate: the Sample Rate
// line, else the median time step; a time step that is not one sample (a gap) is kept as
// NaN rows. Sensors are named by the mapping (label or id -> tracked point), else by the
// label through apdmTrackedPoint (Lumbar -> pelvis, Sternum -> sternum, Right Ankle ->
// lower_leg_right, ...), else the label in lower case with '_' for spaces.
#ifndef imu_APDM_h
#define imu_APDM_h

#include "imu/base/SignalTable.h"
#include "imu/io/SensorMapping.h"

#include <string>
#include <vector>

namespace imu
{
namespace apdm
{

struct ReadOptions
{
  double samplingRate = 0.0; ///< Hz; 0: the file's Sample Rate, else the time steps
  io::SensorMapping mapping; ///< label or sensor id -> tracked point
};

struct Trial
{
  SignalTable table;
  std::vector<std::string> unknownColumns; ///< columns not read
  std::vector<std::string> notes;          ///< layout, rate, gaps, quantities not read
};

/// True when `path` is a regular file starting like one of the two layouts, or an HDF5 file.
bool isExport(const std::string& path);

/// True when `path` starts with the HDF5 signature.
bool isHdf5(const std::string& path);

/// APDM's native HDF5 recording (.h5; read() calls it for an HDF5 file): every sensor of
/// /Sensors/<id> (Accelerometer, Gyroscope, Magnetometer; Time in microseconds, shared by
/// the sensors; the label from Configuration's "Label 0") and its /Processed/<id>/Orientation,
/// through the same checks and conversions as the CSV layouts. Errors name the file and the
/// dataset (and the sample).
Trial readH5(const std::string& path, const ReadOptions& options = {});

/// The project's tracked point for an APDM sensor label ("" when none is known).
std::string apdmTrackedPoint(const std::string& label);

/// Reads an export; throws imu::Error naming the file, line and column.
Trial read(const std::string& path, const ReadOptions& options = {});

} // namespace apdm
} // namespace imu

#endif
