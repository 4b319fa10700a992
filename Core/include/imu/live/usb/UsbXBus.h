// SPDX-License-Identifier: BSD-3-Clause
// The live base station over native USB: every Xsens MTi found on the bus
// (vendor 0x2639) is one tracked point, configured with the XBus handshake and
// streamed with asynchronous libusb-1.0 bulk transfers on one worker thread.
// Bytes go through the project's one XBus decoder (imu/live/xbus/XBus.h), so the live
// path and the raw-capture reader decode alike.
//
// Handshake per device (each step waits for its reply with a timeout and fails
// with a DriverError naming the device and the step): GoToConfig, ReqDID,
// ReqProductCode, SetOutputConfiguration (the ack must echo the request),
// GoToMeasurement. Then several bulk IN transfers stay in flight per device.
//
// Faults: parser errors (bad checksum, length, truncated frames, unknown MIDs
// and data ids, device Error messages) are counted and reported as one
// Event::PacketError per report interval; counter gaps are counted (the
// samples are not invented); a device silent for the stall timeout gives one
// Event::Timeout (again only after it sent data in between); a device that
// disappears (LIBUSB_TRANSFER_NO_DEVICE, transfer errors) gives
// Event::DeviceLost, its resources are released and the worker polls the bus
// every hot-plug interval: when a device with the same device id returns it
// is configured again and streams under its old index (Event::DeviceRejoined).
// A return whose handshake fails (the device stops answering mid-way, refuses
// a step) is reported once per bus address (Event::RejoinFailed) and retried
// at every hot-plug poll.
//
// libusb_set_auto_detach_kernel_driver() is deliberately not used (see
// Documentation / notes: it issues USBDEVFS_DISCONNECT_CLAIM, which emulated
// devices do not answer); no kernel driver binds to the MTi's vendor-class
// interface anyway.
#ifndef imu_UsbXBus_h
#define imu_UsbXBus_h

#include "imu/live/Live.h"
#include "imu/live/xbus/XBus.h"

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace imu
{
namespace live
{

/// The USB ids of the native-USB MTi devices (vendor 0x2639): MTi-10/20/30
/// (0x0001-0x0003), MTi-100/200/300 (0x0011-0x0013), MTi-G-700 (0x0014).
std::vector<std::pair<std::uint16_t, std::uint16_t>> defaultXsensUsbIds();

struct UsbXBusOptions
{
  /// Output rate of every signal (Hz), 1..2000 (XBus rates are integers).
  double rate = 100.0;
  bool acceleration = true;
  bool rateOfTurn = true;
  bool magneticField = true;
  bool quaternion = false;
  /// Device id (hex, as the device reports it, e.g. "037004F2") -> tracked
  /// point. Unmapped devices take the thesis's 16 points in enumeration
  /// order (imu/base/TrackedPoints.h), then their device id.
  std::vector<std::pair<std::string, std::string>> mapping;
  /// A device silent this long (s) raises Event::Timeout.
  double stallTimeout = 1.0;
  /// Reply timeout of each handshake command (s).
  double commandTimeout = 1.0;
  /// How often the worker looks for lost devices on the bus (s).
  double hotplugInterval = 0.5;
  /// At most one Event::PacketError per device per this interval (s).
  double errorReportInterval = 1.0;
  /// USB (vendor, product) pairs to open.
  std::vector<std::pair<std::uint16_t, std::uint16_t>> usbIds = defaultXsensUsbIds();
  /// Bulk IN transfers kept in flight per device, and their size in bytes.
  int transfersPerDevice = 4;
  int transferSize = 4096;
  /// Bound on stop()'s wait for cancelled transfers (s).
  double stopTimeout = 1.0;
};

/// A matching device seen on the bus (before any handshake).
struct UsbXBusListing
{
  int bus = 0;
  int address = 0;
  std::uint16_t vendor = 0;
  std::uint16_t product = 0;
};
/// Lists the matching devices (own libusb context); throws DriverError when
/// libusb cannot be initialised.
std::vector<UsbXBusListing> listUsbXBusDevices(
  const std::vector<std::pair<std::uint16_t, std::uint16_t>>& usbIds = defaultXsensUsbIds());

/// Per-device counters (monotonic since start()).
struct UsbXBusDeviceStats
{
  std::uint64_t bytes = 0;         ///< bytes received on bulk IN while streaming
  std::uint64_t samples = 0;       ///< MTData2 messages decoded into samples
  std::uint64_t counterGaps = 0;   ///< samples missing by the packet counter
  std::uint64_t deviceErrors = 0;  ///< XBus Error (0x42) messages received
  std::uint64_t otherMessages = 0; ///< valid frames with a MID not expected while streaming
  std::uint64_t timeouts = 0;
  std::uint64_t losses = 0;
  std::uint64_t rejoins = 0;
  bool lost = false;
  xbus::ParserStats parser; ///< summed over the device's parsers (one per connection)
};

/// Threads: start(), stop() and the destructor from one thread at a time;
/// running(), devices(), stats() and deviceStats() from any thread while
/// streaming (they copy under a lock), but not concurrently with start()/stop().
class UsbXBusDriver : public Driver
{
public:
  explicit UsbXBusDriver(UsbXBusOptions options = {});
  ~UsbXBusDriver() override;
  UsbXBusDriver(const UsbXBusDriver&) = delete;
  UsbXBusDriver& operator=(const UsbXBusDriver&) = delete;

  std::string name() const override { return "USB XBus"; }
  /// Initialises libusb, opens and configures every matching device; throws
  /// DriverError (no device, claim refused, a handshake step unanswered or
  /// refused) after releasing whatever it opened.
  void start(Sink& sink) override;
  void stop() override;
  bool running() const override;
  std::vector<DeviceInfo> devices() const override;
  double rate() const override { return this->Options.rate; }
  /// XBus magnetic field is in arbitrary units (1 = field at calibration).
  std::string magUnit() const override { return "a.u."; }
  DriverStats stats() const override;
  std::vector<UsbXBusDeviceStats> deviceStats() const;
  const UsbXBusOptions& options() const { return this->Options; }

  /// The SetOutputConfiguration items this driver sends for the options.
  static std::vector<std::pair<std::uint16_t, std::uint16_t>> outputConfiguration(
    const UsbXBusOptions& options);

  struct Impl; // libusb state, defined in UsbXBus.cpp

private:
  UsbXBusOptions Options;
  std::unique_ptr<Impl> P;
};

} // namespace live
} // namespace imu

#endif
