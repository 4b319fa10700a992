// SPDX-License-Identifier: BSD-3-Clause
// The live session's recorder thread (SessionRecorder.h).
#include "SessionRecorder.h"

#include "imu/base/FileIO.h"
#include "imu/base/LiveFields.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>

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
constexpr int Fields = LiveSession::Fields;
constexpr double NaN = std::numeric_limits<double>::quiet_NaN();
const char* const FieldSignal[4] = { "ACCEL", "GYRO", "MAGN", "ORNT" };

/// Seconds with millisecond resolution, for messages.
std::string secondsText(double s)
{
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.3f s", s);
  return buf;
}
} // namespace

void SessionRecorder::push(std::int64_t index, const double* cells)
{
  std::lock_guard<std::mutex> lock(this->mutex);
  if (this->pendingRows + this->heldRows >= this->maxHeldRows)
  {
    ++this->notRecorded; // the file gets an n/a row in its place
    return;
  }
  this->pending.push_back(static_cast<double>(index));
  this->pending.insert(this->pending.end(), cells, cells + this->devices() * Fields);
  ++this->pendingRows;
}

void SessionRecorder::run()
{
  const io::BlockFileSizeSignal blocked; // for the thread's lifetime, see BlockFileSizeSignal
  for (;;)
  {
    bool stopping = false;
    std::int64_t padTo = 0;
    {
      std::unique_lock<std::mutex> lock(this->mutex);
      this->wake.wait_for(lock, std::chrono::duration<double>(this->flushInterval),
        [this] { return this->stopRequested; });
      stopping = this->stopRequested;
      padTo = stopping ? this->endIndex : 0;
      this->held.insert(this->held.end(), this->pending.begin(), this->pending.end());
      this->heldCount += this->pendingRows;
      this->pending.clear();
      this->pendingRows = 0;
      this->heldRows = this->heldCount;
    }
    this->record(padTo);
    if (stopping)
    {
      this->finalise(padTo);
      break;
    }
  }
}

void SessionRecorder::record(std::int64_t padTo)
{
  if (this->heldCount == 0 && this->fileRows >= padTo)
  {
    return;
  }
  std::string why;
  bool ok = this->opened || this->open(why);
  ok = ok && this->append(padTo, why);
  std::lock_guard<std::mutex> lock(this->mutex);
  this->heldRows = this->heldCount;
  if (!ok && !this->faulted)
  {
    this->faulted = true;
    this->faultWhy = why;
    this->faultHostTime = hostNow();
    this->faultRow = this->fileRows;
    this->writtenAtFault = this->written;
    this->notRecordedAtFault = this->notRecorded;
    ++this->faults;
    const double holdSeconds = static_cast<double>(this->maxHeldRows) / this->rate;
    this->event(Event::Kind::RecordingFault,
      "recording paused at t = " + secondsText(static_cast<double>(this->fileRows) / this->rate) +
        ": " + why +
        ". The file keeps every row before that; the rows from there on are held in memory (up "
        "to " +
        secondsText(holdSeconds) +
        ") and written when the file system takes them again, rows beyond that " +
        "become n/a rows. Free space on the disk (or raise the file-size limit) to resume.");
  }
  else if (ok && this->faulted)
  {
    this->faulted = false;
    const std::uint64_t late = this->written - this->writtenAtFault;
    const std::uint64_t lost = this->notRecorded - this->notRecordedAtFault;
    this->event(Event::Kind::RecordingResumed,
      "recording resumed after " + secondsText(hostNow() - this->faultHostTime) +
        " (from t = " + secondsText(static_cast<double>(this->faultRow) / this->rate) +
        " of the session): " + std::to_string(late) +
        " rows held meanwhile were written late, in order; " + std::to_string(lost) +
        " rows could not be held and are n/a rows in the file");
  }
}

void SessionRecorder::event(Event::Kind kind, const std::string& message)
{
  Event e;
  e.kind = kind;
  e.hostTime = hostNow();
  e.message = message;
  this->events.push_back(e);
}

void SessionRecorder::formatRow(std::int64_t index, const double* cells)
{
  bids::Appender::appendCell(this->text, static_cast<double>(index) / this->rate);
  for (std::size_t d = 0; d < this->devices(); ++d)
  {
    const int n = this->withQuat[d] ? Fields : 9;
    for (int c = 0; c < n; ++c)
    {
      this->text.push_back('\t');
      if (cells)
      {
        bids::Appender::appendCell(this->text, cells[d * Fields + static_cast<std::size_t>(c)]);
      }
      else
      {
        this->text += "n/a";
      }
    }
  }
  this->text.push_back('\n');
}

bool SessionRecorder::open(std::string& why)
{
  const std::size_t stride = this->stride();
  const bool haveRow0 = this->heldCount > 0 && this->held[0] == 0.0;
  std::vector<double> row(stride, NaN);
  row[0] = 0.0;
  if (haveRow0)
  {
    std::copy(
      this->held.begin(), this->held.begin() + static_cast<std::ptrdiff_t>(stride), row.begin());
  }
  errno = 0;
  try
  {
    bids::WriteOptions wo;
    wo.datasetName = "IMUMotionCapture live recording";
    this->file.create(this->motionPath, this->table(row, 1), wo);
    bids::Appender::rewriteSidecar(this->jsonPath, false, 0.0, {});
    bids::Appender::addToScans(
      this->scansPath, this->scansName, this->participantsPath, this->subject);
  }
  catch (const std::exception& ex)
  {
    const int err = errno;
    why = std::string("cannot create the recording: ") + ex.what();
    if (err != 0 && why.find(std::strerror(err)) == std::string::npos)
    {
      why += " (" + io::writeErrorReason(err) + ")";
    }
    this->file.close();
    std::error_code ec;
    for (const std::string& p :
      { this->motionPath, this->channelsPath, this->jsonPath, this->jsonPath + ".tmp" })
    {
      fs::remove(p, ec);
    }
    if (!this->hadDescription)
    {
      fs::remove(this->descriptionPath, ec);
    }
    return false;
  }
  this->opened = true;
  this->fileRows = 1;
  if (haveRow0)
  {
    this->held.erase(this->held.begin(), this->held.begin() + static_cast<std::ptrdiff_t>(stride));
    --this->heldCount;
    std::lock_guard<std::mutex> lock(this->mutex);
    ++this->written;
    this->heldRows = this->heldCount;
  }
  return true;
}

bool SessionRecorder::append(std::int64_t padTo, std::string& why)
{
  const std::size_t stride = this->stride();
  std::size_t used = 0; // held rows written
  bool ok = true;
  // While faulted a single-row probe first: retrying a full disk costs one line.
  std::size_t chunk = this->faulted ? 1 : ChunkRows;
  while (ok)
  {
    this->text.clear();
    this->lineEnds.clear();
    this->heldAfter.clear();
    this->dataAfter.clear();
    std::size_t h = used, data = 0;
    std::int64_t index = this->fileRows;
    while (this->lineEnds.size() < chunk)
    {
      while (h < this->heldCount && static_cast<std::int64_t>(this->held[h * stride]) < index)
      {
        ++h; // (cannot happen: pushes come in index order) never write a row twice
      }
      const double* row = h < this->heldCount ? &this->held[h * stride] : nullptr;
      if (row && static_cast<std::int64_t>(row[0]) == index)
      {
        this->formatRow(index, row + 1);
        ++h;
        ++data;
      }
      else if (row || index < padTo)
      {
        this->formatRow(index, nullptr); // a row the session or the recorder could not keep
      }
      else
      {
        break;
      }
      ++index;
      this->lineEnds.push_back(this->text.size());
      this->heldAfter.push_back(h);
      this->dataAfter.push_back(data);
    }
    if (this->lineEnds.empty())
    {
      break;
    }
    const std::size_t lines = this->file.appendLines(this->text, this->lineEnds, why);
    if (lines > 0)
    {
      this->fileRows += static_cast<std::int64_t>(lines);
      used = this->heldAfter[lines - 1];
      std::lock_guard<std::mutex> lock(this->mutex);
      this->written += this->dataAfter[lines - 1];
      this->heldRows = this->heldCount - used;
    }
    ok = lines == this->lineEnds.size();
    chunk = ChunkRows;
  }
  this->held.erase(
    this->held.begin(), this->held.begin() + static_cast<std::ptrdiff_t>(used * stride));
  this->heldCount -= used;
  if (this->heldCount == 0 && this->held.capacity() > 4 * ChunkRows * stride)
  {
    this->held.shrink_to_fit(); // give back what a long fault held
  }
  return ok;
}

SignalTable SessionRecorder::table(const std::vector<double>& batch, std::size_t rows) const
{
  SignalTable t;
  t.samplingFrequency = this->rate;
  t.metadata = this->metadata;
  t.time.resize(rows);
  for (std::size_t r = 0; r < rows; ++r)
  {
    t.time[r] = batch[r * this->stride()] / this->rate;
  }
  for (std::size_t d = 0; d < this->devices(); ++d)
  {
    for (int f = 0; f < 4; ++f)
    {
      if (f == 3 && !this->withQuat[d])
      {
        continue;
      }
      const int n = f == 3 ? 4 : 3;
      const char* unit = f == 0 ? "m/s^2"
        : f == 1                ? "rad/s"
        : f == 2                ? this->magUnit.c_str()
                                : "n/a";
      Signal& s =
        t.addSignal(this->points[d], FieldSignal[f], unit, contractComponents(FieldSignal[f], n));
      for (std::size_t r = 0; r < rows; ++r)
      {
        const double* cells = &batch[r * this->stride() + 1 + d * Fields + 3 * f];
        for (int c = 0; c < n; ++c)
        {
          s.at(r, c) = cells[c];
        }
      }
    }
  }
  return t;
}

void SessionRecorder::finalise(std::int64_t endRows)
{
  this->file.close();
  std::map<std::string, std::uint64_t> counts;
  std::uint64_t written = 0, notRecorded = 0;
  {
    std::lock_guard<std::mutex> lock(this->mutex);
    this->notRecorded += this->heldCount; // the disk is still full: they cannot be kept
    this->heldCount = this->heldRows = 0;
    this->held.clear();
    counts = this->finalCounts;
    written = this->written;
    notRecorded = this->notRecorded;
    if (this->faulted)
    {
      const std::int64_t missing = std::max<std::int64_t>(0, endRows - this->fileRows);
      this->event(Event::Kind::RecordingFault,
        "recording incomplete: at stop it still could not be written (" + this->faultWhy +
          "): " + this->motionPath + " holds the session's rows up to t = " +
          secondsText(static_cast<double>(this->fileRows) / this->rate) + "; the last " +
          std::to_string(missing) + " rows (to t = " +
          secondsText(static_cast<double>(endRows) / this->rate) + ") are not in it");
    }
  }
  if (!this->opened)
  {
    return;
  }
  try
  {
    counts[imu::livefield::RowsRecorded] = written;
    counts[imu::livefield::RowsNotRecorded] = notRecorded;
    bids::Appender::rewriteSidecar(
      this->jsonPath, true, static_cast<double>(this->fileRows) / this->rate, counts);
  }
  catch (const std::exception& ex)
  {
    std::error_code ec;
    fs::remove(this->jsonPath + ".tmp", ec);
    std::lock_guard<std::mutex> lock(this->mutex);
    this->event(Event::Kind::RecordingFault,
      std::string(
        "the sidecar could not be completed at stop (it keeps its streaming form, without "
        "RecordingDuration): ") +
        ex.what());
  }
}

SessionRecorder::~SessionRecorder()
{
  {
    std::lock_guard<std::mutex> lock(this->mutex);
    this->stopRequested = true;
  }
  this->wake.notify_all();
  if (this->thread.joinable())
  {
    this->thread.join();
  }
}

void SessionRecorder::finish(const std::map<std::string, std::uint64_t>& counts, std::int64_t rows)
{
  {
    std::lock_guard<std::mutex> lock(this->mutex);
    this->stopRequested = true;
    this->finalCounts = counts;
    this->endIndex = rows;
  }
  this->wake.notify_all();
  if (this->thread.joinable())
  {
    this->thread.join();
  }
}

} // namespace live
} // namespace imu
