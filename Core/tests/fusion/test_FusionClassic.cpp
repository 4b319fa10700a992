// SPDX-License-Identifier: BSD-3-Clause
// Tests of Madgwick's and Mahony's filters (imu/fusion/FusionClassic.h): the
// hand-derived gradient against finite differences of the objective written
// with Eigen's rotation matrix, the ENU convention, convergence from a wrong
// start on the virtual subject, Mahony's steady-state tilt under a gyroscope
// bias (analytic asin(b/Kp)) and its removal by the integral term, exact
// integration with uneven time stamps, lost samples, and accuracy on the
// virtual subject against its ground truth.
#include "imu/base/Constants.h"
#include "imu/fusion/Fusion.h"
#include "imu/fusion/FusionClassic.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

using namespace imu;
using namespace imu::fusion;

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const Eigen::Vector3d kField(0.0, 22.0, -42.0); // ENU, uT

Eigen::Quaterniond qAt(const std::vector<double>& q, std::size_t k)
{
  return Eigen::Quaterniond(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
}

double inclinationDeg(const Eigen::Quaterniond& est, const Eigen::Quaterniond& truth)
{
  const Eigen::Vector3d ue = est.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d ut = truth.conjugate() * Eigen::Vector3d::UnitZ();
  return std::atan2(ue.cross(ut).norm(), ue.dot(ut)) / kDeg;
}

struct Columns
{
  std::vector<double> t, gyr, acc, mag;
  void push(
    double time, const Eigen::Vector3d& w, const Eigen::Vector3d& a, const Eigen::Vector3d& m)
  {
    t.push_back(time);
    gyr.insert(gyr.end(), { w.x(), w.y(), w.z() });
    acc.insert(acc.end(), { a.x(), a.y(), a.z() });
    mag.insert(mag.end(), { m.x(), m.y(), m.z() });
  }
  Samples samples(bool withMag) const
  {
    Samples s;
    s.n = t.size();
    s.time = t.data();
    s.gyr = gyr.data();
    s.acc = acc.data();
    s.mag = withMag ? mag.data() : nullptr;
    return s;
  }
};

/// A still sensor in orientation R for `seconds` at `rate`, with an optional gyroscope bias.
Columns still(const Eigen::Quaterniond& R, double seconds, double rate,
  const Eigen::Vector3d& bias = Eigen::Vector3d::Zero())
{
  Columns c;
  const int n = static_cast<int>(seconds * rate);
  for (int k = 0; k < n; ++k)
  {
    c.push(k / rate, bias, R.conjugate() * Eigen::Vector3d(0, 0, kGravity), R.conjugate() * kField);
  }
  return c;
}

std::array<double, 4> arr(const Eigen::Quaterniond& q)
{
  return { q.w(), q.x(), q.y(), q.z() };
}

using Runner = void (*)(const Samples&, const std::array<double, 4>&, double*);
void madgwick(const Samples& s, const std::array<double, 4>& init, double* out)
{
  MadgwickParams p;
  p.initial = init;
  runMadgwick(s, p, out);
}
void mahony(const Samples& s, const std::array<double, 4>& init, double* out)
{
  MahonyParams p;
  p.initial = init;
  runMahony(s, p, out);
}
} // namespace

TEST(FusionClassic, MadgwickGradientMatchesFiniteDifferences)
{
  // Objective 1/2 |f|^2 with f written independently through Eigen's rotation
  // matrix of the (not normalised) quaternion: f = R^T d - a (and R^T b - m).
  const Eigen::Vector3d a = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
  const Eigen::Vector3d m = Eigen::Vector3d(-0.5, 0.4, -0.7).normalized();
  const double bn = 0.46, bu = -0.88;
  auto objective = [&](const Eigen::Vector4d& c, bool withMag)
  {
    const Eigen::Quaterniond q(c[0], c[1], c[2], c[3]);
    const Eigen::Matrix3d R = q.toRotationMatrix(); // polynomial form, valid for |q| = 1
    double e = 0.5 * (R.transpose() * Eigen::Vector3d::UnitZ() - a).squaredNorm();
    if (withMag)
    {
      e += 0.5 * (R.transpose() * Eigen::Vector3d(0, bn, bu) - m).squaredNorm();
    }
    return e;
  };
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.8, 0.1, -0.4, 0.3).normalized();
  for (bool withMag : { false, true })
  {
    double g[4];
    madgwickGradient(q, a, withMag ? &m : nullptr, bn, bu, g);
    const Eigen::Vector4d c(q.w(), q.x(), q.y(), q.z());
    for (int i = 0; i < 4; ++i)
    {
      const double h = 1e-6;
      Eigen::Vector4d cp = c, cm = c;
      cp[i] += h;
      cm[i] -= h;
      const double fd = (objective(cp, withMag) - objective(cm, withMag)) / (2 * h);
      EXPECT_NEAR(g[i], fd, 1e-8) << "component " << i << (withMag ? " (9D)" : " (6D)");
    }
  }
}

TEST(FusionClassic, EastNorthUpAtRest)
{
  // A still sensor with known orientation: both filters started at it stay
  // there (the fixed point is ENU: x east, y north, z up). Madgwick's step has
  // the constant length beta dt in quaternion space even at the minimum (the
  // normalised gradient of rounding noise), so it hovers within 2 beta dt rad.
  const Eigen::Quaterniond R(Eigen::AngleAxisd(1.3, Eigen::Vector3d(0.3, 0.4, -1).normalized()));
  const Columns c = still(R, 5.0, 100.0);
  const double tol[2] = { 2.0 * MadgwickParams().beta * 0.01 * 1.05, 1e-9 };
  int i = 0;
  for (Runner run : { &madgwick, &mahony })
  {
    std::vector<double> q(4 * c.t.size());
    run(c.samples(true), { NAN, NAN, NAN, NAN }, q.data()); // start from the first sample
    EXPECT_LT(angleBetween(qAt(q, 0), R), 1e-9);
    for (std::size_t k = 0; k < c.t.size(); ++k)
    {
      ASSERT_LT(angleBetween(qAt(q, k), R), tol[i]) << k;
    }
    ++i;
  }
}

TEST(FusionClassic, ConvergeFromWrongStart)
{
  // Noiseless virtual subject, the pelvis sensor (at rest throughout the
  // shoulder task); the filters start 40 deg off (tilt and heading) and must
  // find the truth.
  sim::Options o;
  o.task = sim::Task::ShoulderAbduction;
  o.repetitions = 10; // 47 s
  o.errors.ideal = true;
  o.samplingRate = 100.0;
  o.headingDeg = 60.0;
  const sim::Result r = sim::simulate(o);
  const std::string point = "pelvis";
  Columns c;
  c.t = r.imu.time;
  c.gyr = r.imu.find(point + "_GYRO")->values;
  c.acc = r.imu.find(point + "_ACCEL")->values;
  c.mag = r.imu.find(point + "_MAGN")->values;
  const std::vector<double>& truth = r.orientation.find(point + "_ORNT")->values;
  const std::size_t n = c.t.size();
  const Eigen::Quaterniond wrong =
    Eigen::Quaterniond(Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d(1, 0.5, 1).normalized())) *
    qAt(truth, 0);
  const char* names[] = { "Madgwick", "Mahony" };
  int i = 0;
  for (Runner run : { &madgwick, &mahony })
  {
    for (bool withMag : { true, false })
    {
      std::vector<double> q(4 * n);
      run(c.samples(withMag), arr(wrong), q.data());
      EXPECT_GT(angleBetween(qAt(q, 0), qAt(truth, 0)) / kDeg, 39.0);
      // The last 5 s within 0.3 deg (9D: full orientation; 6D: inclination).
      double worst = 0.0;
      for (std::size_t k = n - 500; k < n; ++k)
      {
        worst = std::max(worst,
          withMag ? angleBetween(qAt(q, k), qAt(truth, k)) / kDeg
                  : inclinationDeg(qAt(q, k), qAt(truth, k)));
      }
      std::printf("%s %s from a 40 deg error: worst error over the last 5 s %.4f deg\n", names[i],
        withMag ? "9D" : "6D", worst);
      // Mahony's heading loop is slower: its gain is Kp (B_h/|B|)^2 = 0.22 Kp
      // for this field, underdamped with the integral term (damping about 0.2),
      // so after 40 s it is still decaying.
      const double limit = (i == 1 && withMag) ? 1.5 : 0.3;
      EXPECT_LT(worst, limit) << names[i] << (withMag ? " 9D" : " 6D");
    }
    ++i;
  }
}

TEST(FusionClassic, MahonySteadyStateUnderBias)
{
  // Flat still sensor, gyroscope bias b about x, 6D. Without the integral term
  // the loop settles where the correction cancels the bias: Kp sin(e) = b, so
  // the tilt error is asin(b/Kp). With Ki > 0 the bias is learnt and e -> 0.
  const double b = 0.02; // rad/s (1.15 deg/s)
  const Columns c = still(Eigen::Quaterniond::Identity(), 120.0, 100.0, Eigen::Vector3d(b, 0, 0));
  const std::size_t n = c.t.size();
  std::vector<double> q(4 * n);
  MahonyParams p;
  p.kp = 0.5;
  p.ki = 0.0;
  runMahony(c.samples(false), p, q.data());
  EXPECT_NEAR(inclinationDeg(qAt(q, n - 1), Eigen::Quaterniond::Identity()),
    std::asin(b / p.kp) / kDeg, 1e-3);
  p.ki = 0.05;
  runMahony(c.samples(false), p, q.data());
  EXPECT_LT(inclinationDeg(qAt(q, n - 1), Eigen::Quaterniond::Identity()), 1e-3);
}

TEST(FusionClassic, MahonyBiasEstimateIsClipped)
{
  // A bias beyond the clip (3 deg/s > 2 deg/s): the integral stops at the clip
  // and the proportional term carries the rest, so the tilt settles at the
  // analytic asin((b - clip) / Kp) instead of 0 (an unbounded integral would
  // have learnt all of b) - the anti-windup that keeps a persistent error that
  // is not bias (linear acceleration, a magnet) from being integrated as rotation.
  const double b = 3.0 * kDeg;
  const Columns c = still(Eigen::Quaterniond::Identity(), 120.0, 100.0, Eigen::Vector3d(b, 0, 0));
  const std::size_t n = c.t.size();
  std::vector<double> q(4 * n);
  MahonyParams p;
  p.kp = 0.5;
  p.ki = 0.3;
  runMahony(c.samples(false), p, q.data());
  EXPECT_NEAR(inclinationDeg(qAt(q, n - 1), Eigen::Quaterniond::Identity()),
    std::asin((b - p.biasClip) / p.kp) / kDeg, 1e-3);
  p.biasClip = std::numeric_limits<double>::infinity();
  runMahony(c.samples(false), p, q.data());
  EXPECT_LT(inclinationDeg(qAt(q, n - 1), Eigen::Quaterniond::Identity()), 1e-3);
  p.biasClip = 0.0;
  EXPECT_THROW(runMahony(c.samples(false), p, q.data()), std::invalid_argument);
}

TEST(FusionClassic, MahonyMagneticDisturbanceLeavesTheInclination)
{
  // Issue 13: a local magnet (60 uT east, within 0.6 m of a point in front of the
  // chest at 1.2 m) while the virtual subject abducts its arms: the arm sensors
  // pass in and out of the disturbed field. With the paper's full-vector field
  // term and an unbounded integral the defaults tilted the inclination (the
  // worst sensor's inclination RMSE 8.9 deg, all sensors 3.8 deg, seeds 1 and 2);
  // with the heading-only field term and the clipped integral 3.4 and 1.6 deg,
  // as without the disturbance (1.6 deg).
  for (unsigned seed : { 1u, 2u })
  {
    sim::Options o;
    o.task = sim::Task::ShoulderAbduction;
    o.repetitions = 5;
    o.seed = seed;
    o.headingDeg = 25.0;
    o.errors.magHardIronStd = 0.0;
    o.errors.magSoftIronStd = 0.0;
    o.magnetic.disturbance = Eigen::Vector3d(60.0, 0.0, 0.0);
    o.magnetic.disturbanceRadius = 0.6;
    o.magnetic.disturbanceCentre = Eigen::Vector3d(0.3, 0.0, 1.2);
    const sim::Result r = sim::simulate(o);
    double sum = 0.0, worst = 0.0;
    std::size_t count = 0;
    for (const auto& tr : r.truth)
    {
      Columns c;
      c.t = r.imu.time;
      c.gyr = r.imu.find(tr.point + "_GYRO")->values;
      c.acc = r.imu.find(tr.point + "_ACCEL")->values;
      c.mag = r.imu.find(tr.point + "_MAGN")->values;
      const std::vector<double>& truth = r.orientation.find(tr.point + "_ORNT")->values;
      const std::size_t n = c.t.size();
      std::vector<double> q(4 * n);
      runMahony(c.samples(true), MahonyParams(), q.data());
      double own = 0.0;
      for (std::size_t k = 0; k < n; ++k)
      {
        const double e = inclinationDeg(qAt(q, k), qAt(truth, k));
        own += e * e;
      }
      sum += own;
      count += n;
      worst = std::max(worst, std::sqrt(own / n));
    }
    const double rms = std::sqrt(sum / count);
    std::printf(
      "seed %u, magnet near the arms: Mahony inclination RMSE %.2f deg, worst sensor %.2f\n", seed,
      rms, worst);
    EXPECT_LT(rms, 2.2);
    EXPECT_LT(worst, 5.0);
  }
}

TEST(FusionClassic, UnevenTimeStampsUseActualDt)
{
  // Gains 0: Mahony is the exact exponential strapdown of the rate, so a
  // constant rate about a fixed axis must give the closed-form rotation at
  // every (uneven) time stamp. Madgwick with beta = 0 is Euler integration of
  // q' (first order): close, but only to O(dt).
  const Eigen::Vector3d w(0.4, -1.0, 0.7);
  Columns c;
  double t = 0.0;
  for (int k = 0; k < 400; ++k)
  {
    c.push(t, w, Eigen::Vector3d(0, 0, kGravity), kField);
    t += (k % 4 == 0) ? 0.02 : 0.005;
  }
  const std::size_t n = c.t.size();
  std::vector<double> q(4 * n);
  MahonyParams p;
  p.kp = 0.0;
  p.ki = 0.0;
  p.initial = { 1, 0, 0, 0 };
  runMahony(c.samples(true), p, q.data());
  MadgwickParams pm;
  pm.beta = 0.0;
  pm.initial = { 1, 0, 0, 0 };
  std::vector<double> qm(4 * n);
  runMadgwick(c.samples(true), pm, qm.data());
  for (std::size_t k = 0; k < n; ++k)
  {
    const Eigen::Quaterniond truth(Eigen::AngleAxisd(w.norm() * c.t[k], w.normalized()));
    ASSERT_LT(angleBetween(qAt(q, k), truth), 1e-9 * (1 + k)) << k;
    ASSERT_LT(angleBetween(qAt(qm, k), truth) / kDeg, 0.5) << k;
  }
}

TEST(FusionClassic, LostSamplesHeldAndRecovered)
{
  const Eigen::Quaterniond R(Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -1, 0.5).normalized()));
  Columns c = still(R, 4.0, 100.0);
  for (int k = 100; k < 110; ++k)
  {
    c.acc[3 * k] = kNaN; // short gap
  }
  for (int k = 200; k < 300; ++k)
  {
    c.mag[3 * k + 2] = kNaN; // 1 s: restart afterwards
  }
  // Madgwick hovers within 2 beta dt of the fixed point (EastNorthUpAtRest);
  // the first step after the short gap has dt = 0.11 s.
  const double tol[2] = { 2.0 * MadgwickParams().beta * 0.11 * 1.05, 1e-9 };
  int i = 0;
  for (Runner run : { &madgwick, &mahony })
  {
    std::vector<double> q(4 * c.t.size());
    run(c.samples(true), { NAN, NAN, NAN, NAN }, q.data());
    for (std::size_t k = 0; k < c.t.size(); ++k)
    {
      const bool gap = (k >= 100 && k < 110) || (k >= 200 && k < 300);
      if (gap)
      {
        ASSERT_TRUE(std::isnan(q[4 * k]) && std::isnan(q[4 * k + 1])) << k;
      }
      else
      {
        ASSERT_LT(angleBetween(qAt(q, k), R), tol[i]) << k;
      }
    }
    ++i;
  }
}

TEST(FusionClassic, RejectsBadParameters)
{
  const Columns c = still(Eigen::Quaterniond::Identity(), 0.1, 100.0);
  std::vector<double> q(4 * c.t.size());
  MadgwickParams pm;
  pm.beta = -1.0;
  EXPECT_THROW(runMadgwick(c.samples(true), pm, q.data()), std::invalid_argument);
  MahonyParams p;
  p.ki = -0.1;
  EXPECT_THROW(runMahony(c.samples(true), p, q.data()), std::invalid_argument);
  Columns bad = c;
  bad.t[3] = bad.t[2];
  EXPECT_THROW(runMadgwick(bad.samples(true), MadgwickParams(), q.data()), std::invalid_argument);
}

TEST(FusionClassic, VirtualSubjectAccuracy)
{
  // Shoulder abduction, 60 Hz, consumer sensor errors with the magnetometer's
  // hard/soft iron switched off (these filters do not calibrate it), default
  // parameters. Thresholds: measured values with about 20 % margin.
  sim::Options o;
  o.task = sim::Task::ShoulderAbduction;
  o.repetitions = 3;
  o.headingDeg = 25.0;
  o.errors.magHardIronStd = 0.0;
  o.errors.magSoftIronStd = 0.0;
  const sim::Result r = sim::simulate(o);
  for (bool withMag : { true, false })
  {
    double sum[2] = { 0, 0 };
    std::size_t count = 0;
    for (const auto& tr : r.truth)
    {
      Columns c;
      c.t = r.imu.time;
      c.gyr = r.imu.find(tr.point + "_GYRO")->values;
      c.acc = r.imu.find(tr.point + "_ACCEL")->values;
      c.mag = r.imu.find(tr.point + "_MAGN")->values;
      const std::vector<double>& truth = r.orientation.find(tr.point + "_ORNT")->values;
      const std::size_t n = c.t.size();
      std::vector<double> qa(4 * n), qb(4 * n);
      runMadgwick(c.samples(withMag), MadgwickParams(), qa.data());
      runMahony(c.samples(withMag), MahonyParams(), qb.data());
      for (std::size_t k = 0; k < n; ++k)
      {
        const double ea = withMag ? angleBetween(qAt(qa, k), qAt(truth, k)) / kDeg
                                  : inclinationDeg(qAt(qa, k), qAt(truth, k));
        const double eb = withMag ? angleBetween(qAt(qb, k), qAt(truth, k)) / kDeg
                                  : inclinationDeg(qAt(qb, k), qAt(truth, k));
        sum[0] += ea * ea;
        sum[1] += eb * eb;
      }
      count += n;
    }
    const double rmsMadgwick = std::sqrt(sum[0] / count), rmsMahony = std::sqrt(sum[1] / count);
    std::printf("virtual subject, %s: Madgwick RMSE %.2f deg, Mahony %.2f deg%s\n",
      withMag ? "9D" : "6D", rmsMadgwick, rmsMahony, withMag ? "" : " (inclination)");
    // Measured: 9D Madgwick 1.87, Mahony 2.51; 6D 1.81, 1.89 (virtual subject of 4f018aa);
    // Mahony with the heading-only field term, the clipped integral and Kp 0.7: 2.17, 1.62.
    EXPECT_LT(rmsMadgwick, 2.3);
    EXPECT_LT(rmsMahony, withMag ? 3.0 : 2.35);
  }
}
