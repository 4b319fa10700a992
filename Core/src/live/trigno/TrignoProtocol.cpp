// SPDX-License-Identifier: BSD-3-Clause
// The Trigno protocol without sockets (imu/live/trigno/TrignoProtocol.h),
// written by hand: no packaged library speaks the Trigno SDK protocol.
#include "imu/live/trigno/TrignoProtocol.h"

#include "imu/base/EntryList.h"
#include "imu/base/Text.h"
#include "imu/base/TrackedPoints.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <locale>
#include <stdexcept>
#include <sstream>

namespace imu
{
namespace live
{

namespace
{

const char* const Terminator = TrignoTerminator;
constexpr std::size_t MaxReplyBytes = TrignoMaxReplyBytes;
constexpr std::size_t EmgFrameBytes = TrignoEmgFrameBytes;

/// The reply as it can be shown to a user: printable ASCII, others as \xNN,
/// at most 80 characters.
std::string printable(const std::string& s)
{
  return imu::text::printableAscii(s, 80);
}

bool isPrintable(const std::string& s)
{
  return std::all_of(s.begin(), s.end(),
    [](char c)
    { return static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7F; });
}

/// Parses a whole string as a finite double (C locale digits only).
bool parseNumber(const std::string& s, double& value)
{
  if (s.empty() || s.size() > 40 || s.find_first_not_of("0123456789.+-eE") != std::string::npos)
  {
    return false;
  }
  std::istringstream in(s);
  in.imbue(std::locale::classic());
  in >> value;
  return !in.fail() && in.eof() && std::isfinite(value);
}

float decodeFloatImpl(const std::uint8_t* p, bool bigEndian)
{
  std::uint32_t u = 0;
  if (bigEndian)
  {
    u = (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
      std::uint32_t(p[3]);
  }
  else
  {
    u = (std::uint32_t(p[3]) << 24) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[1]) << 8) |
      std::uint32_t(p[0]);
  }
  float f;
  std::memcpy(&f, &u, sizeof(f));
  return f;
}

} // namespace

float decodeTrignoFloat(const std::uint8_t* p, bool bigEndian)
{
  return decodeFloatImpl(p, bigEndian);
}

void appendTrignoFloat(float f, bool bigEndian, std::string& out)
{
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof(u));
  char b[4];
  for (int i = 0; i < 4; ++i)
  {
    const int shift = bigEndian ? 8 * (3 - i) : 8 * i;
    b[i] = static_cast<char>((u >> shift) & 0xFF);
  }
  out.append(b, 4);
}

// ---------------------------------------------------------------------------
// Mapping

std::vector<std::pair<int, std::string>> parseTrignoMapping(const std::string& mapping)
{
  // The project's one key=value grammar (imu/base/EntryList.h); what a key
  // and a point may be is Trigno's.
  std::vector<std::pair<int, std::string>> out;
  for (const auto& e : imu::text::parseEntries(mapping))
  {
    if (!e.assignment)
    {
      throw DriverError("Delsys Trigno: mapping entry '" + printable(e.text) + "' is not id=point");
    }
    std::string key = e.key;
    const std::string& point = e.value;
    if (key.rfind("trigno", 0) == 0)
    {
      key = key.substr(6);
    }
    int slot = 0;
    const bool digits =
      !key.empty() && key.size() <= 2 && key.find_first_not_of("0123456789") == std::string::npos;
    if (digits)
    {
      slot = std::atoi(key.c_str());
    }
    if (!digits || slot < 1 || slot > TrignoSlots)
    {
      throw DriverError("Delsys Trigno: mapping entry '" + printable(e.text) +
        "' does not name a sensor (trigno1..trigno16 or 1..16)");
    }
    if (point.empty() || !isPrintable(point) || point.find_first_of(" \t,;=") != std::string::npos)
    {
      throw DriverError(
        "Delsys Trigno: mapping entry '" + printable(e.text) + "' has no valid point name");
    }
    for (const auto& p : out)
    {
      if (p.first == slot)
      {
        throw DriverError("Delsys Trigno: mapping names sensor " + std::to_string(slot) + " twice");
      }
    }
    out.emplace_back(slot, point);
  }
  return out;
}

// ---------------------------------------------------------------------------
// The protocol without sockets

std::string trimTrignoReply(const std::string& s)
{
  const char* ws = " \t\r\n";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string::npos)
  {
    return std::string();
  }
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

bool takeTrignoReply(
  std::string& buffer, std::string& reply, const std::string& what, const std::string& where)
{
  const std::size_t terminator = std::strlen(Terminator);
  const auto end = buffer.find(Terminator);
  // A terminator starting within the first MaxReplyBytes + 1 bytes ends an
  // acceptable reply; without one there, no acceptable reply can follow.
  const bool tooLong =
    end == std::string::npos ? buffer.size() >= MaxReplyBytes + terminator : end > MaxReplyBytes;
  if (tooLong)
  {
    throw DriverError("Delsys Trigno at " + where + ": the answer to " + what + " exceeds " +
      std::to_string(MaxReplyBytes) + " bytes without a terminator");
  }
  if (end == std::string::npos)
  {
    return false;
  }
  reply = buffer.substr(0, end);
  buffer.erase(0, end + terminator);
  return true;
}

TrignoSetup negotiateTrigno(const std::string& greeting, const std::vector<int>& slots,
  const std::function<std::string(const std::string&)>& ask,
  const std::function<void(const TrignoSetup&)>& beforeStart, const std::string& where)
{
  if (greeting.rfind(TrignoGreetingPrefix, 0) != 0)
  {
    throw DriverError("Delsys Trigno at " + where + ": unexpected greeting '" +
      printable(greeting) + "' (is this a Trigno Control Utility?)");
  }
  auto bad = [&](const std::string& command, const std::string& reply, const std::string& expected)
  {
    return DriverError("Delsys Trigno at " + where + ": " + command + " answered '" +
      printable(reply) + "' (expected " + expected + ")");
  };
  auto yesNo = [&](const std::string& command)
  {
    const std::string r = ask(command);
    if (r == "YES")
    {
      return true;
    }
    if (r == "NO")
    {
      return false;
    }
    throw bad(command, r, "YES or NO");
  };

  TrignoSetup setup;
  if (slots.empty())
  {
    for (int n = 1; n <= TrignoSlots; ++n)
    {
      if (yesNo("SENSOR " + std::to_string(n) + " PAIRED?"))
      {
        setup.slots.push_back(n);
      }
    }
    if (setup.slots.empty())
    {
      throw DriverError("Delsys Trigno at " + where + ": no sensor is paired");
    }
  }
  else
  {
    setup.slots = slots;
    for (int n : slots)
    {
      if (!yesNo("SENSOR " + std::to_string(n) + " PAIRED?"))
      {
        throw DriverError(
          "Delsys Trigno at " + where + ": sensor " + std::to_string(n) + " is not paired");
      }
    }
  }
  for (int n : setup.slots)
  {
    const std::string command = "SENSOR " + std::to_string(n) + " TYPE?";
    const std::string r = ask(command);
    if (r.empty() || r.size() > 8 ||
      r.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789") !=
        std::string::npos)
    {
      throw bad(command, r, "a sensor type letter");
    }
    setup.types.push_back(r);
  }
  // Pin the byte order and the legacy layout of the auxiliary port.
  {
    const std::string r = ask("ENDIAN LITTLE");
    if (r.find("OK") == std::string::npos)
    {
      throw bad("ENDIAN LITTLE", r, "OK");
    }
  }
  for (const char* command : { "BACKWARDS COMPATIBILITY ON", "UPSAMPLE OFF" })
  {
    const std::string r = ask(command);
    if (r.find("INVALID") != std::string::npos)
    {
      setup.notes.push_back(
        std::string("the server does not know '") + command + "' (a legacy server)");
    }
    else if (r.find("OK") == std::string::npos)
    {
      throw bad(command, r, "OK");
    }
  }
  // The legacy frame: 13.5 ms holding 2 auxiliary samples (148.148 Hz),
  // assumed when the server does not know the queries (older versions).
  double interval = 0.0135, perFrame = 2;
  {
    const std::string r = ask("FRAME INTERVAL?");
    if (r.find("INVALID") != std::string::npos)
    {
      setup.notes.push_back(
        "the server does not know 'FRAME INTERVAL?': the legacy 13.5 ms frame is assumed");
    }
    else if (!parseNumber(r, interval) || !(interval > 0.0) || interval > 10.0)
    {
      throw bad("FRAME INTERVAL?", r, "a frame interval in seconds");
    }
  }
  {
    const std::string r = ask("MAX SAMPLES AUX?");
    if (r.find("INVALID") != std::string::npos)
    {
      setup.notes.push_back(
        "the server does not know 'MAX SAMPLES AUX?': the legacy 2 samples per frame are assumed");
    }
    else if (!parseNumber(r, perFrame) || perFrame < 1 || perFrame > 1000 ||
      perFrame != std::floor(perFrame))
    {
      throw bad("MAX SAMPLES AUX?", r, "a number of samples per frame");
    }
  }
  setup.rate = perFrame / interval;
  if (!(setup.rate >= 1.0 && setup.rate <= 10000.0))
  {
    throw DriverError("Delsys Trigno at " + where + ": auxiliary rate " +
      std::to_string(setup.rate) + " Hz (MAX SAMPLES AUX / FRAME INTERVAL) is outside 1..10000 Hz");
  }
  if (beforeStart)
  {
    beforeStart(setup);
  }
  {
    const std::string r = ask("START");
    if (r.find("OK") == std::string::npos)
    {
      throw bad("START", r, "OK; is another program the master of the server?");
    }
  }
  return setup;
}

std::vector<DeviceInfo> trignoDevices(const TrignoSetup& setup, const std::string& mapping)
{
  const std::vector<std::pair<int, std::string>> entries = parseTrignoMapping(mapping);
  std::vector<DeviceInfo> devices;
  const auto& thesis = trackedPointNames();
  for (std::size_t i = 0; i < setup.slots.size(); ++i)
  {
    DeviceInfo d;
    d.id = "trigno" + std::to_string(setup.slots[i]);
    d.product =
      "Trigno sensor type " + (i < setup.types.size() ? setup.types[i] : std::string("?"));
    d.point = i < thesis.size() ? thesis[i] : d.id;
    for (const auto& m : entries)
    {
      if (m.first == setup.slots[i])
      {
        d.point = m.second;
      }
    }
    devices.push_back(d);
  }
  return devices;
}

TrignoAuxDecoder::TrignoAuxDecoder(std::vector<int> slots, double rate, TrignoAuxLayout layout)
  : Slots(std::move(slots))
  , Rate(rate)
  , Layout(layout)
  , FrameBytes(trignoAuxFrameBytes(layout))
{
  for (int n : this->Slots)
  {
    if (n < 1 || n > TrignoSlots)
    {
      throw std::invalid_argument(
        "TrignoAuxDecoder: slot " + std::to_string(n) + " is outside 1..16");
    }
  }
  if (!(rate > 0.0) || !std::isfinite(rate))
  {
    throw std::invalid_argument("TrignoAuxDecoder: the rate must be positive and finite");
  }
  this->Pending.reserve(this->FrameBytes);
}

TrignoAuxDecoder::Counts TrignoAuxDecoder::feed(const std::uint8_t* data, std::size_t n, double now,
  const std::function<void(const Sample&)>& onSample)
{
  Counts counts;
  std::size_t pos = 0;
  while (pos < n)
  {
    // Complete the pending frame, or decode whole frames in place.
    const std::uint8_t* frame = nullptr;
    if (!this->Pending.empty() || n - pos < this->FrameBytes)
    {
      const std::size_t take = std::min(this->FrameBytes - this->Pending.size(), n - pos);
      this->Pending.insert(this->Pending.end(), data + pos, data + pos + take);
      pos += take;
      if (this->Pending.size() < this->FrameBytes)
      {
        break;
      }
      frame = this->Pending.data();
    }
    else
    {
      frame = data + pos;
      pos += this->FrameBytes;
    }
    if (this->Rejoined)
    {
      // Frames the elapsed time accounts for were lost while away: skip
      // their numbers so they are missing cells, not invented.
      this->Rejoined = false;
      const double expected = (now - this->LastFrameHostTime) * this->Rate;
      const double skip = std::floor(expected + 0.5) - 1.0;
      if (skip > 0 && skip < 1e12)
      {
        const auto s = static_cast<std::uint64_t>(skip);
        this->NextFrame += s;
        counts.counterGaps += s * this->Slots.size();
      }
    }
    const std::uint64_t number = this->NextFrame++;
    this->LastFrameHostTime = now;
    ++counts.frames;
    // Copy the frame first: onSample may throw, and Pending is reused.
    std::array<std::uint8_t, trignoAuxFrameBytes(TrignoAuxLayout::IMU)> bytes;
    std::memcpy(bytes.data(), frame, this->FrameBytes);
    this->Pending.clear();
    for (std::size_t d = 0; d < this->Slots.size(); ++d)
    {
      const std::size_t perSensor =
        4u * static_cast<std::size_t>(trignoAuxFloatsPerSensor(this->Layout));
      const std::uint8_t* v =
        bytes.data() + perSensor * static_cast<std::size_t>(this->Slots[d] - 1);
      Sample s;
      s.device = static_cast<int>(d);
      s.hostTime = now;
      s.hasCounter = true;
      s.counter = static_cast<std::uint32_t>(number % TrignoFrameCounterModulo);
      s.counterModulo = TrignoFrameCounterModulo;
      s.hasAcc = true;
      bool ok = true;
      for (int j = 0; j < 3; ++j)
      {
        const double g = decodeFloatImpl(v + 4 * j, false);
        ok = ok && std::isfinite(g) && std::fabs(g) <= TrignoMaxAccG;
        s.acc[static_cast<std::size_t>(j)] = g * TrignoStandardGravity;
      }
      if (this->Layout == TrignoAuxLayout::IMU)
      {
        s.hasGyr = s.hasMag = true;
        for (int j = 0; j < 3; ++j)
        {
          const double w = decodeFloatImpl(v + 12 + 4 * j, false);
          const double m = decodeFloatImpl(v + 24 + 4 * j, false);
          ok = ok && std::isfinite(w) && std::fabs(w) <= TrignoMaxGyroDps && std::isfinite(m) &&
            std::fabs(m) <= TrignoMaxMagUT;
          s.gyr[static_cast<std::size_t>(j)] = w * (kPi / 180.0);
          s.mag[static_cast<std::size_t>(j)] = m;
        }
      }
      if (!ok)
      {
        ++counts.packetErrors;
        continue;
      }
      if (onSample)
      {
        onSample(s);
      }
      ++counts.samples;
    }
  }
  return counts;
}

std::size_t TrignoAuxDecoder::dropPartial()
{
  const std::size_t n = this->Pending.size();
  this->Pending.clear();
  return n;
}

void TrignoAuxDecoder::rejoined()
{
  this->Rejoined = this->LastFrameHostTime >= 0.0;
}

} // namespace live
} // namespace imu
