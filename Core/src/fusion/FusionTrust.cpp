// SPDX-License-Identifier: BSD-3-Clause
// The thesis's Trust method (Hahn & Marr 2017, ch. III); the formulas and their
// derivation are in imu/fusion/FusionTrust.h.
#include "imu/fusion/FusionTrust.h"

#include <algorithm>
#include <stdexcept>

namespace imu
{
namespace fusion
{

double gyroTrustAxis(double rate, double fullScale)
{
  // t(w) = a w^2 + b w with a = -(3 + 2 sqrt 2) / (2 w_max^2), b = (2 + sqrt 2) / w_max:
  // t(0) = 0, t(w_max) = 1/2, maximum t((2 - sqrt 2) w_max) = 1 (derivation in the header).
  const double x = std::abs(rate) / fullScale;
  const double t = (2.0 + M_SQRT2) * x - 0.5 * (3.0 + 2.0 * M_SQRT2) * x * x;
  return std::clamp(t, 0.0, 1.0);
}

double gyroTrust(const double w[3], double fullScale)
{
  return (gyroTrustAxis(w[0], fullScale) + gyroTrustAxis(w[1], fullScale) +
           gyroTrustAxis(w[2], fullScale)) /
    3.0;
}

double accelTrust(double normInG)
{
  // (1 + |1 - |a||)^20 by repeated squaring: x^20 = ((x^2)^2 x)^2)^2.
  const double x = 1.0 + std::abs(1.0 - normInG);
  const double x2 = x * x;
  const double x5 = x2 * x2 * x;
  const double x10 = x5 * x5;
  return 1.0 - 1.0 / (x10 * x10);
}

namespace
{
/// sum_{i<10} c[i] x^i by Estrin's scheme (depth 4 instead of Horner's 9: the
/// slerp is on the loop-carried dependency chain of the filter).
inline double estrin10(const double c[10], double x)
{
  const double x2 = x * x, x4 = x2 * x2, x8 = x4 * x4;
  const double q0 = (c[0] + c[1] * x) + (c[2] + c[3] * x) * x2;
  const double q1 = (c[4] + c[5] * x) + (c[6] + c[7] * x) * x2;
  return (q0 + q1 * x4) + (c[8] + c[9] * x) * x8;
}
} // namespace

Eigen::Quaterniond slerpShortArc(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t)
{
  // Hand-written (no library offers it): slerp without transcendental calls for
  // short arcs. With b' = +-b on a's side, h = |a - b'|^2 / 2 = 1 - cos(th) is
  // exact for tiny arcs (no cancellation in 1 - d), x = sin^2(th) = h (2 - h), and
  //   r = (sin((1-t) th) a + sin(t th) b') / sin(th) = (C - cos(th) S) a + S b',
  //   S = sin(t asin s) / s = t 2F1((1+t)/2, (1-t)/2; 3/2; x) = t sum_n T_n x^n,
  //       T_0 = 1, T_{n+1} = T_n ((2n+1)^2 - t^2) / ((2n+2)(2n+3)),
  //   C = cos(t asin s)     =   2F1(t/2, -t/2; 1/2; x)       = sum_n U_n x^n,
  //       U_0 = 1, U_{n+1} = U_n ((2n)^2 - t^2) / ((2n+1)(2n+2))
  // (s = sin th). The coefficients depend on t only, so they are computed off
  // the filter's dependency chain; no sqrt, no division, no branch for a
  // vanishing arc. For x < 0.04 the terms beyond n = 9 are below 1e-16.
  const double hp = 0.5 * (a.coeffs() - b.coeffs()).squaredNorm();
  const double hm = 0.5 * (a.coeffs() + b.coeffs()).squaredNorm();
  const bool same = hp <= hm; // a . b >= 0
  const double h = same ? hp : hm;
  const double x = h * (2.0 - h);
  if (!(x < 0.04))
  {
    return slerpShortest(a, b, t);
  }
  const double t2 = t * t;
  double T[10], U[10];
  T[0] = 1.0;
  U[0] = 1.0;
  // 1 / ((2n+2)(2n+3)) and 1 / ((2n+1)(2n+2)) as constants: no division per sample.
  static constexpr double kT[9] = { 1.0 / 6.0, 1.0 / 20.0, 1.0 / 42.0, 1.0 / 72.0, 1.0 / 110.0,
    1.0 / 156.0, 1.0 / 210.0, 1.0 / 272.0, 1.0 / 342.0 };
  static constexpr double kU[9] = { 1.0 / 2.0, 1.0 / 12.0, 1.0 / 30.0, 1.0 / 56.0, 1.0 / 90.0,
    1.0 / 132.0, 1.0 / 182.0, 1.0 / 240.0, 1.0 / 306.0 };
  for (int n = 0; n < 9; ++n)
  {
    const double m = 2.0 * n;
    T[n + 1] = T[n] * (((m + 1.0) * (m + 1.0) - t2) * kT[n]);
    U[n + 1] = U[n] * ((m * m - t2) * kU[n]);
  }
  const double wb = t * estrin10(T, x); // sin(t th) / sin(th)
  const double wa = estrin10(U, x) - (1.0 - h) * wb;
  const double sb = same ? wb : -wb;
  Eigen::Quaterniond r;
  r.coeffs() = wa * a.coeffs() + sb * b.coeffs();
  // r is unit to rounding for unit a, b: one Newton step of 1/sqrt(|r|^2) about 1
  // (error O((|r|^2 - 1)^2)) instead of a sqrt and a division.
  r.coeffs() *= 1.5 - 0.5 * r.coeffs().squaredNorm();
  return r;
}

namespace
{
void checkTrust(const TrustParams& p)
{
  if (!(p.gyroFullScale > 0.0) || !std::isfinite(p.gyroFullScale))
  {
    throw std::invalid_argument("Trust: the gyroscope full-scale rate must be positive");
  }
  if (!(p.gravity > 0.0) || !std::isfinite(p.gravity))
  {
    throw std::invalid_argument("Trust: gravity must be positive");
  }
}

/// The Trust loop over already validated samples, continuing `state` (the batch
/// run is one chunk from a fresh state; a stream runs its chunks through the
/// same loop). The state is worked on as locals and stored back at the end.
void trustChunk(const Samples& s, const TrustParams& p, TrustLoopState& state, double* quatOut)
{
  // Constants of the loop (the formulas of gyroTrustAxis and accelTrust, with
  // the divisions by the full scale and by g turned into multiplications).
  const double invG = 1.0 / p.gravity;
  const double invFs = 1.0 / p.gyroFullScale;
  bool started = state.started;
  Eigen::Quaterniond q = state.q;
  Eigen::Vector3d wPrev = state.wPrev;
  double tPrev = state.tPrev;
  for (std::size_t k = 0; k < s.n; ++k)
  {
    double* out = quatOut + 4 * k;
    // Usable row without nine branches: x - x is 0 for finite x and NaN for
    // Inf/NaN, so the sum is 0 exactly when every value is finite (the time
    // stamps were checked by validate).
    const double* gk = s.gyr + 3 * k;
    const double* ak = s.acc + 3 * k;
    double z = (gk[0] - gk[0]) + (gk[1] - gk[1]) + (gk[2] - gk[2]) + (ak[0] - ak[0]) +
      (ak[1] - ak[1]) + (ak[2] - ak[2]);
    if (s.mag)
    {
      const double* mk = s.mag + 3 * k;
      z += (mk[0] - mk[0]) + (mk[1] - mk[1]) + (mk[2] - mk[2]);
    }
    if (!(z == 0.0))
    {
      storeNaN(out);
      continue;
    }
    const Eigen::Map<const Eigen::Vector3d> w(gk);
    const Eigen::Map<const Eigen::Vector3d> a(ak);
    Eigen::Vector3d m;
    if (s.mag)
    {
      m = Eigen::Map<const Eigen::Vector3d>(s.mag + 3 * k);
    }
    const double dt = s.time[k] - tPrev;
    Eigen::Quaterniond next;
    if (!started || dt > kRestartGap)
    {
      // First sample (or after a long gap): B alone.
      next = initialOrientation(a, s.mag ? &m : nullptr, q);
    }
    else
    {
      // A: trapezoidal strapdown step. Not normalised here: q and the series
      // exponential are unit to rounding, and the slerp below normalises.
      const Eigen::Quaterniond A = q * quatFromRotationVector((0.5 * dt) * (wPrev + w));
      // B: orientationFromAccMag (imu/fusion/Fusion.h) inlined, sharing |a| with the
      // accelerometer trust.
      const double an2 = a.squaredNorm();
      const double an = std::sqrt(an2);
      Eigen::Quaterniond B;
      bool haveB = false;
      if (s.mag && an2 > 0.0)
      {
        const Eigen::Vector3d up = a * (1.0 / an);
        const Eigen::Vector3d e = m.cross(up);
        const double en2 = e.squaredNorm();
        if (en2 > 1e-18 * m.squaredNorm()) // else: field (nearly) parallel to gravity, no heading
        {
          const Eigen::Vector3d east = e * (1.0 / std::sqrt(en2));
          Eigen::Matrix3d R;
          R.row(0) = east;
          R.row(1) = up.cross(east);
          R.row(2) = up;
          B = Eigen::Quaterniond(R);
          haveB = true;
        }
      }
      if (!haveB)
      {
        B = tiltCorrected(
          A, a); // 6D (or a degenerate field): tilt from the accelerometer, heading of A
      }
      double trust = 1.0;
      if (an2 > 0.0)
      {
        // Mean gyroscope trust: each axis clamp(b x - a x^2, 0, 1), x = |w_i| / w_max.
        const double x0 = std::abs(w.x()) * invFs, x1 = std::abs(w.y()) * invFs,
                     x2 = std::abs(w.z()) * invFs;
        const double tg =
          std::clamp(x0 * (2.0 + M_SQRT2) - x0 * x0 * (0.5 * (3.0 + 2.0 * M_SQRT2)), 0.0, 1.0) +
          std::clamp(x1 * (2.0 + M_SQRT2) - x1 * x1 * (0.5 * (3.0 + 2.0 * M_SQRT2)), 0.0, 1.0) +
          std::clamp(x2 * (2.0 + M_SQRT2) - x2 * x2 * (0.5 * (3.0 + 2.0 * M_SQRT2)), 0.0, 1.0);
        trust = 0.5 * (tg * (1.0 / 3.0) + accelTrust(an * invG));
      }
      next = slerpShortArc(B, A, trust);
    }
    // Keep the sign continuous (q and -q are the same rotation), without a branch.
    next.coeffs() *= std::copysign(1.0, next.dot(q));
    q = next;
    storeQuat(q, out);
    wPrev = w;
    tPrev = s.time[k];
    started = true;
  }
  state.started = started;
  state.q = q;
  state.wPrev = wPrev;
  state.tPrev = tPrev;
}
} // namespace

void runTrust(const Samples& s, const TrustParams& p, double* quatOut)
{
  validate(s);
  checkTrust(p);
  TrustLoopState state;
  trustChunk(s, p, state, quatOut);
}

TrustStream::TrustStream(const TrustParams& p)
  : P(p)
{
  checkTrust(this->P);
}

void TrustStream::process(const Samples& chunk, double* quatOut)
{
  validateContinuation(chunk, this->LastTime, this->Count);
  trustChunk(chunk, this->P, this->State, quatOut);
  this->Count += chunk.n;
  if (chunk.n > 0)
  {
    this->LastTime = chunk.time[chunk.n - 1];
  }
}

} // namespace fusion
} // namespace imu
