// SPDX-License-Identifier: BSD-3-Clause
// Shared by the marker-set tests: every joint's ISB angles of a MarkerAnglesResult against
// the segment rotations the markers were placed around.
#ifndef imu_tests_ExpectSegmentAngles_h
#define imu_tests_ExpectSegmentAngles_h

#include "imu/body/BodyModel.h"
#include "imu/optical/MarkerAngles.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <vector>

namespace imu_test
{
/// Expects each joint's angles (all but the wrists: no hand markers) to equal the truth's
/// to 1e-7 deg at every row; returns how many values were compared.
inline std::size_t expectSegmentAngles(const imu::optical::MarkerAnglesResult& res,
  const std::vector<std::array<Eigen::Matrix3d, imu::body::SegmentCount>>& truth)
{
  namespace body = imu::body;
  std::size_t compared = 0;
  for (const auto& j : body::jointDefinitions(false))
  {
    const imu::Signal* s = res.angles.find(j.name + "_JNTANG");
    if (j.child == body::HandLeft || j.child == body::HandRight)
    {
      EXPECT_EQ(s, nullptr) << "no hand markers: " << j.name;
      continue;
    }
    if (!s)
    {
      ADD_FAILURE() << "no angles for " << j.name;
      continue;
    }
    for (std::size_t i = 0; i < truth.size(); ++i)
    {
      const Eigen::Vector3d want = body::jointAnglesDeg(j, truth[i][j.parent], truth[i][j.child]);
      for (int c = 0; c < 3; ++c)
      {
        EXPECT_NEAR(std::remainder(s->at(i, c) - want[c], 360.0), 0.0, 1e-7)
          << j.name << " row " << i << " [" << c << "]";
        ++compared;
      }
    }
  }
  return compared;
}
} // namespace imu_test

#endif
