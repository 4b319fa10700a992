// SPDX-License-Identifier: BSD-3-Clause
// The thesis's orientation algorithm (Hahn & Marr 2017, ch. III): the "Trust"
// method.
//
// Per sample k (time stamps t, actual dt = t_k - t_{k-1}):
//   A  = q_{k-1} (x) exp((w_{k-1} + w_k)/2 * dt)   the previous estimate turned by
//        the gyroscope rate integrated with the trapezoidal rule over the step;
//   B  = the orientation from this sample's accelerometer and magnetometer
//        alone (orientationFromAccMag in imu/fusion/Fusion.h: up = a/|a|,
//        east = normalize(m x up), north = up x east); drift-free. Without a
//        magnetometer B is A tilt-corrected by the accelerometer (A's heading);
//   tg = mean over the three axes of the gyroscope trust gyroTrustAxis(|w_i|);
//   ta = accelTrust(|a_k| / g), the thesis's equation (1);
//   t  = (tg + ta) / 2;  q_k = slerp(B, A, t): B at t = 0, A at t = 1.
// The first sample (and the first after a gap longer than kRestartGap) is B.
//
// Gyroscope trust. The thesis asks for a quadratic in the rate magnitude that
// is 0 at 0 (noise dominates slow readings), has maximum 1, and is 0.5 at the
// sensor's full-scale rate w_max (readings near saturation are suspect but
// not useless). With t(w) = a w^2 + b w (t(0) = 0) and the maximum 1 at w*,
// t(w) = 1 - (1 - w/w*)^2; t(w_max) = 1/2 gives (1 - w_max/w*)^2 = 1/2, and
// the root with the maximum inside the range (w* < w_max) is
//   w* = w_max / (1 + 1/sqrt(2)) = (2 - sqrt(2)) w_max  (about 0.586 w_max),
//   b = 2/w* = (2 + sqrt(2)) / w_max,  a = -1/w*^2 = -(3 + 2 sqrt(2)) / (2 w_max^2).
// The parabola is clamped to [0, 1] (it would turn negative above 2 w*).
//
// Accelerometer trust, equation (1): 1 - 1/(1 + |1 - |a|/g|)^20 with |a| in
// units of g: 0 when the accelerometer reads exactly gravity (trust B), close
// to 1 as soon as the magnitude departs from 1 g (trust A). |a| = 0 gives
// 1 - 2^-20, and B is then undefined anyway (A is used).
//
// Interpolation. The thesis turns the segment vector from B towards A by the
// fraction t of the differences of its spherical angles (azimuth theta,
// elevation phi). Here the whole orientation is interpolated by slerp from B to
// A. For the segment direction v the two agree at t = 0 and t = 1 and, in
// between, to first order in the angle g between A and B: both move v from
// v_B by t (v_A - v_B) + O(g^2); they coincide exactly when B -> A is a pure
// swing in a meridian plane (equal azimuths). The test measures the remaining
// second-order difference (tests/test_FusionTrust.cpp, SlerpVsSphericalAngles),
// far below the change between neighbouring samples. Unlike the angle
// interpolation, slerp also carries the rotation about the segment
// axis (which spherical angles of one vector cannot express) and has no
// singularity at the poles or at the azimuth wrap-around.
#ifndef imu_FusionTrust_h
#define imu_FusionTrust_h

#include "imu/fusion/Fusion.h"

#include <cmath>

namespace imu
{
namespace fusion
{

struct TrustParams
{
  /// Full-scale rate of the gyroscope, rad/s (default 2000 deg/s).
  double gyroFullScale = 2000.0 * M_PI / 180.0;
  /// Gravity for the accelerometer trust, m/s^2.
  double gravity = kGravity;
};

/// Gyroscope trust of one axis: clamp(a w^2 + b w, 0, 1) with w = |rate| and
/// the coefficients above (0 at 0, 1 at (2 - sqrt 2) fullScale, 0.5 at fullScale).
double gyroTrustAxis(double rate, double fullScale);

/// Mean of gyroTrustAxis over the three axes of w (rad/s).
double gyroTrust(const double w[3], double fullScale);

/// Equation (1): 1 - 1/(1 + |1 - normInG|)^20, normInG = |a| / g.
double accelTrust(double normInG);

/// slerp from a to b by t (a at t = 0, b at t = 1) along the shorter arc, for
/// unit a, b and t in [0, 1]: the same result as slerpShortest to rounding, but
/// without atan2/sin/cos when the arc is short (half-angle below about 11.5 deg,
/// i.e. A and B less than 23 deg apart, the common case of the Trust method):
/// then sin(t th)/sin(th) and cos(t th) are the hypergeometric series of
/// sin(t asin s)/s and cos(t asin s) in s^2 = sin^2(th), truncated where the
/// rest is below 1e-16 (no sqrt, no division, no branch for a vanishing arc;
/// the derivation is in FusionTrust.cpp). Longer arcs fall back to
/// slerpShortest. Tested against Eigen's slerp (tests/test_FusionTrustFast.cpp).
Eigen::Quaterniond slerpShortArc(
  const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t);

/// The Trust method on one sensor: quatOut[4n] (see imu/fusion/Fusion.h for the
/// conventions, gaps and the 6D case). Throws std::invalid_argument for bad
/// samples (validate) or a non-positive full-scale rate or gravity.
void runTrust(const Samples& s, const TrustParams& p, double* quatOut);

/// The variables the Trust loop carries from one sample to the next (and, in
/// a stream, from one chunk to the next).
struct TrustLoopState
{
  bool started = false; ///< a usable sample has been seen
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d wPrev = Eigen::Vector3d::Zero(); ///< rate of the last usable sample
  double tPrev = 0.0;                              ///< its time
};

/**
 * The Trust method fed chunk by chunk (a live stream): the chunks' outputs
 * concatenated are identical (bit for bit) to runTrust over the concatenated
 * samples, both running the same loop. The constructor throws
 * std::invalid_argument for bad parameters, process() for bad samples
 * (validateContinuation: time stamps must also increase across chunks).
 */
class TrustStream
{
public:
  explicit TrustStream(const TrustParams& p = {});
  /// The next chunk.n samples; writes quatOut[4 chunk.n].
  void process(const Samples& chunk, double* quatOut);
  /// Samples processed so far.
  std::size_t samples() const { return this->Count; }
  const TrustLoopState& state() const { return this->State; }

private:
  TrustParams P;
  TrustLoopState State;
  double LastTime = NAN;
  std::size_t Count = 0;
};

} // namespace fusion
} // namespace imu

#endif
