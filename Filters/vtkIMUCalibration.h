// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUCalibration
 * @brief   Sensor calibration: magnetometer hard/soft iron, gyroscope zero
 *          offset, accelerometer offset/scale, applied to a trial.
 *
 * A thin adapter over imu::calib (Core/include/imu/conditioning/Calibration.h documents
 * the methods and their mathematics).
 *
 * Inputs (tables of the project's data contract, see vtkIMUTableConversion):
 * - port 0, the trial to correct;
 * - port 1 (optional), a calibration trial: for the magnetometer one in which
 *   the sensors are turned through all directions (thesis ch. V), starting
 *   still for the gyroscope; for the accelerometer several still orientations.
 *
 * Where the calibration comes from, in this order:
 * 1. `CalibrationFile` (JSON, see imu::calib::saveJson) when set: loaded and
 *    applied as it is (the method properties do not matter; port 1 is then
 *    ignored with a warning);
 * 2. else the calibration trial on port 1;
 * 3. else the trial itself (useful for the gyroscope's still start).
 * With `SaveCalibrationFile` set, the calibration used is written there.
 *
 * Correction, per tracked point with an entry: `<point>_MAGN` <- S (m - b),
 * `<point>_GYRO` <- w - b_g, `<point>_ACCEL` <- K (a - b_a) (parts whose method
 * is None are left alone). All other columns and the input's field data pass
 * through. The parameters go into the output's field data, per point:
 * `<point>_MAGN_METHOD` / `_GYRO_METHOD` / `_ACCEL_METHOD` (string) and, when
 * not None, `<point>_MAGN_OFFSET` (3, uT), `<point>_MAGN_MATRIX` (9,
 * row-major S), `<point>_MAGN_FIELD_MAGNITUDE` (uT), `<point>_MAGN_FIT_RESIDUAL`
 * (uT), `<point>_MAGN_COVERAGE` (fraction), `<point>_GYRO_OFFSET` (3, rad/s),
 * `<point>_GYRO_NOISE_STD` (3, rad/s), `<point>_GYRO_WINDOW` (2, s),
 * `<point>_ACCEL_OFFSET` (3, m/s^2), `<point>_ACCEL_MATRIX` (9),
 * `<point>_ACCEL_FIT_RESIDUAL` (m/s^2); and `CalibrationSource` (string).
 *
 * Problems of one sensor (no still period, low coverage, degenerate fit,
 * sensor without calibration) are warnings naming the sensor; a malformed
 * file, a gyroscope window in which a sensor moved, or a bad time column are
 * errors (empty output).
 *
 * Memory and threads: the ACCEL, GYRO and MAGN signals are copied once (corrected in
 * place, then each copied into its output array and freed); every other column is the
 * input's (shallow). The sensors are calibrated side by side on every core
 * (vtkIMUSensorLoop), the same bits as one after another.
 */
#ifndef vtkIMUCalibration_h
#define vtkIMUCalibration_h

#include "IMUFiltersModule.h" // for export macro
#include "vtkTableAlgorithm.h"

#include <memory>
#include <set>
#include <string>

namespace imu
{
namespace calib
{
struct Calibration;
}
}

class IMUFILTERS_EXPORT vtkIMUCalibration : public vtkTableAlgorithm
{
public:
  static vtkIMUCalibration* New();
  vtkTypeMacro(vtkIMUCalibration, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum MagnetometerMethods
  {
    MAGNETOMETER_NONE = 0,
    MAGNETOMETER_MINMAX = 1,
    MAGNETOMETER_ELLIPSOID = 2
  };
  enum GyroscopeMethods
  {
    GYROSCOPE_NONE = 0,
    GYROSCOPE_AUTO_STILL = 1,
    GYROSCOPE_TIME_WINDOW = 2
  };
  enum AccelerometerMethods
  {
    ACCELEROMETER_NONE = 0,
    ACCELEROMETER_MULTI_POSITION = 1
  };

  /// Connects the optional calibration trial (port 1).
  void SetCalibrationConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }

  ///@{
  /// Magnetometer method: 0 None, 1 MinMax (the thesis: hard iron from
  /// per-axis min/max), 2 Ellipsoid (hard and soft iron). Default 2.
  vtkSetClampMacro(MagnetometerMethod, int, 0, 2);
  vtkGetMacro(MagnetometerMethod, int);
  ///@}

  ///@{
  /// Radius of the corrected sphere in uT (the local field magnitude);
  /// <= 0: automatic (Ellipsoid: det S = 1; MinMax: mean |m - b|). Default 0.
  vtkSetMacro(FieldMagnitude, double);
  vtkGetMacro(FieldMagnitude, double);
  ///@}

  ///@{
  /// Coverage of the sphere (fraction of 128 equal-area cells visited) below
  /// which a warning is given. Default 0.5.
  vtkSetClampMacro(MinimumCoverage, double, 0.0, 1.0);
  vtkGetMacro(MinimumCoverage, double);
  ///@}

  ///@{
  /// Gyroscope bias: 0 None, 1 AutoStill (mean over the first detected still
  /// period), 2 TimeWindow (mean over GyroscopeWindow, refused when the
  /// sensor moved in it). Default 1.
  vtkSetClampMacro(GyroscopeBias, int, 0, 2);
  vtkGetMacro(GyroscopeBias, int);
  ///@}

  ///@{
  /// Start and end (s) of the gyroscope-bias window. Default 0, 2.
  vtkSetVector2Macro(GyroscopeWindow, double);
  vtkGetVector2Macro(GyroscopeWindow, double);
  ///@}

  ///@{
  /// Accelerometer: 0 None, 1 MultiPosition (offset and per-axis scale from
  /// the still periods of the calibration trial). Default 0.
  vtkSetClampMacro(Accelerometer, int, 0, 1);
  vtkGetMacro(Accelerometer, int);
  ///@}

  ///@{
  /// Still detection: centred moving window (s). Default 0.5.
  vtkSetClampMacro(StillWindow, double, 0.0, 60.0);
  vtkGetMacro(StillWindow, double);
  ///@}

  ///@{
  /// Still when the window mean of the gyroscope norm is below this (rad/s).
  /// Default 0.1.
  vtkSetClampMacro(GyroscopeThreshold, double, 0.0, 100.0);
  vtkGetMacro(GyroscopeThreshold, double);
  ///@}

  ///@{
  /// ... and the window std of the accelerometer norm below this (m/s^2).
  /// Default 0.1.
  vtkSetClampMacro(AccelerometerThreshold, double, 0.0, 100.0);
  vtkGetMacro(AccelerometerThreshold, double);
  ///@}

  ///@{
  /// Shortest still period used (s). Default 1.
  vtkSetClampMacro(MinimumStillDuration, double, 0.0, 3600.0);
  vtkGetMacro(MinimumStillDuration, double);
  ///@}

  ///@{
  /// Gravity for the accelerometer fit (m/s^2). Default 9.80665.
  vtkSetClampMacro(Gravity, double, 0.1, 100.0);
  vtkGetMacro(Gravity, double);
  ///@}

  ///@{
  /// JSON calibration file to load instead of computing one. Default empty.
  vtkSetStdStringFromCharMacro(CalibrationFile);
  vtkGetCharFromStdStringMacro(CalibrationFile);
  ///@}

  ///@{
  /// JSON file to write the calibration used to. Default empty (none).
  vtkSetStdStringFromCharMacro(SaveCalibrationFile);
  vtkGetCharFromStdStringMacro(SaveCalibrationFile);
  ///@}

protected:
  vtkIMUCalibration();
  ~vtkIMUCalibration() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int MagnetometerMethod = MAGNETOMETER_ELLIPSOID;
  double FieldMagnitude = 0.0;
  double MinimumCoverage = 0.5;
  int GyroscopeBias = GYROSCOPE_AUTO_STILL;
  double GyroscopeWindow[2] = { 0.0, 2.0 };
  int Accelerometer = ACCELEROMETER_NONE;
  double StillWindow = 0.5;
  double GyroscopeThreshold = 0.1;
  double AccelerometerThreshold = 0.1;
  double MinimumStillDuration = 1.0;
  double Gravity = 9.80665;
  std::string CalibrationFile;
  std::string SaveCalibrationFile;
  /// The live session whose warnings were said, and their kinds (imu::text::withoutNumbers
  /// of each summary line without its sensor names): each is said once per session.
  std::string LiveWarningSession;
  /// The live session's calibration so far (kept where a later window fails, keepEarlier).
  std::string LiveCalibrationSession;
  std::unique_ptr<imu::calib::Calibration> LiveCalibration;
  std::set<std::string> LiveWarningsSaid;

private:
  vtkIMUCalibration(const vtkIMUCalibration&) = delete;
  void operator=(const vtkIMUCalibration&) = delete;
};

#endif
