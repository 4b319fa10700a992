// SPDX-License-Identifier: BSD-3-Clause
// OpenSim's Storage text tables (imu/io/OpenSim.h). Written by hand: OpenSim is not
// packaged for Debian.
#include "imu/io/OpenSim.h"

#include "imu/base/Error.h"
#include "imu/base/FileIO.h"
#include "imu/base/Text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

namespace imu
{
namespace opensim
{

namespace
{
std::string value(double v, int digits)
{
  if (std::isnan(v))
  {
    return "NaN";
  }
  if (std::isinf(v))
  {
    return v > 0 ? "Inf" : "-Inf";
  }
  if (digits <= 0)
  {
    return text::shortest(v);
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return buf;
}

std::string timeValue(double t)
{
  return std::isfinite(t) ? text::shortest(t) : "NaN";
}

void commit(const std::string& path, const std::string& content)
{
  try
  {
    io::AtomicFile f(path);
    f.write(content);
    f.commit();
  }
  catch (const imu::Error&)
  {
    throw;
  }
  catch (const std::exception& e)
  {
    throw imu::Error(path + ": " + e.what(), path, 0, 0, e.what());
  }
}

[[noreturn]] void fail(const std::string& path, const std::string& msg)
{
  throw imu::Error(path + ": " + msg, path, 0, 0, msg);
}
} // namespace

std::string openSenseFrameName(const std::string& p)
{
  static const std::map<std::string, std::string> names = { { "pelvis", "pelvis_imu" },
    { "sternum", "torso_imu" }, { "head", "head_imu" }, { "upper_leg_right", "femur_r_imu" },
    { "upper_leg_left", "femur_l_imu" }, { "lower_leg_right", "tibia_r_imu" },
    { "lower_leg_left", "tibia_l_imu" }, { "foot_right", "calcn_r_imu" },
    { "foot_left", "calcn_l_imu" }, { "upper_arm_right", "humerus_r_imu" },
    { "upper_arm_left", "humerus_l_imu" }, { "forearm_right", "radius_r_imu" },
    { "forearm_left", "radius_l_imu" }, { "hand_right", "hand_r_imu" },
    { "hand_left", "hand_l_imu" } };
  const auto it = names.find(p);
  if (it != names.end())
  {
    return it->second;
  }
  return p.size() > 4 && p.compare(p.size() - 4, 4, "_imu") == 0 ? p : p + "_imu";
}

void writeMotion(const std::string& path, const SignalTable& table, const WriteOptions& options)
{
  struct Column
  {
    const Signal* s;
    int c;
    std::string name;
  };
  std::vector<Column> columns;
  bool angles = false;
  for (const auto& s : table.signals)
  {
    for (int c = 0; c < s.components(); ++c)
    {
      std::string name;
      if (s.type == "JNTANG")
      {
        angles = true;
        name = s.point + (s.componentNames[c].empty() ? "" : "_" + s.componentNames[c]);
      }
      else
      {
        name = s.name() + (s.componentNames[c].empty() ? "" : "_" + s.componentNames[c]);
      }
      columns.push_back({ &s, c, name });
    }
  }
  if (columns.empty())
  {
    fail(path, "the table has no signals to write as an OpenSim motion");
  }
  if (options.name.find_first_of("\r\n") != std::string::npos)
  {
    fail(path, "the motion's name has a line break");
  }
  std::string out;
  out += (options.name.empty() ? std::string("Coordinates") : options.name) + "\n";
  out += "version=1\n";
  out += "nRows=" + std::to_string(table.rows()) + "\n";
  out += "nColumns=" + std::to_string(columns.size() + 1) + "\n";
  out += std::string("inDegrees=") + (angles ? "yes" : "no") + "\n\n";
  out += "Units are S.I. units (second, meters, Newtons, ...)\n";
  out += angles ? "Angles are in degrees.\n" : "";
  out += "\nendheader\ntime";
  for (const auto& c : columns)
  {
    out += "\t" + c.name;
  }
  out += "\n";
  for (std::size_t r = 0; r < table.rows(); ++r)
  {
    out += timeValue(table.time[r]);
    for (const auto& c : columns)
    {
      out += "\t" + value(c.s->at(r, c.c), options.significantDigits);
    }
    out += "\n";
  }
  commit(path, out);
}

void writeQuaternions(
  const std::string& path, const SignalTable& table, const WriteOptions& options)
{
  std::vector<const Signal*> q;
  for (const auto& s : table.signals)
  {
    if (s.type == "ORNT" && s.components() == 4)
    {
      q.push_back(&s);
    }
  }
  if (q.empty())
  {
    fail(path, "the table has no <point>_ORNT quaternions to write for OpenSense");
  }
  double rate = table.samplingFrequency;
  if (!(rate > 0.0) || !std::isfinite(rate))
  {
    // an irregular table: the median step, as OpenSim would compute it
    std::vector<double> d;
    for (std::size_t i = 1; i < table.rows(); ++i)
    {
      d.push_back(table.time[i] - table.time[i - 1]);
    }
    if (!d.empty())
    {
      std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
      rate = d[d.size() / 2] > 0 ? 1.0 / d[d.size() / 2] : 0.0;
    }
    if (!(rate > 0.0) || !std::isfinite(rate))
    {
      fail(path, "no sampling rate (the table has none and fewer than two increasing times)");
    }
  }
  char rateText[64];
  std::snprintf(rateText, sizeof(rateText), "%.6f", rate);
  std::string out = std::string("DataRate=") + rateText + "\n";
  out += "DataType=Quaternion\nversion=3\nOpenSimVersion=4.1\nendheader\ntime";
  std::map<std::string, std::string> used;
  for (const Signal* s : q)
  {
    const std::string label = options.openSenseNames ? openSenseFrameName(s->point) : s->point;
    if (used.count(label))
    {
      fail(path,
        "the points " + used[label] + " and " + s->point + " both become the column " + label);
    }
    used[label] = s->point;
    out += "\t" + label;
  }
  out += "\n";
  for (std::size_t r = 0; r < table.rows(); ++r)
  {
    out += timeValue(table.time[r]);
    for (const Signal* s : q)
    {
      out += "\t";
      for (int c = 0; c < 4; ++c)
      {
        out += (c ? "," : "") + value(s->at(r, c), options.significantDigits);
      }
    }
    out += "\n";
  }
  commit(path, out);
}

} // namespace opensim
} // namespace imu
