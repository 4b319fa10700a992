// SPDX-License-Identifier: BSD-3-Clause
// Orientation fusion chunk by chunk (see imu/fusion/OrientationStream.h).
#include "imu/fusion/OrientationStream.h"

#include "imu/fusion/FusionClassic.h"
#include "imu/fusion/FusionTrust.h"
#include "imu/fusion/FusionVQF.h"

#include "FusionVQFDetail.h"

#include <stdexcept>

namespace imu
{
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
      return std::unique_ptr<OrientationStream>(new Adapter<MadgwickStream, Method::Madgwick>(
        params.madgwick ? *params.madgwick : MadgwickParams()));
    case Method::Mahony:
      return std::unique_ptr<OrientationStream>(
        new Adapter<MahonyStream, Method::Mahony>(params.mahony ? *params.mahony : MahonyParams()));
    case Method::VQF:
      return std::unique_ptr<OrientationStream>(
        new VQFChunkStream(params.vqf ? *params.vqf : VQFParams()));
    case Method::VQFOffline:
      throw std::invalid_argument("orientation fusion: VQFOffline needs the whole recording and "
                                  "has no stream form (use VQF)");
  }
  throw std::invalid_argument("orientation fusion: unknown method");
}

} // namespace fusion
} // namespace imu
