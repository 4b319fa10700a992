// SPDX-License-Identifier: BSD-3-Clause
// Orientation fusion fed chunk by chunk, the state carried (a live stream:
// imu/base/LiveWindow.h).
#ifndef imu_OrientationStream_h
#define imu_OrientationStream_h

#include "imu/fusion/Fusion.h"
#include "imu/fusion/FusionVQF.h"

#include <cstddef>
#include <memory>

namespace imu
{
namespace fusion
{

/**
 * One sensor's orientation estimate fed chunk by chunk, the state carried:
 * the outputs concatenated equal the batch method over the concatenated
 * samples (Trust, Madgwick, Mahony: runTrust / runMadgwick / runMahony; VQF:
 * runVQF), bit for bit, since the same sample loops run in both.
 */
class OrientationStream
{
public:
  virtual ~OrientationStream() = default;
  /**
   * Processes a prefix of `chunk` (the samples that follow the ones before)
   * and writes its quaternions to quatOut[4 * returned]. The returned count is
   * chunk.n except for VQF before its first step is known (see VQFChunkStream):
   * the samples not consumed must be given again at the start of the next
   * chunk. Throws std::invalid_argument for bad samples.
   */
  virtual std::size_t process(const Samples& chunk, double* quatOut) = 0;
  virtual Method method() const = 0;
  /// Samples consumed so far.
  virtual std::size_t samples() const = 0;
};

/**
 * A new stream for an online method with its parameters (null pointers:
 * defaults). Throws std::invalid_argument for VQFOffline (it needs the
 * future: a caller on a live stream uses VQF instead) and bad parameters.
 */
std::unique_ptr<OrientationStream> makeOrientationStream(Method method, const MethodParams& params);

/**
 * runVQF chunk by chunk. runVQF starts with the step of the first positive
 * time difference of its whole input (vqfdetail::firstStep) as the step of
 * sample 0; a stream knows it as soon as a chunk contains two samples with
 * increasing times. Until then process() consumes nothing (returns 0) so that
 * the result stays identical to runVQF over the session.
 */
class VQFChunkStream : public OrientationStream
{
public:
  explicit VQFChunkStream(const VQFParams& p = {});
  ~VQFChunkStream() override;
  std::size_t process(const Samples& chunk, double* quatOut) override;
  Method method() const override { return Method::VQF; }
  std::size_t samples() const override { return this->Count; }

private:
  struct Impl;
  std::unique_ptr<Impl> P;
  std::size_t Count = 0;
};

} // namespace fusion
} // namespace imu

#endif
