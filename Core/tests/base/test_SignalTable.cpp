// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/SignalTable.h"
#include "imu/base/TrackedPoints.h"

#include <gtest/gtest.h>

#include <set>

TEST(SignalTable, AddFindAndIndex)
{
  imu::SignalTable t;
  t.time = { 0.0, 0.01, 0.02 };
  auto& s = t.addSignal("pelvis", "ACCEL", "m/s^2", imu::contractComponents("ACCEL", 3));
  s.at(2, 1) = 9.81;
  ASSERT_NE(t.find("pelvis_ACCEL"), nullptr);
  EXPECT_EQ(t.find("pelvis_GYRO"), nullptr);
  EXPECT_EQ(t.find("pelvis_ACCEL")->values.size(), 9u);
  EXPECT_DOUBLE_EQ(t.find("pelvis_ACCEL")->values[7], 9.81);
  EXPECT_EQ(imu::contractComponents("ORNT", 4), (std::vector<std::string>{ "w", "x", "y", "z" }));
}

TEST(TrackedPoints, SixteenUniqueAndHeadOptional)
{
  const auto& names = imu::trackedPointNames();
  EXPECT_EQ(names.size(), 16u);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), 16u);
  EXPECT_EQ(imu::trackedPointNames(true).back(), "head");
  EXPECT_EQ(imu::canonicalTrackedPoint("hip"), "pelvis");
  EXPECT_EQ(imu::canonicalTrackedPoint("upper_back"), "sternum");
  EXPECT_EQ(imu::canonicalTrackedPoint("forearm_left"), "forearm_left");
}
