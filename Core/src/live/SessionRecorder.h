// SPDX-License-Identifier: BSD-3-Clause
// The recorder: a thread that appends rows to motion.tsv (faults: see
// "RECORDING FAULTS" in LiveSession.h).
//
// Rows travel consumer -> `pending` (under the mutex) -> `held` (the thread's,
// in session-index order) -> the file. File row k is session sample k: a row
// index without a row (refused because the hold was full, or skipped by the
// session) is written as an n/a row, so the file never jumps in time.
// Private to the live stage (src/live/); a LiveSession owns it.
#ifndef imu_SessionRecorder_h
#define imu_SessionRecorder_h

#include "imu/base/SignalTable.h"
#include "imu/io/MotionBIDSAppender.h"
#include "imu/live/LiveSession.h"

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace imu
{
namespace live
{

struct SessionRecorder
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
  std::int64_t endIndex =
    0; ///< at stop: rows of the session (the file is padded with n/a rows to it)
  std::map<std::string, std::uint64_t>
    finalCounts;                 ///< at stop: the session's counters, for the sidecar
  std::uint64_t written = 0;     ///< rows written with their values
  std::uint64_t notRecorded = 0; ///< rows refused (hold full) or still unwritten at stop
  std::uint64_t faults = 0;      ///< RecordingFault events
  std::vector<Event> events;     ///< for the consumer (poll, stop)

  // Recorder thread only.
  std::thread thread;
  bids::Appender file; ///< motion.tsv and its sidecar, written while they grow
  bool opened = false;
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
  std::vector<std::size_t> heldAfter,
    dataAfter; ///< scratch: held rows / value rows used up to each line

  std::size_t devices() const { return this->points.size(); }
  std::size_t stride() const
  {
    return 1 + this->devices() * static_cast<std::size_t>(LiveSession::Fields);
  }

  /// Consumer thread: queues row `index` (indices increase from push to push).
  void push(std::int64_t index, const double* cells);

  void run();

  /// Writes what is held (n/a rows for missing indices, and up to `padTo`),
  /// keeping the fault state and its events.
  void record(std::int64_t padTo);

  /// Under mutex.
  void event(Event::Kind kind, const std::string& message);

  /// Appends file row `index`: its values (cells: devices x Fields) or n/a.
  void formatRow(std::int64_t index, const double* cells);

  /// The dataset with its first row (the held row 0, else an n/a row)
  /// through imu::bids::write, so names, channels.tsv and the sidecar are
  /// exactly what the reader expects; then motion.tsv is reopened for
  /// appending. On failure nothing of it is left (no half dataset) and the
  /// next interval tries again.
  bool open(std::string& why);

  /// Appends the held rows from fileRows on (n/a rows for indices without a
  /// row, and up to `padTo`) in chunks. False (with `why`) when the file
  /// system refused; the file then ends with the last whole line that fitted
  /// and the rest stays held. The counters follow chunk by chunk, so that
  /// while a long hold is written back the rows arriving meanwhile find room.
  bool append(std::int64_t padTo, std::string& why);

  /// Table of `rows` rows of the batch, in the column order of formatRow().
  SignalTable table(const std::vector<double>& batch, std::size_t rows) const;

  /// At stop (recorder thread, after the last record()): closes motion.tsv,
  /// counts what is not in it and completes the sidecar.
  void finalise(std::int64_t endRows);

  ~SessionRecorder();

  /// Consumer thread: the last rows are pushed; the thread writes what it
  /// holds, pads the file with n/a rows to the session's `rows` and completes
  /// the sidecar with `counts`; joins it. Bounded: one more write attempt.
  void finish(const std::map<std::string, std::uint64_t>& counts, std::int64_t rows);
};

} // namespace live
} // namespace imu

#endif
