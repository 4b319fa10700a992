// SPDX-License-Identifier: BSD-3-Clause
// The fast Trust loop against independent references: slerpShortArc against
// Eigen's own slerp (acos/sin based), and runTrust against a plain
// per-sample reimplementation of the thesis's method written with Eigen's
// slerp and the Fusion.h helpers (no shared fast path).
#include "imu/fusion/FusionTrust.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace imu::fusion;

TEST(FusionTrustFast, SlerpShortArcEqualsEigenSlerp)
{
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0), T(0.0, 1.0), L(-12.0, 0.5);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i)
  {
    const Eigen::Quaterniond a = Eigen::Quaterniond(U(gen), U(gen), U(gen), U(gen)).normalized();
    const Eigen::Vector3d axis = Eigen::Vector3d(U(gen), U(gen), U(gen)).normalized();
    const double angle =
      std::pow(10.0, L(gen)); // 1e-12 .. 3.2 rad: both the series and the fallback
    Eigen::Quaterniond b = a * Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis));
    if (i % 2)
    {
      b.coeffs() = -b.coeffs(); // the other sign: the shorter arc must still be taken
    }
    const double t = i % 50 == 0 ? double(i % 100 == 0) : T(gen);
    const Eigen::Quaterniond r = slerpShortArc(a, b, t);
    const Eigen::Quaterniond ref = a.slerp(t, b); // Eigen: shorter arc too
    EXPECT_NEAR(r.norm(), 1.0, 1e-14);
    worst = std::max(worst, angleBetween(r, ref));
  }
  EXPECT_LT(worst, 1e-9);
  std::printf("slerpShortArc vs Eigen slerp: worst %.3g rad\n", worst);
}

TEST(FusionTrustFast, RunTrustEqualsPlainReimplementation)
{
  // A sensor turned through all directions (up to ~5 rad/s), noisy readings, a gap.
  const std::size_t n = 3000;
  const double fs = 100.0;
  std::mt19937 gen(3);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<double> t(n), gyr(3 * n), acc(3 * n), mag(3 * n);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (std::size_t k = 0; k < n; ++k)
  {
    t[k] = k / fs + (k > 2000 ? 0.2 : 0.0);
    const double tk = t[k];
    const Eigen::Vector3d w(
      3.0 * std::sin(0.9 * tk), 2.0 * std::sin(0.7 * tk + 0.5), 4.0 * std::sin(0.5 * tk + 2.0));
    q = (q * quatFromRotationVector(w / fs)).normalized();
    const Eigen::Vector3d a =
      q.conjugate() * Eigen::Vector3d(1.5 * std::sin(1.3 * tk), 0.0, kGravity) +
      0.05 * Eigen::Vector3d(N(gen), N(gen), N(gen));
    const Eigen::Vector3d m =
      q.conjugate() * Eigen::Vector3d(0.0, 22.0, -42.0) + Eigen::Vector3d(N(gen), N(gen), N(gen));
    for (int i = 0; i < 3; ++i)
    {
      gyr[3 * k + i] = w[i] + 0.01 * N(gen);
      acc[3 * k + i] = a[i];
      mag[3 * k + i] = m[i];
    }
  }
  acc[3 * 500 + 1] = std::nan("");
  gyr[3 * 800 + 2] = INFINITY;
  Samples s;
  s.n = n;
  s.time = t.data();
  s.gyr = gyr.data();
  s.acc = acc.data();
  s.mag = mag.data();
  std::vector<double> out(4 * n);
  TrustParams p;
  runTrust(s, p, out.data());

  // The method written out plainly, sample by sample.
  bool started = false;
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Eigen::Vector3d wPrev = Eigen::Vector3d::Zero();
  double tPrev = 0.0;
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k)
  {
    if (!sampleUsable(s, k))
    {
      EXPECT_TRUE(std::isnan(out[4 * k])) << k;
      continue;
    }
    const Eigen::Vector3d w(gyr.data() + 3 * k), a(acc.data() + 3 * k), m(mag.data() + 3 * k);
    Eigen::Quaterniond next;
    if (!started || t[k] - tPrev > kRestartGap)
    {
      next = initialOrientation(a, &m, r);
    }
    else
    {
      const Eigen::Quaterniond A = integrateTrapezoid(r, wPrev, w, t[k] - tPrev);
      Eigen::Quaterniond B;
      ASSERT_TRUE(orientationFromAccMag(a, m, B));
      const double tr =
        0.5 * (gyroTrust(w.data(), p.gyroFullScale) + accelTrust(a.norm() / p.gravity));
      next = B.slerp(tr, A);
    }
    r = next;
    const Eigen::Quaterniond got(out[4 * k], out[4 * k + 1], out[4 * k + 2], out[4 * k + 3]);
    EXPECT_NEAR(got.norm(), 1.0, 1e-13) << k;
    worst = std::max(worst, angleBetween(got, r));
    wPrev = w;
    tPrev = t[k];
    started = true;
  }
  EXPECT_LT(worst, 1e-9);
  std::printf("fast runTrust vs plain reimplementation: worst %.3g rad\n", worst);
}
