// SPDX-License-Identifier: BSD-3-Clause
// Raw captures (imu/live/xbus/XBusCapture.h): write with CaptureWriter, read back with
// readCapture, and compare with the values the test chose (exact in float32:
// multiples of 1/8), row by row. Damaged files are built byte by byte.
#include "imu/live/xbus/XBusCapture.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <future>
#include <chrono>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

using imu::xbus::CaptureReport;
using imu::xbus::CaptureWriter;
using Bytes = std::vector<std::uint8_t>;

namespace
{

std::string tempPath(const std::string& name)
{
  return ::testing::TempDir() + "imu_capture_" + std::to_string(::getpid()) + "_" + name +
    ".xbuscap";
}

/// Values chosen by the test for (device, packet): exact in float32.
double value(int device, int packet, int component)
{
  return device * 100.0 + (packet % 512) * 0.125 + component * 0.5 - 20.0;
}

/// One MTData2 frame of `device`'s packet `packet` (counter wraps at 2^16).
Bytes frameFor(int device, int packet, std::uint16_t counter, bool quaternion)
{
  imu::xbus::MTData2 m;
  m.hasPacketCounter = true;
  m.packetCounter = counter;
  m.hasAcceleration = m.hasRateOfTurn = m.hasMagneticField = true;
  for (int c = 0; c < 3; ++c)
  {
    m.acceleration[c] = value(device, packet, c);
    m.rateOfTurn[c] = value(device, packet, c + 3);
    m.magneticField[c] = value(device, packet, c + 6);
  }
  if (quaternion)
  {
    m.hasQuaternion = true;
    m.quaternion = { { 0.5, 0.5, -0.5, 0.5 } };
  }
  return imu::xbus::encode({ 0xFF, imu::xbus::mid::MTData2, imu::xbus::encodeMTData2(m) });
}

std::vector<imu::live::DeviceInfo> threeDevices()
{
  return { { "00B40001", "pelvis", "MTi-30" }, { "00B40002", "sternum", "MTi-30" },
    { "00B40003", "", "MTi-3" } };
}

Bytes readFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeFile(const std::string& path, const Bytes& bytes)
{
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(
    reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

/// Expects `what()` of readCapture(path) to contain every fragment.
void expectReadError(const std::string& path, const std::vector<std::string>& fragments)
{
  CaptureReport report;
  try
  {
    imu::xbus::readCapture(path, report);
    ADD_FAILURE() << "no error for " << path;
  }
  catch (const std::runtime_error& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    for (const auto& f : fragments)
    {
      EXPECT_NE(what.find(f), std::string::npos) << what << " lacks " << f;
    }
  }
}

/// Writes a 3-device session of `packets` packets at 100 Hz: frames split
/// over records at random points, device 1's packets 40..42 lost, device 2
/// without orientation. Returns the bytes of each device as sent.
std::vector<Bytes> writeSession(const std::string& path, int packets, unsigned seed)
{
  std::mt19937 rng(seed);
  CaptureWriter writer(path, threeDevices(), 100.0, "a.u.", 1000.0);
  std::vector<Bytes> pending(3);
  std::vector<Bytes> sent(3);
  for (int p = 0; p < packets; ++p)
  {
    const double t = 1000.0 + p * 0.01;
    for (int d = 0; d < 3; ++d)
    {
      if (d == 1 && p >= 40 && p < 43)
      {
        continue;
      }
      const Bytes f = frameFor(d, p, static_cast<std::uint16_t>((65500 + p) % 65536), d != 2);
      pending[d].insert(pending[d].end(), f.begin(), f.end());
      // Deliver a random prefix of what is pending (as USB transfers would).
      // The first frame arrives whole (its arrival places the device on row 0).
      const std::size_t n =
        (p == 0 || p == packets - 1) ? pending[d].size() : rng() % (pending[d].size() + 1);
      writer.write(d, t, pending[d].data(), n);
      sent[d].insert(
        sent[d].end(), pending[d].begin(), pending[d].begin() + static_cast<std::ptrdiff_t>(n));
      pending[d].erase(pending[d].begin(), pending[d].begin() + static_cast<std::ptrdiff_t>(n));
    }
  }
  writer.close();
  return sent;
}

} // namespace

TEST(XBusCapture, RoundTripThroughTheLiveDecoder)
{
  const std::string path = tempPath("roundtrip");
  writeSession(path, 200, 5);
  CaptureReport report;
  std::vector<double> progress;
  const imu::SignalTable table =
    imu::xbus::readCapture(path, report, [&](double f) { progress.push_back(f); });
  ASSERT_EQ(report.devices.size(), 3u);
  EXPECT_EQ(report.devices[2].point, "00B40003"); // empty point: the id
  EXPECT_EQ(report.rate, 100.0);
  EXPECT_EQ(report.magUnit, "a.u.");
  EXPECT_FALSE(report.cutOff);
  EXPECT_EQ(report.errors(), 0u);
  EXPECT_EQ(report.samples[0], 200u);
  EXPECT_EQ(report.samples[1], 197u);
  EXPECT_EQ(report.gapSamples, 3u);
  EXPECT_EQ(report.lateSamples, 0u);
  EXPECT_EQ(report.missingCells, 3u);
  ASSERT_EQ(table.rows(), 200u);
  EXPECT_EQ(table.samplingFrequency, 100.0);
  for (std::size_t r = 0; r < table.rows(); ++r)
  {
    EXPECT_DOUBLE_EQ(table.time[r], r / 100.0);
  }
  const std::string points[3] = { "pelvis", "sternum", "00B40003" };
  for (int d = 0; d < 3; ++d)
  {
    const imu::Signal* acc = table.find(points[d] + "_ACCEL");
    const imu::Signal* gyr = table.find(points[d] + "_GYRO");
    const imu::Signal* mag = table.find(points[d] + "_MAGN");
    ASSERT_TRUE(acc && gyr && mag) << d;
    EXPECT_EQ(mag->unit, "a.u.");
    EXPECT_EQ(acc->unit, "m/s^2");
    for (int p = 0; p < 200; ++p)
    {
      if (d == 1 && p >= 40 && p < 43)
      {
        EXPECT_TRUE(std::isnan(acc->at(p, 0))) << p;
        EXPECT_TRUE(std::isnan(mag->at(p, 2))) << p;
        continue;
      }
      for (int c = 0; c < 3; ++c)
      {
        ASSERT_EQ(acc->at(p, c), value(d, p, c)) << d << " " << p;
        ASSERT_EQ(gyr->at(p, c), value(d, p, c + 3)) << d << " " << p;
        ASSERT_EQ(mag->at(p, c), value(d, p, c + 6)) << d << " " << p;
      }
    }
  }
  const imu::Signal* q = table.find("pelvis_ORNT");
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(q->componentNames, (std::vector<std::string>{ "w", "x", "y", "z" }));
  EXPECT_EQ(q->at(10, 0), 0.5);
  EXPECT_EQ(q->at(10, 2), -0.5);
  EXPECT_EQ(table.find("00B40003_ORNT"), nullptr); // never sent
  EXPECT_EQ(table.missingPerChannel.at("sternum_ACCEL_x"), 3);
  EXPECT_EQ(table.missingPerChannel.at("sternum_MAGN_z"), 3);
  EXPECT_EQ(table.missingPerChannel.count("pelvis_ACCEL_x"), 0u);
  EXPECT_EQ(table.metadata.at("DeviceIds"), "00B40001=pelvis,00B40002=sternum,00B40003=00B40003");
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back(), 1.0);
  for (std::size_t i = 1; i < progress.size(); ++i)
  {
    EXPECT_GE(progress[i], progress[i - 1]);
  }
  std::remove(path.c_str());
}

TEST(XBusCapture, CorruptedFrameIsCountedAndLeftEmpty)
{
  const std::string path = tempPath("corrupt");
  {
    CaptureWriter writer(path, threeDevices(), 100.0, "uT", 0.0);
    for (int p = 0; p < 20; ++p)
    {
      for (int d = 0; d < 3; ++d)
      {
        Bytes f = frameFor(d, p, static_cast<std::uint16_t>(p), true);
        if (d == 0 && p == 7)
        {
          f[10] ^= 0x40; // one bit of the payload: the checksum no longer holds
        }
        if (d == 2 && p == 3)
        {
          const Bytes unknown = imu::xbus::encode({ 0xFF, 0x7B, { 1, 2 } });
          f.insert(f.begin(), unknown.begin(), unknown.end());
          const Bytes ack = imu::xbus::encode({ 0xFF, imu::xbus::mid::GoToMeasurementAck, {} });
          f.insert(f.begin(), ack.begin(), ack.end());
        }
        writer.write(d, p * 0.01, f.data(), f.size());
      }
    }
  }
  CaptureReport report;
  const imu::SignalTable table = imu::xbus::readCapture(path, report);
  EXPECT_EQ(report.parser[0].badChecksum, 1u);
  EXPECT_EQ(report.parser[2].unknownMid, 1u); // the ack is not unknown
  EXPECT_EQ(report.parser[1].errors(), 0u);
  EXPECT_EQ(report.errors(), 2u);
  EXPECT_EQ(report.gapSamples, 1u); // counter 6 -> 8 on device 0
  ASSERT_EQ(table.rows(), 20u);
  EXPECT_TRUE(std::isnan(table.find("pelvis_ACCEL")->at(7, 0)));
  EXPECT_EQ(table.find("pelvis_ACCEL")->at(8, 1), value(0, 8, 1));
  EXPECT_EQ(table.find("pelvis_MAGN")->unit, "uT");
  EXPECT_FALSE(report.warnings.empty());
  std::remove(path.c_str());
}

TEST(XBusCapture, KilledMidRecordReadsUpToTheLastWholeRecord)
{
  const std::string path = tempPath("killed");
  const std::vector<imu::live::DeviceInfo> one = { { "00B40001", "pelvis", "MTi-30" } };
  std::size_t afterFive = 0;
  {
    CaptureWriter writer(path, one, 50.0, "a.u.", 0.0);
    for (int p = 0; p < 8; ++p)
    {
      const Bytes f = frameFor(0, p, static_cast<std::uint16_t>(p), false);
      writer.write(0, p * 0.02, f.data(), f.size());
      if (p == 4)
      {
        writer.flush();
        afterFive = static_cast<std::size_t>(writer.bytesWritten());
      }
    }
  }
  const Bytes whole = readFile(path);
  const std::size_t recordSize = (whole.size() - afterFive) / 3;
  // Cut inside the 6th record's data, then inside its header.
  for (std::size_t cut : { afterFive + recordSize - 3, afterFive + 5 })
  {
    writeFile(path, Bytes(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(cut)));
    CaptureReport report;
    const imu::SignalTable table = imu::xbus::readCapture(path, report);
    EXPECT_TRUE(report.cutOff);
    EXPECT_EQ(report.bytesRead, afterFive);
    ASSERT_EQ(table.rows(), 5u);
    EXPECT_EQ(table.find("pelvis_GYRO")->at(4, 2), value(0, 4, 5));
    ASSERT_FALSE(report.warnings.empty());
    EXPECT_NE(report.warnings[0].find("last whole record"), std::string::npos)
      << report.warnings[0];
    EXPECT_NE(report.warnings[0].find("byte " + std::to_string(afterFive)), std::string::npos)
      << report.warnings[0];
  }
  std::remove(path.c_str());
}

TEST(XBusCapture, DamagedFilesGiveErrorsNamingTheOffset)
{
  const std::string path = tempPath("damaged");
  const std::vector<imu::live::DeviceInfo> one = { { "00B40001", "pelvis", "MTi-30" } };
  {
    CaptureWriter writer(path, one, 100.0, "a.u.", 0.0);
  }
  const Bytes empty = readFile(path);
  const std::size_t recordsAt = empty.size();
  {
    CaptureReport report;
    EXPECT_EQ(imu::xbus::readCapture(path, report).rows(), 0u); // a capture without records
  }

  auto withRecord = [&](std::uint16_t device, double t, std::uint32_t length, std::size_t dataBytes)
  {
    Bytes b = empty;
    b.push_back(static_cast<std::uint8_t>(device & 0xFF));
    b.push_back(static_cast<std::uint8_t>(device >> 8));
    std::uint64_t bits;
    std::memcpy(&bits, &t, 8);
    for (int i = 0; i < 8; ++i)
    {
      b.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    }
    for (int i = 0; i < 4; ++i)
    {
      b.push_back(static_cast<std::uint8_t>(length >> (8 * i)));
    }
    b.insert(b.end(), dataBytes, 0x00);
    return b;
  };
  writeFile(path, withRecord(0, 0.0, 0x7FFFFFFF, 4));
  expectReadError(path, { "byte " + std::to_string(recordsAt + 10), "record length 2147483647" });
  writeFile(path, withRecord(3, 0.0, 2, 2));
  expectReadError(path, { "byte " + std::to_string(recordsAt), "device 3" });
  writeFile(path, withRecord(0, std::nan(""), 2, 2));
  expectReadError(path, { "byte " + std::to_string(recordsAt + 2), "not a finite" });
  writeFile(path, withRecord(0, 5.0e6, 2, 2));
  expectReadError(path, { "byte " + std::to_string(recordsAt + 2), "implausibly far" });
  writeFile(path, withRecord(imu::xbus::ControlDevice, 0.0, 5, 5));
  expectReadError(path, { "control record" });

  writeFile(path, { 'P', 'K', 3, 4, '\n' });
  expectReadError(path, { "byte 0", "not an XBus capture" });
  const std::string magic = "XBUSCAP 1\n";
  auto withHeader = [&](const std::string& header)
  {
    Bytes b(magic.begin(), magic.end());
    b.insert(b.end(), header.begin(), header.end());
    return b;
  };
  writeFile(path, withHeader("{\"format\": \"xbuscap\", \"version\": 1, \"rate\": 100,,}\n"));
  // The second comma is the 49th character of the header line.
  expectReadError(path, { "byte " + std::to_string(magic.size() + 48), "bad header JSON" });
  writeFile(path,
    withHeader("{\"format\":\"xbuscap\",\"version\":1,\"rate\":-5,\"sessionStart\":0,"
               "\"devices\":[{\"id\":\"a\"}]}\n"));
  expectReadError(path, { "byte 10", "\"rate\"" });
  writeFile(path,
    withHeader("{\"format\":\"xbuscap\",\"version\":1,\"rate\":100,\"sessionStart\":0,"
               "\"devices\":[{\"id\":\"a\"},{\"id\":\"b\",\"point\":\"a\"}]}\n"));
  expectReadError(path, { "two devices map to the point \"a\"" });
  writeFile(path, withHeader("{\"format\":\"xbuscap\",\"version\":1"));
  expectReadError(path, { "cut off" });
  writeFile(path, { 'X', 'B', 'U', 'S', 'C', 'A', 'P', ' ', '2', '\n' });
  expectReadError(path, { "unsupported capture version" });
  std::remove(path.c_str());

  CaptureReport report;
  EXPECT_THROW(imu::xbus::readCapture(tempPath("does_not_exist"), report), std::runtime_error);
}

TEST(XBusCapture, LossAndRejoinAreReplayed)
{
  // Device 1 is lost after packet 30 and comes back at t = 1.0 s with its
  // counter restarted: the control records let the reader anchor it by
  // arrival time (row 100) instead of dropping its packets.
  const std::string path = tempPath("rejoin");
  const std::vector<imu::live::DeviceInfo> two = { { "a", "pelvis", "" }, { "b", "sternum", "" } };
  {
    CaptureWriter writer(path, two, 100.0, "a.u.", 0.0);
    for (int p = 0; p < 150; ++p)
    {
      const Bytes f0 = frameFor(0, p, static_cast<std::uint16_t>(p), false);
      writer.write(0, p * 0.01, f0.data(), f0.size());
      if (p <= 30)
      {
        const Bytes f1 = frameFor(1, p, static_cast<std::uint16_t>(5000 + p), false);
        writer.write(1, p * 0.01, f1.data(), f1.size());
      }
      if (p == 31)
      {
        writer.mark(1, p * 0.01, true);
      }
      if (p == 100)
      {
        writer.mark(1, p * 0.01, false);
      }
      if (p >= 100)
      {
        const Bytes f1 = frameFor(1, p, static_cast<std::uint16_t>(p - 100), false);
        writer.write(1, p * 0.01, f1.data(), f1.size());
      }
    }
  }
  CaptureReport report;
  const imu::SignalTable table = imu::xbus::readCapture(path, report);
  EXPECT_EQ(report.controlRecords, 2u);
  EXPECT_EQ(report.lateSamples, 0u);
  ASSERT_EQ(table.rows(), 150u);
  const imu::Signal* acc = table.find("sternum_ACCEL");
  EXPECT_EQ(acc->at(30, 0), value(1, 30, 0));
  EXPECT_TRUE(std::isnan(acc->at(31, 0)));
  EXPECT_TRUE(std::isnan(acc->at(99, 0)));
  EXPECT_EQ(acc->at(100, 0), value(1, 100, 0));
  EXPECT_EQ(acc->at(149, 1), value(1, 149, 1));
  EXPECT_EQ(report.missingCells, 69u); // rows 31..99 of device 1
  std::remove(path.c_str());
}

TEST(XBusCapture, WriterFromSeveralThreads)
{
  const std::string path = tempPath("threads");
  std::vector<imu::live::DeviceInfo> four;
  for (int d = 0; d < 4; ++d)
  {
    four.push_back({ "dev" + std::to_string(d), "", "" });
  }
  {
    CaptureWriter writer(path, four, 200.0, "a.u.", 0.0);
    std::vector<std::thread> threads;
    for (int d = 0; d < 4; ++d)
    {
      threads.emplace_back(
        [&writer, d]
        {
          for (int p = 0; p < 500; ++p)
          {
            const Bytes f = frameFor(d, p, static_cast<std::uint16_t>(p), false);
            // Two halves per frame: records of one device stay in order.
            const std::size_t half = f.size() / 2;
            writer.write(d, 0.0, f.data(), half);
            writer.write(d, 0.0, f.data() + half, f.size() - half);
            if (p % 100 == 0)
            {
              writer.flush();
            }
          }
        });
    }
    for (auto& t : threads)
    {
      t.join();
    }
  }
  CaptureReport report;
  const imu::SignalTable table = imu::xbus::readCapture(path, report);
  EXPECT_EQ(report.errors(), 0u);
  for (int d = 0; d < 4; ++d)
  {
    EXPECT_EQ(report.samples[d], 500u);
    EXPECT_EQ(report.records[d], 1000u);
  }
  EXPECT_EQ(report.gapSamples, 0u);
  ASSERT_EQ(table.rows(), 500u);
  EXPECT_EQ(table.find("dev3_MAGN")->at(499, 2), value(3, 499, 8));
  std::remove(path.c_str());
}

TEST(XBusCapture, WriterRejectsBadArguments)
{
  const std::string dir = "/nonexistent_dir_for_imu_tests/x.xbuscap";
  try
  {
    CaptureWriter writer(dir, threeDevices(), 100.0, "a.u.");
    ADD_FAILURE() << "no error";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find(dir), std::string::npos) << e.what();
  }
  const std::string path = tempPath("args");
  EXPECT_THROW(CaptureWriter(path, {}, 100.0, "a.u."), std::invalid_argument);
  EXPECT_THROW(CaptureWriter(path, threeDevices(), 0.0, "a.u."), std::invalid_argument);
  EXPECT_THROW(CaptureWriter(path, { { "a", "p", "" }, { "b", "p", "" } }, 100.0, "a.u."),
    std::invalid_argument);
  CaptureWriter writer(path, threeDevices(), 100.0, "a.u.");
  const Bytes f = { 1, 2, 3 };
  EXPECT_THROW(writer.write(3, 0.0, f.data(), f.size()), std::invalid_argument);
  EXPECT_THROW(writer.write(0, std::nan(""), f.data(), f.size()), std::invalid_argument);
  writer.close();
  EXPECT_THROW(writer.write(0, 0.0, f.data(), f.size()), std::runtime_error);
  writer.close(); // idempotent
  std::remove(path.c_str());
}

TEST(XBusCapture, MutatedCapturesNeverCrash)
{
  // Random damage to a valid capture: reading either succeeds (decoder
  // counters and warnings tell what was skipped) or throws runtime_error
  // naming the file; nothing else, never a crash or a hang.
  const std::string path = tempPath("fuzz_source");
  writeSession(path, 40, 3);
  const Bytes clean = readFile(path);
  const std::string damaged = tempPath("fuzz");
  std::mt19937 rng(17);
  int errors = 0, reads = 0;
  for (int iter = 0; iter < 300; ++iter)
  {
    Bytes b = clean;
    const int mutations = 1 + static_cast<int>(rng() % 8);
    for (int m = 0; m < mutations; ++m)
    {
      const std::size_t at = rng() % b.size();
      switch (rng() % 4)
      {
        case 0:
          b[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
          break;
        case 1:
          b[at] = static_cast<std::uint8_t>(rng());
          break;
        case 2:
          b.erase(b.begin() + static_cast<std::ptrdiff_t>(at));
          break;
        default:
          b.resize(std::max<std::size_t>(at, 1));
          break;
      }
    }
    writeFile(damaged, b);
    CaptureReport report;
    try
    {
      const imu::SignalTable table = imu::xbus::readCapture(damaged, report);
      ++reads;
      EXPECT_LE(table.rows(), 40u + (1u << 18));
    }
    catch (const std::runtime_error& e)
    {
      ++errors;
      EXPECT_NE(std::string(e.what()).find(damaged), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(errors + reads, 300);
  EXPECT_GT(reads, 0);
  EXPECT_GT(errors, 0);
  std::remove(path.c_str());
  std::remove(damaged.c_str());
}

// Hostile captures (issue 11): bounded by what the file's own header, time
// span and bytes justify, each an error naming the byte offset instead of
// gigabytes allocated.
TEST(XBusCapture, HostileCapturesAreBoundedByTheirOwnData)
{
  auto devices = [](int n)
  {
    std::vector<imu::live::DeviceInfo> d;
    for (int i = 0; i < n; ++i)
    {
      d.push_back({ "00B4" + std::to_string(1000 + i), "p" + std::to_string(i), "MTi-30" });
    }
    return d;
  };
  // 16 devices, one sample arriving 1000 s after the session start: it used
  // to give 262,145 rows x 16 devices (1.5 GB). The empty rows before the
  // first sample are not kept; the sample keeps its time.
  const std::string late = tempPath("late");
  {
    CaptureWriter w(late, devices(16), 100.0, "a.u.", 0.0);
    const Bytes f = frameFor(3, 0, 7, false);
    w.write(3, 1000.0, f.data(), f.size());
  }
  CaptureReport report;
  imu::SignalTable t = imu::xbus::readCapture(late, report);
  EXPECT_LE(t.rows(), 102u) << "rows for one sample";
  ASSERT_GE(t.rows(), 1u);
  EXPECT_NEAR(t.time.back(), 1000.0, 0.011);
  const auto& acc =
    t.signals[0].values; // p3's ACCEL is the first signal (the only device that sent)
  EXPECT_EQ(acc[(t.rows() - 1) * 3], value(3, 0, 0));
  std::remove(late.c_str());

  // 200 devices whose few records spread over 1000 s (2.8 KB): more cells
  // than the bytes can fill.
  const std::string sparse = tempPath("sparse");
  {
    CaptureWriter w(sparse, devices(200), 100.0, "a.u.", 0.0);
    for (int d = 0; d < 20; ++d)
    {
      const Bytes f = frameFor(d, 0, 1, false);
      w.write(d, d * 50.0, f.data(), f.size());
    }
  }
  expectReadError(sparse, { "byte ", "arrival times span", "more than the", "damaged capture" });
  std::remove(sparse.c_str());

  // A packet counter jumping +32768 per frame while frames arrive 10 ms apart:
  // it used to claim 32768 rows per frame (3.5 GB for 11.8 KB).
  const std::string jumps = tempPath("jumps");
  {
    CaptureWriter w(jumps, devices(1), 100.0, "a.u.", 0.0);
    for (int p = 0; p < 200; ++p)
    {
      const Bytes f = frameFor(0, p, static_cast<std::uint16_t>(p * 32768u), false);
      w.write(0, 0.01 * p, f.data(), f.size());
    }
  }
  expectReadError(
    jumps, { "byte ", "packet counter jumps 32768 samples ahead", "damaged capture" });
  std::remove(jumps.c_str());

  // A real gap (the device silent for 5 s, counter on by 500) is fine.
  const std::string gap = tempPath("gap");
  {
    CaptureWriter w(gap, devices(1), 100.0, "a.u.", 0.0);
    for (int p = 0; p < 10; ++p)
    {
      const int k = p < 5 ? p : p + 495;
      const Bytes f = frameFor(0, k, static_cast<std::uint16_t>(k), false);
      w.write(0, 0.01 * k, f.data(), f.size());
    }
  }
  t = imu::xbus::readCapture(gap, report);
  EXPECT_EQ(t.rows(), 505u);
  EXPECT_EQ(report.gapSamples, 495u);
  std::remove(gap.c_str());

  // Header: an implausible rate, a NUL byte in a device id.
  const std::string bad = tempPath("badheader");
  auto header = [&](const std::string& h)
  {
    const std::string text = "XBUSCAP 1\n" + h + "\n";
    writeFile(bad, Bytes(text.begin(), text.end()));
  };
  header("{\"format\":\"xbuscap\",\"version\":1,\"rate\":1e300,\"sessionStart\":0,\"devices\":[{"
         "\"id\":\"a\"}]}");
  expectReadError(bad, { "byte 10", "[0.001, 10000]" });
  header("{\"format\":\"xbuscap\",\"version\":1,\"rate\":100,\"sessionStart\":0,"
         "\"devices\":[{\"id\":\"a\\u0000b\"},{\"id\":\"a\\u0000c\"}]}");
  expectReadError(bad, { "control character" });
  header("{\"format\":\"xbuscap\",\"version\":1,\"rate\":100,\"rate\":50,\"sessionStart\":0,"
         "\"devices\":[{\"id\":\"a\"}]}");
  expectReadError(bad, { "appears twice" });
  std::remove(bad.c_str());

  // A FIFO named like a capture: refused at once (opening it would block).
  const std::string fifo = tempPath("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto f = std::async(std::launch::async,
    [&]
    {
      CaptureReport r;
      try
      {
        imu::xbus::readCapture(fifo, r);
      }
      catch (const std::runtime_error& e)
      {
        return std::string(e.what());
      }
      return std::string("(no error)");
    });
  ASSERT_EQ(f.wait_for(std::chrono::seconds(10)), std::future_status::ready)
    << "reading a FIFO hung";
  EXPECT_NE(f.get().find("is a FIFO (named pipe), not a file"), std::string::npos);
  std::remove(fifo.c_str());
}
