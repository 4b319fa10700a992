// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/Constants.h"
#include "imu/body/Skeleton.h"
#include "SkeletonDetail.h"

#include "imu/body/BodyRotation.h"
#include "imu/base/FileIO.h"
#include "imu/base/JsonText.h"
#include "imu/base/EntryList.h"
#include "imu/base/Text.h"
#include "imu/body/KneeAxis.h"
#include "imu/base/TimeSeries.h"
#include "imu/base/TrackedPoints.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

namespace imu
{
namespace skeleton
{
using namespace imu::body;

using namespace imu::skeleton::detail;

namespace
{
const Eigen::Vector3d eX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d eY = Eigen::Vector3d::UnitY();
const Eigen::Vector3d eZ = Eigen::Vector3d::UnitZ();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

using imu::text::number;

/// A subject or mapping file (a few hundred bytes, 16 MB at most; imu/base/FileIO.h refuses
/// FIFOs, devices and directories before reading and bounds the size).
std::string readFile(const std::string& path)
{
  try
  {
    return imu::io::readRegularFile(path, 16u << 20);
  }
  catch (const imu::io::FileError& e)
  {
    throw SkeletonError(e.what());
  }
}

bool hasControlCharacter(const std::string& s)
{
  for (unsigned char c : s)
  {
    if (c < 0x20 || c == 0x7F)
    {
      return true;
    }
  }
  return false;
}

// Order of SegmentLengths fields for the subject file.
double* lengthField(SegmentLengths& L, std::size_t i)
{
  double* f[] = { &L.height, &L.ankleHeight, &L.pelvisWidth, &L.trunk, &L.shoulder, &L.upperArm,
    &L.forearm, &L.hand, &L.thigh, &L.shank, &L.foot, &L.head };
  return f[i];
}
}

std::string segmentName(Segment s)
{
  static const char* const names[SegmentCount] = { "pelvis", "thorax", "scapula_left",
    "scapula_right", "upper_arm_left", "upper_arm_right", "forearm_left", "forearm_right",
    "hand_left", "hand_right", "thigh_left", "thigh_right", "shank_left", "shank_right",
    "foot_left", "foot_right", "head" };
  if (s < 0 || s >= SegmentCount)
  {
    throw std::out_of_range("segmentName: no such segment");
  }
  return names[s];
}

bool parseSegment(const std::string& name, Segment& out)
{
  for (int s = 0; s < SegmentCount; ++s)
  {
    if (segmentName(static_cast<Segment>(s)) == name)
    {
      out = static_cast<Segment>(s);
      return true;
    }
  }
  const int h = homeSegment(name);
  if (h >= 0)
  {
    out = static_cast<Segment>(h);
    return true;
  }
  return false;
}

const std::vector<std::string>& subjectFileKeys()
{
  static const std::vector<std::string> keys = { "height", "ankle_height", "pelvis_width", "trunk",
    "shoulder", "upper_arm", "forearm", "hand", "thigh", "shank", "foot", "head" };
  return keys;
}

SegmentLengths resolveLengths(const SegmentLengths& o)
{
  SegmentLengths in = o;
  const auto& keys = subjectFileKeys();
  for (std::size_t i = 0; i < keys.size(); ++i)
  {
    const double v = *lengthField(in, i);
    if (!std::isfinite(v) || v < 0.0 || (i == 0 && v <= 0.0))
    {
      throw SkeletonError("segment length '" + keys[i] + "' must be " +
        (i == 0 ? "> 0" : ">= 0 (0 = from the body height)") + ", got " + number(v));
    }
  }
  SegmentLengths L = winterSegmentLengths(in.height);
  for (std::size_t i = 1; i < keys.size(); ++i)
  {
    if (*lengthField(in, i) > 0.0)
    {
      *lengthField(L, i) = *lengthField(in, i);
    }
  }
  return L;
}

SegmentLengths loadSubjectFile(const std::string& path, const SegmentLengths& base)
{
  const std::string text = readFile(path);
  imu::jsontext::Document doc;
  try
  {
    doc = imu::jsontext::parse(text);
  }
  catch (const imu::jsontext::ParseError& e)
  {
    throw SkeletonError(path + ":" + std::to_string(e.line()) + ":" + std::to_string(e.column()) +
      ": not valid JSON (" + e.message() + ")");
  }
  const nlohmann::json& j = doc.value;
  if (!j.is_object())
  {
    throw SkeletonError(path + ":1:1: the subject file must hold one JSON object");
  }
  SegmentLengths L = base;
  const auto& keys = subjectFileKeys();
  for (auto it = j.begin(); it != j.end(); ++it)
  {
    const auto at = doc.where("/" + imu::jsontext::pointerToken(it.key()));
    const std::string where =
      path + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": ";
    const auto k = std::find(keys.begin(), keys.end(), it.key());
    if (k == keys.end())
    {
      throw SkeletonError(where + "unknown member " + imu::text::quote(it.key()) +
        " (known: height, ankle_height, pelvis_width, trunk, shoulder, upper_arm, forearm, hand, "
        "thigh, shank, "
        "foot, head)");
    }
    if (!it.value().is_number())
    {
      throw SkeletonError(where + "'" + it.key() + "' must be a number (metres), got " +
        imu::jsontext::describe(it.value()));
    }
    const double v = it.value().get<double>();
    // Human measures: a body of 0.3 to 3 m, no segment longer than 1.5 m.
    const bool height = it.key() == "height";
    const double lo = height ? kMinBodyHeight : 0.0,
                 hi = height ? kMaxBodyHeight : kMaxSegmentLength;
    if (!std::isfinite(v) || (height ? v < lo : v <= lo) || v > hi)
    {
      throw SkeletonError(where + "'" + it.key() + "' must be " +
        (height ? "in [" + number(lo) + ", " : "in (0, ") + number(hi) + "] m, got " + number(v));
    }
    *lengthField(L, static_cast<std::size_t>(k - keys.begin())) = v;
  }
  return L;
}

Mapping defaultMapping(const std::vector<std::string>& points, bool includeHead)
{
  Mapping m;
  const auto& names = trackedPointNames(true);
  for (int s = 0; s < SegmentCount; ++s)
  {
    if (s == Head && !includeHead)
    {
      continue;
    }
    // An exact name wins over an alias (the qmt data has both "pelvis" and, as an alias, "hip").
    for (const auto& p : points)
    {
      if (p == names[s])
      {
        m[s] = p;
      }
    }
    if (m[s].empty())
    {
      for (const auto& p : points)
      {
        if (canonicalTrackedPoint(p) == names[s])
        {
          m[s] = p;
          break;
        }
      }
    }
  }
  for (Segment scap : { ScapulaLeft, ScapulaRight })
  {
    if (m[scap].empty())
    {
      m[scap] = m[Thorax];
    }
  }
  return m;
}

Mapping parseMapping(const std::string& text, const Mapping& base, const std::string& source)
{
  Mapping m = base;
  for (const auto& e : imu::text::parseEntries(text))
  {
    const std::string where =
      source + ":" + std::to_string(e.at.line) + ":" + std::to_string(e.at.column) + ": ";
    if (!e.assignment)
    {
      throw SkeletonError(where + "expected segment=point, got '" + e.text + "'");
    }
    Segment s;
    if (!parseSegment(e.key, s))
    {
      throw SkeletonError(where + "unknown segment '" + e.key +
        "' (pelvis, thorax, scapula_left, upper_arm_left, forearm_left, hand_left, thigh_left, "
        "shank_left, foot_left, the _right ones, head, or their tracked-point names)");
    }
    if (e.value.find_first_of(" \t=") != std::string::npos || hasControlCharacter(e.value))
    {
      throw SkeletonError(where + "bad point name " + imu::text::quote(e.value));
    }
    m[s] = e.value;
  }
  return m;
}

Mapping loadMappingFile(const std::string& path, const Mapping& base)
{
  return parseMapping(readFile(path), base, path);
}

std::pair<Landmark, Landmark> segmentEnds(Segment s)
{
  switch (s)
  {
    case Pelvis:
      return { LmHipLeft, LmHipRight };
    case Thorax:
      return { LmPelvis, LmNeck };
    case ScapulaLeft:
      return { LmNeck, LmShoulderLeft };
    case ScapulaRight:
      return { LmNeck, LmShoulderRight };
    case UpperArmLeft:
      return { LmShoulderLeft, LmElbowLeft };
    case UpperArmRight:
      return { LmShoulderRight, LmElbowRight };
    case ForearmLeft:
      return { LmElbowLeft, LmWristLeft };
    case ForearmRight:
      return { LmElbowRight, LmWristRight };
    case HandLeft:
      return { LmWristLeft, LmFingerLeft };
    case HandRight:
      return { LmWristRight, LmFingerRight };
    case ThighLeft:
      return { LmHipLeft, LmKneeLeft };
    case ThighRight:
      return { LmHipRight, LmKneeRight };
    case ShankLeft:
      return { LmKneeLeft, LmAnkleLeft };
    case ShankRight:
      return { LmKneeRight, LmAnkleRight };
    case FootLeft:
      return { LmAnkleLeft, LmToeLeft };
    case FootRight:
      return { LmAnkleRight, LmToeRight };
    case Head:
      return { LmNeck, LmHeadTop };
    default:
      throw std::out_of_range("segmentEnds: no such segment");
  }
}

Segment landmarkSegment(Landmark l)
{
  if (l == LmPelvis || l == LmHipLeft || l == LmHipRight)
  {
    return Pelvis;
  }
  for (int s = 1; s < SegmentCount; ++s)
  {
    if (segmentEnds(static_cast<Segment>(s)).second == l)
    {
      return static_cast<Segment>(s);
    }
  }
  throw std::out_of_range("landmarkSegment: no such landmark");
}

Figure assemble(const SegmentLengths& L, const std::array<Eigen::Matrix3d, SegmentCount>& R,
  const std::array<bool, SegmentCount>& valid, Root root)
{
  Figure f;
  f.R = R;
  f.segmentValid = valid;
  auto& p = f.landmark;
  auto& ok = f.landmarkValid;
  for (auto& v : p)
  {
    v = Eigen::Vector3d::Constant(kNaN);
  }
  ok.fill(false);
  // Each step: the distal landmark = proximal landmark + length x segment axis,
  // valid when the proximal one is and the segment has an orientation.
  auto link = [&](Landmark from, Landmark to, Segment s, const Eigen::Vector3d& v)
  {
    if (ok[from] && valid[s])
    {
      p[to] = p[from] + R[s] * v;
      ok[to] = true;
    }
  };
  p[LmPelvis] = Eigen::Vector3d(0.0, 0.0, L.ankleHeight + L.shank + L.thigh);
  ok[LmPelvis] = true;
  link(LmPelvis, LmNeck, Thorax, L.trunk * eY);
  link(LmNeck, LmHeadTop, Head, L.head * eY);
  for (int k = 0; k < 2; ++k)
  {
    const double side = k == 0 ? -1.0 : 1.0;
    const Segment o = static_cast<Segment>(k); // left/right offset within each pair
    link(LmNeck, static_cast<Landmark>(LmShoulderLeft + k), static_cast<Segment>(ScapulaLeft + o),
      side * L.shoulder * eZ);
    link(static_cast<Landmark>(LmShoulderLeft + k), static_cast<Landmark>(LmElbowLeft + k),
      static_cast<Segment>(UpperArmLeft + o), -L.upperArm * eY);
    link(static_cast<Landmark>(LmElbowLeft + k), static_cast<Landmark>(LmWristLeft + k),
      static_cast<Segment>(ForearmLeft + o), -L.forearm * eY);
    link(static_cast<Landmark>(LmWristLeft + k), static_cast<Landmark>(LmFingerLeft + k),
      static_cast<Segment>(HandLeft + o), -L.hand * eY);
    link(LmPelvis, static_cast<Landmark>(LmHipLeft + k), Pelvis, side * 0.5 * L.pelvisWidth * eZ);
    link(static_cast<Landmark>(LmHipLeft + k), static_cast<Landmark>(LmKneeLeft + k),
      static_cast<Segment>(ThighLeft + o), -L.thigh * eY);
    link(static_cast<Landmark>(LmKneeLeft + k), static_cast<Landmark>(LmAnkleLeft + k),
      static_cast<Segment>(ShankLeft + o), -L.shank * eY);
    link(static_cast<Landmark>(LmAnkleLeft + k), static_cast<Landmark>(LmToeLeft + k),
      static_cast<Segment>(FootLeft + o), L.foot * eX);
  }
  if (root == Root::LowestPointOnGround)
  {
    double zmin = std::numeric_limits<double>::infinity();
    for (int l = 0; l < LandmarkCount; ++l)
    {
      if (ok[l])
      {
        zmin = std::min(zmin, p[l].z());
      }
    }
    for (int l = 0; l < LandmarkCount; ++l)
    {
      if (ok[l])
      {
        p[l].z() -= zmin;
      }
    }
  }
  return f;
}

double includedAngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> includedAngleVectors(
  const JointDefinition& j, const Eigen::Matrix3d& parent, const Eigen::Matrix3d& child)
{
  const Eigen::Vector3d down = -eY;
  if (j.name == "trunk" || j.name == "neck")
  {
    return { parent * eY, child * eY };
  }
  if (j.child == FootLeft || j.child == FootRight)
  {
    return { parent * down, child * eX };
  }
  return { parent * down, child * down };
}

Eigen::Matrix3d fromCardanXZY(const Eigen::Vector3d& abc)
{
  return rotX(abc[0]) * rotZ(abc[1]) * rotY(abc[2]);
}

Eigen::Vector3d toCardanXZY(const Eigen::Matrix3d& R)
{
  // R = rotX(a) rotZ(b) rotY(c): R01 = -sin b, R21 / R11 = tan a, R02 / R00 = tan c.
  const double b = std::asin(std::max(-1.0, std::min(1.0, -R(0, 1))));
  return { std::atan2(R(2, 1), R(1, 1)), b, std::atan2(R(0, 2), R(0, 0)) };
}

Eigen::Vector3d shoulderXZYDeg(
  int side, const Eigen::Matrix3d& thorax, const Eigen::Matrix3d& humerus)
{
  const Eigen::Vector3d raw = toCardanXZY(thorax.transpose() * humerus) / kDeg;
  const double s = side < 0 ? -1.0 : 1.0;
  return { -s * raw[0], raw[1], s * raw[2] };
}

std::array<std::string, 3> jointComponents(const JointDefinition& j, ShoulderSequence s)
{
  if (s == ShoulderSequence::XZY && j.sequence == JointSequence::EulerYXY)
  {
    return { "abduction", "flexion", "axial_rotation" };
  }
  return j.components;
}

Skeleton::Skeleton(
  const Options& options, const SignalTable& table, const ProgressFunction& progress)
  : Opt(options)
{
  Opt.lengths = resolveLengths(options.lengths);
  const std::string timeProblem = checkTimeColumn(table.time);
  if (!timeProblem.empty())
  {
    throw SkeletonError("column 'time': " + timeProblem);
  }
  Time = table.time;
  const std::size_t rows = Time.size();
  if (rows == 0)
  {
    throw SkeletonError("the input table has no rows");
  }
  // Uniform sampling (checked once) makes a time request an index computation.
  if (rows >= 2)
  {
    T0 = Time.front();
    Dt = (Time.back() - Time.front()) / static_cast<double>(rows - 1);
    Uniform = Dt > 0.0;
    for (std::size_t i = 0; i < rows && Uniform; ++i)
    {
      Uniform = std::abs(Time[i] - (T0 + Dt * static_cast<double>(i))) <= 1e-6 * Dt;
    }
  }

  // Without any orientation the figure cannot be built: one error that says
  // what is missing, not a warning per segment.
  if (std::none_of(table.signals.begin(), table.signals.end(),
        [](const Signal& sig) { return sig.type == "ORNT" && sig.components() == 4; }))
  {
    throw SkeletonError(
      "the input has no <point>_ORNT arrays (sensor orientations): put IMU Orientation "
      "Fusion between the recording and IMU Skeleton, or read a recording that has them");
  }

  // Which signal serves which segment.
  std::array<const Signal*, SegmentCount> ornt{};
  for (int s = 0; s < SegmentCount; ++s)
  {
    const std::string& point = Opt.mapping[s];
    if (s == Head && !Opt.includeHead)
    {
      continue;
    }
    if (point.empty())
    {
      Warnings.push_back("segment '" + segmentName(static_cast<Segment>(s)) +
        "' has no mapped sensor: its chain stops there");
      continue;
    }
    const Signal* sig = table.find(point + "_ORNT");
    if (!sig || sig->components() != 4 || sig->size() != rows * 4)
    {
      throw SkeletonError("segment '" + segmentName(static_cast<Segment>(s)) + "' is mapped to '" +
        point + "', but the input has no 4-component '" + point + "_ORNT' array");
    }
    ornt[s] = sig;
    Have[s] = true;
  }

  // Reference window rows (detected: the first still second of the trial).
  std::size_t r0 = rows, r1 = 0;
  const bool detect = !std::isfinite(Opt.referenceStart) || !std::isfinite(Opt.referenceEnd);
  if (!(Opt.stillRate > 0.0))
  {
    throw SkeletonError(
      "the still-pose rate threshold must be > 0 rad/s, got " + number(Opt.stillRate));
  }
  if (detect && Opt.mounting != Mounting::Thesis)
  {
    if (!detectStillWindow(table, r0, r1) && Opt.mounting == Mounting::Functional)
    {
      // The default path on a recording without a still start: say so, use the thesis's.
      Warnings.push_back("no still pose found to calibrate on (no stretch of at least 1 s in "
                         "which every mapped sensor turns slower than " +
        number(Opt.stillRate) +
        " rad/s): the thesis's nominal mounting is used instead; give the ReferenceWindow "
        "(the seconds in which the subject stands in the anatomical pose) to calibrate");
      Opt.mounting = Mounting::Thesis;
    }
    else if (r0 >= r1)
    {
      throw SkeletonError("no still pose found to calibrate on: no stretch of at least 1 s in "
                          "which every mapped sensor turns slower than " +
        number(Opt.stillRate) +
        " rad/s; give the ReferenceWindow (the seconds in which the subject stands in the "
        "anatomical pose)");
    }
    if (Opt.mounting != Mounting::Thesis)
    {
      RefStart = Time[r0];
      RefEnd = Time[r1 - 1];
      Opt.referenceStart = RefStart;
      Opt.referenceEnd = RefEnd;
      Notes.push_back("reference window detected: the subject stands still from " +
        number(RefStart) + " to " + number(RefEnd) + " s");
    }
  }
  else if (Opt.mounting != Mounting::Thesis)
  {
    if (!(Opt.referenceEnd >= Opt.referenceStart))
    {
      throw SkeletonError("ReferenceWindow: the end (" + number(Opt.referenceEnd) +
        " s) is before the start (" + number(Opt.referenceStart) + " s)");
    }
    for (std::size_t i = 0; i < rows; ++i)
    {
      if (Time[i] >= Opt.referenceStart && Time[i] <= Opt.referenceEnd)
      {
        r0 = std::min(r0, i);
        r1 = i + 1;
      }
    }
    if (r0 >= r1)
    {
      throw SkeletonError("ReferenceWindow [" + number(Opt.referenceStart) + ", " +
        number(Opt.referenceEnd) + "] s holds no sample (the trial runs from " +
        number(Time.front()) + " to " + number(Time.back()) + " s)");
    }
    RefStart = Opt.referenceStart;
    RefEnd = Opt.referenceEnd;
  }

  // Per mapped segment: reference orientation (window mean) and mounting.
  struct Ref
  {
    Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d nominal = Eigen::Matrix3d::Identity();
    Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  };
  std::array<Ref, SegmentCount> ref;
  const Eigen::Matrix3d B0 = bodyFrame(0.0);
  for (int s = 0; s < SegmentCount; ++s)
  {
    if (!Have[s])
    {
      continue;
    }
    const int home = homeSegment(Opt.mapping[s]);
    ref[s].nominal = sensorMounting(static_cast<Segment>(home >= 0 ? home : s));
    if (Opt.mounting != Mounting::Thesis)
    {
      // the pose-aligned frame the modes work in (REFERENCE POSE in the header)
      ref[s].nominal = poseRotation(Opt.referencePose, s) * ref[s].nominal;
    }
    SegmentCalibration c;
    c.segment = static_cast<Segment>(s);
    c.point = Opt.mapping[s];
    if (Opt.mounting != Mounting::Thesis)
    {
      // Chordal mean of the sign-aligned quaternions over the window.
      const Signal& q = *ornt[s];
      Eigen::Vector4d sum = Eigen::Vector4d::Zero();
      Eigen::Vector4d first = Eigen::Vector4d::Zero();
      std::size_t n = 0;
      for (std::size_t i = r0; i < r1; ++i)
      {
        Eigen::Vector4d v(q.at(i, 0), q.at(i, 1), q.at(i, 2), q.at(i, 3));
        if (!v.allFinite() || v.norm() < 1e-9)
        {
          continue;
        }
        v.normalize();
        if (n == 0)
        {
          first = v;
        }
        sum += v.dot(first) < 0.0 ? -v : v;
        ++n;
      }
      if (n == 0)
      {
        throw SkeletonError(
          "sensor '" + c.point + "' has no valid orientation in the ReferenceWindow");
      }
      sum.normalize();
      const Eigen::Quaterniond mean(sum[0], sum[1], sum[2], sum[3]);
      ref[s].R0 = mean.toRotationMatrix();
      double worst = 0.0;
      for (std::size_t i = r0; i < r1; ++i)
      {
        Eigen::Quaterniond qi(q.at(i, 0), q.at(i, 1), q.at(i, 2), q.at(i, 3));
        if (std::isfinite(qi.w()) && qi.norm() > 1e-9)
        {
          worst = std::max(worst, rotationAngle(mean, qi.normalized()) / kDeg);
        }
      }
      // What the sensor itself did: its gyroscope integrated over the window (the largest
      // rotation from the window's start; an uncalibrated bias of 0.5 deg/s adds 1.5 deg in
      // 3 s). A fused orientation can turn in a still window when its filter corrects a
      // drift (e.g. after a fast motion just after it); that is not the subject moving.
      double peak = 0.0, gyroTurn = -1.0;
      if (const Signal* g = vector3(table, c.point + "_GYRO"))
      {
        Eigen::Quaterniond turn = Eigen::Quaterniond::Identity();
        gyroTurn = 0.0;
        for (std::size_t i = r0; i < r1; ++i)
        {
          const Eigen::Vector3d w = row3(*g, i);
          if (!w.allFinite())
          {
            continue;
          }
          peak = std::max(peak, w.norm());
          const double dt = i + 1 < r1 ? Time[i + 1] - Time[i] : 0.0;
          if (w.norm() * dt > 0.0)
          {
            turn = (turn * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized())))
                     .normalized();
          }
          gyroTurn = std::max(gyroTurn, rotationAngle(Eigen::Quaterniond::Identity(), turn) / kDeg);
        }
      }
      c.referenceMotionDeg = worst;
      if (gyroTurn >= 0.0 && worst > Opt.referenceToleranceDeg &&
        gyroTurn <= Opt.referenceToleranceDeg)
      {
        const std::string drift = "sensor '" + c.point + "': its orientation turns by " +
          number(worst) + " deg during the ReferenceWindow [" + number(Opt.referenceStart) + ", " +
          number(Opt.referenceEnd) + "] s while its gyroscope turns by " + number(gyroTurn) +
          " deg: the fusion drifts there, the window's mean orientation is used";
        // A sensor carrying several segments (the sternum: thorax and both scapulae) is said once.
        if (std::find(Warnings.begin(), Warnings.end(), drift) == Warnings.end())
        {
          Warnings.push_back(drift);
        }
        worst = gyroTurn;
      }
      if (worst > Opt.referenceToleranceDeg && Opt.mounting == Mounting::Functional)
      {
        // The calibration would take a moving sensor's mean as its pose: refused.
        throw SkeletonError("sensor '" + c.point + "' (segment " + segmentName(c.segment) +
          ") moved during the reference window [" + number(Opt.referenceStart) + ", " +
          number(Opt.referenceEnd) + "] s: it rotates by " + number(worst) + " deg" +
          (peak > 0.0 ? " at up to " + number(peak / kDeg) + " deg/s" : std::string()) +
          " (tolerance " + number(Opt.referenceToleranceDeg) +
          " deg); give a ReferenceWindow in which the subject stands still");
      }
      if (worst > Opt.referenceToleranceDeg)
      {
        Warnings.push_back("sensor '" + c.point + "' (segment " + segmentName(c.segment) +
          ") rotates by " + number(worst) + " deg during the ReferenceWindow [" +
          number(Opt.referenceStart) + ", " + number(Opt.referenceEnd) +
          "] s: the subject is not still (tolerance " + number(Opt.referenceToleranceDeg) +
          " deg)");
      }
      // Gravity direction in sensor axes.
      ref[s].up = ref[s].R0.transpose() * eZ;
      if (Opt.mounting == Mounting::NPosePerSensorHeading || Opt.mounting == Mounting::Functional)
      {
        const Signal* acc = table.find(c.point + "_ACCEL");
        if (acc && acc->components() == 3 && acc->size() == rows * 3)
        {
          Eigen::Vector3d f = Eigen::Vector3d::Zero();
          for (std::size_t i = r0; i < r1; ++i)
          {
            const Eigen::Vector3d a(acc->at(i, 0), acc->at(i, 1), acc->at(i, 2));
            if (a.allFinite())
            {
              f += a;
            }
          }
          if (f.norm() > 1e-6)
          {
            ref[s].up = f.normalized();
            if (Opt.mounting == Mounting::Functional)
            {
              // Vertical from gravity in the pose: the fused mean turned by the smallest
              // rotation that puts the measured up on the earth's z (a fusion filter's
              // inclination at rest is smoothed with the motion around it).
              ref[s].R0 = ref[s].R0 * swing(ref[s].up, ref[s].R0.transpose() * eZ);
            }
          }
        }
      }
    }
    Calibration.push_back(c);
  }

  // Mounting per the mode.
  if (Opt.mounting == Mounting::NPose)
  {
    HeadingDeg = Opt.referenceHeadingDeg;
    if (!std::isfinite(HeadingDeg))
    {
      double sx = 0.0, sy = 0.0;
      for (int s = 0; s < SegmentCount; ++s)
      {
        if (Have[s])
        {
          const double h = headingOf(ref[s].R0 * (B0 * ref[s].nominal).transpose());
          sx += std::cos(h);
          sy += std::sin(h);
        }
      }
      // headingOf is counter-clockwise about up; the facing is clockwise from North.
      HeadingDeg = -std::atan2(sy, sx) / kDeg;
    }
  }
  else if (Opt.mounting == Mounting::NPosePerSensorHeading)
  {
    HeadingDeg = std::isfinite(Opt.referenceHeadingDeg) ? Opt.referenceHeadingDeg : 0.0;
  }
  const Eigen::Matrix3d B = bodyFrame(std::isfinite(HeadingDeg) ? HeadingDeg : 0.0);
  for (auto& c : Calibration)
  {
    const Ref& r = ref[c.segment];
    switch (Opt.mounting)
    {
      case Mounting::Thesis:
        c.sensorToSegment = r.nominal;
        c.frameCorrection.setIdentity();
        break;
      case Mounting::NPose:
        c.sensorToSegment = B.transpose() * r.R0;
        c.frameCorrection.setIdentity();
        break;
      case Mounting::NPosePerSensorHeading:
        c.sensorToSegment = inclinationMounting(r.nominal, r.up);
        c.frameCorrection = B * c.sensorToSegment * r.R0.transpose();
        break;
      case Mounting::Functional:
        break; // below
    }
  }
  if (Opt.mounting == Mounting::Functional)
  {
    std::array<Eigen::Matrix3d, SegmentCount> R0, nominal;
    std::array<Eigen::Vector3d, SegmentCount> up;
    for (int s = 0; s < SegmentCount; ++s)
    {
      R0[s] = ref[s].R0;
      nominal[s] = ref[s].nominal;
      up[s] = ref[s].up;
    }
    calibrateFunctional(table, ornt, R0, up, nominal, r0, r1);
  }
  else if (Opt.mounting == Mounting::Thesis)
  {
    checkNominalMounting(table, ornt);
  }

  if (Opt.mounting != Mounting::Thesis && Opt.referencePose != ReferencePose::NPose)
  {
    // back from the pose-aligned frame: A = P^T (P A), G unchanged (REFERENCE POSE)
    for (auto& c : Calibration)
    {
      c.sensorToSegment =
        poseRotation(Opt.referencePose, c.segment).transpose() * c.sensorToSegment;
    }
  }
  if (Opt.functionalKneeAxis && Opt.mounting != Mounting::Functional)
  {
    std::array<Eigen::Matrix3d, SegmentCount> R0;
    for (int s = 0; s < SegmentCount; ++s)
    {
      R0[s] = ref[s].R0;
    }
    calibrateKneeAxes(table, ornt, R0, B, r0, r1);
  }

  // The segments' orientations are made row by row when asked for (rowQuaternion):
  // what they need is kept here, the sensor orientations lent or copied.
  std::size_t done = 0;
  for (const auto& cal : Calibration)
  {
    const Signal& q = *ornt[cal.segment];
    if (q.borrowed)
    {
      Ornt[cal.segment] = q.borrowed;
    }
    else
    {
      OwnedOrnt.push_back(q.values);
      Ornt[cal.segment] = OwnedOrnt.back().data();
    }
    FrameCorrection[cal.segment] = cal.frameCorrection;
    SensorToSegmentT[cal.segment] = cal.sensorToSegment.transpose();
    ++done;
    if (progress)
    {
      progress(static_cast<double>(done) / static_cast<double>(Calibration.size()));
    }
  }
  if (Opt.mounting == Mounting::Functional && Opt.jointHeadingCorrection)
  {
    correctJointHeadings();
  }
}

bool Skeleton::rowQuaternion(std::size_t row, int s, Eigen::Quaterniond& q) const
{
  const double* v = Ornt[s];
  if (!v || row >= Time.size())
  {
    return false;
  }
  v += 4 * row;
  Eigen::Quaterniond qi(v[0], v[1], v[2], v[3]);
  const double n = qi.norm();
  if (!std::isfinite(n) || n < 1e-9)
  {
    return false;
  }
  qi.coeffs() /= n;
  // The segment's orientation: G_s R(q) A_s^T. Its sign is left as the conversion gives it
  // (every user turns it into a rotation, or slerps, which takes the short way).
  q = Eigen::Quaterniond(FrameCorrection[s] * qi.toRotationMatrix() * SensorToSegmentT[s]);
  q.normalize();
  if (!HeadingTurn[s].empty())
  {
    q = Eigen::Quaterniond(Eigen::AngleAxisd(HeadingTurn[s][row], Eigen::Vector3d::UnitZ())) * q;
  }
  return true;
}

Figure Skeleton::figureAtRow(std::size_t row) const
{
  row = std::min(row, Time.size() - 1);
  std::array<Eigen::Matrix3d, SegmentCount> R;
  std::array<bool, SegmentCount> ok{};
  for (int s = 0; s < SegmentCount; ++s)
  {
    Eigen::Quaterniond q;
    ok[s] = Have[s] && rowQuaternion(row, s, q);
    R[s] = ok[s] ? q.toRotationMatrix() : Eigen::Matrix3d::Constant(kNaN);
  }
  return assemble(Opt.lengths, R, ok, Opt.root);
}

Figure Skeleton::figureAt(double t) const
{
  const std::size_t n = Time.size();
  Bracket b;
  if (n < 2 || !(t > Time.front()))
  {
    b.i0 = b.i1 = 0;
  }
  else if (t >= Time.back())
  {
    b.i0 = b.i1 = n - 1;
  }
  else if (Uniform)
  {
    const double x = (t - T0) / Dt;
    b.i0 = std::min(static_cast<std::size_t>(x), n - 2);
    b.i1 = b.i0 + 1;
    b.weight = std::max(0.0, std::min(1.0, x - static_cast<double>(b.i0)));
  }
  else
  {
    b = bracket(Time, t);
  }
  if (b.weight <= 0.0)
  {
    return figureAtRow(b.i0);
  }
  if (b.weight >= 1.0)
  {
    return figureAtRow(b.i1);
  }
  std::array<Eigen::Matrix3d, SegmentCount> R;
  std::array<bool, SegmentCount> ok{};
  for (int s = 0; s < SegmentCount; ++s)
  {
    Eigen::Quaterniond q0, q1;
    ok[s] = Have[s] && rowQuaternion(b.i0, s, q0) && rowQuaternion(b.i1, s, q1);
    R[s] = ok[s] ? q0.slerp(b.weight, q1).toRotationMatrix() : Eigen::Matrix3d::Constant(kNaN);
  }
  return assemble(Opt.lengths, R, ok, Opt.root);
}

SignalTable Skeleton::jointCentres() const
{
  SignalTable t;
  t.time = Time;
  if (Time.size() > 1 && Uniform && Dt > 0.0)
  {
    t.samplingFrequency = 1.0 / Dt;
  }
  std::array<Signal*, LandmarkCount> out{};
  for (int l = 0; l < LandmarkCount; ++l)
  {
    out[l] = &t.addSignal(body::landmarkName(static_cast<body::Landmark>(l)), "POS", "m",
      { "x", "y", "z" }, std::numeric_limits<double>::quiet_NaN());
  }
  // The segments' orientations (segment to earth), for a writer that needs the
  // figure's rotations as well as its points (BVH).
  std::array<Signal*, SegmentCount> ornt{};
  for (int s = 0; s < SegmentCount; ++s)
  {
    if (Have[s])
    {
      ornt[s] = &t.addSignal(segmentName(static_cast<Segment>(s)), "ORNT", "n/a",
        { "w", "x", "y", "z" }, std::numeric_limits<double>::quiet_NaN());
    }
  }
  for (std::size_t i = 0; i < Time.size(); ++i)
  {
    const Figure f = figureAtRow(i);
    for (int l = 0; l < LandmarkCount; ++l)
    {
      if (f.landmarkValid[l])
      {
        for (int c = 0; c < 3; ++c)
        {
          out[l]->at(i, c) = f.landmark[l][c];
        }
      }
    }
    for (int s = 0; s < SegmentCount; ++s)
    {
      if (ornt[s] && f.segmentValid[s])
      {
        Eigen::Quaterniond q(f.R[s]);
        if (q.w() < 0)
        {
          q.coeffs() = -q.coeffs();
        }
        ornt[s]->at(i, 0) = q.w();
        ornt[s]->at(i, 1) = q.x();
        ornt[s]->at(i, 2) = q.y();
        ornt[s]->at(i, 3) = q.z();
      }
    }
  }
  return t;
}

SignalTable Skeleton::jointAngles() const
{
  SignalTable out;
  out.time = Time;
  out.samplingFrequency = Uniform ? 1.0 / Dt : kNaN;
  const auto& joints = jointDefinitions(Opt.includeHead);
  std::vector<std::size_t> isb, inc;
  for (const auto& j : joints)
  {
    const auto comps = jointComponents(j, Opt.shoulder);
    out.addSignal(j.name, "JNTANG", "deg", { comps[0], comps[1], comps[2] }, kNaN);
    isb.push_back(out.signals.size() - 1);
    out.addSignal(j.name + "_included", "JNTANG", "deg", { "" }, kNaN);
    inc.push_back(out.signals.size() - 1);
  }
  std::array<Eigen::Matrix3d, SegmentCount> R;
  std::array<bool, SegmentCount> ok{};
  for (std::size_t i = 0; i < Time.size(); ++i)
  {
    // Each segment's rotation once per row (a joint shares its segments with others).
    for (int s = 0; s < SegmentCount; ++s)
    {
      Eigen::Quaterniond q;
      ok[s] = Have[s] && rowQuaternion(i, s, q);
      if (ok[s])
      {
        R[s] = q.toRotationMatrix();
      }
    }
    for (std::size_t k = 0; k < joints.size(); ++k)
    {
      const auto& j = joints[k];
      if (!ok[j.parent] || !ok[j.child])
      {
        continue;
      }
      const Eigen::Matrix3d& P = R[j.parent];
      const Eigen::Matrix3d& C = R[j.child];
      const Eigen::Vector3d a =
        (Opt.shoulder == ShoulderSequence::XZY && j.sequence == JointSequence::EulerYXY)
        ? shoulderXZYDeg(segmentSide(j.child), P, C)
        : jointAnglesDeg(j, P, C);
      for (int c = 0; c < 3; ++c)
      {
        out.signals[isb[k]].at(i, c) = a[c];
      }
      const auto v = includedAngleVectors(j, P, C);
      out.signals[inc[k]].at(i, 0) = includedAngleDeg(v.first, v.second);
    }
  }
  out.metadata["JointCoordinateSystems"] = Opt.shoulder == ShoulderSequence::XZY
    ? "ISB (Wu et al. 2002, 2005), Cardan Z-X-Y; shoulder X-Z-Y"
    : "ISB (Wu et al. 2002, 2005), Cardan Z-X-Y; shoulder Euler Y-X-Y";
  out.metadata["IncludedAngle"] =
    "thesis eq. 3, atan2(|A x B|, A . B) between adjacent segment vectors";
  return out;
}

} // namespace skeleton
} // namespace imu
