// SPDX-License-Identifier: BSD-3-Clause
// The thesis's Trust method (Hahn & Marr 2017, ch. III); the formulas and their
// derivation are in imu/FusionTrust.h.
#include "imu/FusionTrust.h"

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
  return (gyroTrustAxis(w[0], fullScale) + gyroTrustAxis(w[1], fullScale) + gyroTrustAxis(w[2], fullScale)) /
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

void runTrust(const Samples& s, const TrustParams& p, double* quatOut)
{
  validate(s);
  if (!(p.gyroFullScale > 0.0) || !std::isfinite(p.gyroFullScale))
  {
    throw std::invalid_argument("Trust: the gyroscope full-scale rate must be positive");
  }
  if (!(p.gravity > 0.0) || !std::isfinite(p.gravity))
  {
    throw std::invalid_argument("Trust: gravity must be positive");
  }
  const double invG = 1.0 / p.gravity;
  bool started = false;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d wPrev = Eigen::Vector3d::Zero();
  double tPrev = 0.0;
  for (std::size_t k = 0; k < s.n; ++k)
  {
    double* out = quatOut + 4 * k;
    if (!sampleUsable(s, k))
    {
      storeNaN(out);
      continue;
    }
    const Eigen::Map<const Eigen::Vector3d> w(s.gyr + 3 * k);
    const Eigen::Map<const Eigen::Vector3d> a(s.acc + 3 * k);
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
      const Eigen::Quaterniond A = integrateTrapezoid(q, wPrev, w, dt);
      Eigen::Quaterniond B;
      const double an = a.norm();
      if (!(s.mag && orientationFromAccMag(a, m, B)))
      {
        B = tiltCorrected(A, a); // 6D (or a degenerate field): tilt from the accelerometer, heading of A
      }
      const double trust = an > 0.0 ? 0.5 * (gyroTrust(w.data(), p.gyroFullScale) + accelTrust(an * invG)) : 1.0;
      next = slerpShortest(B, A, trust);
    }
    // Keep the sign continuous (q and -q are the same rotation).
    if (next.dot(q) < 0.0)
    {
      next.coeffs() = -next.coeffs();
    }
    q = next;
    storeQuat(q, out);
    wPrev = w;
    tPrev = s.time[k];
    started = true;
  }
}

} // namespace fusion
} // namespace imu
