// SPDX-License-Identifier: BSD-3-Clause
// Raw captures of a live XBus session (*.xbuscap): the bytes exactly as each
// device sent them, with their arrival time, so a session can be decoded
// again later through the SAME Parser, decodeMTData2 and Assembler as the
// live stream (the way LidarView's reader shares its packet interpreter with
// the live source). A hand-written format: no packaged library records
// per-device byte streams with arrival times.
//
// File format, version 1 (all binary numbers little-endian):
//   line 1   "XBUSCAP 1\n"                                   (magic, version)
//   line 2   one JSON object, then "\n":
//            { "format": "xbuscap", "version": 1,
//              "rate": <Hz, > 0>, "magUnit": "uT" | "a.u." | ...,
//              "sessionStart": <hostTime seconds of the session start>,
//              "devices": [ { "id": "...", "point": "...", "product": "..." }, ... ] }
//            (at most MaxHeaderBytes; at least one device, at most 65535;
//             point names unique, empty point = the id)
//   records  until the end of the file, each
//            uint16 device   index into "devices", or ControlDevice
//            float64 hostTime  arrival, live::hostNow() seconds (finite)
//            uint32 length   bytes that follow, at most MaxRecordBytes
//            bytes           as received from the device (any chunking)
//   control records (device == ControlDevice) carry 3 bytes: uint16 device,
//   uint8 state (1 = lost, 0 = back), so the reader replays losses and
//   rejoins into the Assembler exactly as the live session saw them.
//
// A capture cut off by a kill mid-record is read up to its last whole record
// (with a warning). Anything else that is not this format is an error naming
// the file and the byte offset.
#ifndef imu_XBusCapture_h
#define imu_XBusCapture_h

#include "imu/live/Live.h"
#include "imu/base/SignalTable.h"
#include "imu/live/xbus/XBus.h"

#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

namespace imu
{
namespace xbus
{

/// First line of a capture (without its newline).
constexpr const char* CaptureMagic = "XBUSCAP 1";
/// Largest header line accepted (bytes, newline included).
constexpr std::size_t MaxHeaderBytes = 1 << 20;
/// Largest record accepted (one USB transfer or read is far smaller).
constexpr std::uint32_t MaxRecordBytes = 1u << 20;
/// Device field of a control record.
constexpr std::uint16_t ControlDevice = 0xFFFF;
/// Bytes of a record header (device, hostTime, length).
constexpr std::size_t RecordHeaderBytes = 2 + 8 + 4;

/// Progress callback, called with a fraction in [0, 1].
using ProgressCallback = std::function<void(double)>;

/// Writes a capture. Thread-safe (a mutex serialises write/mark/flush), so
/// driver threads may write directly. Every I/O failure throws
/// std::runtime_error naming the path and the system's reason. Data reach the
/// kernel on flush() (the owner calls it at least once a second); a killed
/// process then loses at most what was written since.
class CaptureWriter
{
public:
  /// Creates (truncates) `path` and writes the magic line and the header.
  /// `sessionStartHostTime` is the Assembler's session start (NaN: now).
  /// Throws std::invalid_argument for no devices, more than 65535, a rate
  /// that is not positive, or duplicate point names.
  CaptureWriter(const std::string& path, const std::vector<live::DeviceInfo>& devices, double rate,
    const std::string& magUnit,
    double sessionStartHostTime = std::numeric_limits<double>::quiet_NaN());
  ~CaptureWriter();
  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;

  /// Appends the bytes received from `device` at `hostTime`. Empty chunks
  /// are skipped; chunks above MaxRecordBytes are split into several records.
  void write(int device, double hostTime, const std::uint8_t* data, std::size_t n);
  /// Records that a device was lost (true) or is back (false).
  void mark(int device, double hostTime, bool lost);
  /// Hands buffered bytes to the kernel.
  void flush();
  /// Flushes and closes; further writes throw. Idempotent.
  void close();

  const std::string& path() const { return this->Path; }
  /// Bytes written so far (header included).
  std::uint64_t bytesWritten() const;

private:
  std::string Path;
  std::FILE* File = nullptr;
  std::size_t Devices = 0;
  std::uint64_t Bytes = 0;
  mutable std::mutex Mutex;
  void put(const void* data, std::size_t n);
  void record(std::uint16_t device, double hostTime, const std::uint8_t* data, std::uint32_t n);
};

/// What readCapture found.
struct CaptureReport
{
  std::vector<live::DeviceInfo> devices; ///< from the header (point filled)
  double rate = 0.0;                     ///< Hz
  std::string magUnit;
  double sessionStart = 0.0;          ///< hostTime of row 0
  std::vector<ParserStats> parser;    ///< per device; unknownMid counted by the reader
  std::vector<std::uint64_t> records; ///< data records per device
  std::vector<std::uint64_t> samples; ///< MTData2 samples per device
  std::uint64_t controlRecords = 0;
  std::uint64_t gapSamples = 0;   ///< Assembler: samples missing by the counters
  std::uint64_t lateSamples = 0;  ///< Assembler: dropped (repeated, or behind the lag bound)
  std::uint64_t missingCells = 0; ///< Assembler: (row, device) cells without a sample
  std::uint64_t bytesRead = 0;    ///< file bytes consumed (up to the last whole record)
  bool cutOff = false;            ///< the file ended inside a record
  std::vector<std::string> warnings;
  /// Sum over devices of the parser error counters.
  std::uint64_t errors() const;
};

/// Reads a capture and decodes every device's bytes through Parser,
/// decodeMTData2 and Assembler (maxLagRows = 10 s of rows) into the data
/// contract: time = row / rate, `<point>_ACCEL`, `_GYRO`, `_MAGN` (unit
/// magUnit) and `_ORNT` for the signals a device sent, NaN where a sample is
/// missing; metadata (DeviceIds, Products, CaptureFormat, MagUnit...) and the
/// missing counts per channel. Frames other than MTData2: acknowledgements
/// and other known MIDs are ignored, Error messages become warnings, unknown
/// MIDs are counted in the device's ParserStats::unknownMid. Throws
/// std::runtime_error "<path>: byte <offset>: <reason>" for a file that is not
/// a capture (bad magic, bad header, impossible record).
SignalTable readCapture(
  const std::string& path, CaptureReport& report, const ProgressCallback& progress = {});

} // namespace xbus
} // namespace imu

#endif
