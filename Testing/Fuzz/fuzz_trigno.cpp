// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: what a Delsys Trigno server sends the driver (imu/live/trigno/Trigno.h,
// "The protocol without sockets"): command-port replies, the handshake's
// conversation, and auxiliary-port frames. Input parts (FuzzSupport.h):
//   0 options: byte 0 chunking seed and mode; the following bytes, when
//     present, the slots the driver asks for (each % 17; 0 and repeats are
//     dropped; none: every paired slot)
//   1 the command port's bytes (greeting, then one reply per command)
//   2 the auxiliary port's bytes
//   3 a mapping text (parseTrignoMapping) for the devices
// Checks:
//   - replies: takeTrignoReply gives the same replies, and the same
//     refusal of an overlong one at the same place, whatever the chunking;
//   - handshake: negotiateTrigno fails with DriverError only; when it
//     succeeds, it asked PAIRED? for the slots, TYPE? for each slot streamed,
//     called beforeStart once and then sent START last; the slots are 1..16,
//     unique, the ones asked for when given; the rate is 1..10000 Hz; the
//     devices (trignoDevices) one per slot with the mapped or default point;
//   - frames: TrignoAuxDecoder, in any chunking and with connection losses
//     (dropPartial + rejoined) between chunks, gives per whole frame either a
//     sample or a packet error per slot; every sample's acceleration is the
//     little-endian float32 of the frame times 9.80665 (checked against this
//     file's own decoding), finite and within 64 g; frame numbers increase by
//     one, or by the gap counted after a rejoin.
// Mutations: replies edited as replies (the protocol's words, numbers at the
// edges, missing or split terminators), frames as float32 values at the
// edges, cut frames.
#include "FuzzTarget.h"

#include "imu/live/trigno/Trigno.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;
namespace lv = imu::live;

const char* const Where = "fuzz:50040";

struct Replies
{
  std::vector<std::string> replies;
  bool overlong = false; ///< refused an overlong reply after `replies`
  std::string rest;      ///< bytes left without a terminator
};

/// Splits a command-port stream into replies, fed in chunks.
Replies splitReplies(const std::string& stream, int mode, Rng& rng)
{
  Replies r;
  std::string buffer;
  std::size_t pos = 0;
  try
  {
    while (pos < stream.size())
    {
      std::size_t n = stream.size() - pos;
      if (mode == 1)
      {
        n = 1;
      }
      else if (mode == 2)
      {
        n = 1 + rng.below(9);
      }
      n = std::min(n, stream.size() - pos);
      buffer.append(stream, pos, n);
      pos += n;
      std::string reply;
      while (lv::takeTrignoReply(buffer, reply, "a command", Where))
      {
        r.replies.push_back(reply);
      }
    }
  }
  catch (const lv::DriverError& e)
  {
    IMU_FUZZ_CHECK(
      std::string(e.what()).find(Where) != std::string::npos, "the error does not name the server");
    r.overlong = true;
    return r;
  }
  r.rest = buffer;
  return r;
}

float floatLE(const std::uint8_t* p)
{
  const std::uint32_t u = std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) |
    (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
  float f;
  std::memcpy(&f, &u, sizeof(f));
  return f;
}

void handshake(const std::vector<int>& wanted, const Replies& replies, const std::string& mapping,
  lv::TrignoSetup& setup, bool& ok)
{
  ok = false;
  if (replies.replies.empty())
  {
    return;
  }
  std::size_t next = 1;
  std::vector<std::string> asked;
  int beforeStartCalls = 0;
  std::size_t askedBeforeStart = 0;
  auto ask = [&](const std::string& command)
  {
    asked.push_back(command);
    if (next >= replies.replies.size())
    {
      throw lv::DriverError("Delsys Trigno at fuzz: the server closed the connection");
    }
    return lv::trimTrignoReply(replies.replies[next++]);
  };
  auto beforeStart = [&](const lv::TrignoSetup&)
  {
    ++beforeStartCalls;
    askedBeforeStart = asked.size();
  };
  try
  {
    setup =
      lv::negotiateTrigno(lv::trimTrignoReply(replies.replies[0]), wanted, ask, beforeStart, Where);
  }
  catch (const lv::DriverError& e)
  {
    note(std::string("handshake: ") + e.what());
    IMU_FUZZ_CHECK(beforeStartCalls <= 1, "beforeStart called twice");
    return;
  }
  catch (const std::exception& e)
  {
    fail(std::string("negotiateTrigno threw an exception that is not DriverError: ") + e.what());
  }
  ok = true;
  note("handshake: " + std::to_string(setup.slots.size()) + " slots at " +
    std::to_string(setup.rate) + " Hz");
  IMU_FUZZ_CHECK(beforeStartCalls == 1, "beforeStart was not called exactly once");
  IMU_FUZZ_CHECK(!asked.empty() && asked.back() == "START" && askedBeforeStart + 1 == asked.size(),
    "START was not the last command, right after beforeStart");
  IMU_FUZZ_CHECK(!setup.slots.empty(), "a setup without slots");
  IMU_FUZZ_CHECK(wanted.empty() || setup.slots == wanted, "the slots differ from those asked for");
  std::vector<bool> seen(lv::TrignoSlots + 1, false);
  for (int s : setup.slots)
  {
    IMU_FUZZ_CHECK(s >= 1 && s <= lv::TrignoSlots && !seen[static_cast<std::size_t>(s)],
      "slot " + std::to_string(s) + " is outside 1..16 or repeated");
    seen[static_cast<std::size_t>(s)] = true;
    const std::string type = "SENSOR " + std::to_string(s) + " TYPE?";
    IMU_FUZZ_CHECK(
      std::find(asked.begin(), asked.end(), type) != asked.end(), "no " + type + " asked");
  }
  IMU_FUZZ_CHECK(setup.types.size() == setup.slots.size(), "one type per slot expected");
  IMU_FUZZ_CHECK(setup.rate >= 1.0 && setup.rate <= 10000.0, "rate " + std::to_string(setup.rate));
  try
  {
    const std::vector<lv::DeviceInfo> devices = lv::trignoDevices(setup, mapping);
    IMU_FUZZ_CHECK(devices.size() == setup.slots.size(), "one device per slot expected");
    const auto entries = lv::parseTrignoMapping(mapping);
    for (std::size_t i = 0; i < devices.size(); ++i)
    {
      IMU_FUZZ_CHECK(
        devices[i].id == "trigno" + std::to_string(setup.slots[i]), "device id " + devices[i].id);
      IMU_FUZZ_CHECK(!devices[i].point.empty(), "a device without a point");
      for (const auto& e : entries)
      {
        IMU_FUZZ_CHECK(e.first != setup.slots[i] || devices[i].point == e.second,
          "the mapping of slot " + std::to_string(e.first) + " was not applied");
      }
    }
  }
  catch (const lv::DriverError&)
  {
  }
}

void frames(const std::vector<int>& slots, double rate, const std::string& aux, int mode,
  lv::TrignoAuxLayout layout, Rng& rng)
{
  lv::TrignoAuxDecoder decoder(slots, rate, layout);
  const std::size_t frameBytes = lv::trignoAuxFrameBytes(layout);
  const std::size_t sensorBytes =
    4u * static_cast<std::size_t>(lv::trignoAuxFloatsPerSensor(layout));
  const bool imu = layout == lv::TrignoAuxLayout::IMU;
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(aux.data());
  std::size_t pos = 0;
  double now = 1000.0;
  // This file's own bookkeeping: the bytes of the frame being assembled, the
  // number the next frame must get, the arrival of the last frame, and
  // whether a rejoin happened since.
  std::string frame;
  std::uint64_t nextNumber = 0;
  double lastFrameTime = -1.0;
  bool rejoinPending = false;
  while (pos < aux.size())
  {
    std::size_t n = aux.size() - pos;
    if (mode == 1)
    {
      n = 1 + rng.below(frameBytes * 2);
    }
    else if (mode == 2)
    {
      n = rng.oneIn(2) ? frameBytes : 1 + rng.below(64);
    }
    n = std::min(n, aux.size() - pos);
    std::vector<std::string> complete;
    for (std::size_t i = 0; i < n; ++i)
    {
      frame += static_cast<char>(bytes[pos + i]);
      if (frame.size() == frameBytes)
      {
        complete.push_back(frame);
        frame.clear();
      }
    }
    std::vector<lv::Sample> got;
    const lv::TrignoAuxDecoder::Counts c =
      decoder.feed(bytes + pos, n, now, [&](const lv::Sample& s) { got.push_back(s); });
    pos += n;
    IMU_FUZZ_CHECK(c.frames == complete.size(),
      "decoded " + std::to_string(c.frames) + " frames, expected " +
        std::to_string(complete.size()));
    IMU_FUZZ_CHECK(c.samples == got.size(), "samples counted differ from samples delivered");
    IMU_FUZZ_CHECK(c.samples + c.packetErrors == c.frames * slots.size(),
      "per frame and slot: neither a sample nor a packet error");
    IMU_FUZZ_CHECK(decoder.pendingBytes() == frame.size(),
      "pending bytes " + std::to_string(decoder.pendingBytes()) + ", expected " +
        std::to_string(frame.size()));
    IMU_FUZZ_CHECK(c.counterGaps % slots.size() == 0, "a gap that is not whole frames");
    const std::uint64_t skip = c.counterGaps / slots.size();
    if (!complete.empty())
    {
      if (skip > 0)
      {
        IMU_FUZZ_CHECK(rejoinPending, "a gap counted without a rejoin");
        const double accounted = (now - lastFrameTime) * rate;
        IMU_FUZZ_CHECK(
          static_cast<double>(skip) <= accounted && static_cast<double>(skip) >= accounted - 1.5,
          "a gap of " + std::to_string(skip) + " frames where the time accounts for " +
            std::to_string(accounted));
      }
      nextNumber += skip;
      rejoinPending = false;
      lastFrameTime = now;
    }
    else
    {
      IMU_FUZZ_CHECK(skip == 0, "a gap counted without a frame");
    }
    // Compare each sample with this file's decoding of its frame.
    std::size_t sampleIndex = 0;
    for (const auto& f : complete)
    {
      const std::uint64_t number = nextNumber++;
      for (std::size_t d = 0; d < slots.size(); ++d)
      {
        const auto* v = reinterpret_cast<const std::uint8_t*>(f.data()) +
          sensorBytes * static_cast<std::size_t>(slots[d] - 1);
        bool plausible = true;
        double expected[3], rate3[3] = { 0, 0, 0 }, field[3] = { 0, 0, 0 };
        for (int j = 0; j < 3; ++j)
        {
          const double g = floatLE(v + 4 * j);
          plausible = plausible && std::isfinite(g) && std::fabs(g) <= lv::TrignoMaxAccG;
          expected[j] = g * lv::TrignoStandardGravity;
          if (imu)
          {
            const double w = floatLE(v + 12 + 4 * j), m = floatLE(v + 24 + 4 * j);
            plausible = plausible && std::isfinite(w) && std::fabs(w) <= lv::TrignoMaxGyroDps &&
              std::isfinite(m) && std::fabs(m) <= lv::TrignoMaxMagUT;
            rate3[j] = w * (imu::kPi / 180.0);
            field[j] = m;
          }
        }
        if (!plausible)
        {
          continue;
        }
        IMU_FUZZ_CHECK(sampleIndex < got.size(), "a plausible sample was not delivered");
        const lv::Sample& s = got[sampleIndex++];
        IMU_FUZZ_CHECK(s.device == static_cast<int>(d),
          "sample of device " + std::to_string(s.device) + ", expected " + std::to_string(d));
        IMU_FUZZ_CHECK(s.hasAcc && s.hasCounter && s.counterModulo == lv::TrignoFrameCounterModulo,
          "sample flags");
        IMU_FUZZ_CHECK(s.counter == number % lv::TrignoFrameCounterModulo,
          "frame number " + std::to_string(s.counter) + ", expected " + std::to_string(number));
        for (int j = 0; j < 3; ++j)
        {
          IMU_FUZZ_CHECK(
            std::memcmp(&s.acc[static_cast<std::size_t>(j)], &expected[j], sizeof(double)) == 0,
            "acceleration differs from the frame's float32 x 9.80665");
        }
        IMU_FUZZ_CHECK(s.hasGyr == imu && s.hasMag == imu, "gyro/mag flags differ from the layout");
        for (int j = 0; j < 3 && imu; ++j)
        {
          IMU_FUZZ_CHECK(
            std::memcmp(&s.gyr[static_cast<std::size_t>(j)], &rate3[j], sizeof(double)) == 0,
            "rate of turn differs from the frame's float32 deg/s in rad/s");
          IMU_FUZZ_CHECK(
            std::memcmp(&s.mag[static_cast<std::size_t>(j)], &field[j], sizeof(double)) == 0,
            "field differs from the frame's float32 uT");
        }
        IMU_FUZZ_CHECK(s.hostTime == now, "sample time differs from the arrival");
      }
    }
    IMU_FUZZ_CHECK(sampleIndex == got.size(), "more samples delivered than plausible values");
    IMU_FUZZ_CHECK(decoder.nextFrame() == nextNumber,
      "next frame " + std::to_string(decoder.nextFrame()) + ", expected " +
        std::to_string(nextNumber));
    // Now and then the connection is lost and comes back later.
    now += rng.oneIn(4) ? static_cast<double>(rng.below(100000)) / rate : 1.0 / rate;
    if (rng.oneIn(6))
    {
      const std::size_t dropped = decoder.dropPartial();
      IMU_FUZZ_CHECK(dropped == frame.size(),
        "dropPartial dropped " + std::to_string(dropped) + " bytes, expected " +
          std::to_string(frame.size()));
      frame.clear();
      decoder.rejoined();
      rejoinPending = lastFrameTime >= 0.0;
      now += static_cast<double>(rng.below(1000)) / 100.0;
    }
  }
}

const std::vector<std::string>& replyWords()
{
  static const std::vector<std::string> v = { "Delsys Trigno System Digital Protocol Version 3.6.0",
    "Delsys Trigno System Digital Protocol Version", "Delsys Trigno", "YES", "NO", "yes", "YES ",
    " NO", "OK", "OK ", "NOT OK", "INVALID COMMAND", "INVALID", "BYE", "D", "A", "ABCDEFGH",
    "ABCDEFGHI", "A B", "0.0135", "13.5", "2", "2.0", "2.5", "0", "1", "1000", "1001", "10", "10.0",
    "10.000001", "0.0001", "0.00001", "1e-300", "5e-324", "1e308", "1e400", "-1", "-0", "nan",
    "inf", "0x10", "1e", "", " ", "\r\n", "\t2\t", "\x80\xFF", "OKINVALID", "INVALID OK" };
  return v;
}

void putFloatLE(std::string& out, float f)
{
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof(u));
  for (int i = 0; i < 4; ++i)
  {
    out += static_cast<char>((u >> (8 * i)) & 0xFF);
  }
}

} // namespace

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  if (rng.oneIn(8))
  {
    return emit(mutateBytes(std::string(reinterpret_cast<const char*>(data), size), maxSize, rng),
      data, maxSize);
  }
  std::vector<std::string> p = splitParts(data, size);
  p.resize(std::max<std::size_t>(p.size(), 3));
  const std::string T = lv::TrignoTerminator;
  switch (rng.below(8))
  {
    case 0: // options
      p[0] = mutateBytes(p[0].empty() ? std::string(1, '\0') : p[0], 20, rng);
      break;
    case 1:
    case 2:
    case 3: // one reply
    {
      std::vector<std::string> replies;
      std::size_t start = 0;
      while (true)
      {
        const std::size_t at = p[1].find(T, start);
        if (at == std::string::npos)
        {
          replies.push_back(p[1].substr(start));
          break;
        }
        replies.push_back(p[1].substr(start, at - start));
        start = at + T.size();
      }
      const std::size_t i = rng.below(replies.size());
      switch (rng.below(6))
      {
        case 0:
        case 1:
          replies[i] = rng.pick(replyWords());
          break;
        case 2:
          replies[i] = rng.pick(edgeNumbers());
          break;
        case 3:
          replies.insert(replies.begin() + static_cast<std::ptrdiff_t>(i), rng.pick(replyWords()));
          break;
        case 4:
          replies.erase(replies.begin() + static_cast<std::ptrdiff_t>(i));
          break;
        default:
          replies[i] = mutateBytes(replies[i], replies[i].size() + 8, rng);
          break;
      }
      std::string s;
      for (std::size_t k = 0; k < replies.size(); ++k)
      {
        s += replies[k] + (k + 1 < replies.size() ? T : std::string());
      }
      if (rng.oneIn(10))
      {
        s += rng.oneIn(2) ? "\r\n\r" : "\r\n";
      }
      p[1] = s;
      break;
    }
    case 4:
    case 5: // a float of a frame at the edges
    {
      if (p[2].size() < lv::TrignoAuxFrameBytes)
      {
        p[2].resize(lv::TrignoAuxFrameBytes, '\0');
      }
      static const float edges[] = { 0.0f, -0.0f, 1.0f, -1.0f, 64.0f, -64.0f, 64.0000076f,
        -64.0000076f, 16.0f, 1e-45f, 3.40282347e38f, INFINITY, -INFINITY, NAN };
      std::string f;
      putFloatLE(f, edges[rng.below(sizeof(edges) / sizeof(edges[0]))]);
      const std::size_t at = 4 * rng.below(p[2].size() / 4);
      p[2].replace(at, 4, f);
      break;
    }
    case 6: // frames added, repeated or cut
      if (rng.oneIn(2) && p[2].size() >= lv::TrignoAuxFrameBytes)
      {
        p[2] += p[2].substr(0, lv::TrignoAuxFrameBytes * (1 + rng.below(4)));
      }
      else if (!p[2].empty())
      {
        p[2].resize(rng.below(p[2].size()));
      }
      else
      {
        p[2].assign(lv::TrignoAuxFrameBytes, '\0');
      }
      break;
    default: // the mapping
      p.resize(4);
      p[3] = rng.pick(std::vector<std::string>{ "", "trigno1=pelvis", "1=a,2=b", "trigno17=x",
        "3=", "=3", "trigno2=sternum;trigno2=x", "16=head\n1=foot_left" });
      break;
  }
  const std::size_t n = emit(joinParts(p), data, maxSize);
  return n ? n
           : emit(mutateBytes(std::string(reinterpret_cast<const char*>(data), size), maxSize, rng),
               data, maxSize);
}

IMU_FUZZ_TARGET(16 * 1024, imu::fuzz::partsCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  std::vector<std::string> p = splitParts(data, size);
  p.resize(std::max<std::size_t>(p.size(), 4));
  const unsigned char option = p[0].empty() ? 0 : static_cast<unsigned char>(p[0][0]);
  const int mode = option % 3;
  std::vector<int> wanted;
  for (std::size_t i = 1; i < p[0].size(); ++i)
  {
    const int s = static_cast<unsigned char>(p[0][i]) % 17;
    if (s >= 1 && std::find(wanted.begin(), wanted.end(), s) == wanted.end())
    {
      wanted.push_back(s);
    }
  }

  Rng rng(option);
  const Replies whole = splitReplies(p[1], 0, rng);
  const Replies chunked = splitReplies(p[1], 1 + mode % 2, rng);
  IMU_FUZZ_CHECK(whole.replies == chunked.replies && whole.overlong == chunked.overlong &&
      whole.rest == chunked.rest,
    "the replies depend on how the bytes were split");

  lv::TrignoSetup setup;
  bool ok = false;
  handshake(wanted, whole, p[3], setup, ok);
  if (!ok)
  {
    setup.slots = wanted.empty() ? std::vector<int>{ 1, 2, 16 } : wanted;
    setup.rate = 148.148148148148;
  }
  // The IM layout (9 floats per sensor) on every other input.
  frames(setup.slots, setup.rate, p[2], mode,
    (option & 8) ? lv::TrignoAuxLayout::IMU : lv::TrignoAuxLayout::Accelerometer, rng);
  return 0;
}
