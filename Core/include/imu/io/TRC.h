// SPDX-License-Identifier: BSD-3-Clause
// Reading .trc marker files (Motion Analysis' track row column format, as OpenSim and
// most optical software write it). Written by hand: no packaged library reads it.
//
//   PathFileType  4  (X/Y/Z)  <name>
//   DataRate CameraRate NumFrames NumMarkers Units OrigDataRate OrigDataStartFrame OrigNumFrames
//   <values of those keys, tab separated>
//   Frame#  Time  <marker 1>  (two empty cells)  <marker 2> ...
//   (two empty cells)  X1 Y1 Z1 X2 Y2 Z2 ...
//   [an empty line]
//   <frame> <time> x y z ... (empty cells or NaN: not seen)
// Units (mm, cm, m) convert to m. NumMarkers must match the marker names, NumFrames the
// data rows; a malformed cell is an imu::Error naming the file, line and column.
#ifndef imu_TRC_h
#define imu_TRC_h

#include "imu/base/Error.h"
#include "imu/base/SignalTable.h"

#include <string>

namespace imu
{
namespace trc
{

/// The contract table: the file's Time column in s, one `<marker>_POS` (x, y, z in m,
/// NaN where not seen) per marker; metadata DataRate, Units, the frame numbers' first.
SignalTable read(const std::string& path);

} // namespace trc
} // namespace imu

#endif
