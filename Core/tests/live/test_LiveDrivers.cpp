// SPDX-License-Identifier: BSD-3-Clause
// The simulated and replay base stations (imu/live/LiveDrivers.h): what arrives
// at the sink equals the simulation (after a float32 XBus round trip, checked
// against static_cast<float> of the simulated value, an independent
// reference) or the recording file; counters, device list, loop, stop().
// Assertions are on counts and values only; pacing is checked one-sided
// (a sample is never delivered before its due time), which holds however
// loaded the machine is.
#include "imu/live/LiveDrivers.h"
#include "imu/io/MotionBIDS.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <unistd.h>

namespace
{
using namespace imu;
using namespace imu::live;

/// A sink that keeps everything.
class CollectingSink : public Sink
{
public:
  void onSample(const Sample& s) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Samples.push_back(s);
  }
  void onEvent(const Event& e) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->Events.push_back(e);
  }
  void onRawBytes(int, const std::uint8_t*, std::size_t n) override
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    this->RawBytes += n;
  }
  std::vector<Sample> samples()
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    return this->Samples;
  }
  std::vector<Event> events()
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    return this->Events;
  }
  std::size_t rawBytes()
  {
    std::lock_guard<std::mutex> lock(this->Mutex);
    return this->RawBytes;
  }

private:
  std::mutex Mutex;
  std::vector<Sample> Samples;
  std::vector<Event> Events;
  std::size_t RawBytes = 0;
};

/// Waits (bounded: 15 s) until the driver stops by itself.
bool waitForEnd(const Driver& d)
{
  for (int i = 0; i < 1500 && d.running(); ++i)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return !d.running();
}

SimulatedOptions shortTrial(double rate, double speed, bool loop)
{
  SimulatedOptions o;
  o.simulation.task = sim::Task::ElbowFlexion;
  o.simulation.repetitions = 1;
  o.simulation.samplingRate = rate;
  o.simulation.seed = 7;
  o.speed = speed;
  o.loop = loop;
  return o;
}

double asFloat(double v)
{
  return static_cast<double>(static_cast<float>(v));
}

TEST(LiveDrivers, SimulatedDeliversTheTrialThroughTheXBusDecoder)
{
  const double rate = 100.0;
  SimulatedDriver driver(shortTrial(rate, 40.0, false));
  CollectingSink sink;
  const double before = hostNow();
  driver.start(sink);
  ASSERT_TRUE(waitForEnd(driver));
  driver.stop();
  const auto trial = driver.trial();
  ASSERT_TRUE(trial);
  const SignalTable& imuTable = trial->imu;
  const SignalTable& ornt = trial->orientation;
  const std::size_t rows = imuTable.rows();
  const auto devices = driver.devices();
  ASSERT_EQ(devices.size(), 16u);
  EXPECT_EQ(driver.name(), "Simulated");
  EXPECT_DOUBLE_EQ(driver.rate(), rate);
  for (std::size_t d = 0; d < devices.size(); ++d)
  {
    EXPECT_EQ(devices[d].point, imuTable.signals[3 * d].point);
    EXPECT_EQ(devices[d].product, "virtual");
  }
  const auto samples = sink.samples();
  ASSERT_EQ(samples.size(), rows * devices.size());
  // Devices interleaved per step; every value is the float32 of the
  // simulation's, as an MTi would send it.
  std::size_t mismatches = 0, sameStepTime = 0;
  for (std::size_t i = 0; i < samples.size(); ++i)
  {
    const Sample& s = samples[i];
    const std::size_t k = i / devices.size();
    const int d = static_cast<int>(i % devices.size());
    ASSERT_EQ(s.device, d);
    ASSERT_TRUE(s.hasCounter && s.hasAcc && s.hasGyr && s.hasMag && s.hasQuat);
    EXPECT_EQ(s.counter, k & 0xFFFF);
    EXPECT_EQ(s.counterModulo, 65536u);
    const std::string& p = devices[d].point;
    const Signal* acc = imuTable.find(p + "_ACCEL");
    const Signal* gyr = imuTable.find(p + "_GYRO");
    const Signal* mag = imuTable.find(p + "_MAGN");
    const Signal* q = ornt.find(p + "_ORNT");
    for (int c = 0; c < 3; ++c)
    {
      mismatches += s.acc[c] != asFloat(acc->at(k, c));
      mismatches += s.gyr[c] != asFloat(gyr->at(k, c));
      mismatches += s.mag[c] != asFloat(mag->at(k, c));
    }
    // The decoder keeps the scalar part >= 0 (the same rotation), as MTi devices do.
    const double sign = static_cast<float>(q->at(k, 0)) < 0.0f ? -1.0 : 1.0;
    for (int c = 0; c < 4; ++c)
    {
      mismatches += s.quat[c] != asFloat(sign * q->at(k, c));
    }
    // Paced: step k is never delivered before start + k / (rate * speed).
    EXPECT_GE(s.hostTime - before, static_cast<double>(k) / (rate * 40.0) - 1e-9);
    // One host time per step, whatever the decoding of the devices before
    // took (else the Assembler may put a slow step's last devices one row
    // off for the whole session), and steps in order.
    if (d > 0)
    {
      sameStepTime += s.hostTime == samples[i - 1].hostTime;
    }
    else if (k > 0)
    {
      EXPECT_GE(s.hostTime, samples[i - 1].hostTime);
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(sameStepTime, rows * (devices.size() - 1));
  const DriverStats st = driver.stats();
  EXPECT_EQ(st.samples, samples.size());
  EXPECT_EQ(st.packetErrors, 0u);
  const xbus::ParserStats ps = driver.decoderStats();
  EXPECT_EQ(ps.frames, samples.size());
  EXPECT_EQ(ps.errors(), 0u);
  EXPECT_EQ(ps.bytes, sink.rawBytes()); // the raw bytes are what the parser saw
  EXPECT_TRUE(driver.finished());
  const auto events = sink.events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, Event::Kind::Info);
}

TEST(LiveDrivers, SimulatedDoublePrecisionIsExactAndOrientationOptional)
{
  SimulatedOptions o = shortTrial(50.0, 100.0, false);
  o.precision = xbus::Precision::Float64;
  o.sendOrientation = false;
  SimulatedDriver driver(o);
  CollectingSink sink;
  driver.start(sink);
  ASSERT_TRUE(waitForEnd(driver));
  driver.stop();
  const SignalTable& t = driver.trial()->imu;
  const auto samples = sink.samples();
  ASSERT_EQ(samples.size(), t.rows() * 16);
  for (std::size_t i = 0; i < samples.size(); i += 37)
  {
    const Sample& s = samples[i];
    const std::size_t k = i / 16;
    EXPECT_FALSE(s.hasQuat);
    const Signal* gyr = t.find(driver.devices()[s.device].point + "_GYRO");
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_EQ(s.gyr[c], gyr->at(k, c));
    }
  }
}

TEST(LiveDrivers, SimulatedLoopsWithContinuingCounters)
{
  // A shared, precomputed trial (as the benchmark uses it): 20 Hz, 232 rows.
  SimulatedOptions o = shortTrial(20.0, 400.0, true);
  auto trial = std::make_shared<const sim::Result>(sim::simulate(o.simulation));
  const std::size_t rows = trial->imu.rows();
  SimulatedDriver driver(trial, o);
  CollectingSink sink;
  driver.start(sink);
  for (int i = 0; i < 1500 && driver.stepsDelivered() < 2 * rows + 10; ++i)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  driver.stop();
  EXPECT_FALSE(driver.running());
  const auto samples = sink.samples();
  ASSERT_GT(samples.size(), (2 * rows + 10) * 16 - 1);
  EXPECT_EQ(samples.size() % 16, 0u); // whole steps only
  // No delivery after stop() returned.
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(sink.samples().size(), samples.size());
  // Step k (beyond the first pass) carries row k % rows and counter k.
  for (std::size_t k : { rows - 1, rows, rows + 1, 2 * rows + 3 })
  {
    const Sample& s = samples[k * 16 + 5];
    EXPECT_EQ(s.counter, k & 0xFFFF);
    const Signal* acc = trial->imu.find(driver.devices()[5].point + "_ACCEL");
    EXPECT_EQ(s.acc[1], asFloat(acc->at(k % rows, 1)));
  }
  EXPECT_TRUE(sink.events().empty()); // a loop never ends
}

TEST(LiveDrivers, StopIsPromptEvenBetweenSlowSamples)
{
  // speed 0.0005 at 20 Hz: one sample every 100 s. start() delivers step 0,
  // the worker then sleeps; stop() must wake it and join.
  SimulatedOptions o = shortTrial(20.0, 0.0005, true);
  SimulatedDriver driver(o);
  CollectingSink sink;
  driver.start(sink);
  for (int i = 0; i < 1500 && driver.stepsDelivered() < 1; ++i)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  driver.stop();
  EXPECT_FALSE(driver.running());
  EXPECT_EQ(driver.stepsDelivered(), 1u);
  EXPECT_EQ(sink.samples().size(), 16u);
  driver.stop(); // idempotent
  // Restartable: a new session from step 0.
  CollectingSink sink2;
  driver.start(sink2);
  for (int i = 0; i < 1500 && driver.stepsDelivered() < 1; ++i)
  {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  driver.stop();
  ASSERT_EQ(sink2.samples().size(), 16u);
  EXPECT_EQ(sink2.samples()[0].counter, 0u);
}

TEST(LiveDrivers, SimulatedRejectsBadOptions)
{
  SimulatedOptions o = shortTrial(0.0, 1.0, false); // rate 0
  SimulatedDriver driver(o);
  CollectingSink sink;
  EXPECT_THROW(driver.start(sink), DriverError);
  EXPECT_FALSE(driver.running());
  SimulatedOptions slow = shortTrial(20.0, 0.0, false); // speed 0
  SimulatedDriver d2(slow);
  EXPECT_THROW(d2.start(sink), DriverError);
}

std::string tempDir(const std::string& name)
{
  const auto dir = std::filesystem::temp_directory_path() /
    ("imu_live_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

TEST(LiveDrivers, ReplayDeliversTheFileRowsAndGaps)
{
  // A small recording with known values; device "b" has an empty row 3 and
  // a single n/a cell in row 5.
  SignalTable t;
  const std::size_t rows = 40;
  t.samplingFrequency = 50.0;
  for (std::size_t r = 0; r < rows; ++r)
  {
    t.time.push_back(static_cast<double>(r) / 50.0);
  }
  Signal& aa = t.addSignal("a", "ACCEL", "m/s^2", { "x", "y", "z" });
  Signal& ag = t.addSignal("a", "GYRO", "rad/s", { "x", "y", "z" });
  Signal& bq = t.addSignal("b", "ORNT", "n/a", { "w", "x", "y", "z" });
  Signal& bm = t.addSignal("b", "MAGN", "uT", { "x", "y", "z" });
  for (std::size_t r = 0; r < rows; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      aa.at(r, c) = 0.1 * static_cast<double>(r) + c;
      ag.at(r, c) = -0.01 * static_cast<double>(r) - c;
      bm.at(r, c) = 20.0 + static_cast<double>(r) + 0.5 * c;
    }
    const double h = 0.01 * static_cast<double>(r);
    bq.at(r, 0) = std::cos(h);
    bq.at(r, 1) = std::sin(h);
    bq.at(r, 2) = 0.0;
    bq.at(r, 3) = 0.0;
  }
  for (int c = 0; c < 4; ++c)
  {
    bq.at(3, c) = std::nan("");
  }
  for (int c = 0; c < 3; ++c)
  {
    bm.at(3, c) = std::nan("");
  }
  bm.at(5, 1) = std::nan("");
  const std::string dir = tempDir("replay");
  const std::string path = dir + "/sub-01/motion/sub-01_task-x_tracksys-imu_motion.tsv";
  bids::write(path, t);

  ReplayOptions o;
  o.path = path;
  o.speed = 20.0;
  ReplayDriver driver(o);
  CollectingSink sink;
  const double before = hostNow();
  driver.start(sink);
  ASSERT_TRUE(waitForEnd(driver));
  driver.stop();
  ASSERT_EQ(driver.devices().size(), 2u);
  EXPECT_EQ(driver.devices()[0].point, "a");
  EXPECT_EQ(driver.devices()[1].point, "b");
  EXPECT_DOUBLE_EQ(driver.rate(), 50.0);
  const auto samples = sink.samples();
  ASSERT_EQ(samples.size(), 2 * rows - 1); // b's row 3 is a gap
  std::size_t i = 0;
  for (std::size_t r = 0; r < rows; ++r)
  {
    const Sample& sa = samples[i++];
    EXPECT_EQ(sa.device, 0);
    EXPECT_EQ(sa.counter, r);
    EXPECT_TRUE(sa.hasAcc && sa.hasGyr);
    EXPECT_FALSE(sa.hasMag || sa.hasQuat);
    EXPECT_EQ(sa.acc[2], 0.1 * static_cast<double>(r) + 2); // written and read back exactly
    EXPECT_EQ(sa.gyr[1], -0.01 * static_cast<double>(r) - 1);
    EXPECT_GE(sa.hostTime - before, static_cast<double>(r) / (50.0 * 20.0) - 1e-9);
    if (r == 3)
    {
      continue;
    }
    const Sample& sb = samples[i++];
    EXPECT_EQ(sb.device, 1);
    EXPECT_EQ(sb.counter, r);
    EXPECT_EQ(sb.hostTime, sa.hostTime); // one host time per step (see LiveDrivers.h)
    EXPECT_TRUE(sb.hasQuat);
    EXPECT_EQ(sb.hasMag, r != 5); // one n/a cell: the magnetometer sample is missing
    EXPECT_EQ(sb.quat[1], std::sin(0.01 * static_cast<double>(r)));
    if (sb.hasMag)
    {
      EXPECT_EQ(sb.mag[0], 20.0 + static_cast<double>(r));
    }
  }
  EXPECT_EQ(driver.stats().samples, samples.size());
  std::filesystem::remove_all(dir);
}

TEST(LiveDrivers, ReplayReportsAnUnreadableFile)
{
  const std::string dir = tempDir("replaybad");
  const std::string path = dir + "/sub-01_task-x_tracksys-imu_motion.tsv";
  ReplayOptions o;
  o.path = path;
  ReplayDriver driver(o);
  CollectingSink sink;
  try
  {
    driver.start(sink);
    FAIL() << "no error for a missing recording";
  }
  catch (const DriverError& e)
  {
    EXPECT_NE(std::string(e.what()).find("sub-01_task-x_tracksys-imu"), std::string::npos)
      << e.what();
  }
  // A malformed row: the reader's file:line:column reaches the user.
  SignalTable t;
  t.samplingFrequency = 10;
  t.time = { 0.0, 0.1 };
  t.addSignal("a", "ACCEL", "m/s^2", { "x", "y", "z" }, 1.0);
  bids::write(path, t);
  {
    std::ofstream out(path, std::ios::app);
    out << "0.2\t1\tx\t1\n";
  }
  try
  {
    driver.start(sink);
    FAIL() << "no error for a malformed recording";
  }
  catch (const DriverError& e)
  {
    EXPECT_NE(std::string(e.what()).find("motion.tsv:3:3"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(driver.running());
  EXPECT_TRUE(sink.samples().empty());
  std::filesystem::remove_all(dir);
}

} // namespace
