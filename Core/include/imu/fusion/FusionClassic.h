// SPDX-License-Identifier: BSD-3-Clause
// Two well-known baselines of orientation fusion, written from their papers,
// both giving sensor-to-earth quaternions in the project's East-North-Up
// earth frame (imu/fusion/Fusion.h):
//
// MADGWICK (S. Madgwick, "An efficient orientation filter for inertial and
// inertial/magnetic sensor arrays", report, University of Bristol, 2010).
// q' = 1/2 q (x) (0, w) - beta * grad/|grad|, integrated over the actual dt and
// normalised, where grad = J^T f is the gradient of 1/2 |f|^2 and f stacks
//   f_g = R(q)^T (0, 0, 1) - a/|a|                      (gravity, earth up)
//   f_b = R(q)^T (0, b_n, b_u) - m/|m|                   (9D only)
// (R(q) sensor-to-earth, so R^T d is the earth direction d seen in sensor
// axes). The report's earth frame puts the horizontal field on x (North-?-Up);
// here the reference field is (0, b_n, b_u) on y, so x is East: ENU. As in the
// report (its magnetic distortion compensation), b is re-estimated every step
// from the measured field in the earth frame h = q m q^-1:
// b_n = sqrt(h_x^2 + h_y^2), b_u = h_z. beta (rad/s) is the rate of the
// gradient correction (default 0.12, the best common value over the BROAD
// benchmark according to its authors).
//
// MAHONY (R. Mahony, T. Hamel, J.-M. Pflimlin, "Nonlinear complementary filters
// on the special orthogonal group", IEEE Trans. Automatic Control 53(5), 2008:
// the explicit complementary filter with bias correction, in quaternion form).
// With the measured directions v1 = a/|a| (and v2 = m/|m|) and the estimated
// ones v1^ = R^T (0, 0, 1) (and v2^ = R^T (0, b_n, b_u), b as for Madgwick):
//   w_mes = v1 x v1^ + P_up (v2 x v2^),   b' = -Ki w_mes,  |b_i| <= biasClip,
//   q' = 1/2 q (x) (0, w - b + Kp w_mes),
// Kp in rad/s, Ki in rad/s^2; b (the gyroscope-bias estimate) starts at 0.
// Two departures from the paper's filter, both against its divergence on real
// data (issue 13; BROAD trials 16 fast translation and 30 stationary magnet,
// where the filter with Kp 1, Ki 0.3 reached 63 and 107 deg RMSE):
// - the integral is clipped per axis to +-biasClip (anti-windup; default
//   2 deg/s, VQF's bound for a MEMS gyroscope's bias). The paper's b' = -Ki
//   w_mes integrates every persistent error, and on real data the persistent
//   errors are mostly not bias: seconds of 2-6 g linear acceleration, a
//   magnet. Unbounded, the "bias" reached 0.27 rad/s (15 deg/s) on trial 16
//   and 1.8 rad/s (104 deg/s) on trial 30, and the filter then integrated it as
//   if it were rotation;
// - the magnetometer term is projected onto the estimated vertical
//   (P_up x = (x . up^) up^, up^ = R^T (0, 0, 1)): the field corrects the
//   heading only. v2 x v2^ is perpendicular to both directions, not to the
//   vertical, so with the local dip (60-70 deg) a heading error or a disturbed
//   field also tilted the inclination against the accelerometer.
//
// Both: first sample (and after a gap longer than kRestartGap) from
// initialOrientation() unless an initial orientation is given; lost samples
// (NaN rows) give NaN rows and the state is held; the integration uses the
// sample's rate and the actual dt since the last usable sample; a sample whose
// accelerometer (magnetometer) is zero or degenerate gets no gravity (field)
// correction.
#ifndef imu_FusionClassic_h
#define imu_FusionClassic_h

#include "imu/fusion/Fusion.h"

#include <array>
#include <cmath>

namespace imu
{
namespace fusion
{

struct MadgwickParams
{
  double beta = 0.12; ///< rad/s
  /// Start orientation (w, x, y, z); NaN (the default): from the first sample.
  std::array<double, 4> initial = { NAN, NAN, NAN, NAN };
};

struct MahonyParams
{
  /// rad/s, proportional gain. The defaults (Kp 0.7, Ki 0.3) are the best
  /// over the 8 BROAD trials (Benchmarks/broad_loo.py; mean 9.35 deg, 10.41
  /// by leave-one-out) among the gains not worse than the former defaults
  /// (Kp 1, Ki 0.3) on the virtual subject, whose gyroscopes have a bias of
  /// 0.5 deg/s per axis (Benchmarks/fusion_virtual_subject.cpp: 9D 2.10 deg,
  /// 6D inclination 1.45 deg over 3 seeds x tasks A, B, C). The best on BROAD
  /// alone, Kp 0.7 Ki 0.003 (7.67 deg, 8.07 by leave-one-out), is 3.51 deg on
  /// the virtual subject: too little integral for its bias. The error loop
  /// e'' + Kp e' + Ki e = 0 has natural frequency sqrt(Ki) = 0.55 rad/s and
  /// damping Kp / (2 sqrt(Ki)) = 0.64.
  double kp = 0.7;
  double ki = 0.3; ///< rad/s^2, integral (gyroscope-bias) gain; 0 disables it
  /// rad/s, the largest gyroscope-bias estimate per axis (anti-windup of the
  /// integral term); default 2 deg/s. Must be > 0; infinity: unbounded (the paper).
  double biasClip = 2.0 * 3.14159265358979323846 / 180.0;
  /// Start orientation (w, x, y, z); NaN (the default): from the first sample.
  std::array<double, 4> initial = { NAN, NAN, NAN, NAN };
};

/// Madgwick's objective gradient grad = J^T f (4 values, order w, x, y, z) at q
/// for the unit measured directions a (and m, nullptr for 6D) with the ENU
/// reference field (0, bn, bu) (ignored for 6D). Exposed for its test.
void madgwickGradient(const Eigen::Quaterniond& q, const Eigen::Vector3d& a,
  const Eigen::Vector3d* m, double bn, double bu, double grad[4]);

/// Madgwick's filter on one sensor. Throws std::invalid_argument for bad samples
/// (validate) or beta < 0.
void runMadgwick(const Samples& s, const MadgwickParams& p, double* quatOut);

/// Mahony's filter on one sensor. Throws std::invalid_argument for bad samples
/// (validate) or a negative gain.
void runMahony(const Samples& s, const MahonyParams& p, double* quatOut);

/// The variables Madgwick's and Mahony's sample loop carries from one sample
/// to the next (and, in a stream, from one chunk to the next).
struct ClassicLoopState
{
  bool started = false; ///< a usable sample has been seen
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  double tPrev = 0.0; ///< time of the last usable sample
};

/**
 * Madgwick's filter fed chunk by chunk (a live stream): the state is carried,
 * so the chunks' outputs concatenated are identical (bit for bit) to
 * runMadgwick over the concatenated samples — both run the same loop.
 * The constructor throws std::invalid_argument for a bad beta; process()
 * throws it for bad samples (validateContinuation: time stamps must also
 * increase across chunks).
 */
class MadgwickStream
{
public:
  explicit MadgwickStream(const MadgwickParams& p = {});
  /// The next chunk.n samples; writes quatOut[4 chunk.n].
  void process(const Samples& chunk, double* quatOut);
  /// Samples processed so far.
  std::size_t samples() const { return this->Count; }
  const ClassicLoopState& state() const { return this->State; }

private:
  MadgwickParams P;
  ClassicLoopState State;
  double LastTime = NAN;
  std::size_t Count = 0;
};

/// Mahony's filter fed chunk by chunk; as MadgwickStream (identical to
/// runMahony over the concatenated samples), the bias estimate carried too.
class MahonyStream
{
public:
  explicit MahonyStream(const MahonyParams& p = {});
  void process(const Samples& chunk, double* quatOut);
  std::size_t samples() const { return this->Count; }
  const ClassicLoopState& state() const { return this->State; }
  /// Current gyroscope-bias estimate (rad/s, sensor axes).
  const Eigen::Vector3d& bias() const { return this->Bias; }

private:
  MahonyParams P;
  ClassicLoopState State;
  Eigen::Vector3d Bias = Eigen::Vector3d::Zero();
  double LastTime = NAN;
  std::size_t Count = 0;
};

} // namespace fusion
} // namespace imu

#endif
