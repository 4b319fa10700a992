// SPDX-License-Identifier: BSD-3-Clause
// End to end through the unchanged libusb path: emulated MTi devices ->
// UsbXBusDriver -> LiveSession -> the contract window, the Motion-BIDS
// recording and the raw capture, each holding exactly the values the
// emulator sent (float32), row after row without holes.
#include "XBusEmulator.h"
#include "XBusScan.h"

#include "imu/live/LiveSession.h"
#include "imu/io/MotionBIDS.h"
#include "imu/live/usb/UsbXBus.h"
#include "imu/live/xbus/XBusCapture.h"

#include <gtest/gtest.h>
#include <umockdev.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

using imu::usbemu::XBusEmulator;

namespace
{

/// Finds n (sample number of emulated device `emu`) whose acceleration is
/// the row's; -1 if none in [0, limit).
long long sampleNumberOf(
  const imu::Signal& acc, std::size_t row, int emu, double rate, long long limit)
{
  for (long long n = 0; n < limit; ++n)
  {
    const auto v = XBusEmulator::signal(emu, static_cast<std::uint64_t>(n), rate);
    if (acc.at(row, 0) == v.acc[0] && acc.at(row, 1) == v.acc[1] && acc.at(row, 2) == v.acc[2])
    {
      return n;
    }
  }
  return -1;
}

/// Checks a contract table: for each device, from its first filled row on,
/// every row holds the emulator's next sample (ACCEL, GYRO, MAGN, ORNT): no
/// hole, no repeat. At most `maxLeading` rows may be missing at the start
/// (devices are set streaming one after the other) and `maxTrailing` at the
/// end (rows stop() completed before every device had delivered them).
/// Returns the number of device rows checked.
std::size_t checkTable(const imu::SignalTable& t, const std::vector<std::string>& points,
  const std::vector<int>& emuOf, double rate, const char* what, std::size_t maxLeading,
  std::size_t maxTrailing)
{
  std::size_t checked = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    const imu::Signal* acc = t.find(points[i] + "_ACCEL");
    const imu::Signal* gyr = t.find(points[i] + "_GYRO");
    const imu::Signal* mag = t.find(points[i] + "_MAGN");
    const imu::Signal* ornt = t.find(points[i] + "_ORNT");
    EXPECT_TRUE(acc && gyr && mag && ornt) << what << ": columns of " << points[i];
    if (!acc || !gyr || !mag || !ornt)
    {
      continue;
    }
    std::size_t r0 = 0;
    while (r0 < t.rows() && std::isnan(acc->at(r0, 0)))
    {
      ++r0;
    }
    EXPECT_LT(r0, t.rows()) << what << ": no sample of " << points[i];
    EXPECT_LE(r0, maxLeading) << what << ": missing rows at the start of " << points[i];
    if (r0 >= t.rows())
    {
      continue;
    }
    const long long n0 = sampleNumberOf(*acc, r0, emuOf[i], rate, 100000);
    EXPECT_GE(n0, 0) << what << ": row " << r0 << " of " << points[i]
                     << " is no sample the emulator sent";
    if (n0 < 0)
    {
      continue;
    }
    std::size_t last = t.rows(); // one past the last filled row
    while (last > r0 && std::isnan(acc->at(last - 1, 0)))
    {
      --last;
    }
    EXPECT_LE(t.rows() - last, maxTrailing) << what << ": missing rows at the end of " << points[i];
    for (std::size_t r = r0; r < last; ++r)
    {
      const auto v =
        XBusEmulator::signal(emuOf[i], static_cast<std::uint64_t>(n0) + (r - r0), rate);
      bool same = true;
      for (int c = 0; c < 3; ++c)
      {
        same = same && acc->at(r, c) == v.acc[c] && gyr->at(r, c) == v.gyr[c] &&
          mag->at(r, c) == v.mag[c];
      }
      for (int c = 0; c < 4; ++c)
      {
        same = same && ornt->at(r, c) == v.quat[c];
      }
      if (!same)
      {
        ADD_FAILURE() << what << ": " << points[i] << " row " << r << " is not sample "
                      << n0 + static_cast<long long>(r - r0) << " (acc " << acc->at(r, 0) << " vs "
                      << v.acc[0] << ")";
        break; // one report per device
      }
      ++checked;
    }
  }
  return checked;
}

} // namespace

TEST(UsbLiveSession, WindowRecordingAndCaptureHoldWhatTheEmulatorSent)
{
  UMockdevTestbed* testbed = umockdev_testbed_new();
  ASSERT_TRUE(umockdev_in_mock_environment());
  const std::filesystem::path dir =
    std::filesystem::temp_directory_path() / ("imu_usb_session_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  {
    XBusEmulator emu(testbed, 3);
    emu.start();
    imu::live::UsbXBusOptions opt;
    opt.rate = 100;
    opt.quaternion = true;
    imu::live::SessionOptions so;
    so.windowLength = 2.0;
    so.recordingDirectory = dir.string();
    so.rawCapture = true;
    so.maxLag = 1.0; // rows wait for every device even on a loaded machine
    imu::live::LiveSession session(so);
    session.start(std::make_unique<imu::live::UsbXBusDriver>(opt));
    const auto devices = session.devices();
    ASSERT_EQ(devices.size(), 3u);
    std::vector<std::string> points;
    std::vector<int> emuOf;
    for (const auto& d : devices)
    {
      points.push_back(d.point);
      int k = -1;
      for (int j = 0; j < 3; ++j)
      {
        k = emu.deviceIdHex(j) == d.id ? j : k;
      }
      ASSERT_GE(k, 0) << d.id;
      emuOf.push_back(k);
    }
    // Poll like the live source does, until 3 s of rows (longer than the window).
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (session.sessionSamples() < 300 && std::chrono::steady_clock::now() < end)
    {
      session.poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_GE(session.sessionSamples(), 300) << "the session did not fill";
    imu::SignalTable window;
    session.window(window);
    EXPECT_EQ(window.metadata["LiveStream"], "1");
    EXPECT_GT(std::stoll(window.metadata["LiveFirstSample"]), 0) << "the window moved forward";
    EXPECT_LE(window.rows(), 201u);
    EXPECT_EQ(checkTable(window, points, emuOf, opt.rate, "window", 0, 0), 3 * window.rows());
    session.stop();

    const auto st = session.stats();
    EXPECT_EQ(st.driver.counterGaps, 0u);
    EXPECT_EQ(st.driver.packetErrors, 0u);
    EXPECT_EQ(st.samplesDropped, 0u);
    EXPECT_EQ(st.lateSamples, 0u);

    // The recording holds every row of the session.
    const imu::SignalTable rec = imu::bids::read(session.motionPath());
    EXPECT_EQ(rec.rows(), static_cast<std::size_t>(session.sessionSamples()));
    // Leading rows: the handshake of the later devices (< 1 s); trailing rows:
    // less than the lag bound (1 s).
    EXPECT_GE(
      checkTable(rec, points, emuOf, opt.rate, "recording", 100, 100), 3 * (rec.rows() - 200));

    // The raw capture: an XBus capture file (imu/live/xbus/XBusCapture.h) decodes to
    // the same values; a verbatim per-device byte file holds the
    // GoToMeasurement ack and then consecutive MTData2 frames from counter 0.
    const std::string capPath = session.capturePath();
    ASSERT_FALSE(capPath.empty());
    std::vector<std::uint8_t> head(8, 0);
    {
      std::FILE* f = std::fopen(capPath.c_str(), "rb");
      ASSERT_NE(f, nullptr) << capPath;
      head.resize(std::fread(head.data(), 1, head.size(), f));
      std::fclose(f);
    }
    if (std::string(head.begin(), head.end()).rfind("XBUSCAP", 0) == 0)
    {
      imu::xbus::CaptureReport report;
      const imu::SignalTable cap = imu::xbus::readCapture(capPath, report);
      EXPECT_EQ(report.errors(), 0u);
      EXPECT_EQ(report.gapSamples, 0u);
      ASSERT_EQ(report.devices.size(), 3u);
      std::vector<std::string> capPoints;
      for (const auto& d : report.devices)
      {
        capPoints.push_back(d.point);
      }
      EXPECT_EQ(capPoints, points);
      EXPECT_GE(
        checkTable(cap, capPoints, emuOf, opt.rate, "capture", 100, 100), 3 * (rec.rows() - 200));
    }
    else
    {
      const std::string suffix = "0_raw.bin";
      ASSERT_GT(capPath.size(), suffix.size());
      ASSERT_EQ(capPath.substr(capPath.size() - suffix.size()), suffix) << capPath;
      for (int i = 0; i < 3; ++i)
      {
        const std::string path =
          capPath.substr(0, capPath.size() - suffix.size()) + std::to_string(i) + "_raw.bin";
        std::vector<std::uint8_t> bytes;
        std::FILE* f = std::fopen(path.c_str(), "rb");
        ASSERT_NE(f, nullptr) << path;
        std::uint8_t buf[65536];
        for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), f)) > 0;)
        {
          bytes.insert(bytes.end(), buf, buf + n);
        }
        std::fclose(f);
        std::vector<std::uint8_t> mids;
        std::vector<std::uint32_t> counters;
        scanFrames(bytes, mids, counters);
        ASSERT_FALSE(mids.empty()) << path;
        EXPECT_EQ(mids[0], 0x11) << path;
        ASSERT_GE(counters.size() + 200, rec.rows()) << path;
        for (std::size_t k = 0; k < counters.size(); ++k)
        {
          ASSERT_EQ(counters[k], k) << path;
        }
      }
    }
    emu.stop();
  }
  std::filesystem::remove_all(dir);
  g_object_unref(testbed);
}
