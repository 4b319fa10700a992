// SPDX-License-Identifier: BSD-3-Clause
// Gap filling against analytic references: a not-a-knot cubic spline reproduces any
// cubic polynomial exactly; a marker on a rigid body moving by a known rotation and
// translation is carried exactly by its cluster; what is not filled is reported.
#include "imu/base/Error.h"
#include "imu/optical/GapFill.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <vector>

using namespace imu;
using namespace imu::optical;

namespace
{
const double kNaN = std::nan("");

/// A rigid body: rotation about a tilted axis by 1.5 t rad and a translation; marker m at
/// its local position.
Eigen::Vector3d rigid(int m, double t)
{
  const Eigen::Vector3d local[5] = { { 0.1, 0, 0 }, { 0, 0.12, 0 }, { 0, 0, 0.08 },
    { 0.05, 0.05, 0.02 }, { -0.07, 0.03, 0.04 } };
  const Eigen::Matrix3d R =
    Eigen::AngleAxisd(1.5 * t, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return R * local[m] + Eigen::Vector3d(0.3 * t, 1.0 + 0.1 * std::sin(2 * t), 0.9);
}

SignalTable rigidTable(double rate, double seconds)
{
  SignalTable t;
  const std::size_t n = static_cast<std::size_t>(seconds * rate);
  for (std::size_t i = 0; i < n; ++i)
  {
    t.time.push_back(double(i) / rate);
  }
  for (int m = 0; m < 5; ++m)
  {
    Signal& s = t.addSignal("M" + std::to_string(m), "POS", "m", { "x", "y", "z" });
    for (std::size_t i = 0; i < n; ++i)
    {
      const Eigen::Vector3d p = rigid(m, t.time[i]);
      for (int c = 0; c < 3; ++c)
      {
        s.at(i, c) = p[c];
      }
    }
  }
  return t;
}

void blank(Signal& s, std::size_t from, std::size_t to)
{
  for (std::size_t r = from; r < to; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      s.at(r, c) = kNaN;
    }
  }
}
} // namespace

TEST(GapFill, SplineReproducesACubicExactly)
{
  std::vector<double> x = { 0.0, 0.1, 0.25, 0.3, 0.5, 0.55, 0.9 }, y;
  auto f = [](double t) { return 2.0 - 3.0 * t + 0.5 * t * t + 4.0 * t * t * t; };
  for (double t : x)
  {
    y.push_back(f(t));
  }
  const std::vector<double> at = { 0.05, 0.33, 0.7, 0.89 };
  const std::vector<double> v = cubicSpline(x, y, at);
  for (std::size_t k = 0; k < at.size(); ++k)
  {
    EXPECT_NEAR(v[k], f(at[k]), 1e-12);
  }
  // three points: the parabola through them
  const std::vector<double> p = cubicSpline({ 0, 1, 2 }, { 1, 2, 5 }, { 1.5 });
  EXPECT_NEAR(p[0], 1.0 + 1.5 * 1.5, 1e-12);
}

TEST(GapFill, RigidBodyCarriesTheMarkerExactly)
{
  SignalTable t = rigidTable(100.0, 4.0);
  blank(t.signals[0], 150, 200); // 0.5 s
  GapFillOptions o;
  o.maxGapSeconds = 1.0;
  o.clusters = { { "M0", "M1", "M2", "M3" } };
  std::vector<MarkerGapReport> rep;
  const SignalTable f = fillGaps(t, o, &rep);
  double worst = 0.0;
  for (std::size_t r = 150; r < 200; ++r)
  {
    const Eigen::Vector3d p = rigid(0, t.time[r]);
    for (int c = 0; c < 3; ++c)
    {
      worst = std::max(worst, std::abs(f.signals[0].at(r, c) - p[c]));
    }
  }
  EXPECT_LT(worst, 1e-12);
  ASSERT_EQ(rep.front().marker, "M0");
  EXPECT_EQ(rep.front().rigidGaps, 1u);
  EXPECT_EQ(rep.front().rigidSamples, 50u);
  EXPECT_EQ(f.missingPerChannel.count("M0_POS"), 0u);
}

TEST(GapFill, SplineForAShortGapWithoutACluster)
{
  SignalTable t = rigidTable(100.0, 4.0);
  blank(t.signals[4], 100, 108); // 80 ms, no cluster
  GapFillOptions o;
  std::vector<MarkerGapReport> rep;
  const SignalTable f = fillGaps(t, o, &rep);
  double worst = 0.0;
  for (std::size_t r = 100; r < 108; ++r)
  {
    const Eigen::Vector3d p = rigid(4, t.time[r]);
    for (int c = 0; c < 3; ++c)
    {
      worst = std::max(worst, std::abs(f.signals[4].at(r, c) - p[c]));
    }
  }
  EXPECT_LT(worst, 1e-5) << "smooth motion, 80 ms: the spline is within 10 um";
  EXPECT_EQ(rep[4].splineGaps, 1u);
}

TEST(GapFill, WhatCannotBeFilledIsLeftAndReported)
{
  SignalTable t = rigidTable(100.0, 4.0);
  blank(t.signals[1], 0, 5);     // at the start
  blank(t.signals[2], 100, 150); // 0.5 s > 0.2 s
  blank(t.signals[3], 300, 310); // short: the spline fills it
  // a cluster with only two others seen: no rigid fill
  blank(t.signals[0], 300, 310);
  GapFillOptions o;
  o.clusters = { { "M0", "M3", "M4" } };
  std::vector<MarkerGapReport> rep;
  const SignalTable f = fillGaps(t, o, &rep);
  EXPECT_EQ(rep[1].leftAtEnds, 1u);
  EXPECT_TRUE(std::isnan(f.signals[1].at(2, 0)));
  EXPECT_EQ(rep[2].leftTooLong, 1u);
  EXPECT_EQ(rep[2].leftSamples, 50u);
  EXPECT_TRUE(std::isnan(f.signals[2].at(120, 1)));
  EXPECT_EQ(f.missingPerChannel.at("M2_POS"), 50);
  EXPECT_EQ(rep[0].splineGaps, 1u) << "two cluster markers are not enough for a rigid fill";
  EXPECT_EQ(rep[0].rigidGaps, 0u);
  const std::string report = f.metadata.at("GapFillReport");
  EXPECT_NE(report.find("M2: 1 gaps (50 samples)"), std::string::npos) << report;
  EXPECT_NE(report.find("longer than the maximum"), std::string::npos) << report;
}

TEST(GapFill, BadOptions)
{
  const SignalTable t = rigidTable(100.0, 1.0);
  GapFillOptions o;
  o.clusters = { { "M0", "NOPE", "M1" } };
  try
  {
    fillGaps(t, o);
    FAIL();
  }
  catch (const Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("NOPE"), std::string::npos) << e.what();
  }
  o.clusters.clear();
  o.maxGapSeconds = -1;
  EXPECT_THROW(fillGaps(t, o), Error);
}
