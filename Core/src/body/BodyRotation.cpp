// SPDX-License-Identifier: BSD-3-Clause
#include "imu/body/BodyRotation.h"

#include <algorithm>
#include <cmath>

namespace imu
{
namespace body
{

Eigen::Matrix3d rotX(double angle)
{
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

Eigen::Matrix3d rotY(double angle)
{
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

Eigen::Matrix3d rotZ(double angle)
{
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Matrix3d fromCardanZXY(const Eigen::Vector3d& abc)
{
  return rotZ(abc[0]) * rotX(abc[1]) * rotY(abc[2]);
}

// Hand-derived closed form. With M = rotX(b) rotY(c) and R = rotZ(a) M:
//   R(2,1) = sin b,  R(0,1) = -sin a cos b,  R(1,1) = cos a cos b,
//   R(2,0) = -cos b sin c,  R(2,2) = cos b cos c.
Eigen::Vector3d toCardanZXY(const Eigen::Matrix3d& R)
{
  const double sb = std::clamp(R(2, 1), -1.0, 1.0);
  return { std::atan2(-R(0, 1), R(1, 1)), std::asin(sb), std::atan2(-R(2, 0), R(2, 2)) };
}

Eigen::Matrix3d fromEulerYXY(const Eigen::Vector3d& abc)
{
  return rotY(abc[0]) * rotX(abc[1]) * rotY(abc[2]);
}

// Hand-derived closed form. With R = rotY(a) rotX(b) rotY(c):
//   R(1,1) = cos b,  R(0,1) = sin a sin b,  R(2,1) = cos a sin b,
//   R(1,0) = sin b sin c,  R(1,2) = -sin b cos c.
// For sin b = 0 (b = 0 or pi) R = rotY(a + c) or rotX(pi) rotY(c - a); both
// give c from R(0,2) and R(0,0) when a is set to 0.
// Near the singularity a and c are split from R(0,1), R(2,1), R(1,0), R(1,2),
// which are then rounding noise of order 1e-16: with R(1,1) one ulp below 1
// (arm hanging, true elevation 0) acos still gives sin b = sqrt(2 ulp) =
// 1.5e-8, so a test on sin b alone at 1e-10 split pure noise into a and c.
// Below sin b = 1e-7 (b < 6e-6 deg) the singular split is used instead; the
// reconstruction error of setting a = 0 there is below 1e-7 rad.
Eigen::Vector3d toEulerYXY(const Eigen::Matrix3d& R, double middleSign)
{
  const double cb = std::clamp(R(1, 1), -1.0, 1.0);
  const double s = middleSign < 0 ? -1.0 : 1.0;
  const double b = s * std::acos(cb);
  const double sinb = std::sqrt(std::max(0.0, 1.0 - cb * cb));
  if (sinb < 1e-7)
  {
    return { 0.0, b, std::atan2(R(0, 2), R(0, 0)) };
  }
  const double a = std::atan2(s * R(0, 1), s * R(2, 1));
  const double c = std::atan2(s * R(1, 0), -s * R(1, 2));
  return { a, b, c };
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v)
{
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& M)
{
  return 0.5 * Eigen::Vector3d(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

Eigen::Quaterniond continuousQuaternion(
  const Eigen::Matrix3d& R, const Eigen::Quaterniond& previous)
{
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.coeffs().dot(previous.coeffs()) < 0.0)
  {
    q.coeffs() = -q.coeffs();
  }
  return q;
}

double rotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b)
{
  const Eigen::Quaterniond d = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

} // namespace body
} // namespace imu
