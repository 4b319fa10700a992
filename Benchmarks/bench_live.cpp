// SPDX-License-Identifier: BSD-3-Clause
// Benchmark (not a test) of the live path: 16 sensors at 1000 Hz for 10
// minutes of stream time, in scaled time, through the SAME path as the
// ParaView source: SimulatedDriver (virtual subject -> XBus MTData2 frames ->
// xbus::Parser -> decodeMTData2, on its worker thread) -> LiveSession queue ->
// Assembler -> rolling window, polled like the GUI's live-source timer, with
// the window table built on every poll that brought rows. With --poll 0 the
// consumer is event-driven instead: LiveSession::waitForRows() wakes it as
// soon as rows complete, and the window table is built right then.
//
// Prints: samples dropped or in error (must be 0), latency from a row's
// arrival (the packet that completed it) to the updated window table (median,
// p99, max; this includes the wait for the next poll, at most one poll
// interval; event-driven, it is the wake-up plus the consumer's own work),
// the consumer's own cost per update (poll + window; event-driven: the
// window table, the drain being inside waitForRows), and the
// resident memory at start, middle and end (flat: the window is a ring and
// the session is not kept in memory).
//
// With --usb (built when Core/usb and its umockdev emulator are), the
// samples come instead from 16 emulated MTi devices through the unchanged
// libusb driver (imu/live/usb/UsbXBus.h), the emulator's clock scaled by --speed; run
// it with umockdev's preload library in LD_PRELOAD (the path is printed).
//
//   imu_bench_live [--minutes 10] [--rate 1000] [--speed 10] [--poll 50 | --poll 0]
//                  [--window 10] [--maxlag 0.25] [--record DIR] [--usb 1]
#include "imu/live/LiveDrivers.h"
#include "imu/live/LiveSession.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#ifdef IMU_BENCH_USB
#include "XBusEmulator.h"
#include "imu/live/usb/UsbXBus.h"
#include <umockdev.h>
#endif

namespace
{
/// Resident set size in MB (from /proc/self/statm).
double rssMB()
{
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) /
    (1024.0 * 1024.0);
}

double percentile(std::vector<double>& v, double p)
{
  if (v.empty())
  {
    return std::nan("");
  }
  const std::size_t k =
    std::min(v.size() - 1, static_cast<std::size_t>(std::floor(p * (v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double arg(int argc, char** argv, const char* name, double fallback)
{
  for (int i = 1; i + 1 < argc; ++i)
  {
    if (std::strcmp(argv[i], name) == 0)
    {
      return std::atof(argv[i + 1]);
    }
  }
  return fallback;
}

std::string argText(int argc, char** argv, const char* name)
{
  for (int i = 1; i + 1 < argc; ++i)
  {
    if (std::strcmp(argv[i], name) == 0)
    {
      return argv[i + 1];
    }
  }
  return std::string();
}
} // namespace

int main(int argc, char** argv)
{
  using namespace imu;
  using namespace imu::live;
  const double minutes = arg(argc, argv, "--minutes", 10.0);
  const double rate = arg(argc, argv, "--rate", 1000.0);
  const double speed = arg(argc, argv, "--speed", 10.0);
  const double pollHz = arg(argc, argv, "--poll", 50.0);
  const double windowLength = arg(argc, argv, "--window", 10.0);
  const std::string recordDir = argText(argc, argv, "--record");
  const bool usb = arg(argc, argv, "--usb", 0.0) != 0.0;
  const double maxLag = arg(argc, argv, "--maxlag", 0.25);
  if (!(minutes > 0) || !(rate > 0) || !(speed > 0) || !(pollHz >= 0) || !(windowLength > 0))
  {
    std::fprintf(stderr, "all options must be positive numbers (--poll 0: event-driven)\n");
    return 2;
  }
  const bool eventDriven = pollHz == 0.0;

  // A short trial (task B, one repetition, ~11.6 s) looped for the whole run.
  SimulatedOptions so;
  so.simulation.task = sim::Task::ElbowFlexion;
  so.simulation.repetitions = 1;
  so.simulation.samplingRate = rate;
  so.speed = speed;
  so.loop = true;
  const auto t0 = std::chrono::steady_clock::now();
  auto trial = std::make_shared<const sim::Result>(sim::simulate(so.simulation));
  const double simSeconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::int64_t totalRows = static_cast<std::int64_t>(std::llround(minutes * 60.0 * rate));
  char consumer[64];
  if (eventDriven)
  {
    std::snprintf(consumer, sizeof(consumer), "event-driven (waitForRows)");
  }
  else
  {
    std::snprintf(consumer, sizeof(consumer), "polled at %g Hz", pollHz);
  }
  std::printf("live benchmark: 16 sensors at %g Hz, %g min of stream time at %gx real time, %s, "
              "window %g s, max lag %g s%s\n",
    rate, minutes, speed, consumer, windowLength, maxLag, recordDir.empty() ? "" : ", recording");
  std::printf("  trial: %zu rows simulated in %.1f s, looped\n", trial->imu.rows(), simSeconds);

  SessionOptions o;
  o.windowLength = windowLength;
  o.maxLag = maxLag;
  o.recordingDirectory = recordDir;
  o.task = "bench";
  // The queue holds 2 s of wall time, as the session's default does at 1x
  // (in scaled time 2 s of wall time are `speed` times as many samples).
  o.queueCapacity = static_cast<std::size_t>(2.0 * rate * speed * 16.0);
  LiveSession session(o);
  // The instrumentation's own buffers are allocated and touched up front, so
  // they do not show up as growth in the memory figures.
  std::vector<double> latency(static_cast<std::size_t>(totalRows) + 1024, 0.0);
  std::size_t nLatency = 0;
  // Updates: at most one per poll, or (event-driven) at most one per row.
  const std::size_t maxUpdates = eventDriven
    ? static_cast<std::size_t>(totalRows)
    : static_cast<std::size_t>(minutes * 60.0 / speed * pollHz * 2.0);
  std::vector<double> cost(maxUpdates + 4096, 0.0);
  std::vector<double> windowCost(cost.size(), 0.0);
  std::size_t nCost = 0;
  SignalTable table;
  double rssStart = 0.0; // once the window is full
  double rssMiddle = 0.0;
  const std::int64_t windowRows = static_cast<std::int64_t>(std::ceil(windowLength * rate));
  std::unique_ptr<Driver> driver;
#ifdef IMU_BENCH_USB
  UMockdevTestbed* testbed = nullptr;
  std::unique_ptr<usbemu::XBusEmulator> emulator;
  if (usb)
  {
    testbed = umockdev_testbed_new(); // sets up the mock environment the preload library serves
    if (!umockdev_in_mock_environment())
    {
      std::fprintf(stderr, "--usb needs umockdev: run with LD_PRELOAD=%s\n", IMU_UMOCKDEV_PRELOAD);
      g_object_unref(testbed);
      return 77;
    }
    usbemu::XBusEmulatorOptions eo;
    eo.timeScale = speed;
    emulator = std::make_unique<usbemu::XBusEmulator>(testbed, 16, eo);
    emulator->start();
    UsbXBusOptions uo;
    uo.rate = rate;
    uo.quaternion = true;
    driver = std::make_unique<UsbXBusDriver>(uo);
    std::printf("  source: 16 emulated MTi devices (umockdev) through the libusb driver\n");
  }
#else
  if (usb)
  {
    std::fprintf(stderr, "--usb: this build has no USB driver or umockdev emulator\n");
    return 77;
  }
#endif
  if (!driver)
  {
    driver = std::make_unique<SimulatedDriver>(trial, so);
    std::printf("  source: the simulated base station (XBus frames through the same decoder)\n");
  }
  session.start(std::move(driver));
  const double wallStart = hostNow();
  const double period = eventDriven ? 0.0 : 1.0 / pollHz;
  std::int64_t seen = 0;
  std::uint64_t windows = 0, timeouts = 0;
  double next = hostNow() + period;
  while (seen < totalRows)
  {
    double begin = 0.0;
    if (eventDriven)
    {
      // Woken as soon as rows complete (bounded wait: a stalled source ends the run).
      if (!session.waitForRows(1.0))
      {
        if (++timeouts > 10 || !session.driverRunning())
        {
          std::fprintf(stderr, "no rows for 1 s (%llu times): the source stalled\n",
            static_cast<unsigned long long>(timeouts));
          break;
        }
        continue;
      }
      begin = hostNow();
    }
    else
    {
      // The GUI's timer: wake every poll period.
      const double now = hostNow();
      if (next > now)
      {
        std::this_thread::sleep_for(std::chrono::duration<double>(next - now));
      }
      next += period;
      begin = hostNow();
      if (!session.poll())
      {
        continue;
      }
    }
    const double polled = hostNow();
    session.window(table);
    const double done = hostNow();
    if (nCost < cost.size())
    {
      windowCost[nCost] = done - polled;
    }
    if (nCost < cost.size())
    {
      cost[nCost++] = done - begin;
    }
    ++windows;
    const std::int64_t total = session.sessionSamples();
    for (std::int64_t i = std::max(seen, session.firstSample()); i < total && i < totalRows; ++i)
    {
      double arrival = 0, inWindow = 0;
      if (session.rowTimes(i, arrival, inWindow) && std::isfinite(arrival))
      {
        latency[nLatency++] = done - arrival;
      }
    }
    if (rssStart == 0.0 && total >= windowRows)
    {
      rssStart = rssMB();
    }
    if (rssMiddle == 0.0 && total >= totalRows / 2)
    {
      rssMiddle = rssMB();
    }
    seen = total;
  }
  const bool complete = seen >= totalRows;
  const double rssEnd = rssMB();
  const double wall = hostNow() - wallStart;
  session.stop();
  const SessionStats st = session.stats();
#ifdef IMU_BENCH_USB
  if (emulator)
  {
    emulator->stop();
    g_object_unref(testbed);
  }
#endif
  const std::uint64_t lost = st.samplesDropped + st.eventsDropped + st.driver.packetErrors +
    st.lateSamples + st.gapSamples + st.missingCells;
  std::printf(
    "  streamed %lld rows (%llu samples) in %.1f s wall (%.1fx real time), %llu window updates\n",
    static_cast<long long>(st.rows), static_cast<unsigned long long>(st.samplesReceived), wall,
    static_cast<double>(st.rows) / rate / wall, static_cast<unsigned long long>(windows));
  std::printf("  dropped %llu (queue %llu, decoder errors %llu, late %llu, counter gaps %llu, "
              "missing cells %llu)\n",
    static_cast<unsigned long long>(lost), static_cast<unsigned long long>(st.samplesDropped),
    static_cast<unsigned long long>(st.driver.packetErrors),
    static_cast<unsigned long long>(st.lateSamples), static_cast<unsigned long long>(st.gapSamples),
    static_cast<unsigned long long>(st.missingCells));
  std::vector<double> l(latency.begin(), latency.begin() + static_cast<std::ptrdiff_t>(nLatency));
  std::vector<double> c(cost.begin(), cost.begin() + static_cast<std::ptrdiff_t>(nCost));
  std::printf("  latency arrival -> updated window table (%zu rows): median %.2f ms, p99 %.2f ms, "
              "max %.2f ms\n",
    l.size(), 1e3 * percentile(l, 0.5), 1e3 * percentile(l, 0.99),
    l.empty() ? 0.0 : 1e3 * *std::max_element(l.begin(), l.end()));
  std::printf("  consumer cost per update (%s of %zu rows): median %.2f ms, p99 %.2f ms\n",
    eventDriven ? "window, the drain being in waitForRows," : "poll + window", table.rows(),
    1e3 * percentile(c, 0.5), 1e3 * percentile(c, 0.99));
  std::vector<double> wc(
    windowCost.begin(), windowCost.begin() + static_cast<std::ptrdiff_t>(nCost));
  std::printf("    of which building the window table: median %.2f ms, p99 %.2f ms\n",
    1e3 * percentile(wc, 0.5), 1e3 * percentile(wc, 0.99));
  std::printf("  resident memory: window full %.1f MB, middle %.1f MB, end %.1f MB\n", rssStart,
    rssMiddle, rssEnd);
  if (!recordDir.empty())
  {
    std::printf("  recorded %llu rows (%llu not recorded) to %s\n",
      static_cast<unsigned long long>(st.rowsRecorded),
      static_cast<unsigned long long>(st.rowsNotRecorded), session.motionPath().c_str());
  }
  if (!complete)
  {
    std::printf("  INCOMPLETE: %lld of %lld rows before the source stalled\n",
      static_cast<long long>(seen), static_cast<long long>(totalRows));
  }
  return lost == 0 && complete ? 0 : 1;
}
