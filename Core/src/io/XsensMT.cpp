// SPDX-License-Identifier: BSD-3-Clause
// Xsens MT Manager text exports (imu/io/XsensMT.h). Written by hand: no packaged library
// reads them.
#include "imu/io/XsensMT.h"

#include "imu/base/EntryList.h"
#include "imu/base/FileIO.h"
#include "imu/base/Text.h"
#include "imu/base/TrackedPoints.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

namespace fs = std::filesystem;

namespace imu
{
namespace xsens
{

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::uint64_t kMaxFileBytes = 4ull << 30;

[[noreturn]] void fail(
  const std::string& file, std::size_t line, std::size_t col, const std::string& msg)
{
  throw imu::Error::at(file, line, col, msg);
}

std::string trimmed(std::string_view s)
{
  return std::string(text::trim(s));
}

bool parseNumber(std::string_view s, double& v)
{
  return text::parseCell(s, v);
}

/// One sensor file, parsed.
struct SensorFile
{
  std::string path, deviceId, coordinateSystem = "ENU", productCode, filterProfile;
  double headerRate = 0.0;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values; ///< per column
  std::vector<long long> index;            ///< per row: unwrapped counter (or the row)
  bool haveCounter = false;
  std::size_t gaps = 0, missing = 0, wraps = 0;
  std::vector<std::size_t> lines; ///< per row, its line in the file
  int column(const std::string& name) const
  {
    auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  }
};

std::string deviceIdFromName(const std::string& path)
{
  const std::string stem = fs::path(path).stem().string();
  const auto u = stem.rfind('_');
  return u == std::string::npos ? stem : stem.substr(u + 1);
}

SensorFile parseFile(const std::string& path)
{
  SensorFile f;
  f.path = path;
  std::string text;
  try
  {
    text = io::readRegularFile(path, kMaxFileBytes);
  }
  catch (const std::exception& e)
  {
    fail(path, 0, 0, e.what());
  }
  std::size_t lineNo = 0, at = 0;
  char delim = 0;
  while (at < text.size())
  {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos)
    {
      end = text.size();
    }
    std::string_view line(text.data() + at, end - at);
    at = end + 1;
    ++lineNo;
    if (!line.empty() && line.back() == '\r')
    {
      line.remove_suffix(1);
    }
    if (line.rfind("//", 0) == 0)
    {
      const std::string_view body = text::trim(line.substr(2));
      auto value = [&](std::string_view key) -> std::string
      {
        if (body.rfind(key, 0) == 0)
        {
          return trimmed(body.substr(key.size()));
        }
        return {};
      };
      if (auto v = value("Update Rate:"); !v.empty())
      {
        double hz = 0;
        const std::string num = v.substr(0, v.find_first_not_of("0123456789.eE+-"));
        if (!parseNumber(num, hz) || !(hz > 0.0) || !std::isfinite(hz))
        {
          fail(path, lineNo, 0, "the update rate '" + text::printable(v) + "' is not a rate in Hz");
        }
        f.headerRate = hz;
      }
      if (auto v = value("DeviceId:"); !v.empty())
      {
        f.deviceId = v;
      }
      if (auto v = value("Coordinate system:"); !v.empty())
      {
        if (v != "ENU" && v != "NED" && v != "NWU")
        {
          fail(path, lineNo, 0,
            "coordinate system '" + text::printable(v) + "' is none of ENU, NED, NWU");
        }
        f.coordinateSystem = v;
      }
      if (auto v = value("ProductCode:"); !v.empty())
      {
        f.productCode = v;
      }
      if (auto v = value("Filter Profile:"); !v.empty())
      {
        f.filterProfile = v;
      }
      continue;
    }
    if (text::trim(line).empty())
    {
      continue;
    }
    if (f.columns.empty())
    {
      delim = line.find('\t') != std::string_view::npos ? '\t'
        : line.find(',') != std::string_view::npos      ? ','
        : line.find(';') != std::string_view::npos      ? ';'
                                                        : ' ';
      std::size_t b = 0;
      while (true)
      {
        const std::size_t e = line.find(delim, b);
        const std::string name = trimmed(line.substr(b, e == std::string_view::npos ? e : e - b));
        if (!name.empty() || delim != ' ')
        {
          f.columns.push_back(name);
        }
        if (e == std::string_view::npos)
        {
          break;
        }
        b = e + 1;
      }
      if (f.column("PacketCounter") < 0 && f.column("Acc_X") < 0 && f.column("Quat_q0") < 0 &&
        f.column("Mat[1][1]") < 0)
      {
        fail(path, lineNo, 0,
          "no Xsens column names (PacketCounter, Acc_X, Quat_q0, Mat[1][1], ...) on the first line "
          "after the header");
      }
      f.values.assign(f.columns.size(), {});
      continue;
    }
    // a sample
    std::size_t b = 0, col = 0;
    while (true)
    {
      const std::size_t e = line.find(delim, b);
      const std::string_view cell = line.substr(b, e == std::string_view::npos ? e : e - b);
      if (col >= f.columns.size())
      {
        // a trailing delimiter is not a field
        if (!text::trim(cell).empty() || e != std::string_view::npos)
        {
          fail(path, lineNo, col + 1,
            "more fields than the " + std::to_string(f.columns.size()) + " column names");
        }
        break;
      }
      double v = 0;
      if (!parseNumber(cell, v))
      {
        fail(path, lineNo, col + 1,
          "'" + text::printable(cell) + "' in column " + f.columns[col] + " is not a number");
      }
      f.values[col].push_back(v);
      ++col;
      if (e == std::string_view::npos)
      {
        break;
      }
      b = e + 1;
    }
    if (col < f.columns.size())
    {
      fail(path, lineNo, 0,
        std::to_string(col) + " fields, the column line has " + std::to_string(f.columns.size()));
    }
    f.lines.push_back(lineNo);
  }
  if (f.columns.empty())
  {
    fail(path, 0, 0, "no column line: not an MT Manager export");
  }
  const std::size_t rows = f.lines.size();
  if (rows == 0)
  {
    fail(path, 0, 0, "no samples");
  }
  if (f.deviceId.empty())
  {
    f.deviceId = deviceIdFromName(path);
  }
  // Sample indices from the 16-bit packet counter: wraps unwrapped, gaps kept.
  const int pc = f.column("PacketCounter");
  f.index.resize(rows);
  if (pc >= 0 &&
    std::all_of(
      f.values[pc].begin(), f.values[pc].end(), [](double v) { return std::isfinite(v); }))
  {
    f.haveCounter = true;
    long long offset = 0, prev = -1;
    for (std::size_t i = 0; i < rows; ++i)
    {
      const double c = f.values[pc][i];
      if (c < 0 || c > 65535 || c != std::floor(c))
      {
        fail(path, f.lines[i], static_cast<std::size_t>(pc) + 1,
          "PacketCounter " + text::shortest(c) + " is not a 16-bit counter");
      }
      long long u = static_cast<long long>(c) + offset;
      if (prev >= 0 && u <= prev)
      {
        if (prev - u > 32768)
        {
          offset += 65536; // wrapped around
          u += 65536;
          ++f.wraps;
        }
        else
        {
          fail(path, f.lines[i], static_cast<std::size_t>(pc) + 1,
            "PacketCounter " + text::shortest(c) + " does not follow " +
              std::to_string(prev % 65536) + " (a repeated or reordered sample)");
        }
      }
      if (prev >= 0 && u > prev + 1)
      {
        ++f.gaps;
        f.missing += static_cast<std::size_t>(u - prev - 1);
      }
      f.index[i] = u;
      prev = u;
    }
  }
  else
  {
    for (std::size_t i = 0; i < rows; ++i)
    {
      f.index[i] = static_cast<long long>(i);
    }
  }
  return f;
}

/// The rate from SampleTimeFine (100 us ticks, 32 bits): the median step per sample.
double rateFromSampleTime(const SensorFile& f)
{
  const int st = f.column("SampleTimeFine");
  if (st < 0)
  {
    return 0.0;
  }
  std::vector<double> steps;
  for (std::size_t i = 1; i < f.index.size(); ++i)
  {
    const double a = f.values[st][i - 1], b = f.values[st][i];
    const long long n = f.index[i] - f.index[i - 1];
    if (std::isfinite(a) && std::isfinite(b) && n > 0)
    {
      double d = b - a;
      if (d < 0)
      {
        d += 4294967296.0;
      }
      steps.push_back(d / double(n));
    }
  }
  if (steps.empty())
  {
    return 0.0;
  }
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const double tick = steps[steps.size() / 2];
  return tick > 0 ? 1e4 / tick : 0.0;
}

/// The turn of a coordinate system's axes onto East-North-Up.
Eigen::Matrix3d toENU(const std::string& cs)
{
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (cs == "NED")
  {
    R << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  }
  else if (cs == "NWU")
  {
    R << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  }
  return R;
}

const std::set<std::string>& knownUnused()
{
  static const std::set<std::string> s = { "Year", "Month", "Day", "Hour", "Minute", "Second",
    "UTC_Nano", "UTC_Year", "UTC_Month", "UTC_Day", "UTC_Hour", "UTC_Minute", "UTC_Second",
    "UTC_Valid", "StatusWord", "Status", "RSSI" };
  return s;
}
} // namespace

bool isExport(const std::string& path)
{
  if (!io::isRegularFile(path))
  {
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t read = 0;
  while (read < (64u << 10) && std::getline(in, line))
  {
    read += line.size() + 1;
    if (line.rfind("//", 0) == 0 || text::trim(line).empty())
    {
      continue;
    }
    for (const char* c : { "PacketCounter", "Acc_X", "Quat_q0", "Mat[1][1]", "Roll" })
    {
      if (line.find(c) != std::string::npos)
      {
        return true;
      }
    }
    return false;
  }
  return false;
}

std::vector<std::string> trialFiles(const std::string& anyFile)
{
  const fs::path p(anyFile);
  const std::string stem = p.stem().string();
  const auto u = stem.rfind('_');
  if (u == std::string::npos)
  {
    return { anyFile };
  }
  const std::string prefix = stem.substr(0, u + 1);
  std::vector<std::string> out;
  std::error_code ec;
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  for (const auto& e : fs::directory_iterator(dir, ec))
  {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".txt" && name.rfind(prefix, 0) == 0 &&
      name.find('_', prefix.size()) == std::string::npos && io::isRegularFile(e.path().string()))
    {
      out.push_back((p.parent_path() / name).string());
    }
  }
  std::sort(out.begin(), out.end());
  if (out.empty())
  {
    out.push_back(anyFile);
  }
  return out;
}

Trial readTrial(const std::vector<std::string>& files, const ReadOptions& options)
{
  if (files.empty())
  {
    throw imu::Error("Xsens trial: no files");
  }
  Trial trial;
  std::vector<SensorFile> sensors;
  for (const auto& path : files)
  {
    sensors.push_back(parseFile(path));
  }
  std::sort(sensors.begin(), sensors.end(),
    [](const SensorFile& a, const SensorFile& b) { return a.deviceId < b.deviceId; });
  // The rate: the options', else each file's header, else its sample times.
  std::vector<double> rates;
  for (const auto& s : sensors)
  {
    double r = options.samplingRate;
    std::string how = "given";
    if (!(r > 0.0))
    {
      r = s.headerRate;
      how = "the header's Update Rate";
    }
    if (!(r > 0.0))
    {
      r = rateFromSampleTime(s);
      how = "SampleTimeFine";
    }
    if (!(r > 0.0) || !std::isfinite(r))
    {
      fail(s.path, 0, 0,
        "no sampling rate: the header has no Update Rate and there is no SampleTimeFine column "
        "(give the rate)");
    }
    rates.push_back(r);
    trial.notes.push_back(s.deviceId + ": " + text::number(r, 6) + " Hz (" + how + ")");
  }
  for (std::size_t k = 1; k < sensors.size(); ++k)
  {
    if (std::abs(rates[k] - rates[0]) > 1e-6 * rates[0])
    {
      throw imu::Error("Xsens trial: the files disagree in rate: " + sensors[0].path + " " +
        text::number(rates[0], 6) + " Hz, " + sensors[k].path + " " + text::number(rates[k], 6) +
        " Hz");
    }
  }
  // One clock: the packet counter MT Manager shares across a recording's sensors. Files
  // that start or stop at other counters are aligned by it (NaN where a sensor has no
  // sample, said in the notes); without counters, the rows must agree.
  const bool counters = sensors[0].haveCounter;
  for (std::size_t k = 1; k < sensors.size(); ++k)
  {
    if (sensors[k].haveCounter != counters)
    {
      throw imu::Error(
        "Xsens trial: the files cannot be aligned: " + sensors[counters ? k : 0].path +
        " has no (complete) PacketCounter column, " + sensors[counters ? 0 : k].path + " has one");
    }
    if (!counters && sensors[k].index.size() != sensors[0].index.size())
    {
      throw imu::Error(
        "Xsens trial: the files disagree in length (no PacketCounter to align them): " +
        sensors[0].path + " has " + std::to_string(sensors[0].index.size()) + " samples, " +
        sensors[k].path + " " + std::to_string(sensors[k].index.size()));
    }
  }
  if (counters)
  {
    const long long r0 = sensors[0].index.front();
    for (auto& s : sensors)
    {
      long long d = ((s.index.front() - r0) % 65536 + 65536) % 65536;
      if (d >= 32768)
      {
        d -= 65536;
      }
      const long long shift = r0 + d - s.index.front();
      for (auto& i : s.index)
      {
        i += shift;
      }
    }
  }
  long long first = sensors[0].index.front(), last = sensors[0].index.back();
  for (const auto& s : sensors)
  {
    first = std::min(first, s.index.front());
    last = std::max(last, s.index.back());
  }
  for (const auto& s : sensors)
  {
    if (s.index.front() > sensors[0].index.back() || s.index.back() < sensors[0].index.front())
    {
      throw imu::Error("Xsens trial: the files do not overlap in time (PacketCounter): " +
        sensors[0].path + " and " + s.path);
    }
    if (s.index.front() != first || s.index.back() != last)
    {
      trial.notes.push_back(s.deviceId + ": samples " + std::to_string(s.index.front() - first) +
        " to " + std::to_string(s.index.back() - first) + " of " +
        std::to_string(last - first + 1) + " (NaN outside)");
    }
  }
  // Every mapped sensor must be in the trial.
  for (const auto& entry : options.mapping.points)
  {
    const std::string& id = entry.first;
    const std::string& point = entry.second;
    const bool present = std::any_of(
      sensors.begin(), sensors.end(), [&](const SensorFile& s) { return s.deviceId == id; });
    if (!present)
    {
      std::string ids;
      for (const auto& s : sensors)
      {
        ids += (ids.empty() ? "" : ", ") + s.deviceId;
      }
      const auto line = options.mapping.lines.find(id);
      fail(options.mapping.source.empty() ? std::string("the mapping") : options.mapping.source,
        line != options.mapping.lines.end() ? line->second : 0, 0,
        "sensor " + id + " (" + point + ") is not in the trial (its sensors: " + ids + ")");
    }
  }
  const double rate = rates[0];
  const std::size_t rows = static_cast<std::size_t>(last - first + 1);
  SignalTable& t = trial.table;
  t.time.resize(rows);
  for (std::size_t i = 0; i < rows; ++i)
  {
    t.time[i] = static_cast<double>(i) / rate;
  }
  t.samplingFrequency = rate;
  t.metadata["SamplingFrequency"] = text::shortest(rate);
  t.metadata["Manufacturer"] = "Xsens";
  std::string devices;
  std::set<std::string> points;
  for (const auto& s : sensors)
  {
    auto it = options.mapping.points.find(s.deviceId);
    const std::string point = it != options.mapping.points.end() ? it->second : s.deviceId;
    if (!points.insert(point).second)
    {
      fail(s.path, 0, 0, "the tracked point '" + point + "' is given to two sensors");
    }
    devices += (devices.empty() ? "" : "; ") + s.deviceId + "=" + point;
    trial.files.push_back(s.path);
    if (s.gaps)
    {
      trial.notes.push_back(s.deviceId + ": " + std::to_string(s.missing) + " samples missing in " +
        std::to_string(s.gaps) + " counter gaps (NaN rows)");
    }
    if (s.wraps)
    {
      trial.notes.push_back(
        s.deviceId + ": the packet counter wrapped " + std::to_string(s.wraps) + " times");
    }
    std::vector<std::string> unknown;
    std::set<int> used;
    auto cols = [&](std::initializer_list<const char*> names, std::vector<int>& idx)
    {
      idx.clear();
      for (const char* n : names)
      {
        idx.push_back(s.column(n));
      }
      const bool all = std::all_of(idx.begin(), idx.end(), [](int i) { return i >= 0; });
      if (all)
      {
        used.insert(idx.begin(), idx.end());
      }
      return all;
    };
    auto put = [&](Signal& sig, const std::vector<int>& idx)
    {
      for (std::size_t r = 0; r < s.index.size(); ++r)
      {
        const std::size_t row = static_cast<std::size_t>(s.index[r] - first);
        for (std::size_t c = 0; c < idx.size(); ++c)
        {
          sig.at(row, static_cast<int>(c)) = s.values[static_cast<std::size_t>(idx[c])][r];
        }
      }
    };
    const Eigen::Matrix3d C = toENU(s.coordinateSystem);
    std::vector<int> idx;
    if (cols({ "Acc_X", "Acc_Y", "Acc_Z" }, idx))
    {
      put(t.addSignal(point, "ACCEL", "m/s^2", { "x", "y", "z" }, kNaN), idx);
    }
    if (cols({ "Gyr_X", "Gyr_Y", "Gyr_Z" }, idx))
    {
      put(t.addSignal(point, "GYRO", "rad/s", { "x", "y", "z" }, kNaN), idx);
    }
    if (cols({ "Mag_X", "Mag_Y", "Mag_Z" }, idx))
    {
      put(t.addSignal(point, "MAGN", "a.u.", { "x", "y", "z" }, kNaN), idx);
    }
    if (cols({ "FreeAcc_X", "FreeAcc_Y", "FreeAcc_Z" }, idx) ||
      cols({ "FreeAcc_E", "FreeAcc_N", "FreeAcc_U" }, idx))
    {
      Signal& sig =
        t.addSignal(point, "MISC", "m/s^2", { "free_acc_x", "free_acc_y", "free_acc_z" }, kNaN);
      put(sig, idx);
      for (std::size_t r = 0; r < rows; ++r)
      {
        const Eigen::Vector3d v = C * Eigen::Vector3d(sig.at(r, 0), sig.at(r, 1), sig.at(r, 2));
        for (int c = 0; c < 3; ++c)
        {
          sig.at(r, c) = v[c];
        }
      }
    }
    // Orientation: quaternion, else matrix, else Euler angles; in ENU.
    std::vector<int> q, m, e;
    const bool hq = cols({ "Quat_q0", "Quat_q1", "Quat_q2", "Quat_q3" }, q);
    const bool hm = cols({ "Mat[1][1]", "Mat[2][1]", "Mat[3][1]", "Mat[1][2]", "Mat[2][2]",
                           "Mat[3][2]", "Mat[1][3]", "Mat[2][3]", "Mat[3][3]" },
      m);
    const bool he = cols({ "Roll", "Pitch", "Yaw" }, e);
    if (hq || hm || he)
    {
      Signal& o = t.addSignal(point, "ORNT", "n/a", { "w", "x", "y", "z" }, kNaN);
      for (std::size_t r = 0; r < s.index.size(); ++r)
      {
        auto v = [&](int col) { return s.values[static_cast<std::size_t>(col)][r]; };
        Eigen::Matrix3d R = Eigen::Matrix3d::Constant(kNaN);
        if (hq)
        {
          const Eigen::Quaterniond qq(v(q[0]), v(q[1]), v(q[2]), v(q[3]));
          if (qq.coeffs().allFinite() && qq.norm() > 0.5)
          {
            R = qq.normalized().toRotationMatrix();
          }
        }
        else if (hm)
        {
          for (int k = 0; k < 9; ++k)
          {
            R(k % 3, k / 3) = v(m[static_cast<std::size_t>(k)]); // listed column by column
          }
        }
        else
        {
          const double d = M_PI / 180.0;
          R = (Eigen::AngleAxisd(v(e[2]) * d, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(v(e[1]) * d, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(v(e[0]) * d, Eigen::Vector3d::UnitX()))
                .toRotationMatrix();
        }
        if (!R.allFinite())
        {
          continue;
        }
        // the nearest rotation (printed matrices are rounded)
        Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
        R = svd.matrixU() * svd.matrixV().transpose();
        if (R.determinant() < 0)
        {
          fail(s.path, s.lines[r], 0, "the orientation matrix is a reflection, not a rotation");
        }
        Eigen::Quaterniond out(C * R);
        if (out.w() < 0)
        {
          out.coeffs() = -out.coeffs();
        }
        const std::size_t row = static_cast<std::size_t>(s.index[r] - first);
        o.at(row, 0) = out.w();
        o.at(row, 1) = out.x();
        o.at(row, 2) = out.y();
        o.at(row, 3) = out.z();
      }
      trial.notes.push_back(s.deviceId + ": orientation from " +
        std::string(hq ? "Quat_q0..q3"
            : hm       ? "Mat[i][j]"
                       : "Roll/Pitch/Yaw") +
        (s.coordinateSystem != "ENU" ? ", turned from " + s.coordinateSystem + " to ENU" : ""));
    }
    used.insert(s.column("PacketCounter"));
    used.insert(s.column("SampleTimeFine"));
    for (std::size_t c = 0; c < s.columns.size(); ++c)
    {
      if (!used.count(static_cast<int>(c)) && !knownUnused().count(s.columns[c]))
      {
        unknown.push_back(s.columns[c]);
      }
    }
    if (!unknown.empty())
    {
      std::string list;
      for (const auto& u : unknown)
      {
        list += (list.empty() ? "" : ", ") + u;
      }
      trial.unknownColumns.push_back(fs::path(s.path).filename().string() + ": " + list);
    }
    if (!s.productCode.empty())
    {
      t.metadata["XsensProductCode"] = s.productCode;
    }
    if (!s.filterProfile.empty())
    {
      t.metadata["XsensFilterProfile"] = s.filterProfile;
    }
  }
  t.metadata["XsensDevices"] = devices;
  t.metadata["XsensCoordinateSystem"] = sensors[0].coordinateSystem;
  std::string notes;
  for (const auto& n : trial.notes)
  {
    notes += (notes.empty() ? "" : "; ") + n;
  }
  t.metadata["XsensNotes"] = notes;
  return trial;
}

} // namespace xsens
} // namespace imu
