// SPDX-License-Identifier: BSD-3-Clause
// imu_fuzz_seeds: builds the seed corpus of the fuzz targets at run time from
// the project's data (Data/, Testing/Data/), the shared reference data
// (../shared/data, whose licenses forbid committing copies: see its
// README.md) and the project's own writers (XBus encoder, capture writer,
// calibration writer), so no copy of shared data is ever committed.
//
//   imu_fuzz_seeds TARGET OUTDIR SOURCE_ROOT [SHARED_DATA_DIR]
//
// TARGET is a target name (bids, bids_sidecar, json_text, calibration, subject, mapping,
// xbus, xbuscap, trigno, c3d, sensorfiles) or "all" (OUTDIR/<target>/ each). Seeds are small
// (cut to a few rows or samples) so that the fuzzer starts fast; a source
// that is missing (e.g. no shared data) is skipped with a note. Prints how
// many seeds each target got; exits non-zero when a target got none.
#include "FuzzSupport.h"
#include "JsonMutator.h"

#include "imu/conditioning/Calibration.h"
#include "imu/io/MotionBIDS.h"
#include "imu/base/TrackedPoints.h"
#include "imu/live/trigno/Trigno.h"
#include "imu/live/xbus/XBus.h"
#include "imu/live/xbus/XBusCapture.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;
using imu::fuzz::joinParts;

namespace
{

/// Largest seed written (the targets' -max_len is 16 to 64 KiB).
constexpr std::size_t MaxSeed = 48 * 1024;

struct Seeds
{
  fs::path dir;
  std::size_t count = 0;
  std::set<std::string> seen;
  void add(const std::string& name, const std::string& bytes)
  {
    if (bytes.size() > MaxSeed || !this->seen.insert(bytes).second)
    {
      return;
    }
    std::string safe;
    for (char c : name)
    {
      safe += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') ? c : '_';
    }
    std::ofstream out(
      this->dir / (std::to_string(this->count) + "-" + safe.substr(0, 80)), std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    ++this->count;
  }
};

std::string readFile(const fs::path& p, std::size_t limit = std::string::npos)
{
  std::ifstream in(p, std::ios::binary);
  std::string s;
  if (limit == std::string::npos)
  {
    s.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  else
  {
    s.resize(limit);
    in.read(&s[0], static_cast<std::streamsize>(limit));
    s.resize(static_cast<std::size_t>(in.gcount()));
  }
  return s;
}

std::vector<fs::path> filesUnder(
  const fs::path& root, const std::function<bool(const fs::path&)>& want)
{
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(root, ec))
  {
    return out;
  }
  for (const auto& e : fs::recursive_directory_iterator(root, ec))
  {
    if (e.is_regular_file(ec) && want(e.path()))
    {
      out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool endsWith(const std::string& s, const std::string& t)
{
  return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

/// The first `lines` lines of a text (whole lines).
std::string headLines(const std::string& text, std::size_t lines)
{
  std::size_t pos = 0;
  for (std::size_t i = 0; i < lines && pos < text.size(); ++i)
  {
    const std::size_t nl = text.find('\n', pos);
    pos = nl == std::string::npos ? text.size() : nl + 1;
  }
  return text.substr(0, pos);
}

std::vector<std::vector<std::string>> table(const std::string& text, char sep)
{
  std::vector<std::vector<std::string>> rows;
  std::size_t pos = 0;
  while (pos < text.size())
  {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos)
    {
      nl = text.size();
    }
    std::string line = text.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    std::vector<std::string> cells;
    std::size_t c = 0;
    while (true)
    {
      const std::size_t t = line.find(sep, c);
      cells.push_back(line.substr(c, t == std::string::npos ? std::string::npos : t - c));
      if (t == std::string::npos)
      {
        break;
      }
      c = t + 1;
    }
    rows.push_back(cells);
    pos = nl + 1;
  }
  return rows;
}

std::string joinTable(const std::vector<std::vector<std::string>>& rows)
{
  std::string out;
  for (const auto& r : rows)
  {
    for (std::size_t c = 0; c < r.size(); ++c)
    {
      out += (c ? "\t" : "") + r[c];
    }
    out += "\n";
  }
  return out;
}

// ---------------------------------------------------------------------------
// Motion-BIDS

/// The sidecar that applies to a data file: the sibling, else one inherited
/// from a parent folder (entities without sub/ses).
std::vector<fs::path> sidecarsOf(const fs::path& motion, const std::string& suffix)
{
  std::vector<fs::path> out;
  const std::string name = motion.filename().string();
  const std::string stem = name.substr(0, name.rfind('_'));
  const fs::path sib = motion.parent_path() / (stem + "_" + suffix);
  std::error_code ec;
  if (fs::is_regular_file(sib, ec))
  {
    out.push_back(sib);
  }
  std::string rootStem;
  std::size_t start = 0;
  while (start <= stem.size())
  {
    std::size_t us = stem.find('_', start);
    if (us == std::string::npos)
    {
      us = stem.size();
    }
    const std::string part = stem.substr(start, us - start);
    if (part.rfind("sub-", 0) != 0 && part.rfind("ses-", 0) != 0)
    {
      rootStem += (rootStem.empty() ? "" : "_") + part;
    }
    start = us + 1;
  }
  fs::path dir = motion.parent_path();
  for (int up = 0; up < 4 && dir.has_parent_path(); ++up)
  {
    dir = dir.parent_path();
    for (const std::string& n : { rootStem + "_" + suffix, stem + "_" + suffix })
    {
      if (fs::is_regular_file(dir / n, ec))
      {
        out.push_back(dir / n);
      }
    }
  }
  return out;
}

void bidsSeeds(Seeds& s, const std::vector<fs::path>& roots, const fs::path& shared)
{
  for (const auto& root : roots)
  {
    for (const auto& motion :
      filesUnder(root, [](const fs::path& p) { return endsWith(p.string(), "_motion.tsv"); }))
    {
      const auto channels = sidecarsOf(motion, "channels.tsv");
      const auto sidecars = sidecarsOf(motion, "motion.json");
      if (channels.empty())
      {
        continue;
      }
      const std::string ch = readFile(channels.front());
      const std::string data = readFile(motion, 256 * 1024);
      const bool nearChannels = channels.front().parent_path() == motion.parent_path();
      const bool nearSidecar =
        !sidecars.empty() && sidecars.front().parent_path() == motion.parent_path();
      std::vector<std::string> parts(6, "@absent");
      parts[1] = nearChannels ? ch : "@absent";
      parts[4] = nearChannels ? "@absent" : ch;
      parts[2] = nearSidecar ? readFile(sidecars.front()) : "@absent";
      if (sidecars.size() > (nearSidecar ? 1u : 0u))
      {
        parts[3] = readFile(sidecars[nearSidecar ? 1 : 0]);
      }
      parts[5] = motion.filename().string();
      // Whole channel list, as many rows as fit.
      for (std::size_t rows : { 2, 6, 20 })
      {
        parts[0] = headLines(data, rows);
        s.add("bids-" + motion.filename().string() + "-" + std::to_string(rows), joinParts(parts));
      }
      // Narrow: the first channels and their columns only (fast to read, deep).
      const auto chRows = table(ch, '\t');
      const auto dataRows = table(headLines(data, 12), '\t');
      for (std::size_t width : { 1, 4, 13 })
      {
        if (chRows.size() < 2)
        {
          break;
        }
        std::vector<std::vector<std::string>> c(chRows.begin(),
          chRows.begin() + static_cast<std::ptrdiff_t>(std::min(chRows.size(), width + 1)));
        std::vector<std::vector<std::string>> d;
        for (const auto& r : dataRows)
        {
          if (r.size() >= width && !(r.size() == 1 && r[0].empty()))
          {
            d.emplace_back(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(width));
          }
        }
        std::vector<std::string> narrow = parts;
        (nearChannels ? narrow[1] : narrow[4]) = joinTable(c);
        narrow[0] = joinTable(d);
        s.add("bids-narrow-" + motion.filename().string() + "-" + std::to_string(width),
          joinParts(narrow));
      }
    }
  }
  // Foreign tables from the shared data (Xsens MT Manager, APDM, TRC): their
  // numbers in their own formats, framed as a Motion-BIDS recording.
  for (const auto& f : filesUnder(shared,
         [](const fs::path& p)
         {
           const std::string e = p.extension().string();
           return e == ".txt" || e == ".csv" || e == ".trc";
         }))
  {
    const std::string text = headLines(readFile(f, 512 * 1024), 60);
    const char sep = text.find('\t') != std::string::npos ? '\t'
      : text.find(';') != std::string::npos               ? ';'
      : text.find(',') != std::string::npos               ? ','
                                                          : ' ';
    std::vector<std::vector<std::string>> rows;
    for (auto r : table(text, sep))
    {
      std::size_t numeric = 0;
      for (auto& cell : r)
      {
        double v;
        char* end = nullptr;
        v = std::strtod(cell.c_str(), &end);
        (void)v;
        numeric += (!cell.empty() && end && *end == '\0') ? 1 : 0;
        if (cell.empty())
        {
          cell = "n/a";
        }
      }
      if (r.size() >= 3 && numeric * 2 >= r.size())
      {
        r.resize(std::min<std::size_t>(r.size(), 12));
        rows.push_back(r);
      }
      if (rows.size() >= 12)
      {
        break;
      }
    }
    if (rows.empty())
    {
      continue;
    }
    const std::size_t width = rows.front().size();
    std::vector<std::vector<std::string>> ch = { { "name", "component", "type", "tracked_point",
      "units" } };
    static const char* types[] = { "ACCEL", "GYRO", "MAGN", "POS" };
    static const char* units[] = { "m/s^2", "rad/s", "uT", "mm" };
    for (std::size_t c = 0; c < width; ++c)
    {
      const std::string comp(1, "xyz"[c % 3]);
      const std::size_t t = (c / 3) % 4;
      ch.push_back({ "s" + std::to_string(c / 12) + "_" + types[t] + "_" + comp + std::to_string(c),
        comp, types[t], "s" + std::to_string(c / 12), units[t] });
    }
    // Components must be unique per (point, type): one point per column group.
    for (std::size_t c = 1; c < ch.size(); ++c)
    {
      ch[c][3] = "p" + std::to_string((c - 1) / 3);
    }
    std::vector<std::vector<std::string>> data;
    for (const auto& r : rows)
    {
      if (r.size() == width)
      {
        data.push_back(r);
      }
    }
    s.add("bids-shared-" + f.filename().string(),
      joinParts({ joinTable(data), joinTable(ch),
        "{\"SamplingFrequency\": 100, \"TaskName\": \"walk\"}" }));
  }
}

void sidecarSeeds(Seeds& s, const std::vector<fs::path>& roots, const fs::path& shared)
{
  for (const auto& root : roots)
  {
    for (const auto& motion :
      filesUnder(root, [](const fs::path& p) { return endsWith(p.string(), "_motion.tsv"); }))
    {
      const auto sidecars = sidecarsOf(motion, "motion.json");
      if (sidecars.size() >= 2)
      {
        s.add("sidecar-pair-" + motion.filename().string(),
          joinParts({ readFile(sidecars[0]), readFile(sidecars[1]) }));
      }
    }
    for (const auto& j :
      filesUnder(root, [](const fs::path& p) { return p.extension() == ".json"; }))
    {
      s.add("json-" + j.filename().string(), readFile(j, MaxSeed));
    }
  }
  for (const auto& j :
    filesUnder(shared, [](const fs::path& p) { return p.extension() == ".json"; }))
  {
    s.add("shared-" + j.filename().string(), readFile(j, MaxSeed));
  }
}

// ---------------------------------------------------------------------------
// JSON files of the project's own formats

void calibrationSeeds(Seeds& s, const fs::path& source, const fs::path& shared)
{
  for (const auto& j : filesUnder(source / "Testing" / "Data" / "calibration",
         [](const fs::path& p) { return p.extension() == ".json"; }))
  {
    s.add("calibration-" + j.filename().string(), readFile(j));
  }
  // Written by the project's own writer: every method, values at the edges
  // of what it accepts.
  using namespace imu::calib;
  Calibration c;
  c.source = "imu_fuzz_seeds";
  SensorCalibration a;
  a.point = "pelvis";
  a.magn.method = MagnetometerMethod::Ellipsoid;
  a.magn.offset = Eigen::Vector3d(10.5, -3.25, 7.0);
  a.magn.matrix << 1.02, 0.01, 0.0, 0.01, 0.99, -0.005, 0.0, -0.005, 0.98;
  a.magn.fieldMagnitude = 47.4;
  a.magn.samples = 3600;
  a.gyro.method = GyroscopeMethod::TimeWindow;
  a.gyro.offset = Eigen::Vector3d(1e-300, -0.0, 5e-324);
  a.gyro.windowEnd = 1.75;
  a.accel.method = AccelerometerMethod::MultiPosition;
  a.accel.matrix = Eigen::Matrix3d::Identity() * 0.98;
  a.accel.positions = 8;
  SensorCalibration b = a;
  b.point = "hand_left";
  b.magn.method = MagnetometerMethod::MinMax;
  b.gyro.method = GyroscopeMethod::AutoStill;
  b.accel.method = AccelerometerMethod::None;
  c.sensors = { a, b };
  s.add("calibration-written", toJson(c));
  c.sensors.resize(1);
  s.add("calibration-written-one", toJson(c));
  c.sensors.clear();
  s.add("calibration-written-empty", toJson(c));
  for (const auto& j :
    filesUnder(shared, [](const fs::path& p) { return p.extension() == ".json"; }))
  {
    s.add("shared-" + j.filename().string(), readFile(j, MaxSeed));
  }
}

void subjectSeeds(Seeds& s, const fs::path& source)
{
  for (const auto& j : filesUnder(source / "Testing" / "Data" / "skeleton",
         [](const fs::path& p) { return p.extension() == ".json"; }))
  {
    s.add("subject-" + j.filename().string(), readFile(j));
  }
  s.add("subject-all",
    "{\"height\": 1.75, \"ankle_height\": 0.07, \"pelvis_width\": 0.25, \"trunk\": 0.5, "
    "\"shoulder\": 0.18, \"upper_arm\": 0.3, \"forearm\": 0.25, \"hand\": 0.19, \"thigh\": 0.43, "
    "\"shank\": 0.43, \"foot\": 0.26, \"head\": 0.23}\n");
  s.add("subject-empty", "{}");
}

void mappingSeeds(Seeds& s, const std::vector<fs::path>& roots)
{
  for (const auto& root : roots)
  {
    for (const auto& m :
      filesUnder(root, [](const fs::path& p) { return p.extension() == ".txt"; }))
    {
      if (m.string().find("skeleton") != std::string::npos)
      {
        s.add("mapping-" + m.filename().string(), readFile(m, 4096));
      }
    }
    // Point names of the recordings, as the three grammars write them.
    for (const auto& ch :
      filesUnder(root, [](const fs::path& p) { return endsWith(p.string(), "_channels.tsv"); }))
    {
      std::set<std::string> points;
      for (const auto& r : table(readFile(ch), '\t'))
      {
        if (r.size() > 3 && r[3] != "tracked_point" && r[3] != "n/a")
        {
          points.insert(r[3]);
        }
      }
      std::string skeleton, live, trigno;
      int i = 0;
      for (const auto& p : points)
      {
        skeleton += p + "=" + p + (i % 3 == 2 ? "\n" : ", ");
        live += "00B4" + std::to_string(1000 + i) + "=" + p + ";";
        if (i < 16)
        {
          trigno += "trigno" + std::to_string(i + 1) + "=" + p + ",";
        }
        ++i;
      }
      s.add("mapping-points-" + ch.filename().string(), live + "\n" + trigno);
    }
  }
  std::string skel;
  for (const auto& p : imu::trackedPointNames(true))
  {
    skel += p + "=" + p + "\n";
  }
  s.add("mapping-segments",
    "# all segments\n" + skel + "scapula_left=sternum, scapula_right=sternum; head=\n");
  s.add("mapping-trigno", "trigno1=pelvis, 2=sternum; trigno16=head");
  s.add("mapping-live", "00B40001=pelvis;00B40002=sternum\nsim3=foot_left");
}

// ---------------------------------------------------------------------------
// XBus streams and captures, from a real recording through the project's encoder

struct Motion
{
  std::vector<std::string> points;
  std::vector<std::vector<std::array<double, 13>>>
    values; ///< per point, per row: acc, gyr, mag, quat
  double rate = 100.0;
};

Motion loadMotion(const fs::path& source, std::size_t rows, std::size_t points)
{
  Motion m;
  const fs::path dir = source / "Data" / "qmt-full-body" / "sub-01" / "motion";
  const fs::path motion = dir / "sub-01_task-fullbody_tracksys-imu_motion.tsv";
  std::error_code ec;
  if (!fs::is_regular_file(motion, ec))
  {
    return m;
  }
  // Only the first rows: a cut copy in a scratch folder keeps the read small.
  const fs::path tmp = fs::path(imu::fuzz::scratchDir()) / "qmt" / "sub-01" / "motion";
  fs::create_directories(tmp, ec);
  for (const char* f : { "sub-01_task-fullbody_tracksys-imu_channels.tsv",
         "sub-01_task-fullbody_tracksys-imu_motion.json" })
  {
    fs::copy_file(dir / f, tmp / f, fs::copy_options::overwrite_existing, ec);
  }
  {
    std::ofstream out(tmp / motion.filename(), std::ios::binary);
    out << headLines(readFile(motion, 1 << 20), rows);
  }
  try
  {
    const imu::SignalTable t = imu::bids::read((tmp / motion.filename()).string());
    m.rate =
      std::isfinite(t.samplingFrequency) && t.samplingFrequency > 0 ? t.samplingFrequency : 100.0;
    for (const auto& s : t.signals)
    {
      if (s.type != "ACCEL" || m.points.size() >= points)
      {
        continue;
      }
      const imu::Signal* gyr = t.find(s.point + "_GYRO");
      const imu::Signal* q = t.find(s.point + "_ORNT");
      m.points.push_back(s.point);
      std::vector<std::array<double, 13>> v(t.rows());
      for (std::size_t r = 0; r < t.rows(); ++r)
      {
        for (int k = 0; k < 3; ++k)
        {
          v[r][k] = s.values[r * 3 + k];
          v[r][3 + k] = gyr ? gyr->values[r * 3 + k] : 0.0;
          v[r][6 + k] = 0.4 + 0.1 * k; // the recording has no magnetometer
        }
        for (int k = 0; k < 4; ++k)
        {
          v[r][9 + k] = q ? q->values[r * 4 + k] : (k == 0 ? 1.0 : 0.0);
        }
      }
      m.values.push_back(v);
    }
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "imu_fuzz_seeds: cannot read %s: %s\n", motion.string().c_str(), e.what());
  }
  return m;
}

std::vector<std::uint8_t> sampleFrame(
  const std::array<double, 13>& v, std::uint16_t counter, imu::xbus::Precision p, bool quaternion)
{
  imu::xbus::MTData2 d;
  d.hasPacketCounter = true;
  d.packetCounter = counter;
  d.hasSampleTimeFine = true;
  d.sampleTimeFine = 100u * counter;
  d.hasAcceleration = d.hasRateOfTurn = d.hasMagneticField = true;
  for (int k = 0; k < 3; ++k)
  {
    d.acceleration[k] = v[k];
    d.rateOfTurn[k] = v[3 + k];
    d.magneticField[k] = v[6 + k];
  }
  d.hasQuaternion = quaternion;
  for (int k = 0; k < 4; ++k)
  {
    d.quaternion[k] = v[9 + k];
  }
  return imu::xbus::encode(
    { imu::xbus::MasterBid, imu::xbus::mid::MTData2, imu::xbus::encodeMTData2(d, p) });
}

void xbusSeeds(Seeds& s, const Motion& m)
{
  using namespace imu::xbus;
  auto add = [&](
               const std::string& name, unsigned char mode, const std::vector<std::uint8_t>& stream)
  {
    s.add(
      name, std::string(1, static_cast<char>(mode)) + std::string(stream.begin(), stream.end()));
  };
  const Precision precisions[] = { Precision::Float32, Precision::Fixed1220, Precision::Fixed1632,
    Precision::Float64 };
  for (std::size_t d = 0; d < m.points.size() && d < 3; ++d)
  {
    for (int p = 0; p < 4; ++p)
    {
      std::vector<std::uint8_t> stream;
      for (std::size_t r = 0; r < m.values[d].size() && r < 12; ++r)
      {
        const auto f =
          sampleFrame(m.values[d][r], static_cast<std::uint16_t>(65530 + r), precisions[p], p != 1);
        stream.insert(stream.end(), f.begin(), f.end());
      }
      add("xbus-" + m.points[d] + "-p" + std::to_string(p), static_cast<unsigned char>(d * 4 + p),
        stream);
    }
  }
  // Protocol chatter: acknowledgements, device id, an error, an output
  // configuration, a long (extended-length) frame, garbage between frames.
  std::vector<std::uint8_t> chatter;
  auto put = [&](std::uint8_t mid, const std::vector<std::uint8_t>& payload)
  {
    const auto f = encode({ MasterBid, mid, payload });
    chatter.insert(chatter.end(), f.begin(), f.end());
  };
  put(mid::GoToConfigAck, {});
  put(mid::DeviceID, { 0x03, 0x70, 0x04, 0xF2 });
  put(mid::ProductCode, { 'M', 'T', 'i', '-', '3', '0' });
  put(mid::OutputConfigurationAck,
    encodeOutputConfiguration({ { did::PacketCounter, 0xFFFF }, { did::Quaternion, 100 },
      { did::Acceleration, 100 }, { did::RateOfTurn, 100 }, { did::MagneticField, 100 } }));
  put(mid::GoToMeasurementAck, {});
  put(mid::Error, { 0x04 });
  chatter.insert(chatter.end(), { 0x00, 0xFA, 0xFA, 0x12 });
  put(mid::MTData2, std::vector<std::uint8_t>(300, 0)); // items of id 0, size 0: unknown ids
  put(0x7B, { 1, 2, 3 });
  add("xbus-chatter", 2, chatter);
  if (!m.points.empty())
  {
    // NED and NWU orientations: the same rotation through other frames.
    std::vector<std::uint8_t> frames;
    for (std::uint16_t coord : { 0x0004, 0x0008 })
    {
      MTData2 d;
      d.hasQuaternion = true;
      d.quaternion = { { m.values[0][0][9], m.values[0][0][10], m.values[0][0][11],
        m.values[0][0][12] } };
      std::vector<std::uint8_t> payload = encodeMTData2(d, Precision::Float64);
      payload[1] = static_cast<std::uint8_t>(payload[1] | coord);
      const auto f = encode({ MasterBid, mid::MTData2, payload });
      frames.insert(frames.end(), f.begin(), f.end());
    }
    add("xbus-ned-nwu", 1, frames);
  }
}

void xbuscapSeeds(Seeds& s, const Motion& m)
{
  using namespace imu::xbus;
  if (m.points.empty())
  {
    return;
  }
  const fs::path path = fs::path(imu::fuzz::scratchDir()) / "seed.xbuscap";
  auto write = [&](const std::string& name, std::size_t devices, std::size_t rows, bool marks,
                 Precision p, bool cut)
  {
    std::vector<imu::live::DeviceInfo> info;
    for (std::size_t d = 0; d < devices && d < m.points.size(); ++d)
    {
      info.push_back({ "00B4" + std::to_string(1000 + d), m.points[d], "MTi-30" });
    }
    {
      CaptureWriter w(path.string(), info, m.rate, "a.u.", 5000.0);
      for (std::size_t r = 0; r < rows && r < m.values[0].size(); ++r)
      {
        for (std::size_t d = 0; d < info.size(); ++d)
        {
          if (marks && d == 1 && r == rows / 2)
          {
            w.mark(1, 5000.0 + r / m.rate, true);
            continue;
          }
          if (marks && d == 1 && r == rows / 2 + 2)
          {
            w.mark(1, 5000.0 + r / m.rate, false);
          }
          const auto f = sampleFrame(m.values[d][r], static_cast<std::uint16_t>(r), p, true);
          // Split a frame over two records now and then (as USB transfers do).
          const std::size_t half = (r % 3 == 0) ? f.size() / 2 : f.size();
          w.write(static_cast<int>(d), 5000.0 + r / m.rate, f.data(), half);
          if (half < f.size())
          {
            w.write(
              static_cast<int>(d), 5000.0 + r / m.rate + 1e-4, f.data() + half, f.size() - half);
          }
        }
      }
      w.close();
    }
    std::string bytes = readFile(path);
    if (cut)
    {
      bytes.resize(bytes.size() - 7);
    }
    s.add(name, bytes);
  };
  write("xbuscap-1dev", 1, 10, false, Precision::Float32, false);
  write("xbuscap-3dev-marks", 3, 12, true, Precision::Float32, false);
  write("xbuscap-2dev-fixed", 2, 8, false, Precision::Fixed1632, false);
  write("xbuscap-2dev-cut", 2, 8, false, Precision::Float64, true);
}

// ---------------------------------------------------------------------------
// Trigno conversations and frames

void trignoSeeds(Seeds& s, const Motion& m)
{
  const std::string T = imu::live::TrignoTerminator;
  auto conversation = [&](
                        const std::vector<int>& paired, bool legacy, const std::vector<int>& asked)
  {
    std::string c = std::string(imu::live::TrignoGreetingPrefix) + " 3.6.0 " + T;
    const std::vector<int>& slots = asked.empty() ? paired : asked;
    if (asked.empty())
    {
      for (int n = 1; n <= imu::live::TrignoSlots; ++n)
      {
        c += (std::find(paired.begin(), paired.end(), n) != paired.end() ? "YES" : "NO") + T;
      }
    }
    else
    {
      for (std::size_t i = 0; i < asked.size(); ++i)
      {
        c += "YES" + T;
      }
    }
    for (std::size_t i = 0; i < slots.size(); ++i)
    {
      c += "D" + T;
    }
    c += "OK" + T;
    c += (legacy ? "INVALID COMMAND" : "OK") + T;
    c += (legacy ? "INVALID COMMAND" : "OK") + T;
    c += (legacy ? "INVALID COMMAND" : "0.0135") + T;
    c += (legacy ? "INVALID COMMAND" : "2") + T;
    c += "OK" + T;
    return c;
  };
  auto frames = [&](std::size_t count)
  {
    std::string f;
    for (std::size_t k = 0; k < count; ++k)
    {
      for (int slot = 0; slot < imu::live::TrignoSlots; ++slot)
      {
        for (int j = 0; j < 3; ++j)
        {
          double g = 0.0;
          if (!m.points.empty())
          {
            const auto& v = m.values[static_cast<std::size_t>(slot) % m.values.size()];
            g = v[k % v.size()][j] / imu::live::TrignoStandardGravity;
          }
          const float x = static_cast<float>(g);
          std::uint32_t u;
          std::memcpy(&u, &x, sizeof(u));
          for (int b = 0; b < 4; ++b)
          {
            f += static_cast<char>((u >> (8 * b)) & 0xFF);
          }
        }
      }
    }
    return f;
  };
  s.add("trigno-modern",
    joinParts({ std::string(1, '\0'), conversation({ 1, 2, 3 }, false, {}), frames(6) }));
  s.add("trigno-legacy",
    joinParts({ std::string(1, '\1'), conversation({ 1, 5, 16 }, true, {}), frames(4) }));
  s.add("trigno-asked",
    joinParts({ std::string("\2\4\2", 3), conversation({}, false, { 4, 2 }), frames(3) + "xyz",
      "trigno4=pelvis,2=sternum" }));
  s.add("trigno-all",
    joinParts({ std::string(1, '\0'),
      conversation({ 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16 }, false, {}),
      frames(2) }));
}

bool build(
  const std::string& target, const fs::path& out, const fs::path& source, const fs::path& shared)
{
  Seeds s;
  s.dir = out;
  std::error_code ec;
  fs::create_directories(out, ec);
  const std::vector<fs::path> roots = { source / "Data", source / "Testing" / "Data" };
  static Motion motion;
  static bool loaded = false;
  if (!loaded && (target == "xbus" || target == "xbuscap" || target == "trigno"))
  {
    motion = loadMotion(source, 40, 4);
    loaded = true;
  }
  if (target == "bids")
  {
    bidsSeeds(s, roots, shared);
  }
  else if (target == "bids_sidecar")
  {
    sidecarSeeds(s, roots, shared);
  }
  else if (target == "json_text")
  {
    // Every JSON file there is, behind the depth-limit byte (0: the default limit).
    Seeds plain;
    plain.dir = fs::path(imu::fuzz::scratchDir()) / "json";
    fs::create_directories(plain.dir, ec);
    sidecarSeeds(plain, roots, shared);
    calibrationSeeds(plain, source, shared);
    subjectSeeds(plain, source);
    for (const auto& f : filesUnder(plain.dir, [](const fs::path&) { return true; }))
    {
      s.add("json-" + f.filename().string(), std::string(1, '\0') + readFile(f));
    }
    s.add("json-depth-limit-3",
      std::string(1, static_cast<char>(0x83)) + "[[[1]], {\"a\": {\"b\": [2]}}]");
  }
  else if (target == "calibration")
  {
    calibrationSeeds(s, source, shared);
  }
  else if (target == "subject")
  {
    subjectSeeds(s, source);
  }
  else if (target == "mapping")
  {
    mappingSeeds(s, roots);
  }
  else if (target == "xbus")
  {
    xbusSeeds(s, motion);
  }
  else if (target == "xbuscap")
  {
    xbuscapSeeds(s, motion);
  }
  else if (target == "trigno")
  {
    trignoSeeds(s, motion);
  }
  else if (target == "c3d")
  {
    // The bundled C3D cut after its parameters and a few frames (the reader's truncation
    // path, and every parameter of a real file to mutate); whole small files are in
    // Testing/Fuzz/seeds/c3d.
    const fs::path f = source / "Data" / "c3d-walking2" / "sourcedata" / "walking2.c3d";
    for (std::size_t cut : { 6656, 12288, 24576 })
    {
      const std::string b = readFile(f, cut);
      if (!b.empty())
      {
        s.add("walking2-first-" + std::to_string(cut), b);
      }
    }
  }
  else if (target == "sensorfiles")
  {
    // The readers of other systems' files: the first rows of each bundled Xsens and APDM
    // export (the kind byte first), and the OpenSense mapping, alone and with its trial.
    const fs::path xs = source / "Data" / "xsens-mtmanager" / "sourcedata";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(xs, ec))
    {
      const std::string name = e.path().filename().string();
      if (e.path().extension() == ".txt")
      {
        s.add("xsens-" + name, "X" + readFile(e.path(), 3000));
      }
    }
    const std::string mapping = readFile(xs / "myIMUMappings.xml");
    s.add("mapping-opensense", "M" + mapping);
    s.add("xsens-with-mapping",
      joinParts({ "X" + readFile(xs / "MT_012005D6_009-001_00B42279.txt", 3000), mapping }));
    s.add("mapping-text", "M# lab\n00B42279=pelvis\n_00B42268 = torso_imu\n");
    const fs::path ap = source / "Data" / "apdm" / "sourcedata";
    s.add("apdm-labelled", "A" + readFile(ap / "imuData01.csv", 6000));
    s.add("apdm-format7", "A" + readFile(ap / "apdm_format7.csv"));
    s.add("apdm-with-mapping",
      joinParts({ "A" + readFile(ap / "apdm_format7.csv"), "5718=pelvis\nChest=sternum\n" }));
  }
  else
  {
    std::fprintf(stderr, "imu_fuzz_seeds: unknown target %s\n", target.c_str());
    return false;
  }
  std::printf("%s: %zu seeds in %s\n", target.c_str(), s.count, out.string().c_str());
  return s.count > 0;
}

} // namespace

int main(int argc, char** argv)
{
  if (argc < 4)
  {
    std::fprintf(stderr, "usage: %s TARGET|all OUTDIR SOURCE_ROOT [SHARED_DATA_DIR]\n", argv[0]);
    return 2;
  }
  const std::string target = argv[1];
  const fs::path out = argv[2];
  const fs::path source = argv[3];
  fs::path shared = argc > 4 ? fs::path(argv[4]) : source / ".." / "shared" / "data";
  std::error_code ec;
  if (!fs::is_directory(shared, ec))
  {
    std::fprintf(stderr, "imu_fuzz_seeds: no shared data at %s (its seeds are skipped)\n",
      shared.string().c_str());
  }
  bool ok = true;
  if (target == "all")
  {
    for (const char* t : { "bids", "bids_sidecar", "json_text", "calibration", "subject", "mapping",
           "xbus", "xbuscap", "trigno", "c3d", "sensorfiles" })
    {
      ok = build(t, out / t, source, shared) && ok;
    }
  }
  else
  {
    ok = build(target, out, source, shared);
  }
  return ok ? 0 : 1;
}
