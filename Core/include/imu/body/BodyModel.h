// SPDX-License-Identifier: BSD-3-Clause
// The body model shared by the virtual subject and the skeleton stages: the
// segments of the thesis's chain (Hahn & Marr 2017, ch. IV), their default
// lengths, the frames, the sensor mounting, the optical marker set and the
// joint coordinate systems (child segment relative to parent).
//
// FRAMES (fixed design decisions)
// - Earth frame: East-North-Up (x East, y North, z up); the floor is z = 0.
//   Gravity g = (0, 0, -9.80665) m/s^2.
// - Body and segment anatomical frames (ISB, Wu et al. 2002, 2005):
//   X anterior, Y superior / along the segment toward proximal, Z to the
//   subject's right (for both sides). In the anatomical pose (standing, arms
//   hanging, palms forward, feet flat) every segment frame equals the body
//   frame. The subject stands at the earth origin facing `heading` (degrees
//   clockwise from North; 0 = facing +y, so body X = +y, Y = +z, Z = +x).
// - Sensor frames, in segment coordinates (thesis ch. II: sensor x along the
//   segment, z away from the body; the pelvis sensor's x along the hips):
//     pelvis (sacrum)        x = +Z  z = -X
//     sternum                x = +Y  z = +X
//     shoulder_left (scap.)  x = -Z  z = -X     shoulder_right  x = +Z  z = -X
//     upper_arm, forearm, upper_leg, lower_leg:  x = -Y (distal),
//                            z lateral (left -Z, right +Z)
//     hand (dorsum)          x = -Y  z = -X
//     foot (dorsum)          x = +X  z = +Y
//     head (forehead)        x = +Y  z = +X
//   and y = z x x (right-handed). A sensor orientation is sensor-to-earth.
//
// SEGMENT CHAIN (thesis ch. IV). The pelvis origin is the mid-hip point; the
// hips lie at +-pelvisWidth/2 along the pelvis Z; the trunk runs from mid-hip
// up (+Y) to the neck base; the scapula vectors run from the neck base along
// +-Z to each shoulder joint; upper arm, forearm and hand hang along -Y; thigh
// and shank along -Y from the hip; the foot points anterior (+X) from the
// ankle to the toe tip; the head runs +Y from the neck base to the head top.
// Segment origins: pelvis and thorax at mid-hip, scapulae and head at the neck
// base, every limb segment at its proximal joint.
//
// DEFAULT LENGTHS from D. A. Winter, Biomechanics and Motor Control of Human
// Movement, 4th ed., Wiley 2009, Fig. 4.1 (segment lengths as fractions of the
// body height H): ankle height 0.039 H, shank 0.246 H (0.285 - 0.039), thigh
// 0.245 H (0.530 - 0.285), trunk mid-hip to neck base 0.288 H (0.818 - 0.530,
// shoulder height minus hip height), shoulder (neck base to shoulder joint)
// 0.1295 H (half the shoulder width 0.259 H), upper arm 0.186 H, forearm
// 0.146 H, hand 0.108 H, head (neck base to head top) 0.182 H (1 - 0.818).
// Two values are this model's assumptions, derived from Winter's widths:
// pelvis width (hip joint centre separation) 0.105 H = Winter's hip width
// 0.191 H (across the greater trochanters) minus 2 x 0.043 H (the trochanter
// lies 0.043 H lateral of the joint centre), and foot (ankle to toe tip)
// 0.114 H = 0.75 x Winter's foot length 0.152 H (the ankle taken a quarter of
// the foot length in front of the heel).
//
// JOINT ANGLES (child segment relative to parent, R_rel = R_parent^T R_child,
// degrees). Cardan Z-X-Y: R_rel = rotZ(a) rotX(b) rotY(c) (flexion about Z,
// ab/adduction about the floating X, axial rotation about the child's Y).
// Shoulder (humerus relative to thorax, ISB): Euler Y-X-Y: R_rel = rotY(a)
// rotX(b) rotY(c) (plane of elevation, elevation, axial rotation). Clinical
// signs, equal on both sides (the left side mirrored):
//
//   joint      parent->child       components (sign of a, b, c: left | right)
//   trunk      pelvis->thorax      flexion (-a) lateral_bending_right (+b) axial_rotation_left (+c)
//   neck       thorax->head        flexion (-a) lateral_bending_right (+b) axial_rotation_left (+c)
//   shoulder   thorax->upper arm   plane_of_elevation (-a | +a) elevation (+b | -b)
//                                  axial_rotation (internal +: -c | +c)
//   elbow      upper arm->forearm  flexion (+a) abduction (+b | -b) pronation (-c | +c)
//   wrist      forearm->hand       flexion (+a) abduction (+b | -b) internal_rotation (-c | +c)
//   hip        pelvis->thigh       flexion (+a) abduction (+b | -b) internal_rotation (-c | +c)
//   knee       thigh->shank        flexion (-a) abduction (+b | -b) internal_rotation (-c | +c)
//   ankle      shank->foot         dorsiflexion (+a) eversion (+b | -b) internal_rotation (-c | +c)
//
// Shoulder plane of elevation: 0 = abduction in the frontal plane, +90 =
// forward flexion; elevation >= 0 always (the solution with that sign is
// chosen); at elevation 0 the plane is undefined (ISB singularity) and is
// reported as 0 with the whole axial turn in axial_rotation.
#ifndef imu_BodyModel_h
#define imu_BodyModel_h

#include <Eigen/Geometry>

#include <array>
#include <string>
#include <vector>

namespace imu
{
namespace body
{

/// Body segments; the first 17 carry the tracked points of
/// imu::trackedPointNames(true) in the same order.
enum Segment : int
{
  Pelvis = 0,
  Thorax, // sternum sensor
  ScapulaLeft,
  ScapulaRight,
  UpperArmLeft,
  UpperArmRight,
  ForearmLeft,
  ForearmRight,
  HandLeft,
  HandRight,
  ThighLeft,
  ThighRight,
  ShankLeft,
  ShankRight,
  FootLeft,
  FootRight,
  Head,
  SegmentCount
};

/// -1 for left segments, +1 for right, 0 for midline ones (pelvis, thorax, head).
int segmentSide(Segment s);
/// The segment whose frame the segment's orientation is defined against
/// (the pelvis returns itself). Upper arms hang from the thorax (ISB
/// thoracohumeral), their positions from the scapula chain.
Segment orientationParent(Segment s);
/// Tracked point name carried by the segment ("pelvis", "sternum", ...).
std::string segmentPointName(Segment s);

/// Segment lengths in metres (see the header comment for the definitions).
struct SegmentLengths
{
  double height = 1.75;     ///< body height H
  double ankleHeight = 0.0; ///< ankle joint above the floor
  double pelvisWidth = 0.0; ///< hip joint centre separation
  double trunk = 0.0;       ///< mid-hip to neck base
  double shoulder = 0.0;    ///< neck base to shoulder joint
  double upperArm = 0.0;    ///< shoulder to elbow
  double forearm = 0.0;     ///< elbow to wrist
  double hand = 0.0;        ///< wrist to finger tip
  double thigh = 0.0;       ///< hip to knee
  double shank = 0.0;       ///< knee to ankle
  double foot = 0.0;        ///< ankle to toe tip
  double head = 0.0;        ///< neck base to head top
};

/// Bounds of human measures (m) that subject files and properties must keep:
/// a body of 0.3 to 3 m, no segment longer than 1.5 m.
constexpr double kMinBodyHeight = 0.3;
constexpr double kMaxBodyHeight = 3.0;
constexpr double kMaxSegmentLength = 1.5;

/// Winter's anthropometric defaults for a body height (m).
SegmentLengths winterSegmentLengths(double height);

/// Sensor axes in segment coordinates: columns (x, y, z) of the sensor frame.
Eigen::Matrix3d sensorMounting(Segment s);
/// Where the sensor sits in segment coordinates (m, from the segment origin):
/// on the skin surface a few centimetres along the sensor z, mid-segment for
/// the long bones.
Eigen::Vector3d sensorSite(Segment s, const SegmentLengths& L);

/// One optical marker fixed to a segment.
struct MarkerDefinition
{
  std::string name;      ///< e.g. "toe_left", "c7"
  Segment segment;       ///< carrier segment
  Eigen::Vector3d local; ///< position in segment coordinates (m)
};
/// The thesis's 30 markers (ch. VI): bilateral toe tip, heel, lateral/medial
/// malleolus, lateral/medial tibial condyle, trochanter, ASIS, PSIS, acromion,
/// lateral/medial humeral epicondyle, ulnar/radial styloid; C7 and T10.
std::vector<MarkerDefinition> markerSet(const SegmentLengths& L);

/// Joint centres and end points of the stick figure.
enum Landmark : int
{
  LmPelvis = 0,
  LmHipLeft,
  LmHipRight,
  LmKneeLeft,
  LmKneeRight,
  LmAnkleLeft,
  LmAnkleRight,
  LmToeLeft,
  LmToeRight,
  LmNeck,
  LmShoulderLeft,
  LmShoulderRight,
  LmElbowLeft,
  LmElbowRight,
  LmWristLeft,
  LmWristRight,
  LmFingerLeft,
  LmFingerRight,
  LmHeadTop,
  LandmarkCount
};
/// "pelvis", "hip_left", ..., "head_top".
std::string landmarkName(Landmark l);

/// Angle sequence of a joint coordinate system.
enum class JointSequence
{
  CardanZXY,
  EulerYXY
};

/// One joint of the table in the header comment.
struct JointDefinition
{
  std::string name; ///< "shoulder_left", "knee_right", "trunk", ...
  Segment parent;
  Segment child;
  JointSequence sequence;
  std::array<double, 3> signs;           ///< clinical = sign * raw angle
  std::array<std::string, 3> components; ///< clinical component names
};
/// Shoulders, elbows, wrists, hips, knees, ankles (left then right) and trunk;
/// `withNeck` appends the neck (thorax -> head).
const std::vector<JointDefinition>& jointDefinitions(bool withNeck = false);
/// True for the angle a clinician reads first at a main joint: hip and knee flexion, ankle
/// dorsiflexion, shoulder elevation (ISB Y-X-Y) or abduction (X-Z-Y), elbow flexion, on either
/// side; `joint` and `component` as in the column "<joint>_JNTANG" and its component names.
/// The default series of a joint-angle chart.
bool isMainPrimaryAngle(const std::string& joint, const std::string& component);
/// Clinical joint angles (deg) of child relative to parent (both segment-to-earth).
Eigen::Vector3d jointAnglesDeg(
  const JointDefinition& j, const Eigen::Matrix3d& parent, const Eigen::Matrix3d& child);
/// Child-relative-to-parent rotation for clinical angles (deg); inverse of
/// jointAnglesDeg wherever the decomposition is unique.
Eigen::Matrix3d jointRotation(const JointDefinition& j, const Eigen::Vector3d& clinicalDeg);
/// The definition named `name` (throws std::out_of_range if unknown).
const JointDefinition& jointDefinition(const std::string& name);

/// Body-to-earth rotation of the body frame for a heading (deg clockwise from North).
Eigen::Matrix3d bodyFrame(double headingDeg);

/// The configuration that forwardKinematics turns into a pose.
struct BodyState
{
  Eigen::Matrix3d pelvis = Eigen::Matrix3d::Identity();     ///< pelvis relative to the body frame
  Eigen::Vector3d pelvisPosition = Eigen::Vector3d::Zero(); ///< mid-hip, earth frame (m)
  /// Each segment relative to its orientationParent() (pelvis entry unused).
  std::array<Eigen::Matrix3d, SegmentCount> joint;
  /// When true the feet are oriented relative to the body frame (the ground)
  /// instead of the shanks, so they stay flat while the body sways.
  bool feetOnGround = false;
  BodyState() { joint.fill(Eigen::Matrix3d::Identity()); }
};

/// Segment orientations (segment-to-earth), origins and landmarks in the earth frame.
struct Pose
{
  std::array<Eigen::Matrix3d, SegmentCount> R;
  std::array<Eigen::Vector3d, SegmentCount> origin;
  std::array<Eigen::Vector3d, LandmarkCount> landmark;
  /// A point given in segment coordinates, in the earth frame.
  Eigen::Vector3d toEarth(Segment s, const Eigen::Vector3d& local) const
  {
    return origin[s] + R[s] * local;
  }
};

/// Chains the segments from the pelvis (thesis ch. IV).
Pose forwardKinematics(
  const SegmentLengths& L, const BodyState& state, const Eigen::Matrix3d& bodyToEarth);

} // namespace body
} // namespace imu

#endif
