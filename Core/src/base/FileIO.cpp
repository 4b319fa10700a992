// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/FileIO.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include <csignal>
#include <ctime>

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

namespace imu
{
namespace io
{

namespace
{
PathKind kindOfMode(mode_t m)
{
  if (S_ISREG(m))
  {
    return PathKind::Regular;
  }
  if (S_ISDIR(m))
  {
    return PathKind::Directory;
  }
  if (S_ISFIFO(m))
  {
    return PathKind::Fifo;
  }
  if (S_ISCHR(m))
  {
    return PathKind::CharacterDevice;
  }
  if (S_ISBLK(m))
  {
    return PathKind::BlockDevice;
  }
  if (S_ISSOCK(m))
  {
    return PathKind::Socket;
  }
  return PathKind::Other;
}

std::string parentOf(const std::string& path)
{
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".")
                                    : (slash == 0 ? std::string("/") : path.substr(0, slash));
}

std::string baseOf(const std::string& path)
{
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}
} // namespace

FileError::FileError(const std::string& path, const std::string& message)
  : imu::Error(path + ": " + message, path, 0, 0, message)
{
}

std::string systemReason(int err)
{
  return std::strerror(err);
}

BlockFileSizeSignal::BlockFileSizeSignal()
{
  sigemptyset(&this->Set);
  sigaddset(&this->Set, SIGXFSZ);
  pthread_sigmask(SIG_BLOCK, &this->Set, &this->Old);
  sigset_t pending;
  sigemptyset(&pending);
  sigpending(&pending);
  this->WasPending = sigismember(&pending, SIGXFSZ) == 1;
}

BlockFileSizeSignal::~BlockFileSizeSignal()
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

std::string writeErrorReason(int err)
{
  std::string s = std::strerror(err);
  if (err == EFBIG)
  {
    s += " (the file-size limit RLIMIT_FSIZE, ulimit -f, was reached)";
  }
  return s;
}

PathKind pathKind(const std::string& path)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    return PathKind::Missing;
  }
  return kindOfMode(st.st_mode);
}

const char* pathKindName(PathKind kind)
{
  switch (kind)
  {
    case PathKind::Missing:
      return "missing";
    case PathKind::Regular:
      return "a regular file";
    case PathKind::Directory:
      return "a directory";
    case PathKind::Fifo:
      return "a FIFO (named pipe)";
    case PathKind::CharacterDevice:
      return "a character device";
    case PathKind::BlockDevice:
      return "a block device";
    case PathKind::Socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

bool isRegularFile(const std::string& path)
{
  return pathKind(path) == PathKind::Regular;
}

bool isSymbolicLink(const std::string& path)
{
  struct stat st;
  return ::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

RegularFileReader::RegularFileReader(const std::string& path, std::uint64_t maxBytes)
  : Path(path)
  , MaxBytes(maxBytes)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    const int err = errno;
    throw FileError(path, err == ENOENT ? "no such file" : "cannot read it: " + systemReason(err));
  }
  const PathKind kind = kindOfMode(st.st_mode);
  if (kind != PathKind::Regular)
  {
    throw FileError(path, std::string("is ") + pathKindName(kind) + ", not a file");
  }
  if (static_cast<std::uint64_t>(st.st_size) > maxBytes)
  {
    throw FileError(path,
      "is " + std::to_string(st.st_size) + " bytes, more than the " + std::to_string(maxBytes) +
        " bytes such a file may have");
  }
  // O_NONBLOCK: should a FIFO have replaced the file since stat(), open does not wait for a writer.
  this->Fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (this->Fd < 0)
  {
    throw FileError(path, "cannot open it: " + systemReason(errno));
  }
  struct stat st2;
  if (::fstat(this->Fd, &st2) != 0 || !S_ISREG(st2.st_mode) || st2.st_ino != st.st_ino ||
    st2.st_dev != st.st_dev)
  {
    ::close(this->Fd);
    this->Fd = -1;
    throw FileError(path, "changed while it was being opened (no longer the same regular file)");
  }
  this->Size = static_cast<std::uint64_t>(st2.st_size);
#ifdef POSIX_FADV_SEQUENTIAL
  ::posix_fadvise(this->Fd, 0, 0, POSIX_FADV_SEQUENTIAL); // a hint only: its failure is harmless
#endif
}

RegularFileReader::~RegularFileReader()
{
  if (this->Fd >= 0)
  {
    ::close(this->Fd);
  }
}

std::size_t RegularFileReader::read(char* buffer, std::size_t n)
{
  if (this->Done >= this->MaxBytes)
  {
    // The file may have grown since it was opened: nothing more within the bound.
    char probe;
    ssize_t r;
    do
    {
      r = ::read(this->Fd, &probe, 1);
    } while (r < 0 && errno == EINTR);
    if (r > 0)
    {
      throw FileError(this->Path,
        "grew beyond the " + std::to_string(this->MaxBytes) + " bytes such a file may have");
    }
    return 0;
  }
  n = static_cast<std::size_t>(std::min<std::uint64_t>(n, this->MaxBytes - this->Done));
  while (true)
  {
    const ssize_t r = ::read(this->Fd, buffer, n);
    if (r < 0)
    {
      if (errno == EINTR)
      {
        continue;
      }
      throw FileError(this->Path, "read error: " + systemReason(errno));
    }
    this->Done += static_cast<std::uint64_t>(r);
    return static_cast<std::size_t>(r);
  }
}

std::string readRegularFile(const std::string& path, std::uint64_t maxBytes)
{
  RegularFileReader file(path, maxBytes);
  std::string text;
  text.resize(static_cast<std::size_t>(file.size()));
  std::size_t got = 0;
  while (true)
  {
    if (got == text.size())
    {
      // The file may have grown since it was opened: read on, within the bound.
      if (text.size() >= maxBytes)
      {
        char probe;
        file.read(&probe, 1); // at the bound: throws when the file grew beyond it
        break;
      }
      text.resize(static_cast<std::size_t>(std::min<std::uint64_t>(maxBytes, text.size() + 65536)));
    }
    const std::size_t r = file.read(&text[got], text.size() - got);
    if (r == 0)
    {
      break;
    }
    got += r;
  }
  text.resize(got);
  return text;
}

AtomicFile::AtomicFile(const std::string& path)
  : Path(path)
{
  if (isSymbolicLink(path))
  {
    throw FileError(
      path, "is a symbolic link; refusing to write through it (it may point anywhere)");
  }
  const PathKind kind = pathKind(path);
  if (kind != PathKind::Missing && kind != PathKind::Regular)
  {
    throw FileError(
      path, std::string("is ") + pathKindName(kind) + "; refusing to replace it with a file");
  }
  std::random_device rd;
  char tag[32];
  std::snprintf(
    tag, sizeof(tag), "%d-%08x", static_cast<int>(::getpid()), static_cast<unsigned>(rd()));
  this->TempPath = parentOf(path) + "/." + baseOf(path) + ".tmp-" + tag;
  this->Fd =
    ::open(this->TempPath.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (this->Fd < 0)
  {
    throw FileError(path, "cannot create it: " + systemReason(errno));
  }
}

AtomicFile::~AtomicFile()
{
  if (this->Fd >= 0)
  {
    ::close(this->Fd);
  }
  if (!this->Committed)
  {
    ::unlink(this->TempPath.c_str());
  }
}

void AtomicFile::flushBuffer()
{
  std::size_t off = 0;
  while (off < this->Buffer.size())
  {
    const ssize_t w = ::write(this->Fd, this->Buffer.data() + off, this->Buffer.size() - off);
    if (w < 0)
    {
      if (errno == EINTR)
      {
        continue;
      }
      const int err = errno;
      this->Buffer.clear();
      throw FileError(this->Path, "write error: " + systemReason(err));
    }
    off += static_cast<std::size_t>(w);
  }
  this->Buffer.clear();
}

void AtomicFile::write(const char* data, std::size_t n)
{
  if (this->Finished)
  {
    throw FileError(this->Path, "written to after it was finished");
  }
  this->Buffer.append(data, n);
  if (this->Buffer.size() >= (1u << 20))
  {
    this->flushBuffer();
  }
}

void AtomicFile::finish()
{
  if (this->Finished)
  {
    return;
  }
  this->flushBuffer();
  if (::fsync(this->Fd) != 0)
  {
    throw FileError(this->Path, "write error: " + systemReason(errno));
  }
  const int fd = this->Fd;
  this->Fd = -1;
  if (::close(fd) != 0)
  {
    throw FileError(this->Path, "write error: " + systemReason(errno));
  }
  this->Finished = true;
}

void AtomicFile::commit()
{
  this->finish();
  if (::rename(this->TempPath.c_str(), this->Path.c_str()) != 0)
  {
    throw FileError(this->Path, "cannot put it in place: " + systemReason(errno));
  }
  this->Committed = true;
}

void AtomicFile::commitAll(const std::vector<AtomicFile*>& files)
{
  for (AtomicFile* f : files)
  {
    f->finish();
  }
  for (AtomicFile* f : files)
  {
    f->commit();
  }
}

} // namespace io
} // namespace imu
