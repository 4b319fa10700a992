// SPDX-License-Identifier: BSD-3-Clause
// BVH writer (imu/body/BVH.h). Written by hand: no Debian library writes BVH.
#include "imu/body/BVH.h"

#include "imu/base/Error.h"
#include "imu/base/FileIO.h"
#include "imu/base/Text.h"
#include "imu/body/BodyModel.h"
#include "imu/body/Skeleton.h"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

namespace imu
{
namespace bvh
{

namespace
{
using namespace imu::body;

[[noreturn]] void fail(const std::string& path, const std::string& msg)
{
  throw imu::Error(path + ": " + msg, path, 0, 0, msg);
}

/// The BVH parent of a segment (-1: the root): the body model's orientation parent, except
/// that an upper arm hangs from its scapula (where its shoulder joint is), not the thorax.
int parentOf(Segment s)
{
  if (s == Pelvis)
  {
    return -1;
  }
  if (s == UpperArmLeft || s == UpperArmRight)
  {
    return s == UpperArmLeft ? ScapulaLeft : ScapulaRight;
  }
  return orientationParent(s);
}

/// Where the joint of a segment sits (its origin).
Landmark originOf(Segment s)
{
  return s == Pelvis ? LmPelvis : skeleton::segmentEnds(s).first;
}

/// ENU earth -> BVH world (x East, y up, z South).
Eigen::Matrix3d earthToBVH()
{
  Eigen::Matrix3d C;
  C << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return C;
}

/// ISB segment frame -> BVH rest frame (X anterior -> +z, Y -> +y, Z right -> -x).
Eigen::Matrix3d segmentToRest()
{
  Eigen::Matrix3d M;
  M << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  return M;
}

/// R = Rz(z) Rx(x) Ry(y): (z, x, y) in degrees.
Eigen::Vector3d zxyDeg(const Eigen::Matrix3d& R)
{
  const double x = std::asin(std::max(-1.0, std::min(1.0, R(2, 1))));
  const double z = std::atan2(-R(0, 1), R(1, 1));
  const double y = std::atan2(-R(2, 0), R(2, 2));
  const double d = 180.0 / M_PI;
  return { z * d, x * d, y * d };
}

std::string num(double v)
{
  if (std::abs(v) < 1e-12)
  {
    v = 0.0; // no "-0"
  }
  return text::shortest(v);
}
} // namespace

WriteReport write(const std::string& path, const SignalTable& t, const WriteOptions& options)
{
  if (!(options.unitsPerMetre > 0.0) || !std::isfinite(options.unitsPerMetre))
  {
    fail(path, "the BVH unit (units per metre) must be positive");
  }
  const std::size_t rows = t.rows();
  if (rows == 0)
  {
    fail(path, "no rows to write");
  }
  double dt = 0.0;
  if (rows > 1)
  {
    dt = (t.time.back() - t.time.front()) / double(rows - 1);
    for (std::size_t i = 1; i < rows; ++i)
    {
      const double d = t.time[i] - t.time[i - 1];
      if (!(std::abs(d - dt) <= 1e-6 * std::max(1.0, dt) + 1e-9))
      {
        fail(path,
          "BVH needs uniformly sampled frames: the time steps " + text::shortest(d) + " s at row " +
            std::to_string(i) + " and " + text::shortest(dt) + " s on average differ");
      }
    }
  }
  else if (t.samplingFrequency > 0.0)
  {
    dt = 1.0 / t.samplingFrequency;
  }
  if (!(dt > 0.0))
  {
    dt = 1.0 / 60.0;
  }
  // The segments written: an ORNT column, the origin's POS, and the parent written.
  std::array<const Signal*, SegmentCount> q{};
  std::array<const Signal*, LandmarkCount> p{};
  for (int l = 0; l < LandmarkCount; ++l)
  {
    const Signal* s = t.find(landmarkName(static_cast<Landmark>(l)) + "_POS");
    p[l] = s && s->components() == 3 ? s : nullptr;
  }
  std::array<bool, SegmentCount> on{};
  for (int s = 0; s < SegmentCount; ++s) // parents come first in the enum's order
  {
    const Signal* o = t.find(skeleton::segmentName(static_cast<Segment>(s)) + "_ORNT");
    const int parent = parentOf(static_cast<Segment>(s));
    q[s] = o && o->components() == 4 ? o : nullptr;
    on[s] = q[s] && p[originOf(static_cast<Segment>(s))] && (parent < 0 ? s == Pelvis : on[parent]);
  }
  if (!on[Pelvis])
  {
    fail(path, "no pelvis_ORNT and pelvis_POS (the root): give IMU Skeleton's JointCentres table");
  }
  const Eigen::Matrix3d C = earthToBVH(), M = segmentToRest();
  auto rotation = [&](int s, std::size_t r, Eigen::Matrix3d& R)
  {
    const Signal& o = *q[s];
    const Eigen::Quaterniond qq(o.at(r, 0), o.at(r, 1), o.at(r, 2), o.at(r, 3));
    if (!qq.coeffs().allFinite() || std::abs(qq.norm() - 1.0) > 1e-6)
    {
      return false;
    }
    R = qq.normalized().toRotationMatrix();
    return true;
  };
  auto position = [&](int l, std::size_t r, Eigen::Vector3d& v)
  {
    v = Eigen::Vector3d(p[l]->at(r, 0), p[l]->at(r, 1), p[l]->at(r, 2));
    return v.allFinite();
  };
  // A row is complete when every written segment has its rotation and origin.
  auto complete = [&](std::size_t r)
  {
    for (int s = 0; s < SegmentCount; ++s)
    {
      Eigen::Matrix3d R;
      Eigen::Vector3d v;
      if (on[s] && (!rotation(s, r, R) || !position(originOf(static_cast<Segment>(s)), r, v)))
      {
        return false;
      }
    }
    return true;
  };
  std::optional<std::size_t> first;
  for (std::size_t r = 0; r < rows && !first; ++r)
  {
    if (complete(r))
    {
      first = r;
    }
  }
  if (!first)
  {
    fail(path, "no row has every segment of the figure (all NaN)");
  }
  // Children and end sites.
  std::array<std::vector<int>, SegmentCount> children;
  for (int s = 0; s < SegmentCount; ++s)
  {
    const int parent = parentOf(static_cast<Segment>(s));
    if (on[s] && parent >= 0)
    {
      children[parent].push_back(s);
    }
  }
  // Offsets in the parent's rest frame: M R_parent^T (p_child - p_parent), on every
  // complete row the same.
  const double u = options.unitsPerMetre;
  auto offset = [&](int parent, Landmark from, Landmark to, std::size_t r, Eigen::Vector3d& o)
  {
    Eigen::Matrix3d R;
    Eigen::Vector3d a, b;
    if (!rotation(parent, r, R) || !position(from, r, a) || !position(to, r, b))
    {
      return false;
    }
    o = M * R.transpose() * (b - a);
    return true;
  };
  std::array<Eigen::Vector3d, SegmentCount> jointOffset;
  std::array<std::optional<Eigen::Vector3d>, SegmentCount> endOffset;
  for (int s = 0; s < SegmentCount; ++s)
  {
    if (!on[s])
    {
      continue;
    }
    const int parent = parentOf(static_cast<Segment>(s));
    if (parent >= 0)
    {
      offset(parent, originOf(static_cast<Segment>(parent)), originOf(static_cast<Segment>(s)),
        *first, jointOffset[s]);
    }
    if (children[s].empty())
    {
      const Landmark end =
        s == Pelvis ? LmHipRight : skeleton::segmentEnds(static_cast<Segment>(s)).second;
      Eigen::Vector3d o;
      if (p[end] && offset(s, originOf(static_cast<Segment>(s)), end, *first, o))
      {
        endOffset[s] = o;
      }
    }
  }
  for (std::size_t r = *first; r < rows; ++r)
  {
    if (!complete(r))
    {
      continue;
    }
    for (int s = 0; s < SegmentCount; ++s)
    {
      const int parent = parentOf(static_cast<Segment>(s));
      Eigen::Vector3d o;
      if (on[s] && parent >= 0 &&
        offset(parent, originOf(static_cast<Segment>(parent)), originOf(static_cast<Segment>(s)), r,
          o) &&
        (o - jointOffset[s]).norm() > 1e-6)
      {
        fail(path,
          "not a rigid figure: the " + skeleton::segmentName(static_cast<Segment>(s)) +
            " joint moves " + text::number((o - jointOffset[s]).norm() * 1000.0, 3) +
            " mm in its parent's frame at t = " + text::shortest(t.time[r]) +
            " s (give IMU Skeleton's JointCentres)");
      }
    }
  }
  WriteReport report;
  report.frames = rows;
  std::string out = "HIERARCHY\n";
  auto vec = [&](const Eigen::Vector3d& v)
  { return num(v.x() * u) + " " + num(v.y() * u) + " " + num(v.z() * u); };
  std::vector<int> order;
  // Depth-first hierarchy (the MOTION channels follow this order).
  std::function<void(int, int)> emit = [&](int s, int depth)
  {
    const std::string ind(static_cast<std::size_t>(depth) * 2, ' ');
    const std::string name = skeleton::segmentName(static_cast<Segment>(s));
    order.push_back(s);
    report.joints.push_back(name);
    if (s == Pelvis)
    {
      out += "ROOT " + name + "\n{\n  OFFSET 0 0 0\n";
      out += "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    }
    else
    {
      out += ind + "JOINT " + name + "\n" + ind + "{\n";
      out += ind + "  OFFSET " + vec(jointOffset[s]) + "\n";
      out += ind + "  CHANNELS 3 Zrotation Xrotation Yrotation\n";
    }
    for (int c : children[s])
    {
      emit(c, depth + 1);
    }
    if (children[s].empty())
    {
      out += ind + "  End Site\n" + ind + "  {\n" + ind + "    OFFSET " +
        vec(endOffset[s] ? *endOffset[s] : Eigen::Vector3d::Zero()) + "\n" + ind + "  }\n";
    }
    out += ind + "}\n";
  };
  emit(Pelvis, 0);
  char frameTime[64];
  std::snprintf(frameTime, sizeof(frameTime), "%.9g", dt);
  out += "MOTION\nFrames: " + std::to_string(rows) + "\nFrame Time: " + frameTime + "\n";
  std::size_t shown = *first;
  for (std::size_t r = 0; r < rows; ++r)
  {
    if (r >= *first && complete(r))
    {
      shown = r;
    }
    else
    {
      ++report.heldFrames;
    }
    std::array<Eigen::Matrix3d, SegmentCount> G; // BVH global rotations
    std::string line;
    for (int s : order)
    {
      Eigen::Matrix3d R;
      rotation(s, shown, R);
      G[s] = C * R * M.transpose();
      const int parent = parentOf(static_cast<Segment>(s));
      const Eigen::Matrix3d L = parent < 0 ? G[s] : Eigen::Matrix3d(G[parent].transpose() * G[s]);
      if (s == Pelvis)
      {
        Eigen::Vector3d root;
        position(LmPelvis, shown, root);
        line += vec(C * root);
      }
      const Eigen::Vector3d a = zxyDeg(L);
      line += (line.empty() ? "" : " ") + num(a[0]) + " " + num(a[1]) + " " + num(a[2]);
    }
    out += line + "\n";
  }
  try
  {
    io::AtomicFile f(path);
    f.write(out);
    f.commit();
  }
  catch (const imu::Error&)
  {
    throw;
  }
  catch (const std::exception& e)
  {
    fail(path, e.what());
  }
  return report;
}

} // namespace bvh
} // namespace imu
