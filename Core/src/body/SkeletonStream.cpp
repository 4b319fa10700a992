// SPDX-License-Identifier: BSD-3-Clause
// The skeleton on a live stream (see imu/body/SkeletonStream.h).
#include "imu/body/SkeletonStream.h"

#include "imu/body/BodyRotation.h"

#include <cmath>
#include <limits>

namespace imu
{
namespace stream
{

SkeletonStream::SkeletonStream(const skeleton::Options& options,
  const SignalTable& calibrationTable, const skeleton::ProgressFunction& progress)
  : Calibrated(new skeleton::Skeleton(options, calibrationTable, progress))
{
  const skeleton::Options& o = this->Calibrated->options();
  for (const auto& j : body::jointDefinitions(o.includeHead))
  {
    const auto comps = skeleton::jointComponents(j, o.shoulder);
    this->Channels.push_back({ j.name, { comps[0], comps[1], comps[2] } });
    this->Channels.push_back({ j.name + "_included", { "" } });
    this->Width += 4;
  }
  this->Previous.fill(Eigen::Quaterniond::Identity());
}

SkeletonStream::~SkeletonStream() = default;

void SkeletonStream::process(
  const SignalTable& table, std::size_t from, std::size_t n, double* segmentQuat, double* angles)
{
  using namespace imu::body;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const skeleton::Skeleton& sk = *this->Calibrated;
  const skeleton::Options& o = sk.options();
  if (from + n > table.rows())
  {
    throw skeleton::SkeletonError("SkeletonStream: rows beyond the table");
  }
  std::fill(segmentQuat, segmentQuat + n * SegmentCount * 4, nan);
  std::fill(angles, angles + n * this->Width, nan);
  // Segment orientations: the loop of the Skeleton constructor, per new row.
  for (const auto& c : sk.calibration())
  {
    const Signal* q = table.find(c.point + "_ORNT");
    if (!q || q->components() != 4 || q->size() != table.rows() * 4)
    {
      throw skeleton::SkeletonError("the live table has no 4-component '" + c.point +
        "_ORNT' for segment '" + skeleton::segmentName(c.segment) + "'");
    }
    const Eigen::Matrix3d At = c.sensorToSegment.transpose();
    Eigen::Quaterniond& prev = this->Previous[c.segment];
    for (std::size_t i = 0; i < n; ++i)
    {
      Eigen::Quaterniond qi(
        q->at(from + i, 0), q->at(from + i, 1), q->at(from + i, 2), q->at(from + i, 3));
      const double norm = qi.norm();
      if (!std::isfinite(norm) || norm < 1e-9)
      {
        continue;
      }
      qi.coeffs() /= norm;
      const Eigen::Matrix3d Rseg = c.frameCorrection * qi.toRotationMatrix() * At;
      const Eigen::Quaterniond qs = continuousQuaternion(Rseg, prev);
      prev = qs;
      double* out = segmentQuat + (i * SegmentCount + c.segment) * 4;
      out[0] = qs.w();
      out[1] = qs.x();
      out[2] = qs.y();
      out[3] = qs.z();
    }
  }
  // Joint angles: the loop of Skeleton::jointAngles, per new row.
  const auto& joints = jointDefinitions(o.includeHead);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double* rowQ = segmentQuat + i * SegmentCount * 4;
    for (std::size_t k = 0; k < joints.size(); ++k)
    {
      const auto& j = joints[k];
      const double* vp = rowQ + 4 * j.parent;
      const double* vc = rowQ + 4 * j.child;
      if (!sk.hasSegment(j.parent) || !sk.hasSegment(j.child) || !std::isfinite(vp[0]) ||
        !std::isfinite(vc[0]))
      {
        continue;
      }
      const Eigen::Quaterniond qp(vp[0], vp[1], vp[2], vp[3]), qc(vc[0], vc[1], vc[2], vc[3]);
      const Eigen::Matrix3d P = qp.toRotationMatrix(), C = qc.toRotationMatrix();
      const Eigen::Vector3d a =
        (o.shoulder == skeleton::ShoulderSequence::XZY && j.sequence == JointSequence::EulerYXY)
        ? skeleton::shoulderXZYDeg(segmentSide(j.child), P, C)
        : jointAnglesDeg(j, P, C);
      double* out = angles + i * this->Width + 4 * k;
      out[0] = a[0];
      out[1] = a[1];
      out[2] = a[2];
      const auto v = skeleton::includedAngleVectors(j, P, C);
      out[3] = skeleton::includedAngleDeg(v.first, v.second);
    }
  }
  this->Count += n;
}

skeleton::Figure SkeletonStream::figure(const double* segmentQuatRow) const
{
  using namespace imu::body;
  std::array<Eigen::Matrix3d, SegmentCount> R;
  std::array<bool, SegmentCount> ok{};
  for (int s = 0; s < SegmentCount; ++s)
  {
    const double* v = segmentQuatRow + 4 * s;
    ok[s] = this->Calibrated->hasSegment(static_cast<Segment>(s)) && std::isfinite(v[0]);
    R[s] = ok[s] ? Eigen::Quaterniond(v[0], v[1], v[2], v[3]).toRotationMatrix()
                 : Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return skeleton::assemble(
    this->Calibrated->options().lengths, R, ok, this->Calibrated->options().root);
}

} // namespace stream
} // namespace imu
