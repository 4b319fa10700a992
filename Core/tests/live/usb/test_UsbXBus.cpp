// SPDX-License-Identifier: BSD-3-Clause
// The libusb XBus driver end to end against emulated MTi devices (umockdev):
// enumeration -> configuration -> streaming -> decoded values, and the faults
// of a live station (unplug and return, bad checksums, counter gaps, a stalled
// device, malformed packets). Every assertion is on counts and values; waits
// are bounded (a condition, or a generous limit after which the test fails).
// Runs under libumockdev-preload (ctest sets LD_PRELOAD); exits 77 without it.
#include "XBusEmulator.h"
#include "XBusScan.h"

#include "imu/base/TrackedPoints.h"
#include "imu/live/usb/UsbXBus.h"

#include <gtest/gtest.h>
#include <umockdev.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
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
    ++this->Count[s.device];
    if (s.hasCounter)
    {
      auto& m = this->MaxCounter[s.device];
      m = std::max(m, static_cast<std::int64_t>(s.counter));
    }
    this->Changed.notify_all();
  }
  void onEvent(const Event& e) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Events.push_back(e);
    this->Changed.notify_all();
  }
  void onRawBytes(int device, const std::uint8_t* data, std::size_t n) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->RawBytes[device] += n;
    this->Raw[device].insert(this->Raw[device].end(), data, data + n);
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
    const auto it = this->Count.find(device);
    return it == this->Count.end() ? 0 : it->second;
  }
  /// Largest packet counter delivered by the device (-1: none).
  std::int64_t maxCounter(int device) const
  {
    const auto it = this->MaxCounter.find(device);
    return it == this->MaxCounter.end() ? -1 : it->second;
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
  std::map<int, std::vector<std::uint8_t>> Raw;
  std::map<int, std::size_t> Count;
  std::map<int, std::int64_t> MaxCounter;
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
  const std::uint8_t hi = static_cast<std::uint8_t>(hz >> 8),
                     lo = static_cast<std::uint8_t>(hz & 0xFF);
  if (quat)
  {
    return { 0x10, 0x20, 0xFF, 0xFF, 0x10, 0x60, 0xFF, 0xFF, 0x20, 0x10, hi, lo, 0x40, 0x20, hi, lo,
      0x80, 0x20, hi, lo, 0xC0, 0x20, hi, lo };
  }
  std::vector<std::uint8_t> p = { 0x10, 0x20, 0xFF, 0xFF, 0x10, 0x60, 0xFF, 0xFF, 0x40, 0x20, hi,
    lo, 0x80, 0x20, hi, lo, 0xC0, 0x20, hi, lo };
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
  EXPECT_TRUE(sink.waitFor(
    [&]
    {
      for (int i = 0; i < devices; ++i)
      {
        if (sink.countSamples(i) < want)
        {
          return false;
        }
      }
      return true;
    }))
    << "the emulated devices did not deliver " << want << " samples each";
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
    // The raw bytes (for captures) hold the GoToMeasurement ack and exactly
    // the frames of the delivered samples.
    std::vector<std::uint8_t> mids;
    std::vector<std::uint32_t> rawCounters, sampleCounters;
    scanFrames(sink.Raw[i], mids, rawCounters);
    ASSERT_FALSE(mids.empty());
    EXPECT_EQ(mids[0], 0x11) << "GoToMeasurementAck first";
    EXPECT_EQ(
      static_cast<std::size_t>(std::count(mids.begin(), mids.end(), 0x36)), mids.size() - 1);
    for (const auto& s : sink.Samples)
    {
      if (s.device == i)
      {
        sampleCounters.push_back(s.counter);
      }
    }
    EXPECT_EQ(rawCounters, sampleCounters);
    EXPECT_EQ(sampleCounters.front(), 0u) << "nothing lost at the start of the measurement";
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

namespace
{

/// Samples of one driver device, in arrival order (under the sink's lock).
std::vector<Sample> samplesOf(const CollectingSink& sink, int device)
{
  std::vector<Sample> out;
  for (const auto& s : sink.Samples)
  {
    if (s.device == device)
    {
      out.push_back(s);
    }
  }
  return out;
}

bool reachedCounter(const CollectingSink& sink, int device, std::uint32_t counter)
{
  return sink.maxCounter(device) >= static_cast<std::int64_t>(counter);
}

/// Checks that one device's samples are exactly the counters 0..last minus
/// `lost`, in order, each with the values the emulator sent.
void expectCounters(const std::vector<Sample>& samples, int emu,
  const std::set<std::uint32_t>& lost, const imu::live::UsbXBusOptions& opt)
{
  ASSERT_FALSE(samples.empty());
  std::uint32_t expected = 0;
  for (const auto& s : samples)
  {
    while (lost.count(expected))
    {
      ++expected;
    }
    ASSERT_EQ(s.counter, expected) << "a sample is missing, duplicated or invented";
    expectSample(s, emu, s.counter, opt);
    ++expected;
  }
  for (auto c : lost)
  {
    ASSERT_LT(c, samples.back().counter) << "the test must stream past every fault";
  }
}

} // namespace

// (b) A device unplugged mid-stream is reported lost, the others go on; when
// it is plugged in again it is configured again and rejoins under its index.
TEST_F(UsbXBus, UnpluggedDeviceIsLostAndRejoins)
{
  XBusEmulator emu(this->Testbed, 3);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.hotplugInterval = 0.1;
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  const auto map = emulatorIndex(driver, emu);
  int victim = -1;
  for (int i = 0; i < 3; ++i)
  {
    victim = map[i] == 1 ? i : victim;
  }
  ASSERT_GE(victim, 0);
  ASSERT_TRUE(sink.waitFor(
    [&]
    {
      return sink.countSamples(0) >= 20 && sink.countSamples(1) >= 20 && sink.countSamples(2) >= 20;
    }));

  const auto opensBefore = emu.log(1).connections;
  emu.unplug(1);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countEvents(Event::Kind::DeviceLost, victim) == 1; }))
    << "no DeviceLost event";
  std::size_t before[3], victimBefore = 0;
  {
    std::lock_guard<std::mutex> lock(sink.Mutex);
    for (int i = 0; i < 3; ++i)
    {
      before[i] = sink.countSamples(i);
    }
    victimBefore = before[victim];
  }
  // The other devices go on streaming while it is away.
  ASSERT_TRUE(sink.waitFor(
    [&]
    {
      for (int i = 0; i < 3; ++i)
      {
        if (i != victim && sink.countSamples(i) < before[i] + 30)
        {
          return false;
        }
      }
      return true;
    }));
  EXPECT_EQ(sink.lockedCountSamples(victim), victimBefore) << "samples from an unplugged device";
  EXPECT_TRUE(driver.deviceStats()[victim].lost);

  emu.replug(1);
  ASSERT_TRUE(
    sink.waitFor([&] { return sink.countEvents(Event::Kind::DeviceRejoined, victim) == 1; }))
    << "no DeviceRejoined event";
  ASSERT_TRUE(sink.waitFor([&] { return sink.countSamples(victim) >= victimBefore + 20; }));
  driver.stop();

  const auto st = driver.stats();
  EXPECT_EQ(st.deviceLosses, 1u);
  EXPECT_EQ(st.packetErrors, 0u);
  EXPECT_EQ(st.counterGaps, 0u) << "a re-plugged device restarts its counter: not a gap";
  const auto ds = driver.deviceStats();
  EXPECT_EQ(ds[victim].losses, 1u);
  EXPECT_EQ(ds[victim].rejoins, 1u);
  EXPECT_FALSE(ds[victim].lost);
  const auto log = emu.log(1);
  EXPECT_GT(log.connections, opensBefore) << "the device node was opened again after re-plugging";
  std::size_t configurations = 0;
  for (const auto& c : log.commands)
  {
    configurations += c.mid == 0xC0;
  }
  EXPECT_EQ(configurations, 2u);
  EXPECT_EQ(log.outputConfiguration, expectedConfiguration(100, false));
  EXPECT_EQ(driver.devices().size(), 3u);

  std::lock_guard<std::mutex> lock(sink.Mutex);
  // Before the loss and after the return: counters from 0, values as sent.
  const auto all = samplesOf(sink, victim);
  std::size_t rejoinedAt = all.size();
  for (std::size_t i = 1; i < all.size(); ++i)
  {
    if (all[i].counter < all[i - 1].counter)
    {
      rejoinedAt = i;
      break;
    }
  }
  ASSERT_EQ(rejoinedAt, victimBefore);
  const std::vector<Sample> first(
    all.begin(), all.begin() + static_cast<std::ptrdiff_t>(rejoinedAt));
  const std::vector<Sample> second(
    all.begin() + static_cast<std::ptrdiff_t>(rejoinedAt), all.end());
  expectCounters(first, 1, {}, opt);
  expectCounters(second, 1, {}, opt);
  // The DeviceRejoined event came before the first sample after the return.
  for (int i = 0; i < 3; ++i)
  {
    if (i != victim)
    {
      expectCounters(samplesOf(sink, i), map[i], {}, opt);
    }
  }
  emu.stop();
}

/// Polls pred() every 10 ms until it holds or the limit passes (for state
/// the sink is not told about, e.g. the emulator's log).
bool eventually(const std::function<bool()>& pred, double limit = WaitLimit)
{
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit);
  while (!pred())
  {
    if (std::chrono::steady_clock::now() > end)
    {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

std::vector<std::uint8_t> commandMids(const imu::usbemu::EmulatedDeviceLog& log)
{
  std::vector<std::uint8_t> mids;
  for (const auto& c : log.commands)
  {
    mids.push_back(c.mid);
  }
  return mids;
}

// A lost device is recognised by its device id, not its bus address: another
// MTi plugged in meanwhile is probed once and left alone; the lost one,
// back at a new address, rejoins under its index.
TEST_F(UsbXBus, RejoinGoesByDeviceIdNotAddress)
{
  imu::usbemu::XBusEmulatorOptions eo;
  eo.unpluggedAtStart = { 1 };
  XBusEmulator emu(this->Testbed, 2, eo);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.hotplugInterval = 0.1;
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  ASSERT_EQ(driver.devices().size(), 1u);
  EXPECT_EQ(driver.devices()[0].id, emu.deviceIdHex(0));
  ASSERT_TRUE(sink.waitFor([&] { return sink.countSamples(0) >= 10; }));
  emu.unplug(0);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countEvents(Event::Kind::DeviceLost, 0) == 1; }));
  const std::size_t before = sink.lockedCountSamples(0);

  emu.replug(1); // a stranger
  const std::vector<std::uint8_t> probed = { 0x30, 0x00 };
  ASSERT_TRUE(eventually([&] { return commandMids(emu.log(1)) == probed; }))
    << "the new device was not asked for its id";
  std::this_thread::sleep_for(std::chrono::milliseconds(500)); // five more hot-plug polls
  EXPECT_EQ(commandMids(emu.log(1)), probed) << "a foreign device is probed once, never configured";
  EXPECT_EQ(sink.lockedCountEvents(Event::Kind::DeviceRejoined, 0), 0u);

  emu.replug(0, 9);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countEvents(Event::Kind::DeviceRejoined, 0) == 1; }));
  ASSERT_TRUE(sink.waitFor([&] { return sink.countSamples(0) >= before + 10; }));
  driver.stop();
  EXPECT_EQ(driver.devices().size(), 1u);
  EXPECT_EQ(emu.address(0), 9);
  const auto mids0 = commandMids(emu.log(0));
  EXPECT_EQ(std::count(mids0.begin(), mids0.end(), 0xC0), 2)
    << "configured at start and after the return";
  EXPECT_EQ(commandMids(emu.log(1)), probed);
  std::lock_guard<std::mutex> lock(sink.Mutex);
  for (const auto& smp : sink.Samples)
  {
    EXPECT_EQ(smp.device, 0);
  }
  const auto all = samplesOf(sink, 0);
  expectCounters(
    std::vector<Sample>(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(before)), 0, {},
    opt);
  expectCounters(
    std::vector<Sample>(all.begin() + static_cast<std::ptrdiff_t>(before), all.end()), 0, {}, opt);
  emu.stop();
}

// stop() does not wait for a rejoin handshake in progress: with a 60 s reply
// timeout a waiting stop() would exceed the test's 30 s limit.
TEST_F(UsbXBus, StopInterruptsARejoinHandshake)
{
  XBusEmulator emu(this->Testbed, 1);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.hotplugInterval = 0.1;
  opt.commandTimeout = 60.0;
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countSamples(0) >= 5; }));
  emu.unplug(0);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countEvents(Event::Kind::DeviceLost, 0) == 1; }));
  const std::size_t before = emu.log(0).commands.size();
  emu.setSilent(0, true);
  emu.replug(0);
  ASSERT_TRUE(eventually([&] { return emu.log(0).commands.size() > before; }))
    << "the driver did not try to bring the device back";
  driver.stop();
  EXPECT_FALSE(driver.running());
  EXPECT_EQ(sink.lockedCountEvents(Event::Kind::DeviceRejoined, 0), 0u);
  EXPECT_EQ(emu.log(0).commands.back().mid, 0x30) << "it was waiting for the GoToConfig ack";
  emu.stop();
}

// (c) Frames with a wrong checksum are dropped and counted; the rest decode.
TEST_F(UsbXBus, BadChecksumsAreDroppedAndCounted)
{
  XBusEmulator emu(this->Testbed, 1);
  for (std::uint64_t n : { 10, 20, 21, 35 })
  {
    emu.injectFault(0, n, Fault::BadChecksum);
  }
  emu.start();
  imu::live::UsbXBusOptions opt;
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return reachedCounter(sink, 0, 50); }));
  driver.stop();
  const auto ds = driver.deviceStats();
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0].parser.badChecksum, 4u);
  EXPECT_EQ(ds[0].counterGaps, 4u) << "each dropped frame leaves a one-sample gap";
  EXPECT_EQ(driver.stats().packetErrors, ds[0].parser.errors());
  EXPECT_GE(ds[0].parser.errors(), 4u);
  EXPECT_EQ(emu.log(0).faultsInjected, 4u);
  std::lock_guard<std::mutex> lock(sink.Mutex);
  expectCounters(samplesOf(sink, 0), 0, { 10, 20, 21, 35 }, opt);
  EXPECT_GE(sink.countEvents(Event::Kind::PacketError, 0), 1u);
  emu.stop();
}

// (d) Counter gaps are counted; the missing samples are not invented.
TEST_F(UsbXBus, CounterGapsAreCountedNotInvented)
{
  XBusEmulator emu(this->Testbed, 1);
  for (std::uint64_t n : { 5, 6, 7, 30 })
  {
    emu.injectFault(0, n, Fault::SkipCounter);
  }
  emu.start();
  imu::live::UsbXBusOptions opt;
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return reachedCounter(sink, 0, 45); }));
  driver.stop();
  const auto st = driver.stats();
  EXPECT_EQ(st.counterGaps, 4u);
  EXPECT_EQ(st.packetErrors, 0u) << "a gap is not a malformed packet";
  std::lock_guard<std::mutex> lock(sink.Mutex);
  EXPECT_EQ(st.samples, sink.Samples.size());
  expectCounters(samplesOf(sink, 0), 0, { 5, 6, 7, 30 }, opt);
  emu.stop();
}

// (e) A device that stops sending raises one Timeout (again only after it
// recovered); stop() returns while it is stalled.
TEST_F(UsbXBus, StalledDeviceTimesOutOnce)
{
  XBusEmulator emu(this->Testbed, 1);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.stallTimeout = 0.4;
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countSamples(0) >= 10; }));
  // Counted from here (a very loaded machine could make even a streaming
  // device look silent for a moment; that would be a Timeout too).
  const std::size_t t0 = sink.lockedCountEvents(Event::Kind::Timeout, 0);
  emu.setStalled(0, true);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countEvents(Event::Kind::Timeout, 0) >= t0 + 1; }))
    << "no Timeout event";
  // Three more stall timeouts of silence: still one event for this stall.
  EXPECT_FALSE(
    sink.waitFor([&] { return sink.countEvents(Event::Kind::Timeout, 0) >= t0 + 2; }, 1.2));
  EXPECT_EQ(sink.lockedCountEvents(Event::Kind::Timeout, 0), t0 + 1);
  const std::size_t atRecovery = sink.lockedCountSamples(0);
  const std::size_t infos = sink.lockedCountEvents(Event::Kind::Info, 0);
  emu.setStalled(0, false);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countSamples(0) >= atRecovery + 10; }));
  EXPECT_GE(sink.lockedCountEvents(Event::Kind::Info, 0), infos + 1) << "recovery is reported";
  const std::size_t t1 = sink.lockedCountEvents(Event::Kind::Timeout, 0);
  emu.setStalled(0, true);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countEvents(Event::Kind::Timeout, 0) >= t1 + 1; }))
    << "a second stall after recovering is reported again";
  driver.stop(); // with the device stalled and URBs pending: must return
  EXPECT_FALSE(driver.running());
  driver.stop(); // idempotent
  const auto st = driver.stats();
  EXPECT_EQ(st.timeouts, sink.lockedCountEvents(Event::Kind::Timeout, 0));
  EXPECT_GE(st.timeouts, 2u);
  EXPECT_EQ(st.counterGaps, 0u) << "a stalled emulator resumes with the next counter";
  EXPECT_EQ(st.deviceLosses, 0u);
  EXPECT_GE(emu.log(0).urbsDiscarded, 1u) << "stop() cancelled the pending transfers";
  emu.stop();
}

// (f) Malformed length, unknown MID, truncated frame, unknown data id and a
// device Error message, delivered in 7-byte pieces: counted and skipped, the
// stream goes on and every sample is decoded.
TEST_F(UsbXBus, MalformedPacketsAreCountedAndSkipped)
{
  imu::usbemu::XBusEmulatorOptions eo;
  eo.maxBytesPerTransfer = 7;
  XBusEmulator emu(this->Testbed, 1, eo);
  emu.injectFault(0, 10, Fault::BadLength);
  emu.injectFault(0, 15, Fault::UnknownMid);
  emu.injectFault(0, 20, Fault::Truncated);
  emu.injectFault(0, 25, Fault::UnknownDataId);
  emu.injectFault(0, 30, Fault::DeviceError);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.errorReportInterval = 30.0; // one report for the whole test
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return reachedCounter(sink, 0, 45); }));
  driver.stop();
  const auto ds = driver.deviceStats();
  ASSERT_EQ(ds.size(), 1u);
  const auto& p = ds[0].parser;
  EXPECT_EQ(p.badLength, 1u);
  EXPECT_EQ(p.unknownMid, 1u);
  EXPECT_EQ(p.truncated, 1u);
  EXPECT_EQ(p.unknownDataId, 1u);
  EXPECT_EQ(p.malformedData, 0u);
  EXPECT_EQ(p.badChecksum, 0u);
  EXPECT_EQ(ds[0].deviceErrors, 1u);
  EXPECT_EQ(ds[0].otherMessages, 1u);
  EXPECT_EQ(ds[0].counterGaps, 0u);
  EXPECT_EQ(driver.stats().packetErrors, 5u);
  std::lock_guard<std::mutex> lock(sink.Mutex);
  expectCounters(samplesOf(sink, 0), 0, {}, opt);
  EXPECT_EQ(sink.countEvents(Event::Kind::PacketError, 0), 1u) << "rate-limited to one report";
  emu.stop();
}

// Handshake faults give a DriverError naming the device and the step.
TEST_F(UsbXBus, SilentDeviceFailsTheHandshakeWithAClearError)
{
  imu::usbemu::XBusEmulatorOptions eo;
  eo.silent = true;
  XBusEmulator emu(this->Testbed, 1, eo);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.commandTimeout = 0.3;
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  try
  {
    driver.start(sink);
    FAIL() << "start() succeeded with a device that never answers";
  }
  catch (const imu::live::DriverError& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("did not answer GoToConfig"), std::string::npos) << what;
    EXPECT_NE(what.find("bus 1 address 2"), std::string::npos) << what;
  }
  EXPECT_FALSE(driver.running());
  EXPECT_EQ(emu.log(0).commands.size(), 1u);
  emu.stop();
}

TEST_F(UsbXBus, NoMatchingDeviceIsAnError)
{
  imu::usbemu::XBusEmulatorOptions eo;
  eo.vendor = 0x1234; // not an Xsens device: never opened
  XBusEmulator emu(this->Testbed, 1, eo);
  emu.start();
  CollectingSink sink;
  imu::live::UsbXBusDriver driver;
  try
  {
    driver.start(sink);
    FAIL() << "start() succeeded without an Xsens device";
  }
  catch (const imu::live::DriverError& e)
  {
    EXPECT_NE(std::string(e.what()).find("no Xsens device found"), std::string::npos) << e.what();
  }
  EXPECT_EQ(emu.log(0).connections, 0u);
  EXPECT_TRUE(imu::live::listUsbXBusDevices().empty());
  emu.stop();
}

TEST_F(UsbXBus, MappingNamesTrackedPoints)
{
  XBusEmulator emu(this->Testbed, 3);
  emu.start();
  const auto listed = imu::live::listUsbXBusDevices();
  ASSERT_EQ(listed.size(), 3u);
  EXPECT_EQ(listed[0].bus, 1);
  EXPECT_EQ(listed[0].address, 2);
  EXPECT_EQ(listed[2].address, 4);
  EXPECT_EQ(listed[1].vendor, 0x2639);
  EXPECT_EQ(listed[1].product, 0x0003);
  imu::live::UsbXBusOptions opt;
  opt.mapping = { { emu.deviceIdHex(1), "foot_left" }, { "FFFFFFFF", "head" } };
  opt.acceleration = false; // gyroscope and magnetometer only
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  const auto infos = driver.devices();
  ASSERT_EQ(infos.size(), 3u);
  EXPECT_EQ(infos[0].id, emu.deviceIdHex(0)); // enumeration order: bus, address
  EXPECT_EQ(infos[0].point, "pelvis");
  EXPECT_EQ(infos[1].point, "foot_left");
  EXPECT_EQ(infos[2].point, "sternum");
  ASSERT_TRUE(sink.waitFor([&] { return sink.countSamples(2) >= 5; }));
  driver.stop();
  EXPECT_EQ(emu.log(0).outputConfiguration,
    std::vector<std::uint8_t>({ 0x10, 0x20, 0xFF, 0xFF, 0x10, 0x60, 0xFF, 0xFF, 0x80, 0x20, 0x00,
      0x64, 0xC0, 0x20, 0x00, 0x64 }));
  std::lock_guard<std::mutex> lock(sink.Mutex);
  for (int i = 0; i < 3; ++i)
  {
    expectCounters(samplesOf(sink, i), i, {}, opt);
  }
  emu.stop();
}

// The benchmark's configuration (16 devices at 1000 Hz) streams without a
// lost or invented sample: every counter of every device arrives once, in
// order, with its values.
TEST_F(UsbXBus, SixteenDevicesAt1000HzLoseNothing)
{
  XBusEmulator emu(this->Testbed, 16);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.rate = 1000;
  CollectingSink sink;
  imu::live::UsbXBusDriver driver(opt);
  driver.start(sink);
  ASSERT_EQ(driver.devices().size(), 16u);
  ASSERT_TRUE(sink.waitFor(
    [&]
    {
      for (int i = 0; i < 16; ++i)
      {
        if (!reachedCounter(sink, i, 1000))
        {
          return false;
        }
      }
      return true;
    },
    15.0));
  driver.stop();
  const auto st = driver.stats();
  EXPECT_EQ(st.counterGaps, 0u);
  EXPECT_EQ(st.packetErrors, 0u);
  EXPECT_EQ(st.deviceLosses, 0u);
  const auto map = emulatorIndex(driver, emu);
  std::lock_guard<std::mutex> lock(sink.Mutex);
  EXPECT_EQ(st.samples, sink.Samples.size());
  for (int i = 0; i < 16; ++i)
  {
    expectCounters(samplesOf(sink, i), map[i], {}, opt);
  }
  emu.stop();
}

// Options that cannot work are refused before any device is touched.
TEST_F(UsbXBus, InvalidOptionsAreRefused)
{
  XBusEmulator emu(this->Testbed, 1);
  emu.start();
  CollectingSink sink;
  std::vector<imu::live::UsbXBusOptions> bad(4);
  bad[0].rate = 0;
  bad[1].rate = std::nan("");
  bad[2].stallTimeout = -1;
  bad[3].acceleration = bad[3].rateOfTurn = bad[3].magneticField = bad[3].quaternion = false;
  for (const auto& o : bad)
  {
    imu::live::UsbXBusDriver driver(o);
    EXPECT_THROW(driver.start(sink), imu::live::DriverError);
    EXPECT_FALSE(driver.running());
  }
  EXPECT_EQ(emu.log(0).connections, 0u);
  emu.stop();
}

// The committed description (usable with umockdev-run) is what the emulator adds.
TEST_F(UsbXBus, CommittedDescriptionMatchesTheEmulator)
{
  XBusEmulator emu(this->Testbed, 1);
  std::FILE* f = std::fopen(IMU_USB_TEST_DIR "/mti30.umockdev", "rb");
  ASSERT_NE(f, nullptr) << IMU_USB_TEST_DIR "/mti30.umockdev";
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), f)) > 0;)
  {
    text.append(buf, n);
  }
  std::fclose(f);
  EXPECT_EQ(text, emu.description(0));
  EXPECT_NE(text.find("A: idVendor=2639\n"), std::string::npos);
  EXPECT_NE(text.find("E: PRODUCT=2639/3/100\n"), std::string::npos);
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
    std::fprintf(stderr,
      "imu_usb_tests: not running under umockdev (LD_PRELOAD=libumockdev-preload.so.0 "
      "or umockdev-wrapper): skipped\n");
    return 77;
  }
  return RUN_ALL_TESTS();
}
