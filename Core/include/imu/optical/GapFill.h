// SPDX-License-Identifier: BSD-3-Clause
// Filling occluded-marker gaps in optical marker trajectories (`<marker>_POS`, NaN where
// the marker was not seen), as optical software does before joint angles are computed.
//
// A gap is a run of NaN samples of one marker. It is filled when it lasts at most
// maxGapSeconds (longer ones stay NaN: interpolating through a long occlusion invents
// motion), by, in this order:
//  1. rigid-body fill (rigidBody): the marker belongs to a cluster (markers on one segment,
//     `clusters`) of which at least three others are seen through the whole gap and, with
//     the marker itself, in a reference frame; per gap sample the rigid motion of those
//     three or more from the reference frame (the nearest such frame before or after the
//     gap; least squares, Eigen::umeyama without scaling) carries the marker's reference
//     position along. Exact for markers on a rigid segment, whatever the gap's length.
//  2. cubic spline (spline): the not-a-knot cubic spline through the `splineSupport`
//     nearest seen samples before and after the gap (scipy.interpolate.CubicSpline's
//     default end condition), evaluated at the gap's times; with fewer than 4 support
//     samples the interpolating polynomial through them. Gaps at the start or end of the
//     trial (seen on one side only) are not extrapolated.
// The report says per marker how many gaps and samples each method filled and what was
// left and why.
#ifndef imu_GapFill_h
#define imu_GapFill_h

#include "imu/base/SignalTable.h"

#include <cstddef>
#include <string>
#include <vector>

namespace imu
{
namespace optical
{

struct GapFillOptions
{
  double maxGapSeconds = 0.2; ///< longest gap filled (s)
  bool spline = true;
  bool rigidBody = true;
  std::size_t splineSupport = 10; ///< seen samples used on each side of a gap
  /// Marker clusters, one per segment (marker names without _POS).
  std::vector<std::vector<std::string>> clusters;
};

struct MarkerGapReport
{
  std::string marker;
  std::size_t gaps = 0, missingSamples = 0; ///< before filling
  std::size_t rigidGaps = 0, rigidSamples = 0;
  std::size_t splineGaps = 0, splineSamples = 0;
  std::size_t leftTooLong = 0, leftAtEnds = 0, leftNoMethod = 0; ///< gaps left, by reason
  std::size_t leftSamples = 0;
  std::string text() const; ///< one line for a person
};

/// The samples a trajectory may be filled at and the ones it is known at, per gap.
struct Gap
{
  std::size_t begin = 0, end = 0; ///< [begin, end) rows, all NaN
};
std::vector<Gap> findGaps(const Signal& s);

/// Not-a-knot cubic spline through (x, y) (x increasing, at least 1 point), evaluated at
/// `at`; 1-3 points: the interpolating polynomial. Written by hand: the project's one
/// use of it, a small dense system (Eigen), no packaged spline in the dependencies.
std::vector<double> cubicSpline(
  const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& at);

/// Fills the gaps of every `<marker>_POS` signal of `in`; other signals pass unchanged.
/// Throws imu::Error for a cluster naming a marker the table lacks, or a bad option.
SignalTable fillGaps(
  const SignalTable& in, const GapFillOptions& o, std::vector<MarkerGapReport>* report = nullptr);

} // namespace optical
} // namespace imu

#endif
