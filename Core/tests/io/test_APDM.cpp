// SPDX-License-Identifier: BSD-3-Clause
// The APDM CSV reader on the real exports of opensim-core's test data (Data/apdm): the
// labelled layout (a pendulum, 4 Opals at 128 Hz) and Format=7 (6 Opals); the orientation
// checked against physics (gravity up, magnetic north along +y in ENU, the gyro against the
// orientation's rate of change); bad input on files written here.
#include "imu/io/APDM.h"

#include "imu/base/Error.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "io/ScratchDir.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

using namespace imu;
namespace fs = std::filesystem;

namespace
{
const std::string kDir = std::string(IMU_SOURCE_DIR) + "/Data/apdm/sourcedata/";

Eigen::Quaterniond quat(const Signal& s, std::size_t r)
{
  return Eigen::Quaterniond(s.at(r, 0), s.at(r, 1), s.at(r, 2), s.at(r, 3));
}

Eigen::Vector3d vec(const Signal& s, std::size_t r)
{
  return Eigen::Vector3d(s.at(r, 0), s.at(r, 1), s.at(r, 2));
}

using imu::testing::errorOf;

/// A scratch folder for the test's own files.
struct Scratch : imu::testing::ScratchDir
{
  explicit Scratch(const std::string& name)
    : ScratchDir("apdm_" + name)
  {
  }
};
} // namespace

TEST(APDM, LabelledLayoutPendulum)
{
  ASSERT_TRUE(apdm::isExport(kDir + "imuData01.csv"));
  const auto t = apdm::read(kDir + "imuData01.csv");
  EXPECT_DOUBLE_EQ(t.table.samplingFrequency, 128.0);
  ASSERT_EQ(t.table.rows(), 1024u);
  EXPECT_NEAR(t.table.time[0], 0.007457625, 1e-12);
  EXPECT_NEAR(t.table.time[1023] - t.table.time[0], 1023.0 / 128.0, 1e-9);
  EXPECT_TRUE(t.unknownColumns.empty());
  EXPECT_EQ(t.table.metadata.at("TaskDescription"), "Pendulum Test 01");
  for (const char* s : { "static", "upper", "middle", "lower" })
  {
    SCOPED_TRACE(s);
    const Signal* a = t.table.find(std::string(s) + "_ACCEL");
    const Signal* g = t.table.find(std::string(s) + "_GYRO");
    const Signal* m = t.table.find(std::string(s) + "_MAGN");
    const Signal* o = t.table.find(std::string(s) + "_ORNT");
    ASSERT_TRUE(a && g && m && o);
    EXPECT_EQ(m->unit, "uT");
    Eigen::Vector3d up = Eigen::Vector3d::Zero(), north = Eigen::Vector3d::Zero();
    for (std::size_t r = 0; r < t.table.rows(); ++r)
    {
      up += quat(*o, r) * vec(*a, r);
      north += quat(*o, r) * vec(*m, r);
    }
    up /= double(t.table.rows());
    north /= double(t.table.rows());
    EXPECT_NEAR(up.z(), 9.81, 0.15);
    EXPECT_LT(up.head<2>().norm(), 0.3);
    // the field's horizontal part points north: +y in ENU (APDM's x north, y west turned)
    EXPECT_GT(north.y(), 10.0);
    EXPECT_LT(std::abs(std::atan2(north.x(), north.y())) * 180 / M_PI, 3.0);
    EXPECT_LT(north.z(), -30.0) << "the field dips down (northern hemisphere)";
    if (std::string(s) != "static")
    {
      double err = 0, mag = 0;
      for (std::size_t r = 0; r + 1 < t.table.rows(); ++r)
      {
        const Eigen::AngleAxisd d(quat(*o, r).conjugate() * quat(*o, r + 1));
        const Eigen::Vector3d w = d.axis() * d.angle() * 128.0;
        const Eigen::Vector3d gyro = 0.5 * (vec(*g, r) + vec(*g, r + 1));
        err += (w - gyro).squaredNorm();
        mag += gyro.squaredNorm();
      }
      EXPECT_LT(std::sqrt(err / mag), 0.15) << "relative rate error";
    }
  }
}

TEST(APDM, Format7SixSensors)
{
  ASSERT_TRUE(apdm::isExport(kDir + "apdm_format7.csv"));
  const auto t = apdm::read(kDir + "apdm_format7.csv");
  ASSERT_EQ(t.table.rows(), 3u);
  EXPECT_NEAR(t.table.samplingFrequency, 128.0, 1e-9);
  EXPECT_TRUE(t.unknownColumns.empty());
  EXPECT_NE(t.table.metadata.at("APDMNotes").find("Barometer not read"), std::string::npos);
  EXPECT_NE(t.table.metadata.at("APDMSensors").find("Lumbar (5718)=pelvis"), std::string::npos)
    << t.table.metadata.at("APDMSensors");
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const char* p :
    { "pelvis", "lower_leg_right", "lower_leg_left", "foot_left", "sternum", "foot_right" })
  {
    SCOPED_TRACE(p);
    const Signal* a = t.table.find(std::string(p) + "_ACCEL");
    const Signal* o = t.table.find(std::string(p) + "_ORNT");
    ASSERT_TRUE(
      a && o && t.table.find(std::string(p) + "_GYRO") && t.table.find(std::string(p) + "_MAGN"));
    EXPECT_NEAR(quat(*o, 0).norm(), 1.0, 1e-9);
    up += (quat(*o, 0) * vec(*a, 0)).normalized();
  }
  // the specific force in the earth frame points up (on average over the six sensors)
  EXPECT_GT(up.normalized().z(), 0.97) << up.transpose();
  const Signal* lumbar = t.table.find("pelvis_ACCEL");
  EXPECT_DOUBLE_EQ(lumbar->at(0, 0), -9.982604);
  // a mapping by label or by id
  Scratch s("map");
  const std::string map = s.write("m.txt", "5718=sternum\nChest=pelvis\n");
  apdm::ReadOptions o;
  o.mapping = io::readSensorMapping(map);
  const auto mapped = apdm::read(kDir + "apdm_format7.csv", o);
  EXPECT_DOUBLE_EQ(mapped.table.find("sternum_ACCEL")->at(0, 0), -9.982604);
  const std::string bad = s.write("b.txt", "5718=sternum\n\nRight Elbow=forearm_right\n");
  o.mapping = io::readSensorMapping(bad);
  const std::string err = errorOf([&] { apdm::read(kDir + "apdm_format7.csv", o); });
  EXPECT_EQ(err.rfind(bad + ":3:", 0), 0u) << err;
}

TEST(APDM, GapsUnitsAndBadInput)
{
  Scratch s("bad");
  const std::string head =
    "Test Name:,t\nSample Rate:,100,Hz\nTime,A/Acceleration/X,A/Acceleration/Y,"
    "A/Acceleration/Z,A/Angular Velocity/X,A/Angular Velocity/Y,A/Angular Velocity/Z,A/Odd/X\n";
  // a gap of two samples, g and deg/s converted, an unknown quantity listed
  const std::string ok = s.write("ok.csv",
    head +
      "s,g,g,g,deg/s,deg/s,deg/s,x\n0,0,0,1,90,0,0,5\n0.01,0,0,1,90,0,0,5\n0.04,0,0,2,180,0,0,5\n");
  const auto t = apdm::read(ok);
  ASSERT_EQ(t.table.rows(), 5u);
  const Signal* a = t.table.find("a_ACCEL");
  const Signal* g = t.table.find("a_GYRO");
  ASSERT_TRUE(a && g);
  EXPECT_DOUBLE_EQ(a->at(0, 2), 9.80665);
  EXPECT_DOUBLE_EQ(a->at(4, 2), 2 * 9.80665);
  EXPECT_TRUE(std::isnan(a->at(2, 2)) && std::isnan(a->at(3, 2)));
  EXPECT_NEAR(g->at(0, 0), M_PI / 2, 1e-15);
  ASSERT_EQ(t.unknownColumns.size(), 1u);
  EXPECT_EQ(t.unknownColumns[0], "A/Odd/X");
  // a quaternion with a component missing is missing as a whole (found by fuzz_sensorfiles)
  const std::string partial = s.write("q.csv",
    "Sample "
    "Rate:,100,Hz\nTime,A/Orientation/Scalar,A/Orientation/X,A/Orientation/Y,A/Orientation/Z\n"
    "s,,,,\n0,1,,0,0\n0.01,1,0,0,0\n");
  const auto pq = apdm::read(partial);
  const Signal* o = pq.table.find("a_ORNT");
  ASSERT_TRUE(o);
  for (int c = 0; c < 4; ++c)
  {
    EXPECT_TRUE(std::isnan(o->at(0, c))) << c;
  }
  EXPECT_NEAR(o->at(1, 0), std::sqrt(0.5), 1e-15) << "identity in NWU is a quarter turn in ENU";
  struct Case
  {
    std::string body, where, what;
  };
  const std::string units = "s,m/s^2,m/s^2,m/s^2,rad/s,rad/s,rad/s,x\n";
  const std::vector<Case> cases = {
    { head + units + "0,1,2,3,4,5,6,7\n0.01,1,2,x3,4,5,6,7\n", ":6:4:", "not a number" },
    { head + units + "0,1,2,3,4,5\n", ":5:", "6 fields" },
    { head + units + "0,1,2,3,4,5,6,7\n0,1,2,3,4,5,6,7\n", ":6:1:", "does not increase" },
    { head + units + "0,1,2,3,4,5,6,7\n0.015,1,2,3,4,5,6,7\n", ":6:1:", "sample grid" },
    { head + "s,m/s^2,m/s^2,furlong,rad/s,rad/s,rad/s,x\n0,1,2,3,4,5,6,7\n",
      ":4:4:", "unit 'furlong'" },
    { "Test Name:,t\nSample Rate:,fast,Hz\n", ":2:2:", "sample rate" },
    { "hello,world\n", ":1:1:", "not an APDM export" },
    { "Format=6,1\nTime\n,\n", ":1:1:", "Format=7" },
    { head + units, "", "no samples" },
  };
  for (std::size_t i = 0; i < cases.size(); ++i)
  {
    const std::string p = s.write("c" + std::to_string(i) + ".csv", cases[i].body);
    const std::string err = errorOf([&] { apdm::read(p); });
    SCOPED_TRACE(err);
    EXPECT_EQ(err.rfind(p + cases[i].where, 0), 0u) << "case " << i;
    EXPECT_NE(err.find(cases[i].what), std::string::npos) << "case " << i;
  }
}
