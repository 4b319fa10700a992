// SPDX-License-Identifier: BSD-3-Clause
// Faults of the live USB path (issue #11), end to end through the unchanged
// libusb driver and the LiveSession, against emulated MTi devices
// (umockdev): a device unplugged and re-plugged 100 times in one session, a
// burst of corrupted packets, a device that stops answering mid-handshake at
// start and during a return. In each the fault is reported, the session and
// the other devices stream on, no value is invented (every cell is NaN or
// exactly what the emulator sent for that row), and file descriptors and
// threads stay flat. Waits are bounded; values come from the emulator's
// documented signal (XBusEmulator::signal), never from the code under test.
// Runs under libumockdev-preload (ctest sets LD_PRELOAD); exits 77 without it.
#include "XBusEmulator.h"

#include "imu/live/LiveSession.h"
#include "imu/io/MotionBIDS.h"
#include "imu/live/usb/UsbXBus.h"

#include <gtest/gtest.h>
#include <umockdev.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

using imu::live::Event;
using imu::usbemu::Fault;
using imu::usbemu::XBusEmulator;
namespace fs = std::filesystem;

namespace
{

constexpr double WaitLimit = 10.0; ///< s: a wait longer than this is a failure

/// Entries of a /proc/self folder (open file descriptors, threads).
/// Descriptors this process holds on USB device nodes: the driver's own.
/// Other descriptors are left out: umockdev's preload library keeps some of
/// its own after failed opens (timing-dependent on a loaded machine), which
/// says nothing about the driver.
std::size_t deviceNodesOpen()
{
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator("/proc/self/fd"))
  {
    std::error_code ec;
    const std::string target = fs::read_symlink(e.path(), ec).string();
    if (!ec && target.find("/dev/bus/usb/") != std::string::npos)
    {
      ++n;
    }
  }
  return n;
}

std::size_t entries(const char* dir)
{
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
  {
    (void)e;
    ++n;
  }
  return n;
}

/// A LiveSession polled by the test thread, its events collected.
class PolledSession
{
public:
  explicit PolledSession(const imu::live::SessionOptions& o)
    : Session(o)
  {
  }
  void poll()
  {
    this->Session.poll();
    for (auto& e : this->Session.takeEvents())
    {
      this->Events.push_back(e);
    }
  }
  /// Polls every 5 ms until pred() holds (true) or `limit` s passed (false).
  bool pollUntil(const std::function<bool()>& pred, double limit = WaitLimit)
  {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit);
    for (;;)
    {
      this->poll();
      if (pred())
      {
        return true;
      }
      if (std::chrono::steady_clock::now() > end)
      {
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::size_t count(Event::Kind kind, int device) const
  {
    std::size_t n = 0;
    for (const auto& e : this->Events)
    {
      n += e.kind == kind && e.device == device;
    }
    return n;
  }
  std::size_t countAll(Event::Kind kind) const
  {
    std::size_t n = 0;
    for (const auto& e : this->Events)
    {
      n += e.kind == kind;
    }
    return n;
  }
  std::string first(Event::Kind kind) const
  {
    for (const auto& e : this->Events)
    {
      if (e.kind == kind)
      {
        return e.message;
      }
    }
    return std::string();
  }

  imu::live::LiveSession Session;
  std::vector<Event> Events;
};

/// The emulator index of each session device (by device id).
std::vector<int> emulatorOf(const imu::live::LiveSession& s, const XBusEmulator& emu)
{
  std::vector<int> map;
  for (const auto& d : s.devices())
  {
    int k = -1;
    for (int j = 0; j < emu.devices(); ++j)
    {
      k = emu.deviceIdHex(j) == d.id ? j : k;
    }
    map.push_back(k);
  }
  return map;
}

/// Sample number n of emulated device `emu` whose values are the row's, at
/// most `limit`; -1 if none.
long long sampleNumberOf(const imu::SignalTable& t, const std::string& point, std::size_t row,
  int emu, double rate, long long limit)
{
  const imu::Signal* acc = t.find(point + "_ACCEL");
  for (long long n = 0; acc && n < limit; ++n)
  {
    const auto v = XBusEmulator::signal(emu, static_cast<std::uint64_t>(n), rate);
    if (acc->at(row, 0) == v.acc[0] && acc->at(row, 1) == v.acc[1] && acc->at(row, 2) == v.acc[2])
    {
      return n;
    }
  }
  return -1;
}

bool rowIs(const imu::SignalTable& t, const std::string& point, std::size_t row, int emu,
  std::uint64_t n, double rate)
{
  const auto v = XBusEmulator::signal(emu, n, rate);
  const imu::Signal* acc = t.find(point + "_ACCEL");
  const imu::Signal* gyr = t.find(point + "_GYRO");
  const imu::Signal* mag = t.find(point + "_MAGN");
  if (!acc || !gyr || !mag)
  {
    return false;
  }
  for (int c = 0; c < 3; ++c)
  {
    if (acc->at(row, c) != v.acc[c] || gyr->at(row, c) != v.gyr[c] || mag->at(row, c) != v.mag[c])
    {
      return false;
    }
  }
  return true;
}

bool rowIsNaN(const imu::SignalTable& t, const std::string& point, std::size_t row)
{
  for (const char* type : { "_ACCEL", "_GYRO", "_MAGN" })
  {
    const imu::Signal* s = t.find(point + type);
    for (int c = 0; s && c < 3; ++c)
    {
      if (!std::isnan(s->at(row, c)))
      {
        return false;
      }
    }
  }
  return true;
}

/// One device's column in a table, split into runs of filled rows: each run
/// must be consecutive emulator samples (a connection); returns the runs'
/// (first row, first sample number, length), or fails the test on a cell
/// that is neither NaN nor the next sample. A run also ends where the device
/// starts again at one of its first 6 samples without a NaN row between
/// (a re-plugged device is placed after the rows it already filled, which
/// on a quick return may be the very next row).
struct Run
{
  std::size_t row;
  long long sample;
  std::size_t length;
};
std::vector<Run> runsOf(
  const imu::SignalTable& t, const std::string& point, int emu, double rate, long long search)
{
  std::vector<Run> runs;
  std::size_t r = 0;
  while (r < t.rows())
  {
    if (rowIsNaN(t, point, r))
    {
      ++r;
      continue;
    }
    Run run{ r, sampleNumberOf(t, point, r, emu, rate, search), 0 };
    if (run.sample < 0)
    {
      ADD_FAILURE() << point << " row " << r << " holds no sample the emulator sent";
      return runs;
    }
    while (r < t.rows() && !rowIsNaN(t, point, r))
    {
      if (!rowIs(t, point, r, emu, static_cast<std::uint64_t>(run.sample) + run.length, rate))
      {
        const long long restart = sampleNumberOf(t, point, r, emu, rate, 6);
        if (restart >= 0 && run.length > 0)
        {
          runs.push_back(run);
          run = Run{ r, restart, 0 };
          continue;
        }
        ADD_FAILURE() << point << " row " << r << " is not sample "
                      << run.sample + static_cast<long long>(run.length)
                      << " of its connection (a value invented, repeated or out of order)";
        return runs;
      }
      ++run.length;
      ++r;
    }
    runs.push_back(run);
  }
  return runs;
}

class UsbFaults : public ::testing::Test
{
protected:
  void SetUp() override
  {
    this->Testbed = umockdev_testbed_new();
    ASSERT_TRUE(umockdev_in_mock_environment()) << "needs libumockdev-preload";
    this->Dir =
      (fs::temp_directory_path() / ("imu_usb_faults_" + std::to_string(::getpid()))).string();
    fs::remove_all(this->Dir);
  }
  void TearDown() override
  {
    fs::remove_all(this->Dir);
    if (this->Testbed)
    {
      g_object_unref(this->Testbed);
    }
  }
  UMockdevTestbed* Testbed = nullptr;
  std::string Dir;
};

} // namespace

// One device unplugged and re-plugged 100 times in one session: each loss
// and each return is reported, the other devices stream on without a hole,
// the recording holds every row with the returning device's cells either NaN
// (away) or exactly its samples, connection by connection; file descriptors
// and threads are the same after the 100th return as after the 10th. (At
// the same bus address each time, as a device plugged back into its port;
// a return at a new address is RejoinGoesByDeviceIdNotAddress. See
// XBusEmulator::createNode for what umockdev needs to keep descriptors flat.)
TEST_F(UsbFaults, HundredUnplugsAndReplugsInOneSession)
{
  const int cycles = 100;
  XBusEmulator emu(this->Testbed, 3);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.rate = 200;
  opt.hotplugInterval = 0.02;
  imu::live::SessionOptions so;
  so.windowLength = 5.0;
  so.maxLag = 1.0;
  so.recordingDirectory = this->Dir;
  PolledSession ps(so);
  ps.Session.start(std::make_unique<imu::live::UsbXBusDriver>(opt));
  const auto emuOf = emulatorOf(ps.Session, emu);
  const auto devices = ps.Session.devices();
  ASSERT_EQ(devices.size(), 3u);
  int victim = -1;
  for (int i = 0; i < 3; ++i)
  {
    victim = emuOf[i] == 1 ? i : victim;
  }
  ASSERT_GE(victim, 0);
  ASSERT_TRUE(ps.pollUntil([&] { return ps.Session.sessionSamples() >= 40; }));

  std::size_t fdsAfterFirst = 0, threadsAfterFirst = 0;
  for (int c = 1; c <= cycles; ++c)
  {
    emu.unplug(1);
    ASSERT_TRUE(ps.pollUntil(
      [&] { return ps.count(Event::Kind::DeviceLost, victim) == static_cast<std::size_t>(c); }))
      << "cycle " << c << ": no DeviceLost";
    emu.replug(1);
    ASSERT_TRUE(ps.pollUntil(
      [&] { return ps.count(Event::Kind::DeviceRejoined, victim) == static_cast<std::size_t>(c); }))
      << "cycle " << c << ": no DeviceRejoined";
    const auto sent = emu.log(1).framesSent;
    ASSERT_TRUE(ps.pollUntil([&] { return emu.log(1).framesSent >= sent + 10; })) << "cycle " << c;
    if (c == 10) // after a few returns (libusb's lazy start-up is over)
    {
      fdsAfterFirst = deviceNodesOpen();
      threadsAfterFirst = entries("/proc/self/task");
    }
  }
  const std::size_t fds = deviceNodesOpen();
  const std::size_t threads = entries("/proc/self/task");
  const std::int64_t before = ps.Session.sessionSamples();
  ASSERT_TRUE(ps.pollUntil([&] { return ps.Session.sessionSamples() >= before + 20; }));
  ps.Session.stop();
  ps.poll();

  EXPECT_EQ(fds, fdsAfterFirst) << "file descriptors grew over the last 90 re-plugs";
  EXPECT_EQ(threads, threadsAfterFirst) << "threads grew over the last 90 re-plugs";
  EXPECT_EQ(ps.count(Event::Kind::DeviceLost, victim), static_cast<std::size_t>(cycles));
  EXPECT_EQ(ps.count(Event::Kind::DeviceRejoined, victim), static_cast<std::size_t>(cycles));
  for (int i = 0; i < 3; ++i)
  {
    if (i != victim)
    {
      EXPECT_EQ(ps.count(Event::Kind::DeviceLost, i), 0u) << "device " << i;
    }
  }
  EXPECT_EQ(ps.countAll(Event::Kind::Error), 0u);
  EXPECT_EQ(ps.countAll(Event::Kind::RejoinFailed), 0u) << ps.first(Event::Kind::RejoinFailed);
  const auto st = ps.Session.stats();
  EXPECT_EQ(st.driver.deviceLosses, static_cast<std::uint64_t>(cycles));
  EXPECT_EQ(st.driver.packetErrors, 0u);
  EXPECT_EQ(st.samplesDropped, 0u);
  EXPECT_EQ(st.rowsNotRecorded, 0u);
  EXPECT_GE(emu.log(1).connections, static_cast<std::uint64_t>(cycles) + 1)
    << "the node was opened at every return";

  // The recording: every row; the others consecutive from start to end, the
  // victim one run per connection (101), each exactly its samples from 0.
  const imu::SignalTable rec = imu::bids::read(ps.Session.motionPath());
  ASSERT_EQ(static_cast<std::int64_t>(rec.rows()), ps.Session.sessionSamples());
  for (int i = 0; i < 3; ++i)
  {
    const auto runs = runsOf(rec, devices[i].point, emuOf[i], opt.rate, i == victim ? 20000 : 2000);
    if (i != victim)
    {
      ASSERT_EQ(runs.size(), 1u) << devices[i].point << " has holes";
      EXPECT_LE(runs[0].row, 200u);
      EXPECT_GE(runs[0].row + runs[0].length + 200, rec.rows());
      continue;
    }
    EXPECT_EQ(runs.size(), static_cast<std::size_t>(cycles) + 1) << "one run per connection";
    for (std::size_t k = 1; k < runs.size(); ++k)
    {
      EXPECT_LE(runs[k].sample, 5)
        << "connection " << k << " starts at the re-plugged device's first samples";
      EXPECT_GE(runs[k].length, 3u) << "connection " << k;
    }
  }
  emu.stop();
}

// A burst of corrupted packets on one device - flipped bytes, noise with
// false preambles, truncated frames and bad length headers over 2 s -
// reported as rate-limited PacketError events; the corrupted frames are
// lost (their cells NaN, counted as counter gaps), every other frame of the
// device is delivered with its values, the other devices are untouched, and
// the stream goes on cleanly after the burst.
TEST_F(UsbFaults, BurstOfCorruptedPacketsIsCountedAndNothingIsInvented)
{
  XBusEmulator emu(this->Testbed, 3);
  std::set<std::uint64_t> corrupted;
  const std::uint64_t from = 100, to = 300; // frames at 100 Hz: 1 s to 3 s
  for (std::uint64_t n = from; n < to; ++n)
  {
    switch (n % 5)
    {
      case 0:
      case 1:
        emu.injectFault(1, n, Fault::Corrupt);
        corrupted.insert(n);
        break;
      case 2:
        emu.injectFault(1, n, Fault::Garbage);
        break;
      case 3:
        emu.injectFault(1, n, Fault::Truncated);
        break;
      default:
        emu.injectFault(1, n, Fault::BadLength);
        emu.injectFault(1, n, Fault::Corrupt);
        corrupted.insert(n);
        break;
    }
  }
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.rate = 100;
  imu::live::SessionOptions so;
  so.windowLength = 10.0;
  so.maxLag = 1.0;
  so.recordingDirectory = this->Dir;
  PolledSession ps(so);
  ps.Session.start(std::make_unique<imu::live::UsbXBusDriver>(opt));
  const auto emuOf = emulatorOf(ps.Session, emu);
  const auto devices = ps.Session.devices();
  int victim = -1;
  for (int i = 0; i < 3; ++i)
  {
    victim = emuOf[i] == 1 ? i : victim;
  }
  ASSERT_GE(victim, 0);
  ASSERT_TRUE(ps.pollUntil([&] { return emu.log(1).framesGenerated >= to + 100; }, 20.0));
  ps.Session.stop();
  ps.poll();

  const auto log = emu.log(1);
  const std::uint64_t generated = log.framesGenerated;
  const auto st = ps.Session.stats();
  EXPECT_EQ(st.driver.deviceLosses, 0u);
  EXPECT_GE(st.driver.packetErrors, corrupted.size())
    << "every corrupted frame is a counted packet error";
  // Every corrupted frame is lost; noise may take a frame with it (a false
  // preamble whose random length and checksum happen to fit: the protocol
  // has no escaping), so lost frames are a superset within the burst.
  EXPECT_GE(st.driver.counterGaps, corrupted.size());
  EXPECT_LE(st.driver.counterGaps, corrupted.size() + (to - from) / 20);
  // Rate-limited: about one report per second of the 2 s burst, not one per frame.
  const std::size_t reports = ps.count(Event::Kind::PacketError, victim);
  EXPECT_GE(reports, 1u);
  EXPECT_LE(reports, 4u);
  EXPECT_NE(ps.first(Event::Kind::PacketError).find("bad packets skipped"), std::string::npos)
    << ps.first(Event::Kind::PacketError);
  for (int i = 0; i < 3; ++i)
  {
    if (i != victim)
    {
      EXPECT_EQ(ps.count(Event::Kind::PacketError, i), 0u) << "device " << i;
    }
  }

  // The recording: the victim's cells are NaN exactly at the corrupted
  // frames (one counter run: the device was never lost), its values
  // elsewhere; the others have no hole.
  const imu::SignalTable rec = imu::bids::read(ps.Session.motionPath());
  for (int i = 0; i < 3; ++i)
  {
    if (i == victim)
    {
      continue;
    }
    const auto runs = runsOf(rec, devices[i].point, emuOf[i], opt.rate, 2000);
    EXPECT_EQ(runs.size(), 1u) << devices[i].point;
  }
  const std::string& p = devices[victim].point;
  std::size_t r0 = 0;
  while (r0 < rec.rows() && rowIsNaN(rec, p, r0))
  {
    ++r0;
  }
  ASSERT_LT(r0, rec.rows());
  const long long n0 = sampleNumberOf(rec, p, r0, 1, opt.rate, 2000);
  ASSERT_GE(n0, 0);
  ASSERT_LT(static_cast<std::uint64_t>(n0), from);
  std::size_t nanRows = 0, checked = 0, corruptedLost = 0;
  for (std::size_t r = r0; r < rec.rows(); ++r)
  {
    const std::uint64_t n = static_cast<std::uint64_t>(n0) + (r - r0);
    if (n >= generated)
    {
      break; // rows stop() completed after the emulator's last frame
    }
    if (rowIsNaN(rec, p, r))
    {
      EXPECT_TRUE(n >= from && n < to) << "frame " << n << " lost outside the burst";
      ++nanRows;
      corruptedLost += corrupted.count(n);
    }
    else if (!rowIs(rec, p, r, 1, n, opt.rate))
    {
      ADD_FAILURE() << "row " << r << " of " << p << " is not frame " << n
                    << ": a value invented or corrupted";
      break;
    }
    ++checked;
  }
  EXPECT_EQ(corruptedLost, corrupted.size()) << "a corrupted frame was delivered";
  EXPECT_EQ(nanRows, st.driver.counterGaps)
    << "every lost frame is a NaN row, every NaN row a counted gap";
  EXPECT_GE(checked, static_cast<std::size_t>(to + 50 - static_cast<std::uint64_t>(n0)));
  emu.stop();
}

// A device that stops answering mid-handshake at start (after GoToConfig,
// ReqDID and ReqProductCode, at SetOutputConfiguration): start() fails with
// a sentence naming the device and the step, everything it opened is closed,
// the session is idle; after a power cycle of that device the next start()
// streams all three.
TEST_F(UsbFaults, DeviceHangingMidHandshakeAtStartIsNamedAndReleased)
{
  XBusEmulator emu(this->Testbed, 3);
  emu.setHangAt(2, 0xC0); // SetOutputConfiguration
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.rate = 100;
  opt.commandTimeout =
    2.0; // the hang is found whatever the bound; a loaded machine needs room for the others
  imu::live::SessionOptions so;
  PolledSession ps(so);
  const std::size_t fdsBefore = deviceNodesOpen();
  const std::size_t threadsBefore = entries("/proc/self/task");
  try
  {
    ps.Session.start(std::make_unique<imu::live::UsbXBusDriver>(opt));
    FAIL() << "start() succeeded with a device that hangs";
  }
  catch (const imu::live::DriverError& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("did not answer SetOutputConfiguration"), std::string::npos) << what;
    EXPECT_NE(what.find(emu.deviceIdHex(2)), std::string::npos) << what;
    EXPECT_NE(what.find("bus 1 address 4"), std::string::npos) << what;
  }
  EXPECT_FALSE(ps.Session.streaming());
  imu::SignalTable idle;
  ps.Session.window(idle);
  EXPECT_EQ(idle.metadata["LiveStreaming"], "0");
  EXPECT_EQ(idle.metadata.count("LiveSessionId"), 0u);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_FALSE(emu.log(k).measuring) << "device " << k;
    EXPECT_GE(emu.log(k).connections, 1u) << "device " << k;
  }
  EXPECT_TRUE(emu.log(2).hung);
  EXPECT_EQ(deviceNodesOpen(), fdsBefore) << "a device node left open";
  EXPECT_EQ(entries("/proc/self/task"), threadsBefore);

  emu.setHangAt(2, -1);
  emu.unplug(2);
  emu.replug(2); // the power cycle
  ps.Session.start(std::make_unique<imu::live::UsbXBusDriver>(opt));
  EXPECT_EQ(ps.Session.devices().size(), 3u);
  EXPECT_TRUE(ps.pollUntil([&] { return ps.Session.sessionSamples() >= 50; }));
  ps.Session.stop();
  EXPECT_EQ(ps.Session.stats().driver.packetErrors, 0u);
  emu.stop();
}

// A device that hangs mid-handshake when it comes back: reported once (a
// RejoinFailed event naming it and the step), retried at every hot-plug poll without a
// new warning, the other devices streaming on without a hole meanwhile;
// after a power cycle it rejoins under its index.
TEST_F(UsbFaults, DeviceHangingMidHandshakeOnItsReturnIsReportedOnceAndRetried)
{
  XBusEmulator emu(this->Testbed, 3);
  emu.start();
  imu::live::UsbXBusOptions opt;
  opt.rate = 100;
  opt.hotplugInterval = 0.05;
  opt.commandTimeout = 1.0; // the others need room on a loaded machine
  imu::live::SessionOptions so;
  so.windowLength = 20.0;
  so.maxLag = 1.0;
  PolledSession ps(so);
  ps.Session.start(std::make_unique<imu::live::UsbXBusDriver>(opt));
  const auto emuOf = emulatorOf(ps.Session, emu);
  const auto devices = ps.Session.devices();
  int victim = -1;
  for (int i = 0; i < 3; ++i)
  {
    victim = emuOf[i] == 1 ? i : victim;
  }
  ASSERT_GE(victim, 0);
  ASSERT_TRUE(ps.pollUntil([&] { return ps.Session.sessionSamples() >= 30; }));
  const std::size_t fdsBefore = deviceNodesOpen();
  emu.unplug(1);
  ASSERT_TRUE(ps.pollUntil([&] { return ps.count(Event::Kind::DeviceLost, victim) == 1; }));
  emu.setHangAt(1, 0xC0);
  emu.replug(1);
  ASSERT_TRUE(ps.pollUntil([&] { return ps.count(Event::Kind::RejoinFailed, victim) == 1; }))
    << "the hang on return was not reported";
  const std::string msg = ps.first(Event::Kind::RejoinFailed);
  EXPECT_NE(msg.find(emu.deviceIdHex(1)), std::string::npos) << msg;
  EXPECT_NE(msg.find("is back on the bus but could not be configured again"), std::string::npos)
    << msg;
  EXPECT_NE(msg.find("did not answer SetOutputConfiguration"), std::string::npos) << msg;
  // Retried (GoToConfig again and again), not reported again.
  const std::size_t commands = emu.log(1).commands.size();
  const std::int64_t samplesAtHang = ps.Session.sessionSamples();
  ASSERT_TRUE(ps.pollUntil([&] { return emu.log(1).commands.size() >= commands + 4; }))
    << "the driver stopped trying";
  ps.pollUntil([] { return false; }, 0.5);
  EXPECT_EQ(ps.count(Event::Kind::RejoinFailed, victim), 1u);
  EXPECT_EQ(ps.countAll(Event::Kind::RejoinFailed), 1u) << "retries are not reported again";
  EXPECT_EQ(ps.count(Event::Kind::DeviceRejoined, victim), 0u);
  EXPECT_GT(ps.Session.sessionSamples(), samplesAtHang + 50)
    << "the session stalled during the retries";
  // The others streamed through it without a hole.
  {
    imu::SignalTable w;
    ps.Session.window(w);
    for (int i = 0; i < 3; ++i)
    {
      if (i != victim)
      {
        EXPECT_EQ(runsOf(w, devices[i].point, emuOf[i], opt.rate, 5000).size(), 1u)
          << devices[i].point;
      }
    }
  }
  // The power cycle: it comes back.
  emu.setHangAt(1, -1);
  emu.unplug(1);
  emu.replug(1);
  ASSERT_TRUE(ps.pollUntil([&] { return ps.count(Event::Kind::DeviceRejoined, victim) == 1; }));
  const auto sent = emu.log(1).framesSent;
  ASSERT_TRUE(ps.pollUntil([&] { return emu.log(1).framesSent >= sent + 20; }));
  EXPECT_EQ(deviceNodesOpen(), fdsBefore) << "descriptors left over from the failed attempts";
  ps.Session.stop();
  ps.poll();
  EXPECT_EQ(ps.Session.stats().driver.deviceLosses, 1u);
  EXPECT_EQ(ps.countAll(Event::Kind::Error), 0u);
  emu.stop();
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
      "imu_usb_fault_tests: not running under umockdev (LD_PRELOAD=libumockdev-preload.so.0 "
      "or umockdev-wrapper): skipped\n");
    return 77;
  }
  return RUN_ALL_TESTS();
}
