// SPDX-License-Identifier: BSD-3-Clause
// Joint angles from optical markers (imu/optical/MarkerAngles.h).
#include "imu/optical/MarkerAngles.h"

#include "imu/base/Error.h"
#include "imu/base/Text.h"
#include "imu/body/BodyModel.h"
#include "imu/body/Skeleton.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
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

std::vector<std::string> requiredMarkers(MarkerSet set)
{
  std::vector<std::string> m;
  if (set == MarkerSet::PlugInGaitLower || set == MarkerSet::PlugInGaitFull)
  {
    for (const char* s : { "L", "R" })
    {
      for (const char* n : { "ASI", "PSI", "THI", "KNE", "TIB", "ANK", "HEE", "TOE" })
      {
        m.push_back(std::string(s) + n);
      }
    }
    if (set == MarkerSet::PlugInGaitFull)
    {
      for (const char* n : { "C7", "T10", "CLAV", "STRN" })
      {
        m.push_back(n);
      }
      for (const char* s : { "L", "R" })
      {
        for (const char* n : { "SHO", "ELB", "WRA", "WRB" })
        {
          m.push_back(std::string(s) + n);
        }
      }
    }
    return m;
  }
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

Eigen::Vector3d chordJointCentre(const Eigen::Vector3d& proximal, const Eigen::Vector3d& wand,
  const Eigen::Vector3d& marker, double distance)
{
  // In the right triangle proximal - J - marker (right angle at J), J is at distance d
  // from the marker: its foot on the line marker -> proximal lies d^2 / L along it, and J
  // d sqrt(L^2 - d^2) / L off the line, away from the wand.
  const Eigen::Vector3d a = proximal - marker;
  const double L = a.norm();
  const double d = distance;
  if (!(L > d) || !(d > 0.0) || !wand.allFinite() || !a.allFinite())
  {
    return nanVec();
  }
  const Eigen::Vector3d ah = a / L;
  Eigen::Vector3d u = (wand - marker) - (wand - marker).dot(ah) * ah;
  if (u.norm() < 1e-9)
  {
    return nanVec();
  }
  u.normalize();
  return marker + (d * d / L) * ah - (d * std::sqrt(L * L - d * d) / L) * u;
}

Eigen::Vector3d hingeJointCentre(const Eigen::Vector3d& proximal, const Eigen::Vector3d& distal,
  const Eigen::Vector3d& marker, double distance, double side, const Eigen::Vector3d& medial)
{
  // With the marker as origin (S, W the centres, J the sought one): (S - J).J = 0 and
  // (W - J).J = 0 with |J| = d give J.S = J.W = d^2: J is on the line p + t m (m = S x W,
  // p in the span of S and W) where it meets the sphere |J| = d.
  const double d = distance;
  const Eigen::Vector3d S = proximal - marker, W = distal - marker;
  if (!S.allFinite() || !W.allFinite() || !medial.allFinite() || !(d > 0.0))
  {
    return nanVec();
  }
  const Eigen::Vector3d m = S.cross(W);
  const double sine = m.norm() / (S.norm() * W.norm());
  Eigen::Vector3d J;
  if (sine > std::sin(10.0 * M_PI / 180.0))
  {
    Eigen::Matrix2d A;
    A << S.dot(S), S.dot(W), S.dot(W), W.dot(W);
    const Eigen::Vector2d ab = A.inverse() * Eigen::Vector2d(d * d, d * d);
    const Eigen::Vector3d p = ab[0] * S + ab[1] * W;
    const double t2 = d * d - p.squaredNorm();
    if (!(t2 >= 0.0))
    {
      return nanVec();
    }
    // Flexion turns the distal centre forward about the right-pointing hinge axis on both
    // sides, so S x W points to the subject's left: the marker is lateral, and the centre
    // medial of it, along +m on the right side and -m on the left.
    const Eigen::Vector3d mh = m.normalized();
    J = p + side * std::sqrt(t2) * mh;
  }
  else
  {
    // the limb straight: the hinge axis is not defined by the centres; medially, square to
    // the limb
    const Eigen::Vector3d along = S.normalized();
    Eigen::Vector3d u = medial - medial.dot(along) * along;
    if (u.norm() < 1e-9)
    {
      return nanVec();
    }
    J = d * u.normalized();
  }
  return marker + J;
}

Eigen::Vector3d davisHipCentre(double legLength, double interAsis, double markerRadius, double side)
{
  const double C = 0.115 * legLength - 0.0153;
  const double theta = 28.4 * M_PI / 180.0, beta = 18.0 * M_PI / 180.0;
  const double xdis = 0.1288 * legLength - 0.04856;
  const double x = C * std::cos(theta) * std::sin(beta) - (xdis + markerRadius) * std::cos(beta);
  const double y = -C * std::cos(theta) * std::cos(beta) - (xdis + markerRadius) * std::sin(beta);
  const double z = side * (0.5 * interAsis - C * std::sin(theta));
  return Eigen::Vector3d(x, y, z);
}

namespace
{
/// Subject measures: the options', else the table's metadata (C3D PROCESSING, mm), else a
/// fallback; `notes` says where each came from.
struct Measures
{
  double leg[2] = { 0, 0 }, knee[2] = { 0, 0 }, ankle[2] = { 0, 0 }, elbow[2] = { 0, 0 };
  double markerRadius = 0.007;
};

double fromMetadata(const SignalTable& t, const std::string& key)
{
  auto it = t.metadata.find("C3D:PROCESSING:" + key);
  if (it == t.metadata.end())
  {
    return 0.0;
  }
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  return end != it->second.c_str() && std::isfinite(v) && v > 0.0 ? v * 0.001 : 0.0;
}

double measure(double given, const SignalTable& t, const std::string& key, double fallback,
  const std::string& what, std::vector<std::string>& notes)
{
  if (given > 0.0)
  {
    return given;
  }
  const double m = fromMetadata(t, key);
  if (m > 0.0)
  {
    notes.push_back(what + " " + text::number(m) + " m from the file (PROCESSING:" + key + ")");
    return m;
  }
  if (fallback > 0.0)
  {
    notes.push_back(what + " not given: " + text::number(fallback) + " m assumed");
  }
  return fallback;
}
} // namespace

MarkerAnglesResult markerJointAngles(const SignalTable& markers, const MarkerAnglesOptions& o)
{
  const bool pig = o.set == MarkerSet::PlugInGaitLower || o.set == MarkerSet::PlugInGaitFull;
  const bool upper = o.set != MarkerSet::PlugInGaitLower;
  const std::string setName = o.set == MarkerSet::Thesis30 ? "the thesis's 30-marker set"
    : upper                                                ? "Plug-in-Gait full body"
                                                           : "Plug-in-Gait lower body";
  const std::size_t n = markers.rows();
  std::map<std::string, const Signal*> byName;
  std::vector<std::string> missing;
  std::vector<std::string> notes;
  auto lookup = [&](const std::string& name) -> const Signal*
  {
    auto it = o.mapping.find(name);
    const std::string label = it != o.mapping.end() ? it->second : name;
    const Signal* s = markers.find(label + "_POS");
    return s && s->components() == 3 ? s : nullptr;
  };
  for (const std::string& name : requiredMarkers(o.set))
  {
    const Signal* s = lookup(name);
    if (!s && pig && (name == "LPSI" || name == "RPSI"))
    {
      s = lookup("SACR"); // the sacral marker stands for both PSIS markers
      if (s && name == "LPSI")
      {
        notes.push_back("no LPSI/RPSI: the pelvis from SACR");
      }
    }
    if (!s)
    {
      auto it = o.mapping.find(name);
      const std::string label = it != o.mapping.end() ? it->second : name;
      missing.push_back(label + (label != name ? " (for " + name + ")" : std::string()) +
        (pig && (name == "LPSI" || name == "RPSI") ? " (or SACR)" : ""));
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
    throw Error("marker angles (" + setName + "): the table lacks " +
      std::to_string(missing.size()) + " marker(s) the set needs: " + list +
      " (give a mapping to the file's labels)");
  }
  auto P = [&](const std::string& name, std::size_t i)
  {
    const Signal* s = byName.at(name);
    return Eigen::Vector3d(s->at(i, 0), s->at(i, 1), s->at(i, 2));
  };
  // marker names of the set for one side (k 0 left, 1 right)
  auto asisName = [&](int k)
  { return pig ? std::string(k ? "RASI" : "LASI") : std::string("asis_") + kSide[k]; };
  auto psisName = [&](int k)
  { return pig ? std::string(k ? "RPSI" : "LPSI") : std::string("psis_") + kSide[k]; };
  auto ankName = [&](int k)
  { return pig ? std::string(k ? "RANK" : "LANK") : std::string("malleolus_lateral_") + kSide[k]; };

  // Subject measures.
  Measures ms;
  if (pig || o.hip == HipRegression::Davis)
  {
    ms.markerRadius = 0.5 *
      measure(o.subject.markerDiameter, markers, "MARKERDIAMETER", 0.014, "marker diameter", notes);
  }
  for (int k = 0; k < 2; ++k)
  {
    const std::string S = k ? "R" : "L";
    const std::string side = kSide[k];
    if (pig)
    {
      ms.knee[k] = measure(
        o.subject.kneeWidth[k], markers, S + "KNEEWIDTH", 0.100, side + " knee width", notes);
      ms.ankle[k] = measure(
        o.subject.ankleWidth[k], markers, S + "ANKLEWIDTH", 0.070, side + " ankle width", notes);
      if (upper)
      {
        ms.elbow[k] = measure(
          o.subject.elbowWidth[k], markers, S + "ELBOWWIDTH", 0.070, side + " elbow width", notes);
      }
    }
    if (o.hip == HipRegression::Davis)
    {
      ms.leg[k] =
        measure(o.subject.legLength[k], markers, S + "LEGLENGTH", 0.0, side + " leg length", notes);
      if (!(ms.leg[k] > 0.0))
      {
        // the leg stretched: the 95th percentile of the ASIS - lateral malleolus distance
        std::vector<double> d;
        for (std::size_t i = 0; i < n; ++i)
        {
          const double v = (P(asisName(k), i) - P(ankName(k), i)).norm();
          if (std::isfinite(v))
          {
            d.push_back(v);
          }
        }
        if (d.empty())
        {
          throw Error("marker angles (" + setName + "): the " + side +
            " leg length is not given and the ASIS and ankle markers are never seen together");
        }
        std::sort(d.begin(), d.end());
        ms.leg[k] = d[std::min(d.size() - 1, static_cast<std::size_t>(0.95 * double(d.size())))];
        notes.push_back(side + " leg length not given: " + text::number(ms.leg[k]) +
          " m from the markers (95th percentile of the ASIS - ankle marker distance)");
      }
    }
  }

  MarkerAnglesResult res;
  res.angles.time = markers.time;
  res.angles.samplingFrequency = markers.samplingFrequency;
  res.centres.time = markers.time;
  res.centres.samplingFrequency = markers.samplingFrequency;
  std::vector<std::string> centreNames = { "pelvis", "hip_left", "hip_right", "knee_left",
    "knee_right", "ankle_left", "ankle_right", "toe_left", "toe_right" };
  if (upper)
  {
    for (const char* c : { "neck", "shoulder_left", "shoulder_right", "elbow_left", "elbow_right",
           "wrist_left", "wrist_right" })
    {
      centreNames.push_back(c);
    }
  }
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
      continue; // no hand markers in the sets
    }
    const bool upperJoint = j.parent == body::Thorax || j.child == body::Thorax ||
      j.parent == body::UpperArmLeft || j.parent == body::UpperArmRight;
    if (upperJoint && !upper)
    {
      continue;
    }
    joints.push_back(&j);
    isb.push_back(&res.angles.addSignal(
      j.name, "JNTANG", "deg", { j.components[0], j.components[1], j.components[2] }, kNaN));
    inc.push_back(&res.angles.addSignal(j.name + "_included", "JNTANG", "deg", { "" }, kNaN));
  }
  res.angles.metadata["JointCoordinateSystems"] =
    "ISB (Wu et al. 2002, 2005), Cardan Z-X-Y; shoulder Euler Y-X-Y; segment frames from " +
    setName + " (imu/optical/MarkerAngles.h)";
  res.angles.metadata["IncludedAngle"] =
    "thesis eq. 3, atan2(|A x B|, A . B) between adjacent segment vectors";
  res.angles.metadata["TrackingSystemName"] = "optical markers";
  res.angles.metadata["MarkerSet"] = setName;
  const std::string hipName =
    o.hip == HipRegression::Davis ? "Davis et al. 1991" : "Harrington et al. 2007";
  if (pig)
  {
    res.notes.push_back("hip joint centres: " + hipName +
      "; knee and ankle: Plug-in-Gait chord from the wand markers" +
      (upper ? "; shoulder: Rab et al. 2002; elbow: hinge centre from ELB; wrist: WRA-WRB midpoint"
             : ""));
  }
  else
  {
    res.notes.push_back("hip joint centres: " + hipName +
      "; shoulder: Rab et al. 2002; knee, ankle, elbow, wrist: marker midpoints");
  }
  res.notes.insert(res.notes.end(), notes.begin(), notes.end());
  {
    std::string all;
    for (const auto& note : res.notes)
    {
      all += (all.empty() ? "" : "; ") + note;
    }
    res.angles.metadata["MarkerAnglesNotes"] = all;
  }

  for (std::size_t i = 0; i < n; ++i)
  {
    std::array<Eigen::Matrix3d, body::SegmentCount> R;
    R.fill(Eigen::Matrix3d::Constant(kNaN));
    std::map<std::string, Eigen::Vector3d> c;
    // pelvis and hips
    const Eigen::Vector3d la = P(asisName(0), i), ra = P(asisName(1), i), lp = P(psisName(0), i),
                          rp = P(psisName(1), i);
    const Eigen::Vector3d midA = 0.5 * (la + ra), midP = 0.5 * (lp + rp);
    R[body::Pelvis] = frame(Z, ra - la, X, midA - midP);
    {
      const double pw = (ra - la).norm();
      const double pd = std::abs((midA - midP).dot(R[body::Pelvis].col(0)));
      for (int k = 0; k < 2; ++k)
      {
        const double side = k == 0 ? -1.0 : 1.0;
        const Eigen::Vector3d local = o.hip == HipRegression::Davis
          ? davisHipCentre(ms.leg[k], pw, ms.markerRadius, side)
          : Eigen::Vector3d(-0.24 * pd - 0.0099, -0.30 * pw - 0.0109, side * (0.33 * pw + 0.0073));
        c[std::string("hip_") + kSide[k]] = midA + R[body::Pelvis] * local;
      }
      c["pelvis"] = 0.5 * (c["hip_left"] + c["hip_right"]);
    }
    if (pig)
    {
      if (upper)
      {
        const Eigen::Vector3d c7 = P("C7", i), t10 = P("T10", i), clav = P("CLAV", i),
                              strn = P("STRN", i);
        R[body::Thorax] = frame(
          Y, 0.5 * (clav + c7) - 0.5 * (strn + t10), X, 0.5 * (clav + strn) - 0.5 * (c7 + t10));
        c["neck"] = 0.5 * (c7 + clav);
        const Eigen::Vector3d lsho = P("LSHO", i), rsho = P("RSHO", i);
        const double sw = (rsho - lsho).norm();
        c["shoulder_left"] = lsho - 0.17 * sw * R[body::Thorax].col(1);
        c["shoulder_right"] = rsho - 0.17 * sw * R[body::Thorax].col(1);
      }
      for (int k = 0; k < 2; ++k)
      {
        const std::string s = std::string("_") + kSide[k];
        const std::string S = k ? "R" : "L";
        const double sign = k == 0 ? -1.0 : 1.0;
        const Eigen::Vector3d hip = c["hip" + s];
        const Eigen::Vector3d kne = P(S + "KNE", i), ank = P(S + "ANK", i);
        const Eigen::Vector3d knee =
          chordJointCentre(hip, P(S + "THI", i), kne, 0.5 * ms.knee[k] + ms.markerRadius);
        const Eigen::Vector3d ankle =
          chordJointCentre(knee, P(S + "TIB", i), ank, 0.5 * ms.ankle[k] + ms.markerRadius);
        c["knee" + s] = knee;
        c["ankle" + s] = ankle;
        c["toe" + s] = P(S + "TOE", i);
        const Segment thigh = k == 0 ? body::ThighLeft : body::ThighRight;
        const Segment shank = k == 0 ? body::ShankLeft : body::ShankRight;
        const Segment foot = k == 0 ? body::FootLeft : body::FootRight;
        R[thigh] = frame(Y, hip - knee, Z, sign * (kne - knee));
        R[shank] = frame(Y, knee - ankle, Z, sign * (ank - ankle));
        R[foot] = frame(X, P(S + "TOE", i) - P(S + "HEE", i), Z, R[shank].col(2));
        if (upper)
        {
          const Segment arm = k == 0 ? body::UpperArmLeft : body::UpperArmRight;
          const Segment fore = k == 0 ? body::ForearmLeft : body::ForearmRight;
          const Eigen::Vector3d shoulder = c["shoulder" + s];
          const Eigen::Vector3d elb = P(S + "ELB", i), wra = P(S + "WRA", i), wrb = P(S + "WRB", i);
          const Eigen::Vector3d wrist = 0.5 * (wra + wrb);
          // medial: towards the body's midline (-Z on the right side, +Z on the left)
          const Eigen::Vector3d elbow = hingeJointCentre(shoulder, wrist, elb,
            0.5 * ms.elbow[k] + ms.markerRadius, sign, -sign * R[body::Thorax].col(2));
          c["elbow" + s] = elbow;
          c["wrist" + s] = wrist;
          R[arm] = frame(Y, shoulder - elbow, Z, sign * (elb - elbow));
          R[fore] = frame(Y, elbow - wrist, Z, sign * (wra - wrb));
        }
      }
    }
    else
    {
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
        const Eigen::Vector3d knee =
          0.5 * (P("condyle_lateral" + s, i) + P("condyle_medial" + s, i));
        const Eigen::Vector3d ankle =
          0.5 * (P("malleolus_lateral" + s, i) + P("malleolus_medial" + s, i));
        const Eigen::Vector3d elbow =
          0.5 * (P("epicondyle_lateral" + s, i) + P("epicondyle_medial" + s, i));
        const Eigen::Vector3d wrist =
          0.5 * (P("styloid_ulnar" + s, i) + P("styloid_radial" + s, i));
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
        R[fore] = frame(
          Y, elbow - wrist, Z, sign * (P("styloid_radial" + s, i) - P("styloid_ulnar" + s, i)));
      }
    }
    for (const auto& kv : c)
    {
      if (kv.second.allFinite() && centre.count(kv.first))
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
