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
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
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
  std::uint64_t NextFrame = 0;   ///< frame number of the next aux frame (worker only)
  double LastFrameHostTime = -1; ///< hostNow() of the last aux frame (worker only)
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
