// SPDX-License-Identifier: BSD-3-Clause
// Camera presets relative to a body, as the thesis's application had them (appendix:
// front, back, left, right, top, and a default three-quarter view): computed from the body's
// own facing, not from the world axes, so "front" looks at the subject's face whichever way
// the subject stands. Earth frame East-North-Up (z up). Plain C++ with Eigen; the VTK and
// Qt layers set a camera from the pose.
#ifndef imu_Camera_h
#define imu_Camera_h

#include <Eigen/Core>

#include <string>

namespace imu
{
namespace body
{

enum class CameraPreset
{
  Front,  ///< in front of the subject, looking at its face
  Back,   ///< behind
  Left,   ///< at the subject's left side
  Right,  ///< at its right side
  Top,    ///< above, the subject's front at the top of the picture
  Default ///< in front, a little to the subject's right and above (the thesis's view "E")
};

/// "front", "back", "left", "right", "top", "default" (case-insensitive); false if unknown.
bool parseCameraPreset(const std::string& name, CameraPreset& out);

struct CameraPose
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d focalPoint = Eigen::Vector3d::Zero();
  Eigen::Vector3d viewUp = Eigen::Vector3d::UnitZ();
};

/**
 * The camera of `preset` looking at `centre` (m) from `distance` (m) for a body facing
 * `facing` (its anterior direction in the earth frame, e.g. the pelvis's ISB X axis; only
 * its horizontal part counts). A facing without a horizontal part (lying, or NaN) is taken
 * as North.
 */
CameraPose cameraPreset(CameraPreset preset, const Eigen::Vector3d& centre,
  const Eigen::Vector3d& facing, double distance);

} // namespace body
} // namespace imu

#endif
