// SPDX-License-Identifier: BSD-3-Clause
// The live session (imu/live/LiveSession.h): queue -> Assembler -> rolling window
// and the incremental Motion-BIDS recording. A hand-driven driver makes most
// tests deterministic (the test thread plays the device thread); the
// simulated driver checks the whole path, and a forked child killed with
// SIGKILL checks that a recording survives a crash. Expected values come
// from the simulation (float32 of it, as the XBus link carries them) or
// from the samples the test itself sent, never from the session.
#include "imu/live/LiveDrivers.h"
#include "imu/live/LiveSession.h"
#include "imu/io/MotionBIDS.h"
#include "imu/base/LiveWindow.h"
#include "imu/live/trigno/Trigno.h"

#include "TrignoEmulator.h"
#include "imu/live/xbus/XBusCapture.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

namespace
{
using namespace imu;
using namespace imu::live;
namespace fs = std::filesystem;

/// A driver the test thread drives by hand: push() is the device thread.
class ManualDriver : public Driver
{
public:
  ManualDriver(int devices, double rate, bool named = true)
    : Rate(rate)
  {
    for (int d = 0; d < devices; ++d)
    {
      DeviceInfo i;
      i.id = "dev" + std::to_string(d);
      i.point = named ? "p" + std::to_string(d) : std::string();
      i.product = "manual";
      this->Devs.push_back(i);
    }
  }
  std::string name() const override { return "Manual"; }
  void start(Sink& sink) override
  {
    this->TheSink = &sink;
    this->Running = true;
  }
  void stop() override { this->Running = false; }
  bool running() const override { return this->Running; }
  std::vector<DeviceInfo> devices() const override { return this->Devs; }
  double rate() const override { return this->Rate; }
  DriverStats stats() const override
  {
    DriverStats s;
    s.samples = this->Sent;
    return s;
  }
  /// Sample k of device d: counter k, acc = (d, k, 1), gyr = (k/10, 0, -d), no mag.
  void push(int d, std::uint32_t k, double hostTime)
  {
    Sample s;
    s.device = d;
    s.hostTime = hostTime;
    s.hasCounter = true;
    s.counter = k % 65536;
    s.hasAcc = s.hasGyr = true;
    s.acc = { { static_cast<double>(d), static_cast<double>(k), 1.0 } };
    s.gyr = { { k / 10.0, 0.0, -static_cast<double>(d) } };
    this->TheSink->onSample(s);
    ++this->Sent;
  }
  void event(Event::Kind kind, int device, const std::string& message)
  {
    Event e;
    e.kind = kind;
    e.device = device;
    e.message = message;
    this->TheSink->onEvent(e);
  }
  Sink* TheSink = nullptr;

private:
  std::vector<DeviceInfo> Devs;
  double Rate;
  bool Running = false;
  std::uint64_t Sent = 0;
};

std::string tempDir(const std::string& name)
{
  const auto dir =
    fs::temp_directory_path() / ("imu_session_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

const double T0 = 1000.0; // host time of the first sample in the manual tests

TEST(LiveSession, WindowIsTheContractTableAndMovesForward)
{
  SessionOptions o;
  o.windowLength = 0.5; // 50 rows at 100 Hz
  LiveSession session(o);
  auto owned = std::make_unique<ManualDriver>(2, 100.0);
  ManualDriver* drv = owned.get();
  session.start(std::move(owned));
  EXPECT_TRUE(session.streaming());
  EXPECT_FALSE(session.poll()); // nothing yet
  std::int64_t lastFirst = -1;
  for (std::uint32_t k = 0; k < 180; ++k)
  {
    drv->push(0, k, T0 + k / 100.0);
    drv->push(1, k, T0 + k / 100.0 + 1e-4);
    if (k % 30 == 29)
    {
      EXPECT_TRUE(session.poll());
      SignalTable w;
      session.window(w);
      const std::int64_t first = std::stoll(w.metadata.at("LiveFirstSample"));
      const std::int64_t total = std::stoll(w.metadata.at("LiveSessionSamples"));
      EXPECT_GE(first, lastFirst); // only ever forward
      lastFirst = first;
      EXPECT_EQ(static_cast<std::int64_t>(w.rows()), total - first);
      EXPECT_LE(w.rows(), 50u);
      // Rows are complete up to at most one row behind the newest sample.
      EXPECT_GE(total, static_cast<std::int64_t>(k));
      EXPECT_LE(total, static_cast<std::int64_t>(k) + 1);
    }
  }
  SignalTable w;
  session.window(w);
  EXPECT_EQ(w.metadata.at("LiveStream"), "1");
  EXPECT_FALSE(w.metadata.at("LiveSessionId").empty());
  EXPECT_DOUBLE_EQ(w.samplingFrequency, 100.0);
  ASSERT_EQ(w.rows(), 50u);
  const std::int64_t first = std::stoll(w.metadata.at("LiveFirstSample"));
  EXPECT_GT(first, 100);
  // Contract: ACCEL/GYRO/MAGN per device (no ORNT: none was sent).
  ASSERT_TRUE(w.find("p0_ACCEL") && w.find("p1_GYRO") && w.find("p1_MAGN"));
  EXPECT_FALSE(w.find("p0_ORNT"));
  EXPECT_EQ(w.find("p0_ACCEL")->unit, "m/s^2");
  for (std::size_t r = 0; r < w.rows(); ++r)
  {
    const double k = static_cast<double>(first) + static_cast<double>(r);
    EXPECT_DOUBLE_EQ(w.time[r], k / 100.0);
    EXPECT_EQ(w.find("p1_ACCEL")->at(r, 0), 1.0);
    EXPECT_EQ(w.find("p1_ACCEL")->at(r, 1), k);
    EXPECT_EQ(w.find("p0_GYRO")->at(r, 0), k / 10.0);
    EXPECT_TRUE(std::isnan(w.find("p0_MAGN")->at(r, 2)));
  }
  EXPECT_EQ(w.missingPerChannel.at("p0_MAGN_x"), 50);
  EXPECT_EQ(w.missingPerChannel.count("p0_ACCEL_x"), 0u);
  EXPECT_EQ(w.metadata.at("LiveSamplesReceived"), "360");
  EXPECT_EQ(w.metadata.at("LiveDevices"), "dev0=p0;dev1=p1");
  // Stop completes the last row; the window stays readable.
  session.stop();
  EXPECT_FALSE(session.streaming());
  EXPECT_EQ(session.sessionSamples(), 180);
  session.window(w);
  EXPECT_EQ(w.metadata.at("LiveSessionSamples"), "180");
  EXPECT_EQ(w.find("p0_ACCEL")->at(w.rows() - 1, 1), 179.0);
}

TEST(LiveSession, CounterGapsAreMissingNotInventedAndLatencyIsKept)
{
  SessionOptions o;
  o.windowLength = 2.0;
  LiveSession session(o);
  auto owned = std::make_unique<ManualDriver>(2, 100.0);
  ManualDriver* drv = owned.get();
  session.start(std::move(owned));
  for (std::uint32_t k = 0; k < 60; ++k)
  {
    if (k < 20 || k > 24) // device 1 loses counters 20..24
    {
      drv->push(1, k, T0 + k / 100.0 + 2e-4);
    }
    drv->push(0, k, T0 + k / 100.0);
  }
  session.poll();
  session.stop();
  SignalTable w;
  session.window(w);
  ASSERT_EQ(w.rows(), 60u);
  EXPECT_EQ(w.metadata.at("LiveFirstSample"), "0");
  const Signal* a1 = w.find("p1_ACCEL");
  for (std::size_t r = 0; r < 60; ++r)
  {
    const bool gap = r >= 20 && r <= 24;
    EXPECT_EQ(std::isnan(a1->at(r, 1)), gap) << r;
    if (!gap)
    {
      EXPECT_EQ(a1->at(r, 1), static_cast<double>(r));
    }
    EXPECT_EQ(w.find("p0_ACCEL")->at(r, 1), static_cast<double>(r));
  }
  EXPECT_EQ(w.missingPerChannel.at("p1_ACCEL_y"), 5);
  EXPECT_EQ(session.stats().gapSamples, 5u);
  // Latency instrumentation: a completed row's arrival is a host time the
  // test sent (of its own row or a later one), and it entered the window after.
  double arrival = 0, inWindow = 0;
  ASSERT_TRUE(session.rowTimes(10, arrival, inWindow));
  EXPECT_GE(arrival, T0 + 0.10);
  EXPECT_LE(arrival, T0 + 0.6);
  EXPECT_FALSE(session.rowTimes(60, arrival, inWindow));
}

TEST(LiveSession, EventsReachTheWindowAndALostDeviceDoesNotHoldRowsBack)
{
  SessionOptions o;
  o.windowLength = 1.0;
  o.maxLag = 10.0; // rows wait for every device that is not lost
  LiveSession session(o);
  auto owned = std::make_unique<ManualDriver>(2, 50.0);
  ManualDriver* drv = owned.get();
  session.start(std::move(owned));
  for (std::uint32_t k = 0; k < 10; ++k)
  {
    drv->push(0, k, T0 + k / 50.0);
    drv->push(1, k, T0 + k / 50.0);
  }
  drv->event(Event::Kind::DeviceLost, 1, "dev1 unplugged");
  for (std::uint32_t k = 10; k < 40; ++k)
  {
    drv->push(0, k, T0 + k / 50.0);
  }
  session.poll();
  std::vector<Event> events;
  SignalTable w;
  session.window(w, &events);
  // Device 1 is lost: the rows after it left complete without it.
  EXPECT_GE(session.sessionSamples(), 39);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, Event::Kind::DeviceLost);
  EXPECT_EQ(events[0].device, 1);
  EXPECT_NE(w.metadata.at("LiveEvents").find("dev1 unplugged"), std::string::npos);
  EXPECT_TRUE(std::isnan(w.find("p1_ACCEL")->at(30, 0)));
  // Rejoins: its samples fill the rows again.
  drv->event(Event::Kind::DeviceRejoined, 1, "dev1 back");
  for (std::uint32_t k = 40; k < 60; ++k)
  {
    drv->push(0, k, T0 + k / 50.0);
    drv->push(1, k, T0 + k / 50.0);
  }
  session.poll();
  session.window(w, &events);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, Event::Kind::DeviceRejoined);
  session.window(w, &events);
  EXPECT_TRUE(events.empty()); // events are delivered once
  EXPECT_EQ(w.metadata.at("LiveEvents"), "");
  session.stop();
  session.window(w);
  const std::int64_t first = std::stoll(w.metadata.at("LiveFirstSample"));
  EXPECT_EQ(w.find("p1_ACCEL")->at(static_cast<std::size_t>(50 - first), 1), 50.0);
}

TEST(LiveSession, FullQueueDropsAndCountsWithoutBlocking)
{
  SessionOptions o;
  o.queueCapacity = 100;
  LiveSession session(o);
  auto owned = std::make_unique<ManualDriver>(1, 100.0);
  ManualDriver* drv = owned.get();
  session.start(std::move(owned));
  for (std::uint32_t k = 0; k < 250; ++k)
  {
    drv->push(0, k, T0 + k / 100.0);
  }
  SessionStats st = session.stats();
  EXPECT_EQ(st.samplesReceived, 100u);
  EXPECT_EQ(st.samplesDropped, 150u);
  session.poll();
  // Said, not only counted: one SamplesLost event with the count.
  const auto events = session.takeEvents();
  ASSERT_EQ(std::count_if(events.begin(), events.end(),
              [](const Event& e) { return e.kind == Event::Kind::SamplesLost; }),
    1);
  const auto lost = std::find_if(events.begin(), events.end(),
    [](const Event& e) { return e.kind == Event::Kind::SamplesLost; });
  EXPECT_NE(lost->message.find("150 samples dropped"), std::string::npos) << lost->message;
  session.poll();
  EXPECT_TRUE(session.takeEvents().empty()) << "no new loss, no new event";
  for (std::uint32_t k = 250; k < 260; ++k)
  {
    drv->push(0, k, T0 + k / 100.0);
  }
  session.stop();
  st = session.stats();
  EXPECT_EQ(st.samplesReceived, 110u);
  // The dropped samples are a gap in the window, not invented values.
  SignalTable w;
  session.window(w);
  EXPECT_EQ(w.metadata.at("LiveSamplesDropped"), "150");
  EXPECT_EQ(session.sessionSamples(), 260);
  EXPECT_TRUE(std::isnan(w.find("p0_ACCEL")->at(150, 0)));
  EXPECT_EQ(w.find("p0_ACCEL")->at(255, 1), 255.0);
}

TEST(LiveSession, WithoutASessionTheWindowIsTheIdleTable)
{
  auto expectIdle = [](LiveSession& session, const char* when)
  {
    SignalTable w;
    w.time = { 1.0, 2.0 }; // stale content must not survive
    session.window(w);
    EXPECT_TRUE(w.time.empty()) << when;
    EXPECT_TRUE(w.signals.empty()) << when;
    EXPECT_EQ(w.metadata.at("LiveStream"), "1") << when;
    EXPECT_EQ(w.metadata.at("LiveStreaming"), "0") << when;
    EXPECT_EQ(w.metadata.count("LiveSessionId"), 0u) << when;
    EXPECT_TRUE(stream::isIdleLiveTable(w.metadata.at("LiveStream"), "", w.time.size())) << when;
    EXPECT_TRUE(session.sessionId().empty()) << when;
    EXPECT_EQ(session.sessionSamples(), 0) << when;
    EXPECT_TRUE(session.devices().empty()) << when;
  };
  LiveSession session;
  expectIdle(session, "before any start");
  // Starts that fail once the devices are known: the window and the devices
  // of the failed start are gone (window() read buffers never allocated).
  SessionOptions o;
  o.windowLength = 3600.0;
  session.setOptions(o);
  EXPECT_THROW(
    session.start(std::make_unique<ManualDriver>(16, 2000.0)), DriverError); // would not fit
  expectIdle(session, "after a window too large");
  o.windowLength = 1.0;
  o.mapping = "dev0=pelvis;dev1=pelvis";
  session.setOptions(o);
  EXPECT_THROW(
    session.start(std::make_unique<ManualDriver>(3, 60.0)), DriverError); // two on one point
  expectIdle(session, "after two devices on one point");
  EXPECT_THROW(session.start(std::make_unique<ManualDriver>(2, 0.0)), DriverError); // no rate
  expectIdle(session, "after a driver without a rate");
  // A good start after the failures streams normally; its window stays after stop().
  o.mapping.clear();
  session.setOptions(o);
  auto driver = std::make_unique<ManualDriver>(2, 100.0);
  ManualDriver* d = driver.get();
  session.start(std::move(driver));
  for (std::uint32_t k = 0; k < 10; ++k)
  {
    d->push(0, k, T0 + k * 0.01);
    d->push(1, k, T0 + k * 0.01);
  }
  session.poll();
  session.stop();
  SignalTable w;
  session.window(w);
  EXPECT_EQ(w.time.size(), 10u);
  EXPECT_FALSE(w.metadata.at("LiveSessionId").empty());
  EXPECT_FALSE(stream::isIdleLiveTable("1", w.metadata.at("LiveSessionId"), w.time.size()));
}

TEST(LiveSession, MappingNamesThePointsAndBadMappingsAreRefused)
{
  const auto m = LiveSession::parseMapping(" dev0 = pelvis ;dev2=hand_left,\n dev1=sternum\n");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.at("dev0"), "pelvis");
  EXPECT_EQ(m.at("dev2"), "hand_left");
  EXPECT_THROW(LiveSession::parseMapping("dev0"), DriverError);
  EXPECT_THROW(LiveSession::parseMapping("dev0=a;dev0=b"), DriverError);
  EXPECT_THROW(LiveSession::parseMapping("dev0=bad name"), DriverError);
  EXPECT_THROW(LiveSession::parseMapping("=x"), DriverError);

  // Unnamed devices: mapping first, else the thesis's points by order.
  SessionOptions o;
  o.mapping = "dev1=hand_left";
  LiveSession session(o);
  session.start(std::make_unique<ManualDriver>(3, 60.0, false));
  const auto devs = session.devices();
  ASSERT_EQ(devs.size(), 3u);
  EXPECT_EQ(devs[0].point, "pelvis");
  EXPECT_EQ(devs[1].point, "hand_left");
  EXPECT_EQ(devs[2].point, "shoulder_left");
  session.stop();
  // Two devices on one point: refused before streaming.
  o.mapping = "dev1=pelvis";
  session.setOptions(o);
  EXPECT_THROW(session.start(std::make_unique<ManualDriver>(3, 60.0, false)), DriverError);
  EXPECT_FALSE(session.streaming());
  // Recording labels are checked before anything streams.
  o.mapping.clear();
  o.recordingDirectory = tempDir("labels");
  o.subject = "0-1";
  session.setOptions(o);
  EXPECT_THROW(session.start(std::make_unique<ManualDriver>(1, 60.0)), DriverError);
  o.subject = "01";
  o.run = "x";
  session.setOptions(o);
  EXPECT_THROW(session.start(std::make_unique<ManualDriver>(1, 60.0)), DriverError);
  fs::remove_all(o.recordingDirectory);
}

SimulatedOptions simOptions(double rate, double speed, bool loop)
{
  SimulatedOptions o;
  o.simulation.task = sim::Task::ShoulderAbduction;
  o.simulation.repetitions = 1;
  o.simulation.samplingRate = rate;
  o.simulation.seed = 3;
  o.speed = speed;
  o.loop = loop;
  return o;
}

double asFloat(double v)
{
  return static_cast<double>(static_cast<float>(v));
}

/// Counts cells of `t` (rows from session index `first`) that differ from
/// the float32 of the simulation's row (first + r) % rows.
std::size_t mismatches(
  const SignalTable& t, std::int64_t first, const sim::Result& trial, bool quat)
{
  std::size_t bad = 0;
  const std::size_t rows = trial.imu.rows();
  for (const auto& s : trial.imu.signals)
  {
    const Signal* got = t.find(s.name());
    if (!got)
    {
      return std::numeric_limits<std::size_t>::max();
    }
    for (std::size_t r = 0; r < t.rows(); ++r)
    {
      const std::size_t k = static_cast<std::size_t>(first + static_cast<std::int64_t>(r)) % rows;
      for (int c = 0; c < 3; ++c)
      {
        bad += got->at(r, c) != asFloat(s.at(k, c));
      }
    }
  }
  if (quat)
  {
    for (const auto& s : trial.orientation.signals)
    {
      const Signal* got = t.find(s.name());
      if (!got)
      {
        return std::numeric_limits<std::size_t>::max();
      }
      for (std::size_t r = 0; r < t.rows(); ++r)
      {
        const std::size_t k = static_cast<std::size_t>(first + static_cast<std::int64_t>(r)) % rows;
        // The XBus decoder keeps the scalar part >= 0 (the same rotation).
        const double sign = static_cast<float>(s.at(k, 0)) < 0.0f ? -1.0 : 1.0;
        for (int c = 0; c < 4; ++c)
        {
          bad += got->at(r, c) != asFloat(sign * s.at(k, c));
        }
      }
    }
  }
  return bad;
}

TEST(LiveSession, SimulatedStationEndToEndWithRecording)
{
  const std::string dir = tempDir("record");
  SessionOptions o;
  o.windowLength = 3.0;
  o.recordingDirectory = dir;
  o.task = "abduction";
  o.session = "lab";
  LiveSession session(o);
  SimulatedOptions so = simOptions(60.0, 30.0, false);
  auto trial = std::make_shared<const sim::Result>(sim::simulate(so.simulation));
  const std::int64_t rows = static_cast<std::int64_t>(trial->imu.rows());
  session.start(std::make_unique<SimulatedDriver>(trial, so));
  const std::string id = session.sessionId();
  std::int64_t lastFirst = 0;
  std::size_t polls = 0, windows = 0;
  for (int i = 0; i < 2000 && (session.driverRunning() || session.sessionSamples() < rows); ++i)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ++polls;
    if (session.poll())
    {
      ++windows;
      SignalTable w;
      session.window(w);
      const std::int64_t first = std::stoll(w.metadata.at("LiveFirstSample"));
      ASSERT_GE(first, lastFirst);
      lastFirst = first;
      ASSERT_LE(w.rows(), 180u);
      ASSERT_EQ(mismatches(w, first, *trial, true), 0u) << "at first sample " << first;
    }
  }
  EXPECT_GT(windows, 3u);
  session.stop();
  EXPECT_EQ(session.sessionSamples(), rows);
  const SessionStats st = session.stats();
  EXPECT_EQ(st.samplesDropped, 0u);
  EXPECT_EQ(st.samplesReceived, static_cast<std::uint64_t>(rows) * 16);
  EXPECT_EQ(st.missingCells, 0u);
  EXPECT_EQ(st.driver.packetErrors, 0u);
  EXPECT_EQ(st.rowsRecorded, static_cast<std::uint64_t>(rows));

  // The recording: the reader's view equals the simulation.
  const std::string path = session.motionPath();
  EXPECT_EQ(fs::path(path).filename().string(),
    "sub-01_ses-lab_task-abduction_tracksys-imu_run-1_motion.tsv");
  const SignalTable rec = bids::read(path);
  ASSERT_EQ(static_cast<std::int64_t>(rec.rows()), rows);
  EXPECT_EQ(mismatches(rec, 0, *trial, true), 0u);
  for (std::int64_t r = 0; r < rows; r += 97)
  {
    EXPECT_EQ(rec.time[static_cast<std::size_t>(r)], static_cast<double>(r) / 60.0);
  }
  EXPECT_DOUBLE_EQ(rec.samplingFrequency, 60.0);
  // The finished sidecar has the duration; scans and participants list it.
  std::ifstream js(path.substr(0, path.size() - 4) + ".json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_DOUBLE_EQ(j.at("RecordingDuration").get<double>(), static_cast<double>(rows) / 60.0);
  EXPECT_EQ(j.at("TaskName").get<std::string>(), "abduction");
  // the live session's own fields: not BIDS keys, in the project's file beside it
  EXPECT_FALSE(j.contains("LiveSessionId"));
  std::ifstream xs(imu::bids::projectMetadataPath(path));
  const auto x = nlohmann::json::parse(xs);
  EXPECT_EQ(x.at("LiveSessionId").get<std::string>(), id);
  EXPECT_EQ(x.at("LiveSessionSamples").get<std::int64_t>(), rows);
  EXPECT_EQ(x.at("LiveRowsRecorded").get<std::int64_t>(), rows);
  EXPECT_EQ(x.at("LiveSamplesDropped").get<std::int64_t>(), 0);
  std::ifstream bi(dir + "/.bidsignore");
  std::stringstream bs;
  bs << bi.rdbuf();
  EXPECT_NE(bs.str().find("*_imumocap.json"), std::string::npos) << bs.str();
  std::ifstream scans(dir + "/sub-01/ses-lab/sub-01_ses-lab_scans.tsv");
  std::stringstream ss;
  ss << scans.rdbuf();
  EXPECT_NE(ss.str().find("motion/" + fs::path(path).filename().string() + "\t"), std::string::npos)
    << ss.str();
  EXPECT_TRUE(fs::exists(dir + "/dataset_description.json"));
  EXPECT_TRUE(fs::exists(dir + "/participants.tsv"));

  // A second session: a new id, the next run, the window starts again.
  session.start(std::make_unique<SimulatedDriver>(trial, so));
  EXPECT_NE(session.sessionId(), id);
  EXPECT_EQ(session.sessionSamples(), 0);
  session.stop();
  EXPECT_NE(session.motionPath().find("_run-2_"), std::string::npos);
  fs::remove_all(dir);
}

TEST(LiveSession, RecordingKilledMidwayIsReadable)
{
  const std::string dir = tempDir("kill");
  SimulatedOptions so = simOptions(100.0, 1.0, true);
  const sim::Result trial = sim::simulate(so.simulation);
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0)
  {
    // The child: stream and record in real time until killed.
    ::close(ready[0]);
    SessionOptions o;
    o.recordingDirectory = dir;
    o.flushInterval = 0.25;
    LiveSession session(o);
    try
    {
      session.start(
        std::make_unique<SimulatedDriver>(std::make_shared<const sim::Result>(trial), so));
    }
    catch (...)
    {
      ::_exit(3);
    }
    const char c = 'r';
    if (::write(ready[1], &c, 1) != 1)
    {
      ::_exit(4);
    }
    for (int i = 0; i < 30 * 50; ++i) // at most 30 s, at 50 Hz like the GUI
    {
      session.poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::_exit(5); // not reached: the parent kills us first
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::close(ready[0]);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  const std::string path = dir + "/sub-01/motion/sub-01_task-live_tracksys-imu_run-1_motion.tsv";
  ASSERT_TRUE(fs::exists(path));
  SignalTable rec;
  ASSERT_NO_THROW(rec = bids::read(path));
  EXPECT_GE(rec.rows(), 100u); // at least 1 s of the 1.5 s streamed
  EXPECT_LE(rec.rows(), 400u);
  EXPECT_EQ(mismatches(rec, 0, trial, true), 0u);
  for (std::size_t r = 0; r < rec.rows(); ++r)
  {
    ASSERT_EQ(rec.time[r], static_cast<double>(r) / 100.0);
  }
  // While streaming the sidecar has no (stale) RecordingDuration.
  std::ifstream js(path.substr(0, path.size() - 4) + ".json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_FALSE(j.contains("RecordingDuration"));
  EXPECT_DOUBLE_EQ(j.at("SamplingFrequency").get<double>(), 100.0);
  fs::remove_all(dir);
}

TEST(LiveSession, RawCaptureKeepsEveryDeviceByte)
{
  const std::string dir = tempDir("raw");
  SessionOptions o;
  o.recordingDirectory = dir;
  o.rawCapture = true;
  LiveSession session(o);
  SimulatedOptions so = simOptions(20.0, 200.0, false);
  auto trial = std::make_shared<const sim::Result>(sim::simulate(so.simulation));
  auto owned = std::make_unique<SimulatedDriver>(trial, so);
  SimulatedDriver* drv = owned.get();
  session.start(std::move(owned));
  for (int i = 0; i < 2000 && session.driverRunning(); ++i)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    session.poll();
  }
  const std::uint64_t bytes = drv->decoderStats().bytes;
  session.stop();
  EXPECT_EQ(session.stats().rawBytes, bytes);
  // The capture decodes, through the same parser and assembler, to the trial.
  const std::string cap = session.capturePath();
  ASSERT_FALSE(cap.empty());
  EXPECT_EQ(fs::path(cap).filename().string(), "sub-01_task-live_tracksys-imu_run-1_raw.xbuscap");
  xbus::CaptureReport report;
  const SignalTable t = xbus::readCapture(cap, report);
  EXPECT_EQ(report.errors(), 0u);
  EXPECT_FALSE(report.cutOff);
  ASSERT_EQ(report.devices.size(), 16u);
  EXPECT_EQ(report.devices[3].point, trial->imu.signals[9].point);
  EXPECT_DOUBLE_EQ(report.rate, 20.0);
  ASSERT_EQ(t.rows(), trial->imu.rows());
  EXPECT_EQ(mismatches(t, 0, *trial, true), 0u);
  fs::remove_all(dir);
}

TEST(LiveSession, TrignoStationThroughTheSessionWithoutHoles)
{
  // The Delsys driver against its loopback emulator (3 paired slots), mapped
  // onto points by the session: every row holds the frame after the previous
  // one, exactly as the emulator generated it (g x 9.80665).
  TrignoEmulator emulator;
  SessionOptions o;
  o.mapping = "trigno1=pelvis;trigno3=hand_left";
  o.maxLag = 1.0;
  LiveSession session(o);
  session.start(std::make_unique<TrignoDriver>(emulator.options()));
  const auto devs = session.devices();
  ASSERT_EQ(devs.size(), 3u);
  EXPECT_EQ(devs[0].point, "pelvis");
  EXPECT_EQ(devs[1].point, "sternum"); // unmapped: the thesis's points by order
  EXPECT_EQ(devs[2].point, "hand_left");
  for (int i = 0; i < 1500 && session.sessionSamples() < 300; ++i)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    session.poll();
  }
  session.stop();
  SignalTable w;
  session.window(w);
  ASSERT_GE(w.rows(), 300u);
  const double g = 9.80665;
  const int slot[3] = { 1, 2, 3 };
  for (int d = 0; d < 3; ++d)
  {
    const Signal* acc = w.find(devs[d].point + "_ACCEL");
    ASSERT_TRUE(acc);
    long long k0 = -1;
    std::size_t bad = 0, filled = 0;
    for (std::size_t r = 0; r < w.rows(); ++r)
    {
      if (std::isnan(acc->at(r, 0)))
      {
        continue; // only at the very end (rows stop() completed)
      }
      const long long k = std::llround(acc->at(r, 0) / g * 64.0);
      if (k0 < 0)
      {
        k0 = k - static_cast<long long>(r);
      }
      const auto v = TrignoEmulator::defaultValue(
        static_cast<std::uint64_t>(k0 + static_cast<long long>(r)), slot[d]);
      bad += acc->at(r, 0) != static_cast<double>(v[0]) * g ||
        acc->at(r, 1) != static_cast<double>(v[1]) * g ||
        acc->at(r, 2) != static_cast<double>(v[2]) * g;
      ++filled;
    }
    EXPECT_EQ(bad, 0u) << devs[d].point;
    EXPECT_GE(filled + 2, w.rows()) << devs[d].point;
  }
  EXPECT_EQ(session.stats().samplesDropped, 0u);
}

// waitForRows(): the event-driven consumer. Assertions on counts and values
// only: what came back, how many rows, which values, never how long it took
// (the one bound, "long before the 60 s timeout", is 6 times generous).
TEST(LiveSession, WaitForRowsWakesOnRowsTimesOutWithoutDataAndReturnsOnStop)
{
  SessionOptions o;
  o.windowLength = 1.0;
  LiveSession session(o);
  EXPECT_FALSE(session.waitForRows(0.01)); // not streaming: false at once
  auto owned = std::make_unique<ManualDriver>(2, 100.0);
  ManualDriver* drv = owned.get();
  session.start(std::move(owned));
  // No driver data: false after the timeout, nothing in the window.
  EXPECT_FALSE(session.waitForRows(0.05));
  EXPECT_FALSE(session.waitForRows(0.0));
  EXPECT_EQ(session.sessionSamples(), 0);

  // A device thread sends rows 0..10 of both devices while the consumer
  // waits: every return is true (no timeout can be reached in 20 s) until
  // the rows complete; rows come in without poll() being called.
  std::thread device(
    [drv]
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(20)); // let the consumer sleep first
      for (std::uint32_t k = 0; k <= 10; ++k)
      {
        drv->push(0, k, T0 + k / 100.0);
        drv->push(1, k, T0 + k / 100.0 + 1e-4);
      }
    });
  int waits = 0;
  bool allTrue = true;
  while (session.sessionSamples() < 10 && waits < 1000)
  {
    allTrue = session.waitForRows(20.0) && allTrue;
    ++waits;
  }
  device.join();
  EXPECT_TRUE(allTrue);
  EXPECT_GE(waits, 1);
  EXPECT_GE(session.sessionSamples(), 10);
  EXPECT_LE(session.sessionSamples(), 11); // at most the row of the newest counter
  SignalTable w;
  session.window(w);
  ASSERT_GE(w.rows(), 10u);
  for (std::size_t r = 0; r < 10; ++r)
  {
    EXPECT_EQ(w.find("p0_ACCEL")->at(r, 1), static_cast<double>(r));
    EXPECT_EQ(w.find("p1_ACCEL")->at(r, 0), 1.0);
    EXPECT_EQ(w.find("p1_GYRO")->at(r, 2), -1.0);
  }
  // The device thread is done, but its last samples may still be queued
  // (the loop above stops at 10 rows of the 11): a wait takes them in and
  // says so; at most one more row can come.
  for (int i = 0; i < 3 && session.waitForRows(0.05); ++i)
  {
  }
  EXPECT_LE(session.sessionSamples(), 11);
  const std::int64_t rows = session.sessionSamples();
  // Everything is in: the next wait has no new data and times out.
  EXPECT_FALSE(session.waitForRows(0.05));
  EXPECT_EQ(session.sessionSamples(), rows);

  // An event alone wakes the consumer too (true: new data to show).
  std::thread lost(
    [drv]
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      drv->event(Event::Kind::Info, 1, "test event");
    });
  const bool woke = session.waitForRows(20.0);
  lost.join();
  EXPECT_TRUE(woke);
  const std::vector<Event> ev = session.takeEvents();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].message, "test event");

  // stop() from another thread ends a long wait with false.
  auto waiter = std::async(std::launch::async, [&session] { return session.waitForRows(60.0); });
  std::this_thread::sleep_for(
    std::chrono::milliseconds(50)); // usually asleep by now; either order must work
  session.stop();
  ASSERT_EQ(waiter.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  EXPECT_FALSE(waiter.get());
  EXPECT_FALSE(session.streaming());
  EXPECT_EQ(session.sessionSamples(), 11); // stop() completed the last row
}

// The event-driven consumer on a real driver thread: SimulatedDriver at 4x,
// every row the consumer sees through waitForRows equals the trial (float32).
TEST(LiveSession, WaitForRowsFollowsTheSimulatedStation)
{
  SimulatedOptions so;
  so.simulation.task = sim::Task::ElbowFlexion;
  so.simulation.repetitions = 1;
  so.simulation.samplingRate = 100.0;
  so.speed = 4.0;
  so.loop = false;
  auto trial = std::make_shared<const sim::Result>(sim::simulate(so.simulation));
  SessionOptions o;
  o.windowLength = 2.0;
  LiveSession session(o);
  session.start(std::make_unique<SimulatedDriver>(trial, so));
  const std::int64_t want = 300; // 3 s of stream time, well inside the trial
  int updates = 0, timeouts = 0;
  SignalTable w;
  std::size_t bad = 0, checked = 0;
  while (session.sessionSamples() < want && updates + timeouts < 100000)
  {
    if (!session.waitForRows(5.0))
    {
      ++timeouts;
      if (timeouts > 3)
      {
        break;
      }
      continue;
    }
    ++updates;
    session.window(w);
    const std::int64_t first = std::stoll(w.metadata.at("LiveFirstSample"));
    const Signal* acc = w.find(trial->imu.signals[0].point + "_ACCEL");
    const Signal* ref = trial->imu.find(trial->imu.signals[0].point + "_ACCEL");
    ASSERT_TRUE(acc && ref);
    // The newest row of this update against the trial.
    const std::size_t r = w.rows() - 1;
    const std::size_t k = static_cast<std::size_t>(first) + r;
    for (int c = 0; c < 3; ++c)
    {
      bad += acc->at(r, c) != static_cast<double>(static_cast<float>(ref->at(k, c)));
    }
    ++checked;
  }
  session.stop();
  EXPECT_EQ(timeouts, 0);
  EXPECT_GE(session.sessionSamples(), want);
  EXPECT_GE(updates, 2);
  EXPECT_EQ(checked, static_cast<std::size_t>(updates));
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(session.stats().samplesDropped, 0u);
}

} // namespace
