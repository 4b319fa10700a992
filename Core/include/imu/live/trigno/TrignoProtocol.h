// SPDX-License-Identifier: BSD-3-Clause
// The Delsys Trigno server protocol without sockets: the command-port replies,
// the handshake's answers and the auxiliary frames, as bytes in and values
// out. TrignoDriver (imu/live/trigno/Trigno.h) sends every byte the server
// sends it through these, so the byte handling is tested and fuzzed
// (Testing/Fuzz) without a server, the driver itself only moves bytes, and a
// recorded Trigno stream can be decoded like an XBus capture. The protocol's
// facts and the decisions taken where they stop are listed in Trigno.h.
#ifndef imu_TrignoProtocol_h
#define imu_TrignoProtocol_h

#include "imu/base/Constants.h"
#include "imu/live/Live.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace imu
{
namespace live
{

/// Standard gravity (CGPM 1901, exact): the Trigno accelerometers report g.
constexpr double TrignoStandardGravity = kStandardGravity;
/// Sensor slots of a Trigno base station.
constexpr int TrignoSlots = 16;
/// Floats per frame on the auxiliary (accelerometer) port: 16 sensors x 3.
constexpr int TrignoAuxFloats = 3 * TrignoSlots;
/// Floats per frame on the EMG port: one per sensor.
constexpr int TrignoEmgFloats = TrignoSlots;

/// What a sensor sends on the auxiliary port the driver reads.
enum class TrignoAuxLayout
{
  /// Legacy auxiliary port 50042: accelerometer x, y, z (g) per sensor.
  Accelerometer,
  /// IM auxiliary port 50044 (Trigno IM and Avanti sensors): 9 floats per sensor,
  /// accelerometer x, y, z (g), gyroscope x, y, z (deg/s), magnetometer x, y, z (uT).
  IMU
};
/// Floats per sensor in a layout (3 or 9).
constexpr int trignoAuxFloatsPerSensor(TrignoAuxLayout l)
{
  return l == TrignoAuxLayout::IMU ? 9 : 3;
}
/// The SDK's default port of each layout (50042, 50044).
constexpr int trignoDefaultAuxPort(TrignoAuxLayout l)
{
  return l == TrignoAuxLayout::IMU ? 50044 : 50042;
}
/// Bytes of one auxiliary frame in a layout.
constexpr std::size_t trignoAuxFrameBytes(TrignoAuxLayout l)
{
  return 4u * static_cast<std::size_t>(TrignoSlots * trignoAuxFloatsPerSensor(l));
}
/// A rate of turn beyond this (deg/s) or a field beyond this (uT) cannot come from a
/// Trigno IM sensor (+-2000 deg/s at most; the earth's field is about 50 uT): the sample
/// is counted as a packet error and dropped.
constexpr double TrignoMaxGyroDps = 4000.0;
constexpr double TrignoMaxMagUT = 10000.0;
/// An accelerometer value beyond this magnitude (g) cannot come from a Trigno
/// sensor (their widest range is +-16 g): the sample is counted as a packet
/// error and dropped.
constexpr double TrignoMaxAccG = 64.0;

/// Parses a mapping list ("trigno3=pelvis, 4=sternum"); keys are sensor slots.
/// Throws DriverError naming the malformed entry.
std::vector<std::pair<int, std::string>> parseTrignoMapping(const std::string& mapping);

// ---------------------------------------------------------------------------
// The protocol without sockets. TrignoDriver sends every byte the server
// sends it through these (the command-port replies, the handshake's answers,
// the auxiliary frames), so that the byte handling is tested and fuzzed
// (Testing/Fuzz) without a server, and the driver itself only moves bytes.

/// Ends every command and every reply on the command port.
constexpr const char* TrignoTerminator = "\r\n\r\n";
/// The start of the server's greeting.
constexpr const char* TrignoGreetingPrefix = "Delsys Trigno System Digital Protocol Version";
/// Longest reply accepted (bytes before the terminator).
constexpr std::size_t TrignoMaxReplyBytes = 64 * 1024;
/// Bytes of one auxiliary frame (TrignoAuxFloats float32 values).
constexpr std::size_t TrignoAuxFrameBytes = 4 * TrignoAuxFloats;
/// Bytes of one EMG frame.
constexpr std::size_t TrignoEmgFrameBytes = 4 * TrignoEmgFloats;
/// Modulo of the frame numbers given to Sample::counter (2^31 frames: 168
/// days at 148 Hz).
constexpr std::uint32_t TrignoFrameCounterModulo = 0x80000000u;

/// Takes the first complete reply out of `buffer` (received command-port
/// bytes): the bytes before the first terminator go to `reply`, and they and
/// the terminator leave `buffer`. False when no reply is complete yet. A reply
/// longer than TrignoMaxReplyBytes throws DriverError naming `what` (the
/// command answered) and `where` (host:port), whether its terminator has
/// arrived or not, so the outcome never depends on how the bytes were split.
bool takeTrignoReply(
  std::string& buffer, std::string& reply, const std::string& what, const std::string& where);

/// A reply without surrounding white space (spaces, tabs, CR, LF).
std::string trimTrignoReply(const std::string& reply);

/// What the handshake learnt from the server.
struct TrignoSetup
{
  std::vector<int> slots;         ///< sensor slots streamed (1..16), in device order
  std::vector<std::string> types; ///< the server's sensor type of each slot
  double rate = 0.0;              ///< auxiliary samples per second (1..10000)
  std::vector<std::string> notes; ///< fallbacks taken for an older server (Event::Info)
};

/**
 * The handshake's conversation once the command port is connected:
 * checks `greeting` (the first reply), then asks through `ask` (sends one
 * command, returns its reply trimmed) whether the slots are paired (every
 * slot when `slots` is empty: the paired ones are streamed, at least one;
 * else exactly `slots`, each of which must be paired), their types, sets
 * ENDIAN LITTLE, BACKWARDS COMPATIBILITY ON and UPSAMPLE OFF, asks FRAME
 * INTERVAL? and MAX SAMPLES AUX? (the legacy 2 samples per 13.5 ms when the
 * server does not know them), calls `beforeStart` with what it learnt (the
 * driver checks the rate and connects the data ports there) and sends START.
 * An answer that does not fit throws DriverError naming `where`, the command
 * and the answer; `ask` and `beforeStart` may throw as well.
 */
TrignoSetup negotiateTrigno(const std::string& greeting, const std::vector<int>& slots,
  const std::function<std::string(const std::string&)>& ask,
  const std::function<void(const TrignoSetup&)>& beforeStart, const std::string& where);

/// The devices of a setup: id "trignoN", product "Trigno sensor type T",
/// point from `mapping` (parseTrignoMapping), else the thesis's points by
/// order, else the id. Throws DriverError for a malformed mapping.
std::vector<DeviceInfo> trignoDevices(const TrignoSetup& setup, const std::string& mapping);

/**
 * The auxiliary port's byte stream as Samples, in any chunking. Every whole
 * frame (trignoAuxFrameBytes(layout)) is numbered consecutively and gives one Sample
 * per slot (device = index in `slots`, counter = frame number modulo
 * TrignoFrameCounterModulo, acc in m/s^2; in the IMU layout also gyr in rad/s and mag
 * in uT); a slot whose values are not all finite and within TrignoMaxAccG (and
 * TrignoMaxGyroDps, TrignoMaxMagUT) counts as a packet error instead.
 * After rejoined(), the first frame's number is advanced by the frames the
 * host time since the last frame accounts for (a counted gap per slot).
 */
class TrignoAuxDecoder
{
public:
  /// `slots`: 1..16 each; `rate`: frames per second (> 0, finite).
  /// Throws std::invalid_argument otherwise.
  TrignoAuxDecoder(
    std::vector<int> slots, double rate, TrignoAuxLayout layout = TrignoAuxLayout::Accelerometer);

  /// What one feed() counted.
  struct Counts
  {
    std::uint64_t frames = 0;       ///< whole frames decoded
    std::uint64_t samples = 0;      ///< Samples given to onSample
    std::uint64_t packetErrors = 0; ///< slots skipped for implausible values
    std::uint64_t counterGaps = 0;  ///< samples missing across a rejoin
  };
  /// Bytes that arrived at host time `now` (seconds, live::hostNow()).
  /// onSample may throw; the frame being decoded is then lost.
  Counts feed(const std::uint8_t* data, std::size_t n, double now,
    const std::function<void(const Sample&)>& onSample);
  /// The connection ended: forgets a partial frame and returns its size (0: none).
  std::size_t dropPartial();
  /// The connection is back (see the class comment); no effect before the first frame.
  void rejoined();
  std::size_t pendingBytes() const { return this->Pending.size(); }
  /// Number of the next frame.
  std::uint64_t nextFrame() const { return this->NextFrame; }
  const std::vector<int>& slots() const { return this->Slots; }
  TrignoAuxLayout layout() const { return this->Layout; }

private:
  std::vector<int> Slots;
  double Rate;
  TrignoAuxLayout Layout;
  std::size_t FrameBytes;
  std::vector<std::uint8_t> Pending;
  std::uint64_t NextFrame = 0;
  double LastFrameHostTime = -1.0;
  bool Rejoined = false;
};

/// The float32 at p (4 bytes) in the data ports' byte order.
float decodeTrignoFloat(const std::uint8_t* p, bool bigEndian);
/// Appends f as 4 bytes in that byte order (what a server sends).
void appendTrignoFloat(float f, bool bigEndian, std::string& out);

} // namespace live
} // namespace imu

#endif
