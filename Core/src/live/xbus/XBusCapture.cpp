// SPDX-License-Identifier: BSD-3-Clause
// Raw XBus captures (imu/live/xbus/XBusCapture.h): the writer used by the live session
// and the reader that decodes a capture through the same Parser,
// decodeMTData2 and Assembler as the live stream. The file format is this
// project's own (documented in the header); the byte handling is hand-written.
#include "imu/live/xbus/XBusCapture.h"

#include "imu/base/FileIO.h"
#include "imu/base/JsonText.h"
#include "imu/base/Text.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <limits>
#include <sstream>
#include <memory>
#include <set>
#include <stdexcept>

namespace imu
{
namespace xbus
{

namespace
{

void putLE16(std::uint8_t* p, std::uint16_t v)
{
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}

void putLE32(std::uint8_t* p, std::uint32_t v)
{
  for (int i = 0; i < 4; ++i)
  {
    p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
  }
}

void putLEDouble(std::uint8_t* p, double d)
{
  std::uint64_t bits;
  std::memcpy(&bits, &d, sizeof(bits));
  for (int i = 0; i < 8; ++i)
  {
    p[i] = static_cast<std::uint8_t>((bits >> (8 * i)) & 0xFF);
  }
}

std::uint16_t getLE16(const std::uint8_t* p)
{
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

std::uint32_t getLE32(const std::uint8_t* p)
{
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i)
  {
    v = (v << 8) | p[i];
  }
  return v;
}

double getLEDouble(const std::uint8_t* p)
{
  std::uint64_t bits = 0;
  for (int i = 7; i >= 0; --i)
  {
    bits = (bits << 8) | p[i];
  }
  double d;
  std::memcpy(&d, &bits, sizeof(d));
  return d;
}

std::string systemReason()
{
  return std::strerror(errno);
}

/// Point names: empty means the id.
std::vector<live::DeviceInfo> withPoints(const std::vector<live::DeviceInfo>& devices)
{
  std::vector<live::DeviceInfo> out = devices;
  for (auto& d : out)
  {
    if (d.point.empty())
    {
      d.point = d.id;
    }
  }
  return out;
}

std::string hex2(unsigned v)
{
  char text[8];
  std::snprintf(text, sizeof(text), "0x%02X", v & 0xFFu);
  return text;
}

} // namespace

// ---------------------------------------------------------------- writer

CaptureWriter::CaptureWriter(const std::string& path, const std::vector<live::DeviceInfo>& devices,
  double rate, const std::string& magUnit, double sessionStartHostTime)
  : Path(path)
  , Devices(devices.size())
{
  if (devices.empty() || devices.size() >= ControlDevice)
  {
    throw std::invalid_argument(
      path + ": a capture needs 1 to 65534 devices, not " + std::to_string(devices.size()));
  }
  if (!(rate > 0.0) || !std::isfinite(rate))
  {
    throw std::invalid_argument(path + ": the capture rate must be positive and finite");
  }
  const std::vector<live::DeviceInfo> named = withPoints(devices);
  std::set<std::string> points;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& d : named)
  {
    if (!points.insert(d.point).second)
    {
      throw std::invalid_argument(path + ": two devices map to the point \"" + d.point + "\"");
    }
    list.push_back({ { "id", d.id }, { "point", d.point }, { "product", d.product } });
  }
  const double start = std::isfinite(sessionStartHostTime) ? sessionStartHostTime : live::hostNow();
  nlohmann::json header = { { "format", "xbuscap" }, { "version", 1 }, { "rate", rate },
    { "magUnit", magUnit }, { "sessionStart", start }, { "devices", list } };
  // dump() escapes control characters, so the header stays on one line;
  // invalid UTF-8 in ids is replaced rather than thrown on.
  const std::string text =
    header.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  if (text.size() > MaxHeaderBytes)
  {
    throw std::invalid_argument(
      path + ": the capture header exceeds " + std::to_string(MaxHeaderBytes) + " bytes");
  }
  this->File = std::fopen(path.c_str(), "wb");
  if (!this->File)
  {
    throw std::runtime_error(path + ": cannot create the capture: " + systemReason());
  }
  try
  {
    const std::string magic = std::string(CaptureMagic) + "\n";
    this->put(magic.data(), magic.size());
    this->put(text.data(), text.size());
    if (std::fflush(this->File) != 0)
    {
      throw std::runtime_error(path + ": cannot write the capture: " + systemReason());
    }
  }
  catch (...)
  {
    std::fclose(this->File);
    this->File = nullptr;
    throw;
  }
}

CaptureWriter::~CaptureWriter()
{
  if (this->File)
  {
    std::fclose(this->File); // errors cannot be reported from here; close() reports them
  }
}

void CaptureWriter::put(const void* data, std::size_t n)
{
  if (!this->File)
  {
    throw std::runtime_error(this->Path + ": the capture is closed");
  }
  if (n > 0 && std::fwrite(data, 1, n, this->File) != n)
  {
    throw std::runtime_error(this->Path + ": cannot write the capture: " + systemReason());
  }
  this->Bytes += n;
}

void CaptureWriter::record(
  std::uint16_t device, double hostTime, const std::uint8_t* data, std::uint32_t n)
{
  std::uint8_t header[RecordHeaderBytes];
  putLE16(header, device);
  putLEDouble(header + 2, hostTime);
  putLE32(header + 10, n);
  this->put(header, sizeof(header));
  this->put(data, n);
}

void CaptureWriter::write(int device, double hostTime, const std::uint8_t* data, std::size_t n)
{
  if (device < 0 || static_cast<std::size_t>(device) >= this->Devices)
  {
    throw std::invalid_argument(
      this->Path + ": no device " + std::to_string(device) + " in the capture");
  }
  if (!std::isfinite(hostTime))
  {
    throw std::invalid_argument(this->Path + ": arrival time is not finite");
  }
  std::lock_guard<std::mutex> lock(this->Mutex);
  while (n > 0)
  {
    const std::uint32_t chunk =
      static_cast<std::uint32_t>(std::min<std::size_t>(n, MaxRecordBytes));
    this->record(static_cast<std::uint16_t>(device), hostTime, data, chunk);
    data += chunk;
    n -= chunk;
  }
}

void CaptureWriter::mark(int device, double hostTime, bool lost)
{
  if (device < 0 || static_cast<std::size_t>(device) >= this->Devices)
  {
    throw std::invalid_argument(
      this->Path + ": no device " + std::to_string(device) + " in the capture");
  }
  if (!std::isfinite(hostTime))
  {
    throw std::invalid_argument(this->Path + ": event time is not finite");
  }
  std::uint8_t payload[3];
  putLE16(payload, static_cast<std::uint16_t>(device));
  payload[2] = lost ? 1 : 0;
  std::lock_guard<std::mutex> lock(this->Mutex);
  this->record(ControlDevice, hostTime, payload, 3);
}

void CaptureWriter::flush()
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  if (!this->File)
  {
    throw std::runtime_error(this->Path + ": the capture is closed");
  }
  if (std::fflush(this->File) != 0)
  {
    throw std::runtime_error(this->Path + ": cannot write the capture: " + systemReason());
  }
}

void CaptureWriter::close()
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  if (!this->File)
  {
    return;
  }
  const bool flushed = std::fflush(this->File) == 0;
  const std::string reason = flushed ? std::string() : systemReason();
  const bool closed = std::fclose(this->File) == 0;
  this->File = nullptr;
  if (!flushed || !closed)
  {
    throw std::runtime_error(
      this->Path + ": cannot close the capture: " + (flushed ? systemReason() : reason));
  }
}

std::uint64_t CaptureWriter::bytesWritten() const
{
  std::lock_guard<std::mutex> lock(this->Mutex);
  return this->Bytes;
}

// ---------------------------------------------------------------- reader

std::uint64_t CaptureReport::errors() const
{
  std::uint64_t sum = 0;
  for (const auto& s : this->parser)
  {
    sum += s.errors();
  }
  return sum;
}

namespace
{

/// The signals of one device accumulated row by row.
struct DeviceColumns
{
  bool acc = false, gyr = false, mag = false, quat = false; ///< sent at least once
  std::vector<double> values[4];                            ///< acc, gyr, mag (3/row), quat (4/row)
};

constexpr std::size_t MaxWarnings = 50;
/// Table cells (row x device) a capture may claim per byte of its records,
/// plus a floor: an XBus sample needs at least 8 bytes (frame overhead and
/// one data item), so a real capture claims one cell per 8 bytes and a few
/// more where devices were lost; far more is a damaged or crafted file.
constexpr std::uint64_t CellsPerRecordByte = 8;
constexpr std::uint64_t CellFloor = 1u << 16;
/// Highest header rate accepted (Hz): XBus devices sample at most 2 kHz.
constexpr double MaxCaptureRate = 1.0e4;
/// Arrival times further than this from the session start (seconds, about
/// 11 days) cannot come from one session: the record is damaged.
constexpr double MaxArrivalSpread = 1.0e6;

} // namespace

SignalTable readCapture(
  const std::string& path, CaptureReport& report, const ProgressCallback& progress)
{
  report = CaptureReport();
  auto error = [&](std::uint64_t offset, const std::string& why)
  { return std::runtime_error(path + ": byte " + std::to_string(offset) + ": " + why); };
  if (io::pathKind(path) != io::PathKind::Regular)
  {
    const io::PathKind kind = io::pathKind(path);
    throw std::runtime_error(path + ": " +
      (kind == io::PathKind::Missing
          ? std::string("no such file")
          : std::string("is ") + io::pathKindName(kind) + ", not a file"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw std::runtime_error(path + ": cannot open: " + systemReason());
  }
  in.seekg(0, std::ios::end);
  const std::uint64_t fileSize =
    static_cast<std::uint64_t>(std::max<std::streamoff>(0, in.tellg()));
  in.seekg(0, std::ios::beg);

  // A line ending in '\n' of at most `limit` bytes (newline included);
  // false at end of file or when longer.
  auto readLine = [&](std::string& line, std::size_t limit)
  {
    line.clear();
    char c;
    while (line.size() < limit && in.get(c))
    {
      if (c == '\n')
      {
        return true;
      }
      line.push_back(c);
    }
    return false;
  };

  std::string line;
  const std::string magic = CaptureMagic;
  if (!readLine(line, magic.size() + 1) || line != magic)
  {
    if (line.rfind("XBUSCAP ", 0) == 0)
    {
      throw error(0,
        "unsupported capture version \"" + line.substr(0, 20) + "\" (this reader reads \"" + magic +
          "\")");
    }
    throw error(0, "not an XBus capture (the first line must be \"" + magic + "\")");
  }
  const std::uint64_t headerAt = magic.size() + 1;
  if (!readLine(line, MaxHeaderBytes))
  {
    throw error(headerAt,
      in.eof() ? "the header line is cut off (no newline)"
               : "the header line exceeds " + std::to_string(MaxHeaderBytes) + " bytes");
  }
  const std::uint64_t recordsAt = headerAt + line.size() + 1;

  nlohmann::json header;
  try
  {
    header = jsontext::parse(line).value;
  }
  catch (const jsontext::ParseError& e)
  {
    throw error(
      headerAt + (e.column() > 0 ? e.column() - 1 : 0), "bad header JSON: " + e.message());
  }
  auto headerError = [&](const std::string& why) { return error(headerAt, "bad header: " + why); };
  if (!header.is_object())
  {
    throw headerError("not a JSON object");
  }
  if (!header.contains("format") || header["format"] != "xbuscap" || !header.contains("version") ||
    header["version"] != 1)
  {
    throw headerError("\"format\" must be \"xbuscap\" and \"version\" 1");
  }
  if (!header.contains("rate") || !header["rate"].is_number() ||
    !(header["rate"].get<double>() >= 1e-3) || !(header["rate"].get<double>() <= MaxCaptureRate))
  {
    throw headerError(
      "\"rate\" must be a number of Hz in [0.001, 10000] (XBus devices sample at most 2 kHz)");
  }
  report.rate = header["rate"].get<double>();
  report.magUnit = "a.u."; // XBus's own unit when the header does not say
  if (header.contains("magUnit"))
  {
    if (!header["magUnit"].is_string())
    {
      throw headerError("\"magUnit\" must be a string");
    }
    report.magUnit = header["magUnit"].get<std::string>();
  }
  if (!header.contains("sessionStart") || !header["sessionStart"].is_number() ||
    !std::isfinite(header["sessionStart"].get<double>()))
  {
    throw headerError("\"sessionStart\" must be a finite number (seconds)");
  }
  report.sessionStart = header["sessionStart"].get<double>();
  if (!header.contains("devices") || !header["devices"].is_array() || header["devices"].empty() ||
    header["devices"].size() >= ControlDevice)
  {
    throw headerError("\"devices\" must be a list of 1 to 65534 devices");
  }
  std::set<std::string> points;
  for (const auto& d : header["devices"])
  {
    if (!d.is_object() || !d.contains("id") || !d["id"].is_string())
    {
      throw headerError("each device needs a string \"id\"");
    }
    live::DeviceInfo info;
    info.id = d["id"].get<std::string>();
    auto printable = [](const std::string& t)
    {
      for (unsigned char c : t)
      {
        if (c < 0x20 || c == 0x7F)
        {
          return false;
        }
      }
      return true;
    };
    for (const char* key : { "point", "product" })
    {
      if (d.contains(key))
      {
        if (!d[key].is_string())
        {
          throw headerError(
            std::string("device \"") + info.id + "\": \"" + key + "\" must be a string");
        }
        (std::string(key) == "point" ? info.point : info.product) = d[key].get<std::string>();
      }
    }
    if (info.point.empty())
    {
      info.point = info.id;
    }
    if (info.point.empty())
    {
      throw headerError("a device has neither an id nor a point name");
    }
    if (!printable(info.id) || !printable(info.point) || !printable(info.product))
    {
      // A NUL byte would cut the names short downstream and merge devices.
      throw headerError(
        "device " + text::quote(info.id) + ": the id, point or product holds a control character");
    }
    if (!points.insert(info.point).second)
    {
      throw headerError("two devices map to the point \"" + info.point + "\"");
    }
    report.devices.push_back(info);
  }

  const std::size_t nDevices = report.devices.size();

  // A first pass over the record headers (payloads skipped): the arrival
  // span and the bytes of the records bound what the table may claim (cells
  // per record byte, rows per second of arrivals), before anything is
  // allocated. Anything malformed is left to the main pass, which reports it.
  double firstArrival = std::numeric_limits<double>::infinity();
  double lastArrival = -std::numeric_limits<double>::infinity();
  std::uint64_t recordBytes = 0;
  {
    std::uint64_t at = recordsAt;
    std::uint8_t head[RecordHeaderBytes];
    while (at + RecordHeaderBytes <= fileSize)
    {
      in.seekg(static_cast<std::streamoff>(at));
      if (!in.read(reinterpret_cast<char*>(head), sizeof(head)))
      {
        break;
      }
      const std::uint16_t device = getLE16(head);
      const double hostTime = getLEDouble(head + 2);
      const std::uint32_t length = getLE32(head + 10);
      if (length > MaxRecordBytes || at + RecordHeaderBytes + length > fileSize ||
        !std::isfinite(hostTime))
      {
        break;
      }
      if (device != ControlDevice)
      {
        firstArrival = std::min(firstArrival, hostTime);
        lastArrival = std::max(lastArrival, hostTime);
        recordBytes += length;
      }
      at += RecordHeaderBytes + length;
    }
    in.clear();
    in.seekg(static_cast<std::streamoff>(recordsAt));
  }
  // Rows before the first sample of any device hold nothing: the table
  // starts one second before the first arrival (time stays row / rate from
  // the header's session start: rowOffset is added back).
  std::int64_t rowOffset = 0;
  if (std::isfinite(firstArrival) && firstArrival - report.sessionStart > 1.0 &&
    std::fabs(firstArrival - report.sessionStart) <= MaxArrivalSpread)
  {
    rowOffset = static_cast<std::int64_t>(
      std::floor((firstArrival - report.sessionStart - 1.0) * report.rate));
  }
  const double assemblyStart = report.sessionStart + static_cast<double>(rowOffset) / report.rate;
  const std::uint64_t cellBound = CellsPerRecordByte * recordBytes + CellFloor;
  if (std::isfinite(lastArrival) &&
    std::fabs(lastArrival - report.sessionStart) <= MaxArrivalSpread)
  {
    const double spanRows = std::ceil((lastArrival - assemblyStart) * report.rate) + 2.0;
    if (spanRows * static_cast<double>(nDevices) > static_cast<double>(cellBound))
    {
      throw error(
        recordsAt,
        "the records' arrival times span " + std::to_string(lastArrival - assemblyStart) + " s, " +
          std::to_string(static_cast<std::uint64_t>(spanRows)) + " rows of " +
          std::to_string(nDevices) + " devices at " +
          [&]
          {
            std::ostringstream os;
            os << report.rate;
            return os.str();
          }() +
          " Hz, more than the " + std::to_string(recordBytes) +
          " bytes of device data can fill (damaged capture)");
    }
  }

  report.parser.assign(nDevices, ParserStats());
  report.records.assign(nDevices, 0);
  report.samples.assign(nDevices, 0);
  std::size_t warningsDropped = 0;
  auto warn = [&](const std::string& text)
  {
    if (report.warnings.size() < MaxWarnings)
    {
      report.warnings.push_back(text);
    }
    else
    {
      ++warningsDropped;
    }
  };

  const std::int64_t maxLag = std::max<std::int64_t>(1, std::llround(10.0 * report.rate));
  live::Assembler assembler(static_cast<int>(nDevices), report.rate, assemblyStart, maxLag);
  // The rows waiting in the assembler (a counter step ahead of the other devices) count against
  // what the bytes can fill, as the completed ones do in collect().
  assembler.setMaxPendingCells(2 * cellBound);
  std::vector<DeviceColumns> columns(nDevices);
  std::vector<double> times;
  std::vector<live::Assembler::Row> rows;
  auto collect = [&]()
  {
    if ((times.size() + rows.size()) * nDevices > 2 * cellBound)
    {
      throw error(report.bytesRead,
        "the packet counters claim " + std::to_string(times.size() + rows.size()) + " rows of " +
          std::to_string(nDevices) + " devices, more than the " + std::to_string(recordBytes) +
          " bytes of device data can fill (damaged capture)");
    }
    for (const auto& row : rows)
    {
      times.push_back(static_cast<double>(row.index + rowOffset) / report.rate);
      for (std::size_t d = 0; d < nDevices; ++d)
      {
        const auto& cell = row.data[d];
        DeviceColumns& c = columns[d];
        c.values[0].insert(c.values[0].end(), cell.begin(), cell.begin() + 3);
        c.values[1].insert(c.values[1].end(), cell.begin() + 3, cell.begin() + 6);
        c.values[2].insert(c.values[2].end(), cell.begin() + 6, cell.begin() + 9);
        c.values[3].insert(c.values[3].end(), row.quat[d].begin(), row.quat[d].end());
      }
    }
    rows.clear();
  };

  // One parser per device, all fed in file order; the callback sees the
  // arrival time of the record whose bytes completed the frame.
  double arrival = 0.0;
  std::uint64_t offset = recordsAt;
  // Per device: the last packet counter and its arrival. A counter that
  // jumps ahead by more samples than twice the arrival time passed (plus a
  // second) claims rows nothing justifies: the capture is damaged.
  struct CounterState
  {
    bool have = false;
    std::uint32_t counter = 0;
    double arrival = 0.0;
  };
  std::vector<CounterState> counters(nDevices);
  std::deque<Parser> parsers;
  for (std::size_t d = 0; d < nDevices; ++d)
  {
    parsers.emplace_back(
      [&, d](const Frame& frame)
      {
        ParserStats& stats = parsers[d].stats();
        if (frame.mid == mid::MTData2)
        {
          MTData2 m;
          std::string why;
          if (!decodeMTData2(frame.payload, m, stats, &why))
          {
            warn(report.devices[d].point + ": " + why + " (message skipped)");
            return;
          }
          const live::Sample s = live::sampleFromMTData2(m, static_cast<int>(d), arrival);
          if (s.hasCounter)
          {
            CounterState& cs = counters[d];
            const std::uint64_t modulo =
              s.counterModulo == 0 ? (std::uint64_t(1) << 32) : s.counterModulo;
            if (cs.have)
            {
              const std::uint64_t delta =
                (std::uint64_t(s.counter) % modulo + modulo - cs.counter % modulo) % modulo;
              const double allowed =
                2.0 * std::max(0.0, arrival - cs.arrival) * report.rate + report.rate + 16.0;
              if (delta <= modulo / 2 && static_cast<double>(delta) > allowed)
              {
                throw error(offset,
                  "device " + text::quote(report.devices[d].point) + ": the packet counter jumps " +
                    std::to_string(delta) + " samples ahead within " +
                    std::to_string(arrival - cs.arrival) + " s of arrival time (damaged capture)");
              }
            }
            cs.have = true;
            cs.counter = s.counter;
            cs.arrival = arrival;
          }
          DeviceColumns& c = columns[d];
          c.acc = c.acc || s.hasAcc;
          c.gyr = c.gyr || s.hasGyr;
          c.mag = c.mag || s.hasMag;
          c.quat = c.quat || s.hasQuat;
          try
          {
            assembler.add(s);
          }
          catch (const std::length_error&)
          {
            throw error(offset,
              "device " + text::quote(report.devices[d].point) + ": its packet counter opens " +
                "rows for " + std::to_string(nDevices) + " devices beyond what the " +
                std::to_string(recordBytes) + " bytes of device data can fill (damaged capture)");
          }
          ++report.samples[d];
        }
        else if (frame.mid == mid::Error)
        {
          warn(report.devices[d].point + ": the device reported error " +
            (frame.payload.empty() ? std::string("(no code)") : hex2(frame.payload[0])));
        }
        else if (midName(frame.mid).rfind("0x", 0) == 0)
        {
          ++stats
              .unknownMid; // the parser delivers every valid frame; unknown ones are counted here
        }
        // Other known MIDs (acknowledgements, device id...) are protocol
        // chatter around the measurement and carry no samples.
      });
  }

  std::uint64_t nextProgress = 0;
  std::vector<std::uint8_t> buffer;
  std::uint64_t recordCount = 0;
  while (true)
  {
    std::uint8_t head[RecordHeaderBytes];
    in.read(reinterpret_cast<char*>(head), sizeof(head));
    const std::size_t got = static_cast<std::size_t>(in.gcount());
    if (got == 0)
    {
      break;
    }
    if (got < sizeof(head))
    {
      report.cutOff = true;
      warn(path + ": byte " + std::to_string(offset) +
        ": the capture ends inside a record header (" + std::to_string(got) + " of " +
        std::to_string(sizeof(head)) + " bytes); read up to the last whole record");
      break;
    }
    const std::uint16_t device = getLE16(head);
    const double hostTime = getLEDouble(head + 2);
    const std::uint32_t length = getLE32(head + 10);
    if (device != ControlDevice && device >= nDevices)
    {
      throw error(offset,
        "record of device " + std::to_string(device) + " but the header lists " +
          std::to_string(nDevices));
    }
    if (!std::isfinite(hostTime))
    {
      throw error(offset + 2, "record arrival time is not a finite number");
    }
    if (std::fabs(hostTime - report.sessionStart) > MaxArrivalSpread)
    {
      throw error(offset + 2,
        "record arrival time " + std::to_string(hostTime) +
          " s is implausibly far from the session start " + std::to_string(report.sessionStart) +
          " s");
    }
    if (length > MaxRecordBytes)
    {
      throw error(offset + 10,
        "record length " + std::to_string(length) + " exceeds " + std::to_string(MaxRecordBytes) +
          " bytes");
    }
    if (device == ControlDevice && length != 3)
    {
      throw error(
        offset + 10, "control record of " + std::to_string(length) + " bytes (expected 3)");
    }
    buffer.resize(length);
    in.read(reinterpret_cast<char*>(buffer.data()), static_cast<std::streamsize>(length));
    const std::size_t gotData = static_cast<std::size_t>(in.gcount());
    if (gotData < length)
    {
      report.cutOff = true;
      warn(path + ": byte " + std::to_string(offset) + ": the capture ends inside a record (" +
        std::to_string(gotData) + " of " + std::to_string(length) +
        " bytes); read up to the last whole record");
      break;
    }
    if (device == ControlDevice)
    {
      const std::uint16_t which = getLE16(buffer.data());
      if (which >= nDevices || buffer[2] > 1)
      {
        throw error(offset + RecordHeaderBytes,
          "control record for device " + std::to_string(which) + " with state " +
            std::to_string(buffer[2]) + " (devices: " + std::to_string(nDevices) +
            ", states 0 or 1)");
      }
      assembler.setLost(which, buffer[2] == 1);
      ++report.controlRecords;
    }
    else
    {
      arrival = hostTime;
      parsers[device].feed(buffer.data(), buffer.size());
      ++report.records[device];
    }
    offset += RecordHeaderBytes + length;
    report.bytesRead = offset;
    if (++recordCount % 1024 == 0)
    {
      assembler.takeCompleted(rows);
      collect();
    }
    if (progress && offset >= nextProgress)
    {
      progress(fileSize > 0 ? static_cast<double>(offset) / static_cast<double>(fileSize) : 1.0);
      nextProgress = offset + (1u << 20);
    }
  }
  if (report.bytesRead == 0)
  {
    report.bytesRead = recordsAt;
  }
  for (auto& p : parsers)
  {
    p.finish();
  }
  assembler.flush(rows);
  collect();
  for (std::size_t d = 0; d < nDevices; ++d)
  {
    report.parser[d] = parsers[d].stats();
  }
  report.gapSamples = assembler.gapSamples();
  report.lateSamples = assembler.lateSamples();
  report.missingCells = assembler.missingCells();
  for (std::size_t d = 0; d < nDevices; ++d)
  {
    const ParserStats& s = report.parser[d];
    if (s.errors() > 0)
    {
      warn(report.devices[d].point + ": skipped " + std::to_string(s.badChecksum) +
        " bad checksum, " + std::to_string(s.badLength) + " bad length, " +
        std::to_string(s.truncated) + " truncated, " + std::to_string(s.unknownMid) +
        " unknown message, " + std::to_string(s.unknownDataId) + " unknown data id, " +
        std::to_string(s.malformedData) + " malformed data");
    }
  }
  if (report.gapSamples > 0)
  {
    warn(
      std::to_string(report.gapSamples) + " sample(s) missing by the packet counters (left empty)");
  }
  if (warningsDropped > 0)
  {
    report.warnings.push_back("... and " + std::to_string(warningsDropped) + " more warning(s)");
  }

  SignalTable table;
  table.time = std::move(times);
  table.samplingFrequency = report.rate;
  static const char* types[4] = { "ACCEL", "GYRO", "MAGN", "ORNT" };
  for (std::size_t d = 0; d < nDevices; ++d)
  {
    DeviceColumns& c = columns[d];
    const bool present[4] = { c.acc, c.gyr, c.mag, c.quat };
    for (int k = 0; k < 4; ++k)
    {
      if (!present[k])
      {
        continue;
      }
      const std::string unit = k == 0 ? "m/s^2" : k == 1 ? "rad/s" : k == 2 ? report.magUnit : "";
      Signal& s = table.addSignal(
        report.devices[d].point, types[k], unit, contractComponents(types[k], k == 3 ? 4 : 3));
      s.values = std::move(c.values[k]);
      // Missing counts per channel, named like Motion-BIDS channels
      // ("<point>_<TYPE>_<component>").
      const std::size_t n = static_cast<std::size_t>(s.components());
      for (std::size_t j = 0; j < n; ++j)
      {
        long long missing = 0;
        for (std::size_t r = 0; r < table.rows(); ++r)
        {
          missing += std::isnan(s.values[r * n + j]) ? 1 : 0;
        }
        if (missing > 0)
        {
          table.missingPerChannel[s.name() + "_" + s.componentNames[j]] = missing;
        }
      }
    }
  }
  std::string ids, products;
  for (const auto& d : report.devices)
  {
    ids += (ids.empty() ? "" : ",") + d.id + "=" + d.point;
    products += (products.empty() ? "" : ",") + d.point + "=" + d.product;
  }
  table.metadata["CaptureFormat"] = std::string(CaptureMagic);
  table.metadata["DeviceIds"] = ids;
  table.metadata["Products"] = products;
  table.metadata["MagUnit"] = report.magUnit;
  table.metadata["Manufacturer"] = "Xsens (XBus protocol)";
  if (progress)
  {
    progress(1.0);
  }
  return table;
}

} // namespace xbus
} // namespace imu
