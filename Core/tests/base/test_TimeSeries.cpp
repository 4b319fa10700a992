// SPDX-License-Identifier: BSD-3-Clause
// Expected values below are worked out by hand from the sample values (the
// comments show the arithmetic), never by calling the code under test.
#include "imu/base/TimeSeries.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();
}

TEST(TimeSeries, LowerIndexUniformAndClamped)
{
  const std::vector<double> t = { 0.0, 0.5, 1.0, 1.5, 2.0 };
  EXPECT_EQ(imu::lowerIndex(t, -3.0), 0u); // before the first sample
  EXPECT_EQ(imu::lowerIndex(t, 0.0), 0u);
  EXPECT_EQ(imu::lowerIndex(t, 0.49), 0u);
  EXPECT_EQ(imu::lowerIndex(t, 0.5), 1u); // exactly on a sample: that sample
  EXPECT_EQ(imu::lowerIndex(t, 1.2), 2u);
  EXPECT_EQ(imu::lowerIndex(t, 1.99), 3u);
  EXPECT_EQ(imu::lowerIndex(t, 2.0), 3u); // last sample: clamped to n-2
  EXPECT_EQ(imu::lowerIndex(t, 100.0), 3u);
  EXPECT_EQ(imu::lowerIndex(t, kNaN), 0u);
  EXPECT_EQ(imu::lowerIndex({}, 1.0), 0u);
  EXPECT_EQ(imu::lowerIndex({ 4.0 }, 5.0), 0u);
}

TEST(TimeSeries, LowerIndexNonUniformMatchesLinearScan)
{
  // Irregular stamps (jittered sampling); compare the binary search with the
  // definition "largest i with t[i] <= x" evaluated by a plain scan.
  const std::vector<double> t = { 0.0, 0.013, 0.02, 0.041, 0.05, 0.09, 0.1001, 0.2, 0.35 };
  for (double x = -0.05; x < 0.4; x += 0.0007)
  {
    std::size_t expected = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
    {
      if (t[i] <= x)
      {
        expected = i;
      }
    }
    if (expected > t.size() - 2)
    {
      expected = t.size() - 2;
    }
    ASSERT_EQ(imu::lowerIndex(t, x), expected) << "x = " << x;
  }
}

TEST(TimeSeries, InterpolateHandComputed)
{
  // Two components, samples at t = 0, 1, 3 (non-uniform):
  //   row 0: (0, 10)   row 1: (2, 20)   row 2: (8, -40)
  const std::vector<double> t = { 0.0, 1.0, 3.0 };
  const std::vector<double> v = { 0.0, 10.0, 2.0, 20.0, 8.0, -40.0 };
  double out[2];

  ASSERT_TRUE(imu::interpolate(t, v, 2, 0.25, out));
  EXPECT_DOUBLE_EQ(out[0], 0.5);  // 0 + 0.25 * (2 - 0)
  EXPECT_DOUBLE_EQ(out[1], 12.5); // 10 + 0.25 * (20 - 10)

  ASSERT_TRUE(imu::interpolate(t, v, 2, 2.5, out));
  // w = (2.5 - 1) / (3 - 1) = 0.75
  EXPECT_DOUBLE_EQ(out[0], 6.5);   // 2 + 0.75 * 6
  EXPECT_DOUBLE_EQ(out[1], -25.0); // 20 + 0.75 * (-60)

  ASSERT_TRUE(imu::interpolate(t, v, 2, 1.0, out)); // exactly a sample
  EXPECT_EQ(out[0], 2.0);
  EXPECT_EQ(out[1], 20.0);
}

TEST(TimeSeries, InterpolateClampsAtTheEnds)
{
  const std::vector<double> t = { 1.0, 2.0, 4.0 };
  const std::vector<double> v = { 5.0, 7.0, -1.0 };
  double out;
  ASSERT_TRUE(imu::interpolate(t, v, 1, -10.0, &out));
  EXPECT_EQ(out, 5.0);
  ASSERT_TRUE(imu::interpolate(t, v, 1, 1.0, &out));
  EXPECT_EQ(out, 5.0);
  ASSERT_TRUE(imu::interpolate(t, v, 1, 4.0, &out));
  EXPECT_EQ(out, -1.0);
  ASSERT_TRUE(imu::interpolate(t, v, 1, 1e9, &out));
  EXPECT_EQ(out, -1.0);
  ASSERT_TRUE(imu::interpolate(t, v, 1, 3.0, &out));
  EXPECT_DOUBLE_EQ(out, 3.0); // 7 + 0.5 * (-8)
  // A single sample is valid everywhere.
  ASSERT_TRUE(imu::interpolate({ 2.0 }, { 9.0 }, 1, 0.0, &out));
  EXPECT_EQ(out, 9.0);
}

TEST(TimeSeries, InterpolateNaNHandling)
{
  // Row 1 has a NaN component; rows 0, 2, 3 are valid.
  const std::vector<double> t = { 0.0, 1.0, 2.0, 3.0 };
  const std::vector<double> v = { 0.0, 0.0, kNaN, 1.0, 4.0, 4.0, 6.0, 8.0 };
  double out[2];
  // Between a valid and a NaN sample: invalid, output NaN.
  EXPECT_FALSE(imu::interpolate(t, v, 2, 0.5, out));
  EXPECT_TRUE(std::isnan(out[0]) && std::isnan(out[1]));
  EXPECT_FALSE(imu::interpolate(t, v, 2, 1.5, out));
  EXPECT_FALSE(imu::interpolate(t, v, 2, 1.0, out)); // the NaN sample itself
  // Exactly at a valid sample next to the NaN one: only that sample counts.
  ASSERT_TRUE(imu::interpolate(t, v, 2, 0.0, out));
  EXPECT_EQ(out[0], 0.0);
  ASSERT_TRUE(imu::interpolate(t, v, 2, 2.0, out));
  EXPECT_EQ(out[0], 4.0);
  EXPECT_EQ(out[1], 4.0);
  // Between two valid samples after the gap.
  ASSERT_TRUE(imu::interpolate(t, v, 2, 2.25, out));
  EXPECT_DOUBLE_EQ(out[0], 4.5); // 4 + 0.25 * 2
  EXPECT_DOUBLE_EQ(out[1], 5.0); // 4 + 0.25 * 4
  // Infinity counts as invalid too.
  const std::vector<double> inf = { 1.0, std::numeric_limits<double>::infinity() };
  double one;
  EXPECT_FALSE(imu::interpolate({ 0.0, 1.0 }, inf, 1, 0.5, &one));
  EXPECT_TRUE(imu::interpolate({ 0.0, 1.0 }, inf, 1, 0.0, &one));
}

TEST(TimeSeries, InterpolateRejectsBadShapes)
{
  double out[3] = { 1.0, 1.0, 1.0 };
  EXPECT_FALSE(imu::interpolate({}, std::vector<double>{}, 1, 0.0, out));
  EXPECT_FALSE(imu::interpolate({ 0.0 }, static_cast<const double*>(nullptr), 1, 0.0, out));
  EXPECT_FALSE(
    imu::interpolate({ 0.0, 1.0 }, { 1.0, 2.0, 3.0 }, 3, 0.5, out)); // 3 values, 2 rows x 3
  EXPECT_TRUE(std::isnan(out[0]));
  EXPECT_FALSE(imu::interpolate({ 0.0 }, { 1.0 }, 0, 0.5, out));
}

TEST(TimeSeries, RepeatedTimeStamps)
{
  // t = 0, 1, 1, 2 with values 0, 10, 20, 30: a step at t = 1.
  const std::vector<double> t = { 0.0, 1.0, 1.0, 2.0 };
  const std::vector<double> v = { 0.0, 10.0, 20.0, 30.0 };
  double out;
  ASSERT_TRUE(imu::interpolate(t, v, 1, 0.5, &out));
  EXPECT_DOUBLE_EQ(out, 5.0);
  ASSERT_TRUE(imu::interpolate(t, v, 1, 1.0, &out)); // the later of the two
  EXPECT_EQ(out, 20.0);
  ASSERT_TRUE(imu::interpolate(t, v, 1, 1.5, &out));
  EXPECT_DOUBLE_EQ(out, 25.0);
  // All stamps equal: the last row once x reaches them, else the first.
  ASSERT_TRUE(imu::interpolate({ 3.0, 3.0 }, { 1.0, 2.0 }, 1, 3.0, &out));
  EXPECT_EQ(out, 2.0);
  ASSERT_TRUE(imu::interpolate({ 3.0, 3.0 }, { 1.0, 2.0 }, 1, 2.0, &out));
  EXPECT_EQ(out, 1.0);
}

TEST(TimeSeries, NearestFiniteRow)
{
  // 1 component, rows: NaN, 1, NaN, NaN, 4, NaN
  const std::vector<double> v = { kNaN, 1.0, kNaN, kNaN, 4.0, kNaN };
  std::size_t row = 99;
  ASSERT_TRUE(imu::nearestFiniteRow(v.data(), 1, 6, 3, row));
  EXPECT_EQ(row, 1u); // at or before first
  ASSERT_TRUE(imu::nearestFiniteRow(v.data(), 1, 6, 5, row));
  EXPECT_EQ(row, 4u);
  ASSERT_TRUE(imu::nearestFiniteRow(v.data(), 1, 6, 0, row));
  EXPECT_EQ(row, 1u); // none before: the next one after
  ASSERT_TRUE(imu::nearestFiniteRow(v.data(), 1, 6, 1000, row));
  EXPECT_EQ(row, 4u); // `from` past the end is clamped
  row = 99;
  const double allNaN[] = { kNaN, kNaN };
  EXPECT_FALSE(imu::nearestFiniteRow(allNaN, 1, 2, 1, row));
  EXPECT_EQ(row, 99u);
  const double rows[] = { 1.0, kNaN, 2.0, 3.0, 4.0, 5.0 };
  EXPECT_FALSE(imu::rowIsFinite(rows, 3, 0));
  EXPECT_TRUE(imu::rowIsFinite(rows, 3, 1));
  EXPECT_FALSE(imu::rowIsFinite(nullptr, 3, 0));
}

TEST(TimeSeries, CheckTimeColumn)
{
  EXPECT_EQ(imu::checkTimeColumn({}), "");
  EXPECT_EQ(imu::checkTimeColumn({ 0.0, 0.0, 0.5 }), "");
  EXPECT_NE(imu::checkTimeColumn({ 0.0, 1.0, 0.5 }).find("row 2"), std::string::npos);
  EXPECT_NE(imu::checkTimeColumn({ 0.0, kNaN }).find("row 1"), std::string::npos);
  EXPECT_NE(imu::checkTimeColumn({ -std::numeric_limits<double>::infinity() }).find("row 0"),
    std::string::npos);
}

TEST(TimeSeries, DecimateTimes)
{
  std::vector<double> t(11);
  for (int i = 0; i <= 10; ++i)
  {
    t[i] = 0.1 * i;
  }
  EXPECT_EQ(imu::decimateTimes(t, 11), t);
  EXPECT_EQ(imu::decimateTimes(t, 50), t);
  EXPECT_TRUE(imu::decimateTimes(t, 0).empty());
  EXPECT_EQ(imu::decimateTimes(t, 1), std::vector<double>{ t[0] });
  // 11 rows into 6: every second row, rows 0, 2, 4, 6, 8, 10.
  EXPECT_EQ(imu::decimateTimes(t, 6), (std::vector<double>{ t[0], t[2], t[4], t[6], t[8], t[10] }));
  // 11 rows into 3: rows 0, 5, 10.
  EXPECT_EQ(imu::decimateTimes(t, 3), (std::vector<double>{ t[0], t[5], t[10] }));
  EXPECT_EQ(imu::decimateTimes(t, 2), (std::vector<double>{ t[0], t[10] }));

  // A long column: bounded, first and last kept, strictly increasing.
  std::vector<double> big(100001);
  for (std::size_t i = 0; i < big.size(); ++i)
  {
    big[i] = 0.01 * static_cast<double>(i);
  }
  const auto d = imu::decimateTimes(big, 3000);
  ASSERT_EQ(d.size(), 3000u);
  EXPECT_EQ(d.front(), big.front());
  EXPECT_EQ(d.back(), big.back());
  for (std::size_t k = 1; k < d.size(); ++k)
  {
    ASSERT_LT(d[k - 1], d[k]);
  }
}
