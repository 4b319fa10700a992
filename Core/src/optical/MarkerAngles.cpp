// SPDX-License-Identifier: BSD-3-Clause
// Joint angles from optical markers (imu/optical/MarkerAngles.h).
#include "imu/optical/MarkerAngles.h"

#include "imu/base/Error.h"
#include "imu/base/Text.h"
#include "imu/body/BodyModel.h"
#include "imu/body/Skeleton.h"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

namespace imu
{
namespace optical
{

namespace
{
using body::Segment;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* kSide[2] = { "left", "right" };

Eigen::Vector3d nanVec()
{
  return Eigen::Vector3d::Constant(kNaN);
}

/// The right-handed frame (columns X, Y, Z) whose axis `a` is along `primary` and whose
/// axis `b` is `secondary` orthogonalised against it; NaN when either is degenerate.
Eigen::Matrix3d frame(
  int a, const Eigen::Vector3d& primary, int b, const Eigen::Vector3d& secondary)
{
  Eigen::Matrix3d R = Eigen::Matrix3d::Constant(kNaN);
  if (!primary.allFinite() || !secondary.allFinite() || primary.norm() < 1e-9)
  {
    return R;
  }
  const Eigen::Vector3d A = primary.normalized();
  const Eigen::Vector3d s = secondary - secondary.dot(A) * A;
  if (s.norm() < 1e-9)
  {
    return R;
  }
  const Eigen::Vector3d B = s.normalized();
  const int c = 3 - a - b;
  const bool cyclic = (b - a + 3) % 3 == 1; // (X, Y), (Y, Z), (Z, X): e_c = e_a x e_b
  R.col(a) = A;
  R.col(b) = B;
  R.col(c) = cyclic ? A.cross(B) : B.cross(A);
  return R;
}
const int X = 0, Y = 1, Z = 2;
} // namespace

std::vector<std::string> requiredMarkers(MarkerSet)
{
  std::vector<std::string> m;
  for (const char* s : kSide)
  {
    for (const char* n : { "toe", "heel", "malleolus_lateral", "malleolus_medial",
           "condyle_lateral", "condyle_medial", "trochanter", "asis", "psis", "acromion",
           "epicondyle_lateral", "epicondyle_medial", "styloid_ulnar", "styloid_radial" })
    {
      m.push_back(std::string(n) + "_" + s);
    }
  }
  m.push_back("c7");
  m.push_back("t10");
  return m;
}

MarkerAnglesResult markerJointAngles(const SignalTable& markers, const MarkerAnglesOptions& o)
{
  const std::size_t n = markers.rows();
  std::map<std::string, const Signal*> byName;
  std::vector<std::string> missing;
  for (const std::string& name : requiredMarkers(o.set))
  {
    auto it = o.mapping.find(name);
    const std::string label = it != o.mapping.end() ? it->second : name;
    const Signal* s = markers.find(label + "_POS");
    if (!s || s->components() != 3)
    {
      missing.push_back(label + (label != name ? " (for " + name + ")" : std::string()));
      continue;
    }
    byName[name] = s;
  }
  if (!missing.empty())
  {
    std::string list;
    for (const auto& m : missing)
    {
      list += (list.empty() ? "" : ", ") + m;
    }
    throw Error("marker angles (the thesis's 30-marker set): the table lacks " +
      std::to_string(missing.size()) + " marker(s) the set needs: " + list +
      " (give a mapping to the file's labels)");
  }
  auto P = [&](const std::string& name, std::size_t i)
  {
    const Signal* s = byName.at(name);
    return Eigen::Vector3d(s->at(i, 0), s->at(i, 1), s->at(i, 2));
  };

  MarkerAnglesResult res;
  res.angles.time = markers.time;
  res.angles.samplingFrequency = markers.samplingFrequency;
  res.centres.time = markers.time;
  res.centres.samplingFrequency = markers.samplingFrequency;
  const std::vector<std::string> centreNames = { "pelvis", "hip_left", "hip_right", "knee_left",
    "knee_right", "ankle_left", "ankle_right", "toe_left", "toe_right", "neck", "shoulder_left",
    "shoulder_right", "elbow_left", "elbow_right", "wrist_left", "wrist_right" };
  std::map<std::string, Signal*> centre;
  for (const auto& c : centreNames)
  {
    centre[c] = &res.centres.addSignal(c, "POS", "m", { "x", "y", "z" }, kNaN);
  }
  std::vector<const body::JointDefinition*> joints;
  std::vector<Signal*> isb, inc;
  for (const auto& j : body::jointDefinitions(false))
  {
    if (j.child == body::HandLeft || j.child == body::HandRight)
    {
      continue; // no hand markers in the set
    }
    joints.push_back(&j);
    isb.push_back(&res.angles.addSignal(
      j.name, "JNTANG", "deg", { j.components[0], j.components[1], j.components[2] }, kNaN));
    inc.push_back(&res.angles.addSignal(j.name + "_included", "JNTANG", "deg", { "" }, kNaN));
  }
  res.angles.metadata["JointCoordinateSystems"] =
    "ISB (Wu et al. 2002, 2005), Cardan Z-X-Y; shoulder Euler Y-X-Y; segment frames from the "
    "thesis's 30 markers (imu/optical/MarkerAngles.h)";
  res.angles.metadata["IncludedAngle"] =
    "thesis eq. 3, atan2(|A x B|, A . B) between adjacent segment vectors";
  res.angles.metadata["TrackingSystemName"] = "optical markers";
  res.notes.push_back("hip joint centres: Harrington et al. 2007; shoulder: Rab et al. 2002; "
                      "knee, ankle, elbow, wrist: marker midpoints");

  for (std::size_t i = 0; i < n; ++i)
  {
    std::array<Eigen::Matrix3d, body::SegmentCount> R;
    R.fill(Eigen::Matrix3d::Constant(kNaN));
    std::map<std::string, Eigen::Vector3d> c;
    // pelvis and hips
    const Eigen::Vector3d la = P("asis_left", i), ra = P("asis_right", i), lp = P("psis_left", i),
                          rp = P("psis_right", i);
    const Eigen::Vector3d midA = 0.5 * (la + ra), midP = 0.5 * (lp + rp);
    R[body::Pelvis] = frame(Z, ra - la, X, midA - midP);
    {
      const double pw = (ra - la).norm();
      const double pd = std::abs((midA - midP).dot(R[body::Pelvis].col(0)));
      for (int k = 0; k < 2; ++k)
      {
        const double z = (k == 0 ? -1.0 : 1.0) * (0.33 * pw + 0.0073);
        c[std::string("hip_") + kSide[k]] =
          midA + R[body::Pelvis] * Eigen::Vector3d(-0.24 * pd - 0.0099, -0.30 * pw - 0.0109, z);
      }
      c["pelvis"] = 0.5 * (c["hip_left"] + c["hip_right"]);
    }
    // thorax and shoulders
    const Eigen::Vector3d c7 = P("c7", i), t10 = P("t10", i);
    const Eigen::Vector3d acl = P("acromion_left", i), acr = P("acromion_right", i);
    R[body::Thorax] = frame(Y, c7 - t10, Z, acr - acl);
    c["neck"] = c7;
    const double aw = (acr - acl).norm();
    c["shoulder_left"] = acl - 0.17 * aw * R[body::Thorax].col(1);
    c["shoulder_right"] = acr - 0.17 * aw * R[body::Thorax].col(1);
    for (int k = 0; k < 2; ++k)
    {
      const std::string s = std::string("_") + kSide[k];
      const double sign = k == 0 ? -1.0 : 1.0; // lateral - medial points right on the right side
      const Eigen::Vector3d knee = 0.5 * (P("condyle_lateral" + s, i) + P("condyle_medial" + s, i));
      const Eigen::Vector3d ankle =
        0.5 * (P("malleolus_lateral" + s, i) + P("malleolus_medial" + s, i));
      const Eigen::Vector3d elbow =
        0.5 * (P("epicondyle_lateral" + s, i) + P("epicondyle_medial" + s, i));
      const Eigen::Vector3d wrist = 0.5 * (P("styloid_ulnar" + s, i) + P("styloid_radial" + s, i));
      c["knee" + s] = knee;
      c["ankle" + s] = ankle;
      c["elbow" + s] = elbow;
      c["wrist" + s] = wrist;
      c["toe" + s] = P("toe" + s, i);
      const Eigen::Vector3d hip = c["hip" + s], shoulder = c["shoulder" + s];
      const Segment thigh = k == 0 ? body::ThighLeft : body::ThighRight;
      const Segment shank = k == 0 ? body::ShankLeft : body::ShankRight;
      const Segment foot = k == 0 ? body::FootLeft : body::FootRight;
      const Segment arm = k == 0 ? body::UpperArmLeft : body::UpperArmRight;
      const Segment fore = k == 0 ? body::ForearmLeft : body::ForearmRight;
      const Eigen::Vector3d mall = P("malleolus_lateral" + s, i) - P("malleolus_medial" + s, i);
      R[thigh] = frame(Y, hip - knee, Z, sign * (P("trochanter" + s, i) - hip));
      R[shank] = frame(Y, knee - ankle, Z, sign * mall);
      R[foot] = frame(X, P("toe" + s, i) - P("heel" + s, i), Z, sign * mall);
      R[arm] = frame(Y, shoulder - elbow, Z,
        sign * (P("epicondyle_lateral" + s, i) - P("epicondyle_medial" + s, i)));
      R[fore] =
        frame(Y, elbow - wrist, Z, sign * (P("styloid_radial" + s, i) - P("styloid_ulnar" + s, i)));
    }
    for (const auto& kv : c)
    {
      if (kv.second.allFinite())
      {
        for (int a = 0; a < 3; ++a)
        {
          centre[kv.first]->at(i, a) = kv.second[a];
        }
      }
    }
    for (std::size_t k = 0; k < joints.size(); ++k)
    {
      const auto& j = *joints[k];
      const Eigen::Matrix3d& Pm = R[j.parent];
      const Eigen::Matrix3d& Cm = R[j.child];
      if (!Pm.allFinite() || !Cm.allFinite())
      {
        continue;
      }
      const Eigen::Vector3d a = body::jointAnglesDeg(j, Pm, Cm);
      for (int m = 0; m < 3; ++m)
      {
        isb[k]->at(i, m) = a[m];
      }
      const auto v = skeleton::includedAngleVectors(j, Pm, Cm);
      inc[k]->at(i, 0) = skeleton::includedAngleDeg(v.first, v.second);
    }
  }
  return res;
}

} // namespace optical
} // namespace imu
