// SPDX-License-Identifier: BSD-3-Clause
// Incremental processing of a live stream (see imu/Streaming.h).
#include "imu/Streaming.h"

#include "imu/FusionClassic.h"
#include "imu/FusionTrust.h"
#include "imu/FusionVQF.h"
#include "imu/BodyRotation.h"

#include "FusionVQFDetail.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace imu
{
namespace stream
{

bool parseSampleIndex(const std::string& text, long long& value)
{
  std::size_t b = 0, e = text.size();
  while (b < e && text[b] == ' ')
  {
    ++b;
  }
  while (e > b && text[e - 1] == ' ')
  {
    --e;
  }
  if (b == e || e - b > 18)
  {
    return false;
  }
  long long v = 0;
  for (std::size_t i = b; i < e; ++i)
  {
    const char c = text[i];
    if (c < '0' || c > '9')
    {
      return false;
    }
    v = v * 10 + (c - '0'); // at most 18 digits: no overflow
  }
  value = v;
  return true;
}

bool isIdleLiveTable(const std::string& liveStream, const std::string& sessionId, std::size_t rows)
{
  return liveStream == "1" && sessionId.empty() && rows == 0;
}

bool liveWindowFromFields(const std::string& liveStream, const std::string& sessionId,
  const std::string& firstSample, const std::string& sessionSamples, std::size_t rows, LiveWindow& window)
{
  if (liveStream != "1" || (sessionId.empty() && firstSample.empty() && sessionSamples.empty()))
  {
    return false;
  }
  if (sessionId.empty())
  {
    throw std::invalid_argument("live table: field LiveSessionId is missing or empty");
  }
  long long first = 0, total = 0;
  if (!parseSampleIndex(firstSample, first))
  {
    throw std::invalid_argument(
      "live table: field LiveFirstSample '" + firstSample + "' is not a decimal sample index");
  }
  if (!parseSampleIndex(sessionSamples, total))
  {
    throw std::invalid_argument(
      "live table: field LiveSessionSamples '" + sessionSamples + "' is not a decimal sample count");
  }
  if (static_cast<long long>(rows) > total || first > total - static_cast<long long>(rows))
  {
    throw std::invalid_argument("live table: the window (LiveFirstSample " + firstSample + ", " +
      std::to_string(rows) + " rows) ends after the session's LiveSessionSamples " + sessionSamples);
  }
  window.sessionId = sessionId;
  window.firstSample = first;
  window.rows = rows;
  window.finalRows = rows;
  return true;
}

void applyFinalSamples(const std::string& liveFinalSamples, LiveWindow& window)
{
  if (liveFinalSamples.empty())
  {
    return;
  }
  long long v = 0;
  if (!parseSampleIndex(liveFinalSamples, v))
  {
    throw std::invalid_argument(
      "live table: field LiveFinalSamples '" + liveFinalSamples + "' is not a decimal sample index");
  }
  const long long rel = v - window.firstSample;
  window.finalRows = rel <= 0 ? 0 : std::min(window.rows, static_cast<std::size_t>(rel));
}

namespace
{
/// Same time stamp (NaN equal to NaN: a row that had none still has none).
bool sameTime(double a, double b)
{
  return a == b || (std::isnan(a) && std::isnan(b));
}
} // namespace

UpdatePlan IncrementalTracker::plan(
  const LiveWindow& window, const std::string& configKey, const double* time) const
{
  UpdatePlan p;
  p.reset = true;
  const std::size_t finalRows = std::min(window.finalRows, window.rows);
  p.newRows = finalRows;
  p.pendingRows = window.rows - finalRows;
  const long long first = window.firstSample;
  const long long end = first + static_cast<long long>(window.rows);
  const long long finalEnd = first + static_cast<long long>(finalRows);
  std::ostringstream why;
  if (!this->Active)
  {
    why << "first update";
  }
  else if (window.sessionId != this->Session)
  {
    why << "new session '" << window.sessionId << "' (was '" << this->Session << "')";
  }
  else if (configKey != this->Config)
  {
    why << "parameters or channels changed";
  }
  else if (first < this->PreviousFirst || end < this->PreviousEnd)
  {
    why << "the window moved backwards (samples " << first << " to " << end << ", before "
        << this->PreviousFirst << " to " << this->PreviousEnd << ")";
  }
  else if (this->Next < first)
  {
    why << "samples " << this->Next << " to " << first - 1
        << " left the window before they were processed (a gap beyond the window)";
  }
  else if (this->Next > end)
  {
    why << "the window ends at sample " << end << ", before the last processed sample "
        << this->Next - 1;
  }
  else if (this->Next > finalEnd)
  {
    why << "the input is final only up to sample " << finalEnd << ", before the last processed sample "
        << this->Next - 1;
  }
  else if (time && this->HaveLastTime && this->Next > first &&
    !sameTime(time[static_cast<std::size_t>(this->Next - 1 - first)], this->LastTime))
  {
    why.precision(17);
    why << "the time of sample " << this->Next - 1 << " changed (" << this->LastTime << " s, now "
        << time[static_cast<std::size_t>(this->Next - 1 - first)] << " s): not the same stream";
  }
  else
  {
    p.reset = false;
    p.cachedRows = static_cast<std::size_t>(this->Next - first);
    p.cacheOffset = static_cast<std::size_t>(first - this->PreviousFirst);
    p.newRows = finalRows - p.cachedRows;
    return p;
  }
  p.reason = why.str();
  return p;
}

void IncrementalTracker::commit(
  const LiveWindow& window, const std::string& configKey, std::size_t finalRows, const double* time)
{
  if (finalRows > window.rows)
  {
    throw std::invalid_argument("IncrementalTracker::commit: more final rows than the window has");
  }
  const bool continued = this->Active && window.sessionId == this->Session && configKey == this->Config;
  this->Updates = continued ? this->Updates + 1 : 1;
  this->Active = true;
  this->Session = window.sessionId;
  this->Config = configKey;
  this->PreviousFirst = window.firstSample;
  this->PreviousEnd = window.firstSample + static_cast<long long>(window.rows);
  this->Next = window.firstSample + static_cast<long long>(finalRows);
  this->HaveLastTime = time && finalRows > 0;
  this->LastTime = this->HaveLastTime ? time[finalRows - 1] : 0.0;
}

void IncrementalTracker::clear()
{
  *this = IncrementalTracker();
}

SkeletonStream::SkeletonStream(
  const skeleton::Options& options, const SignalTable& calibrationTable, const skeleton::ProgressFunction& progress)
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
    if (!q || q->components() != 4 || q->values.size() != table.rows() * 4)
    {
      throw skeleton::SkeletonError("the live table has no 4-component '" + c.point + "_ORNT' for segment '" +
        skeleton::segmentName(c.segment) + "'");
    }
    const Eigen::Matrix3d At = c.sensorToSegment.transpose();
    Eigen::Quaterniond& prev = this->Previous[c.segment];
    for (std::size_t i = 0; i < n; ++i)
    {
      Eigen::Quaterniond qi(q->at(from + i, 0), q->at(from + i, 1), q->at(from + i, 2), q->at(from + i, 3));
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
      if (!sk.hasSegment(j.parent) || !sk.hasSegment(j.child) || !std::isfinite(vp[0]) || !std::isfinite(vc[0]))
      {
        continue;
      }
      const Eigen::Quaterniond qp(vp[0], vp[1], vp[2], vp[3]), qc(vc[0], vc[1], vc[2], vc[3]);
      const Eigen::Matrix3d P = qp.toRotationMatrix(), C = qc.toRotationMatrix();
      const Eigen::Vector3d a = (o.shoulder == skeleton::ShoulderSequence::XZY && j.sequence == JointSequence::EulerYXY)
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
  return skeleton::assemble(this->Calibrated->options().lengths, R, ok, this->Calibrated->options().root);
}

} // namespace stream

namespace fusion
{
namespace
{
/// The polymorphic face of the per-method streams (same loops as the batch runs).
template <typename Stream, Method M>
class Adapter : public OrientationStream
{
public:
  template <typename Params>
  explicit Adapter(const Params& p)
    : S(p)
  {
  }
  std::size_t process(const Samples& chunk, double* quatOut) override
  {
    this->S.process(chunk, quatOut);
    return chunk.n;
  }
  Method method() const override { return M; }
  std::size_t samples() const override { return this->S.samples(); }

private:
  Stream S;
};
} // namespace

struct VQFChunkStream::Impl
{
  explicit Impl(const VQFParams& p)
    : F(p)
  {
  }
  VQFStream F;
  vqfdetail::StreamCursor Cursor{ std::numeric_limits<double>::quiet_NaN(), 0.01 };
  bool Started = false;
};

VQFChunkStream::VQFChunkStream(const VQFParams& p)
  : P(new Impl(p))
{
}

VQFChunkStream::~VQFChunkStream() = default;

std::size_t VQFChunkStream::process(const Samples& chunk, double* quatOut)
{
  vqfdetail::checkSamples(chunk, quatOut);
  if (chunk.n == 0)
  {
    return 0;
  }
  if (!this->P->Started)
  {
    // runVQF's step for sample 0: the first positive time difference of the
    // whole input. It lies in this chunk when the chunk has one; if not, wait
    // (the samples come again with the next chunk).
    const double dt0 = vqfdetail::firstStep(chunk);
    if (!std::isfinite(dt0))
    {
      return 0;
    }
    this->P->Cursor.dtPrev = dt0;
    this->P->Started = true;
  }
  vqfdetail::runStreamFrom(this->P->F, chunk, quatOut, nullptr, this->P->Cursor);
  this->Count += chunk.n;
  return chunk.n;
}

std::unique_ptr<OrientationStream> makeOrientationStream(Method method, const MethodParams& params)
{
  switch (method)
  {
    case Method::Trust:
      return std::unique_ptr<OrientationStream>(
        new Adapter<TrustStream, Method::Trust>(params.trust ? *params.trust : TrustParams()));
    case Method::Madgwick:
      return std::unique_ptr<OrientationStream>(
        new Adapter<MadgwickStream, Method::Madgwick>(params.madgwick ? *params.madgwick : MadgwickParams()));
    case Method::Mahony:
      return std::unique_ptr<OrientationStream>(
        new Adapter<MahonyStream, Method::Mahony>(params.mahony ? *params.mahony : MahonyParams()));
    case Method::VQF:
      return std::unique_ptr<OrientationStream>(new VQFChunkStream(params.vqf ? *params.vqf : VQFParams()));
    case Method::VQFOffline:
      throw std::invalid_argument(
        "orientation fusion: VQFOffline needs the whole recording and has no stream form (use VQF)");
  }
  throw std::invalid_argument("orientation fusion: unknown method");
}

} // namespace fusion
} // namespace imu
