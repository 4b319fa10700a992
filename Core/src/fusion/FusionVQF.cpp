// SPDX-License-Identifier: BSD-3-Clause
// The online VQF-type filter (see imu/fusion/FusionVQF.h for the algorithm).
// Hand-written because no packaged library here provides it; the inner loop
// uses plain arrays and fixed-size Eigen matrices only (no allocation).
#include "imu/fusion/FusionVQF.h"

#include "FusionVQFDetail.h"

#include <Eigen/Core>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace imu
{
namespace fusion
{
using namespace vqfdetail;

void VQFState::Lp2::design(double step, double timeConstant)
{
  // 2nd-order Butterworth low-pass by the bilinear transform with the cutoff
  // pre-warped: fc = sqrt(2) / (2 pi tau) (so a step response settles like a
  // first-order filter with time constant tau), K = tan(pi fc dt).
  this->dt = step;
  this->tau = timeConstant;
  const double fc = std::sqrt(2.0) / (2.0 * M_PI * timeConstant);
  const double k = std::tan(M_PI * std::min(fc * step, 0.499));
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
  this->b0 = k * k * norm;
  this->b1 = 2.0 * this->b0;
  this->b2 = this->b0;
  this->a1 = 2.0 * (k * k - 1.0) * norm;
  this->a2 = (1.0 - std::sqrt(2.0) * k + k * k) * norm;
}

namespace
{
// Transposed direct form II, one channel.
inline double lpStep(const double* c, double s[2], double x)
{
  // c = {b0, b1, b2, a1, a2}
  const double y = c[0] * x + s[0];
  s[0] = c[1] * x - c[3] * y + s[1];
  s[1] = c[2] * x - c[4] * y;
  return y;
}
// Coefficients that depend on the step are cached for the step they were
// computed for and reused while dt stays within this relative distance of it:
// timestamps t_k = k / fs give steps that differ in the last bits only, and
// recomputing tan/exp for them each sample would change nothing but the
// rounding. A uniform step gives exactly the coefficients of that step.
constexpr double kStepTol = 1e-9;
inline bool sameStep(double dt, double cached)
{
  return std::abs(dt - cached) <= kStepTol * cached;
}

// Hand-written series (no library offers them fused like this):
// sin(x)/x and cos(x) for |x| <= kSeriesX by their Taylor polynomials in x^2
// up to x^12 / x^14; the first omitted terms are below 1e-20 relative, far
// under one ulp, so these equal std::sin(x)/x and std::cos(x) to rounding.
constexpr double kSeriesX = 0.25;
inline void sincHalf(double x2, double& sinc, double& cosx)
{
  sinc = 1.0 +
    x2 *
      (-1.0 / 6 +
        x2 *
          (1.0 / 120 +
            x2 *
              (-1.0 / 5040 +
                x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 + x2 * (1.0 / 6227020800.0))))));
  cosx = 1.0 +
    x2 *
      (-1.0 / 2 +
        x2 *
          (1.0 / 24 +
            x2 *
              (-1.0 / 720 +
                x2 *
                  (1.0 / 40320 +
                    x2 *
                      (-1.0 / 3628800 + x2 * (1.0 / 479001600.0 + x2 * (-1.0 / 87178291200.0)))))));
}
// atan(r)/r for |r| <= kAtanR by its series up to r^12 (first omitted term
// r^14/15 < 1e-19 relative); equals std::atan(r)/r to rounding.
constexpr double kAtanR = 0.05;
inline double atanOverR(double r2)
{
  return 1.0 +
    r2 *
    (-1.0 / 3 +
      r2 * (1.0 / 5 + r2 * (-1.0 / 7 + r2 * (1.0 / 9 + r2 * (-1.0 / 11 + r2 * (1.0 / 13))))));
}

// State of a section that has settled at input x (unit DC gain).
inline void lpSteady(const double* c, double s[2], double x)
{
  s[1] = (c[2] - c[4]) * x;
  s[0] = (c[1] - c[3]) * x + s[1];
}
} // namespace

VQFStream::VQFStream(const VQFParams& params)
  : P(params)
{
  if (!(params.tauAcc > 0) || !(params.tauMag > 0) || !(params.restFilterTau > 0) ||
    !(params.magCurrentTau > 0) || !(params.magRefTau > 0) || !(params.biasForgettingTime > 0) ||
    !(params.biasSigmaMotion > 0) || !(params.biasSigmaRest > 0) || !(params.biasSigmaInit > 0) ||
    !(params.magRejectionFactor >= 1))
  {
    throw std::invalid_argument(
      "VQFParams: time constants, sigmas and the rejection factor must be positive "
      "(the rejection factor at least 1)");
  }
  const double s0 = params.biasSigmaInit * kDeg;
  for (int i = 0; i < 3; ++i)
  {
    this->S.Pb[i][i] = s0 * s0;
  }
}

void VQFStream::setBias(const double b[3], double sigma)
{
  for (int i = 0; i < 3; ++i)
  {
    this->S.B[i] = b[i];
    for (int j = 0; j < 3; ++j)
    {
      this->S.Pb[i][j] = i == j ? sigma * sigma : 0.0;
    }
  }
}

void VQFStream::quaternion(double q[4]) const
{
  double q6[4];
  this->quaternion6D(q6);
  const double qz[4] = { std::cos(0.5 * this->S.Delta), 0.0, 0.0, std::sin(0.5 * this->S.Delta) };
  qmul(qz, q6, q);
}

void VQFStream::quaternion6D(double q[4]) const
{
  qmul(this->S.QAcc, this->S.QGyr, q);
}

void VQFStream::bias(double b[3]) const
{
  b[0] = this->S.B[0];
  b[1] = this->S.B[1];
  b[2] = this->S.B[2];
}

double VQFStream::biasSigma() const
{
  return std::sqrt(std::max({ this->S.Pb[0][0], this->S.Pb[1][1], this->S.Pb[2][2] }));
}

void VQFStream::biasVariance(double v[3]) const
{
  v[0] = this->S.Pb[0][0];
  v[1] = this->S.Pb[1][1];
  v[2] = this->S.Pb[2][2];
}

void VQFStream::update(double dt, const double gyr[3], const double acc[3], const double* mag)
{
  if (!(dt > 0.0) || !std::isfinite(dt) || !finite3(gyr) || !finite3(acc))
  {
    this->S.LastValid = false;
    return;
  }
  this->S.LastValid = true;
  const bool first = !this->S.Initialized;
  this->S.Initialized = true;
  this->S.Elapsed += dt;
  this->gyroscopeStep(dt, gyr);
  const Inclination inc = this->accelerometerStep(dt, acc, first);
  const double lowPassedGyr2 = this->restStep(dt, gyr, acc);
  this->biasStep(dt, inc, first);
  if (mag && finite3(mag))
  {
    this->magnetometerStep(dt, mag, lowPassedGyr2);
  }
  this->S.LastDt = dt;
}

// 1. strapdown integration of the bias-corrected rate over the step
void VQFStream::gyroscopeStep(double dt, const double gyr[3])
{
  const double w[3] = { gyr[0] - this->S.B[0], gyr[1] - this->S.B[1], gyr[2] - this->S.B[2] };
  const double rate2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  // half the rotation angle over the step, squared
  const double x2 = 0.25 * rate2 * dt * dt;
  if (x2 > 0.0)
  {
    double s, c;
    if (x2 <= kSeriesX * kSeriesX)
    {
      // s = sin(x) / rate = (sin(x) / x) dt / 2
      double sinc;
      sincHalf(x2, sinc, c);
      s = sinc * 0.5 * dt;
    }
    else
    {
      const double rate = std::sqrt(rate2);
      s = std::sin(0.5 * rate * dt) / rate;
      c = std::cos(0.5 * rate * dt);
    }
    const double dq[4] = { c, s * w[0], s * w[1], s * w[2] };
    double qn[4];
    qmul(this->S.QGyr, dq, qn);
    qnormalize(qn);
    std::copy(qn, qn + 4, this->S.QGyr);
  }
}

// 2. inclination correction from the accelerometer low-passed in I
VQFStream::Inclination VQFStream::accelerometerStep(double dt, const double acc[3], bool first)
{
  const VQFParams& p = this->P;
  if (!sameStep(dt, this->S.AccCoef.dt))
  {
    this->S.AccCoef.design(dt, p.tauAcc);
    this->S.RestCoef.design(dt, p.restFilterTau);
  }
  const double ca[5] = { this->S.AccCoef.b0, this->S.AccCoef.b1, this->S.AccCoef.b2,
    this->S.AccCoef.a1, this->S.AccCoef.a2 };
  double accI[3];
  qrotate(this->S.QGyr, acc, accI);
  // The 6D orientation before correction gives the rows of R that enter the
  // motion bias measurement (low-passed like the accelerometer).
  double q6[4];
  qmul(this->S.QAcc, this->S.QGyr, q6);
  double rrows[6];
  rotationRows01(q6, rrows);
  double rb[2];
  for (int r = 0; r < 2; ++r)
  {
    rb[r] = rrows[3 * r] * this->S.B[0] + rrows[3 * r + 1] * this->S.B[1] +
      rrows[3 * r + 2] * this->S.B[2];
  }
  Inclination inc;
  double* const rLp = inc.rLp;
  double* const rbLp = inc.rbLp;
  double accLp[3];
  if (!this->S.AccFiltering)
  {
    // running mean over the first tauAcc seconds, then the filter starts
    // from the settled state of that mean
    this->S.AccInitN += 1.0;
    const double f = 1.0 / this->S.AccInitN;
    for (int c = 0; c < 3; ++c)
    {
      this->S.AccMean[c] += f * (accI[c] - this->S.AccMean[c]);
      accLp[c] = this->S.AccMean[c];
    }
    for (int c = 0; c < 6; ++c)
    {
      this->S.RMean[c] += f * (rrows[c] - this->S.RMean[c]);
      rLp[c] = this->S.RMean[c];
    }
    for (int c = 0; c < 2; ++c)
    {
      this->S.RbMean[c] += f * (rb[c] - this->S.RbMean[c]);
      rbLp[c] = this->S.RbMean[c];
    }
    if (this->S.Elapsed >= p.tauAcc)
    {
      this->S.AccFiltering = true;
      for (int c = 0; c < 3; ++c)
      {
        lpSteady(ca, this->S.AccState[c], this->S.AccMean[c]);
      }
      for (int c = 0; c < 6; ++c)
      {
        lpSteady(ca, this->S.RState[c], this->S.RMean[c]);
      }
      for (int c = 0; c < 2; ++c)
      {
        lpSteady(ca, this->S.RbState[c], this->S.RbMean[c]);
      }
    }
  }
  else
  {
    for (int c = 0; c < 3; ++c)
    {
      accLp[c] = lpStep(ca, this->S.AccState[c], accI[c]);
    }
    for (int c = 0; c < 6; ++c)
    {
      rLp[c] = lpStep(ca, this->S.RState[c], rrows[c]);
    }
    for (int c = 0; c < 2; ++c)
    {
      rbLp[c] = lpStep(ca, this->S.RbState[c], rb[c]);
    }
  }
  double* const corrRate = inc.corrRate;
  corrRate[0] = corrRate[1] = 0.0;
  {
    double accE[3];
    qrotate(this->S.QAcc, accLp, accE);
    const double an = std::sqrt(accE[0] * accE[0] + accE[1] * accE[1] + accE[2] * accE[2]);
    if (an > 1e-9)
    {
      // shortest rotation taking u = accE / |accE| onto +z: (1 + uz, uy, -ux, 0)
      // normalised; here scaled by |accE| instead (the product below is
      // normalised and the correction angle does not depend on the scale)
      double qc[4] = { an + accE[2], accE[1], -accE[0], 0.0 };
      if (qc[0] < 1e-9 * an)
      {
        qc[0] = 0.0;
        qc[1] = 1.0;
        qc[2] = 0.0; // upside down: half turn about x
      }
      double qn[4];
      qmul(qc, this->S.QAcc, qn);
      qnormalize(qn);
      std::copy(qn, qn + 4, this->S.QAcc);
      const double vn2 = qc[1] * qc[1] + qc[2] * qc[2];
      if (vn2 > 0.0 && !first)
      {
        // angle / vn = 2 atan2(vn, qc0) / vn; for short arcs 2 atan(r)/r / qc0
        // with r = vn / qc0 by the series (no atan2, no sqrt)
        double angleOverVn;
        if (qc[0] > 0.0 && vn2 <= kAtanR * kAtanR * qc[0] * qc[0])
        {
          const double inv0 = 1.0 / qc[0];
          angleOverVn = 2.0 * atanOverR(vn2 * inv0 * inv0) * inv0;
        }
        else
        {
          const double vn = std::sqrt(vn2);
          angleOverVn = 2.0 * std::atan2(vn, qc[0]) / vn;
        }
        const double f = angleOverVn / dt;
        corrRate[0] = f * qc[1];
        corrRate[1] = f * qc[2];
      }
    }
  }
  return inc;
}

// 3. rest detection on the raw signals against their low-passed values
double VQFStream::restStep(double dt, const double gyr[3], const double acc[3])
{
  const VQFParams& p = this->P;
  const double cr[5] = { this->S.RestCoef.b0, this->S.RestCoef.b1, this->S.RestCoef.b2,
    this->S.RestCoef.a1, this->S.RestCoef.a2 };
  if (!this->S.RestFilterStarted)
  {
    this->S.RestFilterStarted = true;
    for (int c = 0; c < 3; ++c)
    {
      lpSteady(cr, this->S.RestGyrState[c], gyr[c]);
      lpSteady(cr, this->S.RestAccState[c], acc[c]);
    }
  }
  double devG = 0.0, devA = 0.0, lpG = 0.0;
  for (int c = 0; c < 3; ++c)
  {
    this->S.RestGyrLp[c] = lpStep(cr, this->S.RestGyrState[c], gyr[c]);
    this->S.RestAccLp[c] = lpStep(cr, this->S.RestAccState[c], acc[c]);
    devG += sq(gyr[c] - this->S.RestGyrLp[c]);
    devA += sq(acc[c] - this->S.RestAccLp[c]);
    lpG += sq(this->S.RestGyrLp[c]);
  }
  if (devG < sq(p.restThGyr * kDeg) && devA < sq(p.restThAcc) && lpG < sq(p.biasClip * kDeg))
  {
    this->S.RestT += dt;
  }
  else
  {
    this->S.RestT = 0.0;
  }
  this->S.RestDetected = this->S.RestT >= p.restMinT;
  return lpG;
}

// 4. bias: continuous-time Kalman filter (information per second)
void VQFStream::biasStep(double dt, const Inclination& inc, bool first)
{
  const VQFParams& p = this->P;
  const double s0sq = sq(p.biasSigmaInit * kDeg);
  const double qn = s0sq / p.biasForgettingTime * dt;
  for (int i = 0; i < 3; ++i)
  {
    if (this->S.Pb[i][i] < s0sq)
    {
      this->S.Pb[i][i] += qn;
    }
  }
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Pm(&this->S.Pb[0][0]);
  Eigen::Map<Eigen::Vector3d> bm(this->S.B);
  if (this->S.RestDetected && p.restBiasEstEnabled)
  {
    const double rm = sq(p.biasSigmaRest * kDeg) * p.restFilterTau / dt;
    const Eigen::Vector3d y(this->S.RestGyrLp[0], this->S.RestGyrLp[1], this->S.RestGyrLp[2]);
    const Eigen::Matrix3d S = Pm + rm * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d K = Pm * S.inverse();
    bm += K * (y - bm);
    Pm = (Eigen::Matrix3d::Identity() - K) * Pm;
    Pm = 0.5 * (Pm + Pm.transpose()).eval();
  }
  else if (p.motionBiasEstEnabled && this->S.AccFiltering && !first)
  {
    const double rm = sq(p.biasSigmaMotion * kDeg) * p.tauAcc / dt;
    Eigen::Matrix<double, 2, 3> H;
    H << inc.rLp[0], inc.rLp[1], inc.rLp[2], inc.rLp[3], inc.rLp[4], inc.rLp[5];
    const Eigen::Vector2d y(inc.rbLp[0] - inc.corrRate[0], inc.rbLp[1] - inc.corrRate[1]);
    const Eigen::Matrix3d PHt0 = Pm; // copy for clarity of the update below
    const Eigen::Matrix<double, 3, 2> PHt = PHt0 * H.transpose();
    const Eigen::Matrix2d S = H * PHt + rm * Eigen::Matrix2d::Identity();
    const Eigen::Matrix<double, 3, 2> K = PHt * S.inverse();
    bm += K * (y - H * bm);
    Pm -= K * PHt.transpose();
    Pm = 0.5 * (Pm + Pm.transpose()).eval();
  }
  const double clip = p.biasClip * kDeg;
  for (int i = 0; i < 3; ++i)
  {
    this->S.B[i] = std::clamp(this->S.B[i], -clip, clip);
  }
}

// 5. heading from the magnetometer with disturbance rejection
void VQFStream::magnetometerStep(double dt, const double mag[3], double lowPassedGyr2)
{
  const VQFParams& p = this->P;
  const double norm = std::sqrt(mag[0] * mag[0] + mag[1] * mag[1] + mag[2] * mag[2]);
  double q6[4];
  qmul(this->S.QAcc, this->S.QGyr, q6);
  double mE[3];
  qrotate(q6, mag, mE);
  // horizontal part |(mE0, mE1)| > 1e-6 |m|, compared squared
  const double horiz2 = mE[0] * mE[0] + mE[1] * mE[1];
  if (norm > 0.0 && horiz2 > 1e-12 * (norm * norm))
  {
    const double dip = -std::asin(std::clamp(mE[2] / norm, -1.0, 1.0));
    if (!sameStep(dt, this->S.MagLpDt))
    {
      this->S.MagLpDt = dt;
      this->S.MagKCur = 1.0 - std::exp(-dt / p.magCurrentTau);
      this->S.MagKRef = 1.0 - std::exp(-dt / p.magRefTau);
    }
    const double kCur = this->S.MagKCur;
    if (!this->S.MagLpStarted)
    {
      this->S.MagLpStarted = true;
      this->S.MagNormLp = norm;
      this->S.MagDipLp = dip;
    }
    else
    {
      this->S.MagNormLp += kCur * (norm - this->S.MagNormLp);
      this->S.MagDipLp += kCur * (dip - this->S.MagDipLp);
    }
    const double nl = this->S.MagNormLp, dl = this->S.MagDipLp;
    const double dipTh = p.magDipTh * kDeg;
    bool accepted = false;
    if (p.magDistRejectionEnabled)
    {
      const double kRef = this->S.MagKRef;
      if (this->S.MagRefNorm > 0.0)
      {
        if (std::abs(nl - this->S.MagRefNorm) < p.magNormTh * this->S.MagRefNorm &&
          std::abs(dl - this->S.MagRefDip) < dipTh)
        {
          this->S.MagUndisturbedT += dt;
          if (this->S.MagUndisturbedT >= p.magMinUndisturbedTime)
          {
            this->S.MagDisturbed = false;
            this->S.MagRefNorm += kRef * (nl - this->S.MagRefNorm);
            this->S.MagRefDip += kRef * (dl - this->S.MagRefDip);
          }
        }
        else
        {
          this->S.MagUndisturbedT = 0.0;
          this->S.MagDisturbed = true;
        }
      }
      // candidate for a new reference: a field that stays constant
      if (this->S.MagCandNorm < 0.0 ||
        !(std::abs(nl - this->S.MagCandNorm) < p.magNormTh * this->S.MagCandNorm &&
          std::abs(dl - this->S.MagCandDip) < dipTh))
      {
        this->S.MagCandNorm = nl;
        this->S.MagCandDip = dl;
        this->S.MagCandT = 0.0;
      }
      else
      {
        this->S.MagCandNorm += kRef * (nl - this->S.MagCandNorm);
        this->S.MagCandDip += kRef * (dl - this->S.MagCandDip);
        if (this->S.MagRefNorm <= 0.0 || lowPassedGyr2 >= sq(p.magNewMinGyr * kDeg))
        {
          this->S.MagCandT += dt;
        }
      }
      if (this->S.MagRefNorm <= 0.0 ? this->S.MagCandT >= p.magNewFirstTime
                                    : (this->S.MagDisturbed && this->S.MagCandT >= p.magNewTime))
      {
        accepted = this->S.MagRefNorm > 0.0;
        this->S.MagRefNorm = this->S.MagCandNorm;
        this->S.MagRefDip = this->S.MagCandDip;
        this->S.MagDisturbed = false;
        this->S.MagUndisturbedT = p.magMinUndisturbedTime;
      }
    }
    if (!sameStep(dt, this->S.MagKDt))
    {
      this->S.MagKDt = dt;
      this->S.MagK = 1.0 - std::exp(-dt / p.tauMag);
    }
    double k = this->S.MagK;
    if (p.magDistRejectionEnabled && this->S.MagDisturbed)
    {
      if (this->S.MagRejectT <= p.magMaxRejectionTime)
      {
        this->S.MagRejectT += dt;
        k = 0.0;
      }
      else
      {
        k /= p.magRejectionFactor;
      }
    }
    else
    {
      this->S.MagRejectT = std::max(this->S.MagRejectT - p.magRejectionFactor * dt, 0.0);
    }
    (void)accepted;
    if (!this->TrackHeading)
    {
      return; // the rest is the heading only
    }
    const double meas = std::atan2(mE[0], mE[1]);
    if (!this->S.MagHeadingStarted)
    {
      this->S.MagHeadingStarted = true;
      this->S.Delta = meas;
      this->S.MagInitN = 1.0;
    }
    else
    {
      if (this->S.MagInitN > 0.0 && k > 0.0)
      {
        this->S.MagInitN += 1.0;
        const double kInit = 1.0 / this->S.MagInitN;
        if (kInit > k)
        {
          k = kInit;
        }
        else
        {
          this->S.MagInitN = 0.0; // the running mean has reached the filter gain
        }
      }
      this->S.Delta = wrapPi(this->S.Delta + k * wrapPi(meas - this->S.Delta));
    }
  }
}

namespace vqfdetail
{
double firstStep(const Samples& in)
{
  for (std::size_t i = 1; i < in.n; ++i)
  {
    const double d = in.time[i] - in.time[i - 1];
    if (std::isfinite(d) && d > 0.0)
    {
      return d;
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double firstStepReversed(const Samples& in)
{
  // the steps of the reversed copy tR[i] = -time[n - 1 - i], computed as on it
  for (std::size_t i = 1; i < in.n; ++i)
  {
    const double d = -in.time[in.n - 1 - i] - -in.time[in.n - i];
    if (std::isfinite(d) && d > 0.0)
    {
      return d;
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

void checkSamples(const Samples& in, const double* quatOut)
{
  if (in.n == 0)
  {
    return;
  }
  if (!in.time || !in.gyr || !in.acc || !quatOut)
  {
    throw std::invalid_argument("VQF: time, gyroscope, accelerometer and output must be given");
  }
}

void runStream(VQFStream& f, const Samples& in, double* quatOut, PassRecord* rec)
{
  const double dt0 = firstStep(in);
  StreamCursor cursor;
  cursor.tPrev = std::numeric_limits<double>::quiet_NaN();
  cursor.dtPrev = std::isfinite(dt0) ? dt0 : 0.01;
  runStreamFrom(f, in, quatOut, rec, cursor);
}

void runStreamFrom(
  VQFStream& f, const Samples& in, double* quatOut, PassRecord* rec, StreamCursor& cursor)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  runStreamLoop(f, in, cursor,
    [quatOut, rec, nan](std::size_t i, const VQFStream& s, bool ok)
    {
      if (quatOut)
      {
        double* q = quatOut + 4 * i;
        if (ok)
        {
          s.quaternion(q);
        }
        else
        {
          q[0] = q[1] = q[2] = q[3] = nan;
        }
      }
      if (rec)
      {
        rec->store(i, s, ok);
      }
    });
}
} // namespace vqfdetail

void runVQF(const Samples& in, const VQFParams& p, double* quatOut)
{
  checkSamples(in, quatOut);
  alignas(64) VQFStream f(p);
  runStream(f, in, quatOut, nullptr);
}

} // namespace fusion
} // namespace imu
