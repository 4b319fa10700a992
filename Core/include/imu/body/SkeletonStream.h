// SPDX-License-Identifier: BSD-3-Clause
// The skeleton on a live stream, fed chunk by chunk (imu/base/LiveWindow.h).
#ifndef imu_SkeletonStream_h
#define imu_SkeletonStream_h

#include "imu/base/SignalTable.h"
#include "imu/body/Skeleton.h"

#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace imu
{
namespace stream
{

/**
 * The skeleton on a live stream: calibrated once per session, then segment
 * orientations and joint angles computed for the new rows only.
 *
 * The calibration is imu::skeleton::Skeleton's (its constructor, with its
 * rules and errors) on a table of the session that holds the reference
 * window (e.g. the live window once the reference window's end has
 * arrived); the sensor-to-segment and frame-correction matrices it found are
 * then applied to each new row exactly as Skeleton does for every row of a
 * trial: R_segment = G_s R(q / |q|) A_s^T, the quaternion kept on the side of
 * the previous row (body::continuousQuaternion, state carried across chunks),
 * joint angles from those quaternions as Skeleton::jointAngles computes them
 * (ISB three-axis angles or the shoulder's X-Z-Y, and eq. 3), so a session
 * processed in chunks gives what Skeleton over the whole session gives when
 * the calibration is the same (the functional knee-axis fit, when enabled,
 * sees only the rows of the calibration table).
 */
class SkeletonStream
{
public:
  /// One joint-angle channel, in the order of Skeleton::jointAngles().
  struct AngleChannel
  {
    std::string point;                       ///< "<joint>" or "<joint>_included" (type JNTANG)
    std::vector<std::string> componentNames; ///< 3 (ISB) or 1 (eq. 3)
  };

  /// Throws skeleton::SkeletonError as the Skeleton constructor does.
  SkeletonStream(const skeleton::Options& options, const SignalTable& calibrationTable,
    const skeleton::ProgressFunction& progress = {});
  ~SkeletonStream();

  /// The calibrating skeleton (warnings, calibration(), kneeAxes(), heading).
  const skeleton::Skeleton& calibrated() const { return *this->Calibrated; }
  const std::vector<AngleChannel>& angleChannels() const { return this->Channels; }
  /// Values per row of the joint angles: the channels' components in order.
  std::size_t angleWidth() const { return this->Width; }

  /**
   * Rows [from, from + n) of `table` (needs the mapped points' `<point>_ORNT`,
   * 4 components; throws skeleton::SkeletonError naming a missing one): writes
   * segment quaternions (w, x, y, z) to segmentQuat[(row * SegmentCount + s) * 4]
   * and joint angles (deg) to angles[row * angleWidth() + c], row relative to
   * `from`, NaN where a sensor or row is missing.
   */
  void process(
    const SignalTable& table, std::size_t from, std::size_t n, double* segmentQuat, double* angles);

  /// The stick figure of one row from its segment quaternions (as Skeleton::figureAtRow).
  skeleton::Figure figure(const double* segmentQuatRow) const;

  /// Rows processed so far.
  std::size_t samples() const { return this->Count; }

private:
  std::unique_ptr<skeleton::Skeleton> Calibrated;
  std::vector<AngleChannel> Channels;
  std::size_t Width = 0;
  std::array<Eigen::Quaterniond, body::SegmentCount> Previous; ///< sign continuity per segment
  std::size_t Count = 0;
};

} // namespace stream
} // namespace imu

#endif
