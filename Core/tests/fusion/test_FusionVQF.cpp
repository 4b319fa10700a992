// SPDX-License-Identifier: BSD-3-Clause
// Tests of the VQF-type filter (online, offline, streaming) on virtual-subject
// data, whose true orientations (sensor-to-ENU) come from the subject's
// analytic pose, independent of the filter.
#include "imu/fusion/FusionVQF.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace imu;
using namespace imu::fusion;

namespace
{
constexpr double kRad2Deg = 180.0 / M_PI;

const Signal& sig(const SignalTable& t, const std::string& name)
{
  const Signal* s = t.find(name);
  if (!s)
  {
    throw std::runtime_error("no signal " + name);
  }
  return *s;
}

struct Trial
{
  std::vector<double> time, gyr, acc, mag, truth;
  Eigen::Vector3d gyroBias = Eigen::Vector3d::Zero();
  Samples samples(bool withMag = true) const
  {
    Samples s;
    s.n = time.size();
    s.time = time.data();
    s.gyr = gyr.data();
    s.acc = acc.data();
    s.mag = withMag ? mag.data() : nullptr;
    return s;
  }
};

/// One sensor of a simulated trial with a calibrated magnetometer (no hard or
/// soft iron; the default gyroscope bias, noise and drift stay).
Trial simulateTrial(const std::string& point, sim::Task task, int reps, double rate, unsigned seed,
  const Eigen::Vector3d& disturbance = Eigen::Vector3d::Zero(), double distStart = 0,
  double distEnd = 0)
{
  sim::Options o;
  o.task = task;
  o.repetitions = reps;
  o.samplingRate = rate;
  o.seed = seed;
  o.headingDeg = 30.0;
  o.errors.magHardIronStd = 0.0;
  o.errors.magSoftIronStd = 0.0;
  o.magnetic.disturbance = disturbance;
  o.magnetic.disturbanceStart = distStart;
  o.magnetic.disturbanceEnd = distEnd;
  const sim::Result r = sim::simulate(o);
  Trial t;
  t.time = r.imu.time;
  t.gyr = sig(r.imu, point + "_GYRO").values;
  t.acc = sig(r.imu, point + "_ACCEL").values;
  t.mag = sig(r.imu, point + "_MAGN").values;
  t.truth = sig(r.orientation, point + "_ORNT").values;
  for (const auto& tr : r.truth)
  {
    if (tr.point == point)
    {
      t.gyroBias = tr.gyroBias;
    }
  }
  return t;
}

struct Errors
{
  double total = 0, heading = 0, inclination = 0; // RMSE, degrees
  double maxHeading = 0;
  std::size_t count = 0;
};

/// BROAD's error definitions (e = q_est (x) q_true^-1) over [t0, t1).
Errors errors(const std::vector<double>& q, const Trial& t, double t0, double t1 = 1e300)
{
  Errors e;
  for (std::size_t i = 0; i < t.time.size(); ++i)
  {
    if (t.time[i] < t0 || t.time[i] >= t1 || !std::isfinite(q[4 * i]))
    {
      continue;
    }
    const Eigen::Quaterniond qe(q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]);
    const Eigen::Quaterniond qt(
      t.truth[4 * i], t.truth[4 * i + 1], t.truth[4 * i + 2], t.truth[4 * i + 3]);
    const Eigen::Quaterniond d = qe * qt.inverse();
    const double tot = 2.0 * std::acos(std::min(1.0, std::abs(d.w())));
    const double head = 2.0 * std::atan(std::abs(d.z() / d.w()));
    const double inc = 2.0 * std::acos(std::min(1.0, std::sqrt(d.w() * d.w() + d.z() * d.z())));
    e.total += tot * tot;
    e.heading += head * head;
    e.inclination += inc * inc;
    e.maxHeading = std::max(e.maxHeading, head * kRad2Deg);
    ++e.count;
  }
  if (e.count)
  {
    e.total = kRad2Deg * std::sqrt(e.total / e.count);
    e.heading = kRad2Deg * std::sqrt(e.heading / e.count);
    e.inclination = kRad2Deg * std::sqrt(e.inclination / e.count);
  }
  return e;
}

/// Inclination error only (heading-free: the angle between the true and
/// estimated vertical in sensor axes), for the 6D mode with arbitrary heading.
double inclinationRmse(const std::vector<double>& q, const Trial& t, double t0)
{
  double s = 0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < t.time.size(); ++i)
  {
    if (t.time[i] < t0)
    {
      continue;
    }
    const Eigen::Quaterniond qe(q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]);
    const Eigen::Quaterniond qt(
      t.truth[4 * i], t.truth[4 * i + 1], t.truth[4 * i + 2], t.truth[4 * i + 3]);
    const Eigen::Vector3d ze = qe.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d zt = qt.conjugate() * Eigen::Vector3d::UnitZ();
    const double a = std::atan2(ze.cross(zt).norm(), ze.dot(zt));
    s += a * a;
    ++m;
  }
  return kRad2Deg * std::sqrt(s / m);
}

const Trial& shoulderTrial()
{
  static const Trial t = simulateTrial("forearm_right", sim::Task::ShoulderAbduction, 10, 100.0, 3);
  return t;
}
} // namespace

TEST(FusionVQF, OnlineAccuracyOnVirtualSubject)
{
  const Trial& t = shoulderTrial();
  std::vector<double> q(4 * t.time.size());
  runVQF(t.samples(), VQFParams{}, q.data());
  const Errors e = errors(q, t, 5.0);
  ASSERT_GT(e.count, 3000u);
  EXPECT_LT(e.total, 1.5);
  EXPECT_LT(e.inclination, 0.8);
  EXPECT_LT(e.heading, 1.5);
}

TEST(FusionVQF, OfflineAccuracyAndStartOnVirtualSubject)
{
  const Trial& t = shoulderTrial();
  std::vector<double> qOn(4 * t.time.size()), qOff(4 * t.time.size());
  runVQF(t.samples(), VQFParams{}, qOn.data());
  runVQFOffline(t.samples(), VQFParams{}, qOff.data());
  const Errors on = errors(qOn, t, 5.0), off = errors(qOff, t, 5.0);
  EXPECT_LT(off.total, 1.0);
  EXPECT_LT(off.total, on.total);
  // the offline estimate knows the future: the first seconds are as good as the rest
  const Errors onStart = errors(qOn, t, 0.0, 5.0), offStart = errors(qOff, t, 0.0, 5.0);
  EXPECT_LT(offStart.total, 1.5);
  EXPECT_LT(offStart.total, onStart.total);
}

TEST(FusionVQF, RestBiasEstimateConvergesToSimulatedBias)
{
  // the pelvis is fixed in space in task A: its sensor is at rest throughout
  const Trial t = simulateTrial("pelvis", sim::Task::ShoulderAbduction, 10, 100.0, 5);
  VQFParams p;
  p.motionBiasEstEnabled = false;
  VQFStream f(p);
  std::size_t restSamples = 0;
  for (std::size_t i = 0; i < t.time.size(); ++i)
  {
    const double dt = i ? t.time[i] - t.time[i - 1] : t.time[1] - t.time[0];
    f.update(dt, &t.gyr[3 * i], &t.acc[3 * i], &t.mag[3 * i]);
    restSamples += f.rest();
  }
  EXPECT_GT(restSamples, t.time.size() / 2);
  double b[3];
  f.bias(b);
  ASSERT_GT(t.gyroBias.norm(), 0.003); // the default error model: about 0.5 deg/s per axis
  for (int c = 0; c < 3; ++c)
  {
    // truth at t = 0; the random walk moves it by about 3e-5 * sqrt(50 s) = 2e-4 rad/s
    EXPECT_NEAR(b[c], t.gyroBias[c], 1e-3) << "axis " << c;
  }
}

TEST(FusionVQF, MotionBiasEstimateReducesBiasError)
{
  const Trial& t = shoulderTrial();
  VQFParams p;
  p.restBiasEstEnabled = false;
  VQFStream f(p);
  for (std::size_t i = 0; i < t.time.size(); ++i)
  {
    const double dt = i ? t.time[i] - t.time[i - 1] : t.time[1] - t.time[0];
    f.update(dt, &t.gyr[3 * i], &t.acc[3 * i], nullptr);
  }
  double b[3];
  f.bias(b);
  const Eigen::Vector3d err = Eigen::Map<Eigen::Vector3d>(b) - t.gyroBias;
  // about 70 % of the bias is found in this one-minute trial (measured: error
  // 1.5e-3 of 4.5e-3 rad/s)
  EXPECT_LT(err.norm(), 0.5 * t.gyroBias.norm());
}

TEST(FusionVQF, SixDimensionalModeKeepsInclination)
{
  const Trial& t = shoulderTrial();
  std::vector<double> q(4 * t.time.size()), qOff(4 * t.time.size());
  runVQF(t.samples(false), VQFParams{}, q.data());
  runVQFOffline(t.samples(false), VQFParams{}, qOff.data());
  EXPECT_LT(inclinationRmse(q, t, 5.0), 0.8);
  EXPECT_LT(inclinationRmse(qOff, t, 5.0), 0.6);
  // without magnetometer the earth frame is the sensor's initial heading: the
  // first estimate has no rotation about the vertical beyond the tilt
  const Eigen::Quaterniond q0(q[0], q[1], q[2], q[3]);
  const Eigen::Vector3d x0 = q0 * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y0 = q0 * Eigen::Vector3d::UnitY();
  // (up to the first step's gyroscope rotation)
  EXPECT_NEAR(std::atan2(x0.y() - y0.x(), x0.x() + y0.y()), 0.0, 1e-3);
}

TEST(FusionVQF, MagneticDisturbanceIsRejected)
{
  // a 30 uT horizontal disturbance (larger than the horizontal earth field)
  // for 15 s in the middle of the trial
  const Trial t = simulateTrial("forearm_right", sim::Task::ShoulderAbduction, 10, 100.0, 3,
    Eigen::Vector3d(25.0, -15.0, 10.0), 20.0, 35.0);
  VQFParams on, off;
  off.magDistRejectionEnabled = false;
  std::vector<double> qOn(4 * t.time.size()), qOff(4 * t.time.size()), qSm(4 * t.time.size());
  runVQF(t.samples(), on, qOn.data());
  runVQF(t.samples(), off, qOff.data());
  runVQFOffline(t.samples(), on, qSm.data());
  const Errors eOn = errors(qOn, t, 20.0, 40.0), eOff = errors(qOff, t, 20.0, 40.0),
               eSm = errors(qSm, t, 20.0, 40.0);
  EXPECT_LT(eOn.maxHeading, 3.0);
  EXPECT_GT(eOff.maxHeading, 10.0);
  EXPECT_LT(eSm.maxHeading, 3.0);
}

TEST(FusionVQF, OfflineRejectsBentFieldByDipAtRest)
{
  // A field bent by a nearby magnet (BROAD trial 30's case): (4, -3, -3) uT added to
  // the earth field (0, 22, -42) for 15 s turns the heading by 11.9 deg, changes
  // the norm by 3.4 % and the dip by 4.3 deg, so the streams' fixed tests (10 %,
  // magDipTh 7 deg) pass it. The offline dip test against the trial's own
  // spread at rest (the still start) catches it.
  const Trial t = simulateTrial("forearm_right", sim::Task::ShoulderAbduction, 10, 100.0, 3,
    Eigen::Vector3d(4.0, -3.0, -3.0), 20.0, 35.0);
  VQFParams robust, fixedOnly;
  fixedOnly.magDipRobustK = 0.0;
  std::vector<double> qR(4 * t.time.size()), qF(4 * t.time.size());
  runVQFOffline(t.samples(), robust, qR.data());
  runVQFOffline(t.samples(), fixedOnly, qF.data());
  const Errors eR = errors(qR, t, 20.0, 35.0), eF = errors(qF, t, 20.0, 35.0);
  std::printf("bent field: heading RMSE %.2f deg (dip test at rest) / %.2f deg (fixed tests), "
              "max %.2f / %.2f\n",
    eR.heading, eF.heading, eR.maxHeading, eF.maxHeading);
  EXPECT_GT(eF.maxHeading, 5.0);
  EXPECT_LT(eR.maxHeading, 2.0);
  // and an undisturbed trial is not made worse
  const Trial u = shoulderTrial();
  std::vector<double> uR(4 * u.time.size()), uF(4 * u.time.size());
  runVQFOffline(u.samples(), robust, uR.data());
  runVQFOffline(u.samples(), fixedOnly, uF.data());
  EXPECT_LT(errors(uR, u, 0.0).total, errors(uF, u, 0.0).total + 0.1);
}

TEST(FusionVQF, OfflineStartsUprightForASensorUpsideDown)
{
  // The same trial with the sensor worn turned (readings M^T v, truth q M) so that at the
  // start its z axis points 170 deg from up: the smoother's strapdown frame must start
  // upright, else its inclination correction is near its 180 deg singularity and turns
  // the heading with the low-passed gravity's every wobble.
  const Trial t0 = shoulderTrial();
  const Eigen::Quaterniond q0(t0.truth[0], t0.truth[1], t0.truth[2], t0.truth[3]);
  const Eigen::Vector3d down170(std::sin(10.0 / kRad2Deg), 0.0, -std::cos(10.0 / kRad2Deg));
  const Eigen::Matrix3d M =
    Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), q0.conjugate() * down170)
      .toRotationMatrix();
  Trial t = t0;
  const std::size_t n = t.time.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    for (std::vector<double>* v : { &t.gyr, &t.acc, &t.mag })
    {
      const Eigen::Vector3d x =
        M.transpose() * Eigen::Vector3d((*v)[3 * i], (*v)[3 * i + 1], (*v)[3 * i + 2]);
      for (int c = 0; c < 3; ++c)
      {
        (*v)[3 * i + c] = x[c];
      }
    }
    const Eigen::Quaterniond q = Eigen::Quaterniond(t0.truth[4 * i], t0.truth[4 * i + 1],
                                   t0.truth[4 * i + 2], t0.truth[4 * i + 3]) *
      Eigen::Quaterniond(M);
    t.truth[4 * i] = q.w();
    t.truth[4 * i + 1] = q.x();
    t.truth[4 * i + 2] = q.y();
    t.truth[4 * i + 3] = q.z();
  }
  VQFParams p;
  std::vector<double> q(4 * n), qRef(4 * n);
  runVQFOffline(t.samples(), p, q.data());
  runVQFOffline(t0.samples(), p, qRef.data());
  const Errors e = errors(q, t, 0.0), eRef = errors(qRef, t0, 0.0);
  std::printf(
    "upside down: offline total RMSE %.2f deg, max heading %.2f deg (upright: %.2f / %.2f)\n",
    e.total, e.maxHeading, eRef.total, eRef.maxHeading);
  // as good as upright (before the fix: 0.74 / 1.80 deg against 0.58 / 1.02)
  EXPECT_LT(e.total, eRef.total + 0.05);
  EXPECT_LT(e.maxHeading, eRef.maxHeading + 0.3);
}

TEST(FusionVQF, NanGapHeldAndRecovered)
{
  Trial t = shoulderTrial();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t gapBegin = 0, gapEnd = 0;
  for (std::size_t i = 0; i < t.time.size(); ++i)
  {
    if (t.time[i] >= 15.0 && t.time[i] < 16.0)
    {
      if (!gapBegin)
      {
        gapBegin = i;
      }
      gapEnd = i + 1;
      t.gyr[3 * i + 1] = nan;
    }
  }
  std::vector<double> q(4 * t.time.size()), qOff(4 * t.time.size());
  runVQF(t.samples(), VQFParams{}, q.data());
  runVQFOffline(t.samples(), VQFParams{}, qOff.data());
  for (std::size_t i = 0; i < t.time.size(); ++i)
  {
    const bool gap = i >= gapBegin && i < gapEnd;
    for (int c = 0; c < 4; ++c)
    {
      EXPECT_EQ(std::isnan(q[4 * i + c]), gap) << i;
      EXPECT_EQ(std::isnan(qOff[4 * i + c]), gap) << i;
    }
  }
  // the motion in the gap (up to 1 s of an arm movement) is lost; the
  // estimate recovers through the accelerometer and magnetometer
  EXPECT_LT(errors(q, t, 40.0).total, 2.0);
  EXPECT_LT(errors(qOff, t, 40.0).total, 2.0);
}

TEST(FusionVQF, StreamEqualsBatchBitForBit)
{
  const Trial& t = shoulderTrial();
  std::vector<double> q(4 * t.time.size());
  runVQF(t.samples(), VQFParams{}, q.data());
  VQFStream f;
  for (std::size_t i = 0; i < t.time.size(); ++i)
  {
    const double dt = i ? t.time[i] - t.time[i - 1] : t.time[1] - t.time[0];
    f.update(dt, &t.gyr[3 * i], &t.acc[3 * i], &t.mag[3 * i]);
    double qs[4];
    f.quaternion(qs);
    ASSERT_EQ(std::memcmp(qs, &q[4 * i], sizeof qs), 0) << "sample " << i;
  }
}

TEST(FusionVQF, NonUniformTimeUsesActualStep)
{
  // drop two of every five samples: steps of 10 and 30 ms
  const Trial& full = shoulderTrial();
  Trial t;
  for (std::size_t i = 0; i < full.time.size(); ++i)
  {
    if (i % 5 == 1 || i % 5 == 3)
    {
      continue;
    }
    t.time.push_back(full.time[i]);
    for (int c = 0; c < 3; ++c)
    {
      t.gyr.push_back(full.gyr[3 * i + c]);
      t.acc.push_back(full.acc[3 * i + c]);
      t.mag.push_back(full.mag[3 * i + c]);
    }
    for (int c = 0; c < 4; ++c)
    {
      t.truth.push_back(full.truth[4 * i + c]);
    }
  }
  std::vector<double> q(4 * t.time.size());
  runVQF(t.samples(), VQFParams{}, q.data());
  EXPECT_LT(errors(q, t, 5.0).total, 2.0);
  // the same data with a wrong, uniform time axis drifts far more
  Trial wrong = t;
  for (std::size_t i = 0; i < wrong.time.size(); ++i)
  {
    wrong.time[i] = 0.01 * double(i);
  }
  std::vector<double> qw(4 * t.time.size());
  runVQF(wrong.samples(), VQFParams{}, qw.data());
  EXPECT_GT(errors(qw, t, 5.0, 30.0).total, 3.0 * errors(q, t, 5.0, 30.0).total);
}

TEST(FusionVQF, BadInput)
{
  VQFParams p;
  p.tauAcc = 0.0;
  EXPECT_THROW(VQFStream{ p }, std::invalid_argument);
  Samples s;
  s.n = 3;
  std::vector<double> q(12);
  EXPECT_THROW(runVQF(s, VQFParams{}, q.data()), std::invalid_argument);
  // non-increasing time and non-finite rows give NaN rows, never a crash
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double time[4] = { 0.0, 0.01, 0.01, 0.03 };
  const double gyr[12] = { 0, 0, 0, 0, 0, 0, 0, 0, 0, nan, 0, 0 };
  const double acc[12] = { 0, 0, 9.8, 0, 0, 9.8, 0, 0, 9.8, 0, 0, 9.8 };
  const double mag[12] = { 0, 20, -40, 0, 20, -40, 1e308, 1e308, 1e308, 0, 20, -40 };
  s.n = 4;
  s.time = time;
  s.gyr = gyr;
  s.acc = acc;
  s.mag = mag;
  std::vector<double> out(16);
  runVQF(s, VQFParams{}, out.data());
  EXPECT_TRUE(std::isfinite(out[0]) && std::isfinite(out[4]));
  EXPECT_TRUE(std::isnan(out[8]) && std::isnan(out[12]));
  runVQFOffline(s, VQFParams{}, out.data());
  EXPECT_TRUE(std::isfinite(out[0]) && std::isfinite(out[4]));
  EXPECT_TRUE(std::isnan(out[8]) && std::isnan(out[12]));
  // at rest, level, field to the North: identity
  EXPECT_NEAR(std::abs(out[0]), 1.0, 1e-9);
}
