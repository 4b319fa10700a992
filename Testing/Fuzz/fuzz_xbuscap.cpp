// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the raw-capture reader (imu/live/xbus/XBusCapture.h, readCapture): the
// magic line, the JSON header line, the binary records and, through them,
// the same Parser, MTData2 decoder and Assembler as the live stream.
// Checks what the header promises:
//   - a file that is not a capture throws std::runtime_error
//     "<path>: byte <offset>: <reason>", nothing else, the offset inside the file;
//   - a capture read gives strictly increasing finite times, every signal
//     rows x components values, at most rows x devices missing cells, and
//     reads no more bytes than the file has; a file cut off inside a record
//     says so in a warning;
//   - per device, the frames and MTData2 samples it reports are those an
//     independent reading of the records (this file's own) finds when the
//     device's record bytes are fed to a fresh Parser.
// Mutations (structure-aware): the header as a JSON tree (JsonMutator.h) and
// device lists of any length with unique points; records edited as records
// (device index, arrival time, declared length at the edges, control
// records, cuts); the device streams inside them as XBus frames
// (XBusMutator.h), re-chunked into records.
#include "FuzzTarget.h"
#include "JsonMutator.h"
#include "XBusMutator.h"

#include "imu/live/xbus/XBusCapture.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;
namespace xb = imu::xbus;

struct Record
{
  std::uint16_t device = 0;
  double hostTime = 0.0;
  std::uint32_t declared = 0; ///< the length field (normally data.size())
  bool lie = false;           ///< declared differs from data.size()
  std::string data;
};

struct Capture
{
  std::string magic = "XBUSCAP 1";
  std::string header;
  std::vector<Record> records;
  std::string tail; ///< bytes after the last whole record (a cut)
  bool ok = false;  ///< had two lines
};

std::uint64_t getLE(const std::string& s, std::size_t at, int n)
{
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i)
  {
    v = (v << 8) | static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)]);
  }
  return v;
}

void putLE(std::string& out, std::uint64_t v, int n)
{
  for (int i = 0; i < n; ++i)
  {
    out += static_cast<char>((v >> (8 * i)) & 0xFF);
  }
}

Capture parseCapture(const std::string& file)
{
  Capture c;
  const std::size_t nl1 = file.find('\n');
  if (nl1 == std::string::npos)
  {
    return c;
  }
  const std::size_t nl2 = file.find('\n', nl1 + 1);
  if (nl2 == std::string::npos)
  {
    return c;
  }
  c.ok = true;
  c.magic = file.substr(0, nl1);
  c.header = file.substr(nl1 + 1, nl2 - nl1 - 1);
  std::size_t pos = nl2 + 1;
  while (file.size() - pos >= xb::RecordHeaderBytes)
  {
    Record r;
    r.device = static_cast<std::uint16_t>(getLE(file, pos, 2));
    const std::uint64_t bits = getLE(file, pos + 2, 8);
    std::memcpy(&r.hostTime, &bits, sizeof(bits));
    r.declared = static_cast<std::uint32_t>(getLE(file, pos + 10, 4));
    if (file.size() - pos - xb::RecordHeaderBytes < r.declared)
    {
      break;
    }
    r.data = file.substr(pos + xb::RecordHeaderBytes, r.declared);
    c.records.push_back(std::move(r));
    pos += xb::RecordHeaderBytes + c.records.back().declared;
  }
  c.tail = file.substr(pos);
  return c;
}

std::string writeCapture(const Capture& c)
{
  std::string out = c.magic + "\n" + c.header + "\n";
  for (const auto& r : c.records)
  {
    putLE(out, r.device, 2);
    std::uint64_t bits;
    std::memcpy(&bits, &r.hostTime, sizeof(bits));
    putLE(out, bits, 8);
    putLE(out, r.lie ? r.declared : static_cast<std::uint32_t>(r.data.size()), 4);
    out += r.data;
  }
  return out + c.tail;
}

/// A number member of the header (NaN when absent or not a number).
double headerNumber(const std::string& header, const std::string& key)
{
  JsonNode root;
  if (!parseJsonTree(header, root) || root.kind != JsonNode::Kind::Object)
  {
    return std::nan("");
  }
  for (std::size_t i = 0; i < root.keys.size(); ++i)
  {
    if (root.keys[i] == key && root.items[i].kind == JsonNode::Kind::Number)
    {
      return std::strtod(root.items[i].text.c_str(), nullptr);
    }
  }
  return std::nan("");
}

std::size_t headerDevices(const std::string& header)
{
  JsonNode root;
  if (!parseJsonTree(header, root) || root.kind != JsonNode::Kind::Object)
  {
    return 1;
  }
  for (std::size_t i = 0; i < root.keys.size(); ++i)
  {
    if (root.keys[i] == "devices" && root.items[i].kind == JsonNode::Kind::Array)
    {
      return root.items[i].items.size();
    }
  }
  return 1;
}

const JsonMutator& headerMutator()
{
  static const JsonMutator m(
    { "format", "version", "rate", "magUnit", "sessionStart", "devices", "id", "point", "product" },
    { "xbuscap", "uT", "a.u.", "00B40001", "pelvis", "MTi-30", "" },
    { "[{\"id\": \"00B40001\", \"point\": \"pelvis\"}, {\"id\": \"00B40002\"}]",
      "{\"id\": \"00B40003\", \"point\": \"sternum\", \"product\": \"MTi-3\"}" });
  return m;
}

/// A device list of `n` entries with unique points.
std::string deviceList(std::size_t n)
{
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i)
  {
    s += (i ? ",{\"id\":\"d" : "{\"id\":\"d") + std::to_string(i) + "\"}";
  }
  return s + "]";
}

std::string setMember(
  const std::string& header, const std::string& key, const std::string& valueJson)
{
  JsonNode root, value;
  if (!parseJsonTree(header, root) || root.kind != JsonNode::Kind::Object ||
    !parseJsonTree(valueJson, value))
  {
    return header;
  }
  for (std::size_t i = 0; i < root.keys.size(); ++i)
  {
    if (root.keys[i] == key)
    {
      root.items[i] = value;
      return writeJsonTree(root, false);
    }
  }
  root.keys.push_back(key);
  root.items.push_back(value);
  return writeJsonTree(root, false);
}

void mutateCapture(Capture& c, std::size_t budget, Rng& rng)
{
  const double start = headerNumber(c.header, "sessionStart");
  const double rate = headerNumber(c.header, "rate");
  const std::size_t devices = headerDevices(c.header);
  auto someTime = [&]()
  {
    const double s = std::isfinite(start) ? start : 0.0;
    static const double offsets[] = { 0.0, 1e-9, 0.01, 1.0, 10.0, 600.0, 999999.0, 1000000.0,
      1000001.0, -1.0, -1e6, -1e7, 1e300 };
    if (rng.oneIn(10))
    {
      static const double odd[] = { std::nan(""), INFINITY, -INFINITY, 1.7976931348623157e308,
        5e-324, -0.0 };
      return odd[rng.below(6)];
    }
    const double r = std::isfinite(rate) && rate > 0 ? rate : 100.0;
    return rng.oneIn(2) ? s + offsets[rng.below(sizeof(offsets) / sizeof(offsets[0]))]
                        : s + static_cast<double>(rng.below(4096)) / r;
  };
  switch (rng.below(12))
  {
    case 0:
    case 1:
      c.header = headerMutator().mutate(c.header, c.header.size() + budget, rng);
      break;
    case 2: // devices at the edges of the count, unique points
    {
      static const std::size_t counts[] = { 0, 1, 2, 3, 16, 17, 255, 256, 1000, 4000 };
      const std::size_t n = counts[rng.below(sizeof(counts) / sizeof(counts[0]))];
      if (n * 14 < budget + c.header.size())
      {
        c.header = setMember(c.header, "devices", deviceList(n));
      }
      break;
    }
    case 3: // rate and session start at the edges
    {
      const std::string v = rng.pick(edgeNumbers());
      c.header = setMember(c.header, rng.oneIn(2) ? "rate" : "sessionStart", v.empty() ? "0" : v);
      break;
    }
    case 4: // a record's device
      if (!c.records.empty())
      {
        Record& r = c.records[rng.below(c.records.size())];
        const std::uint16_t edges[] = { 0, 1, static_cast<std::uint16_t>(devices ? devices - 1 : 0),
          static_cast<std::uint16_t>(devices), 0xFFFE, 0xFFFF };
        r.device = edges[rng.below(6)];
      }
      break;
    case 5: // a record's arrival time
      if (!c.records.empty())
      {
        c.records[rng.below(c.records.size())].hostTime = someTime();
      }
      break;
    case 6: // a length field that lies (the file then reads differently from there on)
      if (!c.records.empty())
      {
        Record& r = c.records[rng.below(c.records.size())];
        static const std::uint32_t lengths[] = { 0, 1, 2, 3, 4, 0xFFFF, 1u << 20, (1u << 20) + 1,
          0xFFFFFFFFu };
        r.lie = true;
        r.declared = rng.oneIn(2)
          ? lengths[rng.below(9)]
          : static_cast<std::uint32_t>(r.data.size() + (rng.oneIn(2) ? 1 : -1));
      }
      break;
    case 7: // a control record: lost / back, or a bad one
    {
      Record r;
      r.device = xb::ControlDevice;
      r.hostTime = someTime();
      const std::uint16_t which =
        static_cast<std::uint16_t>(rng.oneIn(5) ? devices : rng.below(devices ? devices : 1));
      putLE(r.data, which, 2);
      r.data += static_cast<char>(rng.oneIn(6) ? 2 : rng.below(2));
      if (rng.oneIn(8))
      {
        r.data.pop_back();
      }
      c.records.insert(
        c.records.begin() + static_cast<std::ptrdiff_t>(rng.below(c.records.size() + 1)), r);
      break;
    }
    case 8: // duplicate, drop or swap records
      if (!c.records.empty())
      {
        const std::size_t i = rng.below(c.records.size());
        switch (rng.below(3))
        {
          case 0:
            c.records.insert(c.records.begin() + static_cast<std::ptrdiff_t>(i), c.records[i]);
            break;
          case 1:
            c.records.erase(c.records.begin() + static_cast<std::ptrdiff_t>(i));
            break;
          default:
            std::swap(c.records[i], c.records[rng.below(c.records.size())]);
            break;
        }
      }
      break;
    case 9: // a device's stream as frames, then re-chunked into records
    {
      std::map<std::uint16_t, std::string> streams;
      std::map<std::uint16_t, double> lastTime;
      for (const auto& r : c.records)
      {
        if (r.device != xb::ControlDevice)
        {
          streams[r.device] += r.data;
          lastTime[r.device] = r.hostTime;
        }
      }
      const std::uint16_t d = streams.empty()
        ? 0
        : std::next(streams.begin(), static_cast<std::ptrdiff_t>(rng.below(streams.size())))->first;
      std::string s = XBusMutator().mutate(streams[d], streams[d].size() + budget, rng);
      std::vector<Record> kept;
      for (auto& r : c.records)
      {
        if (r.device != d)
        {
          kept.push_back(std::move(r));
        }
      }
      const double t0 = lastTime.count(d) ? lastTime[d] : (std::isfinite(start) ? start : 0.0);
      std::size_t pos = 0;
      int k = 0;
      while (pos < s.size())
      {
        Record r;
        r.device = d;
        r.hostTime = t0 + 0.01 * k++;
        const std::size_t n = std::min(s.size() - pos, 1 + rng.below(300));
        r.data = s.substr(pos, n);
        pos += n;
        kept.insert(kept.begin() + static_cast<std::ptrdiff_t>(rng.below(kept.size() + 1)), r);
      }
      c.records = std::move(kept);
      break;
    }
    case 10: // inside one record: XBus frames
      if (!c.records.empty())
      {
        Record& r = c.records[rng.below(c.records.size())];
        if (r.device != xb::ControlDevice)
        {
          r.data = XBusMutator().mutate(r.data, r.data.size() + budget, rng);
        }
      }
      break;
    default: // a cut: the file ends inside a record, or the magic line changes
      if (rng.oneIn(4))
      {
        c.magic = rng.pick(std::vector<std::string>{
          "XBUSCAP 1", "XBUSCAP 2", "XBUSCAP 1 ", "XBUSCAP", "xbuscap 1" });
      }
      else if (!c.records.empty())
      {
        const Record r = c.records.back();
        c.records.pop_back();
        std::string bytes;
        putLE(bytes, r.device, 2);
        std::uint64_t bits;
        std::memcpy(&bits, &r.hostTime, sizeof(bits));
        putLE(bytes, bits, 8);
        putLE(bytes, r.data.size(), 4);
        bytes += r.data;
        c.tail = bytes.substr(0, rng.below(bytes.size()));
      }
      break;
  }
}

/// The independent reading: per device, frames and decodable MTData2 samples.
void checkAgainstRecords(const std::string& file, const xb::CaptureReport& report)
{
  const Capture c = parseCapture(file);
  const std::size_t n = report.devices.size();
  std::vector<std::uint64_t> frames(n, 0), samples(n, 0), bytes(n, 0), records(n, 0);
  std::vector<xb::ParserStats> decodeStats(n);
  std::vector<std::unique_ptr<xb::Parser>> parsers;
  for (std::size_t d = 0; d < n; ++d)
  {
    parsers.emplace_back(new xb::Parser(
      [&, d](const xb::Frame& f)
      {
        ++frames[d];
        if (f.mid == xb::mid::MTData2)
        {
          xb::MTData2 m;
          if (xb::decodeMTData2(f.payload, m, decodeStats[d]))
          {
            ++samples[d];
          }
        }
      }));
  }
  for (const auto& r : c.records)
  {
    if (r.device == xb::ControlDevice)
    {
      continue;
    }
    IMU_FUZZ_CHECK(r.device < n,
      "a record of device " + std::to_string(r.device) + " was read with " + std::to_string(n) +
        " devices");
    parsers[r.device]->feed(reinterpret_cast<const std::uint8_t*>(r.data.data()), r.data.size());
    bytes[r.device] += r.data.size();
    ++records[r.device];
  }
  for (std::size_t d = 0; d < n; ++d)
  {
    parsers[d]->finish();
    const std::string who = "device " + std::to_string(d) + ": ";
    IMU_FUZZ_CHECK(report.records[d] == records[d],
      who + "records " + std::to_string(report.records[d]) + ", independently " +
        std::to_string(records[d]));
    IMU_FUZZ_CHECK(report.parser[d].bytes == bytes[d],
      who + "bytes " + std::to_string(report.parser[d].bytes) + ", independently " +
        std::to_string(bytes[d]));
    IMU_FUZZ_CHECK(report.parser[d].frames == frames[d],
      who + "frames " + std::to_string(report.parser[d].frames) + ", independently " +
        std::to_string(frames[d]));
    IMU_FUZZ_CHECK(report.samples[d] == samples[d],
      who + "samples " + std::to_string(report.samples[d]) + ", independently " +
        std::to_string(samples[d]));
  }
}

} // namespace

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  const std::string in(reinterpret_cast<const char*>(data), size);
  Capture c = parseCapture(in);
  if (!c.ok || rng.oneIn(8))
  {
    return emit(mutateBytes(in, maxSize, rng), data, maxSize);
  }
  mutateCapture(c, maxSize > size ? maxSize - size : 0, rng);
  const std::size_t n = emit(writeCapture(c), data, maxSize);
  return n ? n : emit(mutateBytes(in, maxSize, rng), data, maxSize);
}

IMU_FUZZ_TARGET(64 * 1024, imu::fuzz::spliceCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string file(reinterpret_cast<const char*>(data), size);
  const std::string path = writeScratchFile("capture.xbuscap", file);
  xb::CaptureReport report;
  imu::SignalTable table;
  try
  {
    table = xb::readCapture(path, report);
  }
  catch (const std::runtime_error& e)
  {
    const std::string what = e.what();
    note(what);
    const std::string prefix = path + ": byte ";
    IMU_FUZZ_CHECK(
      what.rfind(prefix, 0) == 0, "the error does not start with '<path>: byte ': " + what);
    const unsigned long long offset = std::strtoull(what.c_str() + prefix.size(), nullptr, 10);
    IMU_FUZZ_CHECK(offset <= size,
      "the error names byte " + std::to_string(offset) + " of a " + std::to_string(size) +
        "-byte file: " + what);
    return 0;
  }
  catch (const std::exception& e)
  {
    fail(std::string("readCapture threw an exception that is not std::runtime_error: ") + e.what());
  }
  const std::size_t rows = table.rows();
  IMU_FUZZ_CHECK(!report.devices.empty(), "a capture without devices was read");
  IMU_FUZZ_CHECK(report.parser.size() == report.devices.size() &&
      report.samples.size() == report.devices.size() &&
      report.records.size() == report.devices.size(),
    "per-device report vectors do not match the devices");
  IMU_FUZZ_CHECK(report.bytesRead <= size,
    "bytesRead " + std::to_string(report.bytesRead) + " of a " + std::to_string(size) +
      "-byte file");
  IMU_FUZZ_CHECK(!report.cutOff || !report.warnings.empty(), "a cut-off capture without a warning");
  IMU_FUZZ_CHECK(
    report.missingCells <= rows * report.devices.size(), "more missing cells than cells");
  for (std::size_t i = 0; i < rows; ++i)
  {
    IMU_FUZZ_CHECK(std::isfinite(table.time[i]) && (i == 0 || table.time[i] > table.time[i - 1]),
      "time[" + std::to_string(i) + "] is not finite and increasing");
  }
  for (const auto& s : table.signals)
  {
    IMU_FUZZ_CHECK(s.values.size() == rows * s.componentNames.size(),
      "signal " + s.name() + " has " + std::to_string(s.values.size()) + " values for " +
        std::to_string(rows) + " rows");
  }
  checkAgainstRecords(file, report);
  note("read " + std::to_string(rows) + " rows, " + std::to_string(report.devices.size()) +
    " devices, " + std::to_string(report.warnings.size()) + " warnings");
  return 0;
}
