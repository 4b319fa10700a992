// SPDX-License-Identifier: BSD-3-Clause
// An emulated Xsens MTi (XBus over native USB) for tests and benchmarks of the
// unchanged libusb code path, built on umockdev (Debian 0.17.16): each device
// is a .umockdev sysfs description (vendor 2639, product 0003, one vendor
// interface with bulk IN 0x81 / OUT 0x02) plus an interactive usbfs ioctl
// handler (UMockdevIoctlBase "handle-ioctl") that answers SUBMITURB / REAPURB /
// DISCARDURB: bulk OUT commands get their XBus acknowledgements, and once in
// measurement bulk IN URBs are filled with MTData2 frames at the configured
// rate from a known deterministic signal (XBusEmulator::signal) or from the
// caller's XBusEmulatorOptions::source.
//
// The process must run with libumockdev-preload (LD_PRELOAD or
// umockdev-wrapper) and must create the UMockdevTestbed before libusb_init.
//
// The emulator frames its messages with its own few lines of code (not the
// project's xbus codec under test), so encoder and decoder are independent.
//
// Faults can be scheduled per device by MTData2 frame number (0 = the first
// frame after GoToMeasurement): a bad checksum (the frame is lost: the driver
// sees one counter gap), a skipped counter (gap without error), a garbage
// header with an oversized length, an extra frame with an unknown MID, a
// truncated copy of the frame, an item with an unknown data id, an XBus
// Error message, a flipped payload byte and a run of pseudo-random bytes.
// A device can also hang mid-handshake (setHangAt: it stops answering at a
// given command until it is power cycled). Devices can be unplugged (URBs complete with -ENODEV,
// the sysfs device is removed with a "remove" uevent), re-plugged (new power-on state:
// configuration mode, counter 0) and stalled (no data).
//
// Thread-safety: the ioctl handler runs on umockdev's worker thread; every
// public method may be called from any thread.
#ifndef imu_XBusEmulator_h
#define imu_XBusEmulator_h

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

typedef struct _UMockdevTestbed UMockdevTestbed;

namespace imu
{
namespace usbemu
{

enum class Fault
{
  BadChecksum,   ///< the frame's checksum byte is wrong (frame lost)
  SkipCounter,   ///< the frame is not sent (counter gap, no error)
  BadLength,     ///< a header declaring 32767 payload bytes precedes the frame
  UnknownMid,    ///< a valid frame with MID 0x7B precedes the frame
  Truncated,     ///< the first half of the frame precedes the whole frame
  UnknownDataId, ///< the frame carries an extra item with data id 0x7770
  DeviceError,   ///< an XBus Error message (code 0x03) precedes the frame
  Corrupt,       ///< one payload byte of the frame is flipped (bad checksum: frame lost)
  Garbage        ///< 32 pseudo-random bytes (0xFA among them) precede the frame
};

/// One received command (bulk OUT), for checks of the handshake.
struct EmulatedCommand
{
  std::uint8_t mid = 0;
  std::vector<std::uint8_t> payload;
};

/// What a device saw and sent (copies, see XBusEmulator::log).
struct EmulatedDeviceLog
{
  std::vector<EmulatedCommand> commands;
  std::vector<std::uint8_t> outputConfiguration; ///< last SetOutputConfiguration payload
  bool measuring = false;
  bool unplugged = false;
  std::uint64_t framesSent = 0;      ///< MTData2 frames sent intact
  std::uint64_t framesGenerated = 0; ///< MTData2 frame numbers used (incl. faulty/skipped)
  std::uint64_t faultsInjected = 0;
  std::uint64_t urbsSubmitted = 0;
  std::uint64_t urbsDiscarded = 0;
  std::uint64_t connections = 0; ///< times the device node was opened
  bool hung = false;             ///< stopped answering (see setHangAt)
};

/// One MTData2 sample as sent (float32 exactly as on the wire): acc (m/s^2),
/// gyr (rad/s), mag (a.u.), quat (w, x, y, z, sensor-to-earth, unit).
struct EmulatedValues
{
  float acc[3];
  float gyr[3];
  float mag[3];
  float quat[4];
};

struct XBusEmulatorOptions
{
  std::uint16_t vendor = 0x2639;
  std::uint16_t product = 0x0003;
  std::string productCode = "MTi-30-2A8G4";
  std::uint32_t firstDeviceId = 0x03700100; ///< device k has id firstDeviceId + k
  int bus = 1;
  int firstAddress = 2; ///< device k is at bus/usb/001/(firstAddress + k)
  /// Emulated seconds per wall-clock second (benchmarks may run faster).
  double timeScale = 1.0;
  /// Bytes put into one bulk IN URB at most (0: the URB's length); small
  /// values split frames across transfers.
  int maxBytesPerTransfer = 0;
  /// When true the device never answers commands (handshake timeout tests).
  bool silent = false;
  /// Devices not plugged in by start() (plug them later with replug()).
  std::vector<int> unpluggedAtStart;
  /// The signal to stream instead of the built-in XBusEmulator::signal (empty:
  /// that one). Called exactly once per MTData2 frame number n of device
  /// `device` (n = 0 for the first frame after GoToMeasurement, counting the
  /// frames a fault skips too; a re-plugged device starts again at 0), when
  /// the frame is generated, in increasing n. It runs on umockdev's worker
  /// thread with the device's lock held: it must be thread-safe and must not
  /// call the emulator.
  std::function<EmulatedValues(int device, std::uint64_t n)> source;
};

class XBusEmulator
{
public:
  /// Creates `devices` emulated MTi devices in the testbed (not yet plugged).
  XBusEmulator(UMockdevTestbed* testbed, int devices, XBusEmulatorOptions options = {});
  ~XBusEmulator();
  XBusEmulator(const XBusEmulator&) = delete;
  XBusEmulator& operator=(const XBusEmulator&) = delete;

  /// Adds every device to the testbed and attaches its ioctl handler.
  void start();
  /// Detaches the handlers and removes the devices (idempotent).
  void stop();

  int devices() const { return static_cast<int>(this->Devices.size()); }
  std::uint32_t deviceId(int device) const;
  /// The device id as the XBus driver prints it ("03700100").
  std::string deviceIdHex(int device) const;
  /// The sysfs path of the device (for umockdev_testbed_* calls).
  std::string sysfsPath(int device) const;
  /// The device's .umockdev description (what start() and replug() add).
  std::string description(int device) const;

  void unplug(int device);
  /// Plugs the device (back) in, in its power-on state; `address` > 0 puts it
  /// at another bus address (as a real re-plug does), else the same one.
  void replug(int device, int address = 0);
  int address(int device) const;
  void setStalled(int device, bool stalled);
  /// A silent device receives commands but never answers them.
  void setSilent(int device, bool silent);
  /// From now on the device hangs when it receives command `mid` (-1: never):
  /// it answers nothing more, that command included, until it is power
  /// cycled by replug() (which keeps this setting for the next time).
  void setHangAt(int device, int mid);
  void injectFault(int device, std::uint64_t frame, Fault fault);

  EmulatedDeviceLog log(int device) const;

  /// The deterministic signal of device `device` at sample number `n`
  /// (time n / rate), as float32 exactly as sent (the default source).
  using Values = EmulatedValues;
  static Values signal(int device, std::uint64_t n, double rate);

  struct DeviceState; // defined in XBusEmulator.cpp

private:
  UMockdevTestbed* Testbed;
  XBusEmulatorOptions Options;
  std::vector<std::unique_ptr<DeviceState>> Devices;
  bool Started = false;
  void add(int device);
  void createNode(int device);
  void attach(int device);
  std::string nodePath(int address) const;
};

} // namespace usbemu
} // namespace imu

#endif
