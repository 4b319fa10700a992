// SPDX-License-Identifier: BSD-3-Clause
// The raw capture: every byte the devices sent with its arrival time, in the
// XBus capture format (imu/live/xbus/XBusCapture.h), so the session can be decoded
// again through the same Parser and Assembler. Driver threads only queue the
// bytes in memory (bounded); the consumer thread writes them at every flush
// interval, with SIGXFSZ blocked (see BlockFileSizeSignal), so no file write
// happens on a driver thread. The capture's header needs the devices and the
// session start (the first sample's arrival, known at the first poll). At
// its first write fault the capture stops: its file is cut back to the last
// whole record (decodable), the fault is reported once, and later bytes are
// counted as not captured.
// Private to the live stage (src/live/); a LiveSession owns it.
#ifndef imu_SessionCapture_h
#define imu_SessionCapture_h

#include "imu/live/LiveSession.h"
#include "imu/live/xbus/XBusCapture.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace imu
{
namespace live
{

struct SessionCapture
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
  std::string datasetRoot; ///< the recording's BIDS dataset (its .bidsignore lists captures)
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
  void write(int device, const std::uint8_t* data, std::size_t n);

  /// Consumer thread: a device lost or back, in order with the bytes.
  void mark(int device, double hostTime, bool lost);

  /// Consumer thread: creates the file (at the first poll with a sample).
  void open(
    const std::vector<DeviceInfo>& devices, double rate, const std::string& magUnit, double start);

  /// Consumer thread: writes the queue at most every `interval` s.
  void flush(double interval);

  /// Consumer thread, at stop.
  void close();

  /// Hands the queue to the writer and flushes it (SIGXFSZ blocked by the caller).
  void drain();

  /// The first fault: stop capturing, cut the file back to its last whole
  /// record (or remove it when nothing whole was written).
  void fail(const std::string& what, int err);
};

} // namespace live
} // namespace imu

#endif
