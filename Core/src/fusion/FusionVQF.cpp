// SPDX-License-Identifier: BSD-3-Clause
// The online VQF-type filter (see imu/FusionVQF.h for the algorithm).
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

void VQFStream::Lp2::design(double step, double timeConstant)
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
    x2 * (-1.0 / 6 +
           x2 * (1.0 / 120 +
                  x2 * (-1.0 / 5040 +
                         x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 + x2 * (1.0 / 6227020800.0))))));
  cosx = 1.0 +
    x2 * (-1.0 / 2 +
           x2 * (1.0 / 24 +
                  x2 * (-1.0 / 720 +
                         x2 * (1.0 / 40320 +
                                x2 * (-1.0 / 3628800 + x2 * (1.0 / 479001600.0 + x2 * (-1.0 / 87178291200.0)))))));
}
// atan(r)/r for |r| <= kAtanR by its series up to r^12 (first omitted term
// r^14/15 < 1e-19 relative); equals std::atan(r)/r to rounding.
constexpr double kAtanR = 0.05;
inline double atanOverR(double r2)
{
  return 1.0 +
    r2 * (-1.0 / 3 +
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
    throw std::invalid_argument("VQFParams: time constants, sigmas and the rejection factor must be positive "
                                "(the rejection factor at least 1)");
  }
  const double s0 = params.biasSigmaInit * kDeg;
  for (int i = 0; i < 3; ++i)
  {
    this->Pb[i][i] = s0 * s0;
  }
}

void VQFStream::setBias(const double b[3], double sigma)
{
  for (int i = 0; i < 3; ++i)
  {
    this->B[i] = b[i];
    for (int j = 0; j < 3; ++j)
    {
      this->Pb[i][j] = i == j ? sigma * sigma : 0.0;
    }
  }
}

void VQFStream::quaternion(double q[4]) const
{
  double q6[4];
  this->quaternion6D(q6);
  const double qz[4] = { std::cos(0.5 * this->Delta), 0.0, 0.0, std::sin(0.5 * this->Delta) };
  qmul(qz, q6, q);
}

void VQFStream::quaternion6D(double q[4]) const
{
  qmul(this->QAcc, this->QGyr, q);
}

void VQFStream::bias(double b[3]) const
{
  b[0] = this->B[0];
  b[1] = this->B[1];
  b[2] = this->B[2];
}

double VQFStream::biasSigma() const
{
  return std::sqrt(std::max({ this->Pb[0][0], this->Pb[1][1], this->Pb[2][2] }));
}

void VQFStream::biasVariance(double v[3]) const
{
  v[0] = this->Pb[0][0];
  v[1] = this->Pb[1][1];
  v[2] = this->Pb[2][2];
}

void VQFStream::update(double dt, const double gyr[3], const double acc[3], const double* mag)
{
  if (!(dt > 0.0) || !std::isfinite(dt) || !finite3(gyr) || !finite3(acc))
  {
    this->LastValid = false;
    return;
  }
  this->LastValid = true;
  const VQFParams& p = this->P;
  const bool first = !this->Initialized;
  this->Initialized = true;
  this->Elapsed += dt;

  // 1. strapdown integration of the bias-corrected rate over the step
  {
    const double w[3] = { gyr[0] - this->B[0], gyr[1] - this->B[1], gyr[2] - this->B[2] };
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
      qmul(this->QGyr, dq, qn);
      qnormalize(qn);
      std::copy(qn, qn + 4, this->QGyr);
    }
  }

  // 2. inclination correction from the accelerometer low-passed in I
  if (!sameStep(dt, this->AccCoef.dt))
  {
    this->AccCoef.design(dt, p.tauAcc);
    this->RestCoef.design(dt, p.restFilterTau);
  }
  const double ca[5] = { this->AccCoef.b0, this->AccCoef.b1, this->AccCoef.b2, this->AccCoef.a1,
    this->AccCoef.a2 };
  double accI[3];
  qrotate(this->QGyr, acc, accI);
  // The 6D orientation before correction gives the rows of R that enter the
  // motion bias measurement (low-passed like the accelerometer).
  double q6[4];
  qmul(this->QAcc, this->QGyr, q6);
  double rrows[6];
  rotationRows01(q6, rrows);
  double rb[2];
  for (int r = 0; r < 2; ++r)
  {
    rb[r] = rrows[3 * r] * this->B[0] + rrows[3 * r + 1] * this->B[1] + rrows[3 * r + 2] * this->B[2];
  }
  double accLp[3], rLp[6], rbLp[2];
  if (!this->AccFiltering)
  {
    // running mean over the first tauAcc seconds, then the filter starts
    // from the settled state of that mean
    this->AccInitN += 1.0;
    const double f = 1.0 / this->AccInitN;
    for (int c = 0; c < 3; ++c)
    {
      this->AccMean[c] += f * (accI[c] - this->AccMean[c]);
      accLp[c] = this->AccMean[c];
    }
    for (int c = 0; c < 6; ++c)
    {
      this->RMean[c] += f * (rrows[c] - this->RMean[c]);
      rLp[c] = this->RMean[c];
    }
    for (int c = 0; c < 2; ++c)
    {
      this->RbMean[c] += f * (rb[c] - this->RbMean[c]);
      rbLp[c] = this->RbMean[c];
    }
    if (this->Elapsed >= p.tauAcc)
    {
      this->AccFiltering = true;
      for (int c = 0; c < 3; ++c)
      {
        lpSteady(ca, this->AccState[c], this->AccMean[c]);
      }
      for (int c = 0; c < 6; ++c)
      {
        lpSteady(ca, this->RState[c], this->RMean[c]);
      }
      for (int c = 0; c < 2; ++c)
      {
        lpSteady(ca, this->RbState[c], this->RbMean[c]);
      }
    }
  }
  else
  {
    for (int c = 0; c < 3; ++c)
    {
      accLp[c] = lpStep(ca, this->AccState[c], accI[c]);
    }
    for (int c = 0; c < 6; ++c)
    {
      rLp[c] = lpStep(ca, this->RState[c], rrows[c]);
    }
    for (int c = 0; c < 2; ++c)
    {
      rbLp[c] = lpStep(ca, this->RbState[c], rb[c]);
    }
  }
  double corrRate[2] = { 0.0, 0.0 };
  {
    double accE[3];
    qrotate(this->QAcc, accLp, accE);
    const double an = std::sqrt(accE[0] * accE[0] + accE[1] * accE[1] + accE[2] * accE[2]);
    if (an > 1e-9)
    {
      // shortest rotation taking u = accE / |accE| onto +z: (1 + uz, uy, -ux, 0)
      // normalised; here scaled by |accE| instead (the product below is
      // normalised and the correction angle does not depend on the scale)
      double qc[4] = { an + accE[2], accE[1], -accE[0], 0.0 };
      if (qc[0] < 1e-9 * an)
      {
        qc[0] = 0.0; qc[1] = 1.0; qc[2] = 0.0; // upside down: half turn about x
      }
      double qn[4];
      qmul(qc, this->QAcc, qn);
      qnormalize(qn);
      std::copy(qn, qn + 4, this->QAcc);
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

  // 4. rest detection on the raw signals against their low-passed values
  const double cr[5] = { this->RestCoef.b0, this->RestCoef.b1, this->RestCoef.b2, this->RestCoef.a1,
    this->RestCoef.a2 };
  if (!this->RestFilterStarted)
  {
    this->RestFilterStarted = true;
    for (int c = 0; c < 3; ++c)
    {
      lpSteady(cr, this->RestGyrState[c], gyr[c]);
      lpSteady(cr, this->RestAccState[c], acc[c]);
    }
  }
  double devG = 0.0, devA = 0.0, lpG = 0.0;
  for (int c = 0; c < 3; ++c)
  {
    this->RestGyrLp[c] = lpStep(cr, this->RestGyrState[c], gyr[c]);
    this->RestAccLp[c] = lpStep(cr, this->RestAccState[c], acc[c]);
    devG += sq(gyr[c] - this->RestGyrLp[c]);
    devA += sq(acc[c] - this->RestAccLp[c]);
    lpG += sq(this->RestGyrLp[c]);
  }
  if (devG < sq(p.restThGyr * kDeg) && devA < sq(p.restThAcc) && lpG < sq(p.biasClip * kDeg))
  {
    this->RestT += dt;
  }
  else
  {
    this->RestT = 0.0;
  }
  this->RestDetected = this->RestT >= p.restMinT;

  // 5. bias: continuous-time Kalman filter (information per second)
  {
    const double s0sq = sq(p.biasSigmaInit * kDeg);
    const double qn = s0sq / p.biasForgettingTime * dt;
    for (int i = 0; i < 3; ++i)
    {
      if (this->Pb[i][i] < s0sq)
      {
        this->Pb[i][i] += qn;
      }
    }
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Pm(&this->Pb[0][0]);
    Eigen::Map<Eigen::Vector3d> bm(this->B);
    if (this->RestDetected && p.restBiasEstEnabled)
    {
      const double rm = sq(p.biasSigmaRest * kDeg) * p.restFilterTau / dt;
      const Eigen::Vector3d y(this->RestGyrLp[0], this->RestGyrLp[1], this->RestGyrLp[2]);
      const Eigen::Matrix3d S = Pm + rm * Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d K = Pm * S.inverse();
      bm += K * (y - bm);
      Pm = (Eigen::Matrix3d::Identity() - K) * Pm;
      Pm = 0.5 * (Pm + Pm.transpose()).eval();
    }
    else if (p.motionBiasEstEnabled && this->AccFiltering && !first)
    {
      const double rm = sq(p.biasSigmaMotion * kDeg) * p.tauAcc / dt;
      Eigen::Matrix<double, 2, 3> H;
      H << rLp[0], rLp[1], rLp[2], rLp[3], rLp[4], rLp[5];
      const Eigen::Vector2d y(rbLp[0] - corrRate[0], rbLp[1] - corrRate[1]);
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
      this->B[i] = std::clamp(this->B[i], -clip, clip);
    }
  }

  // 3. heading from the magnetometer with disturbance rejection
  if (mag && finite3(mag))
  {
    const double norm = std::sqrt(mag[0] * mag[0] + mag[1] * mag[1] + mag[2] * mag[2]);
    qmul(this->QAcc, this->QGyr, q6);
    double mE[3];
    qrotate(q6, mag, mE);
    // horizontal part |(mE0, mE1)| > 1e-6 |m|, compared squared
    const double horiz2 = mE[0] * mE[0] + mE[1] * mE[1];
    if (norm > 0.0 && horiz2 > 1e-12 * (norm * norm))
    {
      const double dip = -std::asin(std::clamp(mE[2] / norm, -1.0, 1.0));
      if (!sameStep(dt, this->MagLpDt))
      {
        this->MagLpDt = dt;
        this->MagKCur = 1.0 - std::exp(-dt / p.magCurrentTau);
        this->MagKRef = 1.0 - std::exp(-dt / p.magRefTau);
      }
      const double kCur = this->MagKCur;
      if (!this->MagLpStarted)
      {
        this->MagLpStarted = true;
        this->MagNormLp = norm;
        this->MagDipLp = dip;
      }
      else
      {
        this->MagNormLp += kCur * (norm - this->MagNormLp);
        this->MagDipLp += kCur * (dip - this->MagDipLp);
      }
      const double nl = this->MagNormLp, dl = this->MagDipLp;
      const double dipTh = p.magDipTh * kDeg;
      bool accepted = false;
      if (p.magDistRejectionEnabled)
      {
        const double kRef = this->MagKRef;
        if (this->MagRefNorm > 0.0)
        {
          if (std::abs(nl - this->MagRefNorm) < p.magNormTh * this->MagRefNorm &&
            std::abs(dl - this->MagRefDip) < dipTh)
          {
            this->MagUndisturbedT += dt;
            if (this->MagUndisturbedT >= p.magMinUndisturbedTime)
            {
              this->MagDisturbed = false;
              this->MagRefNorm += kRef * (nl - this->MagRefNorm);
              this->MagRefDip += kRef * (dl - this->MagRefDip);
            }
          }
          else
          {
            this->MagUndisturbedT = 0.0;
            this->MagDisturbed = true;
          }
        }
        // candidate for a new reference: a field that stays constant
        if (this->MagCandNorm < 0.0 || !(std::abs(nl - this->MagCandNorm) < p.magNormTh * this->MagCandNorm &&
                                          std::abs(dl - this->MagCandDip) < dipTh))
        {
          this->MagCandNorm = nl;
          this->MagCandDip = dl;
          this->MagCandT = 0.0;
        }
        else
        {
          this->MagCandNorm += kRef * (nl - this->MagCandNorm);
          this->MagCandDip += kRef * (dl - this->MagCandDip);
          if (this->MagRefNorm <= 0.0 || lpG >= sq(p.magNewMinGyr * kDeg))
          {
            this->MagCandT += dt;
          }
        }
        if (this->MagRefNorm <= 0.0 ? this->MagCandT >= p.magNewFirstTime
                                    : (this->MagDisturbed && this->MagCandT >= p.magNewTime))
        {
          accepted = this->MagRefNorm > 0.0;
          this->MagRefNorm = this->MagCandNorm;
          this->MagRefDip = this->MagCandDip;
          this->MagDisturbed = false;
          this->MagUndisturbedT = p.magMinUndisturbedTime;
        }
      }
      if (!sameStep(dt, this->MagKDt))
      {
        this->MagKDt = dt;
        this->MagK = 1.0 - std::exp(-dt / p.tauMag);
      }
      double k = this->MagK;
      if (p.magDistRejectionEnabled && this->MagDisturbed)
      {
        if (this->MagRejectT <= p.magMaxRejectionTime)
        {
          this->MagRejectT += dt;
          k = 0.0;
        }
        else
        {
          k /= p.magRejectionFactor;
        }
      }
      else
      {
        this->MagRejectT = std::max(this->MagRejectT - p.magRejectionFactor * dt, 0.0);
      }
      (void)accepted;
      const double meas = std::atan2(mE[0], mE[1]);
      if (!this->MagHeadingStarted)
      {
        this->MagHeadingStarted = true;
        this->Delta = meas;
        this->MagInitN = 1.0;
      }
      else
      {
        if (this->MagInitN > 0.0 && k > 0.0)
        {
          this->MagInitN += 1.0;
          const double kInit = 1.0 / this->MagInitN;
          if (kInit > k)
          {
            k = kInit;
          }
          else
          {
            this->MagInitN = 0.0; // the running mean has reached the filter gain
          }
        }
        this->Delta = wrapPi(this->Delta + k * wrapPi(meas - this->Delta));
      }
    }
  }
  this->LastDt = dt;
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

void runStreamFrom(VQFStream& f, const Samples& in, double* quatOut, PassRecord* rec, StreamCursor& cursor)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double tPrev = cursor.tPrev;
  double dtPrev = cursor.dtPrev;
  for (std::size_t i = 0; i < in.n; ++i)
  {
    const double t = in.time[i];
    double dt;
    if (std::isfinite(tPrev))
    {
      dt = t - tPrev;
    }
    else
    {
      dt = dtPrev; // first sample (or first after a gap): the last known step
    }
    const double* g = in.gyr + 3 * i;
    const double* a = in.acc + 3 * i;
    const double* m = in.mag ? in.mag + 3 * i : nullptr;
    bool rowValid = std::isfinite(t) && finite3(g) && finite3(a);
    if (rowValid && std::isfinite(tPrev) && !(dt > 0.0))
    {
      rowValid = false; // non-increasing time: the row is not used
    }
    if (rowValid)
    {
      f.update(dt, g, a, m);
      tPrev = t;
      dtPrev = dt;
    }
    else if (!finite3(g) || !finite3(a))
    {
      tPrev = nan; // a gap: the next valid sample integrates over the last step only
    }
    double* q = quatOut + 4 * i;
    if (rowValid && f.lastValid())
    {
      f.quaternion(q);
    }
    else
    {
      q[0] = q[1] = q[2] = q[3] = nan;
    }
    if (rec)
    {
      rec->store(i, f, rowValid && f.lastValid());
    }
  }
  cursor.tPrev = tPrev;
  cursor.dtPrev = dtPrev;
}
} // namespace vqfdetail

void runVQF(const Samples& in, const VQFParams& p, double* quatOut)
{
  checkSamples(in, quatOut);
  VQFStream f(p);
  runStream(f, in, quatOut, nullptr);
}

} // namespace fusion
} // namespace imu
