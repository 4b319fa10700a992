// SPDX-License-Identifier: BSD-3-Clause
// Segment frames and joint angles from optical markers, with the conventions of the IMU
// skeleton (imu/body/BodyModel.h: segment X anterior, Y superior along the segment, Z to
// the subject's right on both sides; ISB joint angles by body::jointAnglesDeg and the
// thesis's included angle by skeleton::includedAngleDeg), so the two systems are compared
// like for like.
//
// Marker set Thesis30 (the thesis's figure 1, names as imu::body::markerSet writes them;
// `mapping` renames them to a file's labels): per side toe, heel, malleolus_lateral/medial,
// condyle_lateral/medial (tibial), trochanter, asis, psis, acromion,
// epicondyle_lateral/medial (humeral), styloid_ulnar/radial; c7, t10. Joint centres:
//   hip: Harrington et al. (J Biomech 40, 2007) from the pelvis frame (origin mid-ASIS):
//        x = -0.24 PD - 9.9 mm, y = -0.30 PW - 10.9 mm, z = +-(0.33 PW + 7.3 mm),
//        PW the inter-ASIS width, PD the mid-ASIS to mid-PSIS depth;
//   knee: the tibial condyles' midpoint; ankle: the malleoli's; elbow: the epicondyles';
//   wrist: the styloids'; shoulder: 0.17 x the inter-acromion width below the acromion
//        along the thorax's Y (Rab, McDowell & Rixford 2002).
// Frames (Y first, Z orthogonalised against it, X = Y x Z; the pelvis and foot Z / X first):
//   pelvis Z = RASI - LASI, X = mid-ASIS - mid-PSIS; thorax Y = C7 - T10, Z = right - left
//   acromion; thigh Y = hip - knee, Z = +-(trochanter - hip); shank Y = knee - ankle,
//   Z = +-(lateral - medial malleolus); upper arm Y = shoulder - elbow, Z = +-(lateral -
//   medial epicondyle); forearm Y = elbow - wrist, Z = +-(radial - ulnar styloid); foot
//   X = toe - heel, Z = +-(lateral - medial malleolus) (+ right side, - left).
// A marker's NaN sample makes the frames it takes part in NaN there. A marker the set
// needs and the table lacks is an imu::Error naming it.
#ifndef imu_MarkerAngles_h
#define imu_MarkerAngles_h

#include "imu/base/SignalTable.h"

#include <map>
#include <string>
#include <vector>

namespace imu
{
namespace optical
{

enum class MarkerSet : int
{
  Thesis30 = 0
};

struct MarkerAnglesOptions
{
  MarkerSet set = MarkerSet::Thesis30;
  /// the set's marker name -> the table's (without _POS); unlisted names are used as they are
  std::map<std::string, std::string> mapping;
};

struct MarkerAnglesResult
{
  SignalTable angles;  ///< `<joint>_JNTANG` (ISB, 3 components) and `<joint>_included_JNTANG`
  SignalTable centres; ///< joint centres `<landmark>_POS` (m) for the optical stick figure
  std::vector<std::string> notes;
};

/// The markers the set needs (its names, before mapping).
std::vector<std::string> requiredMarkers(MarkerSet set);

MarkerAnglesResult markerJointAngles(const SignalTable& markers, const MarkerAnglesOptions& o);

} // namespace optical
} // namespace imu

#endif
