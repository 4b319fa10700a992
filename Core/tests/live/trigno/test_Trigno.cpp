// SPDX-License-Identifier: BSD-3-Clause
// Delsys Trigno driver end to end against the loopback emulator
// (imu/live/trigno/Trigno.h). The emulator streams values from a generator defined here,
// so the expected accelerations are computed by the test from that generator
// and the definition 1 g = 9.80665 m/s^2, never by the driver. Assertions are
// on counts and values only (no wall-clock figures); every wait is bounded.
#include "imu/live/trigno/Trigno.h"

#include "TrignoEmulator.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace
{
using imu::live::DriverError;
using imu::live::Event;
using imu::live::Sample;
using imu::live::TrignoDriver;
using imu::live::TrignoEmulator;
using imu::live::TrignoOptions;

constexpr double kG = 9.80665; // m/s^2 per g (CGPM 1901)

/// The test's own signal: exact in float, |x| < 64 g, frame recoverable from x.
std::array<float, 3> testValue(std::uint64_t k, int sensor)
{
  return { { static_cast<float>(k % 2048) / 32.0f, static_cast<float>(sensor) * 0.25f - 2.0f,
    -1.0f + static_cast<float>(k % 7) / 8.0f } };
}

std::uint64_t frameOf(const Sample& s)
{
  return static_cast<std::uint64_t>(std::lround(s.acc[0] / kG * 32.0));
}

class RecordingSink : public imu::live::Sink
{
public:
  void onSample(const Sample& s) override
  {
    std::lock_guard<std::mutex> lock(this->M);
    this->Samples.push_back(s);
    this->Cv.notify_all();
  }
  void onEvent(const Event& e) override
  {
    std::lock_guard<std::mutex> lock(this->M);
    this->Events.push_back(e);
    this->Cv.notify_all();
  }
  /// Waits (at most `seconds`) until pred() holds; pred runs under the lock.
  template <class Pred>
  bool waitFor(Pred pred, double seconds = 10.0)
  {
    std::unique_lock<std::mutex> lock(this->M);
    return this->Cv.wait_for(lock, std::chrono::duration<double>(seconds), pred);
  }
  std::vector<Sample> samplesOf(int device) const
  {
    std::lock_guard<std::mutex> lock(this->M);
    std::vector<Sample> out;
    for (const auto& s : this->Samples)
    {
      if (s.device == device)
      {
        out.push_back(s);
      }
    }
    return out;
  }
  std::vector<Event> events() const
  {
    std::lock_guard<std::mutex> lock(this->M);
    return this->Events;
  }
  std::size_t sampleCount() const
  {
    std::lock_guard<std::mutex> lock(this->M);
    return this->Samples.size();
  }
  // Unlocked helpers for use inside waitFor predicates.
  std::size_t countOf(int device) const
  {
    return static_cast<std::size_t>(std::count_if(this->Samples.begin(), this->Samples.end(),
      [device](const Sample& s) { return s.device == device; }));
  }
  std::size_t eventsOf(Event::Kind kind) const
  {
    return static_cast<std::size_t>(std::count_if(
      this->Events.begin(), this->Events.end(), [kind](const Event& e) { return e.kind == kind; }));
  }
  /// Samples of `device` after the first event of `kind` (unlocked).
  std::size_t countAfter(Event::Kind kind, int device) const
  {
    auto e = std::find_if(this->Events.begin(), this->Events.end(),
      [kind](const Event& ev) { return ev.kind == kind; });
    if (e == this->Events.end())
    {
      return 0;
    }
    return static_cast<std::size_t>(std::count_if(this->Samples.begin(), this->Samples.end(),
      [&](const Sample& s) { return s.device == device && s.hostTime > e->hostTime; }));
  }

private:
  mutable std::mutex M;
  std::condition_variable Cv;
  std::vector<Sample> Samples;
  std::vector<Event> Events;
};

std::size_t countKind(const std::vector<Event>& events, Event::Kind kind)
{
  return static_cast<std::size_t>(
    std::count_if(events.begin(), events.end(), [kind](const Event& e) { return e.kind == kind; }));
}

TrignoEmulator::Config config(std::set<int> paired, double rate = 400.0)
{
  TrignoEmulator::Config c;
  c.paired = std::move(paired);
  c.rate = rate;
  c.generator = testValue;
  return c;
}

TrignoOptions fastOptions(const TrignoEmulator& emu)
{
  TrignoOptions o = emu.options();
  o.connectTimeout = 1.0;
  o.replyTimeout = 1.0;
  o.stallTimeout = 1.0; // generous: a loaded machine must not look stalled
  o.reconnectInterval = 0.05;
  return o;
}

/// Every value of a sample equals the generator's, in m/s^2.
void expectValues(const Sample& s, std::uint64_t frame, int slot)
{
  const auto v = testValue(frame, slot);
  for (int j = 0; j < 3; ++j)
  {
    EXPECT_DOUBLE_EQ(
      s.acc[static_cast<std::size_t>(j)], static_cast<double>(v[static_cast<std::size_t>(j)]) * kG)
      << "frame " << frame << " slot " << slot << " axis " << j;
  }
}

bool contains(const std::vector<std::string>& v, const std::string& x)
{
  return std::find(v.begin(), v.end(), x) != v.end();
}

std::string errorOf(TrignoDriver& driver, RecordingSink& sink)
{
  try
  {
    driver.start(sink);
  }
  catch (const DriverError& e)
  {
    return e.what();
  }
  driver.stop();
  return "<no error>";
}

TEST(Trigno, StreamsTheValuesTheEmulatorSent)
{
  auto cfg = config({ 2, 5, 9 });
  cfg.bigEndian = true; // the driver must switch the server to little-endian
  TrignoEmulator emu(cfg);
  TrignoDriver driver(fastOptions(emu));
  RecordingSink sink;
  driver.start(sink);
  EXPECT_TRUE(driver.running());
  ASSERT_TRUE(sink.waitFor(
    [&] { return sink.countOf(0) >= 120 && sink.countOf(1) >= 120 && sink.countOf(2) >= 120; }));
  driver.stop();
  EXPECT_FALSE(driver.running());

  const auto devices = driver.devices();
  ASSERT_EQ(devices.size(), 3u);
  EXPECT_EQ(devices[0].id, "trigno2");
  EXPECT_EQ(devices[1].id, "trigno5");
  EXPECT_EQ(devices[2].id, "trigno9");
  // Unmapped: the thesis's points by order.
  EXPECT_EQ(devices[0].point, "pelvis");
  EXPECT_EQ(devices[1].point, "sternum");
  EXPECT_EQ(devices[2].point, "shoulder_left");
  EXPECT_EQ(devices[0].product, "Trigno sensor type D");
  EXPECT_EQ(driver.sensorSlots(), (std::vector<int>{ 2, 5, 9 }));
  EXPECT_EQ(driver.greeting().rfind("Delsys Trigno System Digital Protocol Version", 0), 0u);
  EXPECT_NEAR(driver.rate(), 400.0, 1e-9);
  EXPECT_EQ(driver.name(), "Delsys Trigno");

  const int slots[3] = { 2, 5, 9 };
  std::size_t total = 0;
  for (int d = 0; d < 3; ++d)
  {
    const auto samples = sink.samplesOf(d);
    total += samples.size();
    for (std::size_t i = 0; i < samples.size(); ++i)
    {
      const Sample& s = samples[i];
      ASSERT_TRUE(s.hasCounter);
      ASSERT_EQ(s.counter, i) << "device " << d; // consecutive frame numbers from 0
      EXPECT_EQ(s.counterModulo, 0x80000000u);
      EXPECT_TRUE(s.hasAcc);
      EXPECT_FALSE(s.hasGyr || s.hasMag || s.hasQuat);
      expectValues(s, i, slots[d]);
    }
  }
  const auto st = driver.stats();
  EXPECT_EQ(st.samples, total);
  EXPECT_EQ(st.packetErrors, 0u);
  EXPECT_EQ(st.counterGaps, 0u);
  EXPECT_EQ(st.deviceLosses, 0u);
  EXPECT_EQ(st.timeouts, 0u);
  EXPECT_EQ(countKind(sink.events(), Event::Kind::DeviceLost), 0u);

  // The paired-sensor query over all 16 slots, then the configuration, then START ... STOP.
  const auto cmds = emu.commands();
  for (int n = 1; n <= 16; ++n)
  {
    EXPECT_TRUE(contains(cmds, "SENSOR " + std::to_string(n) + " PAIRED?")) << n;
  }
  const auto at = [&](const std::string& c)
  { return std::find(cmds.begin(), cmds.end(), c) - cmds.begin(); };
  ASSERT_TRUE(contains(cmds, "ENDIAN LITTLE"));
  ASSERT_TRUE(contains(cmds, "START"));
  ASSERT_TRUE(contains(cmds, "STOP"));
  EXPECT_LT(at("ENDIAN LITTLE"), at("START"));
  EXPECT_LT(at("FRAME INTERVAL?"), at("START"));
  EXPECT_LT(at("START"), at("STOP"));
}

TEST(Trigno, ChosenSensorsAndMapping)
{
  TrignoEmulator emu(config({ 1, 3, 4, 7 }));
  TrignoOptions o = fastOptions(emu);
  o.sensors = { 7, 3, 4 };
  o.mapping = "trigno7=foot_left; 3 = hand_right";
  TrignoDriver driver(o);
  RecordingSink sink;
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor(
    [&] { return sink.countOf(0) >= 50 && sink.countOf(1) >= 50 && sink.countOf(2) >= 50; }));
  driver.stop();
  const auto devices = driver.devices();
  ASSERT_EQ(devices.size(), 3u);
  EXPECT_EQ(devices[0].id, "trigno7");
  EXPECT_EQ(devices[0].point, "foot_left");
  EXPECT_EQ(devices[1].id, "trigno3");
  EXPECT_EQ(devices[1].point, "hand_right");
  EXPECT_EQ(devices[2].id, "trigno4");
  EXPECT_EQ(devices[2].point, "shoulder_left"); // third device, unmapped: thesis order
  const int slots[3] = { 7, 3, 4 };
  for (int d = 0; d < 3; ++d)
  {
    const auto samples = sink.samplesOf(d);
    for (std::size_t i = 0; i < samples.size(); ++i)
    {
      expectValues(samples[i], i, slots[d]); // the slot's own channels, not a neighbour's
    }
  }
  // Only the chosen slots were asked about.
  const auto cmds = emu.commands();
  EXPECT_FALSE(contains(cmds, "SENSOR 1 PAIRED?"));
  EXPECT_TRUE(contains(cmds, "SENSOR 7 PAIRED?"));
  EXPECT_TRUE(contains(cmds, "SENSOR 4 TYPE?"));
}

TEST(Trigno, UnpairedOrNoSensorIsAnError)
{
  {
    TrignoEmulator emu(config({ 2 }));
    TrignoOptions o = fastOptions(emu);
    o.sensors = { 2, 6 };
    TrignoDriver driver(o);
    RecordingSink sink;
    const std::string e = errorOf(driver, sink);
    EXPECT_NE(e.find("sensor 6 is not paired"), std::string::npos) << e;
    EXPECT_FALSE(driver.running());
  }
  {
    TrignoEmulator emu(config({}));
    TrignoDriver driver(fastOptions(emu));
    RecordingSink sink;
    const std::string e = errorOf(driver, sink);
    EXPECT_NE(e.find("no sensor is paired"), std::string::npos) << e;
  }
}

TEST(Trigno, RefusedConnectionNamesHostAndPort)
{
  TrignoEmulator emu(config({ 1 }));
  const int port = emu.commandPort();
  emu.refuseConnections();
  TrignoDriver driver(fastOptions(emu));
  RecordingSink sink;
  const std::string e = errorOf(driver, sink);
  EXPECT_NE(e.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << e;
  EXPECT_NE(e.find("refused"), std::string::npos) << e;
  EXPECT_FALSE(driver.running());
  driver.stop(); // harmless after a failed start
}

TEST(Trigno, MappingParser)
{
  const auto m = imu::live::parseTrignoMapping(" trigno3=pelvis; 4 = sternum,16=head ");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0], (std::pair<int, std::string>(3, "pelvis")));
  EXPECT_EQ(m[1], (std::pair<int, std::string>(4, "sternum")));
  EXPECT_EQ(m[2], (std::pair<int, std::string>(16, "head")));
  EXPECT_TRUE(imu::live::parseTrignoMapping("").empty());
  const char* bad[] = { "trigno3=pelvis,foo", "17=pelvis", "0=pelvis", "trignoX=pelvis",
    "3=", "3=pel vis", "3=pelvis;trigno3=sternum", "=pelvis", "123=pelvis" };
  for (const char* b : bad)
  {
    EXPECT_THROW(imu::live::parseTrignoMapping(b), DriverError) << b;
  }
  try
  {
    imu::live::parseTrignoMapping("3=pelvis, foo");
    ADD_FAILURE() << "no error";
  }
  catch (const DriverError& e)
  {
    EXPECT_NE(std::string(e.what()).find("'foo'"), std::string::npos) << e.what();
  }
  // A malformed mapping or option fails start() before any connection.
  TrignoEmulator emu(config({ 1 }));
  for (int variant = 0; variant < 4; ++variant)
  {
    TrignoOptions o = fastOptions(emu);
    if (variant == 0)
      o.mapping = "1=pelvis,bad";
    if (variant == 1)
      o.sensors = { 0 };
    if (variant == 2)
      o.sensors = { 1, 1 };
    if (variant == 3)
      o.stallTimeout = 0.0;
    TrignoDriver driver(o);
    RecordingSink sink;
    EXPECT_THROW(driver.start(sink), DriverError) << variant;
  }
  EXPECT_EQ(emu.commandConnections(), 0);
}

TEST(Trigno, DisconnectIsReportedAndTheStationRejoins)
{
  TrignoEmulator emu(config({ 1, 2 }));
  emu.dropAfterFrames(60); // frames 0..60 are sent, then every connection closes
  TrignoDriver driver(fastOptions(emu));
  RecordingSink sink;
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor(
    [&]
    {
      return sink.countAfter(Event::Kind::DeviceRejoined, 0) >= 60 &&
        sink.countAfter(Event::Kind::DeviceRejoined, 1) >= 60;
    }));
  driver.stop();

  const auto events = sink.events();
  EXPECT_EQ(countKind(events, Event::Kind::DeviceLost), 1u);
  EXPECT_EQ(countKind(events, Event::Kind::DeviceRejoined), 1u);
  const auto lost = std::find_if(
    events.begin(), events.end(), [](const Event& e) { return e.kind == Event::Kind::DeviceLost; });
  const auto back = std::find_if(events.begin(), events.end(),
    [](const Event& e) { return e.kind == Event::Kind::DeviceRejoined; });
  EXPECT_LT(lost - events.begin(), back - events.begin());
  EXPECT_EQ(lost->device, -1); // the whole station
  EXPECT_EQ(driver.stats().deviceLosses, 1u);
  EXPECT_EQ(driver.reconnections(), 1u);
  EXPECT_EQ(emu.commandConnections(), 2);
  EXPECT_EQ(driver.stats().packetErrors, 0u);

  std::uint64_t gaps = 0;
  for (int d = 0; d < 2; ++d)
  {
    const int slot = d + 1;
    const auto s = sink.samplesOf(d);
    ASSERT_GE(s.size(), 61u + 60u);
    // Before the loss: frames 0..60, each exactly as sent.
    for (std::size_t i = 0; i <= 60; ++i)
    {
      ASSERT_EQ(s[i].counter, i);
      expectValues(s[i], i, slot);
    }
    // After: counters strictly increasing, one jump over the time away, and
    // consecutive frames of the emulator, each exactly as sent.
    ASSERT_GE(s[61].counter, 61u);
    gaps += s[61].counter - 61u;
    for (std::size_t i = 61; i < s.size(); ++i)
    {
      if (i > 61)
      {
        ASSERT_EQ(s[i].counter, s[i - 1].counter + 1);
        ASSERT_EQ(frameOf(s[i]), frameOf(s[i - 1]) + 1);
      }
      expectValues(s[i], frameOf(s[i]), slot);
    }
    EXPECT_GE(frameOf(s[61]), s[60].counter + 1); // frames due while nobody streamed are lost
  }
  EXPECT_EQ(driver.stats().counterGaps, gaps);

  // Through the session's Assembler: rows 0..60 full, the time away as rows
  // whose cells are missing (NaN) for both devices, then full rows again.
  const auto s0 = sink.samplesOf(0), s1 = sink.samplesOf(1);
  const std::uint32_t rejoinRow = s0[61].counter;
  ASSERT_EQ(s1[61].counter, rejoinRow); // one station: both devices jump together
  imu::live::Assembler assembler(2, driver.rate(), s0[0].hostTime, 1000);
  for (std::size_t i = 0; i < s0.size(); ++i)
  {
    assembler.add(s0[i]);
    if (i < s1.size())
      assembler.add(s1[i]);
  }
  std::vector<imu::live::Assembler::Row> rows;
  assembler.flush(rows);
  ASSERT_GE(rows.size(), static_cast<std::size_t>(rejoinRow) + 1);
  for (std::size_t r = 0; r < rows.size(); ++r)
  {
    ASSERT_EQ(rows[r].index, static_cast<std::int64_t>(r));
    const bool inGap = r > 60 && r < rejoinRow;
    for (int d = 0; d < 2; ++d)
    {
      const auto& cell = rows[r].data[static_cast<std::size_t>(d)];
      if (inGap)
      {
        EXPECT_TRUE(std::isnan(cell[0]) && std::isnan(cell[1]) && std::isnan(cell[2]))
          << "row " << r;
      }
      else if (r < std::min(s0.size(), s1.size()) + (rejoinRow - 61))
      {
        EXPECT_FALSE(std::isnan(cell[0])) << "row " << r << " device " << d;
        EXPECT_TRUE(std::isnan(cell[3])); // no gyroscope from a Trigno
      }
    }
  }
  EXPECT_EQ(assembler.gapSamples(), gaps);
}

TEST(Trigno, StallIsATimeoutNotALoss)
{
  TrignoEmulator emu(config({ 3 }));
  emu.stallAfterFrames(40, 2.0); // nothing for 2 s after frame 40; the frame clock pauses
  TrignoOptions o = fastOptions(emu);
  o.stallTimeout = 0.5;
  TrignoDriver driver(o);
  RecordingSink sink;
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countAfter(Event::Kind::Timeout, 0) >= 40; }));
  driver.stop();
  const auto events = sink.events();
  EXPECT_EQ(countKind(events, Event::Kind::Timeout), 1u);
  EXPECT_EQ(countKind(events, Event::Kind::DeviceLost), 0u);
  const auto st = driver.stats();
  EXPECT_EQ(st.timeouts, 1u);
  EXPECT_EQ(st.deviceLosses, 0u);
  EXPECT_EQ(st.counterGaps, 0u);
  const auto s = sink.samplesOf(0);
  ASSERT_GE(s.size(), 81u);
  for (std::size_t i = 0; i < s.size(); ++i)
  {
    ASSERT_EQ(s[i].counter, i); // TCP lost nothing: no gap is invented either
    expectValues(s[i], i, 3);
  }
  const auto timeout = std::find_if(
    events.begin(), events.end(), [](const Event& e) { return e.kind == Event::Kind::Timeout; });
  EXPECT_GT(timeout->hostTime, s[40].hostTime);
  EXPECT_LT(timeout->hostTime, s[41].hostTime);
}

TEST(Trigno, TruncatedFrameIsCountedAndTheStationRejoins)
{
  TrignoEmulator emu(config({ 1, 16 }));
  emu.shortFrameAfter(30, 100); // frames 0..30, then 100 of frame 31's 192 bytes, then closed
  TrignoDriver driver(fastOptions(emu));
  RecordingSink sink;
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countAfter(Event::Kind::DeviceRejoined, 1) >= 20; }));
  driver.stop();
  const auto st = driver.stats();
  EXPECT_EQ(st.packetErrors, 1u);
  EXPECT_EQ(st.deviceLosses, 1u);
  const auto events = sink.events();
  const auto pe = std::find_if(events.begin(), events.end(),
    [](const Event& e) { return e.kind == Event::Kind::PacketError; });
  ASSERT_NE(pe, events.end());
  EXPECT_NE(pe->message.find("truncated frame (100 of 192 bytes)"), std::string::npos)
    << pe->message;
  const auto lost = std::find_if(
    events.begin(), events.end(), [](const Event& e) { return e.kind == Event::Kind::DeviceLost; });
  ASSERT_NE(lost, events.end());
  for (int d = 0; d < 2; ++d)
  {
    const auto s = sink.samplesOf(d);
    std::size_t before = 0;
    for (const auto& x : s)
    {
      before += x.hostTime <= lost->hostTime ? 1 : 0;
    }
    EXPECT_EQ(before, 31u); // the truncated frame gave no sample
    for (std::size_t i = 0; i < 31; ++i)
    {
      expectValues(s[i], i, d == 0 ? 1 : 16);
    }
  }
}

TEST(Trigno, GarbageRepliesAreErrorsNamingTheCommand)
{
  for (const std::string prefix : { "START", "FRAME INTERVAL?", "MAX SAMPLES AUX?",
         "SENSOR 2 PAIRED?", "SENSOR 1 TYPE?", "ENDIAN LITTLE", "UPSAMPLE OFF" })
  {
    TrignoEmulator emu(config({ 1, 2 }));
    emu.garbageReplyTo(prefix);
    TrignoDriver driver(fastOptions(emu));
    RecordingSink sink;
    const std::string e = errorOf(driver, sink);
    EXPECT_NE(e.find(prefix + " answered '"), std::string::npos) << e;
    EXPECT_NE(e.find("127.0.0.1:" + std::to_string(emu.commandPort())), std::string::npos) << e;
    EXPECT_FALSE(driver.running());
    EXPECT_EQ(sink.sampleCount(), 0u);
  }
}

TEST(Trigno, SixteenSensorsAtAHighRateLoseNothing)
{
  std::set<int> all;
  for (int n = 1; n <= 16; ++n)
    all.insert(n);
  TrignoEmulator emu(config(all, 2000.0));
  TrignoDriver driver(fastOptions(emu));
  RecordingSink sink;
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countOf(15) >= 1500; }, 15.0));
  driver.stop();
  ASSERT_EQ(driver.devices().size(), 16u);
  EXPECT_EQ(driver.devices()[15].point, "foot_right");
  for (int d = 0; d < 16; ++d)
  {
    const auto s = sink.samplesOf(d);
    ASSERT_GE(s.size(), 1500u);
    for (std::size_t i = 0; i < s.size(); ++i)
    {
      ASSERT_EQ(s[i].counter, i) << "device " << d;
      expectValues(s[i], i, d + 1);
    }
  }
  EXPECT_EQ(driver.stats().packetErrors, 0u);
  EXPECT_EQ(driver.stats().deviceLosses, 0u);
}

TEST(Trigno, OlderServerFallsBackToTheLegacyFrame)
{
  auto cfg = config({ 6 }, 2.0 / 0.0135);
  cfg.legacy = true; // INVALID COMMAND to the newer commands
  TrignoEmulator emu(cfg);
  TrignoDriver driver(fastOptions(emu));
  RecordingSink sink;
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countOf(0) >= 30; }));
  driver.stop();
  EXPECT_DOUBLE_EQ(driver.rate(), 2.0 / 0.0135); // 148.148 Hz: 2 samples per 13.5 ms frame
  const auto events = sink.events();
  std::size_t notes = 0;
  for (const auto& e : events)
  {
    if (e.kind == Event::Kind::Info && e.message.find("does not know") != std::string::npos)
      ++notes;
  }
  EXPECT_EQ(notes, 4u); // BACKWARDS COMPATIBILITY, UPSAMPLE, FRAME INTERVAL?, MAX SAMPLES AUX?
  const auto s = sink.samplesOf(0);
  for (std::size_t i = 0; i < s.size(); ++i)
  {
    ASSERT_EQ(s[i].counter, i);
    expectValues(s[i], i, 6);
  }
}

/// A blocking client socket with a receive timeout (bounded waits).
int rawConnect(int port)
{
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  timeval tv{ 2, 0 };
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  return fd;
}

std::string rawReply(int fd)
{
  std::string r;
  char c;
  while (r.size() < 4 || r.compare(r.size() - 4, 4, "\r\n\r\n") != 0)
  {
    if (::recv(fd, &c, 1, 0) != 1)
    {
      ADD_FAILURE() << "no reply; got '" << r << "'";
      return r;
    }
    r += c;
  }
  return r.substr(0, r.size() - 4);
}

std::string rawAsk(int fd, const std::string& command)
{
  const std::string m = command + "\r\n\r\n";
  EXPECT_EQ(::send(fd, m.data(), m.size(), MSG_NOSIGNAL), static_cast<ssize_t>(m.size()));
  return rawReply(fd);
}

std::vector<unsigned char> rawBytes(int fd, std::size_t n)
{
  std::vector<unsigned char> b(n);
  std::size_t got = 0;
  while (got < n)
  {
    const ssize_t k = ::recv(fd, b.data() + got, n - got, 0);
    if (k <= 0)
    {
      ADD_FAILURE() << "stream ended after " << got << " bytes";
      break;
    }
    got += static_cast<std::size_t>(k);
  }
  return b;
}

/// IEEE-754 binary32 from 4 bytes, written out from the standard's layout
/// (sign, 8-bit exponent, 23-bit fraction) so it depends on no host order.
double ieee32(const unsigned char* b, bool bigEndian)
{
  std::uint32_t u = 0;
  for (int i = 0; i < 4; ++i)
  {
    u |= std::uint32_t(b[bigEndian ? i : 3 - i]) << (8 * (3 - i));
  }
  const int sign = (u >> 31) ? -1 : 1;
  const int exponent = static_cast<int>((u >> 23) & 0xFF);
  const double fraction = static_cast<double>(u & 0x7FFFFF) / 8388608.0;
  if (exponent == 0)
  {
    return sign * std::ldexp(fraction, -126);
  }
  return sign * std::ldexp(1.0 + fraction, exponent - 127);
}

// The emulator itself, byte by byte, against the protocol facts (so the
// driver tests do not rest on an emulator sharing a driver's mistake).
TEST(Trigno, EmulatorSpeaksTheProtocol)
{
  for (const bool big : { false, true })
  {
    auto cfg = config({ 2, 9 }, 250.0);
    TrignoEmulator emu(cfg);
    const int cmd = rawConnect(emu.commandPort());
    EXPECT_EQ(rawReply(cmd).rfind("Delsys Trigno System Digital Protocol Version ", 0), 0u);
    EXPECT_EQ(rawAsk(cmd, "SENSOR 2 PAIRED?"), "YES");
    EXPECT_EQ(rawAsk(cmd, "SENSOR 4 PAIRED?"), "NO");
    EXPECT_EQ(rawAsk(cmd, "SENSOR 9 TYPE?"), "D");
    EXPECT_EQ(rawAsk(cmd, "FRAME INTERVAL?"), "0.0080000000000000002"); // 2 / 250 Hz, %.17g
    EXPECT_EQ(rawAsk(cmd, "MAX SAMPLES AUX?"), "2");
    EXPECT_EQ(rawAsk(cmd, "HELLO"), "INVALID COMMAND");
    EXPECT_EQ(rawAsk(cmd, big ? "ENDIAN BIG" : "ENDIAN LITTLE"), "OK");
    EXPECT_EQ(rawAsk(cmd, "ENDIANNESS?"), big ? "BIG" : "LITTLE");
    const int aux = rawConnect(emu.auxPort());
    EXPECT_EQ(rawAsk(cmd, "START"), "OK");
    const auto bytes = rawBytes(aux, 3 * 192); // 3 frames of 16 sensors x 3 float32
    for (std::size_t k = 0; k < 3; ++k)
    {
      for (int slot = 1; slot <= 16; ++slot)
      {
        const bool paired = slot == 2 || slot == 9;
        const auto v = testValue(k, slot);
        for (int j = 0; j < 3; ++j)
        {
          const double got = ieee32(&bytes[192 * k + 12 * static_cast<std::size_t>(slot - 1) +
                                      4 * static_cast<std::size_t>(j)],
            big);
          EXPECT_EQ(got, paired ? static_cast<double>(v[static_cast<std::size_t>(j)]) : 0.0)
            << "frame " << k << " slot " << slot << " axis " << j << (big ? " big" : " little");
        }
      }
    }
    EXPECT_EQ(rawAsk(cmd, "STOP"), "OK");
    EXPECT_EQ(rawAsk(cmd, "QUIT"), "BYE");
    ::close(aux);
    ::close(cmd);
  }
}

/// A TCP server that answers its first connection with `greeting` (or stays
/// silent when empty) and keeps it open until destroyed.
class FakeServer
{
public:
  explicit FakeServer(std::string greeting)
  {
    Fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof(a);
    EXPECT_EQ(::bind(Fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    EXPECT_EQ(::listen(Fd, 4), 0);
    ::getsockname(Fd, reinterpret_cast<sockaddr*>(&a), &len);
    Port = ntohs(a.sin_port);
    Thread = std::thread(
      [this, greeting]
      {
        Client = ::accept(Fd, nullptr, nullptr);
        if (Client >= 0 && !greeting.empty())
        {
          (void)!::send(Client, greeting.data(), greeting.size(), MSG_NOSIGNAL);
        }
      });
  }
  ~FakeServer()
  {
    ::shutdown(Fd, SHUT_RDWR); // unblocks accept() if nobody came
    Thread.join();
    if (Client >= 0)
      ::close(Client);
    ::close(Fd);
  }
  int Port = 0;

private:
  int Fd = -1, Client = -1;
  std::thread Thread;
};

TEST(Trigno, WrongOrMissingGreeting)
{
  {
    FakeServer server("HTTP/1.1 400 Bad Request\r\n\r\n");
    TrignoOptions o;
    o.commandPort = server.Port;
    o.replyTimeout = 0.5;
    TrignoDriver driver(o);
    RecordingSink sink;
    const std::string e = errorOf(driver, sink);
    EXPECT_NE(e.find("unexpected greeting 'HTTP/1.1 400 Bad Request'"), std::string::npos) << e;
  }
  {
    FakeServer server(""); // accepts, then says nothing: a stalled server
    TrignoOptions o;
    o.commandPort = server.Port;
    o.replyTimeout = 0.3;
    TrignoDriver driver(o);
    RecordingSink sink;
    const std::string e = errorOf(driver, sink);
    EXPECT_NE(e.find("no answer to the connection (greeting) within 0.30 s"), std::string::npos)
      << e;
    EXPECT_NE(e.find("127.0.0.1:" + std::to_string(server.Port)), std::string::npos) << e;
  }
}

TEST(Trigno, ImplausibleValuesAreSkippedAndCounted)
{
  auto cfg = config({ 1, 2 });
  cfg.generator = [](std::uint64_t k, int sensor)
  {
    auto v = testValue(k, sensor);
    if (sensor == 2 && k == 10)
      v[1] = std::numeric_limits<float>::quiet_NaN();
    if (sensor == 2 && k == 20)
      v[2] = 1000.0f; // beyond any Trigno range
    if (sensor == 1 && k == 25)
      v[0] = -std::numeric_limits<float>::infinity();
    return v;
  };
  TrignoEmulator emu(cfg);
  TrignoDriver driver(fastOptions(emu));
  RecordingSink sink;
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor(
    [&]
    {
      return sink.countOf(0) >= 60 && sink.countOf(1) >= 60 &&
        sink.eventsOf(Event::Kind::PacketError) >= 1;
    }));
  driver.stop();
  EXPECT_EQ(driver.stats().packetErrors, 3u);
  EXPECT_GE(countKind(sink.events(), Event::Kind::PacketError), 1u);
  auto counters = [&](int d)
  {
    std::vector<std::uint32_t> c;
    for (const auto& s : sink.samplesOf(d))
      c.push_back(s.counter);
    return c;
  };
  const auto c0 = counters(0), c1 = counters(1);
  EXPECT_EQ(std::count(c0.begin(), c0.end(), 25u), 0);
  EXPECT_EQ(std::count(c1.begin(), c1.end(), 10u), 0);
  EXPECT_EQ(std::count(c1.begin(), c1.end(), 20u), 0);
  EXPECT_EQ(std::count(c1.begin(), c1.end(), 11u), 1); // the neighbours are kept
  EXPECT_EQ(c0[25], 26u); // missing frame 25 leaves a counter gap for that device only
  EXPECT_EQ(c1[25], 27u);
  for (const auto& s : sink.samplesOf(1))
    expectValues(s, s.counter, 2);
}

TEST(Trigno, EmgPortIsDrained)
{
  TrignoEmulator emu(config({ 4 }));
  TrignoOptions o = fastOptions(emu);
  o.emgPort = emu.emgPort();
  TrignoDriver driver(o);
  RecordingSink sink;
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countOf(0) >= 100; }));
  driver.stop();
  const auto s = sink.samplesOf(0);
  for (std::size_t i = 0; i < s.size(); ++i)
  {
    ASSERT_EQ(s[i].counter, i);
    expectValues(s[i], i, 4);
  }
  EXPECT_EQ(driver.stats().deviceLosses, 0u);
}

TEST(Trigno, StopIsPromptIdempotentAndRestartable)
{
  TrignoEmulator emu(config({ 1 }));
  TrignoDriver driver(fastOptions(emu));
  RecordingSink sink;
  driver.start(sink);
  EXPECT_THROW(driver.start(sink), DriverError); // already streaming
  ASSERT_TRUE(sink.waitFor([&] { return sink.countOf(0) >= 20; }));
  driver.stop();
  EXPECT_FALSE(driver.running());
  const std::size_t n = sink.sampleCount();
  driver.stop();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(sink.sampleCount(), n); // the worker is joined: nothing arrives after stop()
  EXPECT_EQ(driver.stats().samples, n);
  EXPECT_TRUE(contains(emu.commands(), "STOP"));
  EXPECT_TRUE(contains(emu.commands(), "QUIT"));

  // A second session on the same driver: new counters from 0.
  RecordingSink second;
  driver.start(second);
  ASSERT_TRUE(second.waitFor([&] { return second.countOf(0) >= 10; }));
  driver.stop();
  EXPECT_EQ(second.samplesOf(0).front().counter, 0u);
  EXPECT_EQ(driver.stats().samples, second.sampleCount());
}

TEST(Trigno, StopWhileStalledOrReconnecting)
{
  {
    TrignoEmulator emu(config({ 1 }));
    emu.stallAfterFrames(5, 60.0); // would stall for a minute
    TrignoOptions o = fastOptions(emu);
    o.stallTimeout = 0.2;
    TrignoDriver driver(o);
    RecordingSink sink;
    driver.start(sink);
    ASSERT_TRUE(sink.waitFor([&] { return sink.eventsOf(Event::Kind::Timeout) >= 1; }));
    driver.stop(); // returns although the server is silent
    EXPECT_FALSE(driver.running());
    EXPECT_EQ(sink.samplesOf(0).size(), 6u);
  }
  {
    TrignoEmulator emu(config({ 1 }));
    TrignoDriver driver(fastOptions(emu));
    RecordingSink sink;
    driver.start(sink);
    ASSERT_TRUE(sink.waitFor([&] { return sink.countOf(0) >= 5; }));
    emu.refuseConnections();                    // new connections refused; the open ones go on
    emu.dropAfterFrames(emu.framesSent() + 40); // then the station goes away
    ASSERT_TRUE(sink.waitFor([&] { return sink.eventsOf(Event::Kind::DeviceLost) >= 1; }));
    // Reconnection attempts fail (reported once as Info) until stop().
    ASSERT_TRUE(sink.waitFor([&] { return sink.eventsOf(Event::Kind::Info) >= 1; }));
    driver.stop();
    EXPECT_FALSE(driver.running());
    EXPECT_EQ(driver.reconnections(), 0u);
    const auto events = sink.events();
    const auto info = std::find_if(
      events.begin(), events.end(), [](const Event& e) { return e.kind == Event::Kind::Info; });
    ASSERT_NE(info, events.end());
    EXPECT_NE(info->message.find("refused"), std::string::npos) << info->message;
  }
  {
    // The destructor stops a running driver.
    TrignoEmulator emu(config({ 1 }));
    RecordingSink sink;
    {
      TrignoDriver driver(fastOptions(emu));
      driver.start(sink);
      ASSERT_TRUE(sink.waitFor([&] { return sink.countOf(0) >= 5; }));
    }
    const std::size_t n = sink.sampleCount();
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    EXPECT_EQ(sink.sampleCount(), n);
    EXPECT_TRUE(contains(emu.commands(), "STOP"));
  }
}

} // namespace

/// The IM auxiliary port end to end: the emulator streams IM frames (its documented
/// default IM generator), the driver in the IMU layout gives every sample its
/// acceleration, rate of turn and field, equal to the generator's values.
TEST(Trigno, IMLayoutStreamsAccelerationRateOfTurnAndField)
{
  auto cfg = config({ 1, 6 });
  cfg.layout = imu::live::TrignoAuxLayout::IMU;
  TrignoEmulator emu(cfg);
  TrignoOptions o = fastOptions(emu);
  EXPECT_EQ(o.layout, imu::live::TrignoAuxLayout::IMU);
  TrignoDriver driver(o);
  RecordingSink sink;
  driver.start(sink);
  ASSERT_TRUE(sink.waitFor([&] { return sink.countOf(0) >= 60 && sink.countOf(1) >= 60; }));
  driver.stop();
  const int slots[2] = { 1, 6 };
  for (int d = 0; d < 2; ++d)
  {
    const auto samples = sink.samplesOf(d);
    for (std::size_t i = 0; i < samples.size(); ++i)
    {
      const Sample& s = samples[i];
      ASSERT_TRUE(s.hasAcc && s.hasGyr && s.hasMag);
      // the documented default: acc as the legacy generator, gyro (slot / 4, -(k mod 64) / 8, 1)
      // deg/s, mag (20, slot, -40) uT
      const double k = static_cast<double>(s.counter % 64);
      EXPECT_DOUBLE_EQ(s.acc[2], -1.0 * kG);
      EXPECT_DOUBLE_EQ(s.gyr[0], slots[d] / 4.0 * M_PI / 180.0);
      EXPECT_DOUBLE_EQ(s.gyr[1], -k / 8.0 * M_PI / 180.0);
      EXPECT_DOUBLE_EQ(s.gyr[2], M_PI / 180.0);
      EXPECT_DOUBLE_EQ(s.mag[0], 20.0);
      EXPECT_DOUBLE_EQ(s.mag[1], slots[d]);
      EXPECT_DOUBLE_EQ(s.mag[2], -40.0);
    }
  }
  EXPECT_EQ(driver.stats().packetErrors, 0u);
  // 0 as the port: the layout's SDK default
  TrignoOptions defaults;
  defaults.layout = imu::live::TrignoAuxLayout::IMU;
  defaults.auxPort = 0;
  EXPECT_EQ(TrignoDriver(defaults).options().auxPort, 50044);
}
