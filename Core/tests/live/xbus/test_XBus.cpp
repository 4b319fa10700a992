// SPDX-License-Identifier: BSD-3-Clause
// The XBus codec against frames and values worked out by hand from the
// protocol facts (../shared/notes/usb-base-station.md); the arithmetic is in
// the comments. Checksums in the fuzz test are verified by the test's own
// summation, never by the code under test.
#include "imu/live/xbus/XBus.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using imu::xbus::Frame;
using imu::xbus::MTData2;
using imu::xbus::Parser;
using imu::xbus::ParserStats;
using imu::xbus::Precision;
using Bytes = std::vector<std::uint8_t>;

namespace
{

/// Parses `stream` fed in the given chunk sizes (cycled), returns the frames.
std::vector<Frame> parseChunks(const Bytes& stream, const std::vector<std::size_t>& chunks,
  ParserStats* statsOut = nullptr, bool finish = true)
{
  std::vector<Frame> frames;
  Parser parser([&](const Frame& f) { frames.push_back(f); });
  std::size_t pos = 0, k = 0;
  while (pos < stream.size())
  {
    const std::size_t n = std::min(chunks[k % chunks.size()], stream.size() - pos);
    parser.feed(stream.data() + pos, n);
    pos += n;
    ++k;
  }
  if (finish)
  {
    parser.finish();
  }
  if (statsOut)
  {
    *statsOut = parser.stats();
  }
  return frames;
}

std::vector<Frame> parseAll(const Bytes& stream, ParserStats* stats = nullptr, bool finish = true)
{
  return parseChunks(stream, { stream.empty() ? 1 : stream.size() }, stats, finish);
}

/// The test's own checksum: 256 minus the byte sum, mod 256.
std::uint8_t ownChecksum(const Bytes& fromBid)
{
  unsigned sum = 0;
  for (std::uint8_t b : fromBid)
  {
    sum += b;
  }
  return static_cast<std::uint8_t>((256 - sum % 256) % 256);
}

// (element-wise: GCC 12 warns falsely on vector::insert of a range here)
void append(Bytes& a, const Bytes& b)
{
  a.reserve(a.size() + b.size());
  for (std::uint8_t x : b)
  {
    a.push_back(x);
  }
}

/// Frames written by the test itself (independent of encode()).
Bytes ownFrame(std::uint8_t mid, const Bytes& payload)
{
  Bytes body = { 0xFF, mid };
  if (payload.size() < 255)
  {
    body.push_back(static_cast<std::uint8_t>(payload.size()));
  }
  else
  {
    body.push_back(0xFF);
    body.push_back(static_cast<std::uint8_t>(payload.size() >> 8));
    body.push_back(static_cast<std::uint8_t>(payload.size() & 0xFF));
  }
  append(body, payload);
  Bytes out = { 0xFA };
  append(out, body);
  out.push_back(ownChecksum(body));
  return out;
}

Bytes mtdataItem(std::uint16_t id, const Bytes& data)
{
  Bytes out = { static_cast<std::uint8_t>(id >> 8), static_cast<std::uint8_t>(id & 0xFF),
    static_cast<std::uint8_t>(data.size()) };
  append(out, data);
  return out;
}

bool decode(const Bytes& payload, MTData2& out, ParserStats& stats, std::string* error = nullptr)
{
  return imu::xbus::decodeMTData2(payload, out, stats, error);
}

} // namespace

TEST(XBus, ChecksumOfHandComputedFrames)
{
  // GoToConfig: FF + 30 + 00 = 0x12F; 0x100 - 0x2F = 0xD1.
  EXPECT_EQ(imu::xbus::encode({ 0xFF, imu::xbus::mid::GoToConfig, {} }),
    (Bytes{ 0xFA, 0xFF, 0x30, 0x00, 0xD1 }));
  // GoToMeasurement: FF + 10 = 0x10F -> 0xF1.
  EXPECT_EQ(imu::xbus::encode({ 0xFF, imu::xbus::mid::GoToMeasurement, {} }),
    (Bytes{ 0xFA, 0xFF, 0x10, 0x00, 0xF1 }));
  // ReqDID: FF + 00 + 00 = 0xFF -> 0x01.
  EXPECT_EQ(imu::xbus::encode({ 0xFF, imu::xbus::mid::ReqDID, {} }),
    (Bytes{ 0xFA, 0xFF, 0x00, 0x00, 0x01 }));
  // SetOutputConfiguration {0x1020 @ 0xFFFF}: FF+C0+04+10+20+FF+FF = 0x3F1 -> 0x0F.
  EXPECT_EQ(
    imu::xbus::encode({ 0xFF, imu::xbus::mid::SetOutputConfiguration, { 0x10, 0x20, 0xFF, 0xFF } }),
    (Bytes{ 0xFA, 0xFF, 0xC0, 0x04, 0x10, 0x20, 0xFF, 0xFF, 0x0F }));
  const Bytes body = { 0xFF, 0x30, 0x00, 0xD1 };
  EXPECT_EQ(imu::xbus::checksum(body.data(), 3), 0xD1);
}

TEST(XBus, ExtendedLengthHandComputed)
{
  // 254 zero bytes still fit the short length: FF + 36 + FE = 0x233 -> 0xCD.
  Bytes f254 = imu::xbus::encode({ 0xFF, imu::xbus::mid::MTData2, Bytes(254, 0) });
  ASSERT_EQ(f254.size(), 4u + 254u + 1u);
  EXPECT_EQ(f254[3], 0xFE);
  EXPECT_EQ(f254.back(), 0xCD);
  // 255 bytes: LEN = FF then 00 FF; FF + 36 + FF + 00 + FF = 0x333 -> 0xCD.
  Bytes f255 = imu::xbus::encode({ 0xFF, imu::xbus::mid::MTData2, Bytes(255, 0) });
  ASSERT_EQ(f255.size(), 6u + 255u + 1u);
  EXPECT_EQ(f255[3], 0xFF);
  EXPECT_EQ(f255[4], 0x00);
  EXPECT_EQ(f255[5], 0xFF);
  EXPECT_EQ(f255.back(), 0xCD);
  // 2048 bytes: 08 00; FF + 36 + FF + 08 + 00 = 0x23C -> 0xC4.
  Bytes f2048 = imu::xbus::encode({ 0xFF, imu::xbus::mid::MTData2, Bytes(2048, 0) });
  ASSERT_EQ(f2048.size(), 6u + 2048u + 1u);
  EXPECT_EQ(f2048[4], 0x08);
  EXPECT_EQ(f2048[5], 0x00);
  EXPECT_EQ(f2048.back(), 0xC4);
  EXPECT_THROW(imu::xbus::encode({ 0xFF, 0x36, Bytes(65536, 0) }), std::invalid_argument);
}

TEST(XBus, RoundTripAllLengths)
{
  std::mt19937 rng(7);
  for (std::size_t n : { 0u, 1u, 254u, 255u, 256u, 1000u, 2048u })
  {
    Frame f;
    f.bid = 0xFF;
    f.mid = 0x36;
    f.payload.resize(n);
    for (auto& b : f.payload)
    {
      b = static_cast<std::uint8_t>(rng());
    }
    const Bytes encoded = imu::xbus::encode(f);
    EXPECT_EQ(encoded, ownFrame(0x36, f.payload)) << n;
    ParserStats stats;
    const auto frames = parseAll(encoded, &stats);
    ASSERT_EQ(frames.size(), 1u) << n;
    EXPECT_EQ(frames[0].bid, 0xFF);
    EXPECT_EQ(frames[0].mid, 0x36);
    EXPECT_EQ(frames[0].payload, f.payload) << n;
    EXPECT_EQ(stats.errors(), 0u) << n;
    EXPECT_EQ(stats.bytes, encoded.size());
  }
}

TEST(XBus, AnyChunkingGivesTheSameFrames)
{
  std::mt19937 rng(11);
  std::vector<Bytes> payloads;
  Bytes stream;
  for (int i = 0; i < 40; ++i)
  {
    const std::size_t n = (i % 7 == 0) ? 300 + rng() % 1700 : rng() % 60;
    Bytes p(n);
    for (auto& b : p)
    {
      // Many preamble bytes inside payloads: they must not confuse framing.
      b = (rng() % 4 == 0) ? 0xFA : static_cast<std::uint8_t>(rng());
    }
    payloads.push_back(p);
    append(stream, ownFrame(static_cast<std::uint8_t>(0x30 + i), p));
  }
  ParserStats whole;
  const auto reference = parseAll(stream, &whole);
  ASSERT_EQ(reference.size(), payloads.size());
  for (std::size_t i = 0; i < payloads.size(); ++i)
  {
    EXPECT_EQ(reference[i].payload, payloads[i]);
    EXPECT_EQ(reference[i].mid, 0x30 + i);
  }
  EXPECT_EQ(whole.errors(), 0u);
  EXPECT_EQ(whole.bytesSkipped, 0u);

  ParserStats stats;
  auto bytewise = parseChunks(stream, { 1 }, &stats);
  ASSERT_EQ(bytewise.size(), reference.size());
  EXPECT_EQ(stats.errors(), 0u);
  for (int trial = 0; trial < 20; ++trial)
  {
    std::vector<std::size_t> chunks;
    for (int k = 0; k < 50; ++k)
    {
      chunks.push_back(1 + rng() % 700);
    }
    const auto frames = parseChunks(stream, chunks, &stats);
    ASSERT_EQ(frames.size(), reference.size());
    for (std::size_t i = 0; i < frames.size(); ++i)
    {
      EXPECT_EQ(frames[i].payload, reference[i].payload);
      EXPECT_EQ(frames[i].mid, reference[i].mid);
    }
    EXPECT_EQ(stats.errors(), 0u);
  }
}

TEST(XBus, WrongChecksumIsCountedAndSkipped)
{
  Bytes bad = ownFrame(0x36, { 0x01, 0x02, 0x03 });
  bad.back() ^= 0x01;
  Bytes stream = bad;
  const Bytes good = ownFrame(0x36, { 0x10, 0x20 });
  append(stream, good);
  ParserStats stats;
  const auto frames = parseAll(stream, &stats);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].payload, (Bytes{ 0x10, 0x20 }));
  EXPECT_EQ(stats.badChecksum, 1u);
  EXPECT_EQ(stats.truncated, 0u);
  EXPECT_EQ(stats.frames, 1u);
  // The bad frame's bytes after its preamble were searched past.
  EXPECT_EQ(stats.bytesSkipped, bad.size() - 1);
}

TEST(XBus, DeclaredLengthBeyondMaxPayload)
{
  // Extended length 0x0801 = 2049 > 2048, and a malformed extended length of
  // 16 (a short LEN would have said it): both badLength, stream resyncs.
  Bytes stream = { 0xFA, 0xFF, 0x36, 0xFF, 0x08, 0x01, 0x00, 0x00 };
  append(stream, { 0xFA, 0xFF, 0x36, 0xFF, 0x00, 0x10 });
  append(stream, ownFrame(0x36, { 0x42 }));
  ParserStats stats;
  const auto frames = parseAll(stream, &stats);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].payload, (Bytes{ 0x42 }));
  EXPECT_EQ(stats.badLength, 2u);
  EXPECT_EQ(stats.badChecksum, 0u);
}

TEST(XBus, TruncatedAtEndAndMidStream)
{
  // At the end: a whole frame then 6 bytes of the next one.
  Bytes stream = ownFrame(0x36, { 1, 2, 3 });
  Bytes cut = ownFrame(0x36, { 4, 5, 6, 7, 8, 9, 10 });
  append(stream, Bytes(cut.begin(), cut.begin() + 6));
  ParserStats stats;
  auto frames = parseAll(stream, &stats, /*finish=*/false);
  EXPECT_EQ(frames.size(), 1u);
  EXPECT_EQ(stats.truncated, 0u); // still waiting: it may yet complete
  frames = parseAll(stream, &stats, /*finish=*/true);
  EXPECT_EQ(frames.size(), 1u);
  EXPECT_EQ(stats.truncated, 1u);

  // Mid-stream: a header declaring 10 bytes with only 3 sent, then a whole
  // frame; the false frame's 15 bytes end inside the good one and contain its
  // preamble, so it counts as truncated, and the good frame is still found.
  Bytes partial = { 0xFA, 0xFF, 0x36, 0x0A, 0x01, 0x02, 0x03 };
  const Bytes good = ownFrame(0x36, Bytes(20, 0x11));
  Bytes s2 = partial;
  append(s2, good);
  // The false frame: bytes 1..14 of s2; its own sum is not 0 mod 256.
  unsigned sum = 0;
  for (int i = 1; i < 15; ++i)
  {
    sum += s2[i];
  }
  ASSERT_NE(sum % 256, 0u);
  frames = parseAll(s2, &stats);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].payload, Bytes(20, 0x11));
  EXPECT_EQ(stats.truncated, 1u);
  EXPECT_EQ(stats.badChecksum, 0u);
}

TEST(XBus, GarbageBetweenFramesIsSkipped)
{
  Bytes stream = ownFrame(0x36, { 1 });
  const Bytes garbage = { 0x00, 0x13, 0xFF, 0x37, 0x99, 0xAB, 0x01 };
  append(stream, garbage);
  append(stream, ownFrame(0x36, { 2 }));
  append(stream, garbage);
  append(stream, ownFrame(0x31, {}));
  ParserStats stats;
  const auto frames = parseAll(stream, &stats);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[1].payload, (Bytes{ 2 }));
  EXPECT_EQ(frames[2].mid, 0x31);
  EXPECT_EQ(stats.bytesSkipped, 2 * garbage.size());
  EXPECT_EQ(stats.errors(), 0u);
}

TEST(XBus, PreambleBytesInsidePayloads)
{
  // A payload that itself looks like a frame (FA FF 30 00 D1) must stay payload.
  const Bytes inner = { 0xFA, 0xFF, 0x30, 0x00, 0xD1, 0xFA, 0xFA };
  Bytes stream = ownFrame(0x36, inner);
  append(stream, ownFrame(0x36, Bytes(300, 0xFA)));
  ParserStats stats;
  const auto frames = parseChunks(stream, { 3, 1, 5 }, &stats);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].payload, inner);
  EXPECT_EQ(frames[1].payload, Bytes(300, 0xFA));
  EXPECT_EQ(stats.errors(), 0u);
}

TEST(XBus, UnknownMidIsDeliveredForTheConsumerToCount)
{
  // The parser delivers every valid frame; counting unknownMid is the
  // consumer's job (it knows which MIDs it expects).
  ParserStats stats;
  const auto frames = parseAll(ownFrame(0x7B, { 9 }), &stats);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].mid, 0x7B);
  EXPECT_EQ(stats.unknownMid, 0u);
  EXPECT_EQ(imu::xbus::midName(0x7B), "0x7B");
  EXPECT_EQ(imu::xbus::midName(0x36), "MTData2");
  EXPECT_EQ(imu::xbus::midName(0x31), "GoToConfigAck");
}

TEST(XBus, Float32ValuesHandComputed)
{
  // 1.0f = 3F800000, -2.5f = C0200000, 0.5f = 3F000000.
  Bytes payload = mtdataItem(0x1020, { 0x12, 0x34 });
  append(payload, mtdataItem(0x1060, { 0x00, 0x01, 0x86, 0xA0 })); // 100000
  append(payload, mtdataItem(0x4020, { 0x3F, 0x80, 0, 0, 0xC0, 0x20, 0, 0, 0x3F, 0, 0, 0 }));
  append(payload, mtdataItem(0x8020, { 0xC0, 0x20, 0, 0, 0x3F, 0, 0, 0, 0x3F, 0x80, 0, 0 }));
  append(payload, mtdataItem(0xC020, { 0x3F, 0, 0, 0, 0x3F, 0x80, 0, 0, 0xC0, 0x20, 0, 0 }));
  append(
    payload, mtdataItem(0x2010, { 0x3F, 0, 0, 0, 0x3F, 0, 0, 0, 0x3F, 0, 0, 0, 0x3F, 0, 0, 0 }));
  MTData2 d;
  ParserStats stats;
  ASSERT_TRUE(decode(payload, d, stats));
  EXPECT_TRUE(d.hasPacketCounter);
  EXPECT_EQ(d.packetCounter, 0x1234);
  EXPECT_TRUE(d.hasSampleTimeFine);
  EXPECT_EQ(d.sampleTimeFine, 100000u);
  EXPECT_EQ(d.acceleration, (std::array<double, 3>{ { 1.0, -2.5, 0.5 } }));
  EXPECT_EQ(d.rateOfTurn, (std::array<double, 3>{ { -2.5, 0.5, 1.0 } }));
  EXPECT_EQ(d.magneticField, (std::array<double, 3>{ { 0.5, 1.0, -2.5 } }));
  EXPECT_EQ(d.quaternion, (std::array<double, 4>{ { 0.5, 0.5, 0.5, 0.5 } }));
  EXPECT_EQ(stats.errors(), 0u);
}

TEST(XBus, FixedPointAndDoubleHandComputed)
{
  MTData2 d;
  ParserStats stats;
  // 12.20: 1.5 * 2^20 = 0x00180000; -1.25 * 2^20 = -0x140000 = 0xFFEC0000; 0.
  ASSERT_TRUE(
    decode(mtdataItem(0x4021, { 0x00, 0x18, 0, 0, 0xFF, 0xEC, 0, 0, 0, 0, 0, 0 }), d, stats));
  EXPECT_EQ(d.acceleration, (std::array<double, 3>{ { 1.5, -1.25, 0.0 } }));
  // 16.32 (fraction uint32 first, then int16): 1.5 = 80000000 0001;
  // -1.25 = -2 + 0.75 = C0000000 FFFE; 0.25 = 40000000 0000.
  ASSERT_TRUE(
    decode(mtdataItem(
             0x8022, { 0x80, 0, 0, 0, 0x00, 0x01, 0xC0, 0, 0, 0, 0xFF, 0xFE, 0x40, 0, 0, 0, 0, 0 }),
      d, stats));
  EXPECT_EQ(d.rateOfTurn, (std::array<double, 3>{ { 1.5, -1.25, 0.25 } }));
  // float64: 1.5 = 3FF8000000000000, -0.25 = BFD0000000000000, 2 = 4000000000000000.
  ASSERT_TRUE(decode(
    mtdataItem(0xC023,
      { 0x3F, 0xF8, 0, 0, 0, 0, 0, 0, 0xBF, 0xD0, 0, 0, 0, 0, 0, 0, 0x40, 0, 0, 0, 0, 0, 0, 0 }),
    d, stats));
  EXPECT_EQ(d.magneticField, (std::array<double, 3>{ { 1.5, -0.25, 2.0 } }));
  EXPECT_EQ(stats.errors(), 0u);
}

TEST(XBus, EncodeDecodeRoundTripEveryPrecision)
{
  MTData2 in;
  in.hasPacketCounter = true;
  in.packetCounter = 65535;
  in.hasSampleTimeFine = true;
  in.sampleTimeFine = 4000000000u;
  in.hasQuaternion = true;
  in.quaternion = { { 0.5, -0.5, 0.5, -0.5 } };
  in.hasAcceleration = true;
  in.acceleration = { { 0.125, -9.75, 3.0 } }; // exact in every precision
  in.hasRateOfTurn = true;
  in.rateOfTurn = { { -0.0625, 1.5, -2.0 } };
  in.hasMagneticField = true;
  in.magneticField = { { 0.25, 0.75, -1.0 } };
  for (Precision p :
    { Precision::Float32, Precision::Fixed1220, Precision::Fixed1632, Precision::Float64 })
  {
    const Bytes payload = imu::xbus::encodeMTData2(in, p);
    // 2 integer items (5 + 7 bytes) + 4 + 3 x 3 values of the precision.
    const std::size_t vs = (p == Precision::Fixed1632) ? 6 : (p == Precision::Float64 ? 8 : 4);
    EXPECT_EQ(payload.size(), 5u + 7u + 4u * 3u + 13u * vs);
    MTData2 out;
    ParserStats stats;
    ASSERT_TRUE(decode(payload, out, stats));
    EXPECT_EQ(out.packetCounter, in.packetCounter);
    EXPECT_EQ(out.sampleTimeFine, in.sampleTimeFine);
    // The decoder keeps w >= 0: (0.5, -0.5, 0.5, -0.5) already is.
    EXPECT_EQ(out.quaternion, in.quaternion);
    EXPECT_EQ(out.acceleration, in.acceleration);
    EXPECT_EQ(out.rateOfTurn, in.rateOfTurn);
    EXPECT_EQ(out.magneticField, in.magneticField);
    EXPECT_EQ(stats.errors(), 0u);
  }
  // A fixed-point value out of range cannot be sent.
  MTData2 big;
  big.hasAcceleration = true;
  big.acceleration = { { 5000.0, 0, 0 } };
  EXPECT_THROW(imu::xbus::encodeMTData2(big, Precision::Fixed1220), std::invalid_argument);
  big.acceleration = { { std::nan(""), 0, 0 } };
  EXPECT_THROW(imu::xbus::encodeMTData2(big, Precision::Fixed1632), std::invalid_argument);
}

TEST(XBus, UnknownDataIdSkippedLaterItemsKept)
{
  Bytes payload = mtdataItem(0x5555, { 1, 2 });
  append(payload, mtdataItem(0x4024, Bytes(12, 0))); // acceleration with NED bits: not expected
  append(payload, mtdataItem(0x1020, { 0x00, 0x07 }));
  MTData2 d;
  ParserStats stats;
  ASSERT_TRUE(decode(payload, d, stats));
  EXPECT_EQ(stats.unknownDataId, 2u);
  EXPECT_TRUE(d.hasPacketCounter);
  EXPECT_EQ(d.packetCounter, 7);
  EXPECT_FALSE(d.hasAcceleration);
}

TEST(XBus, MalformedItemsAreRejected)
{
  MTData2 d;
  ParserStats stats;
  std::string error;
  // Overrun: declares 12 bytes, 4 present.
  Bytes overrun = mtdataItem(0x1020, { 0, 1 });
  append(overrun, { 0x40, 0x20, 12, 1, 2, 3, 4 });
  EXPECT_FALSE(decode(overrun, d, stats, &error));
  EXPECT_EQ(stats.malformedData, 1u);
  EXPECT_NE(error.find("byte 5"), std::string::npos) << error;
  // Wrong size: float32 acceleration with 8 bytes.
  EXPECT_FALSE(decode(mtdataItem(0x4020, Bytes(8, 0)), d, stats, &error));
  EXPECT_EQ(stats.malformedData, 2u);
  EXPECT_NE(error.find("expected 12"), std::string::npos) << error;
  // 16.32 quaternion needs 24 bytes.
  EXPECT_FALSE(decode(mtdataItem(0x2012, Bytes(16, 0)), d, stats, &error));
  // Packet counter of 4 bytes.
  EXPECT_FALSE(decode(mtdataItem(0x1020, Bytes(4, 0)), d, stats));
  // Two stray bytes after a valid item.
  Bytes stray = mtdataItem(0x1020, { 0, 1 });
  append(stray, { 0x40, 0x20 });
  EXPECT_FALSE(decode(stray, d, stats));
  EXPECT_EQ(stats.malformedData, 5u);
  // Empty payload is valid (no items).
  EXPECT_TRUE(decode({}, d, stats));
  EXPECT_EQ(stats.malformedData, 5u);
}

TEST(XBus, NedAndNwuQuaternionsBecomeEnu)
{
  // Independent reference: the rotation matrix of the sensor-to-NED (or NWU)
  // quaternion, mapped to ENU by the frame axes: ENU = M * NED.
  Eigen::Matrix3d nedToEnu;
  nedToEnu << 0, 1, 0, // E = y_NED (east)
    1, 0, 0,           // N = x_NED
    0, 0, -1;          // U = -z_NED (down)
  Eigen::Matrix3d nwuToEnu;
  nwuToEnu << 0, -1, 0, // E = -y_NWU (west)
    1, 0, 0,            // N = x_NWU
    0, 0, 1;            // U = z_NWU
  const Eigen::Quaterniond q =
    Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()))
      .normalized();
  for (int coords : { 1, 2 })
  {
    MTData2 in;
    in.hasQuaternion = true;
    in.quaternion = { { q.w(), q.x(), q.y(), q.z() } };
    Bytes payload = imu::xbus::encodeMTData2(in, Precision::Float64);
    // Set the coordinate-system bits of the quaternion id (bytes 0..1).
    payload[1] = static_cast<std::uint8_t>(payload[1] | (coords << 2));
    MTData2 out;
    ParserStats stats;
    ASSERT_TRUE(decode(payload, out, stats));
    const Eigen::Quaterniond r(
      out.quaternion[0], out.quaternion[1], out.quaternion[2], out.quaternion[3]);
    const Eigen::Matrix3d expected = (coords == 1 ? nedToEnu : nwuToEnu) * q.toRotationMatrix();
    EXPECT_LT((r.toRotationMatrix() - expected).cwiseAbs().maxCoeff(), 1e-12) << coords;
    EXPECT_NEAR(r.norm(), 1.0, 1e-12);
    EXPECT_GE(out.quaternion[0], 0.0);
  }
  // Coordinate bits 0x000C (both set) are not a known system: skipped.
  MTData2 out;
  ParserStats stats;
  EXPECT_TRUE(decode(mtdataItem(0x201C, Bytes(16, 0)), out, stats));
  EXPECT_FALSE(out.hasQuaternion);
  EXPECT_EQ(stats.unknownDataId, 1u);
}

TEST(XBus, OutputConfiguration)
{
  const std::vector<std::pair<std::uint16_t, std::uint16_t>> items = { { 0x1020, 0xFFFF },
    { 0x4020, 100 }, { 0xC020, 100 } };
  const Bytes payload = imu::xbus::encodeOutputConfiguration(items);
  EXPECT_EQ(
    payload, (Bytes{ 0x10, 0x20, 0xFF, 0xFF, 0x40, 0x20, 0x00, 0x64, 0xC0, 0x20, 0x00, 0x64 }));
  std::vector<std::pair<std::uint16_t, std::uint16_t>> back;
  ASSERT_TRUE(imu::xbus::decodeOutputConfiguration(payload, back));
  EXPECT_EQ(back, items);
  EXPECT_FALSE(imu::xbus::decodeOutputConfiguration({ 1, 2, 3 }, back));
}

TEST(XBus, FuzzedStreamsNeverCrashAndYieldOnlyValidFrames)
{
  std::mt19937 rng(2024);
  Bytes clean;
  for (int i = 0; i < 24; ++i)
  {
    MTData2 d;
    d.hasPacketCounter = true;
    d.packetCounter = static_cast<std::uint16_t>(i);
    d.hasAcceleration = d.hasRateOfTurn = d.hasMagneticField = true;
    d.acceleration = { { 0.1 * i, -9.8, 0.5 } };
    d.hasQuaternion = (i % 2 == 0);
    append(clean,
      imu::xbus::encode(
        { 0xFF, 0x36, imu::xbus::encodeMTData2(d, static_cast<Precision>(i % 4)) }));
    if (i % 5 == 0)
    {
      append(clean, imu::xbus::encode({ 0xFF, 0x31, {} }));
    }
  }
  std::uint64_t yielded = 0;
  for (int iter = 0; iter < 10000; ++iter)
  {
    Bytes s = clean;
    const int mutations = 1 + static_cast<int>(rng() % 6);
    for (int m = 0; m < mutations && !s.empty(); ++m)
    {
      const std::size_t at = rng() % s.size();
      switch (rng() % 6)
      {
        case 0:
          s[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
          break;
        case 1:
          s[at] = 0xFA;
          break;
        case 2:
          s[at] = 0xFF;
          break;
        case 3:
          s.erase(s.begin() + static_cast<std::ptrdiff_t>(at));
          break;
        case 4:
          s.insert(s.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(rng()));
          break;
        default:
          s.resize(at); // cut off
          break;
      }
    }
    std::vector<Frame> frames;
    Parser parser([&](const Frame& f) { frames.push_back(f); });
    std::size_t pos = 0;
    while (pos < s.size())
    {
      const std::size_t n = std::min<std::size_t>(1 + rng() % 300, s.size() - pos);
      parser.feed(s.data() + pos, n);
      pos += n;
    }
    parser.finish();
    ASSERT_EQ(parser.stats().bytes, s.size());
    for (const Frame& f : frames)
    {
      ASSERT_LE(f.payload.size(), imu::xbus::MaxPayload);
      // The frame must occur in the input with a checksum the test verifies.
      const Bytes expected = ownFrame(f.mid, f.payload);
      Bytes header(expected.begin(), expected.end() - 1);
      header[1] = f.bid;
      auto it = std::search(s.begin(), s.end(), header.begin(), header.end());
      bool found = false;
      while (it != s.end())
      {
        const auto csAt = it + static_cast<std::ptrdiff_t>(header.size());
        if (csAt != s.end())
        {
          unsigned sum = 0;
          for (auto b = it + 1; b <= csAt; ++b)
          {
            sum += *b;
          }
          if (sum % 256 == 0)
          {
            found = true;
            break;
          }
        }
        it = std::search(it + 1, s.end(), header.begin(), header.end());
      }
      ASSERT_TRUE(found) << "iteration " << iter;
      if (f.mid == 0x36)
      {
        MTData2 d;
        imu::xbus::decodeMTData2(f.payload, d, parser.stats());
      }
      ++yielded;
    }
  }
  // Most mutated streams still hold most of their frames.
  EXPECT_GT(yielded, 10000u * 10u);
}
