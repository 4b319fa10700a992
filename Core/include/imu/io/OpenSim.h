// SPDX-License-Identifier: BSD-3-Clause
// Writing OpenSim's text tables (Storage `.mot` / `.sto`, as OpenSim 4 writes and reads
// them: OpenSim::STOFileAdapter). Written by hand: OpenSim is not packaged for Debian, and
// the format is a short header and tab-separated columns.
//
// Joint angles, `.mot` (the header of OpenSim's inverse kinematics output):
//   Coordinates / version=1 / nRows=<rows> / nColumns=<columns with time> / inDegrees=yes
//   / (a blank line and the units note) / endheader, then `time<TAB>name...` and one
//   tab-separated row per sample. A `<joint>_JNTANG` signal becomes the columns
//   `<joint>_<component>` (hip_right_flexion, ..., knee_left_flexion) and the one-component
//   `<joint>_included_JNTANG` the column `<joint>_included`; degrees. Other signals of the
//   table are written as `<point>_<TYPE>_<component>` in their contract units.
// Sensor orientations, `.sto` (what OpenSense's IMU inverse kinematics reads):
//   DataRate=<Hz, 6 decimals> / DataType=Quaternion / version=3 / OpenSimVersion=4.1 /
//   endheader, then `time<TAB><frame>...` and per row `w,x,y,z` per sensor (tab between
//   sensors, comma between components). The frame names are OpenSense's (pelvis_imu,
//   torso_imu, femur_r_imu, ...: openSenseFrameName) or the tracked points. The earth frame
//   is the project's (ENU, z up): OpenSense's sensor_to_opensim_rotations -pi/2 0 0 turns
//   it into OpenSim's y up, as in its Xsens example.
// Missing samples are written NaN (OpenSim reads them as NaN). Values: the shortest form
// that reads back exactly, or `significantDigits`.
#ifndef imu_OpenSim_h
#define imu_OpenSim_h

#include "imu/base/SignalTable.h"

#include <string>

namespace imu
{
namespace opensim
{

struct WriteOptions
{
  int significantDigits = 0; ///< 0: shortest exact; 1..17: rounded
  /// .sto: label the sensors with OpenSense's frame names (else the tracked points)
  bool openSenseNames = true;
  /// .mot: the name on the first line
  std::string name = "Coordinates";
};

/// OpenSense's IMU frame name of a tracked point (the Rajagopal model's bodies:
/// pelvis -> pelvis_imu, upper_leg_right -> femur_r_imu, ...); other names + "_imu".
std::string openSenseFrameName(const std::string& trackedPoint);

/// Writes the table's signals as a `.mot` (see the header); throws imu::Error naming the
/// file (no signals, an unwritable file). The file is replaced atomically.
void writeMotion(
  const std::string& path, const SignalTable& table, const WriteOptions& options = {});

/// Writes the table's `<point>_ORNT` signals as OpenSense's quaternion `.sto`; throws
/// imu::Error naming the file (no ORNT signal, no sampling rate).
void writeQuaternions(
  const std::string& path, const SignalTable& table, const WriteOptions& options = {});

} // namespace opensim
} // namespace imu

#endif
