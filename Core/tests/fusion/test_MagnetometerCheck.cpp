// SPDX-License-Identifier: BSD-3-Clause
// Tests of the per-sensor magnetometer check (imu/fusion/MagnetometerCheck.h):
// the figures on constructed fields against their analytic values (the dip of
// a field of known inclination seen in many orientations, the norm spread of
// a field switching between two magnitudes, the still-sample selection), the
// comparison of dips across sensors, bad input, and on the virtual subject:
// a clean field keeps every sensor, a disturbance around the feet rejects
// exactly the sensors it reaches (found independently from the truth: the
// field turned into the earth frame with the true orientation).
#include "imu/base/Constants.h"
#include "imu/fusion/MagnetometerCheck.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

using namespace imu;
using namespace imu::fusion;

namespace
{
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
  Samples samples() const
  {
    Samples s;
    s.n = t.size();
    s.time = t.data();
    s.gyr = gyr.data();
    s.acc = acc.data();
    s.mag = mag.data();
    return s;
  }
};

/// ENU field of horizontal magnitude h and dip `dipDeg` below the horizon.
Eigen::Vector3d field(double magnitude, double dipDeg)
{
  return magnitude * Eigen::Vector3d(0.0, std::cos(dipDeg * kDeg), -std::sin(dipDeg * kDeg));
}

/// A still sensor in n random orientations (one per sample) in the ENU field f.
Columns stillInRandomOrientations(std::size_t n, const Eigen::Vector3d& f, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Columns c;
  for (std::size_t k = 0; k < n; ++k)
  {
    const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    c.push(0.01 * static_cast<double>(k), Eigen::Vector3d::Zero(),
      q.conjugate() * Eigen::Vector3d(0, 0, kGravity), q.conjugate() * f);
  }
  return c;
}
} // namespace

TEST(MagnetometerCheck, FiguresOfAConstantFieldAreItsNormAndDip)
{
  const Columns c = stillInRandomOrientations(500, field(50.0, 64.0), 1);
  const MagnetometerCheck r = checkMagnetometer(c.samples());
  EXPECT_TRUE(r.usable) << r.reason;
  EXPECT_EQ(r.samples, 500u);
  EXPECT_EQ(r.stillSamples, 500u);
  EXPECT_NEAR(r.normMedian, 50.0, 1e-9);
  EXPECT_NEAR(r.normSpread, 0.0, 1e-12);
  EXPECT_NEAR(r.dipMedianDeg, 64.0, 1e-9);
  EXPECT_NEAR(r.dipSpreadDeg, 0.0, 1e-9);
  EXPECT_NE(r.figures().find("dip 64.0 deg"), std::string::npos) << r.figures();
}

TEST(MagnetometerCheck, NormSpreadOfAFieldSwitchingBetweenTwoMagnitudes)
{
  // Half the samples in 40, half in 60 (uT): P5 = 40, P95 = 60, median 50 (the
  // interpolation between the two middle samples), spread = 20 / 3.29 / 50.
  Columns c = stillInRandomOrientations(400, field(40.0, 60.0), 2);
  const Columns d = stillInRandomOrientations(400, field(60.0, 60.0), 3);
  for (std::size_t k = 0; k < 400; ++k)
  {
    c.push(4.0 + 0.01 * static_cast<double>(k), Eigen::Vector3d::Zero(),
      Eigen::Vector3d(d.acc[3 * k], d.acc[3 * k + 1], d.acc[3 * k + 2]),
      Eigen::Vector3d(d.mag[3 * k], d.mag[3 * k + 1], d.mag[3 * k + 2]));
  }
  const MagnetometerCheck r = checkMagnetometer(c.samples());
  EXPECT_NEAR(r.normMedian, 50.0, 1e-9);
  EXPECT_NEAR(r.normSpread, 20.0 / (2.0 * 1.6448536269514722) / 50.0, 1e-12);
  EXPECT_FALSE(r.usable);
  EXPECT_NE(r.reason.find("field norm spread 12.2 % > 4.0 %"), std::string::npos) << r.reason;
  EXPECT_NEAR(r.dipSpreadDeg, 0.0, 1e-9); // the same dip throughout
}

TEST(MagnetometerCheck, DipOnlyFromStillSamplesAndNotJudgedWithoutThem)
{
  // Moving samples (rate above stillGyro, or |a| not g) carry a wrong dip: they
  // must not count. With too few still samples the dip is not judged.
  Columns c = stillInRandomOrientations(100, field(50.0, 60.0), 4);
  const std::size_t still = c.t.size();
  for (std::size_t k = 0; k < 200; ++k)
  {
    const double t = 1.0 + 0.01 * static_cast<double>(k);
    const Eigen::Vector3d f = field(50.0, 10.0); // a different dip, only while moving
    if (k % 2 == 0)
    {
      c.push(t, Eigen::Vector3d(1.0, 0, 0), Eigen::Vector3d(0, 0, kGravity), f);
    }
    else
    {
      c.push(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1.2 * kGravity), f);
    }
  }
  MagnetometerCheck r = checkMagnetometer(c.samples());
  EXPECT_EQ(r.stillSamples, still);
  EXPECT_NEAR(r.dipMedianDeg, 60.0, 1e-9);
  EXPECT_TRUE(r.usable) << r.reason;
  MagnetometerCheckParams p;
  p.minStillSamples = still + 1;
  r = checkMagnetometer(c.samples(), p);
  EXPECT_TRUE(std::isnan(r.dipSpreadDeg));
  EXPECT_NE(r.figures().find("dip not judged"), std::string::npos) << r.figures();
}

TEST(MagnetometerCheck, DipComparedAcrossSensors)
{
  // Four sensors in the earth's field (dip 62 deg) and one in a steady
  // disturbed field (dip 40 deg): only the comparison catches that one.
  std::vector<Columns> cols;
  for (unsigned i = 0; i < 4; ++i)
  {
    cols.push_back(stillInRandomOrientations(100, field(47.0, 62.0 + 0.5 * i), 10 + i));
  }
  cols.push_back(stillInRandomOrientations(100, field(60.0, 40.0), 20));
  std::vector<Samples> sensors;
  for (const auto& c : cols)
  {
    sensors.push_back(c.samples());
  }
  const std::vector<MagnetometerCheck> r = checkMagnetometers(sensors);
  ASSERT_EQ(r.size(), 5u);
  for (std::size_t i = 0; i < 4; ++i)
  {
    EXPECT_TRUE(r[i].usable) << i << ": " << r[i].reason;
    EXPECT_NEAR(r[i].referenceDipDeg, 62.5, 1e-9); // the median of 40, 62, 62.5, 63, 63.5
  }
  EXPECT_FALSE(r[4].usable);
  EXPECT_NEAR(r[4].dipDeviationDeg, 22.5, 1e-9);
  EXPECT_NE(r[4].reason.find("from the sensors' median 62.5 deg > 5.0 deg"), std::string::npos)
    << r[4].reason;
  // Two sensors only: not compared.
  const std::vector<MagnetometerCheck> two =
    checkMagnetometers({ sensors[0], sensors[4] }, MagnetometerCheckParams());
  EXPECT_TRUE(two[1].usable) << two[1].reason;
  EXPECT_TRUE(std::isnan(two[1].dipDeviationDeg));
}

TEST(MagnetometerCheck, BadInput)
{
  Columns c = stillInRandomOrientations(10, field(47.0, 62.0), 5);
  Samples s = c.samples();
  s.mag = nullptr;
  EXPECT_THROW(checkMagnetometer(s), std::invalid_argument);
  MagnetometerCheckParams p;
  p.maxNormSpread = 0.0;
  EXPECT_THROW(checkMagnetometer(c.samples(), p), std::invalid_argument);
  // No usable field sample: not usable, and says so.
  std::fill(c.mag.begin(), c.mag.end(), 0.0);
  const MagnetometerCheck r = checkMagnetometer(c.samples());
  EXPECT_FALSE(r.usable);
  EXPECT_EQ(r.reason, "no usable field samples");
}

TEST(MagnetometerCheck, VirtualSubjectFeetOverASteelFloor)
{
  // Task C (hip flexion: the feet leave the floor and come back) and task A
  // (the feet stand still in the disturbed field: only the dip comparison can
  // see it), calibrated magnetometers (no hard or soft iron, 0.3 uT noise);
  // 40 uT east within 0.35 m of a point 0.25 m below the floor.
  for (const sim::Task task : { sim::Task::HipFlexion, sim::Task::ShoulderAbduction })
  {
    for (const bool disturbed : { false, true })
    {
      sim::Options o;
      o.task = task;
      o.repetitions = 3;
      o.seed = 2;
      o.headingDeg = 25.0;
      o.errors.magHardIronStd = 0.0;
      o.errors.magSoftIronStd = 0.0;
      if (disturbed)
      {
        o.magnetic.disturbance = Eigen::Vector3d(40.0, 0.0, 0.0);
        o.magnetic.disturbanceCentre = Eigen::Vector3d(0.0, 0.0, -0.25);
        o.magnetic.disturbanceRadius = 0.35;
      }
      const sim::Result r = sim::simulate(o);
      std::vector<Samples> sensors;
      std::set<std::string> truly; // field in the earth frame ever 10 uT off the earth's
      for (const auto& tr : r.truth)
      {
        Samples s;
        s.n = r.imu.time.size();
        s.time = r.imu.time.data();
        s.gyr = r.imu.find(tr.point + "_GYRO")->values.data();
        s.acc = r.imu.find(tr.point + "_ACCEL")->values.data();
        s.mag = r.imu.find(tr.point + "_MAGN")->values.data();
        sensors.push_back(s);
        const std::vector<double>& q = r.orientation.find(tr.point + "_ORNT")->values;
        for (std::size_t k = 0; k < s.n; ++k)
        {
          const Eigen::Quaterniond qk(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
          const Eigen::Vector3d m(s.mag[3 * k], s.mag[3 * k + 1], s.mag[3 * k + 2]);
          if ((qk * m - r.earthField).norm() > 10.0)
          {
            truly.insert(tr.point);
            break;
          }
        }
      }
      const std::vector<MagnetometerCheck> checks = checkMagnetometers(sensors);
      std::set<std::string> dropped;
      for (std::size_t i = 0; i < checks.size(); ++i)
      {
        if (!checks[i].usable)
        {
          dropped.insert(r.truth[i].point);
          std::printf("task %d: %s not usable: %s\n", static_cast<int>(task),
            r.truth[i].point.c_str(), checks[i].reason.c_str());
        }
      }
      if (disturbed)
      {
        EXPECT_EQ(truly, (std::set<std::string>{ "foot_left", "foot_right" }));
      }
      else
      {
        EXPECT_TRUE(truly.empty());
      }
      EXPECT_EQ(dropped, truly) << "task " << static_cast<int>(task)
                                << (disturbed ? " disturbed" : " clean");
    }
  }
}
