// SPDX-License-Identifier: BSD-3-Clause
// The optical stick figure in the IMU skeleton's frame, so the two can be drawn in one 3D
// view and seen where they disagree.
//
// The optical joint centres (MarkerAngles' Centres: `<landmark>_POS` in the lab's frame,
// on the optical clock) and the IMU skeleton's (IMUSkeleton's JointCentres: the same
// landmark names, East-North-Up, z up, on the IMU clock) are brought together by:
//  1. time: optical time = IMU time + lag (the lag IMUOpticalComparison finds);
//  2. the lab's vertical: the lab axis that is up (Auto: the axis nearest to the mean
//     pelvis -> neck direction, else ankles -> pelvis, over the trial), turned onto z by
//     a quarter or half turn;
//  3. a turn about the vertical (the lab's heading against the IMU's earth frame) and a
//     shift: least squares over every landmark both tables hold at every IMU sample inside
//     the optical recording (the 2-D Procrustes solution). Anchor Constant fits one shift
//     (an IMU skeleton that moves through the room with the subject); PelvisPerFrame puts
//     the optical pelvis on the IMU pelvis at every sample (the IMU skeleton's pelvis is
//     fixed or only on the ground: it does not travel), the turn fitted on the
//     pelvis-relative positions.
// The output keeps the optical samples, times moved to the IMU clock; the fit's heading,
// shift, the vertical used and the RMS distance between the systems' landmarks after the
// fit are reported (a large RMS: other landmarks, or a wrong lag).
#ifndef imu_Overlay_h
#define imu_Overlay_h

#include "imu/base/SignalTable.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace imu
{
namespace optical
{

enum class LabVertical : int
{
  Auto = 0,
  X = 1,
  Y = 2,
  Z = 3,
  MinusX = 4,
  MinusY = 5,
  MinusZ = 6
};

enum class OverlayAnchor : int
{
  PelvisPerFrame = 0,
  Constant = 1
};

struct OverlayOptions
{
  double lagSeconds = 0.0; ///< s: optical time = IMU time + lag (Comparison's)
  LabVertical vertical = LabVertical::Auto;
  OverlayAnchor anchor = OverlayAnchor::PelvisPerFrame;
};

struct OverlayResult
{
  SignalTable centres;     ///< the optical landmarks in the IMU frame, on the IMU clock
  double headingDeg = 0.0; ///< the turn about z (counter-clockwise seen from above)
  Eigen::Vector3d shift = Eigen::Vector3d::Zero(); ///< m (Constant anchor)
  std::string verticalUsed;                        ///< "+Y", "+Z", ...
  double rmsDistance = 0.0;                        ///< m, landmarks of both systems after the fit
  std::size_t pairs = 0;                           ///< landmark samples the fit used
  std::vector<std::string> notes;
};

/// Throws imu::Error when the tables share no landmark, or do not overlap in time.
OverlayResult overlayOnImu(
  const SignalTable& optical, const SignalTable& imu, const OverlayOptions& o = OverlayOptions());

} // namespace optical
} // namespace imu

#endif
