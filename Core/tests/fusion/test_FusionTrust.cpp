// SPDX-License-Identifier: BSD-3-Clause
// Tests of the thesis's Trust method (imu/fusion/FusionTrust.h) and the shared fusion
// helpers (imu/fusion/Fusion.h): each formula against values computed by hand, the
// acc/mag orientation against rotations built with Eigen, the trapezoidal
// strapdown against the closed-form rotation of a linearly rising rate, the
// slerp against the thesis's spherical-angle interpolation, and the whole
// method against the virtual subject's ground truth.
#include "imu/base/Constants.h"
#include "imu/fusion/Fusion.h"
#include "imu/fusion/FusionTrust.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

using namespace imu;
using namespace imu::fusion;

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Quaterniond at(const std::vector<double>& q, std::size_t k)
{
  return Eigen::Quaterniond(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
}

/// One sensor's columns, as the VTK layer hands them over.
struct Sensor
{
  std::vector<double> t, gyr, acc, mag;
  Samples samples(bool withMag = true) const
  {
    Samples s;
    s.n = t.size();
    s.time = t.data();
    s.gyr = gyr.data();
    s.acc = acc.data();
    s.mag = withMag && !mag.empty() ? mag.data() : nullptr;
    return s;
  }
  void push(
    double time, const Eigen::Vector3d& w, const Eigen::Vector3d& a, const Eigen::Vector3d& m)
  {
    t.push_back(time);
    gyr.insert(gyr.end(), { w.x(), w.y(), w.z() });
    acc.insert(acc.end(), { a.x(), a.y(), a.z() });
    mag.insert(mag.end(), { m.x(), m.y(), m.z() });
  }
};

Sensor fromTable(const SignalTable& t, const std::string& point)
{
  Sensor s;
  s.t = t.time;
  s.gyr = t.find(point + "_GYRO")->values;
  s.acc = t.find(point + "_ACCEL")->values;
  s.mag = t.find(point + "_MAGN")->values;
  return s;
}

/// RMS of the rotation angle (deg) between estimate and truth over rows [from, n).
double rmsAngle(
  const std::vector<double>& est, const std::vector<double>& truth, std::size_t from = 0)
{
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t k = from; k < est.size() / 4; ++k)
  {
    const double a = angleBetween(at(est, k), at(truth, k)) / kDeg;
    sum += a * a;
    ++count;
  }
  return std::sqrt(sum / count);
}

/// RMS of the inclination error (deg): angle between the estimated and true up in sensor axes.
double rmsInclination(const std::vector<double>& est, const std::vector<double>& truth)
{
  double sum = 0.0;
  const std::size_t n = est.size() / 4;
  for (std::size_t k = 0; k < n; ++k)
  {
    const Eigen::Vector3d ue = at(est, k).conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d ut = at(truth, k).conjugate() * Eigen::Vector3d::UnitZ();
    const double a = std::atan2(ue.cross(ut).norm(), ue.dot(ut)) / kDeg;
    sum += a * a;
  }
  return std::sqrt(sum / n);
}
} // namespace

// ---------------------------------------------------------------------------
// The formulas.

TEST(FusionTrust, GyroTrustQuadraticByHand)
{
  const double wmax = 2000.0 * kDeg;
  EXPECT_DOUBLE_EQ(gyroTrustAxis(0.0, wmax), 0.0);     // noise: trust B
  EXPECT_NEAR(gyroTrustAxis(wmax, wmax), 0.5, 1e-15);  // full scale: one half
  EXPECT_NEAR(gyroTrustAxis(-wmax, wmax), 0.5, 1e-15); // |w|
  EXPECT_NEAR(gyroTrustAxis((2.0 - std::sqrt(2.0)) * wmax, wmax), 1.0, 1e-15); // the maximum
  // Half full scale by hand: (2 + sqrt2)/2 - (3 + 2 sqrt2)/8 = (5 + 2 sqrt2)/8 = 0.97855339...
  EXPECT_NEAR(gyroTrustAxis(0.5 * wmax, wmax), 0.978553390593274, 1e-14);
  // 100 deg/s of 2000: x = 0.05, 3.41421356 * 0.05 - 2.91421356 * 0.0025 = 0.163425...
  EXPECT_NEAR(gyroTrustAxis(100.0 * kDeg, wmax), 0.1707106781186548 - 0.0072855339059327, 1e-14);
  // Beyond 2 w* the parabola is negative: clamped to 0. Never above 1.
  EXPECT_DOUBLE_EQ(gyroTrustAxis(1.5 * wmax, wmax), 0.0);
  for (int i = 0; i <= 1000; ++i)
  {
    const double t = gyroTrustAxis(1.2 * wmax * i / 1000.0, wmax);
    ASSERT_GE(t, 0.0);
    ASSERT_LE(t, 1.0);
  }
  // Three axes averaged: (0 + 0.5 + 0.5) / 3.
  const double w[3] = { 0.0, wmax, -wmax };
  EXPECT_NEAR(gyroTrust(w, wmax), 1.0 / 3.0, 1e-15);
  const double rest[3] = { 0.0, 0.0, 0.0 };
  EXPECT_DOUBLE_EQ(gyroTrust(rest, wmax), 0.0);
}

TEST(FusionTrust, AccelTrustEquationOne)
{
  EXPECT_DOUBLE_EQ(accelTrust(1.0), 0.0); // exactly 1 g: trust B
  // 1.1 g: 1 - 1/1.1^20, 1.1^20 = 6.7274999493256 -> 0.851356...
  EXPECT_NEAR(accelTrust(1.1), 1.0 - 1.0 / 6.7274999493256, 1e-12);
  EXPECT_NEAR(accelTrust(1.1), 0.8514, 5e-5);
  EXPECT_NEAR(accelTrust(0.9), accelTrust(1.1), 1e-15);       // |1 - |a||
  EXPECT_NEAR(accelTrust(0.0), 1.0 - 1.0 / 1048576.0, 1e-15); // free fall: 1 - 2^-20
  EXPECT_NEAR(accelTrust(1.01), 1.0 - std::pow(1.01, -20.0), 1e-14);
}

TEST(FusionTrust, SlerpEndpointsAndMidpoint)
{
  const Eigen::Quaterniond B(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Quaterniond A(Eigen::AngleAxisd(1.1, Eigen::Vector3d(-1, 0.5, 2).normalized()));
  EXPECT_LT(angleBetween(slerpShortest(B, A, 0.0), B), 1e-7);
  EXPECT_LT(angleBetween(slerpShortest(B, A, 1.0), A), 1e-7);
  // The midpoint is half the way: B * (B^-1 A)^(1/2), built with AngleAxis.
  const Eigen::AngleAxisd rel(B.conjugate() * A);
  const Eigen::Quaterniond mid =
    B * Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * rel.angle(), rel.axis()));
  EXPECT_LT(angleBetween(slerpShortest(B, A, 0.5), mid), 1e-7);
  // The sign of A does not matter (shorter arc).
  Eigen::Quaterniond minusA = A;
  minusA.coeffs() = -A.coeffs();
  EXPECT_LT(angleBetween(slerpShortest(B, minusA, 0.5), mid), 1e-7);
  // Coincident inputs.
  EXPECT_LT(angleBetween(slerpShortest(B, B, 0.4), B), 1e-7);
}

TEST(FusionTrust, SlerpVsSphericalAngles)
{
  // The thesis interpolates the azimuth theta and elevation phi of the
  // segment vector from B towards A. Slerp of the orientation moves the same
  // vector; the claim in FusionTrust.h: equal at the ends, exactly equal for a
  // swing within a meridian plane, equal to first order otherwise.
  const Eigen::Vector3d seg = Eigen::Vector3d::UnitX(); // segment axis in sensor coordinates
  auto angles = [](const Eigen::Vector3d& v, double& th, double& ph)
  {
    th = std::atan2(v.y(), v.x());
    ph = std::atan2(v.z(), std::hypot(v.x(), v.y()));
  };
  auto fromAngles = [](double th, double ph) {
    return Eigen::Vector3d(std::cos(ph) * std::cos(th), std::cos(ph) * std::sin(th), std::sin(ph));
  };
  auto worst = [&](const Eigen::Quaterniond& B, const Eigen::Quaterniond& A)
  {
    double thA, phA, thB, phB;
    angles(A * seg, thA, phA);
    angles(B * seg, thB, phB);
    double w = 0.0;
    for (int i = 0; i <= 20; ++i)
    {
      const double t = i / 20.0;
      const Eigen::Vector3d vs = slerpShortest(B, A, t) * seg;
      const Eigen::Vector3d va = fromAngles(thB + t * (thA - thB), phB + t * (phA - phB));
      w = std::max(w, std::atan2(vs.cross(va).norm(), vs.dot(va)) / kDeg);
    }
    return w;
  };
  // Pure swing in the meridian plane of azimuth 30 deg (axis horizontal, normal to it).
  const Eigen::Quaterniond base(Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d meridianNormal = base * Eigen::Vector3d::UnitY();
  const Eigen::Quaterniond Bm =
    Eigen::Quaterniond(Eigen::AngleAxisd(-20 * kDeg, meridianNormal)) * base;
  const Eigen::Quaterniond Am =
    Eigen::Quaterniond(Eigen::AngleAxisd(-45 * kDeg, meridianNormal)) * base;
  EXPECT_LT(worst(Bm, Am), 1e-6);
  // General pairs at 40 deg elevation, separated by gamma about a generic axis:
  // the difference shrinks with gamma^2 (second order).
  const Eigen::Quaterniond B0 =
    Eigen::Quaterniond(Eigen::AngleAxisd(-40 * kDeg, meridianNormal)) * base;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const double d5 = worst(B0, Eigen::Quaterniond(Eigen::AngleAxisd(5 * kDeg, axis)) * B0);
  const double d1 = worst(B0, Eigen::Quaterniond(Eigen::AngleAxisd(1 * kDeg, axis)) * B0);
  std::printf(
    "slerp vs spherical-angle interpolation of the segment direction: %.2g deg (1 deg apart), "
    "%.2g deg (5 deg apart)\n",
    d1, d5);
  EXPECT_LT(d5, 0.1);
  EXPECT_LT(d1, 0.005);
  EXPECT_NEAR(d5 / d1, 25.0, 5.0); // quadratic in the separation
}

TEST(FusionTrust, OrientationFromAccMagMatchesRotation)
{
  // A sensor turned by R (sensor-to-earth) reads R^T of the earth vectors.
  const Eigen::Vector3d g(0, 0, kGravity),
    field(0.0, 22.0, -42.0); // ENU, field to the north and down
  for (const Eigen::Vector3d& ax :
    { Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(-1, 0.2, 0) })
  {
    for (double ang : { 0.0, 0.4, 2.0, 3.1 })
    {
      const Eigen::Quaterniond truth(Eigen::AngleAxisd(ang, ax.normalized()));
      const Eigen::Matrix3d R = truth.toRotationMatrix();
      Eigen::Quaterniond q;
      ASSERT_TRUE(orientationFromAccMag(R.transpose() * g, R.transpose() * field, q));
      EXPECT_LT(angleBetween(q, truth), 1e-7) << "angle " << ang;
    }
  }
  // Identity: sensor x east, y north, z up.
  Eigen::Quaterniond q;
  ASSERT_TRUE(orientationFromAccMag(g, field, q));
  EXPECT_LT(angleBetween(q, Eigen::Quaterniond::Identity()), 1e-7);
  // Degenerate: no acceleration, field parallel to gravity.
  EXPECT_FALSE(orientationFromAccMag(Eigen::Vector3d::Zero(), field, q));
  EXPECT_FALSE(orientationFromAccMag(g, 3.0 * g, q));
}

TEST(FusionTrust, TiltCorrectionKeepsHeading)
{
  // Estimate with heading 70 deg and a wrong tilt; the accelerometer of a
  // sensor with heading 70 deg tilted by 10 deg about its x axis.
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(70 * kDeg, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond truth =
    yaw * Eigen::Quaterniond(Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d acc = truth.conjugate() * Eigen::Vector3d(0, 0, kGravity);
  const Eigen::Quaterniond wrong =
    yaw * Eigen::Quaterniond(Eigen::AngleAxisd(-15 * kDeg, Eigen::Vector3d::UnitX()));
  EXPECT_LT(angleBetween(tiltCorrected(wrong, acc), truth), 1e-7);
  // Pure tilt from identity (the 6D start): the up axis agrees and the
  // correction axis is horizontal.
  const Eigen::Quaterniond q0 = tiltCorrected(Eigen::Quaterniond::Identity(), acc);
  EXPECT_LT(((q0 * acc.normalized()) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(q0).axis().z(), 0.0, 1e-12);
}

TEST(FusionTrust, TrapezoidExactForLinearRate)
{
  // Rate rising linearly about a fixed axis, w(t) = alpha t n: the trapezoid is
  // exact, the angle is alpha t^2 / 2. Uneven time stamps, no gravity (|a| = 0:
  // B undefined, trust 1, so the estimate is A alone).
  const Eigen::Vector3d n = Eigen::Vector3d(1, -2, 0.5).normalized();
  const double alpha = 3.0; // rad/s^2
  Sensor s;
  double t = 0.0;
  for (int k = 0; k < 300; ++k)
  {
    s.push(t, alpha * t * n, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    t += (k % 3 == 0) ? 0.013 : 0.004; // non-uniform
  }
  std::vector<double> q(4 * s.t.size());
  runTrust(s.samples(false), TrustParams(), q.data());
  // The start is the tilt of identity with a zero accelerometer: identity.
  for (std::size_t k = 0; k < s.t.size(); ++k)
  {
    const Eigen::Quaterniond truth(Eigen::AngleAxisd(0.5 * alpha * s.t[k] * s.t[k], n));
    ASSERT_LT(angleBetween(at(q, k), truth), 1e-9) << "sample " << k;
  }
  // Helper directly: one step with w0 = 0, w1 = 2 over 0.5 s turns by 0.5 rad.
  const Eigen::Quaterniond r = integrateTrapezoid(
    Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2.0), 0.5);
  EXPECT_NEAR(Eigen::AngleAxisd(r).angle(), 0.5, 1e-14);
}

TEST(FusionTrust, AtRestExactlyB)
{
  // Still sensor, ideal readings: gyro trust 0 and accel trust 0, so every
  // estimate is B, the acc/mag orientation (here the known truth).
  const Eigen::Quaterniond truth(
    Eigen::AngleAxisd(2.2, Eigen::Vector3d(0.2, -1, 0.4).normalized()));
  const Eigen::Vector3d a = truth.conjugate() * Eigen::Vector3d(0, 0, kGravity);
  const Eigen::Vector3d m = truth.conjugate() * Eigen::Vector3d(0, 22, -42);
  Sensor s;
  for (int k = 0; k < 100; ++k)
  {
    s.push(0.01 * k, Eigen::Vector3d::Zero(), a, m);
  }
  std::vector<double> q(4 * 100);
  runTrust(s.samples(), TrustParams(), q.data());
  Eigen::Quaterniond B;
  ASSERT_TRUE(orientationFromAccMag(a, m, B));
  for (int k = 0; k < 100; ++k)
  {
    EXPECT_LT(angleBetween(at(q, k), B), 1e-7);
    EXPECT_LT(angleBetween(at(q, k), truth), 1e-7);
  }
}

TEST(FusionTrust, GapHeldAndRecovered)
{
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()));
  const Eigen::Vector3d a = truth.conjugate() * Eigen::Vector3d(0, 0, kGravity);
  const Eigen::Vector3d m = truth.conjugate() * Eigen::Vector3d(0, 22, -42);
  Sensor s;
  for (int k = 0; k < 200; ++k)
  {
    s.push(0.01 * k, Eigen::Vector3d::Zero(), a, m);
  }
  for (int k = 50; k < 60; ++k) // a short gap (0.1 s): a NaN in one channel of each row
  {
    s.gyr[3 * k + (k % 3)] = kNaN;
  }
  for (int k = 100; k < 180; ++k) // a long gap (0.8 s > kRestartGap), magnetometer lost
  {
    s.mag[3 * k + 1] = kNaN;
  }
  std::vector<double> q(4 * 200);
  runTrust(s.samples(), TrustParams(), q.data());
  for (int k = 0; k < 200; ++k)
  {
    const bool gap = (k >= 50 && k < 60) || (k >= 100 && k < 180);
    if (gap)
    {
      EXPECT_TRUE(std::isnan(q[4 * k]) && std::isnan(q[4 * k + 3])) << "sample " << k;
    }
    else
    {
      EXPECT_LT(angleBetween(at(q, k), truth), 1e-7) << "sample " << k;
    }
  }
}

TEST(FusionTrust, SixDimensionalHeadingFromGyro)
{
  // No magnetometer: the start has heading 0 (tilt from identity) and the
  // heading then follows the gyroscope. The sensor turns about earth z at
  // 1 rad/s while tilted 20 deg; the inclination is exact throughout.
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d::UnitY()));
  Sensor s;
  const double dt = 0.01;
  for (int k = 0; k < 300; ++k)
  {
    const double t = k * dt;
    const Eigen::Quaterniond R =
      Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ())) * tilt;
    // body rate of a rotation about earth z: R^T z
    s.push(t, R.conjugate() * Eigen::Vector3d::UnitZ(),
      R.conjugate() * Eigen::Vector3d(0, 0, kGravity), Eigen::Vector3d::Zero());
  }
  std::vector<double> q(4 * 300), truth(4 * 300);
  runTrust(s.samples(false), TrustParams(), q.data());
  for (int k = 0; k < 300; ++k)
  {
    const Eigen::Quaterniond R =
      Eigen::Quaterniond(Eigen::AngleAxisd(k * dt, Eigen::Vector3d::UnitZ())) * tilt;
    storeQuat(R, truth.data() + 4 * k);
  }
  EXPECT_LT(rmsInclination(q, truth), 1e-6);
  EXPECT_LT(angleBetween(at(q, 0), tilt), 1e-9); // heading 0 at the start
  // Heading after 2.99 s follows the gyroscope (trapezoid of a constant rate: exact).
  EXPECT_LT(angleBetween(at(q, 299), at(truth, 299)), 1e-6);
}

TEST(FusionTrust, RejectsBadInput)
{
  Sensor s;
  s.push(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.8), Eigen::Vector3d(0, 20, -40));
  s.push(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.8), Eigen::Vector3d(0, 20, -40));
  std::vector<double> q(8);
  EXPECT_THROW(
    runTrust(s.samples(), TrustParams(), q.data()), std::invalid_argument); // time not increasing
  s.t[1] = 0.01;
  TrustParams p;
  p.gyroFullScale = 0.0;
  EXPECT_THROW(runTrust(s.samples(), p, q.data()), std::invalid_argument);
  EXPECT_NO_THROW(runTrust(s.samples(), TrustParams(), q.data()));
  Samples empty;
  EXPECT_NO_THROW(runTrust(empty, TrustParams(), nullptr));
}

// ---------------------------------------------------------------------------
// The whole method on the virtual subject.

namespace
{
sim::Options subject(sim::Task task, bool ideal)
{
  sim::Options o;
  o.task = task;
  o.repetitions = 3;
  o.samplingRate = 60.0; // the thesis's system
  o.errors.ideal = ideal;
  o.headingDeg = 25.0;
  return o;
}

struct TrialErrors
{
  double total = 0.0;         ///< RMS over sensors and samples (deg)
  double repetitions = 0.0;   ///< the same between the claps (the task's repetitions)
  double accMagOnly = 0.0;    ///< B alone (no gyroscope), whole trial
  double inclination6D = 0.0; ///< 6D run: inclination error
  double worst = 0.0;         ///< worst sensor's total RMS
};

/// The Trust method on every sensor of a simulated trial.
TrialErrors trialErrors(const sim::Options& o)
{
  const sim::Result r = sim::simulate(o);
  const sim::VirtualSubject vs(o);
  TrialErrors e;
  double sTot = 0, sRep = 0, sB = 0, s6 = 0;
  std::size_t nTot = 0, nRep = 0;
  for (const auto& truthSensor : r.truth)
  {
    const Sensor s = fromTable(r.imu, truthSensor.point);
    const std::size_t n = s.t.size();
    std::vector<double> q(4 * n), q6(4 * n);
    runTrust(s.samples(true), TrustParams(), q.data());
    runTrust(s.samples(false), TrustParams(), q6.data());
    const std::vector<double>& truth = r.orientation.find(truthSensor.point + "_ORNT")->values;
    double sensorSum = 0.0;
    for (std::size_t k = 0; k < n; ++k)
    {
      const double a = angleBetween(at(q, k), at(truth, k)) / kDeg;
      Eigen::Quaterniond B;
      const Eigen::Vector3d acc(s.acc[3 * k], s.acc[3 * k + 1], s.acc[3 * k + 2]);
      const Eigen::Vector3d mag(s.mag[3 * k], s.mag[3 * k + 1], s.mag[3 * k + 2]);
      EXPECT_TRUE(orientationFromAccMag(acc, mag, B));
      const double b = angleBetween(B, at(truth, k)) / kDeg;
      sensorSum += a * a;
      sTot += a * a;
      sB += b * b;
      ++nTot;
      if (s.t[k] >= vs.repetitionsBegin() && s.t[k] <= vs.repetitionsEnd())
      {
        sRep += a * a;
        ++nRep;
      }
    }
    const double i6 = rmsInclination(q6, truth);
    s6 += i6 * i6 * n;
    e.worst = std::max(e.worst, std::sqrt(sensorSum / n));
  }
  e.total = std::sqrt(sTot / nTot);
  e.repetitions = std::sqrt(sRep / nRep);
  e.accMagOnly = std::sqrt(sB / nTot);
  e.inclination6D = std::sqrt(s6 / nTot);
  return e;
}
} // namespace

TEST(FusionTrust, VirtualSubjectIdealSensors)
{
  // The thesis's method leans on B (at human rates the gyroscope trust is
  // small: 100 deg/s gives 0.16), so its error is B's error under the linear
  // accelerations of the motion: large in the quick claps, a few degrees in the
  // repetitions, zero in the still phases (AtRestExactlyB). Thresholds are
  // the values measured here (60 Hz, 3 repetitions) with a margin of about 20 %;
  // any change of the method shows.
  struct Expect
  {
    sim::Task task;
    double total, repetitions;
  };
  for (const Expect& x : { Expect{ sim::Task::ShoulderAbduction, 19.5, 9.3 },
         Expect{ sim::Task::ElbowFlexion, 18.5, 3.2 }, Expect{ sim::Task::HipFlexion, 18.5, 3.8 } })
  {
    const TrialErrors e = trialErrors(subject(x.task, true));
    std::printf(
      "Trust, %s, ideal sensors: total RMSE %.2f deg (between claps %.2f, worst sensor %.2f; "
      "acc/mag alone %.2f), 6D inclination %.2f\n",
      sim::taskName(x.task).c_str(), e.total, e.repetitions, e.worst, e.accMagOnly,
      e.inclination6D);
    EXPECT_LT(e.total, x.total);
    EXPECT_LT(e.repetitions, x.repetitions);
    EXPECT_LT(e.total, e.accMagOnly); // the gyroscope helps
  }
}

TEST(FusionTrust, VirtualSubjectConsumerSensors)
{
  // Default error model (noise, bias, hard/soft iron, quantisation), no
  // calibration: B inherits the magnetometer's hard iron (up to tens of
  // degrees of heading). Measured 31.3 deg; threshold with margin.
  const TrialErrors e = trialErrors(subject(sim::Task::ShoulderAbduction, false));
  std::printf(
    "Trust, ShoulderAbduction, uncalibrated consumer sensors: total RMSE %.2f deg (worst %.2f), "
    "6D inclination %.2f\n",
    e.total, e.worst, e.inclination6D);
  EXPECT_LT(e.total, 40.0);
  EXPECT_LT(e.inclination6D, 15.0);
}
