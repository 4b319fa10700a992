// SPDX-License-Identifier: BSD-3-Clause
// imu/live/Live.h: the steady clock, event names and the row Assembler that aligns
// several devices' samples by their packet counters (hand-written: no library
// aligns multi-sensor streams with counter unwrapping and bounded lag).
#include "imu/live/Live.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

namespace imu
{
namespace live
{

double hostNow()
{
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

Sample sampleFromMTData2(const xbus::MTData2& m, int device, double hostTime)
{
  Sample s;
  s.device = device;
  s.hostTime = hostTime;
  s.hasCounter = m.hasPacketCounter;
  s.counter = m.packetCounter;
  s.counterModulo = 65536;
  s.hasAcc = m.hasAcceleration;
  s.acc = m.acceleration;
  s.hasGyr = m.hasRateOfTurn;
  s.gyr = m.rateOfTurn;
  s.hasMag = m.hasMagneticField;
  s.mag = m.magneticField;
  s.hasQuat = m.hasQuaternion;
  s.quat = m.quaternion;
  return s;
}

const char* eventKindName(Event::Kind kind)
{
  switch (kind)
  {
    case Event::Kind::Info:
      return "Info";
    case Event::Kind::DeviceLost:
      return "DeviceLost";
    case Event::Kind::DeviceRejoined:
      return "DeviceRejoined";
    case Event::Kind::RejoinFailed:
      return "RejoinFailed";
    case Event::Kind::Timeout:
      return "Timeout";
    case Event::Kind::PacketError:
      return "PacketError";
    case Event::Kind::Error:
      return "Error";
    case Event::Kind::RecordingFault:
      return "RecordingFault";
    case Event::Kind::RecordingResumed:
      return "RecordingResumed";
    case Event::Kind::SamplesLost:
      return "SamplesLost";
  }
  return "Unknown";
}

namespace
{
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Consecutive samples whose counter goes backwards after which a device is
/// taken to have restarted its counter (power cycle without a reported
/// loss) and is re-anchored by arrival time instead of dropping for ever.
constexpr int RestartAfterBackwards = 8;
/// Bound on how far ahead of the first open row an arrival time may place a
/// device (262144 rows, 4.4 min at 1 kHz): a corrupt clock cannot make the
/// assembler allocate unbounded rows.
constexpr std::int64_t MaxArrivalAhead = std::int64_t(1) << 18;
/// A counter step is taken as that many lost samples only when the arrival
/// times allow it: more samples than twice the time passed since the
/// device's previous sample (plus a second and a few samples of slack)
/// holds, is a restart or a damaged counter, re-anchored by arrival, rather
/// than thousands of invented missing rows (a 16-bit counter jumping 32768
/// per packet used to claim 32768 rows each time).
bool plausibleStep(std::uint64_t delta, double elapsed, double rate)
{
  const double allowed = 2.0 * std::max(0.0, elapsed) * rate + rate + 16.0;
  return static_cast<double>(delta) <= allowed;
}
}

/// Per device: where its last sample went and which counter it had.
struct Assembler::DeviceState
{
  bool started = false; ///< has an anchor row (first sample since start or rejoin)
  bool lost = false;
  bool hadCounter = false;
  std::int64_t lastRow = -1;
  std::uint32_t lastCounter = 0;
  double lastArrival = 0.0;
  int backwards = 0; ///< consecutive backwards / repeated counters
};

Assembler::Assembler(int devices, double rate, double sessionStartHostTime, std::int64_t maxLagRows)
  : Devices(devices)
  , Rate(rate)
  , Start(sessionStartHostTime)
  , MaxLag(maxLagRows)
{
  if (devices < 0)
  {
    throw std::invalid_argument("Assembler: negative device count");
  }
  if (!(rate > 0.0) || !std::isfinite(rate))
  {
    throw std::invalid_argument("Assembler: the sampling rate must be positive and finite");
  }
  if (!std::isfinite(sessionStartHostTime))
  {
    throw std::invalid_argument("Assembler: the session start time must be finite");
  }
  for (int d = 0; d < devices; ++d)
  {
    this->State.push_back(std::make_shared<DeviceState>());
  }
}

void Assembler::setTimeScale(double streamSecondsPerHostSecond)
{
  if (!(streamSecondsPerHostSecond > 0.0) || !std::isfinite(streamSecondsPerHostSecond))
  {
    throw std::invalid_argument("Assembler: the time scale must be positive and finite");
  }
  this->TimeScale = streamSecondsPerHostSecond;
}

Assembler::Row& Assembler::rowAt(std::int64_t index)
{
  const std::size_t offset = static_cast<std::size_t>(index - this->NextRow);
  while (this->Pending.size() <= offset)
  {
    Row row;
    row.index = this->NextRow + static_cast<std::int64_t>(this->Pending.size());
    std::array<double, 9> nanData;
    nanData.fill(kNaN);
    std::array<double, 4> nanQuat;
    nanQuat.fill(kNaN);
    row.data.assign(static_cast<std::size_t>(this->Devices), nanData);
    row.quat.assign(static_cast<std::size_t>(this->Devices), nanQuat);
    this->Pending.push_back(std::move(row));
  }
  return this->Pending[offset];
}

void Assembler::add(const Sample& sample)
{
  if (sample.device < 0 || sample.device >= this->Devices)
  {
    throw std::out_of_range("Assembler: sample of device " + std::to_string(sample.device) +
      " but the session has " + std::to_string(this->Devices));
  }
  DeviceState& s = *this->State[static_cast<std::size_t>(sample.device)];
  const std::uint64_t modulo =
    sample.counterModulo == 0 ? (std::uint64_t(1) << 32) : std::uint64_t(sample.counterModulo);
  const std::uint64_t counter = std::uint64_t(sample.counter) % modulo;

  std::int64_t row = 0;
  if (s.started && sample.hasCounter && s.hadCounter)
  {
    const std::uint64_t last = std::uint64_t(s.lastCounter) % modulo;
    const std::uint64_t delta = (counter + modulo - last) % modulo;
    const bool timed = std::isfinite(sample.hostTime) && std::isfinite(s.lastArrival);
    if (delta != 0 && delta <= modulo / 2 && timed &&
      !plausibleStep(delta, (sample.hostTime - s.lastArrival) * this->TimeScale, this->Rate))
    {
      s.started = false; // an implausible jump: anchor again by arrival
    }
  }
  if (!s.started)
  {
    // First sample (since the start or a rejoin): the row of its arrival,
    // never a row already handed out.
    const double t = (sample.hostTime - this->Start) * this->TimeScale * this->Rate;
    std::int64_t arrival = 0;
    if (std::isfinite(t) && t > 0.0)
    {
      arrival = (t > 9.0e18) ? std::numeric_limits<std::int64_t>::max() : std::llround(t);
    }
    row = std::max(arrival, this->NextRow);
    row = std::min(row, this->NextRow + MaxArrivalAhead);
    // Never onto (or before) a row this device already filled.
    row = std::max(row, s.lastRow + 1);
    s.started = true;
    s.backwards = 0;
  }
  else if (sample.hasCounter && s.hadCounter)
  {
    const std::uint64_t last = std::uint64_t(s.lastCounter) % modulo;
    const std::uint64_t delta = (counter + modulo - last) % modulo;
    if (delta == 0 || delta > modulo / 2)
    {
      // A repeated or older packet: the row is taken (or the device
      // restarted its counter, detected after a few in a row).
      ++this->Late;
      if (++s.backwards >= RestartAfterBackwards)
      {
        s.started = false;
      }
      return;
    }
    s.backwards = 0;
    this->Gaps += delta - 1;
    row = s.lastRow + static_cast<std::int64_t>(delta);
  }
  else
  {
    row = s.lastRow + 1;
    s.backwards = 0;
  }
  if (row >= this->NextRow)
  {
    const std::uint64_t rows = static_cast<std::uint64_t>(row - this->NextRow) + 1;
    if (rows > this->MaxPendingCells / static_cast<std::uint64_t>(std::max(1, this->Devices)))
    {
      throw std::length_error("Assembler: device " + std::to_string(sample.device) +
        "'s sample goes to row " + std::to_string(row) + ", which would keep " +
        std::to_string(rows) + " rows of " + std::to_string(this->Devices) +
        " devices waiting, more than the bound of " + std::to_string(this->MaxPendingCells) +
        " cells");
    }
  }
  s.lastRow = row;
  s.lastCounter = static_cast<std::uint32_t>(counter);
  s.lastArrival = sample.hostTime;
  s.hadCounter = sample.hasCounter;

  if (row < this->NextRow)
  {
    ++this->Late; // its row was completed without it (maxLag)
    return;
  }
  Row& r = this->rowAt(row);
  std::array<double, 9>& cell = r.data[static_cast<std::size_t>(sample.device)];
  if (sample.hasAcc)
  {
    std::copy(sample.acc.begin(), sample.acc.end(), cell.begin());
  }
  if (sample.hasGyr)
  {
    std::copy(sample.gyr.begin(), sample.gyr.end(), cell.begin() + 3);
  }
  if (sample.hasMag)
  {
    std::copy(sample.mag.begin(), sample.mag.end(), cell.begin() + 6);
  }
  if (sample.hasQuat)
  {
    r.quat[static_cast<std::size_t>(sample.device)] = sample.quat;
  }
}

void Assembler::setLost(int device, bool lost)
{
  if (device < 0 || device >= this->Devices)
  {
    throw std::out_of_range("Assembler: no device " + std::to_string(device));
  }
  DeviceState& s = *this->State[static_cast<std::size_t>(device)];
  if (s.lost && !lost)
  {
    // Back: its counter may have restarted; anchor it again by arrival.
    s.started = false;
  }
  s.lost = lost;
}

std::size_t Assembler::take(std::vector<Row>& out, std::int64_t upTo)
{
  const std::int64_t end = this->NextRow + static_cast<std::int64_t>(this->Pending.size());
  upTo = std::min(upTo, end);
  if (upTo <= this->NextRow)
  {
    return 0;
  }
  const std::size_t count = static_cast<std::size_t>(upTo - this->NextRow);
  for (std::size_t i = 0; i < count; ++i)
  {
    const Row& row = this->Pending[i];
    for (std::size_t d = 0; d < row.data.size(); ++d)
    {
      // Missing: the device delivered nothing for this row (all its data and
      // its orientation NaN); a device that sends only some signals is not.
      bool any = !std::isnan(row.quat[d][0]);
      for (double v : row.data[d])
      {
        any = any || !std::isnan(v);
      }
      if (!any)
      {
        ++this->Missing;
      }
    }
  }
  out.insert(out.end(), std::make_move_iterator(this->Pending.begin()),
    std::make_move_iterator(this->Pending.begin() + static_cast<std::ptrdiff_t>(count)));
  this->Pending.erase(
    this->Pending.begin(), this->Pending.begin() + static_cast<std::ptrdiff_t>(count));
  this->NextRow = upTo;
  return count;
}

std::size_t Assembler::takeCompleted(std::vector<Row>& out)
{
  const std::int64_t end = this->NextRow + static_cast<std::int64_t>(this->Pending.size());
  // The first row some active (not lost) device has not passed yet.
  std::int64_t open = end;
  std::int64_t newest = -1;
  for (const auto& state : this->State)
  {
    if (state->lastRow > newest)
    {
      newest = state->lastRow;
    }
    if (state->lost)
    {
      continue;
    }
    const std::int64_t passed = state->started ? state->lastRow + 1 : this->NextRow;
    open = std::min(open, std::max(passed, this->NextRow));
  }
  // Rows more than maxLagRows behind the newest device do not wait.
  if (this->MaxLag >= 0 && newest >= 0)
  {
    open = std::max(open, std::min(end, newest - this->MaxLag));
  }
  return this->take(out, open);
}

std::size_t Assembler::flush(std::vector<Row>& out)
{
  return this->take(out, this->NextRow + static_cast<std::int64_t>(this->Pending.size()));
}

} // namespace live
} // namespace imu
