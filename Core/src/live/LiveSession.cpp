// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/Text.h"
#include "imu/live/LiveSession.h"
#include "imu/base/LiveFields.h"

#include "SessionCapture.h"
#include "SessionRecorder.h"

#include "imu/base/EntryList.h"
#include "imu/base/FileIO.h"

#include "imu/io/MotionBIDS.h"
#include "imu/base/TrackedPoints.h"
#include "imu/live/xbus/XBusCapture.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace imu
{
namespace live
{

namespace
{
constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

bool isLabel(const std::string& s)
{
  return !s.empty() &&
    std::all_of(
      s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; });
}

bool isDigits(const std::string& s)
{
  return !s.empty() &&
    std::all_of(
      s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
}

const char* const FieldSignal[4] = { "ACCEL", "GYRO", "MAGN", "ORNT" };

} // namespace

// ---------------------------------------------------------------------------

LiveSession::LiveSession(const SessionOptions& options)
  : Options(options)
  , Active(options)
{
}

LiveSession::~LiveSession()
{
  try
  {
    this->stop();
  }
  catch (...)
  {
    // A destructor must not throw; stop() itself reports through events.
  }
}

void LiveSession::setOptions(const SessionOptions& options)
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  this->Options = options;
}

std::map<std::string, std::string> LiveSession::parseMapping(const std::string& text)
{
  std::map<std::string, std::string> m;
  for (const auto& e : imu::text::parseEntries(text))
  {
    const std::string which =
      "Mapping entry " + std::to_string(e.index) + " \"" + imu::text::printable(e.text) + "\"";
    if (!e.assignment)
    {
      throw DriverError(which + " is not of the form deviceId=point");
    }
    if (e.key.empty() || e.value.empty())
    {
      throw DriverError(which + " needs both a device id and a point name");
    }
    for (char c : e.value)
    {
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
      {
        throw DriverError(which + ": the point name may hold only letters, digits and '_'");
      }
    }
    if (!m.emplace(e.key, e.value).second)
    {
      throw DriverError(which + ": device " + imu::text::printable(e.key) + " is mapped twice");
    }
  }
  return m;
}

void LiveSession::start(std::unique_ptr<Driver> driver)
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  this->stop();
  if (!driver)
  {
    throw DriverError("no driver given");
  }
  SessionOptions o = this->Options;
  if (!(o.windowLength > 0.0) || !std::isfinite(o.windowLength))
  {
    throw DriverError("the window length must be a positive number of seconds");
  }
  if (!(o.maxLag >= 0.0) || !std::isfinite(o.maxLag))
  {
    throw DriverError("the maximum lag must be zero or a positive number of seconds");
  }
  o.flushInterval = std::isfinite(o.flushInterval) ? std::clamp(o.flushInterval, 0.01, 1.0) : 0.25;
  const auto mapping = parseMapping(o.mapping);

  // The recording's names, checked before anything streams.
  std::string motionPath, scansPath, scansName, participantsPath;
  if (!o.recordingDirectory.empty())
  {
    if (!isLabel(o.subject))
    {
      throw DriverError(
        "the subject label \"" + o.subject + "\" must be letters and digits only (BIDS)");
    }
    if (!o.session.empty() && !isLabel(o.session))
    {
      throw DriverError(
        "the session label \"" + o.session + "\" must be letters and digits only (BIDS)");
    }
    if (!isLabel(o.task))
    {
      throw DriverError("the task label \"" + o.task + "\" must be letters and digits only (BIDS)");
    }
    if (!o.run.empty() && !isDigits(o.run))
    {
      throw DriverError("the run \"" + o.run + "\" must be a number (BIDS run index)");
    }
    if (!isLabel(o.trackingSystem))
    {
      throw DriverError("the tracking system label \"" + o.trackingSystem +
        "\" must be letters and digits only (BIDS)");
    }
    fs::path subDir = fs::path(o.recordingDirectory) / ("sub-" + o.subject);
    std::string stem = "sub-" + o.subject;
    if (!o.session.empty())
    {
      subDir /= "ses-" + o.session;
      stem += "_ses-" + o.session;
    }
    const fs::path motionDir = subDir / "motion";
    auto nameFor = [&](const std::string& run)
    {
      // BIDS orders the entities sub, ses, task, tracksys, acq, run
      return stem + "_task-" + o.task + "_tracksys-" + o.trackingSystem + "_run-" + run +
        "_motion.tsv";
    };
    std::string run = o.run;
    if (run.empty())
    {
      for (int r = 1; r < 100000; ++r)
      {
        if (!fs::exists(motionDir / nameFor(std::to_string(r))))
        {
          run = std::to_string(r);
          break;
        }
      }
    }
    else if (fs::exists(motionDir / nameFor(run)))
    {
      throw DriverError("the recording " + (motionDir / nameFor(run)).string() +
        " exists already: choose another Run (or leave it empty for the next free one)");
    }
    std::error_code ec;
    fs::create_directories(motionDir, ec);
    if (ec)
    {
      throw DriverError(
        "cannot create the recording folder " + motionDir.string() + ": " + ec.message());
    }
    motionPath = (motionDir / nameFor(run)).string();
    scansPath = (subDir / (stem + "_scans.tsv")).string();
    scansName = "motion/" + nameFor(run);
    participantsPath = (fs::path(o.recordingDirectory) / "participants.tsv").string();
  }

  if (o.rawCapture && motionPath.empty())
  {
    // Before any session state is set: a refused start leaves no half session.
    throw DriverError(
      "a raw capture needs a recording directory: set RecordingDirectory, or turn RawCapture off");
  }

  // Fresh session state.
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    this->Queue.clear();
    this->QueuedEvents.clear();
    this->Received = this->Dropped = this->EventsDropped = 0;
    this->QueueCapacity = o.queueCapacity > 0 ? o.queueCapacity : 65536;
    this->Accepting = true;
  }
  this->Active = o;
  this->Counters = SessionStats();
  this->PendingEvents.clear();
  this->PendingEventsDropped = 0;
  this->ReportedDropped = this->ReportedLate = 0;
  this->LostReportTime = -1e300;
  this->TheAssembler.reset();
  this->NextIndex = this->FirstIndex = 0;
  this->MotionPath = motionPath;
  this->CapturePath.clear();
  {
    std::random_device rd;
    char buf[24];
    std::snprintf(buf, sizeof(buf), "%08x", static_cast<unsigned>(rd()));
    this->SessionId = imu::text::utcNow("%Y%m%dT%H%M%SZ") + "-" + buf;
  }

  if (o.rawCapture)
  {
    auto cap = std::make_unique<SessionCapture>();
    cap->path =
      motionPath.substr(0, motionPath.size() - std::string("_motion.tsv").size()) + "_raw.xbuscap";
    this->CapturePath = cap->path;
    cap->datasetRoot = o.recordingDirectory;
    std::lock_guard<std::mutex> q(this->QueueMutex);
    this->Cap = std::move(cap);
  }
  try
  {
    driver->start(*this);
  }
  catch (const DriverError&)
  {
    this->clearSession();
    throw;
  }
  catch (const std::exception& ex)
  {
    this->clearSession();
    throw DriverError(driver->name() + " driver: " + ex.what());
  }
  auto fail = [&](const std::string& sentence)
  {
    driver->stop();
    this->clearSession();
    throw DriverError(sentence);
  };

  // Devices and their tracked points.
  this->Devices = driver->devices();
  if (this->Devices.empty())
  {
    fail(driver->name() + " driver: no device found");
  }
  {
    std::set<std::string> used;
    const auto& sixteen = trackedPointNames(false);
    for (std::size_t i = 0; i < this->Devices.size(); ++i)
    {
      DeviceInfo& d = this->Devices[i];
      auto it = mapping.find(d.id);
      if (it != mapping.end())
      {
        d.point = it->second;
      }
      else if (d.point.empty())
      {
        d.point = i < sixteen.size() ? sixteen[i] : d.id;
      }
      if (!used.insert(d.point).second)
      {
        fail("two devices would be tracked point \"" + d.point + "\" (check the Mapping)");
      }
    }
  }
  this->SentQuat.assign(this->Devices.size(), false);
  this->MagUnit = driver->magUnit();
  this->Rate = o.rate > 0.0 ? o.rate : driver->rate();
  if (!(this->Rate > 0.0) || !std::isfinite(this->Rate))
  {
    fail(driver->name() + " driver: no sampling rate");
  }
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    if (o.queueCapacity == 0)
    {
      const double twoSeconds = 2.0 * this->Rate * static_cast<double>(this->Devices.size());
      this->QueueCapacity = static_cast<std::size_t>(std::max(65536.0, std::min(twoSeconds, 1e8)));
    }
  }
  const double ringRows = std::ceil(o.windowLength * this->Rate - 1e-9);
  if (ringRows > 5e8 / (static_cast<double>(this->Devices.size()) * Fields))
  {
    fail("the window (" + std::to_string(o.windowLength) + " s at " + std::to_string(this->Rate) +
      " Hz) would not fit in memory");
  }
  this->RingRows = static_cast<std::size_t>(std::max(1.0, ringRows));
  this->Ring.assign(this->RingRows * this->Devices.size() * Fields, NaN);
  this->RingMissing.assign(this->Devices.size() * Fields, 0);
  this->RingArrival.assign(this->RingRows, NaN);
  this->RingInWindow.assign(this->RingRows, NaN);

  if (!motionPath.empty())
  {
    auto rec = std::make_unique<SessionRecorder>();
    rec->motionPath = motionPath;
    rec->jsonPath = motionPath.substr(0, motionPath.size() - 4) + ".json";
    rec->channelsPath =
      motionPath.substr(0, motionPath.size() - std::string("_motion.tsv").size()) + "_channels.tsv";
    rec->descriptionPath = (fs::path(o.recordingDirectory) / "dataset_description.json").string();
    rec->hadDescription = fs::exists(rec->descriptionPath);
    rec->rate = this->Rate;
    for (const auto& d : this->Devices)
    {
      rec->points.push_back(d.point);
    }
    rec->magUnit = this->MagUnit;
    rec->metadata["TaskName"] = o.task;
    rec->metadata["TrackingSystemName"] = o.trackingSystem;
    rec->metadata["Manufacturer"] = driver->name();
    rec->metadata[imu::livefield::SessionId] = this->SessionId;
    rec->flushInterval = o.flushInterval;
    const std::size_t rowBytes = sizeof(double) * (1 + this->Devices.size() * Fields);
    rec->maxHeldRows = std::max<std::size_t>(1000, o.recordingHoldBytes / rowBytes);
    rec->scansPath = scansPath;
    rec->scansName = scansName;
    rec->participantsPath = participantsPath;
    rec->subject = o.subject;
    rec->thread = std::thread(&SessionRecorder::run, rec.get());
    this->Rec = std::move(rec);
  }

  this->TheDriver = std::move(driver);
  this->Streaming = true;
}

void LiveSession::clearSession()
{
  std::unique_ptr<SessionCapture> cap;
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    this->Accepting = false;
    this->Queue.clear();
    this->QueuedEvents.clear();
    cap = std::move(this->Cap);
  }
  this->Rec.reset();
  this->SessionId.clear();
  this->Devices.clear();
  this->SentQuat.clear();
  this->Rate = 0.0;
  this->TheAssembler.reset();
  this->RingRows = 0;
  this->Ring.clear();
  this->RingMissing.clear();
  this->RingArrival.clear();
  this->RingInWindow.clear();
  this->NextIndex = this->FirstIndex = 0;
  this->MotionPath.clear();
  this->CapturePath.clear();
}

void LiveSession::onSample(const Sample& sample)
{
  std::lock_guard<std::mutex> lock(this->QueueMutex);
  if (!this->Accepting)
  {
    return;
  }
  if (this->Queue.size() >= this->QueueCapacity)
  {
    ++this->Dropped;
    return;
  }
  this->Queue.push_back(sample);
  ++this->Received;
  if (this->ConsumerWaiting)
  {
    // One notification per wait (the waiter sets the flag again), so a
    // driver thread pays for a notify only when a consumer sleeps on it.
    this->ConsumerWaiting = false;
    this->QueueReady.notify_one();
  }
}

void LiveSession::onEvent(const Event& event)
{
  std::lock_guard<std::mutex> lock(this->QueueMutex);
  if (!this->Accepting)
  {
    return;
  }
  if (this->QueuedEvents.size() >= 4096)
  {
    ++this->EventsDropped;
    return;
  }
  this->QueuedEvents.emplace_back(this->Queue.size(), event);
  if (this->ConsumerWaiting)
  {
    this->ConsumerWaiting = false;
    this->QueueReady.notify_one();
  }
}

void LiveSession::onRawBytes(int device, const std::uint8_t* data, std::size_t n)
{
  SessionCapture* cap = nullptr;
  {
    std::lock_guard<std::mutex> lock(this->QueueMutex);
    if (!this->Accepting)
    {
      return;
    }
    cap = this->Cap.get();
  }
  if (cap)
  {
    cap->write(device, data, n); // Cap lives until the driver is stopped
  }
}

bool LiveSession::streaming() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->Streaming;
}

bool LiveSession::driverRunning() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->TheDriver && this->TheDriver->running();
}

void LiveSession::handleEvent(const Event& e)
{
  if (this->TheAssembler && e.device >= 0 && e.device < static_cast<int>(this->Devices.size()))
  {
    if (e.kind == Event::Kind::DeviceLost || e.kind == Event::Kind::DeviceRejoined)
    {
      const bool lost = e.kind == Event::Kind::DeviceLost;
      this->TheAssembler->setLost(e.device, lost);
      if (this->Cap)
      {
        this->Cap->mark(e.device, e.hostTime, lost); // the capture replays it likewise
      }
    }
  }
  if (this->PendingEvents.size() < this->MaxPendingEvents)
  {
    this->PendingEvents.push_back(e);
  }
  else
  {
    ++this->PendingEventsDropped;
  }
}

void LiveSession::addRow(std::int64_t index, const double* cells, double arrival, double now)
{
  // Called with index == NextIndex. The ring is stored per (device, signal)
  // block of RingRows x components, so window() copies each signal with at
  // most two memcpy; NaN counts per channel are kept up to date here (the
  // evicted row's subtracted), so window() need not scan for them.
  const std::size_t nd = this->Devices.size();
  const std::size_t slot =
    static_cast<std::size_t>(index % static_cast<std::int64_t>(this->RingRows));
  const bool evict =
    this->NextIndex - this->FirstIndex >= static_cast<std::int64_t>(this->RingRows);
  for (std::size_t d = 0; d < nd; ++d)
  {
    for (int g = 0; g < 4; ++g)
    {
      const std::size_t n = g == 3 ? 4 : 3;
      const std::size_t channel = d * Fields + 3 * static_cast<std::size_t>(g);
      double* cell = &this->Ring[channel * this->RingRows + slot * n];
      for (std::size_t c = 0; c < n; ++c)
      {
        if (evict && std::isnan(cell[c]))
        {
          --this->RingMissing[channel + c];
        }
        cell[c] = cells[channel + c];
        if (std::isnan(cell[c]))
        {
          ++this->RingMissing[channel + c];
        }
      }
    }
  }
  this->RingArrival[slot] = arrival;
  this->RingInWindow[slot] = now;
  this->NextIndex = index + 1;
  if (evict)
  {
    ++this->FirstIndex;
  }
  ++this->Counters.rows;
  if (this->Rec)
  {
    if (!this->Rec->layoutFixed)
    {
      // The recording's columns: ORNT for the devices that have sent one by now.
      std::lock_guard<std::mutex> r(this->Rec->mutex);
      this->Rec->withQuat = this->SentQuat;
      this->Rec->layoutFixed = true;
    }
    this->Rec->push(index, cells);
  }
}

void LiveSession::addMissingRow(std::int64_t index, double now)
{
  std::vector<double> cells(this->Devices.size() * Fields, NaN);
  this->addRow(index, cells.data(), NaN, now);
}

void LiveSession::addCompleted(const std::vector<Assembler::Row>& rows, double arrival, double now)
{
  const std::size_t nd = this->Devices.size();
  std::vector<double> cells(nd * Fields);
  for (const Assembler::Row& row : rows)
  {
    if (row.index < this->NextIndex)
    {
      continue; // the window never moves backwards
    }
    if (row.index - this->NextIndex > static_cast<std::int64_t>(this->RingRows))
    {
      // A jump longer than the window (e.g. every device was gone): start the
      // window afresh at the new row instead of filling it with missing rows.
      this->NextIndex = this->FirstIndex = row.index;
      std::fill(this->RingMissing.begin(), this->RingMissing.end(), 0);
    }
    while (this->NextIndex < row.index)
    {
      this->addMissingRow(this->NextIndex, now);
    }
    for (std::size_t d = 0; d < nd; ++d)
    {
      const double* a = d < row.data.size() ? row.data[d].data() : nullptr;
      const double* q = d < row.quat.size() ? row.quat[d].data() : nullptr;
      for (int c = 0; c < 9; ++c)
      {
        cells[d * Fields + c] = a ? a[c] : NaN;
      }
      for (int c = 0; c < 4; ++c)
      {
        cells[d * Fields + 9 + c] = q ? q[c] : NaN;
      }
    }
    this->addRow(row.index, cells.data(), arrival, now);
  }
}

void LiveSession::processDrained()
{
  std::size_t e = 0;
  const double now = hostNow();
  for (std::size_t i = 0; i <= this->Draining.size(); ++i)
  {
    while (e < this->DrainingEvents.size() && this->DrainingEvents[e].first <= i)
    {
      this->handleEvent(this->DrainingEvents[e].second);
      ++e;
    }
    if (i == this->Draining.size())
    {
      break;
    }
    const Sample& s = this->Draining[i];
    if (s.device < 0 || s.device >= static_cast<int>(this->Devices.size()))
    {
      continue; // not a device of this session
    }
    if (!this->TheAssembler)
    {
      // The session's time zero is the arrival of its first sample.
      const std::int64_t maxLagRows =
        static_cast<std::int64_t>(std::ceil(this->Active.maxLag * this->Rate));
      this->TheAssembler = std::make_unique<Assembler>(static_cast<int>(this->Devices.size()),
        this->Rate, s.hostTime, std::max<std::int64_t>(1, maxLagRows));
      if (this->TheDriver)
      {
        this->TheAssembler->setTimeScale(this->TheDriver->timeScale());
      }
      if (this->Cap)
      {
        this->Cap->open(this->Devices, this->Rate, this->MagUnit, s.hostTime);
      }
    }
    if (s.hasQuat)
    {
      this->SentQuat[s.device] = true;
    }
    this->TheAssembler->add(s);
    // Rows completed by this sample: its arrival is what they waited for.
    this->Completed.clear();
    if (this->TheAssembler->takeCompleted(this->Completed) > 0)
    {
      this->addCompleted(this->Completed, s.hostTime, now);
    }
  }
  this->Draining.clear();
  this->DrainingEvents.clear();
}

bool LiveSession::poll()
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  if (!this->Streaming)
  {
    return false;
  }
  const std::int64_t before = this->Counters.rows;
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    this->Draining.swap(this->Queue);
    this->DrainingEvents.swap(this->QueuedEvents);
  }
  this->processDrained();
  // A finite driver that has ended: complete the rows still pending.
  if (this->TheAssembler && this->TheDriver && !this->TheDriver->running())
  {
    bool empty = false;
    {
      std::lock_guard<std::mutex> q(this->QueueMutex);
      empty = this->Queue.empty();
    }
    if (empty)
    {
      this->Completed.clear();
      this->TheAssembler->flush(this->Completed);
      const double now = hostNow();
      this->addCompleted(this->Completed, now, now);
    }
  }
  if (this->Cap)
  {
    this->Cap->flush(this->Active.flushInterval);
  }
  this->reportRecording(false);
  this->reportLostSamples();
  return static_cast<std::int64_t>(this->Counters.rows) > before;
}

void LiveSession::reportLostSamples()
{
  // Nothing is lost without a word: samples refused by the full queue or
  // too late for their row, said at most once a second with the counts.
  std::uint64_t dropped = 0;
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    dropped = this->Dropped;
  }
  const std::uint64_t late = this->TheAssembler ? this->TheAssembler->lateSamples() : 0;
  const double now = hostNow();
  if ((dropped == this->ReportedDropped && late == this->ReportedLate) ||
    now - this->LostReportTime < 1.0)
  {
    return;
  }
  std::string what;
  if (dropped > this->ReportedDropped)
  {
    what = std::to_string(dropped - this->ReportedDropped) +
      " samples dropped: the session's queue was full because the pipeline was not updated for "
      "about 2 s "
      "of stream (dragging a view pauses live updates; a script must keep polling)";
  }
  if (late > this->ReportedLate)
  {
    what += (what.empty() ? "" : "; ") + std::to_string(late - this->ReportedLate) +
      " samples came later than MaxLag after their row and were left missing (raise MaxLag if the "
      "devices "
      "lag this much)";
  }
  Event e;
  e.kind = Event::Kind::SamplesLost;
  e.hostTime = now;
  e.message = what + "; the window and the recording have them as missing (n/a)";
  this->PendingEvents.push_back(e);
  this->ReportedDropped = dropped;
  this->ReportedLate = late;
  this->LostReportTime = now;
}

bool LiveSession::waitForRows(double timeoutSeconds)
{
  using clock = std::chrono::steady_clock;
  const double t = std::isnan(timeoutSeconds) ? 0.0 : std::clamp(timeoutSeconds, 0.0, 60.0);
  const auto deadline =
    clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(t));
  std::uint64_t stops = 0;
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    stops = this->StopCount;
  }
  const std::size_t eventsBefore = this->pendingEvents();
  for (;;)
  {
    // poll() is false when not streaming (also after a stop meanwhile).
    if (this->poll() || this->pendingEvents() > eventsBefore)
    {
      return true;
    }
    std::unique_lock<std::mutex> q(this->QueueMutex);
    bool timedOut = false;
    while (this->Queue.empty() && this->QueuedEvents.empty() && this->Accepting &&
      this->StopCount == stops)
    {
      this->ConsumerWaiting = true;
      if (this->QueueReady.wait_until(q, deadline) == std::cv_status::timeout)
      {
        timedOut = true;
        break;
      }
    }
    this->ConsumerWaiting = false;
    if (!this->Accepting || this->StopCount != stops)
    {
      return false; // stopped (or never started): nothing more will come
    }
    if (timedOut && this->Queue.empty() && this->QueuedEvents.empty())
    {
      return false;
    }
    if (timedOut || clock::now() >= deadline)
    {
      q.unlock();
      return this->poll() || this->pendingEvents() > eventsBefore; // what came at the last moment
    }
  }
}

void LiveSession::finishSession()
{
  // Called with the driver stopped: everything it sent is in the queue.
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    this->Draining.swap(this->Queue);
    this->DrainingEvents.swap(this->QueuedEvents);
  }
  this->processDrained();
  if (this->TheAssembler)
  {
    this->Completed.clear();
    this->TheAssembler->flush(this->Completed);
    const double now = hostNow();
    this->addCompleted(this->Completed, now, now);
    this->Counters.missingCells = this->TheAssembler->missingCells();
    this->Counters.lateSamples = this->TheAssembler->lateSamples();
    this->Counters.gapSamples = this->TheAssembler->gapSamples();
  }
}

void LiveSession::stop()
{
  {
    // Wake a consumer in waitForRows() at once (it need not wait for the
    // consumer lock this stop() is about to hold while the driver stops).
    std::lock_guard<std::mutex> q(this->QueueMutex);
    ++this->StopCount;
    this->ConsumerWaiting = false;
  }
  this->QueueReady.notify_all();
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  if (!this->Streaming)
  {
    return;
  }
  if (this->TheDriver)
  {
    this->TheDriver->stop();
    this->Counters.driver = this->TheDriver->stats();
  }
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    this->Accepting = false;
  }
  this->finishSession();
  if (this->Rec)
  {
    const SessionStats st = this->stats();
    this->Rec->finish(
      { { imu::livefield::SessionSamples, static_cast<std::uint64_t>(this->NextIndex) },
        { imu::livefield::SamplesReceived, st.samplesReceived },
        { imu::livefield::SamplesDropped, st.samplesDropped },
        { imu::livefield::MissingCells, st.missingCells },
        { imu::livefield::LateSamples, st.lateSamples },
        { imu::livefield::GapSamples, st.gapSamples },
        { imu::livefield::PacketErrors, st.driver.packetErrors },
        { imu::livefield::Timeouts, st.driver.timeouts },
        { imu::livefield::DeviceLosses, st.driver.deviceLosses } },
      this->NextIndex);
    std::lock_guard<std::mutex> r(this->Rec->mutex);
    this->Counters.rowsRecorded = this->Rec->written;
    this->Counters.rowsNotRecorded = this->Rec->notRecorded;
    this->Counters.rowsHeld = 0;
    this->Counters.recordingFaults += this->Rec->faults;
    this->Rec->faults = 0; // counted here from now on
  }
  {
    std::unique_ptr<SessionCapture> cap;
    {
      std::lock_guard<std::mutex> q(this->QueueMutex);
      cap = std::move(this->Cap);
    }
    if (cap)
    {
      cap->close();
      this->Counters.rawBytes = cap->bytes;
      std::lock_guard<std::mutex> q(this->QueueMutex);
      this->Cap = std::move(cap); // for the report below, then gone
    }
  }
  this->reportRecording(true);
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    this->Cap.reset();
  }
  this->Rec.reset();
  this->TheDriver.reset();
  this->Streaming = false;
}

void LiveSession::reportRecording(bool stopping)
{
  if (this->Rec)
  {
    std::vector<Event> ev;
    {
      std::lock_guard<std::mutex> r(this->Rec->mutex);
      ev.swap(this->Rec->events);
    }
    for (const Event& e : ev)
    {
      this->handleEvent(e);
    }
  }
  if (!this->Cap)
  {
    return;
  }
  std::string error;
  std::uint64_t dropped = 0;
  bool report = false;
  {
    std::lock_guard<std::mutex> c(this->Cap->mutex);
    dropped = this->Cap->dropped;
    error = this->Cap->error;
    // A fault once, as it happens; bytes dropped without a fault (the queue
    // was full: the consumer stalled) once at stop.
    report = !this->Cap->errorReported && (!error.empty() || (stopping && dropped > 0));
    this->Cap->errorReported = this->Cap->errorReported || report;
  }
  if (report)
  {
    Event e;
    e.kind = Event::Kind::RecordingFault;
    e.hostTime = hostNow();
    e.message = error.empty() ? "raw capture incomplete: " + std::to_string(dropped) +
        " bytes were not captured (the queue was full)"
                              : "raw capture stopped: " + error + ". " + this->CapturePath +
        " keeps every whole record before the fault (" + std::to_string(dropped) +
        " bytes not captured so far); the Motion-BIDS recording goes on";
    ++this->Counters.recordingFaults;
    this->handleEvent(e);
  }
}

void LiveSession::window(SignalTable& out, std::vector<Event>* events)
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  if (this->SessionId.empty())
  {
    out = SignalTable();
    out.metadata[imu::livefield::Stream] = "1";
    out.metadata[imu::livefield::Streaming] = "0";
    std::vector<Event> ev = this->takeEvents();
    if (events)
    {
      *events = std::move(ev);
    }
    return;
  }
  const std::size_t nd = this->Devices.size();
  const std::size_t rows = static_cast<std::size_t>(this->NextIndex - this->FirstIndex);
  // The signal layout; reuse `out`'s buffers when it already has it.
  std::vector<std::pair<std::size_t, int>> layout; // (device, field group)
  for (std::size_t d = 0; d < nd; ++d)
  {
    for (int f = 0; f < 4; ++f)
    {
      if (f < 3 || this->SentQuat[d])
      {
        layout.emplace_back(d, f);
      }
    }
  }
  bool same = out.signals.size() == layout.size();
  for (std::size_t i = 0; same && i < layout.size(); ++i)
  {
    const Signal& s = out.signals[i];
    same =
      s.point == this->Devices[layout[i].first].point && s.type == FieldSignal[layout[i].second];
  }
  if (!same)
  {
    out.signals.clear();
    for (const auto& l : layout)
    {
      const int f = l.second;
      const int n = f == 3 ? 4 : 3;
      const std::string unit = f == 0 ? "m/s^2" : f == 1 ? "rad/s" : f == 2 ? this->MagUnit : "n/a";
      out.addSignal(
        this->Devices[l.first].point, FieldSignal[f], unit, contractComponents(FieldSignal[f], n));
    }
  }
  out.samplingFrequency = this->Rate;
  out.time.resize(rows);
  for (std::size_t r = 0; r < rows; ++r)
  {
    out.time[r] = static_cast<double>(this->FirstIndex + static_cast<std::int64_t>(r)) / this->Rate;
  }
  out.missingPerChannel.clear();
  // Each signal is one block of the ring: at most two contiguous copies.
  const std::size_t first = this->RingRows
    ? static_cast<std::size_t>(this->FirstIndex % static_cast<std::int64_t>(this->RingRows))
    : 0;
  const std::size_t head = std::min(rows, this->RingRows - first);
  for (std::size_t i = 0; i < layout.size(); ++i)
  {
    Signal& s = out.signals[i];
    const std::size_t n = layout[i].second == 3 ? 4 : 3;
    const std::size_t channel =
      layout[i].first * Fields + 3 * static_cast<std::size_t>(layout[i].second);
    s.values.resize(rows * n);
    const double* block = &this->Ring[channel * this->RingRows];
    std::copy(block + first * n, block + (first + head) * n, s.values.begin());
    std::copy(
      block, block + (rows - head) * n, s.values.begin() + static_cast<std::ptrdiff_t>(head * n));
    for (std::size_t c = 0; c < n; ++c)
    {
      const long long m = this->RingMissing[channel + c];
      if (m > 0)
      {
        const std::string comp =
          layout[i].second == 3 ? "quat_" + s.componentNames[c] : s.componentNames[c];
        out.missingPerChannel[s.name() + "_" + comp] = m;
      }
    }
  }
  // Metadata.
  const SessionStats st = this->stats();
  std::vector<Event> ev = this->takeEvents();
  auto& m = out.metadata;
  m.clear();
  m[imu::livefield::Stream] = "1";
  m[imu::livefield::SessionId] = this->SessionId;
  m[imu::livefield::FirstSample] = std::to_string(this->FirstIndex);
  m[imu::livefield::SessionSamples] = std::to_string(this->NextIndex);
  m[imu::livefield::Driver] = this->TheDriver ? this->TheDriver->name() : std::string();
  m[imu::livefield::Streaming] = this->Streaming ? "1" : "0";
  m["TrackingSystemName"] = this->Active.trackingSystem;
  m[imu::livefield::SamplesReceived] = std::to_string(st.samplesReceived);
  m[imu::livefield::SamplesDropped] = std::to_string(st.samplesDropped);
  m[imu::livefield::EventsDropped] = std::to_string(st.eventsDropped);
  m[imu::livefield::MissingCells] = std::to_string(st.missingCells);
  m[imu::livefield::LateSamples] = std::to_string(st.lateSamples);
  m[imu::livefield::GapSamples] = std::to_string(st.gapSamples);
  m[imu::livefield::PacketErrors] = std::to_string(st.driver.packetErrors);
  m[imu::livefield::CounterGaps] = std::to_string(st.driver.counterGaps);
  m[imu::livefield::Timeouts] = std::to_string(st.driver.timeouts);
  m[imu::livefield::DeviceLosses] = std::to_string(st.driver.deviceLosses);
  m[imu::livefield::RowsRecorded] = std::to_string(st.rowsRecorded);
  m[imu::livefield::RowsNotRecorded] = std::to_string(st.rowsNotRecorded);
  m[imu::livefield::RowsHeld] = std::to_string(st.rowsHeld);
  m[imu::livefield::RecordingFaults] = std::to_string(st.recordingFaults);
  m[imu::livefield::Recording] = this->MotionPath;
  std::string devs;
  for (const auto& d : this->Devices)
  {
    devs += (devs.empty() ? "" : ";") + d.id + "=" + d.point;
  }
  m[imu::livefield::Devices] = devs;
  std::string lines;
  for (const auto& e : ev)
  {
    lines += std::string(eventKindName(e.kind)) +
      (e.device >= 0 ? " device " + std::to_string(e.device) : "") + ": " + e.message + "\n";
  }
  m[imu::livefield::Events] = lines;
  if (events)
  {
    *events = std::move(ev);
  }
}

std::vector<Event> LiveSession::takeEvents()
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  std::vector<Event> ev;
  ev.swap(this->PendingEvents);
  if (this->PendingEventsDropped > 0)
  {
    Event e;
    e.kind = Event::Kind::Info;
    e.hostTime = hostNow();
    e.message = std::to_string(this->PendingEventsDropped) + " more events were dropped";
    ev.push_back(e);
    this->PendingEventsDropped = 0;
  }
  return ev;
}

std::size_t LiveSession::pendingEvents() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->PendingEvents.size() + (this->PendingEventsDropped > 0 ? 1 : 0);
}

std::string LiveSession::sessionId() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->SessionId;
}

std::int64_t LiveSession::firstSample() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->FirstIndex;
}

std::int64_t LiveSession::sessionSamples() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->NextIndex;
}

std::size_t LiveSession::windowRows() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return static_cast<std::size_t>(this->NextIndex - this->FirstIndex);
}

double LiveSession::rate() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->Rate;
}

std::vector<DeviceInfo> LiveSession::devices() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->Devices;
}

SessionStats LiveSession::stats() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  SessionStats s = this->Counters;
  {
    std::lock_guard<std::mutex> q(this->QueueMutex);
    s.samplesReceived = this->Received;
    s.samplesDropped = this->Dropped;
    s.eventsDropped = this->EventsDropped;
    if (this->Cap)
    {
      std::lock_guard<std::mutex> c(this->Cap->mutex);
      s.rawBytes = this->Cap->bytes;
    }
  }
  if (this->TheAssembler)
  {
    s.missingCells = this->TheAssembler->missingCells();
    s.lateSamples = this->TheAssembler->lateSamples();
    s.gapSamples = this->TheAssembler->gapSamples();
  }
  if (this->TheDriver)
  {
    s.driver = this->TheDriver->stats();
  }
  if (this->Rec)
  {
    std::lock_guard<std::mutex> r(this->Rec->mutex);
    s.rowsRecorded = this->Rec->written;
    s.rowsNotRecorded = this->Rec->notRecorded;
    s.rowsHeld = this->Rec->pendingRows + this->Rec->heldRows;
    s.recordingFaults = this->Counters.recordingFaults + this->Rec->faults;
  }
  return s;
}

std::string LiveSession::motionPath() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->MotionPath;
}

std::string LiveSession::capturePath() const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  return this->CapturePath;
}

bool LiveSession::rowTimes(std::int64_t index, double& arrival, double& inWindow) const
{
  std::lock_guard<std::recursive_mutex> lock(this->ConsumerMutex);
  if (index < this->FirstIndex || index >= this->NextIndex || this->RingRows == 0)
  {
    return false;
  }
  const std::size_t slot =
    static_cast<std::size_t>(index % static_cast<std::int64_t>(this->RingRows));
  arrival = this->RingArrival[slot];
  inWindow = this->RingInWindow[slot];
  return true;
}

} // namespace live
} // namespace imu
