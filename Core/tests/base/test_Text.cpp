// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/Text.h"

#include <gtest/gtest.h>

using imu::text::summariseBySensor;

// Sixteen sensors without magnetometer: one line naming all of them, the name replaced.
TEST(SummariseBySensor, TheSameWarningForManySensorsIsOneLine)
{
  std::vector<std::pair<std::string, std::string>> m;
  const char* points[] = { "pelvis", "sternum", "hand_left" };
  for (const char* p : points)
  {
    m.emplace_back(
      p, std::string(p) + ": no 3-component " + p + "_MAGN signal; magnetometer not calibrated");
  }
  const auto lines = summariseBySensor(m);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0],
    "pelvis, sternum, hand_left (3 sensors): no 3-component <sensor>_MAGN signal; "
    "magnetometer not calibrated");
}

// Messages with their own figures stay apart and as they were, in order of appearance.
TEST(SummariseBySensor, DifferentMessagesStayApart)
{
  const std::vector<std::pair<std::string, std::string>> m = {
    { "a", "a: coverage 12 %" },
    { "b", "b: no still period" },
    { "c", "c: coverage 30 %" },
    { "d", "d: no still period" },
  };
  const auto lines = summariseBySensor(m);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "a: coverage 12 %");
  EXPECT_EQ(lines[1], "b, d (2 sensors): no still period");
  EXPECT_EQ(lines[2], "c: coverage 30 %");
}

// Only whole words are the sensor's name ("arm" in "forearm" is not), so messages merge
// exactly when they read the same; one sensor alone keeps its message word for word.
TEST(SummariseBySensor, OnlyWholeWordsAreTheName)
{
  const auto lines = summariseBySensor({ { "arm", "arm: drift relative to forearm" },
    { "leg", "leg: drift relative to forearm" }, { "a", "a: no still period" } });
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "arm, leg (2 sensors): drift relative to forearm");
  EXPECT_EQ(lines[1], "a: no still period");
  EXPECT_TRUE(summariseBySensor({}).empty());
}

// Warnings that differ only in their figures are one key; words, names with digits inside
// (imu7 keeps no digits either, but stays distinct from imu) and punctuation stay.
TEST(WithoutNumbers, FiguresBecomeOneMark)
{
  using imu::text::withoutNumbers;
  EXPECT_EQ(withoutNumbers("longest still run 0.0167 s"), "longest still run # s");
  EXPECT_EQ(
    withoutNumbers("longest still run 0.0167 s"), withoutNumbers("longest still run 0.95 s"));
  EXPECT_EQ(withoutNumbers("offset -3.5e-4, +2 and 1e3 rad/s"), "offset #, # and # rad/s");
  EXPECT_EQ(
    withoutNumbers("imu7: no still period (16 sensors)"), "imu#: no still period (# sensors)");
  EXPECT_NE(withoutNumbers("no still period"), withoutNumbers("no still window"));
  EXPECT_EQ(withoutNumbers("end."), "end.");
  EXPECT_EQ(withoutNumbers("a-b 3."), "a-b #.");
}
