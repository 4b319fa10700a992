// SPDX-License-Identifier: BSD-3-Clause
#include "imu/live/LiveDrivers.h"

#include "imu/io/MotionBIDS.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <exception>
#include <limits>
#include <set>
#include <stdexcept>

namespace imu
{
namespace live
{

// ---------------------------------------------------------------------------
// PacedDriver

PacedDriver::~PacedDriver()
{
  this->stop();
}

void PacedDriver::start(Sink& sink)
{
  if (this->Running.load())
  {
    throw DriverError(this->name() + " driver: already streaming");
  }
  if (this->Worker.joinable())
  {
    this->Worker.join(); // a finished, non-looping run
  }
  if (!(this->Speed > 0.0) || !std::isfinite(this->Speed))
  {
    throw DriverError(this->name() + " driver: the speed factor must be a positive number");
  }
  this->prepare();
  if (this->steps() <= 0 || !(this->Rate > 0.0) || this->Devices.empty())
  {
    throw DriverError(this->name() + " driver: nothing to stream (no samples or no device)");
  }
  {
    std::lock_guard<std::mutex> lock(this->StatsMutex);
    this->Delivered = 0;
  }
  {
    std::lock_guard<std::mutex> lock(this->WakeMutex);
    this->StopRequested = false;
  }
  this->Steps = 0;
  this->Finished = false;
  this->Running = true;
  this->Worker = std::thread(&PacedDriver::run, this, &sink);
}

void PacedDriver::stop()
{
  {
    std::lock_guard<std::mutex> lock(this->WakeMutex);
    this->StopRequested = true;
  }
  this->Wake.notify_all();
  if (this->Worker.joinable())
  {
    this->Worker.join();
  }
  this->Running = false;
}

DriverStats PacedDriver::stats() const
{
  std::lock_guard<std::mutex> lock(this->StatsMutex);
  DriverStats s;
  s.samples = this->Delivered;
  this->addStats(s);
  return s;
}

void PacedDriver::run(Sink* sink)
{
  using clock = std::chrono::steady_clock;
  const double stepSeconds = 1.0 / (this->Rate * this->Speed);
  const std::int64_t total = this->steps();
  const auto t0 = clock::now();
  std::int64_t k = 0;
  try
  {
    for (;;)
    {
      {
        std::lock_guard<std::mutex> lock(this->WakeMutex);
        if (this->StopRequested)
        {
          break;
        }
      }
      // Every step whose due time has passed: k * stepSeconds <= elapsed.
      const double elapsed = std::chrono::duration<double>(clock::now() - t0).count();
      std::int64_t due = static_cast<std::int64_t>(std::floor(elapsed / stepSeconds)) + 1;
      if (!this->Loop)
      {
        due = std::min(due, total);
      }
      // Deliver in chunks so a stop request is seen within a few ms even
      // when a scaled run is far behind.
      const std::int64_t chunkEnd = std::min(due, k + 4096);
      for (; k < chunkEnd; ++k)
      {
        this->deliver(k, *sink);
        this->Steps.fetch_add(1);
      }
      if (!this->Loop && k >= total)
      {
        Event e;
        e.kind = Event::Kind::Info;
        e.hostTime = hostNow();
        e.message =
          this->name() + ": end of the material after " + std::to_string(total) + " samples";
        sink->onEvent(e);
        this->Finished = true;
        break;
      }
      if (k < due)
      {
        continue; // still behind: next chunk
      }
      const auto next = t0 +
        std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(k * stepSeconds));
      const auto cap = clock::now() + std::chrono::milliseconds(20);
      std::unique_lock<std::mutex> lock(this->WakeMutex);
      this->Wake.wait_until(lock, std::min(next, cap), [this] { return this->StopRequested; });
    }
  }
  catch (const std::exception& ex)
  {
    Event e;
    e.kind = Event::Kind::Error;
    e.hostTime = hostNow();
    e.message = this->name() + " driver stopped: " + ex.what();
    sink->onEvent(e);
  }
  this->Running = false;
}

// ---------------------------------------------------------------------------
// SimulatedDriver

namespace
{
bool finiteRow(const Signal* s, std::size_t row)
{
  if (!s)
  {
    return false;
  }
  for (int c = 0; c < s->components(); ++c)
  {
    if (!std::isfinite(s->at(row, c)))
    {
      return false;
    }
  }
  return true;
}
} // namespace

SimulatedDriver::SimulatedDriver(const SimulatedOptions& options)
  : Options(options)
{
  this->Speed = options.speed;
  this->Loop = options.loop;
}

SimulatedDriver::SimulatedDriver(
  std::shared_ptr<const sim::Result> trial, const SimulatedOptions& options)
  : Options(options)
  , Trial(std::move(trial))
{
  this->Speed = options.speed;
  this->Loop = options.loop;
}

SimulatedDriver::~SimulatedDriver()
{
  this->stop(); // before the members deliver() uses go away
}

void SimulatedDriver::prepare()
{
  if (!this->Trial)
  {
    try
    {
      this->Trial = std::make_shared<const sim::Result>(
        sim::simulate(this->Options.simulation, this->Options.progress));
    }
    catch (const std::exception& ex)
    {
      throw DriverError(std::string("Simulated driver: cannot simulate the trial: ") + ex.what());
    }
  }
  const sim::Result& r = *this->Trial;
  this->Rows = static_cast<std::int64_t>(r.imu.rows());
  this->Rate = r.imu.samplingFrequency;
  this->Devices.clear();
  this->Signals.clear();
  // The tracked points in the order of the simulation's IMU table.
  std::vector<std::string> points;
  std::set<std::string> seen;
  for (const auto& s : r.imu.signals)
  {
    if (seen.insert(s.point).second)
    {
      points.push_back(s.point);
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    DeviceInfo d;
    char id[16];
    std::snprintf(id, sizeof(id), "sim%02u", static_cast<unsigned>(i));
    d.id = id;
    d.point = points[i];
    d.product = "virtual";
    this->Devices.push_back(d);
    DeviceSignals ds;
    ds.acc = r.imu.find(points[i] + "_ACCEL");
    ds.gyr = r.imu.find(points[i] + "_GYRO");
    ds.mag = r.imu.find(points[i] + "_MAGN");
    ds.ornt = this->Options.sendOrientation ? r.orientation.find(points[i] + "_ORNT") : nullptr;
    if (ds.ornt && r.orientation.rows() != r.imu.rows())
    {
      ds.ornt = nullptr;
    }
    this->Signals.push_back(ds);
  }
  // One parser per device, as each USB device is its own byte stream. The
  // callback decodes MTData2 into a Sample and hands it to the sink.
  this->Parsers.clear();
  {
    std::lock_guard<std::mutex> lock(this->StatsMutex);
    this->Decoded = xbus::ParserStats();
    this->Undecodable = 0;
  }
  for (std::size_t i = 0; i < this->Devices.size(); ++i)
  {
    const int device = static_cast<int>(i);
    this->Parsers.push_back(std::make_unique<xbus::Parser>(
      [this, device](const xbus::Frame& f)
      {
        if (f.mid != xbus::mid::MTData2)
        {
          std::lock_guard<std::mutex> lock(this->StatsMutex);
          ++this->Undecodable;
          return;
        }
        xbus::MTData2 m;
        xbus::ParserStats& ps = this->Parsers[device]->stats();
        if (!xbus::decodeMTData2(f.payload, m, ps))
        {
          std::lock_guard<std::mutex> lock(this->StatsMutex);
          ++this->Undecodable;
          return;
        }
        // One time for the whole step (see LiveDrivers.h), not the hand-over time.
        const Sample s = sampleFromMTData2(m, device, this->StepTime);
        this->CurrentSink->onSample(s);
        std::lock_guard<std::mutex> lock(this->StatsMutex);
        ++this->Delivered;
      }));
  }
}

void SimulatedDriver::deliver(std::int64_t k, Sink& sink)
{
  this->CurrentSink = &sink;
  this->StepTime = hostNow();
  const std::size_t row = static_cast<std::size_t>(k % this->Rows);
  const double rate = this->Rate;
  for (std::size_t d = 0; d < this->Devices.size(); ++d)
  {
    const DeviceSignals& ds = this->Signals[d];
    xbus::MTData2 m;
    m.hasPacketCounter = true;
    m.packetCounter = static_cast<std::uint16_t>(k & 0xFFFF);
    m.hasSampleTimeFine = true;
    // SampleTimeFine counts 10 kHz ticks and wraps at 2^32, as on an MTi.
    m.sampleTimeFine = static_cast<std::uint32_t>(
      static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * 10000.0 / rate)) &
      0xFFFFFFFFu);
    if (finiteRow(ds.acc, row))
    {
      m.hasAcceleration = true;
      for (int c = 0; c < 3; ++c)
      {
        m.acceleration[c] = ds.acc->at(row, c);
      }
    }
    if (finiteRow(ds.gyr, row))
    {
      m.hasRateOfTurn = true;
      for (int c = 0; c < 3; ++c)
      {
        m.rateOfTurn[c] = ds.gyr->at(row, c);
      }
    }
    if (finiteRow(ds.mag, row))
    {
      m.hasMagneticField = true;
      for (int c = 0; c < 3; ++c)
      {
        m.magneticField[c] = ds.mag->at(row, c);
      }
    }
    if (finiteRow(ds.ornt, row))
    {
      m.hasQuaternion = true;
      for (int c = 0; c < 4; ++c)
      {
        m.quaternion[c] = ds.ornt->at(row, c);
      }
    }
    xbus::Frame f;
    f.bid = xbus::MasterBid;
    f.mid = xbus::mid::MTData2;
    f.payload = xbus::encodeMTData2(m, this->Options.precision);
    const std::vector<std::uint8_t> bytes = xbus::encode(f);
    sink.onRawBytes(static_cast<int>(d), bytes.data(), bytes.size());
    this->CurrentDevice = static_cast<int>(d);
    this->Parsers[d]->feed(bytes.data(), bytes.size());
  }
  // Publish the decoder counters for stats() (other threads read them).
  std::lock_guard<std::mutex> lock(this->StatsMutex);
  xbus::ParserStats sum;
  for (const auto& p : this->Parsers)
  {
    sum += p->stats();
  }
  this->Decoded = sum;
}

xbus::ParserStats SimulatedDriver::decoderStats() const
{
  std::lock_guard<std::mutex> lock(this->StatsMutex);
  return this->Decoded;
}

void SimulatedDriver::addStats(DriverStats& stats) const
{
  stats.packetErrors = this->Decoded.errors() + this->Undecodable;
}

// ---------------------------------------------------------------------------
// ReplayDriver

ReplayDriver::ReplayDriver(const ReplayOptions& options)
  : Options(options)
{
  this->Speed = options.speed;
  this->Loop = options.loop;
}

ReplayDriver::~ReplayDriver()
{
  this->stop();
}

void ReplayDriver::prepare()
{
  if (this->Options.path.empty())
  {
    throw DriverError("Replay driver: no recording given (set the replay file)");
  }
  try
  {
    this->Table = bids::read(this->Options.path);
  }
  catch (const std::exception& ex)
  {
    throw DriverError(std::string("Replay driver: cannot read the recording: ") + ex.what());
  }
  const double fs = this->Table.samplingFrequency;
  if (!std::isfinite(fs) || fs <= 0.0)
  {
    throw DriverError("Replay driver: " + this->Options.path +
      " has no regular SamplingFrequency, so it cannot be streamed at a rate");
  }
  this->Rate = fs;
  this->Devices.clear();
  this->Signals.clear();
  std::vector<std::string> points;
  std::set<std::string> seen;
  for (const auto& s : this->Table.signals)
  {
    const bool wanted = (s.type == "ACCEL" || s.type == "GYRO" || s.type == "MAGN")
      ? s.components() == 3
      : s.type == "ORNT" ? s.components() == 4
                         : false;
    if (wanted && !s.point.empty() && seen.insert(s.point).second)
    {
      points.push_back(s.point);
    }
  }
  if (points.empty())
  {
    throw DriverError("Replay driver: " + this->Options.path +
      " has no ACCEL, GYRO, MAGN or ORNT signal of a tracked point");
  }
  this->MagUnit = "uT";
  for (const auto& p : points)
  {
    DeviceInfo d;
    d.id = p;
    d.point = p;
    d.product = "replay";
    this->Devices.push_back(d);
    DeviceSignals ds;
    auto pick = [&](const char* type, int n) -> const Signal*
    {
      const Signal* s = this->Table.find(p + "_" + type);
      return s && s->components() == n ? s : nullptr;
    };
    ds.acc = pick("ACCEL", 3);
    ds.gyr = pick("GYRO", 3);
    ds.mag = pick("MAGN", 3);
    ds.ornt = pick("ORNT", 4);
    if (ds.mag && !ds.mag->unit.empty())
    {
      this->MagUnit = ds.mag->unit;
    }
    this->Signals.push_back(ds);
  }
}

void ReplayDriver::deliver(std::int64_t k, Sink& sink)
{
  const std::size_t row =
    static_cast<std::size_t>(k % static_cast<std::int64_t>(this->Table.rows()));
  const double stepTime = hostNow(); // one time for the whole step (see LiveDrivers.h)
  std::uint64_t sent = 0;
  for (std::size_t d = 0; d < this->Devices.size(); ++d)
  {
    const DeviceSignals& ds = this->Signals[d];
    Sample s;
    s.device = static_cast<int>(d);
    s.hasCounter = true;
    s.counter = static_cast<std::uint32_t>(k & 0xFFFF);
    s.counterModulo = 65536;
    auto take = [row](const Signal* sig, bool& has, double* out, int n)
    {
      has = finiteRow(sig, row);
      if (has)
      {
        for (int c = 0; c < n; ++c)
        {
          out[c] = sig->at(row, c);
        }
      }
    };
    take(ds.acc, s.hasAcc, s.acc.data(), 3);
    take(ds.gyr, s.hasGyr, s.gyr.data(), 3);
    take(ds.mag, s.hasMag, s.mag.data(), 3);
    take(ds.ornt, s.hasQuat, s.quat.data(), 4);
    if (!(s.hasAcc || s.hasGyr || s.hasMag || s.hasQuat))
    {
      continue; // nothing in this row for the device: a gap, not a sample
    }
    s.hostTime = stepTime;
    sink.onSample(s);
    ++sent;
  }
  std::lock_guard<std::mutex> lock(this->StatsMutex);
  this->Delivered += sent;
}

} // namespace live
} // namespace imu
