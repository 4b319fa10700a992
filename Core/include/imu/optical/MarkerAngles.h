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
//
// Marker sets PlugInGaitLower and PlugInGaitFull (Vicon's Plug-in-Gait, the Helen Hayes
// lower-body set; the names are Vicon's, `mapping` renames them to prefixed or other
// labels): LASI RASI LPSI RPSI (or SACR for both) LTHI RTHI LKNE RKNE LTIB RTIB LANK RANK
// LHEE RHEE LTOE RTOE; the full body adds C7 T10 CLAV STRN LSHO RSHO LELB RELB LWRA LWRB
// RWRA RWRB. Joint centres as Plug-in-Gait places them (lateral markers only):
//   hip: Harrington (as above) or Davis et al. (Hum Mov Sci 10, 1991), the regression
//        Plug-in-Gait uses, from the leg length L: C = 0.115 L - 15.3 mm, theta 28.4 deg,
//        beta 18 deg, X_dis = 0.1288 L - 48.56 mm, in the pelvis frame
//        x = C cos(theta) sin(beta) - (X_dis + r) cos(beta),
//        y = -C cos(theta) cos(beta) - (X_dis + r) sin(beta),  z = +-(PW/2 - C sin(theta)),
//        r the marker radius;
//   knee: the "chord": the point J at width/2 + r from KNE, in the plane of the hip centre,
//        THI and KNE, on the side away from THI, with the hip centre - J - KNE angle 90 deg;
//   ankle: the same from the knee centre, TIB and ANK with the ankle width;
//   shoulder: 0.17 x the inter-SHO width below SHO (Rab 2002, as Thesis30);
//   wrist: the midpoint of WRA and WRB; elbow: the hinge centre at the elbow width / 2 + r
//        medially from ELB whose axis (to ELB) is normal to the shoulder - elbow - wrist
//        centre plane (hingeJointCentre: of its two mirror solutions the one a flexed elbow
//        has; with the arm straight within 10 deg, the thorax's medial direction square to
//        the upper arm).
// Frames: pelvis as above (mid-PSIS or SACR); thigh Y = hip - knee centre, Z = +-(KNE - knee
// centre); shank Y = knee - ankle centre, Z = +-(ANK - ankle centre); foot X = TOE - HEE,
// Z = the shank's Z; thorax Y = mid(CLAV, C7) - mid(STRN, T10), X = mid(CLAV, STRN) -
// mid(C7, T10); upper arm Y = shoulder - elbow centre, Z = +-(ELB - elbow centre); forearm
// Y = elbow - wrist centre, Z = +-(WRA - WRB).
// Subject measures (SubjectMeasures; leg length, knee, ankle and elbow widths, marker
// diameter) are taken from the options, else from the table's metadata (the C3D reader puts
// a file's PROCESSING group there, as Vicon Nexus writes it: LLEGLENGTH, RKNEEWIDTH, ... in
// mm), else the leg length from the markers (95th percentile of the ASIS - ANK distance) and
// typical adult values (knee 100 mm, ankle 70 mm, elbow 70 mm, marker 14 mm); the notes say
// which.
// A marker's NaN sample makes the frames it takes part in NaN there. A marker the set
// needs and the table lacks is an imu::Error naming it.
#ifndef imu_MarkerAngles_h
#define imu_MarkerAngles_h

#include "imu/base/SignalTable.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace imu
{
namespace optical
{

enum class MarkerSet : int
{
  Thesis30 = 0,
  PlugInGaitLower = 1,
  PlugInGaitFull = 2
};

enum class HipRegression : int
{
  Harrington = 0,
  Davis = 1
};

/// Measured on the subject (m); 0 = not given (see the header comment for the fallbacks).
/// Index 0 left, 1 right.
struct SubjectMeasures
{
  double legLength[2] = { 0.0, 0.0 };
  double kneeWidth[2] = { 0.0, 0.0 };
  double ankleWidth[2] = { 0.0, 0.0 };
  double elbowWidth[2] = { 0.0, 0.0 };
  double markerDiameter = 0.0;
};

struct MarkerAnglesOptions
{
  MarkerSet set = MarkerSet::Thesis30;
  /// the set's marker name -> the table's (without _POS); unlisted names are used as they are
  std::map<std::string, std::string> mapping;
  HipRegression hip = HipRegression::Harrington;
  SubjectMeasures subject;
};

/// The Plug-in-Gait "chord": the joint centre J at `distance` from `marker`, in the plane of
/// `proximal`, `wand` and `marker`, on the side of the line marker - proximal away from the
/// wand, with the angle proximal - J - marker 90 deg (NaN when it has no solution).
Eigen::Vector3d chordJointCentre(const Eigen::Vector3d& proximal, const Eigen::Vector3d& wand,
  const Eigen::Vector3d& marker, double distance);

/// A hinge's centre J from the marker on its lateral end: at `distance` from `marker`, with
/// the marker - J line square to both J - proximal and J - distal (the axis is normal to the
/// limb's plane); of the two mirror solutions the one a flexing limb (distal centre turned
/// forward) has on this `side` (+1 right, -1 left); with the limb straight within 10 deg,
/// `medial` square to the limb. NaN when it has no solution.
Eigen::Vector3d hingeJointCentre(const Eigen::Vector3d& proximal, const Eigen::Vector3d& distal,
  const Eigen::Vector3d& marker, double distance, double side, const Eigen::Vector3d& medial);

/// Davis et al. 1991: the hip joint centre in the pelvis frame of this header (X anterior,
/// Y superior, Z right; origin mid-ASIS), m, for one side (+1 right, -1 left).
Eigen::Vector3d davisHipCentre(
  double legLength, double interAsis, double markerRadius, double side);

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
