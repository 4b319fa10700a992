// SPDX-License-Identifier: BSD-3-Clause
// The Delsys Trigno protocol without sockets (imu/live/trigno/Trigno.h): reply framing,
// the handshake's conversation and the auxiliary frame decoder, on bytes the
// test writes itself. The driver end to end is tested in test_Trigno.cpp;
// these pin the byte handling that Testing/Fuzz/fuzz_trigno.cpp fuzzes.
#include "imu/live/trigno/Trigno.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace
{
using imu::live::DriverError;
using imu::live::Sample;
using imu::live::TrignoAuxDecoder;
using imu::live::TrignoSetup;

const std::string T = imu::live::TrignoTerminator;
const char* const Where = "127.0.0.1:50040";

/// A conversation: the replies, in order, to what the handshake asks.
struct Server
{
  std::deque<std::string> replies;
  std::vector<std::string> asked;
  std::string operator()(const std::string& command)
  {
    this->asked.push_back(command);
    if (this->replies.empty())
    {
      throw DriverError("closed");
    }
    std::string r = this->replies.front();
    this->replies.pop_front();
    return r;
  }
};

std::string greeting()
{
  return std::string(imu::live::TrignoGreetingPrefix) + " 3.6.0";
}

/// Replies of a server with `paired` slots to a handshake that asks for every slot.
Server modernServer(const std::vector<int>& paired, const std::string& interval = "0.0135",
  const std::string& perFrame = "2")
{
  Server s;
  for (int n = 1; n <= imu::live::TrignoSlots; ++n)
  {
    s.replies.push_back(std::find(paired.begin(), paired.end(), n) != paired.end() ? "YES" : "NO");
  }
  for (std::size_t i = 0; i < paired.size(); ++i)
  {
    s.replies.push_back("D");
  }
  for (const char* r : { "OK", "OK", "OK" })
  {
    s.replies.push_back(r);
  }
  s.replies.push_back(interval);
  s.replies.push_back(perFrame);
  s.replies.push_back("OK");
  return s;
}

void putFloat(std::vector<std::uint8_t>& out, float f)
{
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof(u));
  for (int i = 0; i < 4; ++i)
  {
    out.push_back(static_cast<std::uint8_t>((u >> (8 * i)) & 0xFF));
  }
}

/// Frame k: slot s's x = k + s / 32 (exact in float), y = -s, z = 1 (all in g).
std::vector<std::uint8_t> frames(std::size_t first, std::size_t count)
{
  std::vector<std::uint8_t> out;
  for (std::size_t k = first; k < first + count; ++k)
  {
    for (int s = 1; s <= imu::live::TrignoSlots; ++s)
    {
      putFloat(out, static_cast<float>(k % 32) + static_cast<float>(s) / 32.0f);
      putFloat(out, -static_cast<float>(s));
      putFloat(out, 1.0f);
    }
  }
  return out;
}

} // namespace

TEST(TrignoProtocol, RepliesAreTheSameInAnyChunking)
{
  const std::string stream =
    "Delsys Trigno System Digital Protocol Version 3.6.0 " + T + "YES" + T + T + " OK \t" + T;
  std::vector<std::string> whole;
  {
    std::string buffer = stream, reply;
    while (imu::live::takeTrignoReply(buffer, reply, "x", Where))
    {
      whole.push_back(reply);
    }
    EXPECT_TRUE(buffer.empty());
  }
  ASSERT_EQ(whole.size(), 4u);
  EXPECT_EQ(whole[2], "");
  EXPECT_EQ(imu::live::trimTrignoReply(whole[3]), "OK");
  std::vector<std::string> bytewise;
  std::string buffer, reply;
  for (char c : stream)
  {
    buffer.push_back(c);
    while (imu::live::takeTrignoReply(buffer, reply, "x", Where))
    {
      bytewise.push_back(reply);
    }
  }
  EXPECT_EQ(bytewise, whole);
}

TEST(TrignoProtocol, AnOverlongReplyIsRefusedWhateverTheChunking)
{
  const std::size_t max = imu::live::TrignoMaxReplyBytes;
  // The longest reply accepted, whole and byte by byte.
  {
    std::string buffer = std::string(max, 'a') + T, reply;
    EXPECT_TRUE(imu::live::takeTrignoReply(buffer, reply, "x", Where));
    EXPECT_EQ(reply.size(), max);
  }
  // One byte more: refused when it arrives with its terminator in one piece
  // (it used to be accepted then, and refused only when split) ...
  {
    std::string buffer = std::string(max + 1, 'a') + T, reply;
    EXPECT_THROW(imu::live::takeTrignoReply(buffer, reply, "FRAME INTERVAL?", Where), DriverError);
  }
  // ... and as soon as no acceptable reply can follow, without waiting for more.
  {
    std::string buffer(max + 3, 'a'), reply;
    EXPECT_FALSE(
      imu::live::takeTrignoReply(buffer, reply, "x", Where)); // "\r\n\r\n" could still start at max
    buffer.push_back('a');
    try
    {
      imu::live::takeTrignoReply(buffer, reply, "FRAME INTERVAL?", Where);
      ADD_FAILURE() << "no error";
    }
    catch (const DriverError& e)
    {
      EXPECT_NE(std::string(e.what()).find("FRAME INTERVAL?"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(Where), std::string::npos) << e.what();
    }
  }
}

TEST(TrignoProtocol, HandshakeFindsThePairedSlotsAndTheRate)
{
  Server s = modernServer({ 2, 5, 16 });
  int before = 0;
  const TrignoSetup setup = imu::live::negotiateTrigno(
    greeting(), {}, std::ref(s),
    [&](const TrignoSetup& t)
    {
      ++before;
      EXPECT_EQ(t.slots, (std::vector<int>{ 2, 5, 16 }));
      EXPECT_NE(s.asked.back(), "START");
    },
    Where);
  EXPECT_EQ(before, 1);
  EXPECT_EQ(setup.slots, (std::vector<int>{ 2, 5, 16 }));
  EXPECT_EQ(setup.types, (std::vector<std::string>{ "D", "D", "D" }));
  EXPECT_DOUBLE_EQ(setup.rate, 2.0 / 0.0135);
  EXPECT_TRUE(setup.notes.empty());
  ASSERT_FALSE(s.asked.empty());
  EXPECT_EQ(s.asked.front(), "SENSOR 1 PAIRED?");
  EXPECT_EQ(s.asked.back(), "START");
  EXPECT_TRUE(s.replies.empty());

  const auto devices = imu::live::trignoDevices(setup, "trigno5=pelvis");
  ASSERT_EQ(devices.size(), 3u);
  EXPECT_EQ(devices[0].id, "trigno2");
  EXPECT_EQ(devices[1].point, "pelvis");
  EXPECT_EQ(devices[2].product, "Trigno sensor type D");
}

TEST(TrignoProtocol, HandshakeRefusesAnswersThatDoNotFit)
{
  auto refused = [](Server s, const std::string& fragment, const std::vector<int>& slots = {})
  {
    try
    {
      imu::live::negotiateTrigno(greeting(), slots, std::ref(s), {}, Where);
      ADD_FAILURE() << "no error (expected one naming " << fragment << ")";
    }
    catch (const DriverError& e)
    {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  {
    Server s;
    EXPECT_THROW(imu::live::negotiateTrigno("Welcome", {}, std::ref(s), {}, Where), DriverError);
    EXPECT_TRUE(s.asked.empty());
  }
  refused(modernServer({}), "no sensor is paired");
  refused(modernServer({ 1 }, "0"), "FRAME INTERVAL?");
  refused(modernServer({ 1 }, "1e400"), "FRAME INTERVAL?");
  refused(modernServer({ 1 }, "nan"), "FRAME INTERVAL?");
  refused(modernServer({ 1 }, "0.0135", "2.5"), "MAX SAMPLES AUX?");
  refused(modernServer({ 1 }, "10", "1"), "outside 1..10000 Hz");      // 0.1 Hz
  refused(modernServer({ 1 }, "1e-6", "1000"), "outside 1..10000 Hz"); // 1 GHz
  {
    Server s = modernServer({ 1 });
    s.replies[0] = "MAYBE";
    refused(s, "YES or NO");
  }
  {
    // Asked for slot 3, which the server says is not paired.
    Server s;
    s.replies = { "NO" };
    refused(s, "sensor 3 is not paired", { 3 });
  }
}

TEST(TrignoProtocol, LegacyServerFallsBackWithNotes)
{
  Server s;
  s.replies = { "YES", "A", "OK", "INVALID COMMAND", "INVALID COMMAND", "INVALID COMMAND",
    "INVALID COMMAND", "OK" };
  const TrignoSetup setup = imu::live::negotiateTrigno(greeting(), { 7 }, std::ref(s), {}, Where);
  EXPECT_EQ(setup.slots, (std::vector<int>{ 7 }));
  EXPECT_DOUBLE_EQ(setup.rate, 2.0 / 0.0135);
  EXPECT_EQ(setup.notes.size(), 4u);
  EXPECT_EQ(s.asked.front(), "SENSOR 7 PAIRED?");
}

TEST(TrignoProtocol, FramesInAnyChunkingGiveTheSameSamples)
{
  const std::vector<int> slots = { 1, 4, 16 };
  const std::vector<std::uint8_t> bytes = frames(0, 5);
  std::vector<Sample> whole;
  TrignoAuxDecoder a(slots, 148.0);
  const auto c =
    a.feed(bytes.data(), bytes.size(), 10.0, [&](const Sample& s) { whole.push_back(s); });
  EXPECT_EQ(c.frames, 5u);
  EXPECT_EQ(c.samples, 15u);
  EXPECT_EQ(c.packetErrors, 0u);
  ASSERT_EQ(whole.size(), 15u);
  for (std::size_t i = 0; i < whole.size(); ++i)
  {
    const std::size_t k = i / 3;
    const int slot = slots[i % 3];
    EXPECT_EQ(whole[i].device, static_cast<int>(i % 3));
    EXPECT_EQ(whole[i].counter, k);
    EXPECT_EQ(
      whole[i].acc[0], (static_cast<double>(k) + slot / 32.0) * imu::live::TrignoStandardGravity);
    EXPECT_EQ(whole[i].acc[1], -slot * imu::live::TrignoStandardGravity);
  }
  // 7-byte pieces: frames straddle every feed.
  std::vector<Sample> pieces;
  TrignoAuxDecoder b(slots, 148.0);
  for (std::size_t pos = 0; pos < bytes.size(); pos += 7)
  {
    const std::size_t n = std::min<std::size_t>(7, bytes.size() - pos);
    b.feed(bytes.data() + pos, n, 10.0, [&](const Sample& s) { pieces.push_back(s); });
  }
  ASSERT_EQ(pieces.size(), whole.size());
  for (std::size_t i = 0; i < whole.size(); ++i)
  {
    EXPECT_EQ(pieces[i].counter, whole[i].counter);
    EXPECT_EQ(pieces[i].acc, whole[i].acc);
  }
  EXPECT_EQ(b.pendingBytes(), 0u);
}

TEST(TrignoProtocol, ImplausibleValuesArePacketErrorsAndAPartialFrameIsDropped)
{
  std::vector<std::uint8_t> bytes = frames(0, 2);
  // Slot 1 of frame 0: x = 64.0000076 g (beyond 64 g); slot 2 of frame 1: y = NaN.
  std::vector<std::uint8_t> bad;
  putFloat(bad, 64.0000076f);
  std::copy(bad.begin(), bad.end(), bytes.begin());
  bad.clear();
  putFloat(bad, std::numeric_limits<float>::quiet_NaN());
  std::copy(bad.begin(), bad.end(), bytes.begin() + imu::live::TrignoAuxFrameBytes + 12 + 4);
  TrignoAuxDecoder d({ 1, 2 }, 100.0);
  std::vector<Sample> got;
  bytes.resize(bytes.size() + 10, 0); // a partial third frame
  const auto c =
    d.feed(bytes.data(), bytes.size(), 1.0, [&](const Sample& s) { got.push_back(s); });
  EXPECT_EQ(c.frames, 2u);
  EXPECT_EQ(c.samples, 2u);
  EXPECT_EQ(c.packetErrors, 2u);
  EXPECT_EQ(d.pendingBytes(), 10u);
  EXPECT_EQ(d.dropPartial(), 10u);
  EXPECT_EQ(d.dropPartial(), 0u);
}

TEST(TrignoProtocol, ARejoinCountsTheFramesTheTimeAccountsFor)
{
  TrignoAuxDecoder d({ 3, 9 }, 100.0);
  d.rejoined(); // before any frame: nothing to account for
  const std::vector<std::uint8_t> one = frames(0, 1);
  std::vector<Sample> got;
  auto sink = [&](const Sample& s) { got.push_back(s); };
  EXPECT_EQ(d.feed(one.data(), one.size(), 50.0, sink).counterGaps, 0u);
  EXPECT_EQ(d.nextFrame(), 1u);
  // Back 0.5 s later: 50 frame times, the frame that arrives is the 50th, 49 were lost.
  d.rejoined();
  const auto c = d.feed(one.data(), one.size(), 50.5, sink);
  EXPECT_EQ(c.counterGaps, 49u * 2u);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[2].counter, 50u);
  EXPECT_EQ(d.nextFrame(), 51u);
  EXPECT_THROW(TrignoAuxDecoder({ 0 }, 100.0), std::invalid_argument);
  EXPECT_THROW(
    TrignoAuxDecoder({ 1 }, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

/// The IM layout (Trigno IM / Avanti, port 50044): 9 floats per sensor, acc (g), gyro
/// (deg/s), mag (uT), written here after that layout: each sample carries all three, in
/// m/s^2, rad/s and uT, from its own block of the frame; an implausible rate of turn or
/// field is a packet error, like an implausible acceleration.
TEST(TrignoProtocol, IMFramesCarryAccelerationRateOfTurnAndField)
{
  using imu::live::TrignoAuxLayout;
  ASSERT_EQ(imu::live::trignoAuxFrameBytes(TrignoAuxLayout::IMU), 16u * 9u * 4u);
  ASSERT_EQ(imu::live::trignoDefaultAuxPort(TrignoAuxLayout::IMU), 50044);
  std::vector<std::uint8_t> bytes;
  for (std::size_t k = 0; k < 3; ++k)
  {
    for (int s = 1; s <= imu::live::TrignoSlots; ++s)
    {
      const float v[9] = { 0.5f * s, -0.25f, 1.0f, 90.0f, -180.0f + k, 45.0f * s, 20.0f, -3.0f * s,
        -40.0f + k };
      for (float x : v)
      {
        putFloat(bytes, x);
      }
    }
  }
  // slot 4 of frame 1: a rate of turn of 5000 deg/s; slot 7 of frame 2: a NaN field
  std::vector<std::uint8_t> bad;
  putFloat(bad, 5000.0f);
  std::copy(bad.begin(), bad.end(), bytes.begin() + 576 + 36 * 3 + 12);
  bad.clear();
  putFloat(bad, std::numeric_limits<float>::quiet_NaN());
  std::copy(bad.begin(), bad.end(), bytes.begin() + 2 * 576 + 36 * 6 + 28);
  TrignoAuxDecoder d({ 2, 4, 7 }, 148.0, TrignoAuxLayout::IMU);
  std::vector<Sample> got;
  // in odd chunks: the frame boundary is the decoder's business
  TrignoAuxDecoder::Counts total;
  for (std::size_t at = 0; at < bytes.size(); at += 97)
  {
    const auto c = d.feed(bytes.data() + at, std::min<std::size_t>(97, bytes.size() - at), 1.0,
      [&](const Sample& s) { got.push_back(s); });
    total.frames += c.frames;
    total.packetErrors += c.packetErrors;
  }
  EXPECT_EQ(total.frames, 3u);
  EXPECT_EQ(total.packetErrors, 2u);
  ASSERT_EQ(got.size(), 7u);
  const int slots[3] = { 2, 4, 7 };
  for (const Sample& s : got)
  {
    const int slot = slots[s.device];
    const double k = static_cast<double>(s.counter);
    EXPECT_TRUE(s.hasAcc && s.hasGyr && s.hasMag);
    EXPECT_DOUBLE_EQ(s.acc[0], 0.5 * slot * imu::live::TrignoStandardGravity);
    EXPECT_DOUBLE_EQ(s.acc[1], -0.25 * imu::live::TrignoStandardGravity);
    EXPECT_DOUBLE_EQ(s.gyr[0], 90.0 * M_PI / 180.0);
    EXPECT_DOUBLE_EQ(s.gyr[1], (-180.0 + k) * M_PI / 180.0);
    EXPECT_DOUBLE_EQ(s.gyr[2], 45.0 * slot * M_PI / 180.0);
    EXPECT_DOUBLE_EQ(s.mag[0], 20.0);
    EXPECT_DOUBLE_EQ(s.mag[1], -3.0 * slot);
    EXPECT_DOUBLE_EQ(s.mag[2], -40.0 + k);
  }
}
