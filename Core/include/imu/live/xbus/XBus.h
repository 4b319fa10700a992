// SPDX-License-Identifier: BSD-3-Clause
// Xsens XBus: the message protocol of Xsens MTi sensors over native USB (and
// serial), written by hand from the public protocol facts (no packaged library
// decodes it). This one decoder is shared by every path that sees XBus bytes:
// the libusb driver (imu/live/usb/UsbXBus.h), the simulated base station, and the
// reader of raw captures (imu/live/xbus/XBusCapture.h), the way LidarView shares one
// packet interpreter between its live stream and its file reader.
//
// Frame: 0xFA preamble, BID (0xFF master), MID, LEN (0xFF = a 2-byte
// big-endian extended length follows), payload, checksum such that the bytes
// from BID up to and including the checksum sum to 0 mod 256. A reply's MID is
// the request's MID + 1.
//
// MTData2 payload: repeated { uint16 data id, uint8 size, data }, big-endian.
// Data id low two bits: 0 float32, 1 fixed 12.20, 2 fixed 16.32, 3 double;
// bits 0x000C: coordinate system ENU 0, NED 4, NWU 8 (orientation only).
//
// Every byte is untrusted: the stream parser resynchronises on the next
// preamble after any bad frame and counts what it skipped (ParserStats); it
// never throws, never allocates more than MaxPayload per frame, never stalls.
#ifndef imu_XBus_h
#define imu_XBus_h

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace imu
{
namespace xbus
{

constexpr std::uint8_t Preamble = 0xFA;
constexpr std::uint8_t MasterBid = 0xFF;
/// Largest payload accepted (the protocol's extended length allows 65535;
/// MTi devices send at most 2048). Longer declared lengths count as badLength.
constexpr std::size_t MaxPayload = 2048;

/// Message identifiers used here.
namespace mid
{
constexpr std::uint8_t ReqDID = 0x00;
constexpr std::uint8_t DeviceID = 0x01;
constexpr std::uint8_t GoToMeasurement = 0x10;
constexpr std::uint8_t GoToMeasurementAck = 0x11;
constexpr std::uint8_t ReqProductCode = 0x1C;
constexpr std::uint8_t ProductCode = 0x1D;
constexpr std::uint8_t GoToConfig = 0x30;
constexpr std::uint8_t GoToConfigAck = 0x31;
constexpr std::uint8_t MTData2 = 0x36;
constexpr std::uint8_t WakeUp = 0x3E;
constexpr std::uint8_t WakeUpAck = 0x3F;
constexpr std::uint8_t Reset = 0x40;
constexpr std::uint8_t ResetAck = 0x41;
constexpr std::uint8_t Error = 0x42;
constexpr std::uint8_t SetOutputConfiguration = 0xC0;
constexpr std::uint8_t OutputConfigurationAck = 0xC1;
}

/// MTData2 data identifiers (format bits 0, i.e. float32, ENU).
namespace did
{
constexpr std::uint16_t PacketCounter = 0x1020;  ///< uint16
constexpr std::uint16_t SampleTimeFine = 0x1060; ///< uint32, 10 kHz ticks
constexpr std::uint16_t Quaternion = 0x2010;     ///< 4 values w, x, y, z
constexpr std::uint16_t Acceleration = 0x4020;   ///< 3 values, m/s^2
constexpr std::uint16_t RateOfTurn = 0x8020;     ///< 3 values, rad/s
constexpr std::uint16_t MagneticField = 0xC020;  ///< 3 values, a.u.
/// Mask that removes the format and coordinate-system bits.
constexpr std::uint16_t TypeMask = 0xFFF0;
}

/// Numeric formats of the low two bits of a data id.
enum class Precision : std::uint8_t
{
  Float32 = 0,
  Fixed1220 = 1,
  Fixed1632 = 2,
  Float64 = 3
};

/// One message.
struct Frame
{
  std::uint8_t bid = MasterBid;
  std::uint8_t mid = 0;
  std::vector<std::uint8_t> payload;
};

/// Encodes a frame (extended length when payload > 254 bytes). Throws
/// std::invalid_argument when the payload exceeds 65535 bytes.
std::vector<std::uint8_t> encode(const Frame& frame);
/// Checksum byte for bid, mid, the length byte(s) and the payload.
std::uint8_t checksum(const std::uint8_t* fromBid, std::size_t count);

/// What the parser and the MTData2 decoder counted (all since construction).
struct ParserStats
{
  std::uint64_t bytes = 0;         ///< bytes fed
  std::uint64_t frames = 0;        ///< frames with a valid checksum
  std::uint64_t badChecksum = 0;   ///< complete frames whose checksum failed
  std::uint64_t badLength = 0;     ///< declared length > MaxPayload or malformed extended length
  std::uint64_t truncated = 0;     ///< frames cut off (by finish(), or by a new preamble
                                   ///< detected inside a frame that then failed its checksum)
  std::uint64_t unknownMid = 0;    ///< valid frames with a MID this code does not handle
  std::uint64_t unknownDataId = 0; ///< MTData2 items with an unexpected data id (skipped)
  std::uint64_t malformedData = 0; ///< MTData2 payloads whose items overrun or have a wrong size
  std::uint64_t bytesSkipped = 0;  ///< bytes discarded while searching for a preamble
  /// Sum of the error counters (everything but bytes and frames).
  std::uint64_t errors() const
  {
    return badChecksum + badLength + truncated + unknownMid + unknownDataId + malformedData;
  }
  /// Adds another parser's counts (totals over devices or reconnections).
  ParserStats& operator+=(const ParserStats& o)
  {
    bytes += o.bytes;
    frames += o.frames;
    badChecksum += o.badChecksum;
    badLength += o.badLength;
    truncated += o.truncated;
    unknownMid += o.unknownMid;
    unknownDataId += o.unknownDataId;
    malformedData += o.malformedData;
    bytesSkipped += o.bytesSkipped;
    return *this;
  }
};

/// Incremental stream parser: feed any chunking of the byte stream (USB
/// transfers, file blocks); each complete valid frame is passed to the callback
/// once, in order. Holds at most one partial frame between calls.
class Parser
{
public:
  using Callback = std::function<void(const Frame&)>;
  explicit Parser(Callback onFrame);
  void feed(const std::uint8_t* data, std::size_t n);
  /// End of stream: a partial frame left over counts as truncated.
  void finish();
  const ParserStats& stats() const { return this->Stats; }
  ParserStats& stats() { return this->Stats; }

private:
  Callback OnFrame;
  std::vector<std::uint8_t> Pending;
  ParserStats Stats;
  void drain();
};

/// The contents of one MTData2 message this project uses. has* say which
/// items were present; values are converted to double (and orientation to ENU).
struct MTData2
{
  bool hasPacketCounter = false;
  std::uint16_t packetCounter = 0;
  bool hasSampleTimeFine = false;
  std::uint32_t sampleTimeFine = 0;
  bool hasQuaternion = false;
  std::array<double, 4> quaternion{ { 1, 0, 0, 0 } }; ///< w, x, y, z, sensor-to-ENU
  bool hasAcceleration = false;
  std::array<double, 3> acceleration{ { 0, 0, 0 } }; ///< m/s^2
  bool hasRateOfTurn = false;
  std::array<double, 3> rateOfTurn{ { 0, 0, 0 } }; ///< rad/s
  bool hasMagneticField = false;
  std::array<double, 3> magneticField{ { 0, 0, 0 } }; ///< a.u. (1 = field at calibration)
};

/// Decodes an MTData2 payload. Items with unknown ids are skipped and counted
/// in stats.unknownDataId; returns false (and counts malformedData, and sets
/// `error` to a sentence naming the offset) when an item overruns the payload
/// or has a size that does not match its id and precision.
bool decodeMTData2(const std::vector<std::uint8_t>& payload, MTData2& out, ParserStats& stats,
  std::string* error = nullptr);

/// Encodes an MTData2 payload with the present items in the given precision
/// (packet counter and sample time are integers). For emulators and tests.
std::vector<std::uint8_t> encodeMTData2(
  const MTData2& data, Precision precision = Precision::Float32);

/// SetOutputConfiguration payload: N x (uint16 data id, uint16 rate in Hz).
std::vector<std::uint8_t> encodeOutputConfiguration(
  const std::vector<std::pair<std::uint16_t, std::uint16_t>>& items);
/// Parses it back; false if the length is not a multiple of 4.
bool decodeOutputConfiguration(const std::vector<std::uint8_t>& payload,
  std::vector<std::pair<std::uint16_t, std::uint16_t>>& items);

/// Human-readable MID name ("MTData2", "0x7B"), for error messages.
std::string midName(std::uint8_t mid);

} // namespace xbus
} // namespace imu

#endif
