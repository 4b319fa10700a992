// SPDX-License-Identifier: BSD-3-Clause
// The skeleton stage (thesis ch. IV): segment orientations from sensor
// orientations, the stick figure assembled end to end from the pelvis, and
// joint angles. Frames, segments, lengths, mounting and joint definitions are
// those of imu/body/BodyModel.h (read its header comment); this file adds what a
// recording needs on top of the model.
//
// SENSOR -> SEGMENT. Each segment takes the orientation of one tracked point
// (`Mapping`, any point on any segment). A segment's orientation follows from
// its sensor's orientation R_s (sensor-to-earth) as
//     R_seg(t) = G_s R_s(t) A_s^T
// with A_s the sensor axes in segment coordinates (mounting) and G_s a
// correction of the sensor's earth frame. Mounting modes:
// - Thesis: A_s = body::sensorMounting(home segment of the point) (sensor x
//   along the segment, z away from the body), G_s = I. The home segment is
//   the one whose tracked-point name the point carries (after
//   imu::canonicalTrackedPoint), else the mapped segment; so a sternum sensor
//   put on a scapula moves the scapula rigidly with the thorax.
// - NPose (sensors share one earth frame, e.g. with a magnetometer): in the
//   reference window the subject stands in the model's anatomical pose, so
//   every segment frame equals the body frame B = body::bodyFrame(h):
//       A_s = B^T R_s0,  G_s = I
//   with R_s0 the mean sensor orientation over the window. The facing h is
//   Options::referenceHeadingDeg, or (NaN) estimated as the circular mean
//   over the mapped sensors of the heading that best fits their nominal
//   mounting: h_s = atan2(N10 - N01, N00 + N11), N = R_s0 (B0 A_nom)^T
//   (the rotation about earth z closest to N in the Frobenius norm). The
//   recovered mounting is exact up to that common heading error.
// - NPosePerSensorHeading (no magnetometer: each sensor's own heading, or an
//   undocumented reference frame): the inclination of each sensor on its
//   segment comes from gravity, the mean specific force u_s (sensor axes) of
//   `<point>_ACCEL` in the window (from the orientation, R_s0^T e_z, without
//   ACCEL): A_s maps u_s to the segment's superior axis e_Y (standing, every
//   segment's Y is up) exactly, and of the sensor's z ("away from the body")
//   and x axes the more horizontal one to the horizontal direction the
//   nominal mounting gives it (TRIAD). The rotation of the sensor about the
//   vertical is not observable in one pose; it comes from that axis of the
//   nominal mounting (so a sensor worn with x up instead of down is fine). G_s = B A_s R_s0^T makes
//   the segment equal the body frame B (heading referenceHeadingDeg, NaN: 0) in the reference pose,
//   whatever the sensor's earth frame.
// - Functional (FUNCTIONAL MOUNTING, the VTK filter's default; any placement,
//   src/body/SkeletonFunctional.cpp):
//   1. Reference window: given, or (NaN) the first run of at least 1 s in which every
//      mapped sensor's GYRO stays below stillRate (0.1 s trimmed, at most 3 s); none:
//      the thesis's mounting with a warning. A sensor rotating more than
//      referenceToleranceDeg in it is an error naming it, the angle and its peak rate.
//      Each sensor's up direction u_s (mean ACCEL, else R_s0^T e_z) is its segment's Y;
//      R_s0 (the window's mean orientation) is turned by the smallest rotation that makes
//      R_s0 u_s = e_z, so the pose's vertical is the accelerometer's, not the filter's. The
//      rotation is measured by the gyroscope (integrated over the window) where there is
//      one: a fused orientation turning more than the gyroscope in a still window is a
//      warning (the filter drifting), not a refusal.
//   2. Hinges (knee, elbow; then hip, ankle) over the functional window (kneeAxisStart/End,
//      NaN: every row outside the reference window), gyroscopes low-passed at
//      kneeAxisLowPassHz: fitPlanarHingeAxes (imu/body/KneeAxis.h), each axis in the
//      plane across u. A side counts as determined when its standard error is <= 5 deg,
//      the cost has no second valley (with two, the one whose joint reads the smaller
//      ab/adduction variance, by a factor of 2), the motion lasts >= 3 s, the fit is not worse
//      than 0.5 of the rate and the flexion spans >= kneeAxisMinRangeDeg (x 0.5 at hips and
//      ankles); its mounting turns about Y so that the axis is +Z. Signs: per relative sign
//      the candidate with the most positive flexion; the relative sign from the
//      horizontal accelerations (|rho| >= 0.3), else the hyperextension prior, else the
//      raw earth-frame axes; with a side the fit cannot determine, the most positive
//      flexion (not at the ankle: left open). An applied axis whose error (or its
//      disagreement with the raw-rate fit, where the raw rates fit as well) exceeds
//      2 deg is a warning naming the sensor.
//   3. Neighbours along the chain (also the scapulae's links): a rigid neighbour's Z
//      through the Kabsch rotation of the paired rates (residual <= 25 %); a pelvis left
//      open: the turn minimising the hips' ab/adduction + rotation variance, else the
//      walking direction (principal axis of its low-passed specific force across u, >= 2
//      times the other variance; sign by hip flexion); then segments translating with a
//      calibrated neighbour: the 2-D Procrustes turn of their 4 Hz low-passed horizontal
//      accelerations (rho >= 0.8).
//   4. Shared earth frame when most calibrated segments' pose headings agree within
//      10 deg (ownHeadingPoints excluded); the facing is the mean of the best tier's
//      (knee-fitted first) within 10 deg of their circular median, or referenceHeadingDeg.
//      Shared: A_s = B^T R_s0 for every sensor not in ownHeadingPoints (the pose fixes the
//      mounting exactly once the facing is known). Otherwise the fitted mountings stand
//      and undetermined ones keep the pose-only (gravity + nominal turn) estimate with a
//      warning naming them. No axis fitted at all: shared when most sensors' nominal pose
//      headings agree. Always G_s = B A_s R_s0^T.
//   5. Joint heading correction (jointHeadingCorrection): a child segment in its own
//      earth frame turns, per row, by the 4 s centred mean of the angle between the
//      horizontal parts of its and its parent's earth-frame Z at knees, ankles, elbows.
//   calibration()[s].method / fitResidualRadS, hinges() and notes() report each step.
// REFERENCE POSE (Options::referencePose). In an N-pose every segment's frame equals the
// body frame B. In a T-pose the arms' do not: segment = B P_s in the pose, P_s =
// rotX(+90 deg) for the left upper arm, forearm and hand, rotX(-90 deg) for the right
// (their distal ends point to -Z / +Z, palms down), identity elsewhere. Each mode above
// is worked in the pose-aligned frame P_s A_s (what it computes as the mounting, e.g.
// B^T R_s0), then A_s = P_s^T (P_s A_s), so the pose reads as 90 deg of shoulder
// abduction. Functional with a T-pose does not fit the elbows: their flexion axis is
// vertical in the pose, along gravity, so it adds nothing to it (the arms take their
// mounting from the shared earth frame, or stay pose-only with a warning naming them).
// FUNCTIONAL KNEE AXIS (Options::functionalKneeAxis, default off; not with Functional). The
// per-sensor-heading mounting cannot see how a sensor is turned about the
// vertical; for a shank sensor worn off its nominal side (the qmt
// recording's are about 115 deg around the shank) flexion then leaks into
// ab/adduction. Per leg, the knee hinge axis is fitted from the thigh and
// shank gyroscopes (`<point>_GYRO`, sensor axes, low-passed at
// kneeAxisLowPassHz; imu/body/KneeAxis.h: Seel, Raisch, Schauer 2012/2014, least
// squares of |w1 x j1| - |w2 x j2|) over
// [kneeAxisStart, kneeAxisEnd] (NaN: every row outside the reference
// window). Then
//  - j1 is signed so that A_thigh j1 . e_Z > 0 (the thigh's own mounting,
//    trusted: segment Z points to the subject's right on both sides);
//  - the shank's mounting is turned about the segment's long axis,
//        A_shank' = rotY(alpha) A_shank,   alpha: A_shank' j2 || +Z,
//    which keeps the gravity alignment (A' u = A u = e_Y). With per-sensor
//    heading G_shank is recomputed as B A' R_s0^T (the shank still equals
//    the body frame in the reference pose); Thesis and NPose keep G (the
//    earth frame is shared; the shank's functional axis then differs from
//    the reference pose's Z by the rotation, read as knee axial rotation).
//  - the sign of j2 (alpha or alpha + 180 deg). With a common earth frame
//    (Thesis, NPose) it is observable directly: the earth-frame axes
//    R_thigh(t) j1 and R_shank(t) j2 must agree (mean dot product > 0).
//    Without one (per-sensor heading) it is NOT observable from gyroscopes
//    and inclinations alone: for a knee axis that stays horizontal, the
//    wrong sign is again an exact hinge whose flexion reads 2 phi - f
//    (phi: the thigh's sagittal rotation from the reference pose, f the
//    true flexion), equal to the truth when standing or sitting and
//    wrong in gait. The candidates then differ in how the shank's earth
//    frame is turned: 180 deg about the vertical, which negates the shank
//    sensor's horizontal linear acceleration. So the sign is the one whose
//    horizontal accelerations, (G R_s f_s)_xy of thigh and shank, correlate
//    positively (both sensors move forward together; correlation rho,
//    needs `<point>_ACCEL`); when |rho| < 0.1 or no ACCEL, the anatomical
//    prior decides: the sign with less hyperextension (the larger 5th
//    percentile of flexion over the window).
//  - when the fit has too few moving samples, or the chosen flexion spans
//    less than kneeAxisMinRangeDeg (5th to 95th percentile) over the
//    window, the leg keeps its mounting with a warning.
// kneeAxes() reports per leg the axes, residual, rotation and the decision
// (also as a line in notes()).
// The reference pose is the model's anatomical pose: standing, arms hanging,
// palms FORWARD, feet flat. An N-pose with the palms facing the thighs makes
// the forearm and hand frames 90 deg off about their long axes (pronation and
// wrist rotation then read about 90 deg in that pose).
// Motion in the reference window: per sensor the largest rotation of any
// sample from the window mean; more than Options::referenceToleranceDeg gives
// a warning naming the sensor and the angle.
//
// CHAIN (thesis ch. IV): from the pelvis, hips along the pelvis Z (the pelvis
// sensor's x), thigh -> knee, shank -> ankle, foot -> toe tip; trunk -> neck
// base, scapula -> shoulder joint, upper arm -> elbow, forearm -> wrist,
// hand -> finger tip; optional head -> head top (landmarks and vectors as
// body::forwardKinematics). A segment without a mapped sensor (or with a NaN
// orientation at that time) stops its chain: its distal landmark and all that
// hang from it are invalid; the rest is still assembled.
// Root: PelvisFixed puts the mid-hip at (0, 0, ankleHeight + shank + thigh)
// (the thesis puts it at the origin; raised by the standing hip height so the
// floor is z = 0 in the anatomical pose, as for the virtual subject);
// LowestPointOnGround then translates the figure vertically so that its lowest
// valid landmark is at z = 0 (thesis, for gait). Neither tracks walking
// progression (the thesis's model cannot either).
//
// JOINT ANGLES, per joint of body::jointDefinitions:
// (a) ISB three-axis angles, body::jointAnglesDeg (Cardan Z-X-Y; shoulder
//     Euler Y-X-Y), or for the shoulder optionally X-Z-Y:
//     R_rel = rotX(a) rotZ(b) rotY(c), clinical (abduction, flexion,
//     axial_rotation) = (+a | -a, b, -c | +c) for left | right (abduction,
//     forward flexion and internal rotation positive on both sides).
// (b) The thesis's eq. 3: gamma = atan2(|A x B|, A . B) (deg) between the
//     parent vector A and the child vector B (both unit, earth frame):
//       trunk     A = pelvis +Y          B = thorax +Y (mid-hip -> neck)
//       shoulder  A = thorax -Y (neck -> mid-hip)  B = upper arm (shoulder -> elbow)
//       elbow     upper arm, forearm (elbow -> wrist)
//       wrist     forearm, hand (wrist -> finger tip)
//       hip       A = pelvis -Y          B = thigh (hip -> knee)
//       knee      thigh, shank (knee -> ankle)
//       ankle     shank, foot (ankle -> toe tip)        (90 deg standing)
//       neck      thorax +Y, head +Y
//     so it is 0 in the anatomical pose except at the ankle.
#ifndef imu_Skeleton_h
#define imu_Skeleton_h

#include "imu/base/Error.h"
#include "imu/body/BodyModel.h"
#include "imu/base/SignalTable.h"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace imu
{
namespace skeleton
{

/// Bad configuration or input (message names the file, line and column or the property).
class SkeletonError : public imu::Error
{
public:
  using imu::Error::Error;
};

/// "pelvis", "thorax", "scapula_left", ..., "foot_right", "head".
std::string segmentName(body::Segment s);
/// A segment by its name (segmentName), its tracked-point name
/// ("sternum", "shoulder_left", "upper_leg_left", ...) or an alias of
/// imu::canonicalTrackedPoint ("l_thigh", ...). False if unknown.
bool parseSegment(const std::string& name, body::Segment& out);

/// Lengths: every field of `overrides` that is 0 takes Winter's default for
/// overrides.height (body::winterSegmentLengths); a negative or non-finite
/// length, or a height <= 0, throws SkeletonError naming it.
body::SegmentLengths resolveLengths(const body::SegmentLengths& overrides);
/// JSON subject file: an object with optional numeric members "height",
/// "ankle_height", "pelvis_width", "trunk", "shoulder", "upper_arm",
/// "forearm", "hand", "thigh", "shank", "foot", "head" (metres; > 0) that
/// replace the fields of `base` (an omitted length stays as in `base`, 0 =
/// from the height). Unknown members, non-numbers and values <= 0 are errors
/// naming file, line and column.
body::SegmentLengths loadSubjectFile(const std::string& path, const body::SegmentLengths& base);
/// Field name of the subject file for each length, in SegmentLengths order.
const std::vector<std::string>& subjectFileKeys();

/// Tracked point per segment; empty = no sensor.
using Mapping = std::array<std::string, body::SegmentCount>;
/// From the available point names: each segment takes the point whose
/// canonical name (imu::canonicalTrackedPoint) is its tracked-point name; a
/// scapula without its own sensor rides on the sternum sensor (thorax). The
/// head only with includeHead.
Mapping defaultMapping(const std::vector<std::string>& points, bool includeHead);
/// Applies "segment=point" entries separated by commas, semicolons or new
/// lines ('#' starts a comment to the end of the line; "segment=" removes
/// the segment's sensor). Errors name `source`, line and column.
Mapping parseMapping(const std::string& text, const Mapping& base, const std::string& source);
/// parseMapping of a file's contents (source = the path).
Mapping loadMappingFile(const std::string& path, const Mapping& base);

enum class Mounting : int
{
  Thesis = 0,
  NPose = 1,
  NPosePerSensorHeading = 2,
  Functional = 3 ///< any placement: gravity in the pose + hinge axes from motion (header)
};
/// The still pose of the reference window (the modes that calibrate from it: NPose,
/// NPosePerSensorHeading, Functional; the Thesis mounting only checks against it).
enum class ReferencePose : int
{
  NPose = 0, ///< anatomical: standing, arms at the sides, palms facing the thighs
  TPose = 1  ///< arms abducted 90 deg in the frontal plane, palms down, elbows straight
};
enum class Root : int
{
  PelvisFixed = 0,
  LowestPointOnGround = 1
};
enum class ShoulderSequence : int
{
  YXY = 0,
  XZY = 1
};

struct Options
{
  body::SegmentLengths lengths = body::winterSegmentLengths(1.75); ///< resolved, all > 0
  Mapping mapping;                                                 ///< see defaultMapping
  Mounting mounting = Mounting::Thesis;
  double referenceStart = 0.0; ///< s, reference (N-pose) window; NaN (either end): detected
  double referenceEnd = 1.0;   ///< s
  double stillRate = 0.3;      ///< rad/s: the largest gyroscope rate of a still pose (detection)
  double referenceToleranceDeg = 3.0; ///< warn above this much rotation in the window
  double referenceHeadingDeg = std::numeric_limits<double>::quiet_NaN(); ///< NaN: estimate
  ReferencePose referencePose = ReferencePose::NPose; ///< see REFERENCE POSE in the header
  Root root = Root::PelvisFixed;
  ShoulderSequence shoulder = ShoulderSequence::YXY;
  bool includeHead = false;
  bool functionalKneeAxis = false; ///< fit the knee hinge axes (see header)
  double kneeAxisStart =
    std::numeric_limits<double>::quiet_NaN(); ///< s; NaN: all rows outside the reference window
  double kneeAxisEnd = std::numeric_limits<double>::quiet_NaN(); ///< s
  double kneeAxisMinRangeDeg =
    20.0; ///< less knee flexion range (5th-95th percentile) in the window: no correction
  /// Functional mounting: the heading of a segment whose sensor has its own earth frame
  /// (no magnetometer) follows its parent's through a hinge (knee, ankle, elbow) over time,
  /// so a 6D filter's heading drift does not accumulate into the joint (header).
  bool jointHeadingCorrection = true;
  /// Functional mounting: points whose orientation has its own heading (fused without a
  /// magnetometer) while the others share one earth frame.
  std::vector<std::string> ownHeadingPoints;
  double kneeAxisLowPassHz =
    3.0; ///< zero-phase low-pass of the gyroscopes before the fit (0: none; imu/body/KneeAxis.h)
};

/// What the functional knee-axis calibration did for one leg.
struct KneeAxisCalibration
{
  int side = 0;         ///< -1 left, +1 right
  bool applied = false; ///< false: the shank kept its mounting (see message)
  Eigen::Vector3d thighAxis =
    Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()); ///< j1, thigh sensor axes
  Eigen::Vector3d shankAxis = Eigen::Vector3d::Constant(
    std::numeric_limits<double>::quiet_NaN()); ///< j2, shank sensor axes (signed)
  Eigen::Vector3d thighAxisInSegment =
    Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()); ///< A_thigh j1
  double rmsResidualRadS = std::numeric_limits<double>::quiet_NaN();     ///< fit residual
  double rmsRateRadS =
    std::numeric_limits<double>::quiet_NaN(); ///< RMS angular rate of the used samples
  std::size_t samples = 0;                    ///< samples in the fit
  double rotationDeg = 0.0;                   ///< rotation of the shank mounting about its Y axis
  double accelCorrelation =
    std::numeric_limits<double>::quiet_NaN(); ///< rho of the sign choice (per-sensor heading)
  std::string signRule; ///< "earth-frame axes", "acceleration", "hyperextension prior"
  double flexionP5 =
    std::numeric_limits<double>::quiet_NaN(); ///< deg, chosen sign, over the window
  double flexionP95 = std::numeric_limits<double>::quiet_NaN();   ///< deg
  double otherSignP5 = std::numeric_limits<double>::quiet_NaN();  ///< deg, the rejected sign
  double otherSignP95 = std::numeric_limits<double>::quiet_NaN(); ///< deg
  std::string message;                                            ///< one line for a person
};

/// What the calibration found for one mapped segment.
struct SegmentCalibration
{
  body::Segment segment;
  std::string point;
  Eigen::Matrix3d sensorToSegment = Eigen::Matrix3d::Identity(); ///< A_s
  Eigen::Matrix3d frameCorrection = Eigen::Matrix3d::Identity(); ///< G_s
  double referenceMotionDeg = 0.0; ///< largest rotation from the window mean (N-pose modes)
  /// Functional mounting: where the segment's axes came from ("gravity + knee_left hinge", ...).
  std::string method;
  /// Functional mounting: RMS residual (rad/s) of the fit that fixed the segment's turn
  /// about its long axis (hinge or rigid neighbour); NaN: not fitted.
  double fitResidualRadS = std::numeric_limits<double>::quiet_NaN();
};

/// What the functional calibration did at one hinge-like joint (Mounting::Functional).
struct HingeCalibration
{
  std::string joint;    ///< "knee_left", "elbow_right", "hip_left", "ankle_right"
  bool applied = false; ///< false: too little motion or no fit; the pose-only estimate is kept
  Eigen::Vector3d parentAxis = Eigen::Vector3d::Constant(
    std::numeric_limits<double>::quiet_NaN()); ///< flexion axis, parent sensor axes (signed)
  Eigen::Vector3d childAxis = Eigen::Vector3d::Constant(
    std::numeric_limits<double>::quiet_NaN()); ///< flexion axis, child sensor axes (signed)
  double rmsResidualRadS = std::numeric_limits<double>::quiet_NaN(); ///< hinge fit residual
  double rmsRateRadS = std::numeric_limits<double>::quiet_NaN();     ///< RMS rate used
  std::size_t samples = 0;
  std::string signRule; ///< "acceleration", "earth-frame axes", "hyperextension prior"
  double flexionP5 = std::numeric_limits<double>::quiet_NaN();  ///< deg, chosen signs
  double flexionP95 = std::numeric_limits<double>::quiet_NaN(); ///< deg
  std::string message;                                          ///< one line for a person
};

/// The stick figure at one time.
struct Figure
{
  std::array<Eigen::Matrix3d, body::SegmentCount> R; ///< segment-to-earth
  std::array<bool, body::SegmentCount> segmentValid{};
  std::array<Eigen::Vector3d, body::LandmarkCount> landmark;
  std::array<bool, body::LandmarkCount> landmarkValid{};
};

/// Landmarks at the two ends of a segment's line (the pelvis: hip to hip
/// through the mid-hip, so three points: first, LmPelvis, second).
std::pair<body::Landmark, body::Landmark> segmentEnds(body::Segment s);
/// The segment a landmark belongs to as its distal end (LmPelvis: pelvis).
body::Segment landmarkSegment(body::Landmark l);

/// Chain assembly (see header): segments with valid[s] false stop their chain.
Figure assemble(const body::SegmentLengths& L,
  const std::array<Eigen::Matrix3d, body::SegmentCount>& R,
  const std::array<bool, body::SegmentCount>& valid, Root root);

/// gamma = atan2(|A x B|, A . B) in degrees (thesis eq. 3).
double includedAngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
/// The parent and child vectors of eq. 3 for a joint (table in the header).
std::pair<Eigen::Vector3d, Eigen::Vector3d> includedAngleVectors(
  const body::JointDefinition& j, const Eigen::Matrix3d& parent, const Eigen::Matrix3d& child);
/// R = rotX(a) rotZ(b) rotY(c) and its inverse (b in [-pi/2, pi/2]); radians.
Eigen::Matrix3d fromCardanXZY(const Eigen::Vector3d& abc);
Eigen::Vector3d toCardanXZY(const Eigen::Matrix3d& R);
/// Shoulder X-Z-Y clinical angles (deg): abduction, flexion, axial_rotation.
Eigen::Vector3d shoulderXZYDeg(
  int side, const Eigen::Matrix3d& thorax, const Eigen::Matrix3d& humerus);
/// Component names of a joint's three-axis angles for the chosen shoulder sequence.
std::array<std::string, 3> jointComponents(const body::JointDefinition& j, ShoulderSequence s);

/// Progress in [0, 1].
using ProgressFunction = std::function<void(double)>;

/**
 * A whole trial: segment orientations for every input row, computed once
 * (O(rows x segments)); figures at any time are then O(1) for a uniformly
 * sampled time column (an index), O(log rows) otherwise.
 */
class Skeleton
{
public:
  /// `table` needs `time` and the mapped points' `<point>_ORNT` (4 comp.
  /// w,x,y,z). The model keeps the orientations: a copy, or, when the table lends
  /// them (Signal::borrowed), the lent values, which must then stay alive and
  /// unchanged while the model lives. Throws SkeletonError for a bad time column, bad lengths, a
  /// mapped point without ORNT, or a reference window without samples.
  Skeleton(const Options& options, const SignalTable& table, const ProgressFunction& progress = {});

  const Options& options() const { return Opt; }
  const std::vector<std::string>& warnings() const { return Warnings; }
  const std::vector<SegmentCalibration>& calibration() const { return Calibration; }
  /// Functional knee-axis results, left then right (empty when the option is off).
  const std::vector<KneeAxisCalibration>& kneeAxes() const { return KneeAxes; }
  /// Functional calibration per hinge-like joint (Mounting::Functional; else empty).
  const std::vector<HingeCalibration>& hinges() const { return Hinges; }
  /// Reference window used (s; detected when Options gave NaN).
  double referenceStart() const { return RefStart; }
  double referenceEnd() const { return RefEnd; }
  /// Functional mounting: true when the sensors' pose headings agreed (a shared earth
  /// frame, e.g. magnetometers), so segments without a hinge took their heading from it.
  bool sharedEarthFrame() const { return Shared; }
  /// Informational lines (what a calibration did); problems are in warnings().
  const std::vector<std::string>& notes() const { return Notes; }
  /// Facing used for the reference body frame (deg clockwise from North; NaN in Thesis mode).
  double referenceHeadingDeg() const { return HeadingDeg; }
  const std::vector<double>& time() const { return Time; }
  bool hasSegment(body::Segment s) const { return Have[s]; }

  /// Segment orientations of one row (NaN rows / unmapped segments invalid).
  Figure figureAtRow(std::size_t row) const;
  /// The figure at time t: segment orientations interpolated (slerp) between
  /// the bracketing rows, clamped at the ends.
  Figure figureAt(double t) const;
  /// time, `<joint>_JNTANG` (3 comp., deg) and `<joint>_included_JNTANG`
  /// (1 comp., deg) for every row; NaN where a segment is missing.
  SignalTable jointAngles() const;
  /// time and `<landmark>_POS` (3 comp., m, earth frame) for every row: the stick figure's
  /// joint centres over the trial (NaN where the chain does not reach); and
  /// `<segment>_ORNT` (w, x, y, z, segment to earth; segment names as segmentName) of
  /// every segment with a sensor (NaN where invalid).
  SignalTable jointCentres() const;

private:
  Options Opt;
  std::vector<double> Time;
  bool Uniform = false;
  double T0 = 0.0, Dt = 0.0;
  std::array<bool, body::SegmentCount> Have{};
  /// The segment rows are not stored (they would be a second copy of the orientations):
  /// rowQuaternion() makes one from its sensor's orientation, the segment's fixed
  /// rotations and, where the joint heading correction turned it, the turn of that row.
  /// Ornt[s]: the sensor orientations (w,x,y,z per row) of segment s, borrowed from the
  /// table when it lends them (Signal::borrowed: the caller keeps them alive and
  /// unchanged while the model lives), else a copy in OwnedOrnt; nullptr: no sensor.
  std::array<const double*, body::SegmentCount> Ornt{};
  std::vector<std::vector<double>> OwnedOrnt;
  std::array<Eigen::Matrix3d, body::SegmentCount> FrameCorrection;  ///< G_s per segment
  std::array<Eigen::Matrix3d, body::SegmentCount> SensorToSegmentT; ///< A_s^T per segment
  /// The joint heading correction's turn about the vertical (rad) per row, for the
  /// segments it corrects (empty for the others).
  std::array<std::vector<double>, body::SegmentCount> HeadingTurn;
  std::vector<std::string> Warnings;
  std::vector<SegmentCalibration> Calibration;
  std::vector<KneeAxisCalibration> KneeAxes;
  std::vector<HingeCalibration> Hinges;
  std::vector<std::string> Notes;
  double RefStart = std::numeric_limits<double>::quiet_NaN();
  double RefEnd = std::numeric_limits<double>::quiet_NaN();
  bool Shared = false;
  std::array<bool, body::SegmentCount> OwnFrame{}; ///< functional: sensor's own earth frame
  /// The joint heading correction (Options::jointHeadingCorrection) on the segment rows.
  void correctJointHeadings();
  double HeadingDeg = std::numeric_limits<double>::quiet_NaN();

  bool rowQuaternion(std::size_t row, int s, Eigen::Quaterniond& q) const;
  /// The functional knee-axis step (header comment); R0: window-mean sensor orientations.
  void calibrateKneeAxes(const SignalTable& table,
    const std::array<const Signal*, body::SegmentCount>& ornt,
    const std::array<Eigen::Matrix3d, body::SegmentCount>& R0, const Eigen::Matrix3d& B,
    std::size_t r0, std::size_t r1);
  /// Mounting::Functional (header comment); R0 window-mean sensor orientations, up the
  /// gravity direction in sensor axes, nominal the thesis mounting per segment.
  void calibrateFunctional(const SignalTable& table,
    const std::array<const Signal*, body::SegmentCount>& ornt,
    const std::array<Eigen::Matrix3d, body::SegmentCount>& R0,
    const std::array<Eigen::Vector3d, body::SegmentCount>& up,
    const std::array<Eigen::Matrix3d, body::SegmentCount>& nominal, std::size_t r0, std::size_t r1);
  /// The first still stretch of the trial (all mapped sensors' GYRO below stillRate for at
  /// least 1 s); false if none. Rows [r0, r1).
  bool detectStillWindow(const SignalTable& table, std::size_t& r0, std::size_t& r1) const;
  /// Thesis mounting: warns, naming the sensors, where gravity in the first still pose is
  /// far from the segment's long axis the nominal mounting assumes.
  void checkNominalMounting(
    const SignalTable& table, const std::array<const Signal*, body::SegmentCount>& ornt);
};

} // namespace skeleton
} // namespace imu

#endif
