// SPDX-License-Identifier: BSD-3-Clause
// APDM Opal CSV exports (imu/io/APDM.h). Written by hand: no packaged library reads them.
#include "imu/io/APDM.h"

#include "imu/base/Error.h"
#include "imu/base/FileIO.h"
#include "imu/base/Text.h"
#include "imu/base/TrackedPoints.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>

namespace imu
{
namespace apdm
{

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();

[[noreturn]] void fail(
  const std::string& file, std::size_t line, std::size_t col, const std::string& msg)
{
  throw imu::Error(file + (line ? ":" + std::to_string(line) : "") +
      (col ? ":" + std::to_string(col) : "") + ": " + msg,
    file, line, col, msg);
}

std::vector<std::string> cells(std::string_view line)
{
  std::vector<std::string> out;
  std::size_t b = 0;
  while (true)
  {
    const std::size_t e = line.find(',', b);
    std::string_view c = text::trim(line.substr(b, e == std::string_view::npos ? e : e - b));
    if (c.size() >= 2 && c.front() == '"' && c.back() == '"')
    {
      c = c.substr(1, c.size() - 2);
    }
    out.emplace_back(c);
    if (e == std::string_view::npos)
    {
      break;
    }
    b = e + 1;
  }
  return out;
}

bool parseNumber(std::string_view s, double& v)
{
  s = text::trim(s);
  if (s.empty() || s == "NaN" || s == "nan")
  {
    v = kNaN;
    return true;
  }
  if (s.front() == '+')
  {
    s.remove_prefix(1);
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string lower(std::string s)
{
  for (auto& c : s)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return s;
}

/// One column of the export.
struct Column
{
  std::string sensor, id, quantity, component, unit;
};

/// Quantity names of both layouts -> contract type ("" not read, "?" unknown).
std::string typeOf(const std::string& quantity)
{
  static const std::map<std::string, std::string> m = { { "Acceleration", "ACCEL" },
    { "Accelerometer", "ACCEL" }, { "Angular Velocity", "GYRO" }, { "Gyroscope", "GYRO" },
    { "Magnetic Field", "MAGN" }, { "Magnetometer", "MAGN" }, { "Orientation", "ORNT" },
    { "Temperature", "" }, { "Pressure", "" }, { "Barometer", "" } };
  const auto it = m.find(quantity);
  return it == m.end() ? "?" : it->second;
}

int componentOf(const std::string& type, const std::string& c)
{
  if (type == "ORNT")
  {
    return c == "S" || c == "Scalar" ? 0 : c == "X" ? 1 : c == "Y" ? 2 : c == "Z" ? 3 : -1;
  }
  return c == "X" ? 0 : c == "Y" ? 1 : c == "Z" ? 2 : -1;
}

/// The factor to the contract unit, 0 when the unit is not known.
double unitFactor(const std::string& type, const std::string& unit)
{
  if (unit.empty())
  {
    return 1.0; // format 7: APDM's SI
  }
  if (type == "ACCEL")
  {
    return unit == "m/s^2" || unit == "m/s/s" ? 1.0 : unit == "g" ? 9.80665 : 0.0;
  }
  if (type == "GYRO")
  {
    return unit == "rad/s" ? 1.0 : unit == "deg/s" ? M_PI / 180.0 : 0.0;
  }
  if (type == "MAGN")
  {
    return unit == "uT" || unit == "\xC2\xB5T" ? 1.0
      : unit == "mT"                           ? 1000.0
      : unit == "T"                            ? 1e6
                                               : 0.0;
  }
  return 1.0; // orientation: no unit
}
} // namespace

std::string apdmTrackedPoint(const std::string& label)
{
  static const std::map<std::string, std::string> m = { { "lumbar", "pelvis" },
    { "sacrum", "pelvis" }, { "pelvis", "pelvis" }, { "sternum", "sternum" },
    { "chest", "sternum" }, { "head", "head" }, { "right ankle", "lower_leg_right" },
    { "left ankle", "lower_leg_left" }, { "right shank", "lower_leg_right" },
    { "left shank", "lower_leg_left" }, { "right foot", "foot_right" },
    { "left foot", "foot_left" }, { "right thigh", "upper_leg_right" },
    { "left thigh", "upper_leg_left" }, { "right wrist", "forearm_right" },
    { "left wrist", "forearm_left" }, { "right upper arm", "upper_arm_right" },
    { "left upper arm", "upper_arm_left" }, { "right hand", "hand_right" },
    { "left hand", "hand_left" } };
  const auto it = m.find(lower(label));
  return it == m.end() ? std::string() : it->second;
}

bool isExport(const std::string& path)
{
  if (!io::isRegularFile(path))
  {
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t n = 0;
  while (n++ < 8 && std::getline(in, line))
  {
    if (line.rfind("Format=", 0) == 0)
    {
      return true;
    }
    if (line.rfind("Time,", 0) == 0)
    {
      return line.find("/Acceleration/") != std::string::npos ||
        line.find("/Angular Velocity/") != std::string::npos ||
        line.find("/Orientation/") != std::string::npos;
    }
  }
  return false;
}

Trial read(const std::string& path, const ReadOptions& options)
{
  std::string text;
  try
  {
    text = io::readRegularFile(path, 4ull << 30);
  }
  catch (const std::exception& e)
  {
    fail(path, 0, 0, e.what());
  }
  std::vector<std::string_view> lines;
  for (std::size_t at = 0; at < text.size();)
  {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos)
    {
      end = text.size();
    }
    std::string_view l(text.data() + at, end - at);
    if (!l.empty() && l.back() == '\r')
    {
      l.remove_suffix(1);
    }
    lines.push_back(l);
    at = end + 1;
  }
  Trial trial;
  std::vector<Column> columns; // columns[0] is the time
  std::size_t first = 0;       // the first data line (0-based)
  bool format7 = false;
  double rate = options.samplingRate, fileRate = 0.0;
  if (!lines.empty() && lines[0].rfind("Format=", 0) == 0)
  {
    format7 = true;
    const auto ids = cells(lines[0]);
    if (ids[0] != "Format=7")
    {
      fail(path, 1, 1, "'" + text::printable(ids[0]) + "': only APDM's CSV Format=7 is known");
    }
    if (lines.size() < 3)
    {
      fail(path, lines.size(), 0, "the three header lines of Format=7 are not all there");
    }
    const auto quantities = cells(lines[1]);
    const auto comps = cells(lines[2]);
    if (quantities[0] != "Time")
    {
      fail(path, 2, 1, "the quantity line does not start with Time");
    }
    columns.resize(std::max(quantities.size(), comps.size()));
    columns[0].quantity = "Time";
    std::string sensor, id, quantity;
    for (std::size_t c = 1; c < columns.size(); ++c)
    {
      if (c < ids.size() && !ids[c].empty())
      {
        id = ids[c];
        sensor = c + 3 < ids.size() && !ids[c + 3].empty() ? ids[c + 3] : ids[c];
        quantity.clear();
      }
      if (id.empty())
      {
        fail(path, 1, c + 1, "a column before the first sensor id");
      }
      if (c < quantities.size() && !quantities[c].empty())
      {
        quantity = quantities[c];
      }
      columns[c] = { sensor, id, quantity, c < comps.size() ? comps[c] : "", "" };
    }
    first = 3;
    trial.notes.push_back("APDM CSV Format=7");
  }
  else
  {
    std::size_t l = 0;
    for (; l < lines.size(); ++l)
    {
      const auto c = cells(lines[l]);
      if (c[0] == "Time")
      {
        break;
      }
      if (c[0] == "Sample Rate:")
      {
        if (c.size() < 2 || !parseNumber(c[1], fileRate) || !(fileRate > 0.0) ||
          !std::isfinite(fileRate))
        {
          fail(path, l + 1, 2, "the sample rate is not a number of Hz");
        }
      }
      else if (c[0] == "Test Name:" && c.size() > 1)
      {
        trial.table.metadata["TaskDescription"] = c[1];
      }
      else if (c[0].empty() || c[0].back() != ':')
      {
        fail(path, l + 1, 1,
          "not an APDM export: no 'Format=7' line and no 'Time,<sensor>/<quantity>/<axis>' column "
          "line");
      }
    }
    if (l == lines.size())
    {
      fail(path, 0, 0, "no 'Time,...' column line: not an APDM export");
    }
    const auto names = cells(lines[l]);
    std::vector<std::string> units;
    if (l + 1 < lines.size() && cells(lines[l + 1])[0] == "s")
    {
      units = cells(lines[l + 1]);
      first = l + 2;
    }
    else
    {
      first = l + 1;
    }
    columns.resize(names.size());
    columns[0].quantity = "Time";
    for (std::size_t c = 1; c < names.size(); ++c)
    {
      const std::string& n = names[c];
      const auto a = n.find('/');
      const auto b = a == std::string::npos ? a : n.find('/', a + 1);
      if (b == std::string::npos || n.find('/', b + 1) != std::string::npos)
      {
        columns[c] = { "", "", n, "", "" }; // listed as unknown below
        continue;
      }
      columns[c] = { n.substr(0, a), n.substr(0, a), n.substr(a + 1, b - a - 1), n.substr(b + 1),
        c < units.size() ? units[c] : "" };
    }
    trial.notes.push_back("APDM CSV with sensor/quantity/axis columns");
  }
  // Sensors and their signals.
  struct Slot
  {
    std::string type;
    int comp = -1;
    double factor = 1.0;
  };
  std::vector<Slot> slots(columns.size());
  std::vector<std::string> sensorOrder;
  std::map<std::string, std::string> idOf;
  std::set<std::string> notRead;
  for (std::size_t c = 1; c < columns.size(); ++c)
  {
    const Column& col = columns[c];
    const std::string type = col.sensor.empty() ? "?" : typeOf(col.quantity);
    if (type == "?")
    {
      if (!(col.quantity.empty() && col.component.empty() && col.sensor.empty()))
      {
        trial.unknownColumns.push_back((col.sensor.empty() ? "" : col.sensor + "/") + col.quantity +
          (col.component.empty() ? "" : "/" + col.component));
      }
      continue;
    }
    if (type.empty())
    {
      notRead.insert(col.quantity);
      continue;
    }
    const int comp = componentOf(type, col.component);
    if (comp < 0)
    {
      trial.unknownColumns.push_back(col.sensor + "/" + col.quantity + "/" + col.component);
      continue;
    }
    const double f = unitFactor(type, col.unit);
    if (f == 0.0)
    {
      fail(path, first, c + 1,
        "the unit '" + text::printable(col.unit) + "' of " + col.sensor + "/" + col.quantity +
          " is not known");
    }
    slots[c] = { type, comp, f };
    if (std::find(sensorOrder.begin(), sensorOrder.end(), col.sensor) == sensorOrder.end())
    {
      sensorOrder.push_back(col.sensor);
      idOf[col.sensor] = col.id;
    }
  }
  if (sensorOrder.empty())
  {
    fail(path, first, 0, "no accelerometer, gyroscope, magnetometer or orientation columns");
  }
  for (const auto& q : notRead)
  {
    trial.notes.push_back(q + " not read");
  }
  // The samples.
  std::vector<std::vector<double>> values(columns.size());
  std::vector<std::size_t> lineOf;
  for (std::size_t l = first; l < lines.size(); ++l)
  {
    if (text::trim(lines[l]).empty())
    {
      continue;
    }
    auto c = cells(lines[l]);
    while (c.size() > columns.size() && c.back().empty())
    {
      c.pop_back();
    }
    if (c.size() != columns.size())
    {
      fail(path, l + 1, 0,
        std::to_string(c.size()) + " fields, the header has " + std::to_string(columns.size()));
    }
    for (std::size_t k = 0; k < c.size(); ++k)
    {
      double v = 0;
      if (!parseNumber(c[k], v))
      {
        fail(path, l + 1, k + 1, "'" + text::printable(c[k]) + "' is not a number");
      }
      values[k].push_back(v);
    }
    if (!std::isfinite(values[0].back()))
    {
      fail(path, l + 1, 1, "no time");
    }
    lineOf.push_back(l + 1);
  }
  const std::size_t n = lineOf.size();
  if (n == 0)
  {
    fail(path, 0, 0, "no samples");
  }
  std::vector<double> t = values[0];
  const double t0 = t[0];
  for (auto& v : t)
  {
    v = format7 ? (v - t0) * 1e-6 : v; // microseconds since 1970 -> s from the start
  }
  for (std::size_t i = 1; i < n; ++i)
  {
    if (!(t[i] > t[i - 1]))
    {
      fail(path, lineOf[i], 1, "the time does not increase");
    }
  }
  std::string how = "given";
  if (!(rate > 0.0))
  {
    rate = fileRate;
    how = "the file's Sample Rate";
  }
  if (!(rate > 0.0))
  {
    if (n < 2)
    {
      fail(path, 0, 0, "one sample and no Sample Rate: give the rate");
    }
    std::vector<double> d;
    for (std::size_t i = 1; i < n; ++i)
    {
      d.push_back(t[i] - t[i - 1]);
    }
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    rate = 1.0 / d[d.size() / 2];
    // refined over the whole span (the times are rounded to microseconds)
    const double span = t[n - 1] - t[0];
    const double steps = std::round(span * rate);
    if (steps > 0)
    {
      rate = steps / span;
    }
    how = "the time steps";
  }
  trial.notes.push_back(text::number(rate, 6) + " Hz (" + how + ")");
  // Each sample on the grid t_first + k / rate; a gap becomes NaN rows.
  std::vector<long long> index(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double k = (t[i] - t[0]) * rate;
    index[i] = std::llround(k);
    if (std::abs(k - double(index[i])) > 0.25 || (i && index[i] == index[i - 1]))
    {
      fail(path, lineOf[i], 1,
        "the time " + text::shortest(values[0][i]) + " is not on the " + text::number(rate, 6) +
          " Hz sample grid");
    }
  }
  const std::size_t rows = static_cast<std::size_t>(index.back() + 1);
  if (rows > 20 * n + 1000)
  {
    fail(path, lineOf.back(), 1, "the time jumps far beyond the samples (a wrong rate?)");
  }
  if (rows != n)
  {
    trial.notes.push_back(std::to_string(rows - n) + " samples missing (NaN rows)");
  }
  SignalTable& table = trial.table;
  table.time.resize(rows);
  const double start = format7 ? 0.0 : t[0];
  for (std::size_t r = 0; r < rows; ++r)
  {
    table.time[r] = start + double(r) / rate;
  }
  table.samplingFrequency = rate;
  table.metadata["SamplingFrequency"] = text::shortest(rate);
  table.metadata["Manufacturer"] = "APDM";
  if (format7)
  {
    table.metadata["APDMStartTime"] = text::shortest(t0 * 1e-6) + " s since 1970-01-01 (UTC)";
  }
  // Tracked points.
  std::map<std::string, std::string> pointOf;
  std::set<std::string> usedPoints;
  for (const auto& [key, point] : options.mapping.points)
  {
    bool found = false;
    for (const auto& s : sensorOrder)
    {
      found = found || s == key || idOf[s] == key;
    }
    if (!found)
    {
      std::string list;
      for (const auto& s : sensorOrder)
      {
        list += (list.empty() ? "" : ", ") + s + (idOf[s] != s ? " (" + idOf[s] + ")" : "");
      }
      const auto line = options.mapping.lines.find(key);
      fail(options.mapping.source.empty() ? std::string("the mapping") : options.mapping.source,
        line != options.mapping.lines.end() ? line->second : 0, 0,
        "sensor " + key + " (" + point + ") is not in " + path + " (its sensors: " + list + ")");
    }
  }
  std::string devices;
  for (const auto& s : sensorOrder)
  {
    std::string p;
    for (const auto& [key, point] : options.mapping.points)
    {
      if (key == s || key == idOf[s])
      {
        p = point;
      }
    }
    if (p.empty())
    {
      p = apdmTrackedPoint(s);
    }
    if (p.empty())
    {
      p = lower(s);
      std::replace(p.begin(), p.end(), ' ', '_');
    }
    if (!usedPoints.insert(p).second)
    {
      fail(path, first, 0, "two sensors become the tracked point '" + p + "' (give a mapping)");
    }
    pointOf[s] = p;
    devices +=
      (devices.empty() ? "" : "; ") + s + (idOf[s] != s ? " (" + idOf[s] + ")" : "") + "=" + p;
  }
  table.metadata["APDMSensors"] = devices;
  // Signals.
  std::map<std::pair<std::string, std::string>, Signal*> sig;
  for (const auto& s : sensorOrder)
  {
    for (const char* type : { "ACCEL", "GYRO", "MAGN", "ORNT" })
    {
      bool has = false;
      for (std::size_t c = 1; c < columns.size(); ++c)
      {
        has = has || (columns[c].sensor == s && slots[c].type == type);
      }
      if (!has)
      {
        continue;
      }
      const std::string t2 = type;
      Signal& g = t2 == "ORNT"
        ? table.addSignal(pointOf[s], t2, "n/a", { "w", "x", "y", "z" }, kNaN)
        : t2 == "ACCEL" ? table.addSignal(pointOf[s], t2, "m/s^2", { "x", "y", "z" }, kNaN)
        : t2 == "GYRO"  ? table.addSignal(pointOf[s], t2, "rad/s", { "x", "y", "z" }, kNaN)
                        : table.addSignal(pointOf[s], t2, "uT", { "x", "y", "z" }, kNaN);
      sig[{ s, t2 }] = &g;
    }
  }
  for (std::size_t c = 1; c < columns.size(); ++c)
  {
    if (slots[c].comp < 0)
    {
      continue;
    }
    Signal* g = sig[{ columns[c].sensor, slots[c].type }];
    for (std::size_t i = 0; i < n; ++i)
    {
      g->at(static_cast<std::size_t>(index[i]), slots[c].comp) = values[c][i] * slots[c].factor;
    }
  }
  // Orientation: APDM's earth frame (x magnetic north, y west, z up) -> ENU.
  Eigen::Matrix3d C;
  C << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Quaterniond toENU(C);
  for (const auto& s : sensorOrder)
  {
    auto it = sig.find({ s, "ORNT" });
    if (it == sig.end())
    {
      continue;
    }
    Signal& o = *it->second;
    for (std::size_t r = 0; r < rows; ++r)
    {
      Eigen::Quaterniond q(o.at(r, 0), o.at(r, 1), o.at(r, 2), o.at(r, 3));
      if (!q.coeffs().allFinite())
      {
        for (int c = 0; c < 4; ++c)
        {
          o.at(r, c) = kNaN; // a quaternion with a missing component is missing
        }
        continue;
      }
      if (std::abs(q.norm() - 1.0) > 0.01)
      {
        fail(path, 0, 0,
          s + "/Orientation at " + text::shortest(table.time[r]) +
            " s is not a unit quaternion (norm " + text::number(q.norm(), 6) + ")");
      }
      q = toENU * q.normalized();
      if (q.w() < 0)
      {
        q.coeffs() = -q.coeffs();
      }
      o.at(r, 0) = q.w();
      o.at(r, 1) = q.x();
      o.at(r, 2) = q.y();
      o.at(r, 3) = q.z();
    }
  }
  std::string notes;
  for (const auto& x : trial.notes)
  {
    notes += (notes.empty() ? "" : "; ") + x;
  }
  table.metadata["APDMNotes"] = notes;
  return trial;
}

} // namespace apdm
} // namespace imu
