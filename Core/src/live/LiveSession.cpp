// SPDX-License-Identifier: BSD-3-Clause
#include "imu/live/LiveSession.h"

#include "imu/base/EntryList.h"

#include "imu/io/MotionBIDS.h"
#include "imu/base/TrackedPoints.h"
#include "imu/live/xbus/XBusCapture.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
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
#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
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
    std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; });
}

bool isDigits(const std::string& s)
{
  return !s.empty() &&
    std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
}

std::string utcNow(const char* format)
{
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof(buf), format, &tm);
  return buf;
}

/// Writes all of [data, data + n) to fd (retrying short writes and EINTR).
bool writeAll(int fd, const char* data, std::size_t n)
{
  while (n > 0)
  {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0)
    {
      if (errno == EINTR)
      {
        continue;
      }
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

/// Appends the shortest round-trip form of v ("n/a" for NaN), the format
/// imu::bids::write uses, so appended rows read back like written ones.
void appendNumber(std::string& line, double v)
{
  if (std::isnan(v))
  {
    line += "n/a";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  line.append(buf, r.ptr);
}

const char* const FieldSignal[4] = { "ACCEL", "GYRO", "MAGN", "ORNT" };

/// SIGXFSZ blocked in the calling thread while the object lives. A write(2)
/// that would take a file past RLIMIT_FSIZE makes the kernel send SIGXFSZ to
/// the writing thread (to that thread only: verified on this project's Linux
/// 6.18 by LiveSession.RecordingSurvivesTheFileSizeLimit) and, when the
/// thread blocks it, write the part that fits and then fail with EFBIG. The
/// signal's default action ends the whole process with a core dump, which in
/// ParaView would take the session on screen and every unsaved pipeline with
/// it, for a file that merely got too big. So the recorder's thread blocks it
/// for its whole life (it runs only the writes of this file; a signal left
/// pending there is discarded when the thread ends) and the raw capture's
/// writes, on the consumer thread (ParaView's main thread), block it around
/// each call and take the signal their own write raised before unblocking,
/// so it is never delivered later. The process's disposition is never
/// changed: ignoring SIGXFSZ process-wide would change it for the host
/// application's own writes too.
class BlockFileSizeSignal
{
public:
  BlockFileSizeSignal()
  {
    sigemptyset(&this->Set);
    sigaddset(&this->Set, SIGXFSZ);
    pthread_sigmask(SIG_BLOCK, &this->Set, &this->Old);
    sigset_t pending;
    sigemptyset(&pending);
    sigpending(&pending);
    this->WasPending = sigismember(&pending, SIGXFSZ) == 1;
  }
  ~BlockFileSizeSignal()
  {
    const int saved = errno;
    if (sigismember(&this->Old, SIGXFSZ) != 1)
    {
      sigset_t pending;
      sigemptyset(&pending);
      sigpending(&pending);
      if (!this->WasPending && sigismember(&pending, SIGXFSZ) == 1)
      {
        const timespec zero{ 0, 0 };
        while (sigtimedwait(&this->Set, nullptr, &zero) < 0 && errno == EINTR)
        {
        }
      }
    }
    pthread_sigmask(SIG_SETMASK, &this->Old, nullptr);
    errno = saved;
  }
  BlockFileSizeSignal(const BlockFileSizeSignal&) = delete;
  BlockFileSizeSignal& operator=(const BlockFileSizeSignal&) = delete;

private:
  sigset_t Set;
  sigset_t Old;
  bool WasPending = false;
};

/// strerror, naming the file-size limit for EFBIG ("File too large" alone
/// does not say which limit).
std::string systemError(int err)
{
  std::string s = std::strerror(err);
  if (err == EFBIG)
  {
    s += " (the file-size limit RLIMIT_FSIZE, ulimit -f, was reached)";
  }
  return s;
}

/// Seconds with millisecond resolution, for messages.
std::string secondsText(double s)
{
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.3f s", s);
  return buf;
}
} // namespace

// ---------------------------------------------------------------------------
// The recorder: a thread that appends rows to motion.tsv (faults: see
// "RECORDING FAULTS" in LiveSession.h).
//
// Rows travel consumer -> `pending` (under the mutex) -> `held` (the thread's,
// in session-index order) -> the file. File row k is session sample k: a row
// index without a row (refused because the hold was full, or skipped by the
// session) is written as an n/a row, so the file never jumps in time.

struct LiveSession::Recorder
{
  /// File rows formatted and written at once (one write(2) + fdatasync).
  static constexpr std::size_t ChunkRows = 4096;

  // Fixed at open (consumer thread, before the thread starts).
  std::string motionPath;
  std::string jsonPath;
  std::string channelsPath;
  std::string descriptionPath; ///< dataset_description.json at the root
  bool hadDescription = true;  ///< it existed before this recording
  double rate = 0.0;
  std::vector<std::string> points;
  std::vector<bool> withQuat;
  bool layoutFixed = false; ///< withQuat set (consumer thread, before the first push)
  std::string magUnit;
  std::map<std::string, std::string> metadata;
  double flushInterval = 0.25;
  std::size_t maxHeldRows = 0; ///< pending + held rows at most
  std::string scansPath, scansName, participantsPath, subject;

  // Shared with the consumer, under mutex.
  std::mutex mutex;
  std::condition_variable wake;
  std::vector<double> pending; ///< rows: index, then devices x Fields cells
  std::size_t pendingRows = 0;
  std::size_t heldRows = 0; ///< rows the thread holds, not written yet
  bool stopRequested = false;
  std::int64_t endIndex = 0; ///< at stop: rows of the session (the file is padded with n/a rows to it)
  std::map<std::string, std::uint64_t> finalCounts; ///< at stop: the session's counters, for the sidecar
  std::uint64_t written = 0;     ///< rows written with their values
  std::uint64_t notRecorded = 0; ///< rows refused (hold full) or still unwritten at stop
  std::uint64_t faults = 0;      ///< RecordingFault events
  std::vector<Event> events;     ///< for the consumer (poll, stop)

  // Recorder thread only.
  std::thread thread;
  int fd = -1;
  bool opened = false;
  off_t goodSize = 0;        ///< motion.tsv's size after the last whole, synced line
  std::int64_t fileRows = 0; ///< rows in motion.tsv = session index of the next one
  std::vector<double> held;  ///< rows taken from pending, in index order
  std::size_t heldCount = 0;
  bool faulted = false;
  std::string faultWhy;
  double faultHostTime = 0.0;
  std::int64_t faultRow = 0;
  std::uint64_t writtenAtFault = 0, notRecordedAtFault = 0;
  std::string text;                  ///< scratch: the chunk being written
  std::vector<std::size_t> lineEnds; ///< scratch: end of each line in text
  std::vector<std::size_t> heldAfter, dataAfter; ///< scratch: held rows / value rows used up to each line

  std::size_t devices() const { return this->points.size(); }
  std::size_t stride() const { return 1 + this->devices() * static_cast<std::size_t>(Fields); }

  /// Consumer thread: queues row `index` (indices increase from push to push).
  void push(std::int64_t index, const double* cells)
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

  void run()
  {
    const BlockFileSizeSignal blocked; // for the thread's lifetime, see BlockFileSizeSignal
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

  /// Writes what is held (n/a rows for missing indices, and up to `padTo`),
  /// keeping the fault state and its events.
  void record(std::int64_t padTo)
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
        "recording paused at t = " + secondsText(static_cast<double>(this->fileRows) / this->rate) + ": " + why +
          ". The file keeps every row before that; the rows from there on are held in memory (up to " +
          secondsText(holdSeconds) + ") and written when the file system takes them again, rows beyond that " +
          "become n/a rows. Free space on the disk (or raise the file-size limit) to resume.");
    }
    else if (ok && this->faulted)
    {
      this->faulted = false;
      const std::uint64_t late = this->written - this->writtenAtFault;
      const std::uint64_t lost = this->notRecorded - this->notRecordedAtFault;
      this->event(Event::Kind::RecordingResumed,
        "recording resumed after " + secondsText(hostNow() - this->faultHostTime) + " (from t = " +
          secondsText(static_cast<double>(this->faultRow) / this->rate) + " of the session): " +
          std::to_string(late) + " rows held meanwhile were written late, in order; " + std::to_string(lost) +
          " rows could not be held and are n/a rows in the file");
    }
  }

  /// Under mutex.
  void event(Event::Kind kind, const std::string& message)
  {
    Event e;
    e.kind = kind;
    e.hostTime = hostNow();
    e.message = message;
    this->events.push_back(e);
  }

  /// Appends file row `index`: its values (cells: devices x Fields) or n/a.
  void formatRow(std::int64_t index, const double* cells)
  {
    appendNumber(this->text, static_cast<double>(index) / this->rate);
    for (std::size_t d = 0; d < this->devices(); ++d)
    {
      const int n = this->withQuat[d] ? Fields : 9;
      for (int c = 0; c < n; ++c)
      {
        this->text.push_back('\t');
        if (cells)
        {
          appendNumber(this->text, cells[d * Fields + static_cast<std::size_t>(c)]);
        }
        else
        {
          this->text += "n/a";
        }
      }
    }
    this->text.push_back('\n');
  }

  /// The dataset with its first row (the held row 0, else an n/a row)
  /// through imu::bids::write, so names, channels.tsv and the sidecar are
  /// exactly what the reader expects; then motion.tsv is reopened for
  /// appending. On failure nothing of it is left (no half dataset) and the
  /// next interval tries again.
  bool open(std::string& why)
  {
    const std::size_t stride = this->stride();
    const bool haveRow0 = this->heldCount > 0 && this->held[0] == 0.0;
    std::vector<double> row(stride, NaN);
    row[0] = 0.0;
    if (haveRow0)
    {
      std::copy(this->held.begin(), this->held.begin() + static_cast<std::ptrdiff_t>(stride), row.begin());
    }
    errno = 0;
    try
    {
      bids::WriteOptions wo;
      wo.datasetName = "IMUMotionCapture live recording";
      bids::write(this->motionPath, this->table(row, 1), wo);
      this->rewriteJson(false, 0);
      this->writeScans();
      this->fd = ::open(this->motionPath.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
      if (this->fd < 0)
      {
        throw bids::Error(this->motionPath, 0, 0, "cannot reopen for appending: " + systemError(errno));
      }
      if (::fdatasync(this->fd) != 0)
      {
        throw bids::Error(this->motionPath, 0, 0, "cannot flush: " + systemError(errno));
      }
      struct stat st;
      if (::fstat(this->fd, &st) != 0)
      {
        throw bids::Error(this->motionPath, 0, 0, "cannot stat: " + systemError(errno));
      }
      this->goodSize = st.st_size;
    }
    catch (const std::exception& ex)
    {
      const int err = errno;
      why = std::string("cannot create the recording: ") + ex.what();
      if (err != 0 && why.find(std::strerror(err)) == std::string::npos)
      {
        why += " (" + systemError(err) + ")";
      }
      if (this->fd >= 0)
      {
        ::close(this->fd);
        this->fd = -1;
      }
      std::error_code ec;
      for (const std::string& p : { this->motionPath, this->channelsPath, this->jsonPath, this->jsonPath + ".tmp" })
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

  /// Appends the held rows from fileRows on (n/a rows for indices without a
  /// row, and up to `padTo`) in chunks. False (with `why`) when the file
  /// system refused; the file then ends with the last whole line that fitted
  /// and the rest stays held. The counters follow chunk by chunk, so that
  /// while a long hold is written back the rows arriving meanwhile find room.
  bool append(std::int64_t padTo, std::string& why)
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
      const std::size_t lines = this->appendLines(why);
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
    this->held.erase(this->held.begin(), this->held.begin() + static_cast<std::ptrdiff_t>(used * stride));
    this->heldCount -= used;
    if (this->heldCount == 0 && this->held.capacity() > 4 * ChunkRows * stride)
    {
      this->held.shrink_to_fit(); // give back what a long fault held
    }
    return ok;
  }

  /// Makes room for `n` bytes at `offset` (the end of motion.tsv) before
  /// they are written, so that a write does not go in only in part: a reader
  /// opening the file, or a kill, at that moment would find half a line.
  /// Within the file-size limit (RLIMIT_FSIZE, checked here: EFBIG) and
  /// reserved on the disk (fallocate, FALLOC_FL_KEEP_SIZE: ENOSPC, EDQUOT).
  /// False with errno set. A file system that cannot reserve (EOPNOTSUPP)
  /// is just written to: appendLines() then cuts back what went in in part.
  bool reserve(off_t offset, std::size_t n)
  {
    rlimit limit{};
    if (::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      static_cast<rlim_t>(offset) + n > limit.rlim_cur)
    {
      errno = EFBIG;
      return false;
    }
    int r = 0;
    do
    {
      r = ::fallocate(this->fd, FALLOC_FL_KEEP_SIZE, offset, static_cast<off_t>(n));
    } while (r != 0 && errno == EINTR);
    return r == 0 || errno == EOPNOTSUPP || errno == ENOSYS || errno == EINVAL;
  }

  /// Writes `text` (whole lines) and syncs it; returns the number of lines
  /// now in the file. On failure (`why`) whatever part went in is cut back,
  /// then line by line what still fits is put in, so the file ends with the
  /// last whole line the file system took (never half a line).
  std::size_t appendLines(std::string& why)
  {
    if (this->reserve(this->goodSize, this->text.size()) &&
      writeAll(this->fd, this->text.data(), this->text.size()) && ::fdatasync(this->fd) == 0)
    {
      this->goodSize += static_cast<off_t>(this->text.size());
      return this->lineEnds.size();
    }
    why = "cannot append to " + this->motionPath + ": " + systemError(errno);
    if (::ftruncate(this->fd, this->goodSize) != 0)
    {
      why += "; cutting the last line back failed too: " + systemError(errno);
      return 0;
    }
    off_t size = this->goodSize;
    std::size_t lines = 0, from = 0;
    while (lines < this->lineEnds.size() && this->reserve(size, this->lineEnds[lines] - from) &&
      writeAll(this->fd, this->text.data() + from, this->lineEnds[lines] - from))
    {
      size += static_cast<off_t>(this->lineEnds[lines] - from);
      from = this->lineEnds[lines];
      ++lines;
    }
    if (::ftruncate(this->fd, size) != 0 || (lines > 0 && ::fdatasync(this->fd) != 0))
    {
      if (::ftruncate(this->fd, this->goodSize) != 0)
      {
        why += "; cutting the last line back failed too: " + systemError(errno);
      }
      return 0;
    }
    this->goodSize = size;
    return lines;
  }

  /// Table of `rows` rows of the batch, in the column order of formatRow().
  SignalTable table(const std::vector<double>& batch, std::size_t rows) const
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
        const char* unit = f == 0 ? "m/s^2" : f == 1 ? "rad/s" : f == 2 ? this->magUnit.c_str() : "n/a";
        Signal& s = t.addSignal(this->points[d], FieldSignal[f], unit, contractComponents(FieldSignal[f], n));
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

  /// At stop (recorder thread, after the last record()): closes motion.tsv,
  /// counts what is not in it and completes the sidecar.
  void finalise(std::int64_t endRows)
  {
    if (this->fd >= 0)
    {
      ::close(this->fd); // every chunk was synced when written
      this->fd = -1;
    }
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
          "recording incomplete: at stop it still could not be written (" + this->faultWhy + "): " +
            this->motionPath + " holds the session's rows up to t = " +
            secondsText(static_cast<double>(this->fileRows) / this->rate) + "; the last " +
            std::to_string(missing) + " rows (to t = " + secondsText(static_cast<double>(endRows) / this->rate) +
            ") are not in it");
      }
    }
    if (!this->opened)
    {
      return;
    }
    try
    {
      counts["LiveRowsRecorded"] = written;
      counts["LiveRowsNotRecorded"] = notRecorded;
      this->rewriteJson(true, static_cast<std::uint64_t>(this->fileRows), counts);
    }
    catch (const std::exception& ex)
    {
      std::error_code ec;
      fs::remove(this->jsonPath + ".tmp", ec);
      std::lock_guard<std::mutex> lock(this->mutex);
      this->event(Event::Kind::RecordingFault,
        std::string("the sidecar could not be completed at stop (it keeps its streaming form, without "
                    "RecordingDuration): ") + ex.what());
    }
  }

  /// motion.json without RecordingDuration while streaming (final = false)
  /// or with the duration of `rows` rows (final = true); atomic replace.
  void rewriteJson(bool final, std::uint64_t rows, const std::map<std::string, std::uint64_t>& counts = {})
  {
    nlohmann::ordered_json j;
    {
      std::ifstream in(this->jsonPath);
      if (!in)
      {
        throw bids::Error(this->jsonPath, 0, 0, "cannot read back the sidecar");
      }
      j = nlohmann::ordered_json::parse(in, nullptr, false);
      if (j.is_discarded() || !j.is_object())
      {
        throw bids::Error(this->jsonPath, 0, 0, "cannot parse back the sidecar");
      }
    }
    j.erase("RecordingDuration");
    if (final)
    {
      j["RecordingDuration"] = static_cast<double>(rows) / this->rate;
      for (const auto& kv : counts)
      {
        j[kv.first] = kv.second;
      }
    }
    const std::string tmp = this->jsonPath + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out << j.dump(2) << '\n';
      out.flush();
      if (!out)
      {
        const int err = errno;
        throw bids::Error(tmp, 0, 0, "write error" + (err ? ": " + systemError(err) : std::string()));
      }
    }
    std::error_code ec;
    fs::rename(tmp, this->jsonPath, ec);
    if (ec)
    {
      throw bids::Error(this->jsonPath, 0, 0, "cannot replace the sidecar: " + ec.message());
    }
  }

  /// scans.tsv of the subject (session) folder and participants.tsv at the
  /// root: one line each, added to files that may exist already.
  void writeScans()
  {
    auto appendLine = [](const std::string& path, const std::string& header, const std::string& line,
                        const std::string& unlessContains) {
      std::string old;
      {
        std::ifstream in(path, std::ios::binary);
        if (in)
        {
          std::ostringstream ss;
          ss << in.rdbuf();
          old = ss.str();
        }
      }
      if (!unlessContains.empty() && old.find(unlessContains) != std::string::npos)
      {
        return;
      }
      std::ofstream out(path, std::ios::binary | std::ios::app);
      if (old.empty())
      {
        out << header << '\n';
      }
      else if (old.back() != '\n')
      {
        out << '\n';
      }
      out << line << '\n';
      out.flush();
      if (!out)
      {
        throw bids::Error(path, 0, 0, "write error");
      }
    };
    appendLine(this->scansPath, "filename\tacq_time", this->scansName + "\t" + utcNow("%Y-%m-%dT%H:%M:%S"),
      this->scansName + "\t");
    appendLine(this->participantsPath, "participant_id", "sub-" + this->subject, "sub-" + this->subject + "\n");
  }

  ~Recorder()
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
    if (this->fd >= 0)
    {
      ::close(this->fd);
    }
  }

  /// Consumer thread: the last rows are pushed; the thread writes what it
  /// holds, pads the file with n/a rows to the session's `rows` and completes
  /// the sidecar with `counts`; joins it. Bounded: one more write attempt.
  void finish(const std::map<std::string, std::uint64_t>& counts, std::int64_t rows)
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
};

// ---------------------------------------------------------------------------
// The raw capture: every byte the devices sent with its arrival time, in the
// XBus capture format (imu/XBusCapture.h), so the session can be decoded
// again through the same Parser and Assembler. Driver threads only queue the
// bytes in memory (bounded); the consumer thread writes them at every flush
// interval, with SIGXFSZ blocked (see BlockFileSizeSignal), so no file write
// happens on a driver thread. The capture's header needs the devices and the
// session start (the first sample's arrival, known at the first poll). At
// its first write fault the capture stops: its file is cut back to the last
// whole record (decodable), the fault is reported once, and later bytes are
// counted as not captured.
struct LiveSession::Capture
{
  struct Held
  {
    int device;
    double hostTime;
    std::size_t offset; ///< into heldBytes
    std::size_t size;
    int mark; ///< -1: bytes; 1: device lost; 0: device back
  };
  static constexpr std::size_t MaxHeldBytes = std::size_t(64) << 20;

  std::mutex mutex;
  std::string path;
  // Under mutex:
  std::vector<Held> held;
  std::vector<std::uint8_t> heldBytes;
  std::uint64_t bytes = 0;   ///< device bytes in the file
  std::uint64_t dropped = 0; ///< device bytes not captured (queue full, after a fault)
  std::string error;
  bool errorReported = false;
  // Consumer thread only:
  std::unique_ptr<xbus::CaptureWriter> writer;
  std::vector<Held> spare; ///< swapped with held when writing
  std::vector<std::uint8_t> spareBytes;
  std::uint64_t goodFileBytes = 0; ///< file size after the last successful flush
  double lastFlush = 0.0;

  /// Driver threads: queues the bytes.
  void write(int device, const std::uint8_t* data, std::size_t n)
  {
    const double t = hostNow();
    std::lock_guard<std::mutex> lock(this->mutex);
    if (!this->error.empty() || this->heldBytes.size() + n > MaxHeldBytes)
    {
      this->dropped += n;
      return;
    }
    this->held.push_back(Held{ device, t, this->heldBytes.size(), n, -1 });
    this->heldBytes.insert(this->heldBytes.end(), data, data + n);
  }

  /// Consumer thread: a device lost or back, in order with the bytes.
  void mark(int device, double hostTime, bool lost)
  {
    std::lock_guard<std::mutex> lock(this->mutex);
    if (this->error.empty())
    {
      this->held.push_back(Held{ device, hostTime, 0, 0, lost ? 1 : 0 });
    }
  }

  /// Consumer thread: creates the file (at the first poll with a sample).
  void open(const std::vector<DeviceInfo>& devices, double rate, const std::string& magUnit, double start)
  {
    if (this->writer)
    {
      return;
    }
    {
      std::lock_guard<std::mutex> lock(this->mutex);
      if (!this->error.empty())
      {
        return;
      }
    }
    const BlockFileSizeSignal blocked;
    errno = 0;
    try
    {
      this->writer = std::make_unique<xbus::CaptureWriter>(this->path, devices, rate, magUnit, start);
    }
    catch (const std::exception& ex)
    {
      this->fail(ex.what(), errno);
      return;
    }
    this->drain();
  }

  /// Consumer thread: writes the queue at most every `interval` s.
  void flush(double interval)
  {
    const double now = hostNow();
    if (this->writer && now - this->lastFlush >= interval)
    {
      const BlockFileSizeSignal blocked;
      this->drain();
      this->lastFlush = now;
    }
  }

  /// Consumer thread, at stop.
  void close()
  {
    if (!this->writer)
    {
      return;
    }
    const BlockFileSizeSignal blocked;
    this->drain();
    if (this->writer)
    {
      errno = 0;
      try
      {
        this->writer->close();
      }
      catch (const std::exception& ex)
      {
        this->fail(ex.what(), errno);
      }
      this->writer.reset();
    }
  }

  /// Hands the queue to the writer and flushes it (SIGXFSZ blocked by the caller).
  void drain()
  {
    {
      std::lock_guard<std::mutex> lock(this->mutex);
      this->spare.swap(this->held);
      this->spareBytes.swap(this->heldBytes);
    }
    std::uint64_t n = 0;
    errno = 0;
    try
    {
      for (const Held& h : this->spare)
      {
        if (h.mark >= 0)
        {
          this->writer->mark(h.device, h.hostTime, h.mark == 1);
        }
        else
        {
          this->writer->write(h.device, h.hostTime, this->spareBytes.data() + h.offset, h.size);
          n += h.size;
        }
      }
      this->writer->flush();
      this->goodFileBytes = this->writer->bytesWritten();
      std::lock_guard<std::mutex> lock(this->mutex);
      this->bytes += n;
    }
    catch (const std::exception& ex)
    {
      std::uint64_t lost = 0;
      for (const Held& h : this->spare)
      {
        lost += h.size;
      }
      {
        std::lock_guard<std::mutex> lock(this->mutex);
        this->dropped += lost;
      }
      this->fail(ex.what(), errno);
    }
    this->spare.clear();
    this->spareBytes.clear();
  }

  /// The first fault: stop capturing, cut the file back to its last whole
  /// record (or remove it when nothing whole was written).
  void fail(const std::string& what, int err)
  {
    {
      std::lock_guard<std::mutex> lock(this->mutex);
      if (this->error.empty())
      {
        this->error = what;
        if (err != 0 && this->error.find(std::strerror(err)) == std::string::npos)
        {
          this->error += " (" + systemError(err) + ")";
        }
      }
      for (const Held& h : this->held)
      {
        this->dropped += h.size;
      }
      this->held.clear();
      this->heldBytes.clear();
    }
    if (this->writer)
    {
      try
      {
        this->writer->close();
      }
      catch (const std::exception&)
      {
        // Already failing; the file is cut back below.
      }
      this->writer.reset();
    }
    std::error_code ec;
    if (this->goodFileBytes == 0)
    {
      fs::remove(this->path, ec);
    }
    else
    {
      fs::resize_file(this->path, this->goodFileBytes, ec);
    }
  }
};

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
    const std::string which = "Mapping entry " + std::to_string(e.index) + " \"" + imu::text::printable(e.text) + "\"";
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
      throw DriverError("the subject label \"" + o.subject + "\" must be letters and digits only (BIDS)");
    }
    if (!o.session.empty() && !isLabel(o.session))
    {
      throw DriverError("the session label \"" + o.session + "\" must be letters and digits only (BIDS)");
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
      throw DriverError(
        "the tracking system label \"" + o.trackingSystem + "\" must be letters and digits only (BIDS)");
    }
    fs::path subDir = fs::path(o.recordingDirectory) / ("sub-" + o.subject);
    std::string stem = "sub-" + o.subject;
    if (!o.session.empty())
    {
      subDir /= "ses-" + o.session;
      stem += "_ses-" + o.session;
    }
    const fs::path motionDir = subDir / "motion";
    auto nameFor = [&](const std::string& run) {
      return stem + "_task-" + o.task + "_run-" + run + "_tracksys-" + o.trackingSystem + "_motion.tsv";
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
      throw DriverError("cannot create the recording folder " + motionDir.string() + ": " + ec.message());
    }
    motionPath = (motionDir / nameFor(run)).string();
    scansPath = (subDir / (stem + "_scans.tsv")).string();
    scansName = "motion/" + nameFor(run);
    participantsPath = (fs::path(o.recordingDirectory) / "participants.tsv").string();
  }

  if (o.rawCapture && motionPath.empty())
  {
    // Before any session state is set: a refused start leaves no half session.
    throw DriverError("a raw capture needs a recording directory: set RecordingDirectory, or turn RawCapture off");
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
    this->SessionId = utcNow("%Y%m%dT%H%M%SZ") + "-" + buf;
  }

  if (o.rawCapture)
  {
    auto cap = std::make_unique<Capture>();
    cap->path = motionPath.substr(0, motionPath.size() - std::string("_motion.tsv").size()) + "_raw.xbuscap";
    this->CapturePath = cap->path;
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
  auto fail = [&](const std::string& sentence) {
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
    auto rec = std::make_unique<Recorder>();
    rec->motionPath = motionPath;
    rec->jsonPath = motionPath.substr(0, motionPath.size() - 4) + ".json";
    rec->channelsPath = motionPath.substr(0, motionPath.size() - std::string("_motion.tsv").size()) + "_channels.tsv";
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
    rec->metadata["LiveSessionId"] = this->SessionId;
    rec->flushInterval = o.flushInterval;
    const std::size_t rowBytes = sizeof(double) * (1 + this->Devices.size() * Fields);
    rec->maxHeldRows = std::max<std::size_t>(1000, o.recordingHoldBytes / rowBytes);
    rec->scansPath = scansPath;
    rec->scansName = scansName;
    rec->participantsPath = participantsPath;
    rec->subject = o.subject;
    rec->thread = std::thread(&Recorder::run, rec.get());
    this->Rec = std::move(rec);
  }

  this->TheDriver = std::move(driver);
  this->Streaming = true;
}

void LiveSession::clearSession()
{
  std::unique_ptr<Capture> cap;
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
  Capture* cap = nullptr;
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
  const std::size_t slot = static_cast<std::size_t>(index % static_cast<std::int64_t>(this->RingRows));
  const bool evict = this->NextIndex - this->FirstIndex >= static_cast<std::int64_t>(this->RingRows);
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
      const std::int64_t maxLagRows = static_cast<std::int64_t>(std::ceil(this->Active.maxLag * this->Rate));
      this->TheAssembler = std::make_unique<Assembler>(
        static_cast<int>(this->Devices.size()), this->Rate, s.hostTime, std::max<std::int64_t>(1, maxLagRows));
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
  if ((dropped == this->ReportedDropped && late == this->ReportedLate) || now - this->LostReportTime < 1.0)
  {
    return;
  }
  std::string what;
  if (dropped > this->ReportedDropped)
  {
    what = std::to_string(dropped - this->ReportedDropped) +
      " samples dropped: the session's queue was full because the pipeline was not updated for about 2 s "
      "of stream (dragging a view pauses live updates; a script must keep polling)";
  }
  if (late > this->ReportedLate)
  {
    what += (what.empty() ? "" : "; ") + std::to_string(late - this->ReportedLate) +
      " samples came later than MaxLag after their row and were left missing (raise MaxLag if the devices "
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
  const auto deadline = clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(t));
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
    while (this->Queue.empty() && this->QueuedEvents.empty() && this->Accepting && this->StopCount == stops)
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
    this->Rec->finish({ { "LiveSessionSamples", static_cast<std::uint64_t>(this->NextIndex) },
                        { "LiveSamplesReceived", st.samplesReceived }, { "LiveSamplesDropped", st.samplesDropped },
                        { "LiveMissingCells", st.missingCells }, { "LiveLateSamples", st.lateSamples },
                        { "LiveGapSamples", st.gapSamples }, { "LivePacketErrors", st.driver.packetErrors },
                        { "LiveTimeouts", st.driver.timeouts }, { "LiveDeviceLosses", st.driver.deviceLosses } },
      this->NextIndex);
    std::lock_guard<std::mutex> r(this->Rec->mutex);
    this->Counters.rowsRecorded = this->Rec->written;
    this->Counters.rowsNotRecorded = this->Rec->notRecorded;
    this->Counters.rowsHeld = 0;
    this->Counters.recordingFaults += this->Rec->faults;
    this->Rec->faults = 0; // counted here from now on
  }
  {
    std::unique_ptr<Capture> cap;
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
    e.message = error.empty()
      ? "raw capture incomplete: " + std::to_string(dropped) + " bytes were not captured (the queue was full)"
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
    out.metadata["LiveStream"] = "1";
    out.metadata["LiveStreaming"] = "0";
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
    same = s.point == this->Devices[layout[i].first].point && s.type == FieldSignal[layout[i].second];
  }
  if (!same)
  {
    out.signals.clear();
    for (const auto& l : layout)
    {
      const int f = l.second;
      const int n = f == 3 ? 4 : 3;
      const std::string unit = f == 0 ? "m/s^2" : f == 1 ? "rad/s" : f == 2 ? this->MagUnit : "n/a";
      out.addSignal(this->Devices[l.first].point, FieldSignal[f], unit, contractComponents(FieldSignal[f], n));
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
  const std::size_t first =
    this->RingRows ? static_cast<std::size_t>(this->FirstIndex % static_cast<std::int64_t>(this->RingRows)) : 0;
  const std::size_t head = std::min(rows, this->RingRows - first);
  for (std::size_t i = 0; i < layout.size(); ++i)
  {
    Signal& s = out.signals[i];
    const std::size_t n = layout[i].second == 3 ? 4 : 3;
    const std::size_t channel = layout[i].first * Fields + 3 * static_cast<std::size_t>(layout[i].second);
    s.values.resize(rows * n);
    const double* block = &this->Ring[channel * this->RingRows];
    std::copy(block + first * n, block + (first + head) * n, s.values.begin());
    std::copy(block, block + (rows - head) * n, s.values.begin() + static_cast<std::ptrdiff_t>(head * n));
    for (std::size_t c = 0; c < n; ++c)
    {
      const long long m = this->RingMissing[channel + c];
      if (m > 0)
      {
        const std::string comp = layout[i].second == 3 ? "quat_" + s.componentNames[c] : s.componentNames[c];
        out.missingPerChannel[s.name() + "_" + comp] = m;
      }
    }
  }
  // Metadata.
  const SessionStats st = this->stats();
  std::vector<Event> ev = this->takeEvents();
  auto& m = out.metadata;
  m.clear();
  m["LiveStream"] = "1";
  m["LiveSessionId"] = this->SessionId;
  m["LiveFirstSample"] = std::to_string(this->FirstIndex);
  m["LiveSessionSamples"] = std::to_string(this->NextIndex);
  m["LiveDriver"] = this->TheDriver ? this->TheDriver->name() : std::string();
  m["LiveStreaming"] = this->Streaming ? "1" : "0";
  m["TrackingSystemName"] = this->Active.trackingSystem;
  m["LiveSamplesReceived"] = std::to_string(st.samplesReceived);
  m["LiveSamplesDropped"] = std::to_string(st.samplesDropped);
  m["LiveEventsDropped"] = std::to_string(st.eventsDropped);
  m["LiveMissingCells"] = std::to_string(st.missingCells);
  m["LiveLateSamples"] = std::to_string(st.lateSamples);
  m["LiveGapSamples"] = std::to_string(st.gapSamples);
  m["LivePacketErrors"] = std::to_string(st.driver.packetErrors);
  m["LiveCounterGaps"] = std::to_string(st.driver.counterGaps);
  m["LiveTimeouts"] = std::to_string(st.driver.timeouts);
  m["LiveDeviceLosses"] = std::to_string(st.driver.deviceLosses);
  m["LiveRowsRecorded"] = std::to_string(st.rowsRecorded);
  m["LiveRowsNotRecorded"] = std::to_string(st.rowsNotRecorded);
  m["LiveRowsHeld"] = std::to_string(st.rowsHeld);
  m["LiveRecordingFaults"] = std::to_string(st.recordingFaults);
  m["LiveRecording"] = this->MotionPath;
  std::string devs;
  for (const auto& d : this->Devices)
  {
    devs += (devs.empty() ? "" : ";") + d.id + "=" + d.point;
  }
  m["LiveDevices"] = devs;
  std::string lines;
  for (const auto& e : ev)
  {
    lines += std::string(eventKindName(e.kind)) + (e.device >= 0 ? " device " + std::to_string(e.device) : "") +
      ": " + e.message + "\n";
  }
  m["LiveEvents"] = lines;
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
  const std::size_t slot = static_cast<std::size_t>(index % static_cast<std::int64_t>(this->RingRows));
  arrival = this->RingArrival[slot];
  inWindow = this->RingInWindow[slot];
  return true;
}

} // namespace live
} // namespace imu
