// SPDX-License-Identifier: BSD-3-Clause
// Helpers shared by the virtual subject's tests (test_VirtualSubject.cpp,
// test_VirtualSubjectPlacement.cpp).
#ifndef imu_SimTestSupport_h
#define imu_SimTestSupport_h

#include "imu/base/Constants.h"
#include "imu/body/BodyRotation.h"
#include "imu/sim/VirtualSubject.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imu
{
namespace sim
{
namespace testsupport
{

/// Ideal sensors, noiseless markers at the IMU rate.
inline Options ideal(Task task, int reps, double rate)
{
  Options o;
  o.task = task;
  o.repetitions = reps;
  o.samplingRate = rate;
  o.markers.rate = rate;
  o.markers.noiseStd = 0.0;
  o.errors.ideal = true;
  return o;
}

inline Eigen::Vector3d row3(const Signal& s, std::size_t k)
{
  return { s.at(k, 0), s.at(k, 1), s.at(k, 2) };
}

inline Eigen::Quaterniond quat(const Signal& s, std::size_t k)
{
  return Eigen::Quaterniond(s.at(k, 0), s.at(k, 1), s.at(k, 2), s.at(k, 3));
}

inline const Signal& sig(const SignalTable& t, const std::string& name)
{
  const Signal* s = t.find(name);
  if (!s)
  {
    throw std::runtime_error("missing signal " + name);
  }
  return *s;
}

/// Angle between two vectors (deg), thesis eq. 3: atan2(|a x b|, a . b).
inline double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

/// Max orientation error (deg) of integrating the gyroscope from the true initial
/// orientation with the exact quaternion exponential per step of the trapezoidal mean rate.
inline double gyroIntegrationError(const Result& r, const std::string& point)
{
  const Signal& g = sig(r.imu, point + "_GYRO");
  const Signal& o = sig(r.orientation, point + "_ORNT");
  const double dt = 1.0 / r.imu.samplingFrequency;
  Eigen::Quaterniond q = quat(o, 0);
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < r.imu.rows(); ++k)
  {
    const Eigen::Vector3d w = 0.5 * (row3(g, k) + row3(g, k + 1));
    const double angle = w.norm() * dt;
    if (angle > 0.0)
    {
      q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized()));
    }
    q.normalize();
    worst = std::max(worst, body::rotationAngle(q, quat(o, k + 1)) / kDeg);
  }
  return worst;
}

} // namespace testsupport
} // namespace sim
} // namespace imu

#endif
