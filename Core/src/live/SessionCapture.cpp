// SPDX-License-Identifier: BSD-3-Clause
// The live session's raw capture (SessionCapture.h).
#include "SessionCapture.h"

#include "imu/io/MotionBIDS.h"

#include "imu/base/FileIO.h"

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

void SessionCapture::write(int device, const std::uint8_t* data, std::size_t n)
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

void SessionCapture::mark(int device, double hostTime, bool lost)
{
  std::lock_guard<std::mutex> lock(this->mutex);
  if (this->error.empty())
  {
    this->held.push_back(Held{ device, hostTime, 0, 0, lost ? 1 : 0 });
  }
}

void SessionCapture::open(
  const std::vector<DeviceInfo>& devices, double rate, const std::string& magUnit, double start)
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
  const io::BlockFileSizeSignal blocked;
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
  if (!this->datasetRoot.empty())
  {
    try
    {
      // the capture is the project's own file in a BIDS dataset: the validator leaves it
      bids::listInBidsIgnore(this->datasetRoot, "*_raw.xbuscap");
    }
    catch (const std::exception&)
    {
      // the capture is written all the same; only the validator's hint is missing
    }
  }
  this->drain();
}

void SessionCapture::flush(double interval)
{
  const double now = hostNow();
  if (this->writer && now - this->lastFlush >= interval)
  {
    const io::BlockFileSizeSignal blocked;
    this->drain();
    this->lastFlush = now;
  }
}

void SessionCapture::close()
{
  if (!this->writer)
  {
    return;
  }
  const io::BlockFileSizeSignal blocked;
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

void SessionCapture::drain()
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

void SessionCapture::fail(const std::string& what, int err)
{
  {
    std::lock_guard<std::mutex> lock(this->mutex);
    if (this->error.empty())
    {
      this->error = what;
      if (err != 0 && this->error.find(std::strerror(err)) == std::string::npos)
      {
        this->error += " (" + io::writeErrorReason(err) + ")";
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

} // namespace live
} // namespace imu
