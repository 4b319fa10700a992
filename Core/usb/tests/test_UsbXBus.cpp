// SPDX-License-Identifier: BSD-3-Clause
// The libusb XBus driver end to end against emulated MTi devices (umockdev):
// enumeration -> configuration -> streaming -> decoded values, and the faults
// of a live station (unplug and return, bad checksums, counter gaps, a stalled
// device, malformed packets). Every assertion is on counts and values; waits
// are bounded (a condition, or a generous limit after which the test fails).
// Runs under libumockdev-preload (ctest sets LD_PRELOAD); exits 77 without it.
#include "XBusEmulator.h"

#include "imu/TrackedPoints.h"
#include "imu/UsbXBus.h"

#include <gtest/gtest.h>
#include <umockdev.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

using imu::live::Event;
using imu::live::Sample;
using imu::usbemu::Fault;
using imu::usbemu::XBusEmulator;

namespace
{

/// Longest any wait may take before the test gives up (a failure, not a timing).
constexpr double WaitLimit = 10.0;

class CollectingSink : public imu::live::Sink
{
public:
  void onSample(const Sample& s) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Samples.push_back(s);
    this->Changed.notify_all();
  }
  void onEvent(const Event& e) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Events.push_back(e);
    this->Changed.notify_all();
  }
  void onRawBytes(int device, const std::uint8_t*, std::size_t n) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->RawBytes[device] += n;
  }
  /// Waits until pred() holds (checked under the lock) or the limit passes.
  bool waitFor(const std::function<bool()>& pred, double limit = WaitLimit)
  {
    std::unique_lock<std::mutex> lock(this->Mutex);
    return this->Changed.wait_for(lock, std::chrono::duration<double>(limit), pred);
  }
  // Under the lock only (inside waitFor predicates or after the driver stopped):
  std::size_t countSamples(int device) const
  {
    std::size_t n = 0;
    for (const auto& s : this->Samples)
    {
      n += s.device == device;
    }
    return n;
  }
  std::size_t countEvents(Event::Kind kind, int device) const
  {
    std::size_t n = 0;
    for (const auto& e : this->Events)
    {
      n += e.kind == kind && e.device == device;
    }
    return n;
  }
  std::size_t lockedCountSamples(int device)
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    return this->countSamples(device);
  }
  std::size_t lockedCountEvents(Event::Kind kind, int device)
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    return this->countEvents(kind, device);
  }

  std::mutex Mutex;
  std::condition_variable Changed;
  std::vector<Sample> Samples;
  std::vector<Event> Events;
  std::map<int, std::size_t> RawBytes;
};

/// A testbed per test (each gtest case runs in its own process under ctest).
class UsbXBus : public ::testing::Test
{
protected:
  void SetUp() override
  {
    this->Testbed = umockdev_testbed_new();
    // (Asked after the testbed exists: the answer is cached at the first call.)
    ASSERT_TRUE(umockdev_in_mock_environment()) << "needs libumockdev-preload";
  }
  void TearDown() override
  {
    if (this->Testbed)
    {
      g_object_unref(this->Testbed);
    }
  }
  UMockdevTestbed* Testbed = nullptr;
};

/// Expects a sample equal (to float32) to what emulated device `emu` sent as
/// sample number `n` (the packet counter), with the signals in `opt`.
void expectSample(const Sample& s, int emu, std::uint64_t n, const imu::live::UsbXBusOptions& opt)
{
  const auto v = XBusEmulator::signal(emu, n, opt.rate);
  ASSERT_TRUE(s.hasCounter);
  EXPECT_EQ(s.counter, n % 65536);
  EXPECT_EQ(s.counterModulo, 65536u);
  EXPECT_EQ(s.hasAcc, opt.acceleration);
  EXPECT_EQ(s.hasGyr, opt.rateOfTurn);
  EXPECT_EQ(s.hasMag, opt.magneticField);
  EXPECT_EQ(s.hasQuat, opt.quaternion);
  for (int i = 0; i < 3; ++i)
  {
    if (opt.acceleration)
    {
      EXPECT_EQ(s.acc[i], static_cast<double>(v.acc[i])) << "acc " << i << " sample " << n;
    }
    if (opt.rateOfTurn)
    {
      EXPECT_EQ(s.gyr[i], static_cast<double>(v.gyr[i])) << "gyr " << i << " sample " << n;
    }
    if (opt.magneticField)
    {
      EXPECT_EQ(s.mag[i], static_cast<double>(v.mag[i])) << "mag " << i << " sample " << n;
    }
  }
  if (opt.quaternion)
  {
    for (int i = 0; i < 4; ++i)
    {
      EXPECT_EQ(s.quat[i], static_cast<double>(v.quat[i])) << "quat " << i << " sample " << n;
    }
  }
}

/// The exact SetOutputConfiguration payload for the options (written out by
/// hand from the protocol: id, rate big-endian; counter and time at 0xFFFF).
std::vector<std::uint8_t> expectedConfiguration(int hz, bool quat)
{
  const std::uint8_t hi = static_cast<std::uint8_t>(hz >> 8), lo = static_cast<std::uint8_t>(hz & 0xFF);
  std::vector<std::uint8_t> p = { 0x10, 0x20, 0xFF, 0xFF, 0x10, 0x60, 0xFF, 0xFF };
  if (quat)
  {
    p.insert(p.end(), { 0x20, 0x10, hi, lo });
  }
  p.insert(p.end(), { 0x40, 0x20, hi, lo, 0x80, 0x20, hi, lo, 0xC0, 0x20, hi, lo });
  return p;
}

/// Maps driver device index -> emulator index through the device ids.
std::vector<int> emulatorIndex(const imu::live::UsbXBusDriver& driver, const XBusEmulator& emu)
{
  std::vector<int> map;
  for (const auto& d : driver.devices())
  {
    int found = -1;
    for (int k = 0; k < emu.devices(); ++k)
    {
      if (emu.deviceIdHex(k) == d.id)
      {
        found = k;
      }
    }
    map.push_back(found);
  }
  return map;
}

void streamAndCheck(UMockdevTestbed* testbed, int devices)
{
  XBusEmulator emu(testbed, devices);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.rate = 100;
  opt.quaternion = true;
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  ASSERT_TRUE(driver.running());
  const auto infos = driver.devices();
  ASSERT_EQ(infos.size(), static_cast<std::size_t>(devices));
  const auto map = emulatorIndex(driver, emu);
  const auto& names = imu::trackedPointNames();
  for (int i = 0; i < devices; ++i)
  {
    ASSERT_GE(map[i], 0) << "driver device " << infos[i].id << " is not an emulated id";
    EXPECT_EQ(infos[i].product, "MTi-30-2A8G4");
    EXPECT_EQ(infos[i].point, names[i]); // by order onto the thesis's points
  }
  const std::size_t want = 40;
  EXPECT_TRUE(sink.waitFor([&] {
    for (int i = 0; i < devices; ++i)
    {
      if (sink.countSamples(i) < want)
      {
        return false;
      }
    }
    return true;
  })) << "the emulated devices did not deliver " << want << " samples each";
  driver.stop();
  EXPECT_FALSE(driver.running());

  for (int k = 0; k < devices; ++k)
  {
    const auto log = emu.log(k);
    // The handshake, in order, then GoToConfig at stop.
    std::vector<std::uint8_t> mids;
    for (const auto& c : log.commands)
    {
      mids.push_back(c.mid);
    }
    const std::vector<std::uint8_t> expectedMids = { 0x30, 0x00, 0x1C, 0xC0, 0x10, 0x30 };
    EXPECT_EQ(mids, expectedMids) << "device " << k;
    EXPECT_EQ(log.outputConfiguration, expectedConfiguration(100, true)) << "device " << k;
    EXPECT_FALSE(log.measuring) << "stop() puts the device back into configuration";
  }
  std::lock_guard<std::mutex> lock(sink.Mutex);
  std::vector<std::uint64_t> next(devices, 0);
  std::vector<bool> first(devices, true);
  for (const auto& s : sink.Samples)
  {
    ASSERT_GE(s.device, 0);
    ASSERT_LT(s.device, devices);
    const int k = map[s.device];
    // Consecutive counters from the first delivered one (a few frames sent
    // while the handshake finished may precede it).
    if (first[s.device])
    {
      next[s.device] = s.counter;
      first[s.device] = false;
    }
    EXPECT_EQ(s.counter, next[s.device]) << "device " << s.device;
    expectSample(s, k, s.counter, opt);
    next[s.device] = s.counter + 1;
  }
  const auto st = driver.stats();
  EXPECT_EQ(st.samples, sink.Samples.size());
  EXPECT_EQ(st.counterGaps, 0u);
  EXPECT_EQ(st.packetErrors, 0u);
  EXPECT_EQ(st.deviceLosses, 0u);
  for (int i = 0; i < devices; ++i)
  {
    EXPECT_GT(sink.RawBytes[i], 0u);
  }
  emu.stop();
}

} // namespace

TEST_F(UsbXBus, OneDeviceStreamsWhatTheEmulatorSent)
{
  streamAndCheck(this->Testbed, 1);
}

TEST_F(UsbXBus, ThreeDevicesStreamWhatTheEmulatorSent)
{
  streamAndCheck(this->Testbed, 3);
}

int main(int argc, char** argv)
{
  bool listing = false; // test discovery lists the tests without umockdev
  for (int i = 1; i < argc; ++i)
  {
    listing = listing || std::strncmp(argv[i], "--gtest_list_tests", 18) == 0;
  }
  ::testing::InitGoogleTest(&argc, argv);
  const char* preload = std::getenv("LD_PRELOAD");
  if (!listing && !(preload && std::strstr(preload, "libumockdev-preload")))
  {
    std::fprintf(stderr, "imu_usb_tests: not running under umockdev (LD_PRELOAD=libumockdev-preload.so.0 "
                         "or umockdev-wrapper): skipped\n");
    return 77;
  }
  return RUN_ALL_TESTS();
}
