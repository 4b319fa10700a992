// SPDX-License-Identifier: BSD-3-Clause
// Reading and writing files from untrusted places, once for every reader and
// writer of the project (Motion-BIDS, calibration, subject and mapping files,
// XBus captures).
//
// READING. A path a user or a file names may be anything: a FIFO (reading it
// blocks until somebody writes), a link to /dev/zero (it never ends), a
// directory, a socket. readRegularFile() looks at what the path is (stat,
// following links) before it opens anything, refuses everything but a regular
// file with a sentence naming the path and what it is, opens with O_NONBLOCK
// (so a FIFO swapped in between cannot block), checks it is still the same
// regular file, and refuses files above a size bound the caller states (so a
// sidecar cannot make the reader allocate gigabytes).
//
// WRITING. AtomicFile writes a file under a temporary name in the target's own
// folder and renames it into place only in commit(): a failed export (disk
// full, file-size limit, a crash) leaves the previous file untouched and no
// half file behind. Every failure names the file and the system's reason
// (strerror). Several AtomicFiles committed together (commitAll) give a set of
// files that is either all new or all old, except for a failure between two
// renames (rename(2) itself does not fail for lack of space).
//
// POSIX only (open/fstat/write/fsync/rename), as the rest of the live code.
#ifndef imu_FileIO_h
#define imu_FileIO_h

#include "imu/base/Error.h"

#include <csignal>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace imu
{
namespace io
{

/// A file could not be read or written (an imu::Error): what() is
/// "<path>: <sentence>", file() the path.
class FileError : public imu::Error
{
public:
  FileError(const std::string& path, const std::string& message);
  const std::string& path() const { return this->file(); }
};

/// What a path is (following symbolic links).
enum class PathKind
{
  Missing,
  Regular,
  Directory,
  Fifo,
  CharacterDevice,
  BlockDevice,
  Socket,
  Other
};

PathKind pathKind(const std::string& path);
/// "a directory", "a FIFO (named pipe)", "a character device", ...
const char* pathKindName(PathKind kind);
/// True for an existing regular file; never opens the file (no FIFO can block it).
bool isRegularFile(const std::string& path);
/// True when the path itself (not followed) is a symbolic link.
bool isSymbolicLink(const std::string& path);

/// The whole content of a regular file of at most `maxBytes` bytes. Throws
/// FileError naming the path for a missing file, anything but a regular file,
/// a larger file, or a read error (with the system's reason).
std::string readRegularFile(const std::string& path, std::uint64_t maxBytes);

/// A regular file read in pieces (a large recording parsed as it is read, so it is never
/// held whole in memory), opened with the checks of readRegularFile: the constructor
/// throws FileError for a missing file, anything but a regular file, or one larger than
/// `maxBytes`; read() throws FileError with the system's reason, and for a file that grew
/// beyond the bound while it was read.
class RegularFileReader
{
public:
  RegularFileReader(const std::string& path, std::uint64_t maxBytes);
  ~RegularFileReader();
  RegularFileReader(const RegularFileReader&) = delete;
  RegularFileReader& operator=(const RegularFileReader&) = delete;

  const std::string& path() const { return this->Path; }
  /// The size when the file was opened (bytes).
  std::uint64_t size() const { return this->Size; }
  /// Reads up to `n` bytes into `buffer`; 0 at the end of the file.
  std::size_t read(char* buffer, std::size_t n);

private:
  std::string Path;
  std::uint64_t MaxBytes = 0;
  std::uint64_t Size = 0;
  std::uint64_t Done = 0;
  int Fd = -1;
};

/// strerror(err) as a std::string.
std::string systemReason(int err);

/// SIGXFSZ blocked in the calling thread while the object lives. A write(2)
/// that would take a file past RLIMIT_FSIZE makes the kernel send SIGXFSZ to
/// the writing thread (to that thread only: verified on this project's Linux
/// 6.18 by LiveSession.RecordingSurvivesTheFileSizeLimit) and, when the
/// thread blocks it, write the part that fits and then fail with EFBIG. The
/// signal's default action ends the whole process with a core dump, which in
/// ParaView would take the session on screen and every unsaved pipeline with
/// it, for a file that merely got too big. So a thread that only writes a
/// recording blocks it for its whole life (a signal left pending there is
/// discarded when the thread ends), and writes on a thread of the host
/// application (ParaView's main thread) block it around each call and take
/// the signal their own write raised before unblocking, so it is never
/// delivered later. The process's disposition is never changed: ignoring
/// SIGXFSZ process-wide would change it for the host application's own
/// writes too.
class BlockFileSizeSignal
{
public:
  BlockFileSizeSignal();
  ~BlockFileSizeSignal();
  BlockFileSizeSignal(const BlockFileSizeSignal&) = delete;
  BlockFileSizeSignal& operator=(const BlockFileSizeSignal&) = delete;

private:
  sigset_t Set;
  sigset_t Old;
  bool WasPending = false;
};

/// Writes all of [data, data + n) to fd (retrying short writes and EINTR);
/// false with errno set.
bool writeAll(int fd, const char* data, std::size_t n);

/// strerror(err), naming the file-size limit for EFBIG ("File too large"
/// alone does not say which limit).
std::string writeErrorReason(int err);

/// A file written under a temporary name beside `path` and renamed into place
/// by commit(). Without commit() (an exception, a failed write) the temporary
/// file is removed and `path` is untouched.
class AtomicFile
{
public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return this->Path; }
  /// Appends bytes (buffered); throws FileError with the system's reason.
  void write(const char* data, std::size_t n);
  void write(const std::string& s) { this->write(s.data(), s.size()); }
  /// Flushes, fsyncs and closes the temporary file (throws FileError); after
  /// this only the rename is left. Called by commit() when not done yet.
  void finish();
  /// finish(), then renames the temporary file over `path`.
  void commit();
  /// finish() every file first, then renames them one after another: a full
  /// disk or a write error leaves every target as it was.
  static void commitAll(const std::vector<AtomicFile*>& files);

private:
  void flushBuffer();
  std::string Path;
  std::string TempPath;
  int Fd = -1;
  bool Finished = false;
  bool Committed = false;
  std::string Buffer;
};

} // namespace io
} // namespace imu

#endif
