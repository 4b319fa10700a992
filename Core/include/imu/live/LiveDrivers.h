// SPDX-License-Identifier: BSD-3-Clause
// Two live drivers that need no hardware (imu/live/Live.h):
//
// SimulatedDriver: the virtual subject (imu/sim/VirtualSubject.h) as a base
//   station. The trial is simulated once at start(); a worker thread then, in
//   real time (or scaled by `speed`), encodes every sample of every sensor as
//   an XBus MTData2 frame (packet counter, sample time, quaternion,
//   acceleration, rate of turn, magnetic field; imu::xbus::encodeMTData2 +
//   encode) and decodes it back through one xbus::Parser per device and
//   decodeMTData2, exactly the path USB bytes take, before delivering it to
//   the sink. So values arrive with the precision of the chosen XBus format
//   (float32 by default) and every live test exercises the real decoder.
//   At the end of the trial it loops (the counters run on) or stops.
//   The magnetic field is sent in uT (magUnit() "uT"), not in the a.u. of a
//   real MTi: the virtual subject's field is known in uT.
//
// ReplayDriver: a Motion-BIDS recording (imu::bids::read) delivered row by
//   row at real or scaled speed; row r carries packet counter r mod 2^16, a
//   device without any value in a row sends nothing for it (a counter gap,
//   so the session marks it missing instead of inventing it).
//
// Pacing (both): sample k is due at start + k / (rate * speed) on the steady
// clock; the worker sleeps on a condition variable until the next sample is
// due (never longer than 20 ms, so stop() is prompt) and then delivers every
// sample due, devices interleaved per time step.
//
// Host time (both): every device's sample of one step carries the same
// Sample::hostTime, taken when the step begins (before its frames are
// encoded and decoded), like a base station that receives the packets of
// one instant together. The Assembler places a device's first sample by its
// host time, so stamping each device after the previous ones were decoded
// put late devices one row off whenever step 0 took longer than a row
// period (seen under ThreadSanitizer and on a loaded machine: the whole
// session then off by one row for those devices). Latency measured from
// this time includes the decoding.
#ifndef imu_LiveDrivers_h
#define imu_LiveDrivers_h

#include "imu/live/Live.h"
#include "imu/base/SignalTable.h"
#include "imu/sim/VirtualSubject.h"
#include "imu/live/xbus/XBus.h"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace imu
{
namespace live
{

/// The pacing worker the two drivers share: a thread delivering steps
/// 0, 1, 2, ... at `rate * speed` steps per second until the end of the
/// material (or forever with looping) or stop().
class PacedDriver : public Driver
{
public:
  ~PacedDriver() override;
  void start(Sink& sink) override;
  void stop() override;
  bool running() const override { return this->Running.load(); }
  std::vector<DeviceInfo> devices() const override { return this->Devices; }
  double rate() const override { return this->Rate; }
  DriverStats stats() const override;
  double timeScale() const override { return this->Speed; }
  /// Steps delivered so far (each step: one sample of every device).
  std::uint64_t stepsDelivered() const { return this->Steps.load(); }
  /// True once a non-looping driver has delivered its last step.
  bool finished() const { return this->Finished.load(); }

protected:
  PacedDriver() = default;
  /// Loads the material (throws DriverError); fills Devices and Rate.
  virtual void prepare() = 0;
  /// Number of steps in the material (> 0).
  virtual std::int64_t steps() const = 0;
  /// Delivers step `k` (k counts from 0 since start; the material row is
  /// k % steps()) of every device to sink.
  virtual void deliver(std::int64_t k, Sink& sink) = 0;
  /// Decoder / packet counters added to stats() (called under the stats lock).
  virtual void addStats(DriverStats& /*stats*/) const {}

  std::vector<DeviceInfo> Devices;
  double Rate = 0.0;
  double Speed = 1.0;
  bool Loop = false;
  mutable std::mutex StatsMutex; ///< guards the counters deliver() updates
  std::uint64_t Delivered = 0;   ///< samples delivered (under StatsMutex)

private:
  void run(Sink* sink);
  std::thread Worker;
  std::atomic<bool> Running{ false };
  std::atomic<bool> Finished{ false };
  std::atomic<std::uint64_t> Steps{ 0 };
  std::mutex WakeMutex;
  std::condition_variable Wake;
  bool StopRequested = false; ///< under WakeMutex
};

struct SimulatedOptions
{
  /// The trial (task, repetitions, seed, samplingRate = the station's rate...).
  sim::Options simulation;
  /// Real-time factor: stream seconds per wall-clock second (> 0).
  double speed = 1.0;
  /// At the end of the trial start it again (counters continue) or stop.
  bool loop = true;
  /// Send the true orientation as the XBus Quaternion item.
  bool sendOrientation = true;
  /// Number format of the MTData2 items (real MTi: float32).
  xbus::Precision precision = xbus::Precision::Float32;
  /// Progress of the simulation in start() (fraction in [0, 1]; return
  /// false to abort it, start() then throws DriverError).
  sim::ProgressFunction progress;
};

/// The virtual subject streamed through the XBus decoder (see top of file).
class SimulatedDriver : public PacedDriver
{
public:
  /// Simulates options.simulation at start() (throws DriverError for bad options).
  explicit SimulatedDriver(const SimulatedOptions& options);
  /// Streams a trial simulated beforehand (shared, e.g. by a benchmark's runs).
  SimulatedDriver(std::shared_ptr<const sim::Result> trial, const SimulatedOptions& options);
  ~SimulatedDriver() override;

  std::string name() const override { return "Simulated"; }
  std::string magUnit() const override { return "uT"; }
  /// The simulated trial (null before start() when constructed from options).
  std::shared_ptr<const sim::Result> trial() const { return this->Trial; }
  /// The decoder's counters, summed over devices.
  xbus::ParserStats decoderStats() const;

protected:
  void prepare() override;
  std::int64_t steps() const override { return this->Rows; }
  void deliver(std::int64_t k, Sink& sink) override;
  void addStats(DriverStats& stats) const override;

private:
  SimulatedOptions Options;
  std::shared_ptr<const sim::Result> Trial;
  std::int64_t Rows = 0;
  struct DeviceSignals
  {
    const Signal* acc = nullptr;
    const Signal* gyr = nullptr;
    const Signal* mag = nullptr;
    const Signal* ornt = nullptr;
  };
  std::vector<DeviceSignals> Signals;
  std::vector<std::unique_ptr<xbus::Parser>> Parsers; ///< one per device, worker thread only
  xbus::ParserStats Decoded;                          ///< summed counters, under StatsMutex
  std::uint64_t Undecodable = 0; ///< frames that failed decodeMTData2 or had another MID
  // Scratch of the worker thread.
  Sink* CurrentSink = nullptr;
  int CurrentDevice = 0;
  double StepTime = 0.0; ///< hostTime of the step being delivered (see top of file)
};

struct ReplayOptions
{
  std::string path;   ///< the _motion.tsv (or _channels.tsv) of the recording
  double speed = 1.0; ///< real-time factor (> 0)
  bool loop = false;  ///< at the end start again (counters continue) or stop
};

/// A Motion-BIDS recording delivered at real or scaled speed (see top of file).
class ReplayDriver : public PacedDriver
{
public:
  explicit ReplayDriver(const ReplayOptions& options);
  ~ReplayDriver() override;

  std::string name() const override { return "Replay"; }
  std::string magUnit() const override { return this->MagUnit; }
  /// The recording as read (empty before start()).
  const SignalTable& table() const { return this->Table; }

protected:
  void prepare() override;
  std::int64_t steps() const override { return static_cast<std::int64_t>(this->Table.rows()); }
  void deliver(std::int64_t k, Sink& sink) override;

private:
  ReplayOptions Options;
  SignalTable Table;
  std::string MagUnit = "uT";
  struct DeviceSignals
  {
    const Signal* acc = nullptr;
    const Signal* gyr = nullptr;
    const Signal* mag = nullptr;
    const Signal* ornt = nullptr;
  };
  std::vector<DeviceSignals> Signals;
};

} // namespace live
} // namespace imu

#endif
