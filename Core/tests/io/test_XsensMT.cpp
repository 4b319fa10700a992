// SPDX-License-Identifier: BSD-3-Clause
// The Xsens MT Manager reader on the real exports of opensim-core's test and example data
// (Data/xsens-mtmanager/sourcedata): every delimiter and both headers, the three ways MT
// Manager writes an orientation checked against each other (Xsens computed them from one
// estimate), the orientation checked against physics (gravity in the earth frame, the gyro
// against the orientation's rate of change), the 8-sensor OpenSense trial with its mapping;
// counter gaps, wraps and bad input on files written here.
#include "imu/io/XsensMT.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "io/ScratchDir.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace imu;
namespace fs = std::filesystem;

namespace
{
const std::string kDir = std::string(IMU_SOURCE_DIR) + "/Data/xsens-mtmanager/sourcedata/";

std::string slurp(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A scratch folder for the test's own files.
struct Scratch : imu::testing::ScratchDir
{
  explicit Scratch(const std::string& name)
    : ScratchDir("xsens_" + name)
  {
  }
};

/// The file with the named columns taken out (a column-subset export of the same samples).
std::string withoutColumns(const std::string& text, const std::vector<std::string>& drop)
{
  std::istringstream in(text);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line))
  {
    if (line.rfind("//", 0) == 0)
    {
      out += line + "\n";
      continue;
    }
    std::vector<std::string> f;
    std::size_t b = 0;
    while (true)
    {
      const auto e = line.find('\t', b);
      f.push_back(line.substr(b, e == std::string::npos ? e : e - b));
      if (e == std::string::npos)
      {
        break;
      }
      b = e + 1;
    }
    if (keep.empty())
    {
      for (const auto& name : f)
      {
        keep.push_back(std::find(drop.begin(), drop.end(), name) == drop.end());
      }
    }
    std::string row;
    for (std::size_t i = 0; i < f.size(); ++i)
    {
      if (i < keep.size() && keep[i])
      {
        row += (row.empty() ? "" : "\t") + f[i];
      }
    }
    out += row + "\n";
  }
  return out;
}

Eigen::Quaterniond quat(const Signal& s, std::size_t r)
{
  return Eigen::Quaterniond(s.at(r, 0), s.at(r, 1), s.at(r, 2), s.at(r, 3));
}

double angleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b)
{
  return a.angularDistance(b) * 180.0 / M_PI;
}

using imu::testing::errorOf;

const std::vector<std::string> kQuat = { "Quat_q0", "Quat_q1", "Quat_q2", "Quat_q3" };
const std::vector<std::string> kMat = { "Mat[1][1]", "Mat[2][1]", "Mat[3][1]", "Mat[1][2]",
  "Mat[2][2]", "Mat[3][2]", "Mat[1][3]", "Mat[2][3]", "Mat[3][3]" };
} // namespace

TEST(XsensMT, TheFourDelimitersReadTheSameSamples)
{
  // the 2022 exports have no rate line and NaN sample times: the rate is given
  xsens::ReadOptions rate;
  rate.samplingRate = 100.0;
  const auto tab =
    xsens::readTrial({ kDir + "MT2022_ACC_GYRO_ROT_ALL_TAB_NAN_00B42D4B.txt" }, rate);
  const auto comma =
    xsens::readTrial({ kDir + "MT2022_ACC_GYRO_ROT_MAT_COMMA_00B42D4B.txt" }, rate);
  EXPECT_TRUE(std::isnan(tab.table.find("00B42D4B_ACCEL")->at(0, 0))) << "the NaN field";
  EXPECT_DOUBLE_EQ(tab.table.find("00B42D4B_ACCEL")->at(0, 1), -0.040975);
  for (const char* name : { "MT2022_ACC_GYRO_ROT_MAT_COMMA_00B42D4B.txt",
         "MT2022_ACC_GYRO_ROT_MAT_SEMICOLON_00B42D4B.txt",
         "MT2022_ACC_GYRO_ROT_MAT_SPACE_00B42D4B.txt" })
  {
    SCOPED_TRACE(name);
    const auto t = xsens::readTrial({ kDir + name }, rate);
    ASSERT_EQ(t.table.rows(), tab.table.rows());
    EXPECT_DOUBLE_EQ(t.table.samplingFrequency, tab.table.samplingFrequency);
    for (const char* sig : { "00B42D4B_ACCEL", "00B42D4B_GYRO" })
    {
      const Signal* a = t.table.find(sig);
      const Signal* b = tab.table.find(sig);
      ASSERT_TRUE(a && b) << sig;
      for (std::size_t r = 0; r < t.table.rows(); ++r)
      {
        for (int c = 0; c < 3; ++c)
        {
          // the tab file has NaN written in some fields (kept as NaN, nothing shifted)
          if (!std::isnan(b->at(r, c)))
          {
            EXPECT_DOUBLE_EQ(a->at(r, c), b->at(r, c)) << sig << " row " << r;
          }
        }
      }
      // the three MAT files hold the same numbers
      const Signal* m = comma.table.find(sig);
      ASSERT_TRUE(m);
      for (std::size_t r = 0; r < t.table.rows(); ++r)
      {
        for (int c = 0; c < 3; ++c)
        {
          EXPECT_DOUBLE_EQ(a->at(r, c), m->at(r, c)) << sig << " row " << r;
        }
      }
    }
    // the matrix files against the tab file's quaternion: the same orientation to print precision
    const Signal* o = t.table.find("00B42D4B_ORNT");
    const Signal* q = tab.table.find("00B42D4B_ORNT");
    ASSERT_TRUE(o && q);
    for (std::size_t r = 0; r < t.table.rows(); ++r)
    {
      EXPECT_LT(angleDeg(quat(*o, r), quat(*q, r)), 0.01) << "row " << r;
    }
  }
}

TEST(XsensMT, QuaternionMatrixAndEulerColumnsAreOneOrientation)
{
  Scratch s("orient");
  const std::string all = slurp(kDir + "MT2022_ACC_GYRO_ROT_ALL_TAB_NAN_00B42D4B.txt");
  xsens::ReadOptions rate;
  rate.samplingRate = 100.0;
  const auto fromQuat = xsens::readTrial({ s.write("Q_00B42D4B.txt", all) }, rate);
  const auto fromMat =
    xsens::readTrial({ s.write("M_00B42D4B.txt", withoutColumns(all, kQuat)) }, rate);
  auto dropBoth = kQuat;
  dropBoth.insert(dropBoth.end(), kMat.begin(), kMat.end());
  const auto fromEuler =
    xsens::readTrial({ s.write("E_00B42D4B.txt", withoutColumns(all, dropBoth)) }, rate);
  EXPECT_NE(fromMat.table.metadata.at("XsensNotes").find("Mat[i][j]"), std::string::npos);
  EXPECT_NE(fromEuler.table.metadata.at("XsensNotes").find("Roll/Pitch/Yaw"), std::string::npos);
  const Signal* q = fromQuat.table.find("00B42D4B_ORNT");
  const Signal* m = fromMat.table.find("00B42D4B_ORNT");
  const Signal* e = fromEuler.table.find("00B42D4B_ORNT");
  ASSERT_TRUE(q && m && e);
  ASSERT_GT(fromQuat.table.rows(), 0u);
  for (std::size_t r = 0; r < fromQuat.table.rows(); ++r)
  {
    // the yaw of about -116 deg makes a transposed matrix or another Euler order tens of degrees
    // off
    EXPECT_LT(angleDeg(quat(*q, r), quat(*m, r)), 0.01) << "row " << r;
    EXPECT_LT(angleDeg(quat(*q, r), quat(*e, r)), 0.01) << "row " << r;
  }
  // the Euler-only file MT Manager wrote
  const auto euler =
    xsens::readTrial({ kDir + "MT2022_ACC_GYRO_ROT_EULER_TAB_00B42D4F.txt" }, rate);
  const Signal* eo = euler.table.find("00B42D4F_ORNT");
  ASSERT_TRUE(eo);
  EXPECT_NEAR(quat(*eo, 0).norm(), 1.0, 1e-12);
}

TEST(XsensMT, OldAndNewHeadersGiveTheRate)
{
  const auto old = xsens::readTrial({ kDir + "MT46_01-000_00B42D4D.txt" });
  EXPECT_DOUBLE_EQ(old.table.samplingFrequency, 100.0);
  EXPECT_NE(old.table.metadata.at("XsensNotes").find("Update Rate"), std::string::npos);
  // 2022: no rate line and NaN sample times: an error asking for the rate
  const std::string p = kDir + "MT2022_ACC_GYRO_ROT_ALL_TAB_NAN_00B42D4B.txt";
  const std::string err = errorOf([&] { xsens::readTrial({ p }); });
  EXPECT_EQ(err.rfind(p + ": no sampling rate", 0), 0u) << err;
  // from SampleTimeFine (100 us ticks) where it is there: 00B421AF's steps of 100 ticks
  Scratch s("rate");
  const std::string fine = s.write("F_00000001.txt",
    "PacketCounter\tSampleTimeFine\tAcc_X\tAcc_Y\tAcc_Z\n1\t4294967100\t0\t0\t9."
    "8\n2\t4294967200\t0\t0\t9.8\n"
    "3\t4\t0\t0\t9.8\n5\t204\t0\t0\t9.8\n");
  const auto fromFine = xsens::readTrial({ fine });
  EXPECT_NEAR(fromFine.table.samplingFrequency, 100.0, 1e-9) << "32-bit wrap and a gap";
  EXPECT_EQ(fromFine.table.rows(), 5u);
  xsens::ReadOptions o;
  o.samplingRate = 60.0;
  const auto given = xsens::readTrial({ p }, o);
  EXPECT_DOUBLE_EQ(given.table.samplingFrequency, 60.0);
  EXPECT_DOUBLE_EQ(given.table.time[1], 1.0 / 60.0);
  EXPECT_EQ(given.table.metadata.at("XsensCoordinateSystem"), "ENU");
  EXPECT_EQ(given.table.metadata.at("XsensProductCode"), "MTW2-3A7G6");
}

TEST(XsensMT, OrientationAgreesWithGravityAndTheGyro)
{
  // A 2-sensor MTw trial (acc, gyr, mag, matrix) at 100 Hz
  const auto files = xsens::trialFiles(kDir + "MT_012005D6_031-000_00B421AF.txt");
  ASSERT_EQ(files.size(), 2u);
  const auto t = xsens::readTrial(files);
  ASSERT_EQ(t.table.rows(), 6951u - 3583u + 1u);
  EXPECT_DOUBLE_EQ(t.table.samplingFrequency, 100.0);
  EXPECT_TRUE(t.unknownColumns.empty());
  for (const char* id : { "00B421AF", "00B4227B" })
  {
    SCOPED_TRACE(id);
    const Signal* a = t.table.find(std::string(id) + "_ACCEL");
    const Signal* g = t.table.find(std::string(id) + "_GYRO");
    const Signal* m = t.table.find(std::string(id) + "_MAGN");
    const Signal* o = t.table.find(std::string(id) + "_ORNT");
    ASSERT_TRUE(a && g && m && o);
    // sensor-to-earth: the specific force turned into the earth frame averages to +g up
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t r = 0; r < t.table.rows(); ++r)
    {
      mean += quat(*o, r) * Eigen::Vector3d(a->at(r, 0), a->at(r, 1), a->at(r, 2));
    }
    mean /= double(t.table.rows());
    EXPECT_NEAR(mean.z(), 9.81, 0.3);
    EXPECT_LT(mean.head<2>().norm(), 0.3);
    // the body rate from consecutive orientations, q_k^-1 q_k+1, against the gyro
    double err = 0, mag = 0;
    for (std::size_t r = 0; r + 1 < t.table.rows(); ++r)
    {
      const Eigen::AngleAxisd d(quat(*o, r).conjugate() * quat(*o, r + 1));
      const Eigen::Vector3d w = d.axis() * d.angle() * 100.0;
      const Eigen::Vector3d gyro(0.5 * (g->at(r, 0) + g->at(r + 1, 0)),
        0.5 * (g->at(r, 1) + g->at(r + 1, 1)), 0.5 * (g->at(r, 2) + g->at(r + 1, 2)));
      err += (w - gyro).squaredNorm();
      mag += gyro.squaredNorm();
    }
    EXPECT_LT(std::sqrt(err / mag), 0.2) << "relative rate error";
  }
}

TEST(XsensMT, OpenSenseLowerBodyTrialWithItsMapping)
{
  const auto files = xsens::trialFiles(kDir + "MT_012005D6_009-001_00B42268.txt");
  ASSERT_EQ(files.size(), 8u);
  xsens::ReadOptions o;
  o.mapping = xsens::readMapping(kDir + "myIMUMappings.xml");
  EXPECT_EQ(o.mapping.points.size(), 8u);
  EXPECT_EQ(o.mapping.points.at("00B42268"), "sternum");
  EXPECT_EQ(o.mapping.points.at("00B42279"), "pelvis");
  EXPECT_EQ(o.mapping.points.at("00B4227C"), "upper_leg_right");
  EXPECT_EQ(o.mapping.points.at("00B421E6"), "foot_left");
  const auto t = xsens::readTrial(files, o);
  // all start at counter 472; the longest (00B4227D) ends at 2976, the shortest (00B421E6) at 2903
  ASSERT_EQ(t.table.rows(), 2976u - 472u + 1u);
  for (const char* p : { "pelvis", "sternum", "upper_leg_left", "upper_leg_right", "lower_leg_left",
         "lower_leg_right", "foot_left", "foot_right" })
  {
    const Signal* ornt = t.table.find(std::string(p) + "_ORNT");
    ASSERT_TRUE(ornt) << p;
    EXPECT_TRUE(std::isfinite(ornt->at(0, 0))) << p;
    EXPECT_TRUE(t.table.find(std::string(p) + "_ACCEL")) << p;
  }
  const Signal* foot = t.table.find("foot_left_ORNT");
  EXPECT_TRUE(std::isfinite(foot->at(2903 - 472, 0)));
  EXPECT_TRUE(std::isnan(foot->at(2903 - 472 + 1, 0))) << "no sample after the file's end";
  EXPECT_NE(t.table.metadata.at("XsensNotes").find("00B421E6: samples 0 to 2431 of 2505"),
    std::string::npos)
    << t.table.metadata.at("XsensNotes");
  // the date/UTC columns are known, nothing is unknown
  EXPECT_TRUE(t.unknownColumns.empty());
}

TEST(XsensMT, CounterGapsStayAsNaNRowsAndWrapsUnwrap)
{
  Scratch s("counter");
  const std::string head =
    "// Update Rate: 100.0Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\tUnknownThing\n";
  const std::string p = s.write("G_00000001.txt",
    head +
      "65533\t1\t0\t0\t7\n65534\t2\t0\t0\t7\n65535\t3\t0\t0\t7\n00000\t4\t0\t0\t7\n"
      "00003\t7\t0\t0\t7\n00004\t8\t0\t0\t7\n");
  const auto t = xsens::readTrial({ p });
  ASSERT_EQ(t.table.rows(), 8u);
  const Signal* a = t.table.find("00000001_ACCEL");
  ASSERT_TRUE(a);
  const double expect[8] = { 1, 2, 3, 4, NAN, NAN, 7, 8 };
  for (std::size_t r = 0; r < 8; ++r)
  {
    if (std::isnan(expect[r]))
    {
      EXPECT_TRUE(std::isnan(a->at(r, 0))) << r;
    }
    else
    {
      EXPECT_EQ(a->at(r, 0), expect[r]) << r;
    }
    EXPECT_NEAR(t.table.time[r], r * 0.01, 1e-12);
  }
  const std::string notes = t.table.metadata.at("XsensNotes");
  EXPECT_NE(notes.find("2 samples missing in 1 counter gaps"), std::string::npos) << notes;
  EXPECT_NE(notes.find("wrapped 1 times"), std::string::npos) << notes;
  ASSERT_EQ(t.unknownColumns.size(), 1u);
  EXPECT_EQ(t.unknownColumns[0], "G_00000001.txt: UnknownThing");
  // a repeated counter is an error naming the line
  const std::string bad =
    s.write("B_00000001.txt", head + "00010\t1\t0\t0\t0\n00010\t1\t0\t0\t0\n");
  const std::string err = errorOf([&] { xsens::readTrial({ bad }); });
  EXPECT_NE(err.find(bad + ":4:1:"), std::string::npos) << err;
}

TEST(XsensMT, FilesThatDisagreeAreErrorsNamingThem)
{
  Scratch s("disagree");
  const std::string a = s.write("T_0000000A.txt",
    "// Update Rate: 100.0Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\n1\t0\t0\t9.8\n2\t0\t0\t9.8\n");
  const std::string b = s.write("T_0000000B.txt",
    "// Update Rate: 60.0Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\n1\t0\t0\t9.8\n2\t0\t0\t9.8\n");
  std::string err = errorOf([&] { xsens::readTrial({ a, b }); });
  EXPECT_NE(err.find("disagree in rate"), std::string::npos) << err;
  EXPECT_NE(err.find(a), std::string::npos) << err;
  EXPECT_NE(err.find(b), std::string::npos) << err;
  // without counters, the rows are the clock: other lengths are an error
  const std::string c =
    s.write("U_0000000C.txt", "// Update Rate: 100.0Hz\nAcc_X\tAcc_Y\tAcc_Z\n0\t0\t9.8\n");
  const std::string d = s.write(
    "U_0000000D.txt", "// Update Rate: 100.0Hz\nAcc_X\tAcc_Y\tAcc_Z\n0\t0\t9.8\n0\t0\t9.8\n");
  err = errorOf([&] { xsens::readTrial(xsens::trialFiles(c)); });
  EXPECT_NE(err.find("disagree in length"), std::string::npos) << err;
  EXPECT_NE(err.find(c), std::string::npos) << err;
  EXPECT_NE(err.find(d), std::string::npos) << err;
  // counters that never meet
  const std::string e = s.write("V_0000000E.txt",
    "// Update Rate: "
    "100.0Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\n100\t0\t0\t9.8\n101\t0\t0\t9.8\n");
  err = errorOf([&] { xsens::readTrial({ a, e }); });
  EXPECT_NE(err.find("do not overlap"), std::string::npos) << err;
}

TEST(XsensMT, MappingErrorsNameTheLine)
{
  Scratch s("mapping");
  const std::string trial = s.write("M_00B42268.txt",
    "// Update Rate: 100.0Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\n1\t0\t0\t9.8\n");
  const std::string text = s.write("ok.txt", "# my lab's sensors\n_00B42268 = pelvis\n");
  xsens::ReadOptions o;
  o.mapping = xsens::readMapping(text);
  EXPECT_TRUE(xsens::readTrial({ trial }, o).table.find("pelvis_ACCEL"));

  const std::string unknownPoint = s.write("p.txt", "00B42268=pelvis\n00B42269=left_elbow_thing\n");
  std::string err = errorOf([&] { xsens::readMapping(unknownPoint); });
  EXPECT_NE(err.find(unknownPoint + ":2:"), std::string::npos) << err;
  EXPECT_NE(err.find("left_elbow_thing"), std::string::npos) << err;

  const std::string unknownSensor = s.write("s.txt", "00B42268=pelvis\n\n00B4FFFF=sternum\n");
  o.mapping = xsens::readMapping(unknownSensor);
  err = errorOf([&] { xsens::readTrial({ trial }, o); });
  EXPECT_NE(err.find(unknownSensor + ":3:"), std::string::npos) << err;
  EXPECT_NE(err.find("00B4FFFF"), std::string::npos) << err;

  const std::string twice = s.write("t.txt", "00B42268=pelvis\n00B42269=pelvis\n");
  err = errorOf([&] { xsens::readMapping(twice); });
  EXPECT_NE(err.find(twice + ":2:"), std::string::npos) << err;

  const std::string xml = s.write("m.xml",
    "<?xml version=\"1.0\"?>\n<OpenSimDocument><XsensDataReaderSettings><ExperimentalSensors>\n"
    "<ExperimentalSensor "
    "name=\"_00B42268\"><name_in_model>pelvis_imu</name_in_model></ExperimentalSensor>\n"
    "<ExperimentalSensor "
    "name=\"_00B4FFFF\"><name_in_model>wing_imu</name_in_model></ExperimentalSensor>\n"
    "</ExperimentalSensors></XsensDataReaderSettings></OpenSimDocument>\n");
  err = errorOf([&] { xsens::readMapping(xml); });
  EXPECT_NE(err.find(xml + ":4:"), std::string::npos) << err;
  EXPECT_NE(err.find("wing_imu"), std::string::npos) << err;

  const std::string broken = s.write("b.xml", "<?xml version=\"1.0\"?>\n<a>\n<b></a>\n");
  err = errorOf([&] { xsens::readMapping(broken); });
  EXPECT_EQ(err.rfind(broken + ":", 0), 0u) << err;
  EXPECT_NE(err.find("not well-formed XML"), std::string::npos) << err;
}

TEST(XsensMT, MalformedFilesNameFileLineAndColumn)
{
  Scratch s("bad");
  const std::string head = "// Update Rate: 100.0Hz\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\n";
  struct Case
  {
    std::string body, where, what;
  };
  const std::vector<Case> cases = {
    { head + "1\t0\t0\t9.8\n2\t0\tx7\t9.8\n", ":4:3:", "not a number" },
    { head + "1\t0\t0\n", ":3:", "3 fields" },
    { head + "1\t0\t0\t9.8\t5\n", ":3:5:", "more fields" },
    { head + "70000\t0\t0\t9.8\n", ":3:1:", "16-bit" },
    { "// Update Rate: fast\n" + head.substr(head.find('\n') + 1) + "1\t0\t0\t9.8\n",
      ":1:", "update rate" },
    { "// Coordinate system: XYZ\n" + head + "1\t0\t0\t9.8\n", ":1:", "coordinate system" },
    { "hello\tworld\n1\t2\n", ":1:", "no Xsens column names" },
    { "// only a header\n", "", "no column line" },
    { head, "", "no samples" },
    { std::string("\0\xff\x01", 3), "", "" },
  };
  for (std::size_t i = 0; i < cases.size(); ++i)
  {
    const std::string p = s.write("C" + std::to_string(i) + "_00000001.txt", cases[i].body);
    const std::string err = errorOf([&] { xsens::readTrial({ p }); });
    SCOPED_TRACE(err);
    EXPECT_EQ(err.rfind(p + cases[i].where, 0), 0u) << "case " << i;
    EXPECT_NE(err.find(cases[i].what), std::string::npos) << "case " << i;
  }
}

TEST(XsensMT, NEDOrientationIsTurnedIntoENU)
{
  Scratch s("ned");
  // identity in NED: the sensor's x north, y east, z down
  const std::string p = s.write("N_00000001.txt",
    "// Update Rate: 100.0Hz\n// Coordinate system: "
    "NED\nPacketCounter\tAcc_X\tAcc_Y\tAcc_Z\tQuat_q0\tQuat_q1\t"
    "Quat_q2\tQuat_q3\n1\t0\t0\t-9.8\t1\t0\t0\t0\n");
  const auto t = xsens::readTrial({ p });
  const Signal* o = t.table.find("00000001_ORNT");
  ASSERT_TRUE(o);
  const Eigen::Quaterniond q = quat(*o, 0);
  EXPECT_LT((q * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12); // x -> north
  EXPECT_LT((q * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitX()).norm(), 1e-12); // y -> east
  EXPECT_LT((q * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitZ()).norm(), 1e-12); // z -> down
}

TEST(XsensMT, FreeAccelerationIsInTheEarthFrame)
{
  Scratch s("freeacc");
  // ENU export: FreeAcc_E/N/U as they are
  const std::string enu = s.write("F_00000001.txt",
    "// Update Rate: 100.0Hz\n// Coordinate system: "
    "ENU\nPacketCounter\tFreeAcc_E\tFreeAcc_N\tFreeAcc_U\n"
    "1\t1\t2\t3\n");
  const Signal* a = nullptr;
  const auto t1 = xsens::readTrial({ enu });
  a = t1.table.find("00000001_MISC");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->componentNames[0], "free_acc_x");
  EXPECT_DOUBLE_EQ(a->at(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(a->at(0, 1), 2.0);
  EXPECT_DOUBLE_EQ(a->at(0, 2), 3.0);
  // NED export: x north, y east, z down -> east 2, north 1, up -3
  const std::string ned = s.write("G_00000001.txt",
    "// Update Rate: 100.0Hz\n// Coordinate system: "
    "NED\nPacketCounter\tFreeAcc_X\tFreeAcc_Y\tFreeAcc_Z\n"
    "1\t1\t2\t3\n");
  const auto t2 = xsens::readTrial({ ned });
  a = t2.table.find("00000001_MISC");
  ASSERT_TRUE(a);
  EXPECT_DOUBLE_EQ(a->at(0, 0), 2.0);
  EXPECT_DOUBLE_EQ(a->at(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(a->at(0, 2), -3.0);
}
