// SPDX-License-Identifier: BSD-3-Clause
// A Motion-BIDS recording written while it grows (imu/io/MotionBIDSAppender.h).
#include "imu/base/Text.h"
#include "imu/io/MotionBIDSAppender.h"
#include "imu/io/MotionBIDS.h"

#include "imu/base/FileIO.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace imu
{
namespace bids
{

namespace
{
} // namespace

Appender::~Appender()
{
  this->close();
}

void Appender::create(
  const std::string& motionPath, const SignalTable& first, const WriteOptions& options)
{
  this->close();
  this->MotionPath = motionPath;
  bids::write(motionPath, first, options);
  int fd = ::open(motionPath.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0)
  {
    throw bids::Error(
      motionPath, 0, 0, "cannot reopen for appending: " + io::writeErrorReason(errno));
  }
  if (::fdatasync(fd) != 0)
  {
    const int err = errno;
    ::close(fd);
    errno = err;
    throw bids::Error(motionPath, 0, 0, "cannot flush: " + io::writeErrorReason(err));
  }
  struct stat st;
  if (::fstat(fd, &st) != 0)
  {
    const int err = errno;
    ::close(fd);
    errno = err;
    throw bids::Error(motionPath, 0, 0, "cannot stat: " + io::writeErrorReason(err));
  }
  this->Fd = fd;
  this->GoodSize = st.st_size;
}

void Appender::close()
{
  if (this->Fd >= 0)
  {
    ::close(this->Fd);
    this->Fd = -1;
  }
}

void Appender::appendCell(std::string& line, double v)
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

/// Makes room for `n` bytes at `offset` (the end of motion.tsv) before they
/// are written, so that a write does not go in only in part: a reader opening
/// the file, or a kill, at that moment would find half a line. Within the
/// file-size limit (RLIMIT_FSIZE, checked here: EFBIG) and reserved on the
/// disk (fallocate, FALLOC_FL_KEEP_SIZE: ENOSPC, EDQUOT). False with errno
/// set. A file system that cannot reserve (EOPNOTSUPP) is just written to:
/// appendLines() then cuts back what went in in part.
bool Appender::reserve(off_t offset, std::size_t n)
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
    r = ::fallocate(this->Fd, FALLOC_FL_KEEP_SIZE, offset, static_cast<off_t>(n));
  } while (r != 0 && errno == EINTR);
  return r == 0 || errno == EOPNOTSUPP || errno == ENOSYS || errno == EINVAL;
}

std::size_t Appender::appendLines(
  const std::string& text, const std::vector<std::size_t>& lineEnds, std::string& why)
{
  if (this->reserve(this->GoodSize, text.size()) &&
    io::writeAll(this->Fd, text.data(), text.size()) && ::fdatasync(this->Fd) == 0)
  {
    this->GoodSize += static_cast<off_t>(text.size());
    return lineEnds.size();
  }
  // Whatever part went in is cut back, then line by line what still fits is
  // put in, so the file ends with the last whole line the file system took.
  why = "cannot append to " + this->MotionPath + ": " + io::writeErrorReason(errno);
  if (::ftruncate(this->Fd, this->GoodSize) != 0)
  {
    why += "; cutting the last line back failed too: " + io::writeErrorReason(errno);
    return 0;
  }
  off_t size = this->GoodSize;
  std::size_t lines = 0, from = 0;
  while (lines < lineEnds.size() && this->reserve(size, lineEnds[lines] - from) &&
    io::writeAll(this->Fd, text.data() + from, lineEnds[lines] - from))
  {
    size += static_cast<off_t>(lineEnds[lines] - from);
    from = lineEnds[lines];
    ++lines;
  }
  if (::ftruncate(this->Fd, size) != 0 || (lines > 0 && ::fdatasync(this->Fd) != 0))
  {
    if (::ftruncate(this->Fd, this->GoodSize) != 0)
    {
      why += "; cutting the last line back failed too: " + io::writeErrorReason(errno);
    }
    return 0;
  }
  this->GoodSize = size;
  return lines;
}

namespace
{
/// Reads a JSON object file (an empty object when `mayBeMissing` and it is absent).
nlohmann::ordered_json readObject(const std::string& path, bool mayBeMissing)
{
  std::ifstream in(path);
  if (!in)
  {
    if (mayBeMissing && !fs::exists(path))
    {
      return nlohmann::ordered_json::object();
    }
    throw bids::Error(path, 0, 0, "cannot read back the sidecar");
  }
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object())
  {
    throw bids::Error(path, 0, 0, "cannot parse back the sidecar");
  }
  return j;
}

/// Replaces a JSON file atomically (a temporary file renamed over it).
void replaceObject(const std::string& path, const nlohmann::ordered_json& j)
{
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << j.dump(2) << '\n';
    out.flush();
    if (!out)
    {
      const int err = errno;
      throw bids::Error(
        tmp, 0, 0, "write error" + (err ? ": " + io::writeErrorReason(err) : std::string()));
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec)
  {
    throw bids::Error(path, 0, 0, "cannot replace the sidecar: " + ec.message());
  }
}
} // namespace

void Appender::rewriteSidecar(const std::string& jsonPath, bool final, double duration,
  const std::map<std::string, std::uint64_t>& counts)
{
  nlohmann::ordered_json j = readObject(jsonPath, false);
  j.erase("RecordingDuration");
  std::map<std::string, std::uint64_t> project; // counts BIDS has no key for
  if (final)
  {
    j["RecordingDuration"] = duration;
    for (const auto& kv : counts)
    {
      if (bids::isBidsMotionSidecarKey(kv.first))
      {
        j[kv.first] = kv.second;
      }
      else
      {
        project[kv.first] = kv.second;
      }
    }
  }
  replaceObject(jsonPath, j);
  if (!project.empty())
  {
    // beside it, in the project's metadata file (imu::bids::write's `_imumocap.json`)
    const std::string extrasPath = bids::projectMetadataPath(jsonPath);
    nlohmann::ordered_json x = readObject(extrasPath, true);
    for (const auto& kv : project)
    {
      x[kv.first] = kv.second;
    }
    replaceObject(extrasPath, x);
  }
}

void Appender::addToScans(const std::string& scansPath, const std::string& scansName,
  const std::string& participantsPath, const std::string& subject)
{
  auto appendLine = [](const std::string& path, const std::string& header, const std::string& line,
                      const std::string& unlessContains)
  {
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
  appendLine(scansPath, "filename\tacq_time",
    scansName + "\t" + imu::text::utcNow("%Y-%m-%dT%H:%M:%S"), scansName + "\t");
  appendLine(participantsPath, "participant_id", "sub-" + subject, "sub-" + subject + "\n");
}

} // namespace bids
} // namespace imu
