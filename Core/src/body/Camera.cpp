// SPDX-License-Identifier: BSD-3-Clause
#include "imu/body/Camera.h"

#include <Eigen/Geometry> // cross

#include <algorithm>
#include <cctype>
#include <cmath>

namespace imu
{
namespace body
{

bool parseCameraPreset(const std::string& name, CameraPreset& out)
{
  std::string n = name;
  std::transform(n.begin(), n.end(), n.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const std::pair<const char*, CameraPreset> names[] = { { "front", CameraPreset::Front },
    { "back", CameraPreset::Back }, { "left", CameraPreset::Left },
    { "right", CameraPreset::Right }, { "top", CameraPreset::Top },
    { "default", CameraPreset::Default } };
  for (const auto& p : names)
  {
    if (n == p.first)
    {
      out = p.second;
      return true;
    }
  }
  return false;
}

CameraPose cameraPreset(CameraPreset preset, const Eigen::Vector3d& centre,
  const Eigen::Vector3d& facing, double distance)
{
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d forward(facing.x(), facing.y(), 0.0);
  const double n = forward.norm();
  forward = std::isfinite(n) && n > 1e-9 ? Eigen::Vector3d(forward / n) : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d left = up.cross(forward); // facing North, the left is West
  CameraPose pose;
  pose.focalPoint = centre;
  Eigen::Vector3d from = forward;
  switch (preset)
  {
    case CameraPreset::Front:
      from = forward;
      break;
    case CameraPreset::Back:
      from = -forward;
      break;
    case CameraPreset::Left:
      from = left;
      break;
    case CameraPreset::Right:
      from = -left;
      break;
    case CameraPreset::Top:
      from = up;
      pose.viewUp = forward;
      break;
    case CameraPreset::Default:
      from = (forward - 0.45 * left + 0.25 * up).normalized();
      break;
  }
  pose.position = centre + distance * from;
  return pose;
}

} // namespace body
} // namespace imu
