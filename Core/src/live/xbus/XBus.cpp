// SPDX-License-Identifier: BSD-3-Clause
// The XBus codec (imu/live/xbus/XBus.h), written by hand from the public protocol facts
// (../shared/notes/usb-base-station.md): no packaged library frames or decodes
// XBus, so every byte layout below is spelled out.
//
// Division of labour between the parser and its consumers: the Parser checks
// framing only (preamble, length, checksum) and delivers EVERY frame whose
// checksum is valid, whatever its MID; a consumer that receives a MID it does
// not handle counts it in ParserStats::unknownMid itself (the parser cannot
// know which MIDs a given consumer expects: a driver in configuration mode
// wants acknowledgements, a capture reader only MTData2).
#include "imu/live/xbus/XBus.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace imu
{
namespace xbus
{

namespace
{
/// Header bytes before the payload: preamble, BID, MID, LEN (+2 extended).
constexpr std::size_t ShortHeader = 4;
constexpr std::size_t LongHeader = 6;
/// Extended-length marker in the LEN byte.
constexpr std::uint8_t ExtendedLength = 0xFF;

std::uint16_t be16(const std::uint8_t* p)
{
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}

std::uint32_t be32(const std::uint8_t* p)
{
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
    (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}

std::uint64_t be64(const std::uint8_t* p)
{
  return (static_cast<std::uint64_t>(be32(p)) << 32) | be32(p + 4);
}

void put16(std::vector<std::uint8_t>& out, std::uint16_t v)
{
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
}

void put32(std::vector<std::uint8_t>& out, std::uint32_t v)
{
  put16(out, static_cast<std::uint16_t>(v >> 16));
  put16(out, static_cast<std::uint16_t>(v & 0xFFFF));
}

/// Bytes per value of a precision.
std::size_t valueSize(Precision p)
{
  switch (p)
  {
    case Precision::Float32:
    case Precision::Fixed1220:
      return 4;
    case Precision::Fixed1632:
      return 6;
    case Precision::Float64:
      return 8;
  }
  return 4;
}

/// Reads one big-endian value of the given precision.
double readValue(const std::uint8_t* p, Precision precision)
{
  switch (precision)
  {
    case Precision::Float32:
    {
      const std::uint32_t bits = be32(p);
      float f;
      static_assert(sizeof(f) == sizeof(bits), "IEEE float32 expected");
      std::memcpy(&f, &bits, sizeof(f));
      return static_cast<double>(f);
    }
    case Precision::Fixed1220:
      // Signed two's complement 32-bit integer, 20 fractional bits.
      return static_cast<double>(static_cast<std::int32_t>(be32(p))) / 1048576.0;
    case Precision::Fixed1632:
    {
      // 6 bytes: the 32-bit fractional part first, then the signed 16-bit
      // integer part (Xsens' FP16.32 layout); together a signed 48-bit
      // fixed-point number with 32 fractional bits.
      const std::uint32_t frac = be32(p);
      const std::int16_t whole = static_cast<std::int16_t>(be16(p + 4));
      const std::int64_t fixed = static_cast<std::int64_t>(whole) * 4294967296LL + frac;
      return static_cast<double>(fixed) / 4294967296.0;
    }
    case Precision::Float64:
    {
      const std::uint64_t bits = be64(p);
      double d;
      static_assert(sizeof(d) == sizeof(bits), "IEEE float64 expected");
      std::memcpy(&d, &bits, sizeof(d));
      return d;
    }
  }
  return 0.0;
}

/// Writes one value in the given precision; fixed-point values out of range
/// (or not finite) cannot be represented and throw std::invalid_argument.
void writeValue(std::vector<std::uint8_t>& out, double v, Precision precision)
{
  switch (precision)
  {
    case Precision::Float32:
    {
      const float f = static_cast<float>(v);
      std::uint32_t bits;
      std::memcpy(&bits, &f, sizeof(bits));
      put32(out, bits);
      return;
    }
    case Precision::Fixed1220:
    {
      const double scaled = std::round(v * 1048576.0);
      if (!(scaled >= -2147483648.0 && scaled <= 2147483647.0))
      {
        throw std::invalid_argument("XBus: value " + std::to_string(v) +
          " does not fit fixed-point 12.20 (range -2048 to 2048)");
      }
      put32(out, static_cast<std::uint32_t>(static_cast<std::int32_t>(scaled)));
      return;
    }
    case Precision::Fixed1632:
    {
      const double scaled = std::round(v * 4294967296.0);
      // 48-bit signed range.
      if (!(scaled >= -140737488355328.0 && scaled <= 140737488355327.0))
      {
        throw std::invalid_argument("XBus: value " + std::to_string(v) +
          " does not fit fixed-point 16.32 (range -32768 to 32768)");
      }
      const std::int64_t fixed = static_cast<std::int64_t>(scaled);
      // Arithmetic split: frac = fixed mod 2^32 (non-negative), whole = floor.
      const std::int64_t whole =
        (fixed >= 0) ? fixed / 4294967296LL : -((-fixed + 4294967295LL) / 4294967296LL);
      const std::uint32_t frac = static_cast<std::uint32_t>(fixed - whole * 4294967296LL);
      put32(out, frac);
      put16(out, static_cast<std::uint16_t>(static_cast<std::int16_t>(whole)));
      return;
    }
    case Precision::Float64:
    {
      std::uint64_t bits;
      std::memcpy(&bits, &v, sizeof(bits));
      put32(out, static_cast<std::uint32_t>(bits >> 32));
      put32(out, static_cast<std::uint32_t>(bits & 0xFFFFFFFFu));
      return;
    }
  }
}

/// Hamilton product a * b, scalar first.
std::array<double, 4> multiply(const std::array<double, 4>& a, const std::array<double, 4>& b)
{
  return { { a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
    a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
    a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
    a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0] } };
}

std::string offsetText(std::size_t offset)
{
  return "byte " + std::to_string(offset);
}
} // namespace

std::uint8_t checksum(const std::uint8_t* fromBid, std::size_t count)
{
  unsigned sum = 0;
  for (std::size_t i = 0; i < count; ++i)
  {
    sum += fromBid[i];
  }
  return static_cast<std::uint8_t>((0x100u - (sum & 0xFFu)) & 0xFFu);
}

std::vector<std::uint8_t> encode(const Frame& frame)
{
  const std::size_t n = frame.payload.size();
  if (n > 0xFFFF)
  {
    throw std::invalid_argument(
      "XBus: payload of " + std::to_string(n) + " bytes exceeds the protocol's 65535");
  }
  std::vector<std::uint8_t> out;
  out.reserve(n + LongHeader + 1);
  out.push_back(Preamble);
  out.push_back(frame.bid);
  out.push_back(frame.mid);
  if (n < ExtendedLength)
  {
    out.push_back(static_cast<std::uint8_t>(n));
  }
  else
  {
    out.push_back(ExtendedLength);
    put16(out, static_cast<std::uint16_t>(n));
  }
  out.insert(out.end(), frame.payload.begin(), frame.payload.end());
  out.push_back(checksum(out.data() + 1, out.size() - 1));
  return out;
}

Parser::Parser(Callback onFrame)
  : OnFrame(std::move(onFrame))
{
}

void Parser::feed(const std::uint8_t* data, std::size_t n)
{
  if (n == 0 || data == nullptr)
  {
    return;
  }
  this->Stats.bytes += n;
  this->Pending.insert(this->Pending.end(), data, data + n);
  this->drain();
}

// Scans Pending from the front: skips to a preamble, waits while a frame is
// incomplete, delivers a valid frame, and on a bad frame drops only its
// preamble byte so that a real frame starting inside it is still found.
// Consumed bytes are erased once at the end (no quadratic front erasure).
void Parser::drain()
{
  std::vector<std::uint8_t>& buf = this->Pending;
  std::size_t pos = 0;
  const std::size_t size = buf.size();
  Frame frame;
  while (pos < size)
  {
    if (buf[pos] != Preamble)
    {
      std::size_t next = pos;
      while (next < size && buf[next] != Preamble)
      {
        ++next;
      }
      this->Stats.bytesSkipped += next - pos;
      pos = next;
      continue;
    }
    const std::size_t avail = size - pos;
    if (avail < ShortHeader)
    {
      break; // wait for the header
    }
    std::size_t length = buf[pos + 3];
    std::size_t header = ShortHeader;
    if (length == ExtendedLength)
    {
      if (avail < LongHeader)
      {
        break;
      }
      length = be16(&buf[pos + 4]);
      header = LongHeader;
      // An extended length must be one a short length could not express.
      if (length > MaxPayload || length < ExtendedLength)
      {
        ++this->Stats.badLength;
        ++pos; // drop the false preamble and resynchronise
        continue;
      }
    }
    const std::size_t total = header + length + 1;
    if (avail < total)
    {
      break; // wait for the rest of the frame
    }
    const std::uint8_t* start = &buf[pos];
    unsigned sum = 0;
    for (std::size_t i = 1; i < total; ++i)
    {
      sum += start[i];
    }
    if ((sum & 0xFFu) != 0)
    {
      // A preamble inside a failing frame suggests this frame was cut off
      // and a new one began (the protocol has no escaping, so it is a guess
      // that only decides which counter is raised).
      bool innerPreamble = false;
      for (std::size_t i = 1; i < total; ++i)
      {
        if (start[i] == Preamble)
        {
          innerPreamble = true;
          break;
        }
      }
      if (innerPreamble)
      {
        ++this->Stats.truncated;
      }
      else
      {
        ++this->Stats.badChecksum;
      }
      ++pos;
      continue;
    }
    frame.bid = start[1];
    frame.mid = start[2];
    frame.payload.assign(start + header, start + header + length);
    ++this->Stats.frames;
    pos += total;
    if (this->OnFrame)
    {
      this->OnFrame(frame);
    }
  }
  buf.erase(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(pos));
}

void Parser::finish()
{
  // After drain() the buffer is empty or starts with a preamble whose frame
  // is incomplete. That frame is truncated; bytes behind its preamble may
  // still hold whole frames, so rescan them. Later incomplete tails count as
  // truncated only when a valid frame separated them from the first one.
  bool countNext = true;
  while (!this->Pending.empty())
  {
    if (this->Pending.front() == Preamble)
    {
      if (countNext)
      {
        ++this->Stats.truncated;
      }
      else
      {
        ++this->Stats.bytesSkipped;
      }
    }
    else
    {
      ++this->Stats.bytesSkipped;
    }
    this->Pending.erase(this->Pending.begin());
    const std::uint64_t before = this->Stats.frames;
    this->drain();
    countNext = this->Stats.frames != before;
  }
  std::vector<std::uint8_t>().swap(this->Pending);
}

bool decodeMTData2(
  const std::vector<std::uint8_t>& payload, MTData2& out, ParserStats& stats, std::string* error)
{
  out = MTData2();
  const std::size_t n = payload.size();
  std::size_t pos = 0;
  auto fail = [&](const std::string& why)
  {
    ++stats.malformedData;
    if (error)
    {
      *error = "MTData2: " + why;
    }
    return false;
  };
  while (pos < n)
  {
    if (n - pos < 3)
    {
      return fail(std::to_string(n - pos) + " stray byte(s) at " + offsetText(pos) +
        " (an item header needs 3)");
    }
    const std::uint16_t id = be16(&payload[pos]);
    const std::size_t size = payload[pos + 2];
    const std::size_t dataAt = pos + 3;
    if (size > n - dataAt)
    {
      char idText[8];
      std::snprintf(idText, sizeof(idText), "0x%04X", id);
      return fail("item " + std::string(idText) + " at " + offsetText(pos) + " declares " +
        std::to_string(size) + " bytes but only " + std::to_string(n - dataAt) + " remain");
    }
    const std::uint8_t* data = payload.data() + dataAt;
    const std::uint16_t type = static_cast<std::uint16_t>(id & did::TypeMask);
    const Precision precision = static_cast<Precision>(id & 0x3);
    const unsigned coordinates = (id >> 2) & 0x3; // 0 ENU, 1 NED, 2 NWU
    auto wrongSize = [&](std::size_t expected)
    {
      char idText[8];
      std::snprintf(idText, sizeof(idText), "0x%04X", id);
      return fail("item " + std::string(idText) + " at " + offsetText(pos) + " has " +
        std::to_string(size) + " bytes, expected " + std::to_string(expected));
    };
    bool known = true;
    if (id == did::PacketCounter)
    {
      if (size != 2)
      {
        return wrongSize(2);
      }
      out.hasPacketCounter = true;
      out.packetCounter = be16(data);
    }
    else if (id == did::SampleTimeFine)
    {
      if (size != 4)
      {
        return wrongSize(4);
      }
      out.hasSampleTimeFine = true;
      out.sampleTimeFine = be32(data);
    }
    else if (type == did::Quaternion && coordinates != 3)
    {
      const std::size_t vs = valueSize(precision);
      if (size != 4 * vs)
      {
        return wrongSize(4 * vs);
      }
      std::array<double, 4> q;
      for (int k = 0; k < 4; ++k)
      {
        q[k] = readValue(data + k * vs, precision);
      }
      // Rotate the earth frame to ENU: q_ENU = q_(frame->ENU) * q_(sensor->frame).
      if (coordinates == 1)
      {
        // NED -> ENU: E = y_NED, N = x_NED, U = -z_NED, a half turn about (1,1,0)/sqrt 2.
        const double h = std::sqrt(0.5);
        q = multiply({ { 0.0, h, h, 0.0 } }, q);
      }
      else if (coordinates == 2)
      {
        // NWU -> ENU: E = -y_NWU, N = x_NWU, U = z_NWU, a quarter turn about +z.
        const double h = std::sqrt(0.5);
        q = multiply({ { h, 0.0, 0.0, h } }, q);
      }
      // Keep the scalar part non-negative (the same rotation), as the
      // devices do, so the ENU output is continuous with an ENU device.
      if (q[0] < 0)
      {
        for (double& v : q)
        {
          v = -v;
        }
      }
      out.hasQuaternion = true;
      out.quaternion = q;
    }
    else if ((type == did::Acceleration || type == did::RateOfTurn || type == did::MagneticField) &&
      coordinates == 0)
    {
      const std::size_t vs = valueSize(precision);
      if (size != 3 * vs)
      {
        return wrongSize(3 * vs);
      }
      std::array<double, 3> v;
      for (int k = 0; k < 3; ++k)
      {
        v[k] = readValue(data + k * vs, precision);
      }
      if (type == did::Acceleration)
      {
        out.hasAcceleration = true;
        out.acceleration = v;
      }
      else if (type == did::RateOfTurn)
      {
        out.hasRateOfTurn = true;
        out.rateOfTurn = v;
      }
      else
      {
        out.hasMagneticField = true;
        out.magneticField = v;
      }
    }
    else
    {
      known = false;
    }
    if (!known)
    {
      ++stats.unknownDataId;
    }
    pos = dataAt + size;
  }
  return true;
}

std::vector<std::uint8_t> encodeMTData2(const MTData2& data, Precision precision)
{
  std::vector<std::uint8_t> out;
  const std::uint16_t format = static_cast<std::uint16_t>(precision);
  const std::size_t vs = valueSize(precision);
  auto item = [&](std::uint16_t id, const double* values, int count)
  {
    put16(out, static_cast<std::uint16_t>(id | format));
    out.push_back(static_cast<std::uint8_t>(vs * static_cast<std::size_t>(count)));
    for (int k = 0; k < count; ++k)
    {
      writeValue(out, values[k], precision);
    }
  };
  if (data.hasPacketCounter)
  {
    put16(out, did::PacketCounter);
    out.push_back(2);
    put16(out, data.packetCounter);
  }
  if (data.hasSampleTimeFine)
  {
    put16(out, did::SampleTimeFine);
    out.push_back(4);
    put32(out, data.sampleTimeFine);
  }
  if (data.hasQuaternion)
  {
    item(did::Quaternion, data.quaternion.data(), 4);
  }
  if (data.hasAcceleration)
  {
    item(did::Acceleration, data.acceleration.data(), 3);
  }
  if (data.hasRateOfTurn)
  {
    item(did::RateOfTurn, data.rateOfTurn.data(), 3);
  }
  if (data.hasMagneticField)
  {
    item(did::MagneticField, data.magneticField.data(), 3);
  }
  return out;
}

std::vector<std::uint8_t> encodeOutputConfiguration(
  const std::vector<std::pair<std::uint16_t, std::uint16_t>>& items)
{
  std::vector<std::uint8_t> out;
  out.reserve(items.size() * 4);
  for (const auto& item : items)
  {
    put16(out, item.first);
    put16(out, item.second);
  }
  return out;
}

bool decodeOutputConfiguration(const std::vector<std::uint8_t>& payload,
  std::vector<std::pair<std::uint16_t, std::uint16_t>>& items)
{
  items.clear();
  if (payload.size() % 4 != 0)
  {
    return false;
  }
  for (std::size_t i = 0; i < payload.size(); i += 4)
  {
    items.emplace_back(be16(&payload[i]), be16(&payload[i + 2]));
  }
  return true;
}

std::string midName(std::uint8_t m)
{
  switch (m)
  {
    case mid::ReqDID:
      return "ReqDID";
    case mid::DeviceID:
      return "DeviceID";
    case mid::GoToMeasurement:
      return "GoToMeasurement";
    case mid::GoToMeasurementAck:
      return "GoToMeasurementAck";
    case mid::ReqProductCode:
      return "ReqProductCode";
    case mid::ProductCode:
      return "ProductCode";
    case mid::GoToConfig:
      return "GoToConfig";
    case mid::GoToConfigAck:
      return "GoToConfigAck";
    case mid::MTData2:
      return "MTData2";
    case mid::WakeUp:
      return "WakeUp";
    case mid::WakeUpAck:
      return "WakeUpAck";
    case mid::Reset:
      return "Reset";
    case mid::ResetAck:
      return "ResetAck";
    case mid::Error:
      return "Error";
    case mid::SetOutputConfiguration:
      return "SetOutputConfiguration";
    case mid::OutputConfigurationAck:
      return "OutputConfigurationAck";
    default:
      break;
  }
  char text[8];
  std::snprintf(text, sizeof(text), "0x%02X", static_cast<unsigned>(m));
  return text;
}

} // namespace xbus
} // namespace imu
