// SPDX-License-Identifier: BSD-3-Clause
// Helpers shared by the skeleton's source files (Skeleton.cpp, SkeletonKneeAxis.cpp,
// SkeletonFunctional.cpp); private to imu_body.
#ifndef imu_SkeletonDetail_h
#define imu_SkeletonDetail_h

#include "imu/base/SignalTable.h"
#include "imu/base/TrackedPoints.h"
#include "imu/body/Skeleton.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace imu
{
namespace skeleton
{
namespace detail
{
/// Home segment of a tracked point (whose name it carries), or -1.
inline int homeSegment(const std::string& point)
{
  const std::string c = canonicalTrackedPoint(point);
  const auto& names = trackedPointNames(true);
  for (std::size_t i = 0; i < names.size(); ++i)
  {
    if (names[i] == c)
    {
      return static_cast<int>(i);
    }
  }
  return -1;
}

/// The rotation about earth z (heading angle, rad, counter-clockwise) closest to N.
/// P_s of the reference pose (imu/body/Skeleton.h, REFERENCE POSE): segment = B P_s in it.
inline Eigen::Matrix3d poseRotation(ReferencePose pose, int s)
{
  if (pose != ReferencePose::TPose)
  {
    return Eigen::Matrix3d::Identity();
  }
  switch (s)
  {
    case body::UpperArmLeft:
    case body::ForearmLeft:
    case body::HandLeft:
      return Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    case body::UpperArmRight:
    case body::ForearmRight:
    case body::HandRight:
      return Eigen::AngleAxisd(-0.5 * M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    default:
      return Eigen::Matrix3d::Identity();
  }
}

inline double headingOf(const Eigen::Matrix3d& N)
{
  return std::atan2(N(1, 0) - N(0, 1), N(0, 0) + N(1, 1));
}

/// Smallest rotation taking unit a to unit b.
inline Eigen::Matrix3d swing(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

/// Mounting from gravity (TRIAD, two-vector attitude): the sensor's up
/// direction u (sensor axes) maps exactly to the segment's superior axis e_Y;
/// of the sensor's z axis ("away from the body") and x axis, the more
/// horizontal one keeps the horizontal direction the nominal mounting gives
/// it. So a sensor worn upside down along the segment (x up instead of down)
/// is still found, unlike with the smallest rotation from the nominal one.
inline Eigen::Matrix3d inclinationMounting(
  const Eigen::Matrix3d& nominal, const Eigen::Vector3d& up)
{
  const Eigen::Vector3d u = up.normalized();
  const int axis = std::abs(u.z()) <= std::abs(u.x()) ? 2 : 0;
  const Eigen::Vector3d a = Eigen::Vector3d::Unit(axis);
  Eigen::Vector3d d = nominal * a; // where the nominal mounting puts that axis
  const Eigen::Vector3d hs = (a - a.dot(u) * u).normalized();
  Eigen::Vector3d hd = d - d.dot(Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitY();
  if (hd.norm() < 1e-6)
  {
    return swing(nominal * u, Eigen::Vector3d::UnitY()) *
      nominal; // nominal axis vertical: keep the smallest rotation
  }
  hd.normalize();
  Eigen::Matrix3d S, T;
  S << u, hs, u.cross(hs);
  T << Eigen::Vector3d::UnitY(), hd, Eigen::Vector3d::UnitY().cross(hd);
  return T * S.transpose();
}

/// The p-th percentile (0..100) of finite values (NaN if none); reorders v.
inline double percentile(std::vector<double> v, double p)
{
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty())
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const auto k =
    static_cast<std::size_t>(std::lround(p / 100.0 * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

inline bool sensorRotation(const Signal& q, std::size_t i, Eigen::Matrix3d& R)
{
  Eigen::Quaterniond qi(q.at(i, 0), q.at(i, 1), q.at(i, 2), q.at(i, 3));
  const double n = qi.norm();
  if (!std::isfinite(n) || n < 1e-9)
  {
    return false;
  }
  qi.coeffs() /= n;
  R = qi.toRotationMatrix();
  return true;
}

inline const Signal* vector3(const SignalTable& table, const std::string& name)
{
  const Signal* s = table.find(name);
  return s && s->components() == 3 && s->size() == table.rows() * 3 ? s : nullptr;
}

inline Eigen::Vector3d row3(const Signal& s, std::size_t i)
{
  return { s.at(i, 0), s.at(i, 1), s.at(i, 2) };
}

/// Rows of a functional window: within [start, end] when given (hasWindow), else every
/// row outside the reference window [r0, r1); and those rows thinned evenly to at most
/// maxCheck (`check`).
inline void functionalWindowRows(const std::vector<double>& time, bool hasWindow, double start,
  double end, std::size_t r0, std::size_t r1, std::size_t maxCheck, std::vector<std::size_t>& win,
  std::vector<std::size_t>& check)
{
  win.clear();
  check.clear();
  for (std::size_t i = 0; i < time.size(); ++i)
  {
    if (hasWindow ? (time[i] >= start && time[i] <= end) : (i < r0 || i >= r1))
    {
      win.push_back(i);
    }
  }
  const std::size_t n = std::min(win.size(), maxCheck);
  for (std::size_t k = 0; k < n; ++k)
  {
    check.push_back(win[(k * win.size()) / n]);
  }
}

} // namespace detail
} // namespace skeleton
} // namespace imu

#endif
