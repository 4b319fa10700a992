// SPDX-License-Identifier: BSD-3-Clause
// The OpenSim writers against OpenSim's own files (Data/opensim-examples, from opensim-core:
// an IK result .mot and two OpenSense quaternion .sto): one reader written here after
// OpenSim's STOFileAdapter rules (header lines to `endheader`, `key=value` pairs, a tab-
// separated column line, rows of tab-separated cells, quaternions as `w,x,y,z`) reads both
// the examples and the written files; the headers, the layout and the values must agree.
#include "imu/io/OpenSim.h"

#include "imu/base/Error.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace imu;
namespace fs = std::filesystem;

namespace
{
const std::string kDir = std::string(IMU_SOURCE_DIR) + "/Data/opensim-examples/";

struct Table
{
  std::vector<std::string> headerLines;    ///< before endheader
  std::map<std::string, std::string> keys; ///< key=value among them
  std::vector<std::string> labels;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> split(const std::string& s, char d)
{
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, d))
  {
    out.push_back(cur);
  }
  if (!s.empty() && s.back() == d)
  {
    out.emplace_back();
  }
  return out;
}

std::string trim(const std::string& s)
{
  const auto a = s.find_first_not_of(" \t\r");
  const auto b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

Table readStorage(const std::string& path)
{
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  Table t;
  std::string line;
  bool header = true;
  while (std::getline(in, line))
  {
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    if (header)
    {
      if (trim(line) == "endheader")
      {
        header = false;
        continue;
      }
      t.headerLines.push_back(line);
      const auto eq = line.find('=');
      if (eq != std::string::npos)
      {
        t.keys[trim(line.substr(0, eq))] = trim(line.substr(eq + 1));
      }
      continue;
    }
    if (t.labels.empty())
    {
      for (auto& l : split(line, '\t'))
      {
        if (!trim(l).empty())
        {
          t.labels.push_back(trim(l));
        }
      }
      continue;
    }
    if (trim(line).empty())
    {
      continue;
    }
    auto cells = split(line, '\t');
    for (auto& c : cells)
    {
      c = trim(c);
    }
    while (!cells.empty() && cells.back().empty())
    {
      cells.pop_back();
    }
    t.rows.push_back(cells);
  }
  return t;
}

double num(const std::string& s)
{
  if (s == "NaN")
  {
    return NAN;
  }
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  EXPECT_TRUE(r.ec == std::errc() && r.ptr == s.data() + s.size()) << "'" << s << "'";
  return v;
}

std::string tmp(const std::string& name)
{
  return (fs::temp_directory_path() / ("imu_opensim_" + std::to_string(::getpid()) + "_" + name))
    .string();
}

SignalTable orientations()
{
  SignalTable t;
  t.samplingFrequency = 100.0;
  for (int i = 0; i < 5; ++i)
  {
    t.time.push_back(i * 0.01);
  }
  const char* points[] = { "pelvis", "upper_leg_right", "lower_leg_left", "foot_right" };
  int k = 0;
  for (const char* p : points)
  {
    Signal& s = t.addSignal(p, "ORNT", "n/a", { "w", "x", "y", "z" });
    for (std::size_t r = 0; r < t.rows(); ++r)
    {
      const double a = 0.1 * double(r + k), c = std::cos(a), sn = std::sin(a);
      s.at(r, 0) = c;
      s.at(r, 1) = sn * 0.6;
      s.at(r, 2) = sn * 0.8;
      s.at(r, 3) = 0.0;
    }
    ++k;
  }
  t.find("foot_right_ORNT")->at(2, 1) = NAN;
  return t;
}
} // namespace

TEST(OpenSim, QuaternionFileHasOpenSensesLayout)
{
  const Table ref = readStorage(kDir + "orientation_quats.sto");
  const Table ref2 = readStorage(kDir + "imuOrientations.sto");
  ASSERT_FALSE(ref.rows.empty());
  const SignalTable in = orientations();
  const std::string path = tmp("q.sto");
  opensim::writeQuaternions(path, in);
  const Table out = readStorage(path);
  // every header key OpenSim's files have, with the same values where they are fixed
  for (const Table* r : { &ref, &ref2 })
  {
    for (const auto& [k, v] : r->keys)
    {
      ASSERT_TRUE(out.keys.count(k)) << k;
      if (k == "DataType" || k == "version")
      {
        EXPECT_EQ(out.keys.at(k), v) << k;
      }
    }
    EXPECT_EQ(r->labels.front(), "time");
  }
  EXPECT_EQ(out.keys.at("DataRate"), "100.000000");
  EXPECT_EQ(out.headerLines.size(), ref.headerLines.size());
  // the layout: time, then one w,x,y,z cell per sensor with OpenSense's frame names
  const std::vector<std::string> labels = { "time", "pelvis_imu", "femur_r_imu", "tibia_l_imu",
    "calcn_r_imu" };
  EXPECT_EQ(out.labels, labels);
  for (const auto& l : labels)
  {
    if (l != "time")
    {
      EXPECT_NE(std::find(ref.labels.begin(), ref.labels.end(), l), ref.labels.end())
        << l << " is one of OpenSense's example's frames";
    }
  }
  for (const Table* t : { &ref, &out })
  {
    for (const auto& row : t->rows)
    {
      ASSERT_EQ(row.size(), t->labels.size());
      for (std::size_t c = 1; c < row.size(); ++c)
      {
        EXPECT_EQ(split(row[c], ',').size(), 4u) << row[c];
      }
    }
  }
  ASSERT_EQ(out.rows.size(), in.rows());
  for (std::size_t r = 0; r < in.rows(); ++r)
  {
    EXPECT_EQ(num(out.rows[r][0]), in.time[r]);
    int c = 1;
    for (const char* p : { "pelvis", "upper_leg_right", "lower_leg_left", "foot_right" })
    {
      const auto q = split(out.rows[r][c++], ',');
      const Signal* s = in.find(std::string(p) + "_ORNT");
      for (int k = 0; k < 4; ++k)
      {
        const double v = num(q[k]);
        if (std::isnan(s->at(r, k)))
        {
          EXPECT_TRUE(std::isnan(v));
        }
        else
        {
          EXPECT_EQ(v, s->at(r, k)) << p << " row " << r;
        }
      }
    }
  }
  opensim::WriteOptions o;
  o.openSenseNames = false;
  opensim::writeQuaternions(path, in, o);
  EXPECT_EQ(readStorage(path).labels[1], "pelvis");
  fs::remove(path);
}

TEST(OpenSim, MotionFileHasTheHeaderOfOpenSimsIK)
{
  const Table ref = readStorage(kDir + "leg69_IK_swing.mot");
  ASSERT_FALSE(ref.rows.empty());
  SignalTable in;
  in.samplingFrequency = 50.0;
  for (int i = 0; i < 4; ++i)
  {
    in.time.push_back(0.5 + i * 0.02);
  }
  Signal& hip = in.addSignal("hip_right", "JNTANG", "deg", { "flexion", "adduction", "rotation" });
  Signal& inc = in.addSignal("hip_right_included", "JNTANG", "deg", { "" });
  for (std::size_t r = 0; r < in.rows(); ++r)
  {
    hip.at(r, 0) = 10.0 + double(r) / 3.0;
    hip.at(r, 1) = -2.5;
    hip.at(r, 2) = double(r);
    inc.at(r, 0) = 170.0 - double(r);
  }
  hip.at(1, 1) = NAN;
  const std::string path = tmp("a.mot");
  opensim::writeMotion(path, in);
  const Table out = readStorage(path);
  for (const auto& [k, v] : ref.keys)
  {
    ASSERT_TRUE(out.keys.count(k)) << k;
  }
  EXPECT_EQ(out.headerLines.front(), "Coordinates");
  EXPECT_EQ(ref.headerLines.front().find('='), std::string::npos) << "the first line is a name";
  EXPECT_EQ(out.keys.at("version"), ref.keys.at("version"));
  EXPECT_EQ(out.keys.at("inDegrees"), "yes");
  EXPECT_EQ(ref.keys.at("inDegrees"), "yes");
  // nRows / nColumns as OpenSim counts them (the example's own: rows, columns with time)
  EXPECT_EQ(std::stoul(ref.keys.at("nRows")), ref.rows.size());
  EXPECT_EQ(std::stoul(ref.keys.at("nColumns")), ref.labels.size());
  EXPECT_EQ(std::stoul(out.keys.at("nRows")), in.rows());
  EXPECT_EQ(std::stoul(out.keys.at("nColumns")), out.labels.size());
  const std::vector<std::string> labels = { "time", "hip_right_flexion", "hip_right_adduction",
    "hip_right_rotation", "hip_right_included" };
  EXPECT_EQ(out.labels, labels);
  ASSERT_EQ(out.rows.size(), in.rows());
  for (std::size_t r = 0; r < in.rows(); ++r)
  {
    ASSERT_EQ(out.rows[r].size(), labels.size());
    EXPECT_EQ(num(out.rows[r][0]), in.time[r]);
    EXPECT_EQ(num(out.rows[r][1]), hip.at(r, 0));
    EXPECT_EQ(num(out.rows[r][4]), inc.at(r, 0));
  }
  EXPECT_TRUE(std::isnan(num(out.rows[1][2])));
  fs::remove(path);
}

TEST(OpenSim, ErrorsNameTheFile)
{
  SignalTable empty;
  empty.time = { 0.0 };
  std::string err;
  try
  {
    opensim::writeQuaternions(tmp("none.sto"), empty);
  }
  catch (const imu::Error& e)
  {
    err = e.what();
  }
  EXPECT_NE(err.find("none.sto: the table has no <point>_ORNT"), std::string::npos) << err;
  err.clear();
  try
  {
    opensim::writeMotion("/nonexistent-dir/x.mot", orientations());
  }
  catch (const imu::Error& e)
  {
    err = e.what();
  }
  EXPECT_NE(err.find("/nonexistent-dir/x.mot"), std::string::npos) << err;
  EXPECT_EQ(opensim::openSenseFrameName("upper_arm_left"), "humerus_l_imu");
  EXPECT_EQ(opensim::openSenseFrameName("imu7"), "imu7_imu");
}
