// SPDX-License-Identifier: BSD-3-Clause
// Physical constants of the project, defined once.
#ifndef imu_Constants_h
#define imu_Constants_h

namespace imu
{

/// Standard gravity (m/s^2): the "g" of accelerometer units (CGPM 1901), the
/// gravity of the virtual subject and the default of the fusion methods and
/// the accelerometer calibration.
constexpr double kStandardGravity = 9.80665;

/// Pi (the value of M_PI) and one degree in radians.
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

} // namespace imu

#endif
