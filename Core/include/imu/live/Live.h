// SPDX-License-Identifier: BSD-3-Clause
// Live streaming from a base station: the interface every driver implements
// (USB XBus, Delsys Trigno over TCP, simulated, replay), the sample they
// deliver, and the assembler that aligns several sensors' samples into the
// rows of the data contract (imu/base/SignalTable.h). VTK-free; the ParaView live
// source (Sources/vtkIMUBaseStation) is a thin adapter over imu::live.
//
// Threads: a driver delivers samples from its own worker thread(s) to a Sink;
// the Sink must be thread-safe (LiveSession's is). start() returns once the
// devices are configured and streaming (or throws DriverError); stop() joins
// every worker thread and may be called more than once.
//
// Time: hostTime is seconds on std::chrono::steady_clock at the moment the
// bytes arrived (used for latency figures and to place a device that joins
// late); the sample's position in the session is its sample index, derived
// from the device's own counter so a lost packet leaves a gap (marked as
// missing, never invented).
#ifndef imu_Live_h
#define imu_Live_h

#include "imu/base/Error.h"
#include "imu/live/xbus/XBus.h"

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace imu
{
namespace live
{

/// Seconds on the steady clock (the hostTime of samples and events).
double hostNow();

/// One tracked point as the driver found it.
struct DeviceInfo
{
  std::string id;    ///< stable device id, e.g. the XBus device id "037004F2" or "trigno3"
  std::string point; ///< tracked-point name in the output (default: from the mapping, else the id)
  std::string product; ///< e.g. "MTi-30", "Trigno Avanti", "virtual"
};

/// One sample of one device. has* say which signals the device sent.
struct Sample
{
  int device = 0;          ///< index into the driver's devices()
  double hostTime = 0.0;   ///< arrival, hostNow() seconds
  bool hasCounter = false; ///< counter below is the device's packet counter
  std::uint32_t counter = 0;
  std::uint32_t counterModulo = 65536; ///< counter wraps at this value (XBus: 2^16)
  bool hasAcc = false, hasGyr = false, hasMag = false, hasQuat = false;
  std::array<double, 3> acc{ { 0, 0, 0 } }; ///< m/s^2, sensor axes
  std::array<double, 3> gyr{ { 0, 0, 0 } }; ///< rad/s
  std::array<double, 3> mag{ { 0, 0, 0 } }; ///< uT or the device's unit (DriverInfo::magUnit)
  std::array<double, 4> quat{ { 1, 0, 0,
    0 } }; ///< w, x, y, z, sensor-to-ENU (device's own estimate)
};

/// Something the user must hear about (shown as a warning in ParaView).
struct Event
{
  enum class Kind
  {
    Info,
    DeviceLost,     ///< a device disappeared (unplugged, I/O error)
    DeviceRejoined, ///< a lost device is streaming again
    /// A lost device (or a device that may be one) is back on the bus but its
    /// handshake failed (e.g. it stopped answering mid-way); retried, said once.
    RejoinFailed,
    Timeout,     ///< a device sent nothing for the stall timeout
    PacketError, ///< malformed / bad-checksum / unknown packets were skipped (counts in message)
    Error,       ///< the stream cannot go on
    /// The recording (or raw capture) could not be written (disk full, file-size
    /// limit, I/O error); streaming goes on, rows are held or counted (LiveSession.h).
    RecordingFault,
    RecordingResumed, ///< the recording is written again after a RecordingFault (what was lost in
                      ///< message)
    /// Samples that reached the session but not the window and the recording:
    /// the queue overflowed (the consumer did not poll for about 2 s of
    /// stream) or a sample came later than MaxLag (counts in message).
    SamplesLost
  };
  Kind kind = Kind::Info;
  int device = -1; ///< -1: the whole station
  double hostTime = 0.0;
  std::string message;
};
const char* eventKindName(Event::Kind kind);

/// The Sample of one decoded XBus MTData2 message (packet counter modulo
/// 2^16, the signals it carried); one conversion for the USB driver, the
/// simulated station and the capture reader.
Sample sampleFromMTData2(const xbus::MTData2& m, int device, double hostTime);

/// Receives a driver's output; called from driver threads, must be thread-safe.
class Sink
{
public:
  virtual ~Sink() = default;
  virtual void onSample(const Sample& sample) = 0;
  virtual void onEvent(const Event& event) = 0;
  /// Raw bytes as received from a device (for raw captures); default ignores.
  virtual void onRawBytes(int /*device*/, const std::uint8_t* /*data*/, std::size_t /*n*/) {}
};

/// Counters a driver keeps (monotonic since start()).
struct DriverStats
{
  std::uint64_t samples = 0;      ///< samples delivered
  std::uint64_t packetErrors = 0; ///< packets skipped (bad checksum, length, id, truncated...)
  std::uint64_t counterGaps = 0;  ///< samples missing by the device counters
  std::uint64_t timeouts = 0;
  std::uint64_t deviceLosses = 0;
};

/// Thrown by start() when the station cannot stream (no device, refused
/// configuration, connection refused...). what() is the user-facing sentence.
class DriverError : public imu::Error
{
public:
  using imu::Error::Error;
};

class Driver
{
public:
  virtual ~Driver() = default;
  /// "USB XBus", "Delsys Trigno", "Simulated", "Replay".
  virtual std::string name() const = 0;
  /// Configures and starts streaming into sink (which outlives the driver's
  /// streaming). Fills devices() before the first sample is delivered.
  virtual void start(Sink& sink) = 0;
  /// Stops streaming and joins the worker threads; idempotent.
  virtual void stop() = 0;
  virtual bool running() const = 0;
  /// The devices found by start(); fixed for the session (a device that comes
  /// back after a loss keeps its index).
  virtual std::vector<DeviceInfo> devices() const = 0;
  /// Nominal sampling rate of every device (Hz).
  virtual double rate() const = 0;
  /// Unit of Sample::mag ("uT" or "a.u.").
  virtual std::string magUnit() const { return "uT"; }
  virtual DriverStats stats() const = 0;
  /// Stream seconds per host second of Sample::hostTime: 1 for hardware,
  /// the real-time factor of a simulated or replayed stream.
  virtual double timeScale() const { return 1.0; }
};

/// Aligns the samples of several devices into rows: row r is at time r / rate
/// from the session start. A device's first sample goes to the row of its
/// arrival (hostTime - session start); later samples follow its counter
/// (unwrapped modulo counterModulo), so a counter gap leaves missing (NaN)
/// cells for that device only. Devices without counters take consecutive rows.
/// A row is complete when every device that is not lost has passed it, or when
/// the newest device is more than maxLagRows ahead (the laggards' cells are
/// then missing and a late sample for such a row is dropped and counted).
/// Not thread-safe: the owner serialises calls.
class Assembler
{
public:
  struct Row
  {
    std::int64_t index = 0;                  ///< sample index in the session (time = index / rate)
    std::vector<std::array<double, 9>> data; ///< per device: acc, gyr, mag (NaN when missing)
    std::vector<std::array<double, 4>> quat; ///< per device: device orientation (NaN when missing)
  };
  Assembler(int devices, double rate, double sessionStartHostTime, std::int64_t maxLagRows);
  /// Stream seconds per host second (Driver::timeScale), for placing samples
  /// by arrival and judging counter steps against it; 1 by default.
  void setTimeScale(double streamSecondsPerHostSecond);
  /// Places a sample in its row. Throws std::length_error (the sample not placed) when its row
  /// would make more than maxPendingCells() cells (rows x devices) wait.
  void add(const Sample& sample);
  /// Bound on the cells (pending rows x devices) that may wait for completion: a reader of a
  /// file sets what the file's bytes can fill, so a damaged counter cannot make it allocate
  /// far more (unbounded by default; live rows complete after maxLagRows).
  void setMaxPendingCells(std::uint64_t cells) { this->MaxPendingCells = cells; }
  std::uint64_t maxPendingCells() const { return this->MaxPendingCells; }
  /// Marks a device lost (rows no longer wait for it) or back.
  void setLost(int device, bool lost);
  /// Moves the completed rows (in increasing index) to out; returns how many.
  std::size_t takeCompleted(std::vector<Row>& out);
  /// Completes every pending row (end of stream).
  std::size_t flush(std::vector<Row>& out);
  std::uint64_t missingCells() const { return this->Missing; }
  std::uint64_t lateSamples() const { return this->Late; }
  std::uint64_t gapSamples() const { return this->Gaps; }

private:
  struct DeviceState;
  int Devices;
  double Rate;
  double Start;
  std::int64_t MaxLag;
  double TimeScale = 1.0;
  std::vector<std::shared_ptr<DeviceState>> State;
  std::vector<Row> Pending; ///< rows from NextRow on, in order
  std::int64_t NextRow = 0; ///< first row not yet taken
  std::uint64_t Missing = 0, Late = 0, Gaps = 0;
  std::uint64_t MaxPendingCells = std::numeric_limits<std::uint64_t>::max();
  Row& rowAt(std::int64_t index);
  std::size_t take(std::vector<Row>& out, std::int64_t upTo);
};

} // namespace live
} // namespace imu

#endif
