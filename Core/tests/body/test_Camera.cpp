// SPDX-License-Identifier: BSD-3-Clause
#include "imu/body/Camera.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace imu::body;

namespace
{
const double kPi = std::acos(-1.0);

void expectNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol = 1e-12)
{
  EXPECT_LT((a - b).norm(), tol) << "(" << a.transpose() << ") vs (" << b.transpose() << ")";
}
} // namespace

// A subject facing East (heading 90 deg clockwise from North): front is East of it, its
// left is North, its right South; the top view has the front (East) up in the picture.
TEST(CameraPreset, FollowsTheBodysFacingNotTheWorldAxes)
{
  const Eigen::Vector3d c(1.0, 2.0, 1.0);
  const Eigen::Vector3d east(1.0, 0.0, 0.3); // tilted forward: only the horizontal part counts
  expectNear(
    cameraPreset(CameraPreset::Front, c, east, 3.0).position, c + Eigen::Vector3d(3, 0, 0));
  expectNear(
    cameraPreset(CameraPreset::Back, c, east, 3.0).position, c + Eigen::Vector3d(-3, 0, 0));
  expectNear(cameraPreset(CameraPreset::Left, c, east, 3.0).position, c + Eigen::Vector3d(0, 3, 0));
  expectNear(
    cameraPreset(CameraPreset::Right, c, east, 3.0).position, c + Eigen::Vector3d(0, -3, 0));
  const CameraPose top = cameraPreset(CameraPreset::Top, c, east, 3.0);
  expectNear(top.position, c + Eigen::Vector3d(0, 0, 3));
  expectNear(top.viewUp, Eigen::Vector3d(1, 0, 0));
  for (auto p : { CameraPreset::Front, CameraPreset::Back, CameraPreset::Left, CameraPreset::Right,
         CameraPreset::Default })
  {
    const CameraPose pose = cameraPreset(p, c, east, 3.0);
    expectNear(pose.focalPoint, c);
    expectNear(pose.viewUp, Eigen::Vector3d::UnitZ());
    EXPECT_NEAR((pose.position - c).norm(), 3.0, 1e-12);
  }
}

// The default view: in front, to the subject's right and above, at the distance asked.
TEST(CameraPreset, DefaultIsFrontRightAbove)
{
  const double h = 30.0 * kPi / 180.0; // heading 30 deg clockwise from North
  const Eigen::Vector3d forward(std::sin(h), std::cos(h), 0.0);
  const Eigen::Vector3d right(std::cos(h), -std::sin(h), 0.0);
  const Eigen::Vector3d d =
    cameraPreset(CameraPreset::Default, Eigen::Vector3d::Zero(), forward, 2.0).position;
  EXPECT_GT(d.dot(forward), 0.0);
  EXPECT_GT(d.dot(right), 0.0);
  EXPECT_GT(d.z(), 0.0);
  EXPECT_NEAR(d.norm(), 2.0, 1e-12);
}

// No horizontal facing (lying face up, or NaN): North, so the result is still a camera.
TEST(CameraPreset, DegenerateFacingIsNorth)
{
  const Eigen::Vector3d c = Eigen::Vector3d::Zero();
  expectNear(cameraPreset(CameraPreset::Front, c, Eigen::Vector3d(0, 0, 1), 1.0).position,
    Eigen::Vector3d(0, 1, 0));
  expectNear(
    cameraPreset(CameraPreset::Front, c, Eigen::Vector3d::Constant(std::nan("")), 1.0).position,
    Eigen::Vector3d(0, 1, 0));
  CameraPreset p;
  EXPECT_TRUE(parseCameraPreset("Top", p));
  EXPECT_EQ(p, CameraPreset::Top);
  EXPECT_FALSE(parseCameraPreset("isometric", p));
}
