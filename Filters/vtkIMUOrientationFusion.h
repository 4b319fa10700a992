// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUOrientationFusion
 * @brief   Orientation of every sensor of a trial from its gyroscope,
 *          accelerometer and (optionally) magnetometer.
 *
 * A thin adapter over imu::fusion (Core/include/imu/fusion/Fusion.h and the method
 * headers FusionTrust.h, FusionClassic.h, FusionVQF.h document the methods).
 *
 * Input: a table of the project's data contract (see vtkIMUTableConversion):
 * `time` (s, increasing, non-uniform allowed: every step uses its actual dt)
 * and per tracked point `<point>_ACCEL` (m/s^2), `<point>_GYRO` (rad/s) and
 * optionally `<point>_MAGN` (any unit), all with 3 components.
 *
 * Output: the input plus `<point>_ORNT` per fused point (4 components w, x, y,
 * z: unit quaternion, sensor-to-earth; earth East-North-Up when the
 * magnetometer is used, else z up with the sensor's initial heading 0). An
 * input `<point>_ORNT` is replaced (listed in the field-data string array
 * `OrientationReplaced`). Field data also gets `OrientationMethod` (the method
 * used, imu::fusion::methodName), `<point>_ORNT_MODE` ("9D" or "6D") and the
 * ORNT units in `Units`.
 *
 * Magnetometer per sensor (MagnetometerUse, when UseMagnetometer is on):
 * Always fuses every MAGN; Never none (as UseMagnetometer off); Automatic (the
 * default) decides per sensor from the trial whether its field is the earth's
 * (imu::fusion::checkMagnetometers, imu/fusion/MagnetometerCheck.h): the
 * spread of |m| (MagnetometerMaxNormSpread, relative), the spread of the dip
 * between the field and gravity over the still-ish samples
 * (MagnetometerMaxDipSpread, deg) and the dip's distance from the median dip
 * of the trial's sensors (MagnetometerMaxDipDeviation, deg). A sensor that
 * fails is fused 6D (z up, its own heading) and named in one warning. The
 * field-data string array `MagnetometerUse` (2 components: point, decision)
 * has one tuple per point with MAGN: "used: <figures>" or "not used: <reason>
 * (<figures>)", or why no check was made (Always; a live stream, where the
 * whole trial is not there yet: Automatic uses every MAGN).
 *
 * Method: Default picks the most accurate method for the input: VQF offline
 * (uses the future as well as the past) for a recorded trial, online VQF when
 * the input's field data says it is a live stream (string `LiveStream` = "1").
 *
 * Bad input: a point with ACCEL but no GYRO is skipped with a warning naming
 * it; a point with GYRO but no ACCEL, a signal without 3 components, a missing
 * or non-increasing time column are errors naming the array or row (empty
 * output). Lost samples (NaN in any channel of a row) give NaN rows of ORNT;
 * the estimate holds through the gap and recovers after it.
 *
 * Live stream (field-data string `LiveStream` = "1" with the live table
 * contract's LiveSessionId, LiveFirstSample, LiveSessionSamples): the table
 * is a window of the session that moves forward, and the fusion is
 * incremental. Only online methods run (VQF offline needs the future: asked
 * for explicitly, a warning once per session and online VQF is used). Each
 * point's estimate is a state object carried between updates
 * (imu::fusion::OrientationStream: the batch loops themselves), only the rows
 * whose session sample index is beyond the last processed one are fused, and
 * the ORNT of the rows fused before are copied from the previous output (the
 * cache, one window). So every row equals the batch run over the whole session
 * (bit for bit). The state restarts from row 0 of the window on a new
 * LiveSessionId, changed parameters or points, a window that moved backwards,
 * a gap (samples that left the window unprocessed) or a changed time stamp of
 * the last processed sample (imu::stream::IncrementalTracker). Online VQF
 * waits until the window has two samples with increasing times (its first
 * step); rows not fused yet are NaN and are fused with the next update, and
 * the field-data string `LiveFinalSamples` (session index of the first row
 * that is not final) tells the stages downstream not to carry state over
 * them; an input's own LiveFinalSamples is honoured the same way. Live
 * outputs carry the field-data string `LiveProcessedSamples` (rows fused in
 * this update, per point) and `OrientationLiveUpdate` ("continued" or the
 * reason of the reset). Malformed live fields are an error naming the field; a
 * table flagged LiveStream without any of the three window fields has no place
 * in a session and is fused as a whole (Default: online VQF).
 */
#ifndef vtkIMUOrientationFusion_h
#define vtkIMUOrientationFusion_h

#include "IMUFiltersModule.h" // for export macro
#include "vtkTableAlgorithm.h"

class IMUFILTERS_EXPORT vtkIMUOrientationFusion : public vtkTableAlgorithm
{
public:
  static vtkIMUOrientationFusion* New();
  vtkTypeMacro(vtkIMUOrientationFusion, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Methods
  {
    METHOD_DEFAULT = 0, ///< VQF offline for a recorded trial, VQF online for a live stream
    METHOD_TRUST = 1,   ///< the thesis (Hahn & Marr 2017, ch. III)
    METHOD_MADGWICK = 2,
    METHOD_MAHONY = 3,
    METHOD_VQF = 4,
    METHOD_VQF_OFFLINE = 5
  };

  ///@{
  /// The fusion method (Methods). Default 0 (most accurate for the input).
  vtkSetClampMacro(Method, int, METHOD_DEFAULT, METHOD_VQF_OFFLINE);
  vtkGetMacro(Method, int);
  ///@}

  ///@{
  /// Use `<point>_MAGN` where present (9D, East-North-Up); off: 6D for all
  /// points (z up, heading arbitrary). Default on.
  vtkSetMacro(UseMagnetometer, bool);
  vtkGetMacro(UseMagnetometer, bool);
  vtkBooleanMacro(UseMagnetometer, bool);
  ///@}

  enum MagnetometerUses
  {
    MAGNETOMETER_AUTOMATIC = 0, ///< per sensor from the trial (imu::fusion::checkMagnetometers)
    MAGNETOMETER_ALWAYS = 1,    ///< every MAGN
    MAGNETOMETER_NEVER = 2      ///< 6D for every point
  };

  ///@{
  /// Which sensors' MAGN are fused when UseMagnetometer is on (MagnetometerUses).
  /// Default MAGNETOMETER_AUTOMATIC.
  vtkSetClampMacro(MagnetometerUse, int, MAGNETOMETER_AUTOMATIC, MAGNETOMETER_NEVER);
  vtkGetMacro(MagnetometerUse, int);
  ///@}

  ///@{
  /// Automatic: the largest relative spread of |m| over the trial ((P95 - P5) /
  /// 3.29 / median) of a usable field. Default 0.04.
  vtkSetClampMacro(MagnetometerMaxNormSpread, double, 1e-6, 10.0);
  vtkGetMacro(MagnetometerMaxNormSpread, double);
  ///@}

  ///@{
  /// Automatic: the largest spread of the dip (deg, (P95 - P5) / 3.29 over the
  /// still-ish samples) of a usable field. Default 3.
  vtkSetClampMacro(MagnetometerMaxDipSpread, double, 1e-6, 90.0);
  vtkGetMacro(MagnetometerMaxDipSpread, double);
  ///@}

  ///@{
  /// Automatic: the largest distance (deg) of a sensor's median dip from the
  /// median over the trial's sensors (compared with at least 3 sensors). Default 5.
  vtkSetClampMacro(MagnetometerMaxDipDeviation, double, 1e-6, 180.0);
  vtkGetMacro(MagnetometerMaxDipDeviation, double);
  ///@}

  ///@{
  /// Full-scale rate of the gyroscopes in deg/s (the Trust method's gyroscope
  /// trust is 0.5 there). Default 2000.
  vtkSetClampMacro(GyroFullScale, double, 1e-3, 1e6);
  vtkGetMacro(GyroFullScale, double);
  ///@}

  ///@{
  /// Madgwick's gain beta (rad/s). Default 0.12.
  vtkSetClampMacro(MadgwickBeta, double, 0.0, 100.0);
  vtkGetMacro(MadgwickBeta, double);
  ///@}

  ///@{
  /// Mahony's proportional gain Kp (rad/s). Default 0.7 (imu::fusion::MahonyParams).
  vtkSetClampMacro(MahonyKp, double, 0.0, 1000.0);
  vtkGetMacro(MahonyKp, double);
  ///@}

  ///@{
  /// Mahony's integral (gyroscope bias) gain Ki (rad/s^2); 0 disables it. Default 0.3.
  vtkSetClampMacro(MahonyKi, double, 0.0, 1000.0);
  vtkGetMacro(MahonyKi, double);
  ///@}

  ///@{
  /// VQF: time constant of the accelerometer (inclination) correction, s. Default 3.
  vtkSetClampMacro(VQFTauAcc, double, 1e-3, 1e4);
  vtkGetMacro(VQFTauAcc, double);
  ///@}

  ///@{
  /// VQF: time constant of the magnetometer (heading) correction, s. Default 9.
  vtkSetClampMacro(VQFTauMag, double, 1e-3, 1e4);
  vtkGetMacro(VQFTauMag, double);
  ///@}

  ///@{
  /// VQF: gyroscope-bias estimation at rest. Default on.
  vtkSetMacro(VQFRestBiasEstimation, bool);
  vtkGetMacro(VQFRestBiasEstimation, bool);
  vtkBooleanMacro(VQFRestBiasEstimation, bool);
  ///@}

  ///@{
  /// VQF: gyroscope-bias estimation in motion. Default on.
  vtkSetMacro(VQFMotionBiasEstimation, bool);
  vtkGetMacro(VQFMotionBiasEstimation, bool);
  vtkBooleanMacro(VQFMotionBiasEstimation, bool);
  ///@}

  ///@{
  /// VQF: magnetic-disturbance rejection. Default on.
  vtkSetMacro(VQFMagDisturbanceRejection, bool);
  vtkGetMacro(VQFMagDisturbanceRejection, bool);
  vtkBooleanMacro(VQFMagDisturbanceRejection, bool);
  ///@}

protected:
  vtkIMUOrientationFusion();
  ~vtkIMUOrientationFusion() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Method = METHOD_DEFAULT;
  bool UseMagnetometer = true;
  int MagnetometerUse = MAGNETOMETER_AUTOMATIC;
  double MagnetometerMaxNormSpread = 0.04;
  double MagnetometerMaxDipSpread = 10.0;
  double MagnetometerMaxDipDeviation = 5.0;
  double GyroFullScale = 2000.0;
  double MadgwickBeta = 0.12;
  double MahonyKp = 0.7;
  double MahonyKi = 0.3;
  double VQFTauAcc = 3.0;
  double VQFTauMag = 9.0;
  bool VQFRestBiasEstimation = true;
  bool VQFMotionBiasEstimation = true;
  bool VQFMagDisturbanceRejection = true;

private:
  vtkIMUOrientationFusion(const vtkIMUOrientationFusion&) = delete;
  void operator=(const vtkIMUOrientationFusion&) = delete;
  /// The live (incremental) state, see the class documentation.
  struct vtkInternals;
  vtkInternals* Internals;
};

#endif
