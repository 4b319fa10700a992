// SPDX-License-Identifier: BSD-3-Clause
// The live Assembler (imu/live/Live.h): rows by arrival and packet counter. Each
// sample carries values that encode (device, row), so the expected content of
// every cell follows from the test's own bookkeeping.
#include "imu/live/Live.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <vector>

using imu::live::Assembler;
using imu::live::Sample;

namespace
{

/// A sample whose acc/gyr/mag values identify device and tag.
Sample makeSample(
  int device, double hostTime, std::uint32_t counter, double tag, bool withCounter = true)
{
  Sample s;
  s.device = device;
  s.hostTime = hostTime;
  s.hasCounter = withCounter;
  s.counter = counter;
  s.hasAcc = s.hasGyr = s.hasMag = true;
  s.acc = { { tag, double(device), 1 } };
  s.gyr = { { tag, double(device), 2 } };
  s.mag = { { tag, double(device), 3 } };
  return s;
}

bool missing(const Assembler::Row& row, int device)
{
  for (double v : row.data[static_cast<std::size_t>(device)])
  {
    if (!std::isnan(v))
    {
      return false;
    }
  }
  return true;
}

double tagOf(const Assembler::Row& row, int device)
{
  return row.data[static_cast<std::size_t>(device)][0];
}

void expectConsecutive(const std::vector<Assembler::Row>& rows, std::int64_t first)
{
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    ASSERT_EQ(rows[i].index, first + static_cast<std::int64_t>(i));
  }
}

} // namespace

TEST(LiveAssembler, ThreeDevicesCounterWrap)
{
  // 100 Hz, session starts at t = 50 s; all devices arrive at t = 50 (row 0).
  // Counters start near the top of 16 bits and wrap 65535 -> 0.
  Assembler a(3, 100.0, 50.0, 1000);
  const std::uint32_t first[3] = { 65530, 65533, 100 };
  std::vector<Assembler::Row> rows;
  for (int i = 0; i < 20; ++i)
  {
    for (int d = 0; d < 3; ++d)
    {
      a.add(makeSample(d, 50.0 + i * 0.01, (first[d] + i) % 65536, 1000.0 * d + i));
    }
    a.takeCompleted(rows);
    // Row i is complete as soon as all three passed it.
    ASSERT_EQ(rows.size(), static_cast<std::size_t>(i + 1));
  }
  expectConsecutive(rows, 0);
  for (int i = 0; i < 20; ++i)
  {
    for (int d = 0; d < 3; ++d)
    {
      EXPECT_EQ(tagOf(rows[i], d), 1000.0 * d + i);
      EXPECT_EQ(rows[i].data[d][1], d);
      EXPECT_EQ(rows[i].data[d][5], 2.0);
      EXPECT_EQ(rows[i].data[d][8], 3.0);
      EXPECT_TRUE(std::isnan(rows[i].quat[d][0])); // no orientation sent
    }
  }
  EXPECT_EQ(a.gapSamples(), 0u);
  EXPECT_EQ(a.missingCells(), 0u);
  EXPECT_EQ(a.lateSamples(), 0u);
  std::vector<Assembler::Row> rest;
  EXPECT_EQ(a.flush(rest), 0u);
}

TEST(LiveAssembler, GapOfFiveLeavesFiveMissingRows)
{
  Assembler a(3, 100.0, 0.0, 1000);
  std::vector<Assembler::Row> rows;
  for (int i = 0; i < 30; ++i)
  {
    for (int d = 0; d < 3; ++d)
    {
      if (d == 1 && i >= 10 && i < 15)
      {
        continue; // packets 10..14 of device 1 lost
      }
      a.add(makeSample(d, i * 0.01, static_cast<std::uint32_t>(65520 + i) % 65536, i));
    }
  }
  a.takeCompleted(rows);
  a.flush(rows);
  ASSERT_EQ(rows.size(), 30u);
  expectConsecutive(rows, 0);
  int missingRows = 0;
  for (int i = 0; i < 30; ++i)
  {
    EXPECT_EQ(tagOf(rows[i], 0), i);
    EXPECT_EQ(tagOf(rows[i], 2), i);
    if (i >= 10 && i < 15)
    {
      EXPECT_TRUE(missing(rows[i], 1)) << i;
      ++missingRows;
    }
    else
    {
      EXPECT_EQ(tagOf(rows[i], 1), i) << i; // after the gap, back on its row
    }
  }
  EXPECT_EQ(missingRows, 5);
  EXPECT_EQ(a.gapSamples(), 5u);
  EXPECT_EQ(a.missingCells(), 5u);
}

TEST(LiveAssembler, DeviceJoiningTwoSecondsLate)
{
  // 100 Hz, maxLag 50 rows. Devices 0 and 1 from t = 0; device 2 arrives
  // at t = 2 s (row 200) with its own counter base 777.
  Assembler a(3, 100.0, 1000.0, 50);
  std::vector<Assembler::Row> rows;
  for (int i = 0; i < 300; ++i)
  {
    for (int d = 0; d < 2; ++d)
    {
      a.add(makeSample(d, 1000.0 + i * 0.01, static_cast<std::uint32_t>(i), i));
    }
    if (i >= 200)
    {
      a.add(makeSample(2, 1000.0 + i * 0.01, static_cast<std::uint32_t>(777 + i - 200), i));
    }
    a.takeCompleted(rows);
    if (i == 199)
    {
      // Device 2 not there yet: rows only complete by the lag bound,
      // r < newest - maxLag = 199 - 50.
      EXPECT_EQ(rows.size(), 149u);
    }
  }
  a.flush(rows);
  ASSERT_EQ(rows.size(), 300u);
  expectConsecutive(rows, 0);
  for (int i = 0; i < 300; ++i)
  {
    EXPECT_EQ(tagOf(rows[i], 0), i);
    if (i < 200)
    {
      EXPECT_TRUE(missing(rows[i], 2)) << i;
    }
    else
    {
      EXPECT_EQ(tagOf(rows[i], 2), i) << i;
    }
  }
  EXPECT_EQ(a.missingCells(), 200u);
  EXPECT_EQ(a.lateSamples(), 0u);
  EXPECT_EQ(a.gapSamples(), 0u);
}

TEST(LiveAssembler, LostDeviceIsNotWaitedForAndRejoins)
{
  // No lag bound (negative): only completion by every active device.
  Assembler a(2, 100.0, 0.0, -1);
  std::vector<Assembler::Row> rows;
  for (int i = 0; i <= 100; ++i)
  {
    a.add(makeSample(0, i * 0.01, static_cast<std::uint32_t>(i), i));
    if (i <= 50)
    {
      a.add(makeSample(1, i * 0.01, static_cast<std::uint32_t>(i), i));
    }
  }
  a.takeCompleted(rows);
  EXPECT_EQ(rows.size(), 51u); // rows 0..50: device 1 has not passed 51
  a.setLost(1, true);
  a.takeCompleted(rows);
  ASSERT_EQ(rows.size(), 101u); // no longer waiting
  expectConsecutive(rows, 0);
  EXPECT_TRUE(missing(rows[60], 1));
  // Back at t = 1.20 s with its counter restarted at 0: anchored by arrival.
  a.setLost(1, false);
  for (int i = 101; i <= 130; ++i)
  {
    a.add(makeSample(0, i * 0.01, static_cast<std::uint32_t>(i), i));
    if (i >= 120)
    {
      a.add(makeSample(1, i * 0.01, static_cast<std::uint32_t>(i - 120), i));
    }
  }
  a.takeCompleted(rows);
  ASSERT_EQ(rows.size(), 131u);
  expectConsecutive(rows, 0);
  for (int i = 101; i <= 130; ++i)
  {
    if (i < 120)
    {
      EXPECT_TRUE(missing(rows[i], 1)) << i;
    }
    else
    {
      EXPECT_EQ(tagOf(rows[i], 1), i) << i;
    }
  }
  EXPECT_EQ(a.missingCells(), 50u + 19u); // rows 51..100 and 101..119
  EXPECT_EQ(a.lateSamples(), 0u);
}

TEST(LiveAssembler, MaxLagForcesCompletionAndLateSamplesAreDropped)
{
  Assembler a(2, 100.0, 0.0, 10);
  std::vector<Assembler::Row> rows;
  for (int i = 0; i < 4; ++i)
  {
    a.add(makeSample(1, i * 0.01, static_cast<std::uint32_t>(i), i));
  }
  for (int i = 0; i < 100; ++i)
  {
    a.add(makeSample(0, i * 0.01, static_cast<std::uint32_t>(i), i));
  }
  a.takeCompleted(rows);
  // Newest row 99: rows r < 99 - 10 = 89 complete without device 1.
  ASSERT_EQ(rows.size(), 89u);
  EXPECT_EQ(tagOf(rows[3], 1), 3);
  EXPECT_TRUE(missing(rows[4], 1));
  // Device 1 resumes with counter 4 (row 4, long handed out): dropped.
  a.add(makeSample(1, 0.04, 4, 4));
  EXPECT_EQ(a.lateSamples(), 1u);
  // ... and keeps following its counter: 85 more samples (rows 5..89) of
  // which rows 5..88 are late and row 89 is still open.
  for (int i = 5; i <= 89; ++i)
  {
    a.add(makeSample(1, i * 0.01, static_cast<std::uint32_t>(i), i));
  }
  EXPECT_EQ(a.lateSamples(), 1u + 84u);
  a.flush(rows);
  ASSERT_EQ(rows.size(), 100u);
  expectConsecutive(rows, 0);
  EXPECT_EQ(tagOf(rows[89], 1), 89);
  EXPECT_TRUE(missing(rows[90], 1));
  // Missing device-1 cells: rows 4..88 (85) and 90..99 (10).
  EXPECT_EQ(a.missingCells(), 95u);
}

TEST(LiveAssembler, DuplicatesCountAsLateAndCounterRestartReanchors)
{
  Assembler a(1, 10.0, 0.0, 100);
  std::vector<Assembler::Row> rows;
  a.add(makeSample(0, 0.0, 500, 0));
  a.add(makeSample(0, 0.1, 501, 1));
  a.add(makeSample(0, 0.1, 501, 99)); // repeated counter
  EXPECT_EQ(a.lateSamples(), 1u);
  a.add(makeSample(0, 0.2, 502, 2));
  a.takeCompleted(rows);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(tagOf(rows[1], 0), 1); // the first copy kept
  EXPECT_EQ(tagOf(rows[2], 0), 2);
  // The device restarts its counter at 0 at t = 1.0 s without being reported
  // lost: 8 backwards counters are dropped, the 9th is anchored by arrival.
  for (int k = 0; k < 9; ++k)
  {
    a.add(makeSample(0, 1.0 + 0.1 * k, static_cast<std::uint32_t>(k), 100 + k));
  }
  EXPECT_EQ(a.lateSamples(), 1u + 8u);
  a.flush(rows);
  // Row of arrival t = 1.8 s at 10 Hz = 18.
  ASSERT_EQ(rows.size(), 19u);
  expectConsecutive(rows, 0);
  EXPECT_EQ(tagOf(rows[18], 0), 108);
}

TEST(LiveAssembler, SamplesWithoutCountersTakeConsecutiveRows)
{
  Assembler a(2, 50.0, 0.0, 1000);
  std::vector<Assembler::Row> rows;
  // Device 1 arrives at t = 0.1 s = row 5.
  for (int i = 0; i < 10; ++i)
  {
    a.add(makeSample(0, 0.0 + i * 0.02, 0, i, false));
    a.add(makeSample(1, 0.1 + i * 0.02, 0, 5 + i, false));
  }
  a.flush(rows);
  ASSERT_EQ(rows.size(), 15u);
  for (int i = 0; i < 10; ++i)
  {
    EXPECT_EQ(tagOf(rows[i], 0), i);
    EXPECT_EQ(tagOf(rows[5 + i], 1), 5 + i);
  }
  EXPECT_TRUE(missing(rows[4], 1));
  EXPECT_TRUE(missing(rows[10], 0));
  EXPECT_EQ(a.missingCells(), 10u);
  EXPECT_THROW(a.add(makeSample(2, 0, 0, 0)), std::out_of_range);
  EXPECT_THROW(Assembler(1, 0.0, 0.0, 1), std::invalid_argument);
}

TEST(LiveAssembler, EventKindNamesAndClock)
{
  EXPECT_STREQ(imu::live::eventKindName(imu::live::Event::Kind::DeviceLost), "DeviceLost");
  EXPECT_STREQ(imu::live::eventKindName(imu::live::Event::Kind::Timeout), "Timeout");
  EXPECT_STREQ(imu::live::eventKindName(imu::live::Event::Kind::PacketError), "PacketError");
  const double t0 = imu::live::hostNow();
  const double t1 = imu::live::hostNow();
  EXPECT_GE(t1, t0); // steady clock never goes back
}

TEST(LiveAssembler, RandomSessionsKeepEverySampleAtMostOnce)
{
  // Random counters (steps, gaps, repeats, restarts, wraps at small moduli),
  // losses and rejoins, completion at random moments. Whatever happens: the
  // rows handed out are consecutive from 0, every sample lands at most once
  // and only in its own device's cells, and every sample not placed was
  // counted late.
  std::mt19937 rng(99);
  for (int session = 0; session < 200; ++session)
  {
    const int devices = 1 + static_cast<int>(rng() % 5);
    const std::int64_t lags[] = { -1, 0, 5, 50 };
    const std::int64_t lag = lags[rng() % 4];
    const std::uint32_t moduli[] = { 65536, 256, 0 };
    const std::uint32_t modulo = moduli[rng() % 3];
    Assembler a(devices, 100.0, 10.0, lag);
    std::vector<std::uint32_t> counter(static_cast<std::size_t>(devices));
    std::vector<bool> lost(static_cast<std::size_t>(devices), false);
    for (auto& c : counter)
    {
      c = static_cast<std::uint32_t>(rng());
    }
    std::vector<Assembler::Row> rows;
    std::uint64_t added = 0;
    double t = 10.0 + (rng() % 100) * 0.01;
    for (int step = 0; step < 600; ++step)
    {
      const int d = static_cast<int>(rng() % static_cast<unsigned>(devices));
      const unsigned what = rng() % 100;
      if (what < 2)
      {
        lost[d] = !lost[d];
        a.setLost(d, lost[d]);
        continue;
      }
      std::uint32_t& c = counter[static_cast<std::size_t>(d)];
      if (what < 8)
      {
        c += 2 + rng() % 20; // a gap
      }
      else if (what < 11)
      {
        c -= rng() % 3; // a repeat or an older packet
      }
      else if (what < 12)
      {
        c = rng() % 5; // a restart
      }
      else
      {
        c += 1;
      }
      if (modulo != 0)
      {
        c %= modulo;
      }
      Sample s = makeSample(d, t, c, static_cast<double>(added), rng() % 10 != 0);
      s.counterModulo = modulo;
      a.add(s);
      ++added;
      t += (rng() % 3) * 0.005;
      if (rng() % 10 == 0)
      {
        a.takeCompleted(rows);
      }
    }
    a.flush(rows);
    ASSERT_NO_FATAL_FAILURE(expectConsecutive(rows, 0));
    std::vector<int> seen(added, 0);
    std::uint64_t placed = 0;
    for (const auto& row : rows)
    {
      for (int d = 0; d < devices; ++d)
      {
        if (missing(row, d))
        {
          continue;
        }
        const double tag = tagOf(row, d);
        ASSERT_GE(tag, 0.0);
        ASSERT_LT(tag, static_cast<double>(added));
        ASSERT_EQ(row.data[d][1], d); // in its own device's cells
        ASSERT_EQ(++seen[static_cast<std::size_t>(tag)], 1) << "sample placed twice";
        ++placed;
      }
    }
    EXPECT_EQ(placed + a.lateSamples(), added) << "session " << session;
  }
}

// A 16-bit packet counter jumping 32768 per packet (a damaged or hostile
// device) used to claim 32768 missing rows per packet: a step is a gap only
// when the arrival times allow it (issue 11).
TEST(LiveAssembler, CounterStepsAreJudgedAgainstTheArrivalTimes)
{
  Assembler a(1, 100.0, 0.0, 100);
  std::vector<Assembler::Row> rows;
  for (int i = 0; i < 200; ++i)
  {
    Sample s = makeSample(0, i * 0.01, static_cast<std::uint32_t>(i * 32768u) % 65536, i);
    s.counterModulo = 65536; // XBus's 16-bit counter: the old 2^16 step guard could never fire
    a.add(s);
    a.takeCompleted(rows);
  }
  a.flush(rows);
  EXPECT_LT(rows.size(), 400u) << "rows claimed by the counter";
  EXPECT_EQ(a.gapSamples(), 0u);
  // A real gap: 5 s without samples, the counter on by 500.
  Assembler b(1, 100.0, 0.0, 100);
  rows.clear();
  for (int i = 0; i < 10; ++i)
  {
    const int k = i < 5 ? i : i + 495;
    b.add(makeSample(0, k * 0.01, static_cast<std::uint32_t>(k), k));
  }
  b.flush(rows);
  EXPECT_EQ(rows.size(), 505u);
  EXPECT_EQ(b.gapSamples(), 495u);
  // The same gap in a stream replayed 20 times faster than real time: 0.25 s
  // of host time, still a gap, not a restart (Driver::timeScale).
  Assembler c(1, 100.0, 0.0, 100);
  c.setTimeScale(20.0);
  rows.clear();
  for (int i = 0; i < 10; ++i)
  {
    const int k = i < 5 ? i : i + 495;
    c.add(makeSample(0, k * 0.01 / 20.0, static_cast<std::uint32_t>(k), k));
  }
  c.flush(rows);
  EXPECT_EQ(rows.size(), 505u);
  EXPECT_EQ(c.gapSamples(), 495u);
  EXPECT_THROW(c.setTimeScale(0.0), std::invalid_argument);
}

// The bound on waiting cells (a file reader's "what the bytes can fill"): 4 devices and 100
// cells allow 25 open rows. Device 0 runs ahead of the others by its counter; row 24 (25 rows
// waiting) is placed, row 25 (26 rows, 104 cells) is refused with a length_error naming the
// bound, and nothing is placed for it.
TEST(LiveAssembler, RowsBeyondThePendingCellBoundAreRefused)
{
  Assembler a(4, 100.0, 0.0, 1000);
  a.setMaxPendingCells(100);
  EXPECT_EQ(a.maxPendingCells(), 100u);
  a.add(makeSample(0, 0.0, 0, 0.0));
  a.add(makeSample(0, 0.24, 24, 24.0)); // counter step 24: rows 1..23 missing, row 24 placed
  try
  {
    a.add(makeSample(0, 0.25, 25, 25.0));
    FAIL() << "a 26th waiting row of 4 devices (104 cells) was accepted";
  }
  catch (const std::length_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("26 rows of 4 devices"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("100 cells"), std::string::npos) << e.what();
  }
  std::vector<Assembler::Row> rows;
  a.flush(rows);
  ASSERT_EQ(rows.size(), 25u);
  EXPECT_EQ(tagOf(rows[24], 0), 24.0);
}
