// SPDX-License-Identifier: BSD-3-Clause
// Delsys Trigno (the hardware of the seed thesis) as a live driver, and a
// loopback emulator of its server for tests and demos.
//
// The Trigno base station is not read over USB: Delsys' "Trigno Control
// Utility" (TCU, Windows) serves its data over TCP, written here by hand
// (no packaged library speaks it). Public facts used (Delsys' SDK user guide
// as quoted by public clients: axopy/pytrigno, BiRDLab-UMinho/trignoclient,
// louisgevers/delsys-trigno-client, BCI2000's DelsysTrigno module):
// - command port 50040: ASCII commands terminated by CR LF CR LF; every reply
//   is terminated the same way. On connect the server sends a greeting,
//   "Delsys Trigno System Digital Protocol Version 3.6.0" (BCI2000 checks
//   this prefix). START and STOP answer "OK"; QUIT answers "BYE"; an unknown
//   command answers "INVALID COMMAND".
// - queries: "SENSOR n PAIRED?" (YES / NO, n = 1..16), "SENSOR n TYPE?" (one
//   letter), "FRAME INTERVAL?" (seconds, 0.0135 on a legacy system) and
//   "MAX SAMPLES AUX?" (auxiliary samples per frame, 2), so the auxiliary rate
//   is 2 / 0.0135 = 148.148 Hz ("about 148.1 Hz", pytrigno);
//   "ENDIAN BIG" / "ENDIAN LITTLE" set the byte order of the data ports;
//   "BACKWARDS COMPATIBILITY ON" and "UPSAMPLE OFF" keep the legacy layout of
//   the data ports on newer (Avanti) systems.
// - data ports: IEEE float32 values, little-endian by default (pytrigno reads
//   them with struct '<f'), one frame after another with no header, counter or
//   checksum; "always process bytes in multiples of (channels on the port) x
//   4 bytes" (SDK guide). EMG port 50041: 16 floats per frame (V). Auxiliary
//   port 50042: 16 sensors x 3 floats (accelerometer x, y, z in g, pytrigno).
//   Newer IMU modes use ports 50043/50044 with mode-dependent layouts (not
//   used here: the driver pins the legacy layout).
// Decided here where the facts stop: the driver sends ENDIAN LITTLE and
// requires OK; it tolerates an "INVALID" answer to BACKWARDS COMPATIBILITY /
// UPSAMPLE (servers older than those commands are always legacy) and to
// FRAME INTERVAL? / MAX SAMPLES AUX? (then the legacy 2 / 13.5 ms is assumed),
// each reported as Event::Info; any other unexpected answer is a DriverError
// naming the command and the answer.
// Trigno frames carry no counter: the driver numbers frames consecutively on
// a connection (TCP loses nothing), and after a reconnection it advances the
// frame number by the frames the elapsed host time accounts for, so the time
// the station was away is a counted gap (missing cells), never invented data.
#ifndef imu_Trigno_h
#define imu_Trigno_h

#include "imu/base/Constants.h"
#include "imu/live/Live.h"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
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
/// An accelerometer value beyond this magnitude (g) cannot come from a Trigno
/// sensor (their widest range is +-16 g): the sample is counted as a packet
/// error and dropped.
constexpr double TrignoMaxAccG = 64.0;

struct TrignoOptions
{
  std::string host = "127.0.0.1";
  int commandPort = 50040;
  int auxPort = 50042;
  /// EMG port; 0 (default) leaves it unconnected. When set, its frames are
  /// read and discarded (the data contract has no EMG signal yet) so that the
  /// server never blocks on a full socket.
  int emgPort = 0;
  /// Sensor slots to stream (1..16); empty: every slot the server reports paired.
  std::vector<int> sensors;
  /// "id=point" entries separated by commas or semicolons, id being "trignoN"
  /// or "N"; unmapped sensors take the thesis's 16 points by order, else the id.
  std::string mapping;
  double connectTimeout = 2.0; ///< s, per TCP connection attempt
  double replyTimeout = 2.0;   ///< s, for the greeting and each command reply
  double stallTimeout = 1.0;   ///< s without a byte on the aux port: Event::Timeout
  double reconnectInterval = 0.5; ///< s between reconnection attempts
};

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
bool takeTrignoReply(std::string& buffer, std::string& reply, const std::string& what, const std::string& where);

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
 * frame (TrignoAuxFrameBytes) is numbered consecutively and gives one Sample
 * per slot (device = index in `slots`, counter = frame number modulo
 * TrignoFrameCounterModulo, acc in m/s^2); a slot whose three values are not
 * all finite and within TrignoMaxAccG counts as a packet error instead.
 * After rejoined(), the first frame's number is advanced by the frames the
 * host time since the last frame accounts for (a counted gap per slot).
 */
class TrignoAuxDecoder
{
public:
  /// `slots`: 1..16 each; `rate`: frames per second (> 0, finite).
  /// Throws std::invalid_argument otherwise.
  TrignoAuxDecoder(std::vector<int> slots, double rate);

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

private:
  std::vector<int> Slots;
  double Rate;
  std::vector<std::uint8_t> Pending;
  std::uint64_t NextFrame = 0;
  double LastFrameHostTime = -1.0;
  bool Rejoined = false;
};

/// Live driver for a Delsys Trigno system through its TCP server.
/// One device per active sensor slot (id "trignoN"); each auxiliary frame
/// gives one Sample per device: acceleration in m/s^2 (g x 9.80665), counter =
/// frame number. Disconnection: Event::DeviceLost (device -1, the whole
/// station) then reconnection attempts every reconnectInterval until stop();
/// back: Event::DeviceRejoined (device -1). No byte for stallTimeout:
/// Event::Timeout (once per stall). Every wait is bounded (poll with timeouts,
/// a wake pipe for stop()).
class TrignoDriver : public Driver
{
public:
  explicit TrignoDriver(TrignoOptions options = TrignoOptions());
  ~TrignoDriver() override;
  TrignoDriver(const TrignoDriver&) = delete;
  TrignoDriver& operator=(const TrignoDriver&) = delete;

  std::string name() const override { return "Delsys Trigno"; }
  void start(Sink& sink) override;
  void stop() override;
  bool running() const override;
  std::vector<DeviceInfo> devices() const override;
  double rate() const override;
  DriverStats stats() const override;

  const TrignoOptions& options() const { return this->Options; }
  /// Sensor slot (1..16) of each device, in device order.
  std::vector<int> sensorSlots() const;
  /// The server's greeting line (without the terminator).
  std::string greeting() const;
  /// Successful reconnections since start().
  std::uint64_t reconnections() const { return this->Reconnections.load(); }
  /// "host:port" as used in messages.
  std::string endpoint(int port) const;

private:
  struct Connection;
  void handshake(Connection& c, bool first);
  void worker();
  bool streamUntilLost(Connection& c);
  bool sleepInterruptible(double seconds);
  void emit(Event::Kind kind, const std::string& message);
  void closeAll(Connection& c);

  TrignoOptions Options;
  Sink* TheSink = nullptr;
  mutable std::mutex Mutex; ///< guards Devices, Slots, Greeting, Rate
  std::mutex StartStop;     ///< serialises start() and stop()
  std::vector<DeviceInfo> Devices;
  std::vector<int> Slots;
  std::string Greeting;
  double Rate = 0.0;
  std::unique_ptr<Connection> Conn;
  std::thread Worker;
  std::atomic<bool> Running{ false };
  std::atomic<bool> StopRequested{ false };
  int WakePipe[2] = { -1, -1 };
  std::atomic<std::uint64_t> Samples{ 0 }, PacketErrors{ 0 }, CounterGaps{ 0 }, Timeouts{ 0 },
    DeviceLosses{ 0 }, Reconnections{ 0 };
  /// The aux stream's decoder (frame numbers across reconnections); made by
  /// start() after the first handshake, then used by the worker only.
  std::unique_ptr<TrignoAuxDecoder> Aux;
};

/// A loopback server that speaks the Trigno command protocol and streams
/// deterministic auxiliary frames, with fault injection. For tests, demos and
/// benchmarks: no Trigno hardware needed.
///
/// Ports are chosen by the OS (127.0.0.1, ephemeral) and reported by the
/// accessors. One thread serves everything (poll); it sends frame k at
/// startTime + k / rate (k counts frames of the whole session, across
/// reconnections; frames due while no client is streaming are skipped, as a
/// real station's would be lost). A stall pauses the frame clock (frames
/// resume with the next number). Unpaired slots send zeros. The EMG port, when
/// a client connects to it, carries one frame of 16 zeros per auxiliary frame
/// (enough to exercise a client that drains it; not the real EMG rate).
/// Commands answered: START, STOP, QUIT, SENSOR n PAIRED? / TYPE?,
/// FRAME INTERVAL? (2 / rate), MAX SAMPLES AUX? (2), ENDIAN LITTLE / BIG,
/// ENDIANNESS?, BACKWARDS COMPATIBILITY ON / OFF, UPSAMPLE ON / OFF, MASTER,
/// MASTER?; anything else: INVALID COMMAND. A new connection on a port
/// replaces the previous one; dropping closes all three.
///
/// Use (a demo or benchmark without hardware):
///   imu::live::TrignoEmulator::Config cfg;
///   cfg.paired = { 1, 2, 3, 4 };
///   cfg.rate = 1000.0;                        // any rate; 148.148 Hz by default
///   imu::live::TrignoEmulator emulator(cfg);  // serving from here on
///   imu::live::TrignoDriver driver(emulator.options());
///   driver.start(sink);                       // ... driver.stop();
class TrignoEmulator
{
public:
  /// Value of a slot's accelerometer (g) in frame k; sensor is 1..16.
  using Generator = std::function<std::array<float, 3>(std::uint64_t frame, int sensor)>;

  struct Config
  {
    std::set<int> paired{ 1, 2, 3 }; ///< slots answering PAIRED? YES
    double rate = 148.148148148148;  ///< aux frames per second
    char sensorType = 'D';           ///< answer to SENSOR n TYPE?
    bool bigEndian = false;          ///< initial byte order (ENDIAN changes it)
    /// An older server: INVALID COMMAND to FRAME INTERVAL?, MAX SAMPLES AUX?,
    /// BACKWARDS COMPATIBILITY and UPSAMPLE (streams at `rate` all the same).
    bool legacy = false;
    /// Default: x = (k mod 4096) / 64, y = sensor / 16, z = -1 (all exact in float).
    Generator generator;
  };

  TrignoEmulator();
  explicit TrignoEmulator(Config config);
  ~TrignoEmulator();
  TrignoEmulator(const TrignoEmulator&) = delete;
  TrignoEmulator& operator=(const TrignoEmulator&) = delete;

  /// The default generator (see Config::generator).
  static std::array<float, 3> defaultValue(std::uint64_t frame, int sensor);

  int commandPort() const { return this->CommandPort; }
  int auxPort() const { return this->AuxPort; }
  int emgPort() const { return this->EmgPort; }
  /// Driver options pointing at this emulator.
  TrignoOptions options() const;

  /// Faults (may be set before or while streaming; each fires once):
  /// close every client connection right after frame n has been sent.
  void dropAfterFrames(std::uint64_t n);
  /// send nothing for `seconds` after frame n (the frame clock pauses).
  void stallAfterFrames(std::uint64_t n, double seconds);
  /// after frame n, send only the first `bytes` bytes of frame n + 1, then
  /// close every client connection (a truncated frame).
  void shortFrameAfter(std::uint64_t n, std::size_t bytes);
  /// answer the next command that starts with `prefix` with garbage bytes.
  void garbageReplyTo(const std::string& prefix);
  /// stop accepting: the listening sockets are closed (connections refused).
  void refuseConnections();

  /// Frames sent (the number of the next frame).
  std::uint64_t framesSent() const { return this->FramesSent.load(); }
  /// Commands received, in order (without terminator).
  std::vector<std::string> commands() const;
  /// Command connections accepted so far.
  int commandConnections() const { return this->CommandConnections.load(); }
  bool streaming() const { return this->Streaming.load(); }

private:
  void serve();
  void wake();

  Config Cfg;
  int CommandListen = -1, AuxListen = -1, EmgListen = -1;
  int CommandPort = 0, AuxPort = 0, EmgPort = 0;
  int WakePipe[2] = { -1, -1 };
  std::thread Thread;
  std::atomic<bool> Quit{ false };
  std::atomic<bool> Streaming{ false };
  std::atomic<std::uint64_t> FramesSent{ 0 };
  std::atomic<int> CommandConnections{ 0 };
  mutable std::mutex Mutex; ///< guards the fault settings and Commands
  std::vector<std::string> Commands;
  std::uint64_t DropAfter = UINT64_MAX;
  std::uint64_t StallAfter = UINT64_MAX;
  double StallSeconds = 0.0;
  std::uint64_t ShortAfter = UINT64_MAX;
  std::size_t ShortBytes = 0;
  std::string GarbagePrefix;
  bool Refuse = false;
};

} // namespace live
} // namespace imu

#endif
