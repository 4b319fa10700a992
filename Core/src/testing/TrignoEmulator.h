// SPDX-License-Identifier: BSD-3-Clause
// A Delsys Trigno Control Utility emulator on loopback, for the tests, the
// benchmarks and the imu_trigno_emulator tool (library imu_testing; not one
// of the core's public headers).
#ifndef imu_TrignoEmulator_h
#define imu_TrignoEmulator_h

#include "imu/live/trigno/Trigno.h"

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace imu
{
namespace live
{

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
  /// The IM layout's 9 values of a slot in frame k: acc (g), gyro (deg/s), mag (uT).
  using ImuGenerator = std::function<std::array<float, 9>(std::uint64_t frame, int sensor)>;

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
    /// What the aux port streams: the legacy accelerometer frames (3 floats per sensor,
    /// from `generator`) or the IM frames of Trigno IM / Avanti sensors (9 floats per
    /// sensor, from `imuGenerator`).
    TrignoAuxLayout layout = TrignoAuxLayout::Accelerometer;
    /// Default (defaultImuValue): acc as `generator`'s default, gyro = (sensor / 4,
    /// -(k mod 64) / 8, 1) deg/s, mag = (20, sensor, -40) uT (all exact in float).
    ImuGenerator imuGenerator;
  };

  TrignoEmulator();
  explicit TrignoEmulator(Config config);
  ~TrignoEmulator();
  TrignoEmulator(const TrignoEmulator&) = delete;
  TrignoEmulator& operator=(const TrignoEmulator&) = delete;

  /// The default generator (see Config::generator).
  static std::array<float, 3> defaultValue(std::uint64_t frame, int sensor);
  /// The default IM generator (see Config::imuGenerator).
  static std::array<float, 9> defaultImuValue(std::uint64_t frame, int sensor);
  /// The virtual subject (imu::sim, the thesis's task A with `repetitions`, sensor errors
  /// of its defaults, seed 2017) at `rate`: slot n carries the n-th of the thesis's
  /// tracked points (the driver's default mapping), frame k sample k of the trial, which
  /// repeats from its start after its end.
  static ImuGenerator virtualSubject(double rate, int repetitions = 10);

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
