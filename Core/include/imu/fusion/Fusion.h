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

#include "imu/base/Constants.h"
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

namespace imu
{
namespace fusion
{

/// Input of one sensor: n samples, row-major 3-vectors in sensor axes. NaN in a row = lost sample.
struct Samples
{
  std::size_t n = 0;
  const double* time =
    nullptr;                   ///< s, n values, increasing (non-uniform allowed: use the actual dt)
  const double* gyr = nullptr; ///< rad/s, 3n
  const double* acc = nullptr; ///< m/s^2, 3n (specific force: reads +g upward at rest)
  const double* mag = nullptr; ///< any unit, 3n, or nullptr for 6D (no magnetometer)
};

/// Output: quatOut[4n], w,x,y,z, unit, sensor-to-earth. Earth frame: East-North-Up when mag is
/// given; without mag z up and heading arbitrary (the initial heading of the sensor is 0). A NaN
/// input row gives a NaN output row; the estimate holds through the gap and recovers after it.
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

// ---------------------------------------------------------------------------
// Shared by the methods (defined here or in Fusion.cpp).

/// Method from its methodName() spelling (case-insensitive); false if unknown.
bool parseMethod(const std::string& name, Method& method);

/// Standard gravity, m/s^2 (the unit "g" of the accelerometer trust).
constexpr double kGravity = kStandardGravity; ///< imu/base/Constants.h

/// A gap (time between two usable samples) longer than this, in seconds,
/// restarts the estimate as at the first sample: integrating the gyroscope over
/// it would be a guess. Shorter gaps are bridged with the actual dt.
constexpr double kRestartGap = 0.5;

/// Throws std::invalid_argument naming the problem: null time/gyr/acc with
/// n > 0, a non-finite time stamp or time stamps that do not increase.
void validate(const Samples& s);

/// validate() for one chunk of a stream: also requires the chunk's first time
/// stamp to come after `lastTime` (the last time stamp of the previous chunk;
/// NaN before the first chunk). `offset` (samples before this chunk) makes the
/// messages name the sample's index in the whole stream.
void validateContinuation(const Samples& chunk, double lastTime, std::size_t offset);

/// True when row k is usable: its time, gyr, acc (and mag when given) are
/// all finite. Any NaN/Inf makes the row a lost sample.
inline bool sampleUsable(const Samples& s, std::size_t k)
{
  const double* g = s.gyr + 3 * k;
  const double* a = s.acc + 3 * k;
  bool ok = std::isfinite(s.time[k]) && std::isfinite(g[0]) && std::isfinite(g[1]) &&
    std::isfinite(g[2]) && std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
  if (ok && s.mag)
  {
    const double* m = s.mag + 3 * k;
    ok = std::isfinite(m[0]) && std::isfinite(m[1]) && std::isfinite(m[2]);
  }
  return ok;
}

struct TrustParams;    // imu/fusion/FusionTrust.h
struct MadgwickParams; // imu/fusion/FusionClassic.h
struct MahonyParams;   // imu/fusion/FusionClassic.h
struct VQFParams;      // imu/fusion/FusionVQF.h

/// Parameters of every method for run(); a null pointer takes that method's defaults.
struct MethodParams
{
  const TrustParams* trust = nullptr;
  const MadgwickParams* madgwick = nullptr;
  const MahonyParams* mahony = nullptr;
  const VQFParams* vqf = nullptr;
};

/// Runs one method on one sensor (validate() first; throws what it throws).
void run(Method method, const Samples& s, const MethodParams& params, double* quatOut);

/// Writes q (w, x, y, z) into out[0..3].
inline void storeQuat(const Eigen::Quaterniond& q, double* out)
{
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

/// Writes NaN into out[0..3] (a lost sample).
inline void storeNaN(double* out)
{
  out[0] = out[1] = out[2] = out[3] = std::nan("");
}

/// Sensor-to-earth orientation from one accelerometer and one magnetometer
/// sample alone, earth East-North-Up: up = a/|a|, east = normalize(m x up),
/// north = up x east; the rows of the rotation matrix are east, north, up in
/// sensor axes. Returns false (q untouched) when |a| = 0 or m is parallel to a.
inline bool orientationFromAccMag(
  const Eigen::Vector3d& acc, const Eigen::Vector3d& mag, Eigen::Quaterniond& q)
{
  const double an2 = acc.squaredNorm();
  const double mn2 = mag.squaredNorm();
  if (!(an2 > 0.0) || !(mn2 > 0.0))
  {
    return false;
  }
  const Eigen::Vector3d up = acc * (1.0 / std::sqrt(an2));
  const Eigen::Vector3d e = mag.cross(up);
  const double en2 = e.squaredNorm();
  // Field (nearly) parallel to gravity: no heading information.
  if (!(en2 > 1e-18 * mn2))
  {
    return false;
  }
  const Eigen::Vector3d east = e * (1.0 / std::sqrt(en2));
  const Eigen::Vector3d north = up.cross(east);
  Eigen::Matrix3d R; // sensor-to-earth: rows are the earth axes in sensor coordinates
  R.row(0) = east;
  R.row(1) = north;
  R.row(2) = up;
  q = Eigen::Quaterniond(R); // Eigen's branch on the largest diagonal term (Shepperd): unit
  return true;
}

/// The orientation closest to q whose up axis agrees with the accelerometer:
/// q rotated in the earth frame by the shortest rotation that takes the
/// measured up direction (q a q^-1 / |a|) onto earth z. That rotation is about
/// a horizontal axis, so q's heading is kept (tilt correction only). Returns q
/// when |a| = 0.
Eigen::Quaterniond tiltCorrected(const Eigen::Quaterniond& q, const Eigen::Vector3d& acc);

/// The first estimate of a trial (or after a gap longer than kRestartGap):
/// 9D orientationFromAccMag; 6D (or degenerate magnetometer) tiltCorrected(previous, acc),
/// with previous = identity at the start (initial heading 0).
Eigen::Quaterniond initialOrientation(const Eigen::Vector3d& acc, const Eigen::Vector3d* mag,
  const Eigen::Quaterniond& previous = Eigen::Quaterniond::Identity());

/// exp of a pure quaternion: the unit quaternion rotating by |phi| about phi
/// (phi a rotation vector, rad). For |phi| < 0.1 rad (every step below
/// 10 rad/s at 100 Hz) the Taylor series of cos(a/2) and sin(a/2)/a to a^6,
/// whose remainder is below 1e-16 there: no sqrt or trigonometric call.
inline Eigen::Quaterniond quatFromRotationVector(const Eigen::Vector3d& phi)
{
  const double a2 = phi.squaredNorm();
  double c, s; // cos(|phi|/2), sin(|phi|/2)/|phi|
  if (a2 < 1e-2)
  {
    c = 1.0 - a2 * (1.0 / 8.0 - a2 * (1.0 / 384.0 - a2 * (1.0 / 46080.0)));
    s = 0.5 - a2 * (1.0 / 48.0 - a2 * (1.0 / 3840.0 - a2 * (1.0 / 645120.0)));
  }
  else
  {
    const double a = std::sqrt(a2);
    c = std::cos(0.5 * a);
    s = std::sin(0.5 * a) / a;
  }
  return Eigen::Quaterniond(c, s * phi.x(), s * phi.y(), s * phi.z());
}

/// Strapdown step with the trapezoidal rule: q rotated (in sensor axes, right
/// multiplication) by the rotation vector (w0 + w1) / 2 * dt, w0 and w1 the
/// rates (rad/s, sensor axes) at the start and the end of the step. Normalised.
inline Eigen::Quaterniond integrateTrapezoid(
  const Eigen::Quaterniond& q, const Eigen::Vector3d& w0, const Eigen::Vector3d& w1, double dt)
{
  return (q * quatFromRotationVector(0.5 * dt * (w0 + w1))).normalized();
}

/// Spherical linear interpolation along the shorter arc: a at t = 0, b at t = 1.
/// r = (sin((1-t) th) a + sin(t th) b) / sin(th), cos(th) = |a . b|, with
/// sin(th) = sqrt(1 - cos^2), th = atan2(sin, cos) and
/// sin((1-t) th) = sin(th) cos(t th) - cos(th) sin(t th): one atan2 and one
/// sin/cos pair per call.
inline Eigen::Quaterniond slerpShortest(
  const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t)
{
  double d = a.dot(b);
  Eigen::Vector4d bc = b.coeffs();
  if (d < 0.0)
  {
    d = -d;
    bc = -bc;
  }
  double wa, wb;
  const double sn2 = 1.0 - d * d;
  if (sn2 < 1e-20)
  {
    wa = 1.0 - t; // the arc is too short for the ratio of sines: linear, then normalised
    wb = t;
  }
  else
  {
    const double sn = std::sqrt(sn2);
    const double th = std::atan2(sn, d);
    const double st = std::sin(t * th), ct = std::cos(t * th);
    wa = (sn * ct - d * st) / sn;
    wb = st / sn;
  }
  Eigen::Quaterniond r;
  r.coeffs() = wa * a.coeffs() + wb * bc;
  return r.normalized();
}

/// Angle (rad, in [0, pi]) of the rotation between two orientations
/// (2 atan2(|vec(a^-1 b)|, |w(a^-1 b)|): accurate for tiny angles too).
inline double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b)
{
  const Eigen::Quaterniond d = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

} // namespace fusion
} // namespace imu

#endif
