// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the XBus stream parser and MTData2 decoder (imu/live/xbus/XBus.h), the
// code every XBus byte of the project goes through (USB driver, simulated
// station, .xbuscap reader). Input: one byte choosing the chunking, then the
// byte stream. Checks what the header promises:
//   - any chunking gives the same frames, in order, and the same counters
//     (the stream is fed once whole and once in chunks: 1 byte, small random
//     sizes, or USB-transfer-like sizes);
//   - every frame delivered has a valid checksum and a payload of at most
//     MaxPayload bytes, encode() of it is parsed back to the same frame, and
//     ParserStats counts bytes and frames exactly;
//   - decodeMTData2 either succeeds, and then the values encoded again (as
//     float64) decode to the same values bit for bit, or fails with an
//     error naming an offset and counts malformedData once.
// Mutations: frames, items and values (XBusMutator.h).
#include "FuzzTarget.h"
#include "XBusMutator.h"

#include "imu/live/xbus/XBus.h"

#include <cstring>
#include <exception>
#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;
namespace xb = imu::xbus;

struct Run
{
  std::vector<xb::Frame> frames;
  xb::ParserStats stats;
};

Run parse(const std::uint8_t* data, std::size_t size, int mode, std::uint64_t seed)
{
  Run run;
  xb::Parser parser([&run](const xb::Frame& f) { run.frames.push_back(f); });
  Rng rng(seed);
  std::size_t pos = 0;
  while (pos < size)
  {
    std::size_t n = size - pos;
    switch (mode)
    {
      case 0:
        break; // whole
      case 1:
        n = 1;
        break;
      case 2:
        n = 1 + rng.below(7);
        break;
      default:
        n = rng.oneIn(2) ? 64 : 1 + rng.below(512); // full-speed USB packets, or reads
        break;
    }
    n = std::min(n, size - pos);
    parser.feed(data + pos, n);
    if (mode == 3 && rng.oneIn(8))
    {
      parser.feed(data + pos, 0); // empty transfers are allowed
    }
    pos += n;
  }
  parser.finish();
  run.stats = parser.stats();
  return run;
}

bool sameStats(const xb::ParserStats& a, const xb::ParserStats& b)
{
  return a.bytes == b.bytes && a.frames == b.frames && a.badChecksum == b.badChecksum &&
    a.badLength == b.badLength && a.truncated == b.truncated && a.unknownMid == b.unknownMid &&
    a.unknownDataId == b.unknownDataId && a.malformedData == b.malformedData &&
    a.bytesSkipped == b.bytesSkipped;
}

std::string statsText(const xb::ParserStats& s)
{
  return "bytes " + std::to_string(s.bytes) + " frames " + std::to_string(s.frames) +
    " badChecksum " + std::to_string(s.badChecksum) + " badLength " + std::to_string(s.badLength) +
    " truncated " + std::to_string(s.truncated) + " skipped " + std::to_string(s.bytesSkipped);
}

bool sameBits(double a, double b)
{
  std::uint64_t x, y;
  std::memcpy(&x, &a, sizeof(x));
  std::memcpy(&y, &b, sizeof(y));
  return x == y;
}

template <std::size_t N>
bool sameBits(const std::array<double, N>& a, const std::array<double, N>& b)
{
  for (std::size_t i = 0; i < N; ++i)
  {
    if (!sameBits(a[i], b[i]))
    {
      return false;
    }
  }
  return true;
}

void checkMTData2(const xb::Frame& f)
{
  xb::MTData2 m;
  xb::ParserStats stats;
  std::string error;
  if (!xb::decodeMTData2(f.payload, m, stats, &error))
  {
    IMU_FUZZ_CHECK(stats.malformedData == 1,
      "a failed decode counted malformedData " + std::to_string(stats.malformedData) + " times");
    IMU_FUZZ_CHECK(
      error.find("byte ") != std::string::npos, "the decode error names no offset: " + error);
    return;
  }
  IMU_FUZZ_CHECK(stats.malformedData == 0, "a successful decode counted malformed data");
  std::vector<std::uint8_t> again;
  try
  {
    again = xb::encodeMTData2(m, xb::Precision::Float64);
  }
  catch (const std::exception& e)
  {
    fail(std::string("encodeMTData2 (float64) refused decoded values: ") + e.what());
  }
  xb::MTData2 back;
  xb::ParserStats stats2;
  IMU_FUZZ_CHECK(
    xb::decodeMTData2(again, back, stats2), "the decoder refuses the encoder's payload");
  IMU_FUZZ_CHECK(stats2.unknownDataId == 0, "the encoder wrote an id the decoder does not know");
  IMU_FUZZ_CHECK(
    back.hasPacketCounter == m.hasPacketCounter && back.packetCounter == m.packetCounter,
    "packet counter changed in decode -> encode -> decode");
  IMU_FUZZ_CHECK(
    back.hasSampleTimeFine == m.hasSampleTimeFine && back.sampleTimeFine == m.sampleTimeFine,
    "sample time changed in decode -> encode -> decode");
  IMU_FUZZ_CHECK(back.hasQuaternion == m.hasQuaternion &&
      (!m.hasQuaternion || sameBits(back.quaternion, m.quaternion)),
    "quaternion changed in decode -> encode -> decode");
  IMU_FUZZ_CHECK(back.hasAcceleration == m.hasAcceleration &&
      (!m.hasAcceleration || sameBits(back.acceleration, m.acceleration)),
    "acceleration changed in decode -> encode -> decode");
  IMU_FUZZ_CHECK(back.hasRateOfTurn == m.hasRateOfTurn &&
      (!m.hasRateOfTurn || sameBits(back.rateOfTurn, m.rateOfTurn)),
    "rate of turn changed in decode -> encode -> decode");
  IMU_FUZZ_CHECK(back.hasMagneticField == m.hasMagneticField &&
      (!m.hasMagneticField || sameBits(back.magneticField, m.magneticField)),
    "magnetic field changed in decode -> encode -> decode");
}

} // namespace

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  std::string in(reinterpret_cast<const char*>(data), size);
  if (in.empty())
  {
    in.push_back('\0');
  }
  std::string out;
  if (rng.oneIn(16))
  {
    out = in;
    out[0] = static_cast<char>(rng.below(256)); // another chunking
  }
  else
  {
    out = in.substr(0, 1) + XBusMutator().mutate(in.substr(1), maxSize - 1, rng);
  }
  const std::size_t n = emit(out, data, maxSize);
  return n ? n : emit(mutateBytes(in, maxSize, rng), data, maxSize);
}

IMU_FUZZ_TARGET(16 * 1024, imu::fuzz::spliceCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size == 0)
  {
    return 0;
  }
  const int mode = 1 + data[0] % 3;
  const std::uint8_t* stream = data + 1;
  const std::size_t n = size - 1;
  const Run whole = parse(stream, n, 0, 0);
  const Run chunked = parse(stream, n, mode, data[0]);

  IMU_FUZZ_CHECK(whole.stats.bytes == n,
    "stats.bytes " + std::to_string(whole.stats.bytes) + " for " + std::to_string(n) +
      " bytes fed");
  IMU_FUZZ_CHECK(
    whole.stats.frames == whole.frames.size(), "stats.frames differs from the frames delivered");
  IMU_FUZZ_CHECK(whole.frames.size() == chunked.frames.size(),
    "chunking mode " + std::to_string(mode) + " gives " + std::to_string(chunked.frames.size()) +
      " frames, whole " + std::to_string(whole.frames.size()));
  IMU_FUZZ_CHECK(sameStats(whole.stats, chunked.stats),
    "chunking changes the counters: whole {" + statsText(whole.stats) + "}, chunked (mode " +
      std::to_string(mode) + ") {" + statsText(chunked.stats) + "}");
  std::size_t frameBytes = 0;
  for (std::size_t i = 0; i < whole.frames.size(); ++i)
  {
    const xb::Frame& f = whole.frames[i];
    const xb::Frame& g = chunked.frames[i];
    IMU_FUZZ_CHECK(f.bid == g.bid && f.mid == g.mid && f.payload == g.payload,
      "frame " + std::to_string(i) + " differs between chunkings");
    IMU_FUZZ_CHECK(f.payload.size() <= xb::MaxPayload,
      "a payload of " + std::to_string(f.payload.size()) + " bytes");
    const std::vector<std::uint8_t> bytes = xb::encode(f);
    frameBytes += bytes.size();
    // Our own encoding (XBusMutator.cpp) must agree with the project's.
    const std::string mine =
      encodeXBusFrame(f.mid, std::string(f.payload.begin(), f.payload.end()));
    IMU_FUZZ_CHECK(f.bid != 0xFF || std::string(bytes.begin(), bytes.end()) == mine,
      "xbus::encode disagrees with an independent encoder");
    Run back = parse(bytes.data(), bytes.size(), 0, 0);
    IMU_FUZZ_CHECK(back.frames.size() == 1 && back.frames[0].payload == f.payload &&
        back.frames[0].mid == f.mid && back.frames[0].bid == f.bid && back.stats.errors() == 0,
      "encode -> parse does not give the frame back");
    if (f.mid == xb::mid::MTData2)
    {
      checkMTData2(f);
    }
  }
  IMU_FUZZ_CHECK(
    frameBytes + whole.stats.bytesSkipped <= n, "frames and skipped bytes exceed the bytes fed");
  return 0;
}
