// SPDX-License-Identifier: BSD-3-Clause
// Writing the skeleton's motion as Biovision Hierarchy (BVH), for animation tools (Blender,
// MotionBuilder, game engines). Written by hand: no Debian library writes BVH, and the
// format is a text hierarchy and one line of channels per frame.
//
// Input: the table of Skeleton::jointCentres(): `<landmark>_POS` (m, ENU earth) and
// `<segment>_ORNT` (segment to earth). The hierarchy is the body model's chain from the
// pelvis (ROOT at the mid-hip): thigh, shank, foot per leg; thorax (at the mid-hip), then
// head and the scapula, upper arm, forearm, hand per arm, each joint at its segment's origin
// and an End Site at the last segment's far end (toe, finger, head top). A segment without
// an ORNT column (no sensor) is left out with its descendants.
// Frames: BVH is y up. Positions are written x = East, y = up, z = -North, so that a tool
// turning BVH's y-up into z-up (Blender's default import) gives back the ENU coordinates.
// The rest pose (all channels zero) is the anatomical pose facing +z: each joint's frame
// there is the ISB segment frame turned by M (X anterior -> +z, Y superior -> +y, Z right
// -> -x). Offsets, in the parent's rest frame, are measured on the first complete row and
// must hold on every row (a rigid figure, as the skeleton makes), else an error.
// Channels: ROOT Xposition Yposition Zposition Zrotation Xrotation Yrotation; joints
// Zrotation Xrotation Yrotation (degrees, R = Rz Rx Ry). Lengths are written in
// `unitsPerMetre` (100: centimetres, the animation tools' usual unit). A row where a
// written segment is missing (NaN) repeats the previous complete frame (counted in the
// report; the rows before the first complete one take it).
#ifndef imu_BVH_h
#define imu_BVH_h

#include "imu/base/SignalTable.h"

#include <string>
#include <vector>

namespace imu
{
namespace bvh
{

struct WriteOptions
{
  double unitsPerMetre = 100.0; ///< BVH length unit: 100 = cm, 1 = m
};

struct WriteReport
{
  std::size_t frames = 0;
  std::size_t heldFrames = 0;      ///< rows with a missing segment (previous frame repeated)
  std::vector<std::string> joints; ///< the joints written (segment names), in file order
};

/// Writes `path`; throws imu::Error naming the file (no pelvis, not uniformly sampled, not
/// a rigid figure, no complete row, an unwritable file).
WriteReport write(
  const std::string& path, const SignalTable& centres, const WriteOptions& options = {});

} // namespace bvh
} // namespace imu

#endif
