// SPDX-License-Identifier: BSD-3-Clause
// Functional knee (hinge) axis from two gyroscopes, used by the skeleton's
// functional knee-axis calibration (imu/body/Skeleton.h, Options::functionalKneeAxis).
//
// THE FIT (Seel, Schauer, Raisch, "Joint axis and position estimation from
// inertial measurement data by exploiting kinematic constraints", IEEE CCA
// 2012; Seel, Raisch, Schauer, "IMU-based joint angle measurement for gait
// analysis", Sensors 14(4), 6891-6909, 2014, section 3.1). Sensor 1 on the
// thigh, sensor 2 on the shank, angular rates w1(t), w2(t) in their own axes.
// For a hinge with axis j1 (sensor-1 axes) = j2 (sensor-2 axes) the two
// rates differ only along the axis: w2 = R21 w1 + j2 dtheta/dt, so their
// components PERPENDICULAR to the axis have equal length at every instant:
//     |w1(t) x j1| = |w2(t) x j2|.
// The unit axes minimise
//     C(j1, j2) = sum_t e_t^2,  e_t = |w1(t) x j1| - |w2(t) x j2|,
// over j_i = (cos p_i cos a_i, cos p_i sin a_i, sin p_i) (spherical
// coordinates, so the unit norm needs no constraint). Hand-written here:
// Levenberg-Marquardt (no packaged least-squares solver in the project) with
// the analytic gradient d|w x j|/dj = (|w|^2 j - (w.j) w) / |w x j| chained
// through dj/dp, dj/da; sixteen starts (four directions per sensor) and the
// lowest cost kept, as C has local minima. Samples where both rates are
// below `minRate` carry no axis information and are skipped; the rest is
// thinned evenly to at most `maxSamples`.
//
// PREFILTER. Sensors strapped to soft tissue wobble at heel strike: the qmt
// recording's thigh gyroscopes read up to 26 rad/s about the thigh's long
// axis (RMS 5.3 rad/s in walking, sign changing every few samples), and on
// the raw rates the least-squares optimum is the thigh's long axis (residual
// 2.4 of 6 rad/s RMS; scipy.optimize.least_squares from 40 random starts
// agrees). lowPassVectors (zero-phase Butterworth, imu/conditioning/Butterworth.h) before
// the fit keeps the segments' motion (gait: fundamental about 1 Hz) and drops
// the wobble; at 3 Hz the optimum is the lateral axis (residual 0.41 rad/s).
//
// SIGN. C is even in j1 and in j2 separately: the fit gives +-j1, +-j2. The
// skeleton fixes the signs (see imu/body/Skeleton.h); here j1 and j2 are returned
// as the solver ends.
#ifndef imu_KneeAxis_h
#define imu_KneeAxis_h

#include <Eigen/Core>

#include <cstddef>
#include <limits>
#include <vector>

namespace imu
{
namespace skeleton
{

/// Result of fitHingeAxes.
struct HingeAxisFit
{
  Eigen::Vector3d j1 = Eigen::Vector3d::UnitZ(); ///< unit axis in sensor-1 axes (sign arbitrary)
  Eigen::Vector3d j2 = Eigen::Vector3d::UnitZ(); ///< unit axis in sensor-2 axes (sign arbitrary)
  double rmsResidual = std::numeric_limits<double>::quiet_NaN(); ///< sqrt(C / samples), rad/s
  double rmsRate =
    std::numeric_limits<double>::quiet_NaN(); ///< RMS of |w1| and |w2| over the used samples, rad/s
  std::size_t samples = 0;                    ///< samples used (after skipping and thinning)
  bool ok = false; ///< false: fewer than 20 usable samples (axes left at z)
};

/// Least-squares hinge axes from paired angular rates (rad/s, each in its
/// sensor's axes); pairs with a non-finite component are skipped.
HingeAxisFit fitHingeAxes(const std::vector<Eigen::Vector3d>& gyro1,
  const std::vector<Eigen::Vector3d>& gyro2, double minRate = 0.2, std::size_t maxSamples = 20000);

/// Result of fitPlanarHingeAxes.
struct PlanarHingeFit : HingeAxisFit
{
  /// Standard error (deg) of each axis' angle in its plane: sqrt(s^2 / (n k)) with s^2 the
  /// residual variance per sample, k the cost's curvature per sample along that angle
  /// (Gauss-Newton), measured from the cost 45 deg away: k = (C45 - C) / (pi/4)^2, and n
  /// the number of independent samples (the used ones, fewer where a low-pass made
  /// neighbours alike: see correlationSamples).
  double sigma1Deg = std::numeric_limits<double>::infinity();
  double sigma2Deg = std::numeric_limits<double>::infinity();
  /// A second valley of the cost 15 deg or more away within twice the best cost: a parent
  /// turning about one axis only fixes j1 up to a cone, which cuts the plane twice.
  bool ambiguous1 = false;
  bool ambiguous2 = false;
  /// The axes at that second valley (coarse grid, 5 deg), NaN without one: the caller
  /// may tell the two apart by other means (the skeleton: the joint's cross-talk).
  Eigen::Vector3d alt1 = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d alt2 = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool determined1 = false; ///< sigma1Deg <= maxSigmaDeg and not ambiguous1
  bool determined2 = false; ///< sigma2Deg <= maxSigmaDeg and not ambiguous2
};

/// The hinge fit above with each axis constrained to the plane perpendicular to a
/// given unit direction (u1, u2, sensor axes: the segments' long axes in the pose,
/// from gravity), so one angle per sensor: j_i = cos(t_i) a_i + sin(t_i) b_i with
/// (a_i, b_i) an orthonormal basis of that plane. Where the free fit has a family of
/// equal-cost axes (a parent that turns about one axis only, or not at all, leaves j1
/// on a cone), the plane picks the flexion axis out of it. Minimised by a grid search
/// over (t1, t2) (5 deg steps over [0, 180) each: the cost is even in each axis),
/// refined twice on finer grids around the best point (hand-written, two parameters).
/// A side is `determined` when its standard error is at most maxSigmaDeg (the residual
/// taken at least 0.005 rad/s RMS, so noise-free data do not claim infinite precision).
/// correlationSamples: over how many consecutive input samples the rates are alike (a
/// low-pass at fc on data at fs: fs / (2 fc); 1: independent samples).
PlanarHingeFit fitPlanarHingeAxes(const std::vector<Eigen::Vector3d>& gyro1,
  const std::vector<Eigen::Vector3d>& gyro2, const Eigen::Vector3d& u1, const Eigen::Vector3d& u2,
  double minRate = 0.2, std::size_t maxSamples = 3000, double maxSigmaDeg = 2.0,
  double correlationSamples = 1.0);

/// Zero-phase low-pass (2nd-order Butterworth forward and backward, so 4th
/// order in magnitude) of each component, per run of finite samples (a run
/// too short for the filter's padding becomes NaN); cutoffHz <= 0 or not
/// below the Nyquist frequency returns the input.
std::vector<Eigen::Vector3d> lowPassVectors(
  const std::vector<Eigen::Vector3d>& v, double samplingFrequencyHz, double cutoffHz);

/// The rotation about e_Y (radians, `angle`) that turns the horizontal part
/// (X, Z) of v onto +Z; v must not be parallel to Y (then the identity).
Eigen::Matrix3d rotationAboutYOntoZ(const Eigen::Vector3d& v, double* angle = nullptr);

} // namespace skeleton
} // namespace imu

#endif
