// SPDX-License-Identifier: BSD-3-Clause
// Orientation fusion: the common interface of every method (Trust, Madgwick,
// Mahony, VQF online and offline).
//
// Every method takes one sensor's samples (gyroscope, accelerometer, optional
// magnetometer, actual time stamps) and writes one unit quaternion per sample,
// scalar first (w, x, y, z), rotating sensor coordinates into earth coordinates
// (v_earth = q * v_sensor * q^-1).
#ifndef imu_Fusion_h
#define imu_Fusion_h

#include <cstddef>

namespace imu
{
namespace fusion
{

/// Input of one sensor: n samples, row-major 3-vectors in sensor axes. NaN in a row = lost sample.
struct Samples
{
  std::size_t n = 0;
  const double* time = nullptr; ///< s, n values, increasing (non-uniform allowed: use the actual dt)
  const double* gyr = nullptr;  ///< rad/s, 3n
  const double* acc = nullptr;  ///< m/s^2, 3n (specific force: reads +g upward at rest)
  const double* mag = nullptr;  ///< any unit, 3n, or nullptr for 6D (no magnetometer)
};

/// Output: quatOut[4n], w,x,y,z, unit, sensor-to-earth. Earth frame: East-North-Up when mag is given;
/// without mag z up and heading arbitrary (the initial heading of the sensor is 0).
/// A NaN input row gives a NaN output row; the estimate holds through the gap and recovers after it.
enum class Method
{
  Trust,
  Madgwick,
  Mahony,
  VQF,
  VQFOffline
};

/// Short stable name of a method ("Trust", "Madgwick", "Mahony", "VQF", "VQFOffline").
const char* methodName(Method);

} // namespace fusion
} // namespace imu

#endif
