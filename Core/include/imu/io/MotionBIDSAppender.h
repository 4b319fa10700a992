// SPDX-License-Identifier: BSD-3-Clause
// A Motion-BIDS recording written while it grows: the live recorder's file
// side (imu/live/LiveSession.h). The recording is created by imu::bids::write
// with its first rows (so names, channels.tsv and the sidecar are exactly what
// the reader expects), then motion.tsv is appended to in whole lines: room for
// each batch is reserved first (the file-size limit and the disk's space), and
// whatever part of a batch did not go in is cut back, so the file always ends
// with the last whole line the file system took and a reader opening it at
// any moment finds a valid recording. The sidecar is rewritten atomically
// (streaming form without RecordingDuration, then the final one at the end).
// POSIX (write, fdatasync, fallocate, ftruncate).
#ifndef imu_MotionBIDSAppender_h
#define imu_MotionBIDSAppender_h

#include "imu/base/SignalTable.h"
#include "imu/io/MotionBIDS.h"

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <sys/types.h>

namespace imu
{
namespace bids
{

class Appender
{
public:
  Appender() = default;
  ~Appender();
  Appender(const Appender&) = delete;
  Appender& operator=(const Appender&) = delete;

  /// Writes the recording at `motionPath` with the rows of `first`
  /// (imu::bids::write), then opens motion.tsv for appending and syncs it.
  /// Throws (bids::Error with the system's reason) and leaves the appender
  /// closed; the files already written are the caller's to remove.
  void create(const std::string& motionPath, const SignalTable& first, const WriteOptions& options);
  bool isOpen() const { return this->Fd >= 0; }
  const std::string& motionPath() const { return this->MotionPath; }

  /// Appends `text`, whole lines, line i ending at lineEnds[i], and syncs
  /// them. Returns the lines now in the file: all of them, or on failure
  /// (`why`: the file and the system's reason) the ones that fitted, the
  /// part of a line that did not being cut back.
  std::size_t appendLines(
    const std::string& text, const std::vector<std::size_t>& lineEnds, std::string& why);

  /// Closes motion.tsv (every batch was synced when written).
  void close();

  /// Appends the shortest form of v that reads back bit-identically ("n/a"
  /// for NaN), as imu::bids::write writes cells.
  static void appendCell(std::string& line, double v);

  /// Rewrites the sidecar `jsonPath` atomically: without RecordingDuration
  /// (final = false, a recording still growing), or with `duration` seconds
  /// and the `counts` members added (final = true): BIDS keys into the sidecar, the
  /// others into the project's `<entities>_imumocap.json` beside it. Throws bids::Error.
  static void rewriteSidecar(const std::string& jsonPath, bool final, double duration,
    const std::map<std::string, std::uint64_t>& counts);

  /// Adds the recording to the subject's scans.tsv (`scansName`, acq_time
  /// now, UTC) and the subject to the root's participants.tsv, each unless
  /// already there; files are created with their header. Throws bids::Error.
  static void addToScans(const std::string& scansPath, const std::string& scansName,
    const std::string& participantsPath, const std::string& subject);

private:
  bool reserve(off_t offset, std::size_t n);

  std::string MotionPath;
  int Fd = -1;
  off_t GoodSize = 0; ///< motion.tsv's size after the last whole, synced line
};

} // namespace bids
} // namespace imu

#endif
