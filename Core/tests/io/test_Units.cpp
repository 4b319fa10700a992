// SPDX-License-Identifier: BSD-3-Clause
// Unit conversion of Motion-BIDS channels. Expected factors are typed from the
// definitions (SI prefixes, 1 g = 9.80665 m/s^2 exactly, 1 deg = pi/180 rad,
// 1 G = 1e-4 T), never computed by the code under test.
#include "imu/io/Units.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace
{
constexpr double kDegToRad = 0.017453292519943295; // pi / 180
constexpr double kRadToDeg = 57.295779513082323;   // 180 / pi

double factorOf(const std::string& type, const std::string& component, const std::string& unit)
{
  auto c = imu::bids::findConversion(type, component, unit);
  EXPECT_TRUE(c.has_value()) << type << " '" << unit << "'";
  return c ? c->factor : -1.0;
}

std::string unitOf(const std::string& type, const std::string& component, const std::string& unit)
{
  auto c = imu::bids::findConversion(type, component, unit);
  return c ? c->unit : std::string("<unknown>");
}

bool known(const std::string& type, const std::string& component, const std::string& unit)
{
  return imu::bids::findConversion(type, component, unit).has_value();
}
}

TEST(Units, AccelerationSpellings)
{
  for (const char* u : { "m/s^2", "m/s2", "m s-2", "m*s^-2", "m s^-2", "m/s/s", "m/s**2",
         "m\xC2\xB7s\xE2\x81\xBB\xC2\xB2", "m/s\xC2\xB2", " m/s^2 " })
  {
    EXPECT_EQ(factorOf("ACCEL", "x", u), 1.0) << u; // exactly 1: values stay bit-identical
    EXPECT_EQ(unitOf("ACCEL", "x", u), "m/s^2") << u;
  }
  EXPECT_EQ(factorOf("ACCEL", "x", "g"), 9.80665);
  EXPECT_EQ(factorOf("ACCEL", "x", "G"), 9.80665); // accelerometer exports write G for g
  EXPECT_DOUBLE_EQ(factorOf("ACCEL", "x", "mg"), 0.00980665);
  EXPECT_DOUBLE_EQ(factorOf("ACCEL", "x", "mm/s^2"), 0.001);
  EXPECT_DOUBLE_EQ(factorOf("ACCEL", "x", "cm/s^2"), 0.01);
  EXPECT_FALSE(known("ACCEL", "x", "m/s"));
  EXPECT_FALSE(known("ACCEL", "x", "deg/s"));
}

TEST(Units, AngularRateAndAcceleration)
{
  EXPECT_EQ(factorOf("GYRO", "x", "rad/s"), 1.0);
  for (const char* u :
    { "deg/s", "dps", "DPS", "\xC2\xB0/s", "deg s-1", "degrees/second", "deg/sec" })
  {
    EXPECT_DOUBLE_EQ(factorOf("GYRO", "y", u), kDegToRad) << u;
    EXPECT_EQ(unitOf("GYRO", "y", u), "rad/s") << u;
  }
  EXPECT_EQ(factorOf("ANGACCEL", "z", "rad/s^2"), 1.0);
  EXPECT_DOUBLE_EQ(factorOf("ANGACCEL", "z", "deg/s^2"), kDegToRad);
  EXPECT_EQ(unitOf("ANGACCEL", "z", "deg/s^2"), "rad/s^2");
  EXPECT_FALSE(known("GYRO", "x", "rad"));
  EXPECT_FALSE(known("GYRO", "x", "1/s")); // a rate without an angle is ambiguous (Hz?)
}

TEST(Units, LengthVelocityTimeAndAngles)
{
  EXPECT_EQ(factorOf("POS", "x", "m"), 1.0);
  EXPECT_DOUBLE_EQ(factorOf("POS", "x", "cm"), 0.01);
  EXPECT_DOUBLE_EQ(factorOf("POS", "x", "mm"), 0.001);
  EXPECT_EQ(unitOf("POS", "x", "mm"), "m");
  EXPECT_EQ(factorOf("VEL", "x", "m/s"), 1.0);
  EXPECT_DOUBLE_EQ(factorOf("VEL", "x", "mm/s"), 0.001);
  EXPECT_DOUBLE_EQ(factorOf("VEL", "x", "km/h"), 1.0 / 3.6);
  EXPECT_EQ(factorOf("LATENCY", "n/a", "s"), 1.0);
  EXPECT_DOUBLE_EQ(factorOf("LATENCY", "n/a", "ms"), 0.001);
  EXPECT_DOUBLE_EQ(factorOf("LATENCY", "n/a", "us"), 1e-6);
  EXPECT_DOUBLE_EQ(factorOf("LATENCY", "n/a", "\xC2\xB5s"), 1e-6);
  EXPECT_EQ(factorOf("JNTANG", "n/a", "deg"), 1.0);
  EXPECT_DOUBLE_EQ(factorOf("JNTANG", "n/a", "rad"), kRadToDeg);
  EXPECT_EQ(unitOf("JNTANG", "x", "rad"), "deg");
  EXPECT_FALSE(known("POS", "x", "n/a"));
  EXPECT_FALSE(known("POS", "x", "deg"));
}

TEST(Units, Orientation)
{
  for (const char* u : { "n/a", "", "1", "a.u." })
  {
    auto c = imu::bids::findConversion("ORNT", "quat_w", u);
    ASSERT_TRUE(c.has_value()) << u;
    EXPECT_EQ(c->factor, 1.0);
    EXPECT_TRUE(c->unitless);
    EXPECT_EQ(c->unit, "n/a");
  }
  EXPECT_FALSE(known("ORNT", "quat_x", "deg"));
  // Euler components are converted to rad.
  EXPECT_DOUBLE_EQ(factorOf("ORNT", "x", "deg"), kDegToRad);
  EXPECT_EQ(factorOf("ORNT", "z", "rad"), 1.0);
  EXPECT_EQ(unitOf("ORNT", "y", "deg"), "rad");
  EXPECT_FALSE(known("ORNT", "x", "m"));
  EXPECT_EQ(imu::bids::contractUnit("ORNT", "quat_x"), "n/a");
  EXPECT_EQ(imu::bids::contractUnit("ORNT", "x"), "rad");
}

TEST(Units, MagneticField)
{
  EXPECT_DOUBLE_EQ(factorOf("MAGN", "x", "T"), 1e6);
  EXPECT_DOUBLE_EQ(factorOf("MAGN", "x", "mT"), 1e3);
  EXPECT_EQ(factorOf("MAGN", "x", "uT"), 1.0);
  EXPECT_EQ(factorOf("MAGN", "x", "\xC2\xB5T"), 1.0); // micro sign
  EXPECT_EQ(factorOf("MAGN", "x", "\xCE\xBCT"), 1.0); // Greek mu
  EXPECT_DOUBLE_EQ(factorOf("MAGN", "x", "nT"), 1e-3);
  EXPECT_DOUBLE_EQ(factorOf("MAGN", "x", "G"), 100.0);
  EXPECT_DOUBLE_EQ(factorOf("MAGN", "x", "gauss"), 100.0);
  EXPECT_DOUBLE_EQ(factorOf("MAGN", "x", "mG"), 0.1);
  EXPECT_EQ(unitOf("MAGN", "x", "mG"), "uT");
  for (const char* u : { "a.u.", "arbitrary", "n/a" })
  {
    auto c = imu::bids::findConversion("MAGN", "x", u);
    ASSERT_TRUE(c.has_value()) << u;
    EXPECT_TRUE(c->unitless);
    EXPECT_EQ(c->factor, 1.0);
    EXPECT_EQ(c->unit, u); // kept as it is and reported as such
  }
  EXPECT_FALSE(known("MAGN", "x", "g")); // standard gravity is not a flux density
}

TEST(Units, UnknownAndOtherTypes)
{
  for (const char* u :
    { "furlong", "m/s^", "m//s", "/s", "m^99", "m/s^-", "\xFF\xFE", "m\xC3\xA9" })
  {
    EXPECT_FALSE(known("ACCEL", "x", u)) << u;
  }
  // MISC and non-standard types keep whatever unit they have.
  auto c = imu::bids::findConversion("MISC", "n/a", "mV");
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->factor, 1.0);
  EXPECT_EQ(c->unit, "mV");
  EXPECT_EQ(imu::bids::contractUnit("MISC", "n/a"), "");
  EXPECT_EQ(imu::bids::contractUnit("GYRO", "x"), "rad/s");
}

TEST(Units, SiScaleAndDimension)
{
  std::string dim;
  auto s = imu::bids::siScale("mm/s^2", &dim);
  ASSERT_TRUE(s.has_value());
  EXPECT_DOUBLE_EQ(*s, 0.001);
  EXPECT_EQ(dim, "L1T-2");
  s = imu::bids::siScale("deg", &dim);
  ASSERT_TRUE(s.has_value());
  EXPECT_DOUBLE_EQ(*s, kDegToRad);
  EXPECT_EQ(dim, "A1");
}

TEST(Units, RandomBytesNeverCrash)
{
  std::mt19937 rng(42);
  const std::string alphabet = "mskgGTuµ°/^*-+.0123456789 degrasn\xC2\xB5\xE2\x81\xBB\xFF";
  for (int i = 0; i < 20000; ++i)
  {
    std::string u;
    const int n = static_cast<int>(rng() % 12);
    for (int k = 0; k < n; ++k)
    {
      u.push_back(alphabet[rng() % alphabet.size()]);
    }
    for (const char* type : { "ACCEL", "GYRO", "MAGN", "ORNT", "POS", "JNTANG", "LATENCY", "MISC" })
    {
      auto c = imu::bids::findConversion(type, "x", u);
      if (c)
      {
        EXPECT_TRUE(c->factor > 0 && c->factor < 1e30) << u;
      }
    }
  }
}
