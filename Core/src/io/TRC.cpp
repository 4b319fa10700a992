// SPDX-License-Identifier: BSD-3-Clause
// The .trc reader (imu/io/TRC.h). Written by hand: no packaged library reads it.
#include "imu/io/TRC.h"

#include "imu/base/Text.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <vector>

namespace imu
{
namespace trc
{

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> cells(const std::string& line)
{
  std::vector<std::string> out;
  std::size_t b = 0;
  for (;;)
  {
    const std::size_t e = line.find('\t', b);
    std::string c = line.substr(b, e == std::string::npos ? std::string::npos : e - b);
    while (!c.empty() && (c.back() == '\r' || c.back() == ' '))
    {
      c.pop_back();
    }
    while (!c.empty() && c.front() == ' ')
    {
      c.erase(c.begin());
    }
    out.push_back(c);
    if (e == std::string::npos)
    {
      break;
    }
    b = e + 1;
  }
  return out;
}

[[noreturn]] void fail(
  const std::string& file, std::size_t line, std::size_t col, const std::string& msg)
{
  throw imu::Error(
    file + ":" + std::to_string(line) + (col ? ":" + std::to_string(col) : "") + ": " + msg, file,
    line, col, msg);
}

bool parseNumber(const std::string& s, double& v)
{
  if (s.empty() || s == "NaN" || s == "nan" || s == "-nan(ind)")
  {
    v = kNaN;
    return true;
  }
  const char* b = s.data();
  const char* e = b + s.size();
  if (*b == '+')
  {
    ++b;
  }
  auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}
} // namespace

SignalTable read(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
  {
    fail(path, 0, 0, "cannot be opened");
  }
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);)
  {
    lines.push_back(l);
  }
  if (lines.size() < 5)
  {
    fail(path, lines.size(), 0,
      "a .trc file has at least 5 header lines, this one " + std::to_string(lines.size()));
  }
  if (lines[0].rfind("PathFileType", 0) != 0)
  {
    fail(path, 1, 1, "the first line does not start with PathFileType: not a .trc file");
  }
  const std::vector<std::string> keys = cells(lines[1]), values = cells(lines[2]);
  std::map<std::string, std::string> header;
  for (std::size_t k = 0; k < keys.size() && k < values.size(); ++k)
  {
    header[keys[k]] = values[k];
  }
  auto headerNumber = [&](const std::string& key, double& v)
  {
    auto it = header.find(key);
    if (it == header.end())
    {
      fail(path, 2, 0, "the header has no " + key);
    }
    if (!parseNumber(it->second, v) || !std::isfinite(v))
    {
      fail(path, 3, 0, key + " '" + text::printable(it->second) + "' is not a number");
    }
  };
  double rate = 0, numFrames = 0, numMarkers = 0;
  headerNumber("DataRate", rate);
  headerNumber("NumFrames", numFrames);
  headerNumber("NumMarkers", numMarkers);
  const std::string units = header.count("Units") ? header["Units"] : "";
  double toM = 0;
  if (units == "mm")
  {
    toM = 0.001;
  }
  else if (units == "cm")
  {
    toM = 0.01;
  }
  else if (units == "m")
  {
    toM = 1.0;
  }
  else
  {
    fail(path, 3, 0, "Units '" + text::printable(units) + "' is none of mm, cm, m");
  }
  // Marker names on line 4 after Frame# and Time, in order. Writers differ in how many
  // empty cells follow each (Motion Analysis two, OpenSim one, some put one before the
  // first), so only their order counts; the data rows hold 3 columns per marker.
  const std::vector<std::string> names = cells(lines[3]);
  std::vector<std::string> markers;
  for (std::size_t c = 2; c < names.size(); ++c)
  {
    if (!names[c].empty())
    {
      markers.push_back(names[c]);
    }
  }
  if (markers.size() != static_cast<std::size_t>(numMarkers))
  {
    fail(path, 4, 0,
      std::to_string(markers.size()) + " marker names, the header's NumMarkers says " +
        text::number(numMarkers));
  }
  {
    std::set<std::string> seen;
    for (const auto& m : markers)
    {
      if (!seen.insert(m).second)
      {
        fail(path, 4, 0, "marker name '" + text::printable(m) + "' appears twice");
      }
    }
  }
  SignalTable t;
  t.samplingFrequency = rate;
  std::vector<std::vector<double>> rows;
  const std::size_t width = 2 + 3 * markers.size();
  double firstFrame = kNaN;
  for (std::size_t i = 5; i < lines.size(); ++i)
  {
    const std::vector<std::string> c = cells(lines[i]);
    bool blank = true;
    for (const auto& x : c)
    {
      blank = blank && x.empty();
    }
    if (blank)
    {
      continue;
    }
    if (c.size() < 2)
    {
      fail(path, i + 1, 0, "a data row needs a frame number and a time");
    }
    if (c.size() > width)
    {
      for (std::size_t k = width; k < c.size(); ++k)
      {
        if (!c[k].empty())
        {
          fail(path, i + 1, k + 1,
            "more cells than Frame#, Time and 3 per marker (" + std::to_string(width) + ")");
        }
      }
    }
    std::vector<double> row(width, kNaN);
    for (std::size_t k = 0; k < width && k < c.size(); ++k)
    {
      if (!parseNumber(c[k], row[k]))
      {
        fail(path, i + 1, k + 1, "'" + text::printable(c[k]) + "' is not a number");
      }
    }
    if (!std::isfinite(row[1]))
    {
      fail(path, i + 1, 2, "the time is missing");
    }
    if (!rows.empty() && !(row[1] > rows.back()[1]))
    {
      fail(path, i + 1, 2, "time " + text::number(row[1], 10) + " s does not increase");
    }
    if (rows.empty())
    {
      firstFrame = row[0];
    }
    rows.push_back(std::move(row));
  }
  if (rows.size() != static_cast<std::size_t>(numFrames))
  {
    fail(path, lines.size(), 0,
      std::to_string(rows.size()) + " data rows, the header's NumFrames says " +
        text::number(numFrames));
  }
  t.time.resize(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r)
  {
    t.time[r] = rows[r][1];
  }
  for (std::size_t m = 0; m < markers.size(); ++m)
  {
    Signal& s = t.addSignal(markers[m], "POS", "m", { "x", "y", "z" });
    long long missing = 0;
    for (std::size_t r = 0; r < rows.size(); ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        s.at(r, c) = rows[r][2 + 3 * m + static_cast<std::size_t>(c)] * toM;
      }
      missing += std::isnan(s.at(r, 0)) ? 1 : 0;
    }
    if (missing)
    {
      t.missingPerChannel[s.name()] = missing;
    }
  }
  t.metadata["SamplingFrequency"] = text::shortest(rate);
  t.metadata["TRCUnits"] = units;
  if (std::isfinite(firstFrame))
  {
    t.metadata["TRCFirstFrame"] = text::shortest(firstFrame);
  }
  return t;
}

} // namespace trc
} // namespace imu
