// SPDX-License-Identifier: BSD-3-Clause
// Sensor calibration (Hahn & Marr 2017, ch. V, and beyond): magnetometer hard
// and soft iron, gyroscope zero offset, accelerometer offset and scale.
//
// MODEL AND CORRECTION (per tracked point, sensor axes, contract units):
//   magnetometer   m_corr = S (m - b)        b, m in uT; S 3x3 symmetric
//   gyroscope      w_corr = w - b_g          rad/s
//   accelerometer  a_corr = K (a - b_a)      m/s^2; K 3x3 (diagonal when fitted)
// A raw magnetometer sample of a sensor with soft iron matrix D and hard iron
// offset h is m = D m_true + h, so the ideal parameters are b = h and
// S = D^-1 (times the ratio of the chosen sphere radius to |m_true|).
//
// MAGNETOMETER METHODS (from a recording in which the sensor is turned
// through all directions, the local field being constant):
// - MinMax (the thesis): per axis the minimum and maximum over the recording;
//   b = (min + max) / 2, S = I. Exact for full coverage and no soft iron.
// - Ellipsoid (beyond the thesis): the samples lie on the ellipsoid
//   (m - b)^T S^2 (m - b) = R^2. A general quadric
//     p1 x^2 + p2 y^2 + p3 z^2 + 2 p4 xy + 2 p5 xz + 2 p6 yz
//       + 2 p7 x + 2 p8 y + 2 p9 z + p10 = 0
//   is fitted by algebraic least squares: p = the unit vector minimising
//   |D p|, D the N x 10 design matrix, i.e. the eigenvector of D^T D with the
//   smallest eigenvalue (Eigen's SelfAdjointEigenSolver). The samples are
//   first centred on their mean and divided by their RMS distance from it so
//   that D^T D is well conditioned; the result is mapped back. Writing the
//   quadric as u^T A u + 2 beta^T u + p10 = 0, the centre is c = -A^-1 beta and
//   (u - c)^T (A / k) (u - c) = 1 with k = c^T A c - p10; A / k must be
//   positive definite (else the data do not describe an ellipsoid and the fit
//   is refused). With M = A / k in the original units, S = R M^(1/2), the
//   symmetric positive definite square root (eigen decomposition), which is
//   the unique symmetric correction; a rotation of S cannot be observed from
//   the magnetometer alone. R is FieldMagnitude when given (> 0), else the
//   geometric mean of the semi-axes (so det S = 1: the correction keeps the
//   volume). Fits whose semi-axes differ by more than a factor
//   `maximumAxisRatio` are refused as degenerate (poor coverage).
// - Residual: RMS over samples of |S (m - b)| - R (uT). Coverage: the
//   directions S (m - b) / |.| are binned into an equal-area partition of the
//   unit sphere (`coverageBands` bands of equal height in z — by Archimedes'
//   hat-box theorem equal heights have equal areas — times `coverageSectors`
//   equal longitude sectors); coverage is the fraction of cells visited.
//
// GYROSCOPE: b_g is the mean of the gyroscope over still samples: either the
// first automatically detected still period of at least
// `minimumStillDuration`, or a user time window, which is refused with an
// error when the detector finds motion inside it.
//
// STILL DETECTION: a sample is still when, over the centred moving window of
// `window` seconds (clamped to the analysed range), the mean gyroscope norm
// |w| is below `gyroThreshold` (rad/s; it includes the unknown bias, so the
// threshold must exceed any plausible bias: default 0.1 rad/s = 5.7 deg/s)
// and the standard deviation of the accelerometer norm |a| is below
// `accelThreshold` (m/s^2; default 0.1, several times the noise of a MEMS
// accelerometer at up to a few hundred Hz). A window holding a non-finite
// sample is not still. Without an accelerometer only the gyro criterion is used.
//
// ACCELEROMETER (multi-position): each still period of at least
// `minimumStillDuration` is one position; its mean a_i must have norm g. The
// axis-aligned model K = diag(k), |K (a_i - b_a)| = g (6 unknowns, at least 6
// positions whose directions span 3D) is solved by Gauss-Newton from b_a = 0,
// K = I, with the analytic Jacobian.
#ifndef imu_Calibration_h
#define imu_Calibration_h

#include "imu/base/Error.h"
#include "imu/base/Constants.h"
#include "imu/base/SignalTable.h"

#include <Eigen/Core>

#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace imu
{
namespace calib
{

/// An error of calibration input or data; the message names what went wrong.
class CalibrationError : public imu::Error
{
public:
  using imu::Error::Error;
};

enum class MagnetometerMethod : int
{
  None = 0,
  MinMax = 1,   ///< the thesis: hard iron from per-axis min/max
  Ellipsoid = 2 ///< least-squares ellipsoid: hard and soft iron
};
enum class GyroscopeMethod : int
{
  None = 0,
  AutoStill = 1, ///< mean over the first detected still period
  TimeWindow = 2 ///< mean over a user time window (must be still)
};
enum class AccelerometerMethod : int
{
  None = 0,
  MultiPosition = 1 ///< offset and per-axis scale from several still orientations
};
/// "None", "MinMax", "Ellipsoid" (and the other enums alike).
std::string methodName(MagnetometerMethod m);
std::string methodName(GyroscopeMethod m);
std::string methodName(AccelerometerMethod m);
/// Inverse of methodName; false for an unknown name.
bool parseMethod(const std::string& name, MagnetometerMethod& m);
bool parseMethod(const std::string& name, GyroscopeMethod& m);
bool parseMethod(const std::string& name, AccelerometerMethod& m);

struct MagnetometerCalibration
{
  MagnetometerMethod method = MagnetometerMethod::None;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();     ///< b, uT
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity(); ///< S (dimensionless)
  Eigen::Vector3d minimum = Eigen::Vector3d::Zero();    ///< per-axis minimum of the raw samples, uT
  Eigen::Vector3d maximum = Eigen::Vector3d::Zero();    ///< per-axis maximum, uT
  double fieldMagnitude = 0.0;                          ///< R, uT: |m_corr| of an ideal sample
  double residual = 0.0;   ///< RMS of |m_corr| - R over the samples, uT
  double coverage = 0.0;   ///< fraction of the sphere's cells visited, [0, 1]
  std::size_t samples = 0; ///< samples used
};

struct GyroscopeCalibration
{
  GyroscopeMethod method = GyroscopeMethod::None;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();   ///< b_g, rad/s
  Eigen::Vector3d noiseStd = Eigen::Vector3d::Zero(); ///< per-axis std of the still samples, rad/s
  double windowStart = 0.0;                           ///< s, first still sample used
  double windowEnd = 0.0;                             ///< s, last still sample used
  std::size_t samples = 0;
};

struct AccelerometerCalibration
{
  AccelerometerMethod method = AccelerometerMethod::None;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();     ///< b_a, m/s^2
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity(); ///< K (dimensionless)
  double gravity = kStandardGravity;                    ///< g the positions were fitted to, m/s^2
  double residual = 0.0; ///< RMS of |a_corr| - g over the position means, m/s^2
  int positions = 0;     ///< still positions used
};

/// Everything known about one tracked point's sensor.
struct SensorCalibration
{
  std::string point;
  MagnetometerCalibration magn;
  GyroscopeCalibration gyro;
  AccelerometerCalibration accel;
  std::vector<std::string> warnings; ///< not stored in files
};

/// A calibration: one entry per tracked point.
struct Calibration
{
  std::vector<SensorCalibration> sensors;
  std::string source; ///< free text: where the calibration came from
  const SensorCalibration* find(const std::string& point) const;
};

struct StillOptions
{
  double window = 0.5;          ///< s, centred moving window
  double gyroThreshold = 0.1;   ///< rad/s, on the window mean of |w|
  double accelThreshold = 0.1;  ///< m/s^2, on the window std of |a|
  double minimumDuration = 1.0; ///< s, shortest still period used
};

struct StillDetection
{
  std::vector<unsigned char> still; ///< per sample of the analysed range, 1 = still
  std::vector<double> gyroMeanNorm; ///< per sample: window mean of |w|, rad/s (NaN: invalid window)
  std::vector<double>
    accelNormStd; ///< per sample: window std of |a|, m/s^2 (NaN: invalid; 0 without accel)
  /// Maximal runs [begin, end) of still samples lasting at least
  /// minimumDuration (rows relative to the analysed range's first row).
  std::vector<std::pair<std::size_t, std::size_t>> segments;
  double longestStill = 0.0; ///< s, longest still run of any length
};

/**
 * Still detection over rows [begin, end) of a recording (see the header
 * comment). gyro and accel are row-major N x 3 (accel may be nullptr); fs is
 * the sampling frequency in Hz (> 0). Windows are clamped to [begin, end).
 */
StillDetection detectStill(const double* gyro, const double* accel, std::size_t begin,
  std::size_t end, double fs, const StillOptions& options);

struct MagnetometerOptions
{
  double fieldMagnitude = 0.0;   ///< R in uT; <= 0: automatic (see header)
  int coverageBands = 8;         ///< equal-height z bands of the sphere partition
  int coverageSectors = 16;      ///< longitude sectors
  double minimumCoverage = 0.5;  ///< below: a warning
  double maximumAxisRatio = 3.0; ///< longest / shortest semi-axis accepted by the ellipsoid fit
};

/// Fraction of the cells of the equal-area partition (bands x sectors) hit by
/// the directions of the given vectors (zero or non-finite vectors ignored).
double sphereCoverage(const std::vector<Eigen::Vector3d>& v, int bands, int sectors);

/// The thesis's per-axis min/max centring. Throws CalibrationError on fewer
/// than 2 finite samples.
MagnetometerCalibration fitMinMax(
  const std::vector<Eigen::Vector3d>& m, const MagnetometerOptions& options);

/// Least-squares ellipsoid (see header). Throws CalibrationError when there
/// are fewer than 10 finite samples or the quadric is not an acceptable ellipsoid.
MagnetometerCalibration fitEllipsoid(
  const std::vector<Eigen::Vector3d>& m, const MagnetometerOptions& options);

/// Multi-position accelerometer fit to |K (a_i - b)| = gravity from the
/// still-position means. Throws CalibrationError for fewer than 6 positions,
/// positions that do not span 3D, or no convergence.
AccelerometerCalibration fitAccelerometer(
  const std::vector<Eigen::Vector3d>& means, double gravity = kStandardGravity);

struct Options
{
  MagnetometerMethod magnetometer = MagnetometerMethod::Ellipsoid;
  GyroscopeMethod gyroscope = GyroscopeMethod::AutoStill;
  AccelerometerMethod accelerometer = AccelerometerMethod::None;
  double windowStart = 0.0;          ///< s, GyroscopeMethod::TimeWindow
  double windowEnd = 0.0;            ///< s
  double gravity = kStandardGravity; ///< m/s^2, for the accelerometer fit
  StillOptions still;
  MagnetometerOptions magn;
};

/// Progress in [0, 1].
using ProgressFunction = std::function<void(double)>;
/// The caller's parallel loop: runs body(i) for every i in [0, n), in any order and on any
/// threads, and returns when all are done (the VTK layer passes vtkSMPTools::For; the
/// algorithms stay free of a threading library). Empty: one after another.
using ParallelFor =
  std::function<void(std::size_t n, const std::function<void(std::size_t)>& body)>;

/**
 * Calibrates every tracked point of a calibration recording that has the
 * signals the chosen methods need (<point>_MAGN, <point>_GYRO, <point>_ACCEL).
 * Data problems of one sensor (too few samples, no still period, a degenerate
 * ellipsoid, low coverage) become warnings in that sensor's entry, naming the
 * sensor, and its affected part keeps method None. Errors that concern the
 * request as a whole throw CalibrationError: no time column or sampling
 * frequency, a time window that is empty or in which a sensor moved (the
 * message names the window, the sensor and the measured motion). The sensors are
 * calibrated side by side through `parallel` when given (the same result to the bit:
 * each sensor's arithmetic does not depend on the others), progress is reported on the
 * calling thread.
 */
Calibration calibrate(const SignalTable& recording, const Options& options,
  const ProgressFunction& progress = {}, const ParallelFor& parallel = {});

/// A live session re-calibrates on its rolling window at every update; once the still start
/// (or the calibration rotation) has left the window, a sensor's gyroscope or magnetometer
/// would fall back to uncalibrated. `keepEarlier` keeps, for each sensor of `now` whose
/// gyroscope (magnetometer) was not calibrated this time, the calibration `earlier` found
/// for it in the same session, and drops the "not calibrated" warning that calibration
/// answers; what `now` did calibrate stays (a newer still period refines the bias).
/// Returns the number of sensor signals taken from `earlier`.
std::size_t keepEarlier(Calibration& now, const Calibration& earlier);

/// Applies the calibration in place to the table's ACCEL, GYRO and MAGN
/// signals of every point that has an entry (methods None are skipped).
/// Returns the names of the signals changed.
std::vector<std::string> apply(const Calibration& calibration, SignalTable& table);

/// The calibration as JSON text (see saveJson for the format).
std::string toJson(const Calibration& calibration);
/// Parses JSON text; `where` (usually the file name) prefixes every error,
/// which names the JSON path (e.g. "/sensors/pelvis/MAGN/offset/2") or, for a
/// syntax error, the line and column (1-based) of the last character read,
/// i.e. the end of the offending token. Throws CalibrationError.
Calibration fromJson(const std::string& text, const std::string& where);
/**
 * Writes the calibration to a JSON file:
 * { "format": "IMUMotionCapture calibration", "version": 1, "source": "...",
 *   "sensors": { "<point>": {
 *      "MAGN":  { "method", "unit": "uT", "offset": [3], "matrix": [[3]x3],
 *                 "minimum": [3], "maximum": [3], "fieldMagnitude", "residual",
 *                 "coverage", "samples" },
 *      "GYRO":  { "method", "unit": "rad/s", "offset": [3], "noiseStd": [3],
 *                 "windowStart", "windowEnd", "samples" },
 *      "ACCEL": { "method", "unit": "m/s^2", "offset": [3], "matrix": [[3]x3],
 *                 "gravity", "residual", "positions" } } } }
 * Throws CalibrationError naming the file when it cannot be written.
 */
void saveJson(const Calibration& calibration, const std::string& fileName);
/// Reads a file written by saveJson (errors name the file, see fromJson).
Calibration loadJson(const std::string& fileName);

} // namespace calib
} // namespace imu

#endif
