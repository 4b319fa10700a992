// SPDX-License-Identifier: BSD-3-Clause
// Helpers shared by the virtual subject's tests (test_VirtualSubject.cpp,
// test_VirtualSubjectPlacement.cpp).
#ifndef imu_SimTestSupport_h
#define imu_SimTestSupport_h

#include "imu/base/Constants.h"
#include "imu/sim/VirtualSubject.h"

#include <Eigen/Geometry>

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

} // namespace testsupport
} // namespace sim
} // namespace imu

#endif
