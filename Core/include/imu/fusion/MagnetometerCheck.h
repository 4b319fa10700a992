// SPDX-License-Identifier: BSD-3-Clause
// Is a sensor's magnetometer usable over a trial? (issue 13)
//
// A magnetometer gives the heading only where the field it measures is the
// earth's (or at least one constant field): then, over the whole trial, the
// field's magnitude |m| is constant and so is its dip, the angle between the
// field and the horizontal plane (the plane normal to gravity). A sensor near
// steel (a foot over a reinforced floor, a hand near a desk) moves through a
// field that changes from place to place; its |m| and dip change with it and
// fusing its magnetometer turns the heading (and with some methods the
// inclination) wrong. checkMagnetometer() measures both over the trial:
//
// - norm: |m| of every usable sample (finite gyroscope, accelerometer and
//   field, |m| > 0); its median and its relative spread
//   (P95 - P5) / 3.29 / median: the standard deviation for normally
//   distributed values, robust to a few spikes, but not blind to a disturbance
//   that lasts more than 5 % of the trial (a median absolute deviation would
//   be, up to half of it);
// - dip: asin(-(m . a) / (|m| |a|)) in degrees (positive when the field points
//   below the horizon, as in the northern hemisphere) over the still-ish
//   samples only, where the accelerometer is gravity: |w| <= stillGyro and
//   | |a| / g - 1 | <= stillAcc; its median and spread (P95 - P5) / 3.29.
//   With fewer than minStillSamples still samples the dip is not judged.
//
// A field that is disturbed but constant (a foot standing still over steel)
// passes both: its norm and dip are steady, only not the earth's. All sensors
// of a trial are in the same room, though, so their dips agree where the field
// is the earth's: checkMagnetometers() also compares each sensor's median dip
// with the median over the sensors (when at least minSensorsForComparison have
// a judged dip) and rejects a sensor more than maxDipDeviation away. (The norms
// are not compared: a calibration may scale each sensor to its own unit.)
//
// usable = norm spread <= maxNormSpread and (dip not judged or dip spread <=
// maxDipSpread) and (not compared or dip deviation <= maxDipDeviation).
// Defaults 4 %, 10 deg and 5 deg, between what a field that is the earth's
// gives and what a disturbed one gives (Benchmarks/magnetometer_check.cpp):
// - the virtual subject, calibrated sensors (0.3 uT noise) in the earth's
//   field: norm spread <= 0.7 %, dip spread <= 1.2 deg, dips within 1.6 deg
//   of each other; with 40 uT within 0.35 m of a point below the floor, the
//   feet lifted in task C: 7.5 % (and a 6.8 deg dip spread for the foot that
//   leaves the floor more often), their dips 20 deg from the others';
// - the BROAD trials (one real sensor in a lab): without a magnet 1.9-2.3 %
//   and 1.0-2.0 deg; the magnet attached to the sensor (trial 33) 18.3 %; the
//   stationary magnet (trial 30) disturbs too few samples to show (1.8 %):
//   VQF's per-sample rejection is the remedy there.
// An uncalibrated sensor (the virtual subject's 10 uT hard iron against a
// 47 uT field) mostly fails the dip comparison (dips from 45 to 82 deg): its
// heading would be wrong by tens of degrees; calibrate it (IMUCalibration).
// The dip spread's 10 deg: in walking, the swinging arms' still-ish samples are not
// free of acceleration, so a clean field reads up to 8.0 deg there (upper arms and a
// forearm at 3.1-8.0 deg, Benchmarks/bench_placement.py seed 1; at 3 deg they fell to 6D
// and lost their shared heading); the disturbed feet are caught by the dip comparison.
// VQF rejects disturbed samples itself; this check decides for the whole
// trial and is the remedy for a sensor that is disturbed all the time.
#ifndef imu_MagnetometerCheck_h
#define imu_MagnetometerCheck_h

#include "imu/fusion/Fusion.h"

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace imu
{
namespace fusion
{

struct MagnetometerCheckParams
{
  double maxNormSpread = 0.04;      ///< relative spread of |m| above which the field is unusable
  double maxDipSpread = 10.0;       ///< deg, spread of the dip above which the field is unusable
  double stillGyro = 0.5;           ///< rad/s: a sample is still-ish at |w| <= this ...
  double stillAcc = 0.03;           ///< ... and | |a| / g - 1 | <= this
  std::size_t minStillSamples = 20; ///< fewer still samples: the dip is not judged
  double maxDipDeviation = 5.0;     ///< deg from the median dip over the sensors
  std::size_t minSensorsForComparison = 3; ///< fewer sensors with a judged dip: not compared
};

struct MagnetometerCheck
{
  bool usable = false;
  std::size_t samples = 0;      ///< usable samples with a field (|m| > 0)
  std::size_t stillSamples = 0; ///< of those, the still-ish ones (the dip's samples)
  double normMedian = std::numeric_limits<double>::quiet_NaN(); ///< the field's unit
  double normSpread = std::numeric_limits<double>::quiet_NaN(); ///< relative (0.01 = 1 %)
  double dipMedianDeg = std::numeric_limits<double>::quiet_NaN();
  double dipSpreadDeg = std::numeric_limits<double>::quiet_NaN(); ///< NaN: not judged
  /// The median dip over the trial's sensors and this sensor's distance from
  /// it (deg); NaN when not compared (checkMagnetometers only).
  double referenceDipDeg = std::numeric_limits<double>::quiet_NaN();
  double dipDeviationDeg = std::numeric_limits<double>::quiet_NaN();
  /// Why the field is not usable (empty when it is), e.g.
  /// "field norm spread 14.2 % > 4 %".
  std::string reason;
  /// The figures in one line, e.g. "|m| median 47.2, spread 0.7 %; dip 62.4 deg,
  /// spread 0.9 deg over 812 still samples of 3000".
  std::string figures() const;
};

/**
 * The check above over one sensor's trial. Throws std::invalid_argument for
 * bad samples (validate()), for a missing magnetometer (s.mag == nullptr) and
 * for thresholds that are not positive.
 */
MagnetometerCheck checkMagnetometer(const Samples& s, const MagnetometerCheckParams& p = {});

/**
 * The comparison of the dips across the sensors of one trial (above), on the
 * results of checkMagnetometer(): sets referenceDipDeg and dipDeviationDeg
 * and rejects the sensors too far from the median (when at least
 * minSensorsForComparison have a judged dip).
 */
void compareDips(std::vector<MagnetometerCheck>& checks, const MagnetometerCheckParams& p = {});

/**
 * checkMagnetometer() of every sensor of one trial, then compareDips(). Same
 * errors as checkMagnetometer().
 */
std::vector<MagnetometerCheck> checkMagnetometers(
  const std::vector<Samples>& sensors, const MagnetometerCheckParams& p = {});

} // namespace fusion
} // namespace imu

#endif
