// SPDX-License-Identifier: BSD-3-Clause
// The project's one naming scheme for tracked points (sensors on segments).
// Used by the virtual subject, the data in Data/ and the body model defaults.
#ifndef imu_TrackedPoints_h
#define imu_TrackedPoints_h

#include <array>
#include <string>
#include <vector>

namespace imu
{

/// The thesis's 16 sensor sites in chain order from the pelvis (Hahn & Marr
/// 2017, ch. II), followed by the optional 17th sensor on the head.
inline const std::vector<std::string>& trackedPointNames(bool withHead = false)
{
  static const std::vector<std::string> sixteen = { "pelvis", "sternum", "shoulder_left",
    "shoulder_right", "upper_arm_left", "upper_arm_right", "forearm_left", "forearm_right",
    "hand_left", "hand_right", "upper_leg_left", "upper_leg_right", "lower_leg_left",
    "lower_leg_right", "foot_left", "foot_right" };
  static const std::vector<std::string> seventeen = []
  {
    auto v = sixteen;
    v.push_back("head");
    return v;
  }();
  return withHead ? seventeen : sixteen;
}

/// Maps a name used by another source onto the scheme above; returns the input
/// unchanged when it already follows the scheme or is unknown.
/// Known aliases: the qmt full-body example's "hip" and "lower_back" (both on the
/// pelvis; "hip" is kept as pelvis, "lower_back" as "lower_back"), "upper_back"
/// (the trunk sensor, mapped to "sternum"), short forms l_/r_ + thigh, shank, and
/// OpenSense's IMU frame names (`<OpenSim body>_imu` of the Rajagopal model: pelvis_imu,
/// torso_imu, femur_r_imu, tibia_r_imu, calcn_r_imu, humerus_r_imu, radius_r_imu, hand_r_imu,
/// head_imu; `ulna_*` like `radius_*`).
inline std::string canonicalTrackedPoint(const std::string& name)
{
  static const std::array<std::pair<const char*, const char*>, 35> aliases = { {
    { "pelvis_imu", "pelvis" },
    { "torso_imu", "sternum" },
    { "head_imu", "head" },
    { "femur_r_imu", "upper_leg_right" },
    { "femur_l_imu", "upper_leg_left" },
    { "tibia_r_imu", "lower_leg_right" },
    { "tibia_l_imu", "lower_leg_left" },
    { "calcn_r_imu", "foot_right" },
    { "calcn_l_imu", "foot_left" },
    { "humerus_r_imu", "upper_arm_right" },
    { "humerus_l_imu", "upper_arm_left" },
    { "radius_r_imu", "forearm_right" },
    { "radius_l_imu", "forearm_left" },
    { "ulna_r_imu", "forearm_right" },
    { "ulna_l_imu", "forearm_left" },
    { "hand_r_imu", "hand_right" },
    { "hand_l_imu", "hand_left" },
    { "hip", "pelvis" },
    { "upper_back", "sternum" },
    { "trunk", "sternum" },
    { "torso", "sternum" },
    { "l_thigh", "upper_leg_left" },
    { "r_thigh", "upper_leg_right" },
    { "l_shank", "lower_leg_left" },
    { "r_shank", "lower_leg_right" },
    { "l_foot", "foot_left" },
    { "r_foot", "foot_right" },
    { "l_upper_arm", "upper_arm_left" },
    { "r_upper_arm", "upper_arm_right" },
    { "l_forearm", "forearm_left" },
    { "r_forearm", "forearm_right" },
    { "l_hand", "hand_left" },
    { "r_hand", "hand_right" },
    { "l_scapula", "shoulder_left" },
    { "r_scapula", "shoulder_right" },
  } };
  for (const auto& a : aliases)
  {
    if (name == a.first)
    {
      return a.second;
    }
  }
  return name;
}

} // namespace imu

#endif
