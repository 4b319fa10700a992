// SPDX-License-Identifier: BSD-3-Clause
// Comparing IMU joint angles with an optical system's, as the thesis did (Hahn & Marr
// 2017, Table 1, Figure 6) and as a lab would repeat it.
//
// Two joint-angle tables in (the contract: `time` in s, `<joint>_JNTANG` arrays in deg),
// each from its own system with its own clock and rate. Steps:
//  1. Time alignment, the lag L such that optical time = IMU time + L:
//     - Claps: each system's clap times from the spikes the claps cause in the arm angles
//       (the sum over the elbows' flexion and the shoulders' elevation, whichever the
//       table has, minus its median, minus its median over the 2 s around: a spike, not the
//       slower task movements): the first and the last peak above half the largest spike,
//       which must reach 20 deg. Per clap (first and last) the lag of the peaks is refined by
//       the correlation of the two clap signals over the 2 s around it (shifts within
//       +-0.3 s, a quarter-sample grid, a parabola through the best): peaks of two systems'
//       spikes can sit tens of ms apart, their shapes do not. L is the mean over the claps
//       whose spikes correlate by r >= 0.9 (an occluded clap does not), else the best one.
//       The thesis's method (claps at the start and end of a trial), made precise.
//     - CrossCorrelation: L maximising the Pearson correlation of one joint component
//       (syncJoint, syncComponent) over lags within +-maxLagSeconds, on a grid at the
//       common rate, refined by a parabola through the best three lags.
//     - Manual: L = manualOffsetSeconds. HardwareTrigger: L = 0 (a shared start).
//     Claps and CrossCorrelation add manualOffsetSeconds as a correction.
//  2. Resampling both to a common rate (rate, 0: the slower system's) over their overlap,
//     linear interpolation (the IMU at t - L).
//  3. Options as the thesis used them, off by default and stated in the output:
//     meanMatching (the IMU angle shifted to the optical one's mean, per component), and
//     imuLowPassHz (the IMU angles low-passed, zero phase, Butterworth of imuLowPassOrder:
//     the thesis's 4th-order 1 Hz post-filter).
//  4. Per joint and component present in both: RMSE, RMSE after removing the mean offset,
//     Pearson r, range of motion (max - min) of both, mean offset (IMU - optical),
//     Bland-Altman bias and 95 % limits of agreement (bias +- 1.96 SD of the differences).
// Tables without overlap in time, or a sync that finds no clap or no joint to correlate,
// are an imu::Error saying so.
#ifndef imu_Comparison_h
#define imu_Comparison_h

#include "imu/base/SignalTable.h"

#include <string>
#include <vector>

namespace imu
{
namespace optical
{

enum class Sync : int
{
  Claps = 0,
  CrossCorrelation = 1,
  Manual = 2,
  HardwareTrigger = 3
};

struct ComparisonOptions
{
  Sync sync = Sync::Claps;
  std::string syncJoint = "knee_right"; ///< CrossCorrelation: the joint (without _JNTANG)
  int syncComponent = 0;                ///< and its component
  double maxLagSeconds = 10.0;
  double manualOffsetSeconds = 0.0;
  double rate = 0.0; ///< Hz of the common grid; 0: the slower system's
  bool meanMatching = false;
  double imuLowPassHz = 0.0; ///< 0: off; the thesis: 1 Hz
  int imuLowPassOrder = 4;
};

struct ComponentComparison
{
  std::string joint; ///< e.g. "knee_left"
  int component = 0; ///< 0, 1, 2
  std::string name;  ///< the component's name, e.g. "flexion"
  std::size_t samples = 0;
  double rmse = 0, rmseOffsetRemoved = 0, r = 0;
  double romImu = 0, romOptical = 0, meanOffset = 0;
  double baBias = 0, baLower = 0, baUpper = 0;
};

struct ComparisonResult
{
  double lagSeconds = 0.0; ///< optical time = IMU time + lag
  std::string syncNote;    ///< how the lag was found (clap times, correlation, ...)
  std::string optionsNote; ///< the options in effect, for the output
  double rate = 0.0;       ///< Hz of the common grid
  std::vector<ComponentComparison> rows;
  /// The aligned angles on the common grid (optical time): per compared joint
  /// `<joint>_imu_JNTANG` and `<joint>_optical_JNTANG`.
  SignalTable aligned;
};

/// Clap times (s) found in a joint-angle table as described above (may be empty).
std::vector<double> clapTimes(const SignalTable& angles);

ComparisonResult compare(
  const SignalTable& imu, const SignalTable& optical, const ComparisonOptions& o);

} // namespace optical
} // namespace imu

#endif
