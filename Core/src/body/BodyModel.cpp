// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/Constants.h"
#include "imu/body/BodyModel.h"

#include "imu/body/BodyRotation.h"
#include "imu/base/TrackedPoints.h"

#include <cmath>
#include <stdexcept>

namespace imu
{
namespace body
{
namespace
{
const Eigen::Vector3d eX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d eY = Eigen::Vector3d::UnitY();
const Eigen::Vector3d eZ = Eigen::Vector3d::UnitZ();

Eigen::Matrix3d mounting(const Eigen::Vector3d& x, const Eigen::Vector3d& z)
{
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = z.cross(x);
  m.col(2) = z;
  return m;
}
}

int segmentSide(Segment s)
{
  switch (s)
  {
    case ScapulaLeft:
    case UpperArmLeft:
    case ForearmLeft:
    case HandLeft:
    case ThighLeft:
    case ShankLeft:
    case FootLeft:
      return -1;
    case ScapulaRight:
    case UpperArmRight:
    case ForearmRight:
    case HandRight:
    case ThighRight:
    case ShankRight:
    case FootRight:
      return 1;
    default:
      return 0;
  }
}

Segment orientationParent(Segment s)
{
  switch (s)
  {
    case Thorax:
      return Pelvis;
    case ScapulaLeft:
    case ScapulaRight:
    case UpperArmLeft:
    case UpperArmRight:
    case Head:
      return Thorax;
    case ForearmLeft:
      return UpperArmLeft;
    case ForearmRight:
      return UpperArmRight;
    case HandLeft:
      return ForearmLeft;
    case HandRight:
      return ForearmRight;
    case ThighLeft:
    case ThighRight:
      return Pelvis;
    case ShankLeft:
      return ThighLeft;
    case ShankRight:
      return ThighRight;
    case FootLeft:
      return ShankLeft;
    case FootRight:
      return ShankRight;
    default:
      return Pelvis;
  }
}

std::string segmentPointName(Segment s)
{
  return imu::trackedPointNames(true).at(static_cast<std::size_t>(s));
}

SegmentLengths winterSegmentLengths(double H)
{
  SegmentLengths L;
  L.height = H;
  L.ankleHeight = 0.039 * H;
  L.pelvisWidth = (0.191 - 2.0 * 0.043) * H;
  L.trunk = (0.818 - 0.530) * H;
  L.shoulder = 0.259 * H / 2.0;
  L.upperArm = 0.186 * H;
  L.forearm = 0.146 * H;
  L.hand = 0.108 * H;
  L.thigh = (0.530 - 0.285) * H;
  L.shank = (0.285 - 0.039) * H;
  L.foot = 0.75 * 0.152 * H;
  L.head = (1.0 - 0.818) * H;
  return L;
}

Eigen::Matrix3d sensorMounting(Segment s)
{
  const int side = segmentSide(s);
  switch (s)
  {
    case Pelvis:
      return mounting(eZ, -eX);
    case Thorax:
      return mounting(eY, eX);
    case ScapulaLeft:
    case ScapulaRight:
      return mounting(side * eZ, -eX);
    case UpperArmLeft:
    case UpperArmRight:
    case ForearmLeft:
    case ForearmRight:
    case ThighLeft:
    case ThighRight:
    case ShankLeft:
    case ShankRight:
      return mounting(-eY, side * eZ);
    case HandLeft:
    case HandRight:
      return mounting(-eY, -eX);
    case FootLeft:
    case FootRight:
      return mounting(eX, eY);
    case Head:
      return mounting(eY, eX);
    default:
      throw std::out_of_range("sensorMounting: no such segment");
  }
}

// Sensor sites: surface offsets are typical adult soft-tissue depths, scaled
// with the body height (s = H / 1.75 m); they are this model's choice.
Eigen::Vector3d sensorSite(Segment seg, const SegmentLengths& L)
{
  const double s = L.height / 1.75;
  const double side = segmentSide(seg);
  switch (seg)
  {
    case Pelvis: // on the sacrum, behind and a little above mid-hip
      return { -0.10 * s, 0.05 * s, 0.0 };
    case Thorax: // on the sternum just below the collarbones
      return { 0.10 * s, 0.85 * L.trunk, 0.0 };
    case ScapulaLeft:
    case ScapulaRight: // on the shoulder blade
      return { -0.08 * s, -0.06 * s, side * 0.5 * L.shoulder };
    case UpperArmLeft:
    case UpperArmRight:
      return { 0.0, -0.5 * L.upperArm, side * 0.05 * s };
    case ForearmLeft:
    case ForearmRight:
      return { 0.0, -0.5 * L.forearm, side * 0.04 * s };
    case HandLeft:
    case HandRight: // back of the hand
      return { -0.02 * s, -0.35 * L.hand, 0.0 };
    case ThighLeft:
    case ThighRight:
      return { 0.0, -0.5 * L.thigh, side * 0.08 * s };
    case ShankLeft:
    case ShankRight:
      return { 0.0, -0.5 * L.shank, side * 0.05 * s };
    case FootLeft:
    case FootRight: // on the dorsum of the foot
      return { 0.35 * L.foot, 0.0, 0.0 };
    case Head: // forehead
      return { 0.09 * s, 0.6 * L.head, 0.0 };
    default:
      throw std::out_of_range("sensorSite: no such segment");
  }
}

// Marker sites: bony landmarks placed on the skin relative to the joint
// centres of the model; offsets (model choices) scale with s = H / 1.75 m.
std::vector<MarkerDefinition> markerSet(const SegmentLengths& L)
{
  const double s = L.height / 1.75;
  const double trochanterLateral = 0.043 * L.height; // consistent with the pelvis width default
  std::vector<MarkerDefinition> m;
  const char* sideName[2] = { "left", "right" };
  for (int k = 0; k < 2; ++k)
  {
    const double lat = k == 0 ? -1.0 : 1.0; // lateral direction along Z
    const std::string sfx = std::string("_") + sideName[k];
    const Segment foot = k == 0 ? FootLeft : FootRight;
    const Segment shank = k == 0 ? ShankLeft : ShankRight;
    const Segment thigh = k == 0 ? ThighLeft : ThighRight;
    const Segment scap = k == 0 ? ScapulaLeft : ScapulaRight;
    const Segment arm = k == 0 ? UpperArmLeft : UpperArmRight;
    const Segment fore = k == 0 ? ForearmLeft : ForearmRight;
    m.push_back({ "toe" + sfx, foot, { L.foot, -L.ankleHeight + 0.02 * s, 0.0 } });
    m.push_back(
      { "heel" + sfx, foot, { -0.038 * L.height - 0.01 * s, -L.ankleHeight + 0.03 * s, 0.0 } });
    m.push_back({ "malleolus_lateral" + sfx, shank, { -0.005 * s, -L.shank, lat * 0.035 * s } });
    m.push_back(
      { "malleolus_medial" + sfx, shank, { 0.005 * s, -L.shank + 0.01 * s, -lat * 0.03 * s } });
    m.push_back({ "condyle_lateral" + sfx, shank, { 0.0, -0.02 * s, lat * 0.045 * s } });
    m.push_back({ "condyle_medial" + sfx, shank, { 0.0, -0.02 * s, -lat * 0.045 * s } });
    m.push_back({ "trochanter" + sfx, thigh, { 0.0, -0.01 * s, lat * trochanterLateral } });
    m.push_back({ "asis" + sfx, Pelvis, { 0.05 * s, 0.09 * s, lat * 0.12 * s } });
    m.push_back({ "psis" + sfx, Pelvis, { -0.10 * s, 0.11 * s, lat * 0.045 * s } });
    m.push_back(
      { "acromion" + sfx, scap, { -0.01 * s, 0.04 * s, lat * (L.shoulder + 0.005 * s) } });
    m.push_back({ "epicondyle_lateral" + sfx, arm, { 0.0, -L.upperArm, lat * 0.035 * s } });
    m.push_back({ "epicondyle_medial" + sfx, arm, { 0.0, -L.upperArm, -lat * 0.04 * s } });
    m.push_back({ "styloid_ulnar" + sfx, fore, { 0.0, -L.forearm, -lat * 0.025 * s } });
    m.push_back({ "styloid_radial" + sfx, fore, { 0.0, -L.forearm, lat * 0.03 * s } });
  }
  m.push_back({ "c7", Thorax, { -0.07 * s, L.trunk + 0.01 * s, 0.0 } });
  m.push_back({ "t10", Thorax, { -0.12 * s, 0.55 * L.trunk, 0.0 } });
  return m;
}

std::string landmarkName(Landmark l)
{
  static const char* const names[LandmarkCount] = { "pelvis", "hip_left", "hip_right", "knee_left",
    "knee_right", "ankle_left", "ankle_right", "toe_left", "toe_right", "neck", "shoulder_left",
    "shoulder_right", "elbow_left", "elbow_right", "wrist_left", "wrist_right", "finger_left",
    "finger_right", "head_top" };
  if (l < 0 || l >= LandmarkCount)
  {
    throw std::out_of_range("landmarkName: no such landmark");
  }
  return names[l];
}

bool isMainPrimaryAngle(const std::string& joint, const std::string& component)
{
  const auto sided = [&joint](const char* base)
  {
    const std::string b(base);
    return joint == b + "_left" || joint == b + "_right";
  };
  if (sided("hip") || sided("knee") || sided("elbow"))
  {
    return component == "flexion";
  }
  if (sided("ankle"))
  {
    return component == "dorsiflexion";
  }
  if (sided("shoulder"))
  {
    return component == "elevation" || component == "abduction";
  }
  return false;
}

const std::vector<JointDefinition>& jointDefinitions(bool withNeck)
{
  static const std::vector<JointDefinition> base = []
  {
    std::vector<JointDefinition> v;
    const std::array<std::string, 3> cardan = { "flexion", "abduction", "internal_rotation" };
    struct Limb
    {
      const char* name;
      Segment left[2];
      Segment right[2];
      double flexSign;
      std::array<std::string, 3> comps;
    };
    const Limb limbs[] = {
      { "shoulder", { Thorax, UpperArmLeft }, { Thorax, UpperArmRight }, 1.0,
        { "plane_of_elevation", "elevation", "axial_rotation" } },
      { "elbow", { UpperArmLeft, ForearmLeft }, { UpperArmRight, ForearmRight }, 1.0,
        { "flexion", "abduction", "pronation" } },
      { "wrist", { ForearmLeft, HandLeft }, { ForearmRight, HandRight }, 1.0, cardan },
      { "hip", { Pelvis, ThighLeft }, { Pelvis, ThighRight }, 1.0, cardan },
      { "knee", { ThighLeft, ShankLeft }, { ThighRight, ShankRight }, -1.0, cardan },
      { "ankle", { ShankLeft, FootLeft }, { ShankRight, FootRight }, 1.0,
        { "dorsiflexion", "eversion", "internal_rotation" } },
    };
    for (const auto& l : limbs)
    {
      const bool shoulder = std::string(l.name) == "shoulder";
      for (int k = 0; k < 2; ++k)
      {
        const double side = k == 0 ? -1.0 : 1.0;
        JointDefinition j;
        j.name = std::string(l.name) + (k == 0 ? "_left" : "_right");
        j.parent = k == 0 ? l.left[0] : l.right[0];
        j.child = k == 0 ? l.left[1] : l.right[1];
        j.components = l.comps;
        if (shoulder)
        {
          j.sequence = JointSequence::EulerYXY;
          j.signs = { side, -side, side };
        }
        else
        {
          j.sequence = JointSequence::CardanZXY;
          j.signs = { l.flexSign, -side, side };
        }
        v.push_back(j);
      }
    }
    v.push_back({ "trunk", Pelvis, Thorax, JointSequence::CardanZXY, { -1.0, 1.0, 1.0 },
      { "flexion", "lateral_bending_right", "axial_rotation_left" } });
    return v;
  }();
  static const std::vector<JointDefinition> withHead = []
  {
    auto v = base;
    v.push_back({ "neck", Thorax, Head, JointSequence::CardanZXY, { -1.0, 1.0, 1.0 },
      { "flexion", "lateral_bending_right", "axial_rotation_left" } });
    return v;
  }();
  return withNeck ? withHead : base;
}

const JointDefinition& jointDefinition(const std::string& name)
{
  for (const auto& j : jointDefinitions(true))
  {
    if (j.name == name)
    {
      return j;
    }
  }
  throw std::out_of_range("jointDefinition: unknown joint " + name);
}

Eigen::Vector3d jointAnglesDeg(
  const JointDefinition& j, const Eigen::Matrix3d& parent, const Eigen::Matrix3d& child)
{
  const Eigen::Matrix3d rel = parent.transpose() * child;
  Eigen::Vector3d raw = j.sequence == JointSequence::CardanZXY
    ? toCardanZXY(rel)
    : toEulerYXY(rel, j.signs[1]); // elevation = sign * b >= 0
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i)
  {
    out[i] = j.signs[i] * raw[i] / kDeg;
  }
  return out;
}

Eigen::Matrix3d jointRotation(const JointDefinition& j, const Eigen::Vector3d& clinicalDeg)
{
  Eigen::Vector3d raw;
  for (int i = 0; i < 3; ++i)
  {
    raw[i] = j.signs[i] * clinicalDeg[i] * kDeg; // signs are +-1, their own inverse
  }
  return j.sequence == JointSequence::CardanZXY ? fromCardanZXY(raw) : fromEulerYXY(raw);
}

Eigen::Matrix3d bodyFrame(double headingDeg)
{
  Eigen::Matrix3d b0;
  b0.col(0) = Eigen::Vector3d(0, 1, 0); // anterior = North
  b0.col(1) = Eigen::Vector3d(0, 0, 1); // superior = up
  b0.col(2) = Eigen::Vector3d(1, 0, 0); // right = East
  return rotZ(-headingDeg * kDeg) * b0;
}

Pose forwardKinematics(const SegmentLengths& L, const BodyState& st, const Eigen::Matrix3d& RB)
{
  Pose p;
  auto& R = p.R;
  auto& o = p.origin;
  auto& lm = p.landmark;
  R[Pelvis] = RB * st.pelvis;
  o[Pelvis] = st.pelvisPosition;
  lm[LmPelvis] = o[Pelvis];
  R[Thorax] = R[Pelvis] * st.joint[Thorax];
  o[Thorax] = o[Pelvis];
  const Eigen::Vector3d neck = o[Pelvis] + L.trunk * (R[Thorax] * eY);
  lm[LmNeck] = neck;
  R[Head] = R[Thorax] * st.joint[Head];
  o[Head] = neck;
  lm[LmHeadTop] = neck + L.head * (R[Head] * eY);

  for (int k = 0; k < 2; ++k)
  {
    const double side = k == 0 ? -1.0 : 1.0;
    const Segment scap = k == 0 ? ScapulaLeft : ScapulaRight;
    const Segment arm = k == 0 ? UpperArmLeft : UpperArmRight;
    const Segment fore = k == 0 ? ForearmLeft : ForearmRight;
    const Segment hand = k == 0 ? HandLeft : HandRight;
    const Segment thigh = k == 0 ? ThighLeft : ThighRight;
    const Segment shank = k == 0 ? ShankLeft : ShankRight;
    const Segment foot = k == 0 ? FootLeft : FootRight;

    R[scap] = R[Thorax] * st.joint[scap];
    o[scap] = neck;
    const Eigen::Vector3d shoulder = neck + side * L.shoulder * (R[scap] * eZ);
    R[arm] = R[Thorax] * st.joint[arm];
    o[arm] = shoulder;
    const Eigen::Vector3d elbow = shoulder - L.upperArm * (R[arm] * eY);
    R[fore] = R[arm] * st.joint[fore];
    o[fore] = elbow;
    const Eigen::Vector3d wrist = elbow - L.forearm * (R[fore] * eY);
    R[hand] = R[fore] * st.joint[hand];
    o[hand] = wrist;
    const Eigen::Vector3d finger = wrist - L.hand * (R[hand] * eY);

    const Eigen::Vector3d hip = o[Pelvis] + side * 0.5 * L.pelvisWidth * (R[Pelvis] * eZ);
    R[thigh] = R[Pelvis] * st.joint[thigh];
    o[thigh] = hip;
    const Eigen::Vector3d knee = hip - L.thigh * (R[thigh] * eY);
    R[shank] = R[thigh] * st.joint[shank];
    o[shank] = knee;
    const Eigen::Vector3d ankle = knee - L.shank * (R[shank] * eY);
    R[foot] = (st.feetOnGround ? RB : R[shank]) * st.joint[foot];
    o[foot] = ankle;
    const Eigen::Vector3d toe = ankle + L.foot * (R[foot] * eX);

    lm[LmHipLeft + k] = hip;
    lm[LmKneeLeft + k] = knee;
    lm[LmAnkleLeft + k] = ankle;
    lm[LmToeLeft + k] = toe;
    lm[LmShoulderLeft + k] = shoulder;
    lm[LmElbowLeft + k] = elbow;
    lm[LmWristLeft + k] = wrist;
    lm[LmFingerLeft + k] = finger;
  }
  return p;
}

} // namespace body
} // namespace imu
