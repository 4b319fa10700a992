// SPDX-License-Identifier: BSD-3-Clause
// Sensor calibration against independent references: the virtual subject's
// true sensor errors (imu::sim::SensorTruth), analytic centres, hand-worked
// corrections and hand-typed JSON files. Expected values never come from the
// code under test.
//
// The virtual subject has no "calibration" task (the sensors are strapped on
// the body), so the magnetometer calibration recording is made here: a smooth
// random tumbling (integrated sums of sines) seen through exactly the
// subject's model m = S (R^T m_earth) + h + noise, quantised to its LSB, with
// the subject's true S and h for each of its 16 sensors.
#include "imu/conditioning/Calibration.h"
#include "imu/sim/VirtualSubject.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/stat.h>
#include <filesystem>
#include <future>
#include <chrono>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace imu;
using namespace imu::calib;

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Smooth random rotation trajectory: angular velocity (sensor axes) a sum of
/// three sines per axis, integrated exactly per step (R <- R exp(w dt)).
/// `planar`: rotation about the earth's vertical only (sensor z kept up).
struct Trajectory
{
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> omega;
};

Trajectory tumble(unsigned seed, std::size_t n, double fs, bool planar, double stillSeconds = 0.0)
{
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> freq(0.05, 0.35), phase(0.0, 2.0 * M_PI), amp(0.6, 1.4);
  double f[3][3], p[3][3], a[3][3];
  for (int ax = 0; ax < 3; ++ax)
  {
    for (int k = 0; k < 3; ++k)
    {
      f[ax][k] = freq(rng);
      p[ax][k] = phase(rng);
      a[ax][k] = amp(rng);
    }
  }
  Trajectory tr;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const double dt = 1.0 / fs;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double t = static_cast<double>(i) * dt;
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    if (t >= stillSeconds)
    {
      for (int ax = 0; ax < 3; ++ax)
      {
        for (int k = 0; k < 3; ++k)
        {
          w[ax] += a[ax][k] * std::sin(2.0 * M_PI * f[ax][k] * (t - stillSeconds) + p[ax][k]);
        }
      }
      if (planar)
      {
        w = Eigen::Vector3d(0.0, 0.0, 1.0 + 0.3 * std::sin(0.5 * t));
      }
    }
    tr.R.push_back(R);
    tr.omega.push_back(w);
    const double angle = w.norm() * dt;
    if (angle > 0.0)
    {
      R = R * Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix();
    }
  }
  return tr;
}

double quantise(double v, double lsb)
{
  return lsb > 0.0 ? lsb * std::round(v / lsb) : v;
}

/// Magnetometer samples of a trajectory through the subject's error model.
std::vector<Eigen::Vector3d> magnetometer(const Trajectory& tr, const Eigen::Vector3d& earth,
  const Eigen::Matrix3d& S, const Eigen::Vector3d& h, double noise, double lsb, unsigned seed)
{
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Vector3d> m;
  for (const auto& R : tr.R)
  {
    Eigen::Vector3d v = S * (R.transpose() * earth) + h;
    for (int c = 0; c < 3; ++c)
    {
      v[c] = quantise(v[c] + noise * normal(rng), lsb);
    }
    m.push_back(v);
  }
  return m;
}

double stdOfNorms(const std::vector<Eigen::Vector3d>& v)
{
  double s = 0.0, s2 = 0.0;
  for (const auto& x : v)
  {
    s += x.norm();
  }
  const double mean = s / static_cast<double>(v.size());
  for (const auto& x : v)
  {
    s2 += (x.norm() - mean) * (x.norm() - mean);
  }
  return std::sqrt(s2 / static_cast<double>(v.size() - 1));
}

/// A table with one point's signals from sample vectors.
SignalTable tableOf(const std::string& point, double fs, const std::vector<Eigen::Vector3d>* accel,
  const std::vector<Eigen::Vector3d>* gyro, const std::vector<Eigen::Vector3d>* magn)
{
  SignalTable t;
  std::size_t n = accel ? accel->size() : gyro ? gyro->size() : magn->size();
  for (std::size_t i = 0; i < n; ++i)
  {
    t.time.push_back(static_cast<double>(i) / fs);
  }
  t.samplingFrequency = fs;
  auto add = [&](const char* type, const char* unit, const std::vector<Eigen::Vector3d>* v)
  {
    if (!v)
    {
      return;
    }
    Signal& s = t.addSignal(point, type, unit, { "x", "y", "z" });
    for (std::size_t i = 0; i < n; ++i)
    {
      for (int c = 0; c < 3; ++c)
      {
        s.at(i, c) = (*v)[i][c];
      }
    }
  };
  add("ACCEL", "m/s^2", accel);
  add("GYRO", "rad/s", gyro);
  add("MAGN", "uT", magn);
  return t;
}

sim::Options subjectOptions(sim::Task task, unsigned seed)
{
  sim::Options o;
  o.task = task;
  o.repetitions = 2;
  o.seed = seed;
  o.samplingRate = 60.0;
  return o;
}

/// The true still intervals of each sensor of a virtual-subject trial: runs
/// of samples whose true angular rate is below 1e-3 rad/s and true
/// acceleration below 1e-2 m/s^2 (from the subject's analytic kinematics).
std::vector<std::vector<std::pair<double, double>>> trueStill(
  const sim::VirtualSubject& vs, const std::vector<double>& time)
{
  std::vector<std::vector<std::pair<double, double>>> out(vs.sensorCount());
  std::vector<double> runStart(vs.sensorCount(), -1.0);
  for (std::size_t k = 0; k <= time.size(); ++k)
  {
    const bool end = k == time.size();
    const auto kin =
      end ? std::vector<sim::VirtualSubject::SensorKinematics>() : vs.sensors(time[k]);
    for (int i = 0; i < vs.sensorCount(); ++i)
    {
      const bool still =
        !end && kin[i].angularVelocity.norm() < 1e-3 && kin[i].acceleration.norm() < 1e-2;
      if (still && runStart[i] < 0.0)
      {
        runStart[i] = time[k];
      }
      else if (!still && runStart[i] >= 0.0)
      {
        out[i].emplace_back(runStart[i], time[k - 1]);
        runStart[i] = -1.0;
      }
    }
  }
  return out;
}
}

TEST(Calibration, MethodNamesRoundTrip)
{
  MagnetometerMethod m;
  EXPECT_TRUE(parseMethod("Ellipsoid", m));
  EXPECT_EQ(m, MagnetometerMethod::Ellipsoid);
  EXPECT_TRUE(parseMethod("MinMax", m));
  EXPECT_EQ(m, MagnetometerMethod::MinMax);
  EXPECT_FALSE(parseMethod("ellipsoid", m));
  GyroscopeMethod g;
  EXPECT_TRUE(parseMethod("TimeWindow", g));
  EXPECT_EQ(g, GyroscopeMethod::TimeWindow);
  AccelerometerMethod a;
  EXPECT_TRUE(parseMethod("MultiPosition", a));
  EXPECT_FALSE(parseMethod("Multi-position", a));
}

TEST(Calibration, CoverageOfAxesAndFullSphere)
{
  // The six axis directions fall in six distinct cells of the 8 x 16 partition
  // (worked out by hand: +-z in the polar bands, +-x and +-y in band 4 at
  // longitudes 0, pi, pi/2, -pi/2): 6 / 128.
  const std::vector<Eigen::Vector3d> axes = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 2, 0 }, { 0, -1, 0 },
    { 0, 0, 3 }, { 0, 0, -1 }, { 0, 0, 0 }, { kNaN, 0, 0 } };
  EXPECT_DOUBLE_EQ(sphereCoverage(axes, 8, 16), 6.0 / 128.0);
  // One point at the centre of every cell: coverage 1 (z at band centres,
  // longitude at sector centres).
  std::vector<Eigen::Vector3d> all;
  for (int b = 0; b < 8; ++b)
  {
    for (int s = 0; s < 16; ++s)
    {
      const double z = -1.0 + (b + 0.5) * 2.0 / 8.0;
      const double phi = -M_PI + (s + 0.5) * 2.0 * M_PI / 16.0;
      const double r = std::sqrt(1.0 - z * z);
      all.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
  }
  EXPECT_DOUBLE_EQ(sphereCoverage(all, 8, 16), 1.0);
  all.pop_back();
  EXPECT_DOUBLE_EQ(sphereCoverage(all, 8, 16), 127.0 / 128.0);
}

TEST(Calibration, MinMaxEqualsAnalyticCentreForFullCoverage)
{
  // Noiseless, point-symmetric shapes sampled densely and symmetrically
  // (Fibonacci sphere plus the antipode of each point, plus the six extremes
  // of a sphere): (min + max) / 2 is exactly the centre.
  const Eigen::Vector3d h(12.5, -7.25, 30.0);
  const double R = 47.0;
  std::vector<Eigen::Vector3d> m;
  const int n = 4000;
  for (int i = 0; i < n; ++i)
  {
    const double z = 1.0 - (i + 0.5) * 2.0 / n;
    const double phi = i * M_PI * (3.0 - std::sqrt(5.0));
    const double r = std::sqrt(1.0 - z * z);
    const Eigen::Vector3d d(r * std::cos(phi), r * std::sin(phi), z);
    m.push_back(h + R * d);
    m.push_back(h - R * d);
  }
  for (int c = 0; c < 3; ++c)
  {
    m.push_back(h + R * Eigen::Vector3d::Unit(c));
    m.push_back(h - R * Eigen::Vector3d::Unit(c));
  }
  MagnetometerOptions opt;
  const MagnetometerCalibration c = fitMinMax(m, opt);
  EXPECT_EQ(c.method, MagnetometerMethod::MinMax);
  EXPECT_NEAR((c.offset - h).norm(), 0.0, 1e-12);
  EXPECT_TRUE(c.matrix.isIdentity(0.0));
  EXPECT_NEAR(c.minimum.x(), h.x() - R, 1e-12);
  EXPECT_NEAR(c.maximum.z(), h.z() + R, 1e-12);
  EXPECT_NEAR(c.fieldMagnitude, R, 1e-9); // every |m - h| is R
  EXPECT_NEAR(c.residual, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(c.coverage, 1.0);

  // A tilted soft-iron ellipsoid is still point-symmetric about h.
  const Eigen::Matrix3d D =
    (Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix() *
      Eigen::Vector3d(1.1, 0.95, 0.9).asDiagonal() *
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix().transpose());
  std::vector<Eigen::Vector3d> e;
  for (std::size_t i = 0; i + 6 < m.size(); ++i)
  {
    e.push_back(h + D * (m[i] - h));
  }
  const MagnetometerCalibration ce = fitMinMax(e, opt);
  // Extremes of a densely (not exactly) sampled ellipsoid: symmetric pairs
  // give the exact centre although min and max themselves are approximate.
  EXPECT_NEAR((ce.offset - h).norm(), 0.0, 1e-9);
  EXPECT_THROW(fitMinMax({ h }, opt), CalibrationError);
}

TEST(Calibration, EllipsoidRecoversVirtualSubjectDistortion)
{
  // The subject's 16 sensors with its default (consumer MEMS) error model:
  // hard iron ~ N(0, 10 uT), soft iron I + E, E ~ N(0, 0.02), noise 0.3 uT,
  // LSB 0.15 uT. A 60 s tumbling at 60 Hz (3600 samples) per sensor.
  const sim::Options so = subjectOptions(sim::Task::ShoulderAbduction, 11);
  const sim::VirtualSubject vs(so);
  const Eigen::Vector3d earth = so.magnetic.earthField();
  const double noise = so.errors.magNoiseStd;
  ASSERT_EQ(vs.sensorCount(), 16);
  double worstOffset = 0.0, worstMatrix = 0.0;
  for (int i = 0; i < vs.sensorCount(); ++i)
  {
    const sim::SensorTruth& tr = vs.truth()[i];
    const Trajectory traj = tumble(100 + i, 3600, 60.0, false);
    const auto m =
      magnetometer(traj, earth, tr.magSoftIron, tr.magHardIron, noise, so.errors.magLSB, 200 + i);
    MagnetometerOptions opt;
    opt.fieldMagnitude = earth.norm();
    const MagnetometerCalibration c = fitEllipsoid(m, opt);
    EXPECT_EQ(c.method, MagnetometerMethod::Ellipsoid);
    // Tolerances: offset 0.1 uT, matrix entries 0.002 (0.2 % of S^-1).
    // Observed on these 16 sensors: at most 0.02 uT and 0.0007; noise / sqrt(N)
    // is 0.005 uT, and the algebraic fit has a small noise-induced bias.
    const Eigen::Matrix3d expected = tr.magSoftIron.inverse();
    const double dOff = (c.offset - tr.magHardIron).cwiseAbs().maxCoeff();
    const double dMat = (c.matrix - expected).cwiseAbs().maxCoeff();
    worstOffset = std::max(worstOffset, dOff);
    worstMatrix = std::max(worstMatrix, dMat);
    EXPECT_LT(dOff, 0.1) << tr.point;
    EXPECT_LT(dMat, 0.002) << tr.point;
    // The corrected norm is constant to within the noise: the radial noise
    // std is the per-axis std (0.3 uT, quantisation adds 0.043 in quadrature).
    std::vector<Eigen::Vector3d> corrected;
    for (const auto& v : m)
    {
      corrected.push_back(c.matrix * (v - c.offset));
    }
    const double sdCorr = stdOfNorms(corrected);
    EXPECT_GT(sdCorr, 0.8 * noise) << tr.point;
    EXPECT_LT(sdCorr, 1.2 * noise) << tr.point;
    EXPECT_LT(c.residual, 1.2 * noise) << tr.point;
    EXPECT_GT(stdOfNorms(m), 5.0 * noise) << tr.point; // the raw norm is far from constant
    EXPECT_GT(c.coverage, 0.85) << tr.point;
    EXPECT_EQ(c.samples, m.size());
  }
  std::cout << "worst offset error " << worstOffset << " uT, worst matrix error " << worstMatrix
            << "\n";

  // Automatic radius: det S = 1 (volume kept), same shape.
  const sim::SensorTruth& tr = vs.truth()[0];
  const auto m = magnetometer(tumble(7, 3600, 60.0, false), earth, tr.magSoftIron, tr.magHardIron,
    noise, so.errors.magLSB, 8);
  const MagnetometerCalibration a = fitEllipsoid(m, MagnetometerOptions());
  EXPECT_NEAR(a.matrix.determinant(), 1.0, 1e-9);
  const Eigen::Matrix3d shape =
    tr.magSoftIron.inverse() / std::cbrt(tr.magSoftIron.inverse().determinant());
  EXPECT_LT((a.matrix - shape).cwiseAbs().maxCoeff(), 0.005);
}

TEST(Calibration, EllipsoidFitRefusesTooFewOrPlanarSamples)
{
  MagnetometerOptions opt;
  EXPECT_THROW(fitEllipsoid({ { 1, 2, 3 }, { 3, 2, 1 } }, opt), CalibrationError);
  // All samples on one circle (rotation about one axis): no ellipsoid.
  const Eigen::Vector3d earth(0, 22, -42);
  const auto m = magnetometer(tumble(3, 1200, 60.0, true), earth, Eigen::Matrix3d::Identity(),
    Eigen::Vector3d(5, 5, 5), 0.3, 0.15, 4);
  bool refused = false;
  try
  {
    const MagnetometerCalibration c = fitEllipsoid(m, opt);
    // If a quadric happens to pass, its coverage must reveal the problem.
    EXPECT_LT(c.coverage, 0.25);
  }
  catch (const CalibrationError& e)
  {
    refused = true;
    EXPECT_NE(std::string(e.what()).find("directions"), std::string::npos) << e.what();
  }
  std::cout << "planar ellipsoid fit refused: " << refused << "\n";
}

TEST(Calibration, PlanarRotationGivesLowCoverageWarning)
{
  const Eigen::Vector3d earth(0, 22, -42);
  const Trajectory traj = tumble(5, 1800, 60.0, true);
  const auto m =
    magnetometer(traj, earth, Eigen::Matrix3d::Identity(), Eigen::Vector3d(3, -4, 8), 0.3, 0.15, 6);
  SignalTable t = tableOf("forearm_left", 60.0, nullptr, nullptr, &m);
  Options o;
  o.magnetometer = MagnetometerMethod::MinMax;
  o.gyroscope = GyroscopeMethod::None;
  const Calibration c = calibrate(t, o);
  ASSERT_EQ(c.sensors.size(), 1u);
  const SensorCalibration& s = c.sensors[0];
  EXPECT_EQ(s.magn.method, MagnetometerMethod::MinMax);
  // The field direction in sensor axes stays on one cone about z, so min/max
  // centres z on its constant value: the corrected directions lie on the
  // equator, spread by the noise over the two bands next to it (32 of 128 cells).
  EXPECT_LE(s.magn.coverage, 32.0 / 128.0 + 1e-12);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("forearm_left"), std::string::npos) << s.warnings[0];
  EXPECT_NE(s.warnings[0].find("covers only"), std::string::npos) << s.warnings[0];

  // With the ellipsoid method: either refused (a warning naming the sensor,
  // magnetometer left uncorrected) or accepted with a low-coverage warning.
  o.magnetometer = MagnetometerMethod::Ellipsoid;
  const Calibration e = calibrate(t, o);
  ASSERT_EQ(e.sensors[0].warnings.size(), 1u);
  EXPECT_NE(e.sensors[0].warnings[0].find("forearm_left"), std::string::npos);

  // A full tumbling gives no warning.
  const auto full = magnetometer(tumble(9, 1800, 60.0, false), earth, Eigen::Matrix3d::Identity(),
    Eigen::Vector3d(3, -4, 8), 0.3, 0.15, 6);
  const Calibration f = calibrate(tableOf("forearm_left", 60.0, nullptr, nullptr, &full), o);
  EXPECT_TRUE(f.sensors[0].warnings.empty());
  EXPECT_GT(f.sensors[0].magn.coverage, o.magn.minimumCoverage);
}

TEST(Calibration, StillDetectionFindsTheSubjectsStillPhases)
{
  const sim::Options so = subjectOptions(sim::Task::ShoulderAbduction, 3);
  const sim::VirtualSubject vs(so);
  const sim::Result r = sim::simulate(so);
  const auto still = trueStill(vs, r.imu.time);
  const StillOptions opt;
  int armSensors = 0;
  for (int i = 0; i < vs.sensorCount(); ++i)
  {
    const std::string name = vs.sensorName(i);
    const Signal* g = r.imu.find(name + "_GYRO");
    const Signal* a = r.imu.find(name + "_ACCEL");
    ASSERT_TRUE(g && a);
    ASSERT_FALSE(still[i].empty()) << name;
    // Every sensor is truly still for the first 2 s (before the clap).
    EXPECT_EQ(still[i].front().first, 0.0) << name;
    EXPECT_GE(still[i].front().second, 1.95) << name;
    const StillDetection d =
      detectStill(g->values.data(), a->values.data(), 0, r.imu.rows(), 60.0, opt);
    ASSERT_FALSE(d.segments.empty()) << name;
    EXPECT_EQ(d.segments.front().first, 0u) << name;
    const double end = r.imu.time[d.segments.front().second - 1];
    const double trueEnd = still[i].front().second;
    // The detected first period ends near the true one: up to the half window
    // (0.25 s) plus the smooth step's flat onset before it, never much after.
    EXPECT_GT(end, std::min(trueEnd, 2.0) - 0.45) << name;
    EXPECT_LT(end, trueEnd + 0.35) << name;
    if (trueEnd < 2.5)
    {
      ++armSensors; // moves in the clap
    }
    // Every detected still sample lies in a true still interval widened by
    // 0.35 s (the smooth steps start and end very flat).
    for (std::size_t k = 0; k < d.still.size(); ++k)
    {
      if (!d.still[k])
      {
        continue;
      }
      const double t = r.imu.time[k];
      bool inside = false;
      for (const auto& iv : still[i])
      {
        inside = inside || (t >= iv.first - 0.35 && t <= iv.second + 0.35);
      }
      EXPECT_TRUE(inside) << name << " still at t = " << t;
      if (!inside)
      {
        break;
      }
    }
    // Every true still interval of at least 1.5 s is mostly detected.
    for (const auto& iv : still[i])
    {
      if (iv.second - iv.first < 1.5)
      {
        continue;
      }
      std::size_t in = 0, hit = 0;
      for (std::size_t k = 0; k < d.still.size(); ++k)
      {
        const double t = r.imu.time[k];
        if (t >= iv.first && t <= iv.second)
        {
          ++in;
          hit += d.still[k];
        }
      }
      EXPECT_GT(static_cast<double>(hit), 0.6 * static_cast<double>(in))
        << name << " [" << iv.first << ", " << iv.second << "]";
    }
  }
  EXPECT_GE(armSensors, 8); // the test saw real motion (arms, trunk, head side)

  // Quiet standing: the sway (about 0.5 deg below 0.6 Hz) is far below the
  // thresholds, so the start counts as still from t = 0 for at least 1.5 s.
  const sim::Options qo = subjectOptions(sim::Task::QuietStanding, 3);
  const sim::Result q = sim::simulate(qo);
  for (const auto& name : { std::string("pelvis"), std::string("hand_right") })
  {
    const Signal* g = q.imu.find(name + "_GYRO");
    const Signal* a = q.imu.find(name + "_ACCEL");
    ASSERT_TRUE(g && a) << name;
    const StillDetection d =
      detectStill(g->values.data(), a->values.data(), 0, q.imu.rows(), 60.0, opt);
    ASSERT_FALSE(d.segments.empty()) << name;
    EXPECT_EQ(d.segments.front().first, 0u) << name;
    EXPECT_GT(q.imu.time[d.segments.front().second - 1], 1.5) << name;
  }
}

TEST(Calibration, StillDetectionRejectsNaNWindows)
{
  std::vector<double> g(3 * 200, 0.001), a(3 * 200, 0.0);
  for (std::size_t i = 0; i < 200; ++i)
  {
    a[3 * i + 2] = 9.81;
  }
  g[3 * 100 + 1] = kNaN;
  StillOptions opt;
  opt.window = 0.2; // 10 samples at 50 Hz: half window 5
  const StillDetection d = detectStill(g.data(), a.data(), 0, 200, 50.0, opt);
  EXPECT_FALSE(d.still[100]);
  EXPECT_FALSE(d.still[95]);
  EXPECT_TRUE(d.still[94]);
  EXPECT_TRUE(d.still[106]);
  ASSERT_EQ(d.segments.size(), 2u); // [0, 95) and [106, 200): 1.9 s and 1.88 s
  EXPECT_EQ(d.segments[0].second, 95u);
  EXPECT_EQ(d.segments[1].first, 106u);
}

TEST(Calibration, GyroBiasFromTheSubjectsStillStart)
{
  const sim::Options so = subjectOptions(sim::Task::ShoulderAbduction, 5);
  const sim::Result r = sim::simulate(so);
  Options o;
  o.magnetometer = MagnetometerMethod::None;
  o.gyroscope = GyroscopeMethod::AutoStill;
  const Calibration c = calibrate(r.imu, o);
  ASSERT_EQ(c.sensors.size(), r.truth.size());
  const double sigma = so.errors.gyroNoiseDensity * std::sqrt(so.samplingRate); // per-sample std
  for (std::size_t i = 0; i < r.truth.size(); ++i)
  {
    const SensorCalibration& s = c.sensors[i];
    ASSERT_EQ(s.point, r.truth[i].point);
    EXPECT_EQ(s.gyro.method, GyroscopeMethod::AutoStill);
    EXPECT_TRUE(s.warnings.empty());
    ASSERT_GT(s.gyro.samples, 60u);
    EXPECT_NEAR(s.gyro.windowStart, 0.0, 1e-12);
    // Mean of N samples: error std sigma / sqrt(N); the bias random walk
    // moves the mean by about walk * sqrt(T / 3) (T about 2 s, 3e-5 rad/s/sqrt(s)).
    const double T = s.gyro.windowEnd - s.gyro.windowStart;
    const double tol = 4.0 * sigma / std::sqrt(static_cast<double>(s.gyro.samples)) +
      4.0 * so.errors.gyroBiasRandomWalk * std::sqrt(T);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(s.gyro.offset[k], r.truth[i].gyroBias[k], tol) << s.point << " axis " << k;
      // The still samples' spread is the noise plus quantisation (LSB^2 / 12).
      const double expectedStd =
        std::sqrt(sigma * sigma + so.errors.gyroLSB * so.errors.gyroLSB / 12.0);
      EXPECT_NEAR(s.gyro.noiseStd[k], expectedStd, 0.25 * expectedStd) << s.point;
    }
  }
  // Applying it leaves zero mean rate in the still start.
  SignalTable t = r.imu;
  const auto changed = apply(c, t);
  EXPECT_EQ(changed.size(), 16u); // the 16 GYRO signals
  const Signal* g = t.find("pelvis_GYRO");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < 90; ++k)
  {
    mean += Eigen::Vector3d(g->at(k, 0), g->at(k, 1), g->at(k, 2));
  }
  EXPECT_LT((mean / 90.0).norm(), 4.0 * sigma / std::sqrt(90.0) * std::sqrt(3.0));
}

TEST(Calibration, GyroTimeWindowStillAcceptedMovedRefused)
{
  const sim::Options so = subjectOptions(sim::Task::ShoulderAbduction, 5);
  const sim::Result r = sim::simulate(so);
  Options o;
  o.magnetometer = MagnetometerMethod::None;
  o.gyroscope = GyroscopeMethod::TimeWindow;
  o.windowStart = 0.2;
  o.windowEnd = 1.6;
  const Calibration c = calibrate(r.imu, o);
  const double sigma = so.errors.gyroNoiseDensity * std::sqrt(so.samplingRate);
  for (std::size_t i = 0; i < r.truth.size(); ++i)
  {
    const auto& s = c.sensors[i];
    EXPECT_EQ(s.gyro.method, GyroscopeMethod::TimeWindow);
    EXPECT_EQ(s.gyro.samples, 85u); // rows 12 .. 96 (t = 0.2 .. 1.6 s at 60 Hz)
    EXPECT_NEAR(s.gyro.windowStart, 0.2, 1e-9);
    EXPECT_NEAR(s.gyro.windowEnd, 1.6, 1e-9);
    const double tol =
      4.0 * sigma / std::sqrt(85.0) + 4.0 * so.errors.gyroBiasRandomWalk * std::sqrt(1.6);
    EXPECT_LT((s.gyro.offset - r.truth[i].gyroBias).cwiseAbs().maxCoeff(), tol) << s.point;
  }
  // The window [1, 4] s holds the clap (2 s to 2.8 s): refused.
  o.windowStart = 1.0;
  o.windowEnd = 4.0;
  try
  {
    calibrate(r.imu, o);
    ADD_FAILURE() << "a window with motion was accepted";
  }
  catch (const CalibrationError& e)
  {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("moved"), std::string::npos) << msg;
    EXPECT_NE(msg.find("[1, 4] s"), std::string::npos) << msg;
    EXPECT_NE(msg.find("rad/s"), std::string::npos) << msg;
    // The message starts with the sensor that moved (the first in table
    // order whose sensor moves in the clap; the pelvis and legs stay still).
    bool named = false;
    for (const auto& tr : r.truth)
    {
      named = named || msg.rfind(tr.point + ": ", 0) == 0;
    }
    EXPECT_TRUE(named) << msg;
    EXPECT_NE(msg.rfind("pelvis", 0), 0u) << msg;
  }
  o.windowStart = 500.0;
  o.windowEnd = 501.0;
  EXPECT_THROW(calibrate(r.imu, o), CalibrationError);
  o.windowStart = 2.0;
  o.windowEnd = 1.0;
  EXPECT_THROW(calibrate(r.imu, o), CalibrationError);
}

TEST(Calibration, AccelerometerMultiPosition)
{
  // Eight still orientations (each axis up and down, two diagonals), 2 s each,
  // joined by 1 s smooth turns, at 100 Hz. Raw a = D f + b + noise with f the
  // specific force R^T (0, 0, g) of a sensor turned about its centre.
  const double g = 9.80665, fs = 100.0;
  const Eigen::Vector3d b(0.05, -0.08, 0.12);
  const Eigen::Vector3d D(1.02, 0.98, 1.01);
  std::vector<Eigen::Quaterniond> q = {
    Eigen::Quaterniond::Identity(),
    Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
    Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())),
    Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX())),
    Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
    Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())),
    Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d(1, 1, 0).normalized())),
    Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d(-1, 1, 1).normalized())),
  };
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double noiseA = 2.0e-3 * std::sqrt(fs), noiseG = 1.75e-4 * std::sqrt(fs);
  std::vector<Eigen::Vector3d> acc, gyr;
  auto sample = [&](const Eigen::Quaterniond& qq, const Eigen::Vector3d& w)
  {
    const Eigen::Vector3d f = qq.toRotationMatrix().transpose() * Eigen::Vector3d(0, 0, g);
    Eigen::Vector3d a = D.asDiagonal() * f + b, ww = w;
    for (int c = 0; c < 3; ++c)
    {
      a[c] += noiseA * normal(rng);
      ww[c] += noiseG * normal(rng);
    }
    acc.push_back(a);
    gyr.push_back(ww);
  };
  for (std::size_t p = 0; p < q.size(); ++p)
  {
    for (int k = 0; k < 200; ++k)
    {
      sample(q[p], Eigen::Vector3d::Zero());
    }
    if (p + 1 < q.size())
    {
      const Eigen::AngleAxisd turn(q[p].inverse() * q[p + 1]);
      for (int k = 0; k < 100; ++k)
      {
        const double u = (k + 0.5) / 100.0;
        const double s = 0.5 - 0.5 * std::cos(M_PI * u),
                     ds = 0.5 * M_PI * std::sin(M_PI * u); // per unit u
        sample(q[p].slerp(s, q[p + 1]),
          turn.axis() * turn.angle() * ds); // rate in sensor axes, rad/s (1 s turn)
      }
    }
  }
  SignalTable t = tableOf("shank_right", fs, &acc, &gyr, nullptr);
  Options o;
  o.magnetometer = MagnetometerMethod::None;
  o.gyroscope = GyroscopeMethod::None;
  o.accelerometer = AccelerometerMethod::MultiPosition;
  const Calibration c = calibrate(t, o);
  ASSERT_EQ(c.sensors.size(), 1u);
  const auto& a = c.sensors[0].accel;
  ASSERT_EQ(a.method, AccelerometerMethod::MultiPosition)
    << (c.sensors[0].warnings.empty() ? "" : c.sensors[0].warnings[0]);
  EXPECT_EQ(a.positions, 8);
  // Each position mean has noise 0.0200 / sqrt(~150) = 0.0016 m/s^2.
  EXPECT_LT((a.offset - b).cwiseAbs().maxCoeff(), 0.01);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(a.matrix(k, k), 1.0 / D[k], 1e-3);
  }
  EXPECT_LT(a.residual, 0.005);
  // With a gyroscope time window (the first position) the accelerometer still
  // uses every position of the recording.
  o.gyroscope = GyroscopeMethod::TimeWindow;
  o.windowStart = 0.2;
  o.windowEnd = 1.5;
  const Calibration cw = calibrate(t, o);
  EXPECT_EQ(cw.sensors[0].accel.positions, 8);
  EXPECT_EQ(cw.sensors[0].accel.offset, a.offset);
  EXPECT_EQ(cw.sensors[0].gyro.method, GyroscopeMethod::TimeWindow);
  // Fewer positions: a warning naming the sensor, not a wrong result.
  EXPECT_THROW(fitAccelerometer({ { 0, 0, g }, { 0, 0, -g }, { g, 0, 0 } }), CalibrationError);
  const std::vector<Eigen::Vector3d> samePlane = { { 0, 0, g }, { 0, 0, -g }, { g, 0, 0 },
    { -g, 0, 0 }, { g / std::sqrt(2.0), 0, g / std::sqrt(2.0) },
    { -g / std::sqrt(2.0), 0, g / std::sqrt(2.0) } };
  EXPECT_THROW(fitAccelerometer(samePlane), CalibrationError);
}

TEST(Calibration, ApplyByHand)
{
  Calibration cal;
  SensorCalibration s;
  s.point = "pelvis";
  s.magn.method = MagnetometerMethod::Ellipsoid;
  s.magn.offset = Eigen::Vector3d(1, 2, 3);
  s.magn.matrix = Eigen::Vector3d(2, 1, 0.5).asDiagonal();
  s.gyro.method = GyroscopeMethod::TimeWindow;
  s.gyro.offset = Eigen::Vector3d(0.5, 0.25, 0);
  s.accel.method = AccelerometerMethod::None;
  s.accel.offset = Eigen::Vector3d(100, 100, 100); // ignored: method None
  cal.sensors.push_back(s);
  SignalTable t;
  t.time = { 0.0, 0.1 };
  Signal& m = t.addSignal("pelvis", "MAGN", "uT", { "x", "y", "z" });
  m.values = { 3, 4, 5, kNaN, 2, 3 };
  Signal& g = t.addSignal("pelvis", "GYRO", "rad/s", { "x", "y", "z" });
  g.values = { 1, 1, 1, 0, 0, 0 };
  Signal& a = t.addSignal("pelvis", "ACCEL", "m/s^2", { "x", "y", "z" });
  a.values = { 0, 0, 9.8, 0, 0, 9.8 };
  Signal& o = t.addSignal("foot_left", "GYRO", "rad/s", { "x", "y", "z" });
  o.values = { 1, 2, 3, 4, 5, 6 };
  const auto changed = apply(cal, t);
  EXPECT_EQ(changed, (std::vector<std::string>{ "pelvis_MAGN", "pelvis_GYRO" }));
  const Signal* mm = t.find("pelvis_MAGN");
  // (2 * (3 - 1), 1 * (4 - 2), 0.5 * (5 - 3)) = (4, 2, 1)
  EXPECT_EQ(mm->values[0], 4.0);
  EXPECT_EQ(mm->values[1], 2.0);
  EXPECT_EQ(mm->values[2], 1.0);
  // A row with a NaN component becomes NaN as a whole (S mixes the axes).
  EXPECT_TRUE(std::isnan(mm->values[3]));
  EXPECT_TRUE(std::isnan(mm->values[4]));
  EXPECT_TRUE(std::isnan(mm->values[5]));
  const Signal* gg = t.find("pelvis_GYRO");
  EXPECT_EQ(gg->values, (std::vector<double>{ 0.5, 0.75, 1, -0.5, -0.25, 0 }));
  EXPECT_EQ(t.find("pelvis_ACCEL")->values, (std::vector<double>{ 0, 0, 9.8, 0, 0, 9.8 }));
  EXPECT_EQ(t.find("foot_left_GYRO")->values, (std::vector<double>{ 1, 2, 3, 4, 5, 6 }));
}

TEST(Calibration, JsonRoundTripIsExact)
{
  const sim::Options so = subjectOptions(sim::Task::ShoulderAbduction, 5);
  const sim::VirtualSubject vs(so);
  const sim::SensorTruth& tr = vs.truth()[2];
  const auto m = magnetometer(tumble(1, 1200, 60.0, false), so.magnetic.earthField(),
    tr.magSoftIron, tr.magHardIron, 0.3, 0.15, 2);
  Calibration cal = calibrate(tableOf(tr.point, 60.0, nullptr, nullptr, &m),
    []
    {
      Options o;
      o.gyroscope = GyroscopeMethod::None;
      return o;
    }());
  SensorCalibration extra;
  extra.point = "odd/name~x"; // JSON pointer escaping
  extra.gyro.method = GyroscopeMethod::AutoStill;
  extra.gyro.offset = Eigen::Vector3d(1e-3, -2.5e-4, 1.0 / 3.0);
  extra.gyro.noiseStd = Eigen::Vector3d(1e-3, 2e-3, 3e-3);
  extra.gyro.windowStart = 0.1;
  extra.gyro.windowEnd = 1.7;
  extra.gyro.samples = 97;
  extra.accel.method = AccelerometerMethod::MultiPosition;
  extra.accel.offset = Eigen::Vector3d(0.1, 0.2, 0.3);
  extra.accel.matrix = Eigen::Vector3d(1.01, 0.99, 1.0 / 7.0).asDiagonal();
  extra.accel.positions = 9;
  extra.accel.residual = 0.002;
  cal.sensors.push_back(extra);
  cal.source = "unit test";
  const std::string file = ::testing::TempDir() + "imu_calibration_roundtrip.json";
  saveJson(cal, file);
  const Calibration back = loadJson(file);
  EXPECT_EQ(back.source, "unit test");
  ASSERT_EQ(back.sensors.size(), cal.sensors.size());
  for (const auto& s : cal.sensors)
  {
    const SensorCalibration* b = back.find(s.point);
    ASSERT_TRUE(b) << s.point;
    EXPECT_EQ(b->magn.method, s.magn.method);
    EXPECT_EQ(b->magn.offset, s.magn.offset);
    EXPECT_EQ(b->magn.matrix, s.magn.matrix);
    EXPECT_EQ(b->magn.minimum, s.magn.minimum);
    EXPECT_EQ(b->magn.maximum, s.magn.maximum);
    EXPECT_EQ(b->magn.fieldMagnitude, s.magn.fieldMagnitude);
    EXPECT_EQ(b->magn.residual, s.magn.residual);
    EXPECT_EQ(b->magn.coverage, s.magn.coverage);
    EXPECT_EQ(b->magn.samples, s.magn.samples);
    EXPECT_EQ(b->gyro.method, s.gyro.method);
    EXPECT_EQ(b->gyro.offset, s.gyro.offset);
    EXPECT_EQ(b->gyro.noiseStd, s.gyro.noiseStd);
    EXPECT_EQ(b->gyro.windowStart, s.gyro.windowStart);
    EXPECT_EQ(b->gyro.windowEnd, s.gyro.windowEnd);
    EXPECT_EQ(b->gyro.samples, s.gyro.samples);
    EXPECT_EQ(b->accel.method, s.accel.method);
    EXPECT_EQ(b->accel.offset, s.accel.offset);
    EXPECT_EQ(b->accel.matrix, s.accel.matrix);
    EXPECT_EQ(b->accel.gravity, s.accel.gravity);
    EXPECT_EQ(b->accel.residual, s.accel.residual);
    EXPECT_EQ(b->accel.positions, s.accel.positions);
  }
  EXPECT_EQ(toJson(back), toJson(cal));
}

TEST(Calibration, JsonFixtureValuesAsTyped)
{
  const std::string file = std::string(IMU_SOURCE_DIR) + "/Testing/Data/calibration/example.json";
  const Calibration c = loadJson(file);
  EXPECT_EQ(c.source, "hand-written example");
  ASSERT_EQ(c.sensors.size(), 2u);
  const SensorCalibration* p = c.find("pelvis");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->magn.method, MagnetometerMethod::Ellipsoid);
  EXPECT_EQ(p->magn.offset, Eigen::Vector3d(10.5, -3.25, 7.0));
  EXPECT_EQ(p->magn.matrix(0, 1), 0.01);
  EXPECT_EQ(p->magn.matrix(2, 2), 0.98);
  EXPECT_EQ(p->magn.coverage, 0.875);
  EXPECT_EQ(p->gyro.method, GyroscopeMethod::AutoStill);
  EXPECT_EQ(p->gyro.offset, Eigen::Vector3d(0.0125, -0.004, 0.002));
  EXPECT_EQ(p->accel.method, AccelerometerMethod::None);
  const SensorCalibration* h = c.find("hand_left");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->magn.method, MagnetometerMethod::MinMax);
  EXPECT_EQ(h->gyro.method, GyroscopeMethod::None); // absent block
  EXPECT_EQ(h->accel.method, AccelerometerMethod::MultiPosition);
  EXPECT_EQ(h->accel.matrix(1, 1), 1.02);
}

namespace
{
/// The error fromJson gives for `text` (as file "cal.json"), or "no error".
std::string jsonError(const std::string& text)
{
  try
  {
    fromJson(text, "cal.json");
  }
  catch (const CalibrationError& e)
  {
    return e.what();
  }
  return "no error";
}
} // namespace

TEST(Calibration, MalformedJsonNamesFileAndPath)
{
  const auto message = jsonError;
  const std::string head =
    "{\"format\": \"IMUMotionCapture calibration\", \"version\": 1, \"sensors\": ";
  auto expectHas = [](const std::string& msg, const std::string& part)
  { EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg; };
  // Syntax: the stray '}' is on line 3, column 14 (counted by hand; for a
  // one-character token the last character read is the token itself).
  std::string msg =
    message("{\n  \"format\": \"IMUMotionCapture calibration\",\n  \"version\": }\n");
  expectHas(msg, "cal.json: line 3, column 14");
  expectHas(msg, "syntax error");
  msg = message("");
  expectHas(msg, "cal.json: line 1, column 1");
  msg = message("[1, 2]");
  expectHas(msg, "cal.json: /: expected an object");
  msg = message("{\"format\": \"other\", \"version\": 1, \"sensors\": {}}");
  expectHas(msg, "cal.json: /format");
  msg = message("{\"format\": \"IMUMotionCapture calibration\", \"version\": 2, \"sensors\": {}}");
  expectHas(msg, "cal.json: /version");
  msg = message(head +
    "{\"pelvis\": {\"MAGN\": {\"method\": \"MinMax\", \"unit\": \"uT\", \"offset\": [1, 2], "
    "\"matrix\": [[1,0,0],[0,1,0],[0,0,1]]}}}}");
  expectHas(msg, "cal.json: /sensors/pelvis/MAGN/offset: expected an array of 3 numbers");
  msg = message(head +
    "{\"pelvis\": {\"MAGN\": {\"method\": \"MinMax\", \"unit\": \"uT\", \"offset\": [1, 2, \"3\"], "
    "\"matrix\": [[1,0,0],[0,1,0],[0,0,1]]}}}}");
  expectHas(msg, "cal.json: /sensors/pelvis/MAGN/offset/2: expected a number, got string");
  msg = message(head +
    "{\"pelvis\": {\"MAGN\": {\"method\": \"MinMax\", \"unit\": \"uT\", \"offset\": [1, 2, 3], "
    "\"matrix\": [[1,0,0],[0,1,0],[0,0,null]]}}}}");
  expectHas(msg, "cal.json: /sensors/pelvis/MAGN/matrix/2/2: expected a number, got null");
  msg = message(head +
    "{\"pelvis\": {\"MAGN\": {\"method\": \"MinMax\", \"unit\": \"uT\", \"offset\": [1, 2, 3], "
    "\"matrix\": [[1,0,0],[0,0,0],[0,0,1]]}}}}");
  expectHas(msg, "cal.json: /sensors/pelvis/MAGN/matrix: the matrix is singular");
  msg = message(head +
    "{\"pelvis\": {\"GYRO\": {\"method\": \"Mean\", \"unit\": \"rad/s\", \"offset\": [1, 2, "
    "3]}}}}");
  expectHas(msg, "cal.json: /sensors/pelvis/GYRO/method: unknown method");
  msg = message(head +
    "{\"pelvis\": {\"GYRO\": {\"method\": \"AutoStill\", \"unit\": \"deg/s\", \"offset\": [1, 2, "
    "3]}}}}");
  expectHas(msg, "cal.json: /sensors/pelvis/GYRO/unit: unit \"deg/s\"");
  msg =
    message(head + "{\"pelvis\": {\"GYRO\": {\"method\": \"AutoStill\", \"unit\": \"rad/s\"}}}}");
  expectHas(msg, "cal.json: /sensors/pelvis/GYRO: missing member \"offset\"");
  msg = message(head +
    "{\"pelvis\": {\"GYRO\": {\"method\": \"AutoStill\", \"unit\": \"rad/s\", \"offset\": [0,0,0], "
    "\"samples\": -4}}}}");
  expectHas(msg, "cal.json: /sensors/pelvis/GYRO/samples: expected a non-negative integer");
  msg = message(head + "{\"a/b\": {\"GYRO \": {}}}}");
  expectHas(msg, "cal.json: /sensors/a~1b/GYRO : unknown member");
  msg = message(head +
    "{\"pelvis\": {\"MAGN\": {\"method\": \"MinMax\", \"unit\": \"uT\", \"offset\": [1, 2, 3], "
    "\"matrix\": [[1,0,0],[0,1,0],[0,0,1]], \"coverage\": 1.5}}}}");
  expectHas(msg, "cal.json: /sensors/pelvis/MAGN/coverage: value 1.5 outside [0, 1]");
  msg = message(head + "[]}");
  expectHas(msg, "cal.json: /sensors: expected an object keyed by tracked point");
  // Truncated file and invalid UTF-8: syntax errors, no crash.
  msg = message(head + "{\"pelvis\": {\"MAGN\": {\"method\": \"Min");
  expectHas(msg, "cal.json: line 1, column");
  msg = message(head + "{\"pel\xff\": {}}}");
  expectHas(msg, "syntax error");

  // A file: the message names it.
  const std::string file = std::string(IMU_SOURCE_DIR) + "/Testing/Data/calibration/malformed.json";
  try
  {
    loadJson(file);
    ADD_FAILURE() << "malformed file accepted";
  }
  catch (const CalibrationError& e)
  {
    // malformed.json: a missing comma at the end of line 4; the offending
    // token is line 5's "sensors" (columns 3 to 11) and the position given is
    // that of the last character read, the closing quote: column 11.
    expectHas(e.what(), file + ": line 5, column 11");
  }
  EXPECT_THROW(loadJson(file + ".does-not-exist"), CalibrationError);
}

TEST(Calibration, HostileJsonIsAnErrorNamingTheFile)
{
  const auto message = jsonError;
  auto expectHas = [](const std::string& msg, const std::string& part)
  { EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg; };
  const std::string head =
    "{\"format\": \"IMUMotionCapture calibration\", \"version\": 1, \"sensors\": ";
  const std::string gyro =
    "{\"GYRO\": {\"method\": \"AutoStill\", \"unit\": \"rad/s\", \"offset\": [0, 0, 0]}}";
  // One number out of range used to abort the process (an uncaught out_of_range).
  std::string msg = message(head +
    "{\"pelvis\": {\"GYRO\": {\"method\": \"AutoStill\", \"unit\": \"rad/s\", "
    "\"offset\": [0, 1e400, 0]}}}}");
  expectHas(msg, "cal.json: line 1, column");
  expectHas(msg, "1e400 is out of the range of a double");
  // Two entries for one sensor: which one counts would be a guess.
  msg = message(head + "{\"pelvis\": " + gyro + ",\n \"pelvis\": " + gyro + "}}");
  expectHas(msg, "cal.json: line 2, column 2");
  expectHas(msg, "\"pelvis\" appears twice");
  // Matrices that are no calibration: infinite determinant, a mirror.
  const std::string magn =
    "{\"pelvis\": {\"MAGN\": {\"method\": \"Ellipsoid\", \"unit\": \"uT\", \"offset\": [1, 2, 3], "
    "\"matrix\": ";
  msg = message(head + magn + "[[1e200,0,0],[0,1e200,0],[0,0,1e200]]}}}}");
  expectHas(msg,
    "/sensors/pelvis/MAGN/matrix/0/0: matrix entry 1e+200 outside [-1e6, 1e6]"); // det would be inf
  msg = message(head + magn + "[[-1,0,0],[0,1,0],[0,0,1]]}}}}");
  expectHas(msg, "/sensors/pelvis/MAGN/matrix: the matrix mirrors the axes (determinant -1)");
  expectHas(msg, "(line 1, column"); // where the member is in the text
  // Nesting 80,000 levels deep in 160 KB.
  msg = message(head + "{\"pelvis\": " + std::string(80000, '[') + std::string(80000, ']') + "}}");
  expectHas(msg, "nested deeper than 64 levels");
  // A NUL byte in a tracked point's name.
  msg = message(head + "{\"pel\\u0000vis\": " + gyro + "}}");
  expectHas(
    msg, "cal.json: /sensors/pel\\x00vis: the tracked-point name holds a control character");

  // Files that are not files: refused before any read (a FIFO would block).
  const auto dir =
    std::filesystem::temp_directory_path() / ("imu_cal_fifo_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string fifo = (dir / "cal.json").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto f = std::async(std::launch::async,
    [&]
    {
      try
      {
        loadJson(fifo);
      }
      catch (const CalibrationError& e)
      {
        return std::string(e.what());
      }
      return std::string("no error");
    });
  ASSERT_EQ(f.wait_for(std::chrono::seconds(10)), std::future_status::ready)
    << "loading a FIFO hung";
  expectHas(f.get(), "is a FIFO (named pipe), not a file");
  try
  {
    loadJson(dir.string());
    ADD_FAILURE() << "a directory loaded";
  }
  catch (const CalibrationError& e)
  {
    expectHas(e.what(), "is a directory, not a file");
  }
  std::filesystem::remove_all(dir);
}

TEST(Calibration, CalibrateRejectsBadRecordings)
{
  SignalTable empty;
  EXPECT_THROW(calibrate(empty, Options()), CalibrationError);
  std::vector<Eigen::Vector3d> g(100, Eigen::Vector3d(0.01, 0, 0));
  SignalTable t = tableOf("pelvis", 50.0, nullptr, &g, nullptr);
  t.time[40] = kNaN;
  try
  {
    calibrate(t, Options());
    ADD_FAILURE() << "NaN time accepted";
  }
  catch (const CalibrationError& e)
  {
    EXPECT_NE(std::string(e.what()).find("row 40"), std::string::npos) << e.what();
  }
  t.time[40] = 0.8;
  // No MAGN for the default ellipsoid method: a warning, and the gyro bias.
  const Calibration c = calibrate(t, Options());
  ASSERT_EQ(c.sensors.size(), 1u);
  EXPECT_EQ(c.sensors[0].magn.method, MagnetometerMethod::None);
  ASSERT_EQ(c.sensors[0].warnings.size(), 1u);
  EXPECT_NE(c.sensors[0].warnings[0].find("pelvis_MAGN"), std::string::npos);
  EXPECT_EQ(c.sensors[0].gyro.method, GyroscopeMethod::AutoStill);
  EXPECT_NEAR(c.sensors[0].gyro.offset.x(), 0.01, 1e-15);
}

// A live window that lost the still start: the gyroscope bias found earlier in the session is
// kept (and its "not calibrated" warning dropped); a sensor calibrated now keeps the new bias;
// a sensor the earlier calibration did not know stays uncalibrated, with its warning.
TEST(CalibrationKeepEarlier, TheSessionsEarlierCalibrationStandsInForAFailedOne)
{
  using namespace imu::calib;
  Calibration earlier;
  SensorCalibration a;
  a.point = "pelvis";
  a.gyro.method = GyroscopeMethod::AutoStill;
  a.gyro.offset = Eigen::Vector3d(0.01, -0.02, 0.03);
  a.magn.method = MagnetometerMethod::Ellipsoid;
  a.magn.offset = Eigen::Vector3d(5.0, 6.0, 7.0);
  SensorCalibration b = a;
  b.point = "sternum";
  earlier.sensors = { a, b };

  Calibration now;
  SensorCalibration failed;
  failed.point = "pelvis";
  failed.warnings = { "pelvis: gyroscope not calibrated: no still period of at least 1 s found",
    "pelvis: magnetometer not calibrated: the fitted quadric is not an ellipsoid",
    "pelvis: something else" };
  SensorCalibration fresh;
  fresh.point = "sternum";
  fresh.gyro.method = GyroscopeMethod::AutoStill;
  fresh.gyro.offset = Eigen::Vector3d(0.5, 0.5, 0.5);
  SensorCalibration unknown;
  unknown.point = "head";
  unknown.warnings = { "head: gyroscope not calibrated: no still period of at least 1 s found" };
  now.sensors = { failed, fresh, unknown };

  EXPECT_EQ(keepEarlier(now, earlier), 3u); // pelvis gyro + magn, sternum magn
  EXPECT_EQ(now.sensors[0].gyro.method, GyroscopeMethod::AutoStill);
  EXPECT_TRUE(now.sensors[0].gyro.offset.isApprox(a.gyro.offset));
  EXPECT_EQ(now.sensors[0].magn.method, MagnetometerMethod::Ellipsoid);
  ASSERT_EQ(now.sensors[0].warnings.size(), 1u);
  EXPECT_EQ(now.sensors[0].warnings[0], "pelvis: something else");
  EXPECT_TRUE(now.sensors[1].gyro.offset.isApprox(Eigen::Vector3d(0.5, 0.5, 0.5))); // new wins
  EXPECT_EQ(now.sensors[1].magn.method, MagnetometerMethod::Ellipsoid);
  EXPECT_EQ(now.sensors[2].gyro.method, GyroscopeMethod::None);
  EXPECT_EQ(now.sensors[2].warnings.size(), 1u);
}
