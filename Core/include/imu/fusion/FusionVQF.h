// SPDX-License-Identifier: BSD-3-Clause
// A VQF-type orientation filter (online and offline), written from the
// published algorithm description of D. Laidig, T. Seel, "VQF: Highly accurate
// IMU orientation estimation with bias estimation and magnetic disturbance
// rejection", Information Fusion 91 (2023) 187-204 (arXiv:2203.17024), not
// from anyone's code. Conventions are those of imu/fusion/Fusion.h.
//
// ONLINE (causal) structure, per sample with step dt:
//  1. Strapdown: qGyr <- qGyr (x) exp((gyr - b) dt / 2), the sensor-to-I
//     orientation in an almost-inertial frame I (drifts only with bias error).
//  2. Inclination: the accelerometer is rotated into I, low-passed there by a
//     2nd-order Butterworth filter with cutoff sqrt(2)/(2 pi tauAcc) (in I the
//     gravity direction is constant, so filtering removes accelerations
//     without lagging the rotation), rotated by qAcc (I -> E6) and qAcc is
//     corrected fully onto the vertical. 6D orientation q6 = qAcc (x) qGyr.
//  3. Heading: the magnetometer in E6 gives the heading disagreement; the
//     heading offset delta (rotation about the vertical, E6 -> ENU) follows it
//     with the first-order gain 1 - exp(-dt/tauMag) (a running mean at the
//     start). Magnetic disturbances are detected from the low-passed field norm
//     and dip angle against a reference; while disturbed the correction is off
//     (for at most magMaxRejectionTime, then slowed by magRejectionFactor). A
//     new field that stays constant (and is seen while moving) for magNewTime
//     becomes the reference (magNewFirstTime for the first one).
//  4. Rest: gyroscope and accelerometer deviate from their low-passed values
//     (restFilterTau) by less than restThGyr / restThAcc for restMinT.
//  5. Gyroscope bias, a 3-state Kalman filter in sensor axes with the
//     continuous-time formulation (measurement information per second, so the
//     behaviour does not depend on the sampling rate). Process noise: the
//     variance grows by biasSigmaInit^2 in biasForgettingTime. At rest the
//     low-passed gyroscope measures b (sigma biasSigmaRest). In motion the
//     inclination correction rate is a measurement of the horizontal part of
//     the bias error rotated into E6; written here as a measurement of b
//     itself (the low-passed product R b^ of the estimate is added back), so
//     the delay of the acc low-pass does not enter a feedback loop (our own
//     formulation; VQF low-passes the rotation matrix in the same way).
//     The estimate is clipped to +-biasClip.
//
// OFFLINE (runVQFOffline): a fixed-interval smoother built from the same steps:
//  a. forward pass (as online) and a backward pass over the time-reversed
//     trial (negated gyroscope), each starting from the other's final bias
//     (a second forward pass is started from the backward pass's bias at t0);
//  b. the two bias estimates are fused per sample by their Kalman variances,
//     giving a bias for every sample that uses past and future;
//  c. strapdown integration with the smoothed bias, the accelerometer in I is
//     low-passed with ZERO PHASE (the Butterworth filter forwards and
//     backwards), then the inclination correction is applied per sample;
//  d. the heading disagreement of the magnetometer in E6 (samples flagged as
//     disturbed by both passes excluded and bridged linearly) is low-passed
//     with zero phase (first-order forwards and backwards, tauMag). Excluded
//     as well, when the trial has 1 s of rest: samples whose dip in E6 (now
//     with the zero-phase inclination) is off the trial's dip at rest by more
//     than magDipRobustK robust standard deviations of the dip at rest (at
//     least magDipRobustFloor), with their neighbours within
//     magMinUndisturbedTime on both sides. The threshold so follows the
//     sensor's own noise (about 2.6 deg on BROAD's sensor) instead of a fixed
//     magDipTh, which a field bent by a nearby magnet passes (BROAD trial 30).
//     Then samples whose heading disagrees with the smoothed one by more than
//     3 robust standard deviations (at least magOutlierFloor) are dropped and
//     the rest smoothed again.
// So no estimate lags the motion and the start of the trial is as good as
// the rest.
#ifndef imu_FusionVQF_h
#define imu_FusionVQF_h

#include "imu/fusion/Fusion.h"

#include <cstddef>

namespace imu
{
namespace fusion
{

/// Parameters. Defaults are physically motivated (see the header comment).
struct VQFParams
{
  double tauAcc = 3.0; ///< s, accelerometer low-pass / inclination correction time constant
  double tauMag = 9.0; ///< s, magnetometer heading correction time constant
  bool restBiasEstEnabled = true;
  bool motionBiasEstEnabled = true;
  bool magDistRejectionEnabled = true;

  // Gyroscope bias estimation
  double biasSigmaInit = 0.5;        ///< deg/s, prior bias std (and the cap of the uncertainty)
  double biasForgettingTime = 100.0; ///< s, time for the uncertainty to grow by biasSigmaInit
  double biasClip = 2.0;             ///< deg/s, largest bias estimate
  double biasSigmaMotion = 0.1;      ///< deg/s, std of the motion bias measurement (over tauAcc)
  double biasSigmaRest = 0.03; ///< deg/s, std of the rest bias measurement (over restFilterTau)

  // Rest detection
  double restMinT = 1.5;      ///< s
  double restFilterTau = 0.5; ///< s
  double restThGyr = 2.0;     ///< deg/s
  double restThAcc = 0.5;     ///< m/s^2

  // Magnetic disturbance detection
  double magCurrentTau = 0.05; ///< s, low-pass of the current norm and dip
  double magRefTau = 20.0;     ///< s, adaptation of the reference norm and dip
  double magNormTh = 0.1;      ///< relative norm deviation regarded as disturbed
  /// deg, dip deviation regarded as disturbed (the earth field's dip is constant in a room; the
  /// inclination estimate is good to about 1 deg, so 7 deg leaves margin and still catches
  /// fields bent by a nearby magnet whose norm stays within magNormTh)
  double magDipTh = 7.0;
  double magNewTime = 20.0;           ///< s, a new constant field is accepted after this
  double magNewFirstTime = 5.0;       ///< s, the same for the first field
  double magNewMinGyr = 20.0;         ///< deg/s, new-field time only counts while rotating
  double magMinUndisturbedTime = 0.5; ///< s, undisturbed this long ends a disturbance
  double magMaxRejectionTime = 60.0;  ///< s, longest full rejection
  double magRejectionFactor = 2.0;    ///< gain divisor after that (and recovery rate)
  /// deg, offline only: smallest heading residual regarded as an outlier
  double magOutlierFloor = 5.0;
  /// offline only: dip outlier test against the trial's own spread at rest, in robust
  /// standard deviations (0: off; 3, the usual outlier bound, as in the heading outlier pass)
  double magDipRobustK = 3.0;
  double magDipRobustFloor = 1.0; ///< deg, offline only: the dip outlier test's smallest threshold
};

/// Online (causal) estimate of every sample.
void runVQF(const Samples& in, const VQFParams& p, double* quatOut);

/// Offline estimate (uses the future as well as the past), see the header comment.
void runVQFOffline(const Samples& in, const VQFParams& p, double* quatOut);

/// The whole state of a VQFStream between two samples, public so that tests,
/// tools and a later pass can inspect (or seed) it. Grouped as the steps of
/// VQFStream::update() use it.
struct VQFState
{
  struct Lp2 ///< one 2nd-order Butterworth low-pass section (coefficients shared)
  {
    double b0 = 0, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
    double dt = -1;
    double tau = 0;
    void design(double dt, double tau);
  };
  // strapdown and inclination
  double QGyr[4] = { 1, 0, 0, 0 };
  double QAcc[4] = { 1, 0, 0, 0 };
  double Delta = 0.0;
  Lp2 AccCoef;
  double AccState[3][2] = {};
  double AccMean[3] = {};
  // rotation matrix R(q6) low-passed (rows 0, 1) and R b^ low-passed (comp. 0, 1)
  double RState[6][2] = {};
  double RMean[6] = {};
  double RbState[2][2] = {};
  double RbMean[2] = {};
  double AccInitN = 0.0; // samples in the running-mean initialisation (0 = filtering)
  bool AccFiltering = false;
  // rest detection
  Lp2 RestCoef;
  double RestGyrState[3][2] = {};
  double RestAccState[3][2] = {};
  double RestGyrLp[3] = {};
  double RestAccLp[3] = {};
  bool RestFilterStarted = false;
  double RestT = 0.0;
  bool RestDetected = false;
  // bias
  double B[3] = {};
  double Pb[3][3] = {};
  // magnetometer
  double MagK = 0.0;
  double MagKDt = -1.0;
  // 1 - exp(-dt/magCurrentTau), 1 - exp(-dt/magRefTau) for the step MagLpDt
  double MagKCur = 0.0, MagKRef = 0.0;
  double MagLpDt = -1.0;
  double MagInitN = 0.0;
  bool MagHeadingStarted = false;
  double MagNormLp = 0.0, MagDipLp = 0.0;
  bool MagLpStarted = false;
  double MagRefNorm = 0.0, MagRefDip = 0.0;
  double MagCandNorm = -1.0, MagCandDip = 0.0, MagCandT = 0.0;
  double MagUndisturbedT = 0.0;
  double MagRejectT = 0.0;
  bool MagDisturbed = false;
  // bookkeeping
  bool Initialized = false;
  bool LastValid = false;
  double Elapsed = 0.0;
  double LastDt = 0.0;
};

/// Streaming form: one sample at a time, state carried. runVQF is this class
/// fed sample by sample (bit-identical results).
class VQFStream
{
public:
  explicit VQFStream(const VQFParams& params = {});

  /// One sample. dt = time since the previous sample (s); mag may be nullptr
  /// (6D). A sample with a non-finite gyroscope or accelerometer value, or
  /// dt not finite and > 0, is skipped (the estimate holds; lastValid() false);
  /// a non-finite magnetometer row only skips the heading correction.
  void update(double dt, const double gyr[3], const double acc[3], const double* mag);

  /// Current estimate (w, x, y, z), sensor-to-earth.
  void quaternion(double q[4]) const;
  /// The 6D estimate (z up, heading of the almost-inertial frame).
  void quaternion6D(double q[4]) const;
  /// Gyroscope bias estimate (rad/s, sensor axes) and its std (rad/s, largest axis).
  void bias(double b[3]) const;
  double biasSigma() const;
  /// Diagonal of the bias covariance ((rad/s)^2).
  void biasVariance(double v[3]) const;
  /// Heading offset (rad) of the 6D frame to East-North-Up.
  double headingOffset() const { return this->S.Delta; }
  bool rest() const { return this->S.RestDetected; }
  bool magDisturbed() const { return this->S.MagDisturbed; }
  /// Time the heading correction has been off (s).
  double magRejectTime() const { return this->S.MagRejectT; }
  bool initialized() const { return this->S.Initialized; }
  bool lastValid() const { return this->S.LastValid; }
  /// Time since the first valid sample (s).
  double elapsed() const { return this->S.Elapsed; }
  const VQFParams& params() const { return this->P; }

  /// Starts the bias estimate (rad/s) with the given std (rad/s), e.g. from
  /// another pass; call before the first update.
  void setBias(const double b[3], double sigma);

  /// The state between two samples (see VQFState).
  const VQFState& state() const { return this->S; }

  /// With false, the magnetometer step detects disturbances as before but does
  /// not follow the heading (headingOffset() stays 0, quaternion() is the 6D
  /// estimate): for a pass that uses only the bias and the disturbance flags,
  /// which the heading does not enter (the offline smoother's passes).
  void setHeadingTracking(bool on) { this->TrackHeading = on; }

private:
  /// update(), step by step, in the order they run. The accelerometer step
  /// gives the bias step what it measured.
  struct Inclination
  {
    double rLp[6];      ///< rows 0, 1 of R(q6), low-passed
    double rbLp[2];     ///< R b^ (components 0, 1), low-passed
    double corrRate[2]; ///< the inclination correction as a rate (rad/s)
  };
  /// 1. strapdown integration of the bias-corrected rate over the step.
  void gyroscopeStep(double dt, const double gyr[3]);
  /// 2. inclination correction from the accelerometer low-passed in I.
  Inclination accelerometerStep(double dt, const double acc[3], bool first);
  /// 3. rest detection on the raw signals; returns |low-passed gyr|^2.
  double restStep(double dt, const double gyr[3], const double acc[3]);
  /// 4. gyroscope bias: continuous-time Kalman filter.
  void biasStep(double dt, const Inclination& inc, bool first);
  /// 5. heading from the magnetometer with disturbance rejection.
  void magnetometerStep(double dt, const double mag[3], double lowPassedGyr2);

  VQFParams P;
  VQFState S;
  bool TrackHeading = true;
};

} // namespace fusion
} // namespace imu

#endif
