// SPDX-License-Identifier: BSD-3-Clause
// The optical stick figure in the IMU frame (imu/optical/Overlay.h).
#include "imu/optical/Overlay.h"

#include "imu/base/Error.h"
#include "imu/base/Text.h"
#include "imu/base/TimeSeries.h"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <map>

namespace imu
{
namespace optical
{

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::map<std::string, const Signal*> positions(const SignalTable& t)
{
  std::map<std::string, const Signal*> m;
  for (const Signal& s : t.signals)
  {
    if (s.type == "POS" && s.components() == 3)
    {
      m[s.point] = &s;
    }
  }
  return m;
}

bool at(const SignalTable& t, const Signal& s, double time, Eigen::Vector3d& out)
{
  if (t.time.empty() || !(time >= t.time.front()) || !(time <= t.time.back()))
  {
    return false;
  }
  double v[3];
  if (!interpolate(t.time, s.values, 3, time, v))
  {
    return false;
  }
  out = Eigen::Vector3d(v[0], v[1], v[2]);
  return out.allFinite();
}

/// The quarter or half turn taking the lab's up axis onto z.
Eigen::Matrix3d verticalTurn(LabVertical v)
{
  const double q = M_PI / 2.0;
  switch (v)
  {
    case LabVertical::X:
      return Eigen::AngleAxisd(-q, Eigen::Vector3d::UnitY()).toRotationMatrix();
    case LabVertical::Y:
      return Eigen::AngleAxisd(q, Eigen::Vector3d::UnitX()).toRotationMatrix();
    case LabVertical::MinusX:
      return Eigen::AngleAxisd(q, Eigen::Vector3d::UnitY()).toRotationMatrix();
    case LabVertical::MinusY:
      return Eigen::AngleAxisd(-q, Eigen::Vector3d::UnitX()).toRotationMatrix();
    case LabVertical::MinusZ:
      return Eigen::AngleAxisd(2.0 * q, Eigen::Vector3d::UnitX()).toRotationMatrix();
    default:
      return Eigen::Matrix3d::Identity();
  }
}

const char* verticalName(LabVertical v)
{
  switch (v)
  {
    case LabVertical::X:
      return "+X";
    case LabVertical::Y:
      return "+Y";
    case LabVertical::MinusX:
      return "-X";
    case LabVertical::MinusY:
      return "-Y";
    case LabVertical::MinusZ:
      return "-Z";
    default:
      return "+Z";
  }
}

/// The lab's up axis from the optical landmarks: the mean pelvis -> neck direction, else
/// the mean ankles -> pelvis direction.
LabVertical detectVertical(const SignalTable& t, const std::map<std::string, const Signal*>& p,
  std::vector<std::string>& notes)
{
  auto has = [&](const char* n) { return p.count(n) > 0; };
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::string how;
  for (std::size_t i = 0; i < t.rows(); ++i)
  {
    auto P = [&](const char* n)
    {
      const Signal* s = p.at(n);
      return Eigen::Vector3d(s->at(i, 0), s->at(i, 1), s->at(i, 2));
    };
    Eigen::Vector3d up = Eigen::Vector3d::Constant(kNaN);
    if (has("neck") && has("pelvis"))
    {
      up = P("neck") - P("pelvis");
      how = "pelvis -> neck";
    }
    else if (has("pelvis") && has("ankle_left") && has("ankle_right"))
    {
      up = P("pelvis") - 0.5 * (P("ankle_left") + P("ankle_right"));
      how = "ankles -> pelvis";
    }
    if (up.allFinite() && up.norm() > 1e-6)
    {
      sum += up.normalized();
    }
  }
  if (how.empty() || !(sum.norm() > 0.0))
  {
    throw Error("optical overlay: the lab's vertical cannot be found from the optical "
                "landmarks (needs pelvis and neck, or pelvis and both ankles): give LabVertical");
  }
  int axis = 0;
  sum.cwiseAbs().maxCoeff(&axis);
  const bool plus = sum[axis] > 0.0;
  const LabVertical v = axis == 0 ? (plus ? LabVertical::X : LabVertical::MinusX)
    : axis == 1                   ? (plus ? LabVertical::Y : LabVertical::MinusY)
                                  : (plus ? LabVertical::Z : LabVertical::MinusZ);
  const double tilt = std::acos(std::min(1.0, std::abs(sum[axis]) / sum.norm())) * 180.0 / M_PI;
  notes.push_back(std::string("lab vertical ") + verticalName(v) + " from the mean " + how +
    " direction (" + text::number(tilt) + " deg from the axis)");
  return v;
}
} // namespace

OverlayResult overlayOnImu(
  const SignalTable& optical, const SignalTable& imu, const OverlayOptions& o)
{
  OverlayResult res;
  const auto po = positions(optical), pi = positions(imu);
  std::vector<std::string> common;
  for (const auto& kv : po)
  {
    if (pi.count(kv.first))
    {
      common.push_back(kv.first);
    }
  }
  if (common.empty())
  {
    throw Error("optical overlay: the optical and IMU tables share no landmark "
                "(<landmark>_POS, e.g. pelvis, hip_left: IMU Marker Angles' Centres and "
                "IMU Skeleton's JointCentres)");
  }
  const bool perFrame = o.anchor == OverlayAnchor::PelvisPerFrame;
  if (perFrame && (!po.count("pelvis") || !pi.count("pelvis")))
  {
    throw Error("optical overlay: anchor PelvisPerFrame needs a pelvis_POS in both tables");
  }
  const LabVertical vertical =
    o.vertical == LabVertical::Auto ? detectVertical(optical, po, res.notes) : o.vertical;
  res.verticalUsed = verticalName(vertical);
  const Eigen::Matrix3d Rv = verticalTurn(vertical);

  // Pairs at the IMU samples inside the optical recording.
  struct Pair
  {
    Eigen::Vector3d a, b; // optical (turned upright; pelvis-relative when per frame), IMU
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < imu.rows(); ++i)
  {
    const double to = imu.time[i] + o.lagSeconds;
    Eigen::Vector3d pelO, pelI;
    if (perFrame)
    {
      const Signal* s = pi.at("pelvis");
      pelI = Eigen::Vector3d(s->at(i, 0), s->at(i, 1), s->at(i, 2));
      if (!at(optical, *po.at("pelvis"), to, pelO) || !pelI.allFinite())
      {
        continue;
      }
    }
    for (const auto& name : common)
    {
      if (perFrame && name == "pelvis")
      {
        continue;
      }
      Eigen::Vector3d a;
      if (!at(optical, *po.at(name), to, a))
      {
        continue;
      }
      const Signal* s = pi.at(name);
      Eigen::Vector3d b(s->at(i, 0), s->at(i, 1), s->at(i, 2));
      if (!b.allFinite())
      {
        continue;
      }
      if (perFrame)
      {
        pairs.push_back({ Rv * (a - pelO), b - pelI });
      }
      else
      {
        pairs.push_back({ Rv * a, b });
      }
    }
  }
  if (pairs.empty())
  {
    throw Error("optical overlay: no IMU sample falls inside the optical recording with both "
                "systems' landmarks seen (optical " +
      (optical.time.empty()
          ? std::string("empty")
          : text::number(optical.time.front()) + ".." + text::number(optical.time.back()) + " s") +
      ", IMU " +
      (imu.time.empty()
          ? std::string("empty")
          : text::number(imu.time.front()) + ".." + text::number(imu.time.back()) + " s") +
      ", lag " + text::number(o.lagSeconds) + " s): the two cannot be overlaid");
  }
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  if (!perFrame)
  {
    for (const auto& p : pairs)
    {
      ca += p.a;
      cb += p.b;
    }
    ca /= double(pairs.size());
    cb /= double(pairs.size());
  }
  // 2-D Procrustes about z: the angle maximising sum b . Rz a over the horizontal parts.
  double sc = 0.0, ss = 0.0;
  for (const auto& p : pairs)
  {
    const Eigen::Vector3d a = p.a - ca, b = p.b - cb;
    sc += a.x() * b.x() + a.y() * b.y();
    ss += a.x() * b.y() - a.y() * b.x();
  }
  const double theta = std::atan2(ss, sc);
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d R = Rz * Rv;
  res.headingDeg = theta * 180.0 / M_PI;
  res.shift = perFrame ? Eigen::Vector3d::Zero() : Eigen::Vector3d(cb - Rz * ca);
  double sq = 0.0;
  for (const auto& p : pairs)
  {
    sq += (Rz * (p.a - ca) + cb - p.b).squaredNorm();
  }
  res.pairs = pairs.size();
  res.rmsDistance = std::sqrt(sq / double(pairs.size()));

  // The optical samples on the IMU clock in the IMU frame.
  res.centres.time.reserve(optical.rows());
  for (double t : optical.time)
  {
    res.centres.time.push_back(t - o.lagSeconds);
  }
  res.centres.samplingFrequency = optical.samplingFrequency;
  for (const auto& kv : po)
  {
    Signal& out = res.centres.addSignal(kv.first, "POS", "m", { "x", "y", "z" }, kNaN);
    for (std::size_t i = 0; i < optical.rows(); ++i)
    {
      const Signal* s = kv.second;
      const Eigen::Vector3d a(s->at(i, 0), s->at(i, 1), s->at(i, 2));
      Eigen::Vector3d q;
      if (perFrame)
      {
        const Signal* so = po.at("pelvis");
        const Eigen::Vector3d pelO(so->at(i, 0), so->at(i, 1), so->at(i, 2));
        Eigen::Vector3d pelI;
        if (!at(imu, *pi.at("pelvis"), res.centres.time[i], pelI))
        {
          continue;
        }
        q = R * (a - pelO) + pelI;
      }
      else
      {
        q = R * a + res.shift;
      }
      if (q.allFinite())
      {
        for (int c = 0; c < 3; ++c)
        {
          out.at(i, c) = q[c];
        }
      }
    }
  }
  res.centres.metadata["OverlayHeadingDeg"] = text::number(res.headingDeg);
  res.centres.metadata["OverlayVertical"] = res.verticalUsed;
  res.centres.metadata["OverlayAnchor"] = perFrame ? "PelvisPerFrame" : "Constant";
  res.centres.metadata["OverlayLag"] = text::number(o.lagSeconds);
  res.centres.metadata["OverlayRMS"] = text::number(res.rmsDistance);
  res.centres.metadata["OverlayPairs"] = std::to_string(res.pairs);
  res.centres.metadata["TrackingSystemName"] = "optical markers (in the IMU frame)";
  res.notes.push_back("heading " + text::number(res.headingDeg) + " deg, RMS distance " +
    text::number(res.rmsDistance) + " m over " + std::to_string(res.pairs) + " landmark samples");
  std::string all;
  for (const auto& n : res.notes)
  {
    all += (all.empty() ? "" : "; ") + n;
  }
  res.centres.metadata["OverlayNotes"] = all;
  return res;
}

} // namespace optical
} // namespace imu
