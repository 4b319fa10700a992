// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUVirtualSubject
 * @brief   Simulates a person wearing the thesis's 16 (optionally 17) IMUs.
 *
 * A thin adapter over imu::sim::simulate() (Core/include/imu/sim/VirtualSubject.h,
 * which documents the motion, the frames, the signal and error models). No
 * input; five vtkTable outputs in the project's data contract
 * (Common/vtkIMUTableConversion.h):
 *  0. IMU: `time`, `<point>_ACCEL` (m/s^2), `<point>_GYRO` (rad/s),
 *     `<point>_MAGN` (uT) at SamplingRate; field data carries the metadata
 *     (TrackingSystemName "IMUVirtualSubject", Manufacturer "simulated",
 *     TaskName, the error model) and the true per-sensor errors as double
 *     arrays of one tuple: `<point>_GYRO_BIAS` (3, rad/s at t = 0),
 *     `<point>_ACCEL_BIAS` (3, m/s^2), `<point>_MAGN_HARDIRON` (3, uT),
 *     `<point>_MAGN_SOFTIRON` (9, row-major S of S m + h),
 *     `<point>_MOUNTING_MISALIGNMENT` (4, quaternion w,x,y,z) and
 *     `MagneticFieldEarth` (3, uT, ENU);
 *  1. Orientation: `<point>_ORNT` (w,x,y,z, sensor-to-earth), true;
 *  2. JointAngles: `<joint>_JNTANG` (3 components, degrees; ISB conventions
 *     tabulated in Core/include/imu/body/BodyModel.h);
 *  3. Markers: the 30 optical markers `<marker>_POS` (m) at MarkerRate,
 *     TrackingSystemName "optical";
 *  4. JointCentres: `<landmark>_POS` (m) of the stick figure at SamplingRate.
 * Lengths set to 0 take Winter's anthropometric default for BodyHeight.
 * Task 4 (sensor calibration) simulates the thesis's calibration before the
 * sensors are put on: the IMU and Orientation outputs are those of the
 * sensors on and above a table 1 m in front of the subject, who stands still
 * in the anatomical pose (JointAngles 0, Markers and JointCentres constant);
 * the true sensor errors are the same as in tasks 0-3 for the same seed.
 * Task 5 (walking) starts and ends with 2 s still in the anatomical pose
 * (the N-pose) around Repetitions strides of level walking in the facing
 * direction. Placement, PlacementTilt and SoftTissue move the sensors on
 * their segments (for testing placement-agnostic sensor-to-segment
 * calibrations); MagFloorDisturbance disturbs the field near the floor.
 */
#ifndef vtkIMUVirtualSubject_h
#define vtkIMUVirtualSubject_h

#include "IMUSourcesModule.h" // for export macro
#include "vtkTableAlgorithm.h"

class IMUSOURCES_EXPORT vtkIMUVirtualSubject : public vtkTableAlgorithm
{
public:
  static vtkIMUVirtualSubject* New();
  vtkTypeMacro(vtkIMUVirtualSubject, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Output port numbers.
  enum OutputPorts
  {
    IMU = 0,
    Orientation = 1,
    JointAngles = 2,
    Markers = 3,
    JointCentres = 4
  };

  ///@{
  /// Task: 0 quiet standing, 1 (A) shoulder abduction, 2 (B) elbow flexion,
  /// 3 (C) hip flexion alternating legs, 4 sensor calibration (the sensors
  /// off the body on a table in front of the standing subject: still,
  /// rotated by hand through all directions, still; see the Calibration*
  /// durations and Core/include/imu/sim/VirtualSubject.h), 5 walking (2 s
  /// still in the anatomical pose, Repetitions strides of about 1.1 s /
  /// Speed at 1.2 m/s x Speed, 2 s still). Default 1.
  vtkSetClampMacro(Task, int, 0, 5);
  vtkGetMacro(Task, int);
  ///@}

  ///@{
  /// Task 4 only: seconds still on the table before the rotation (default
  /// 10, gyroscope zero offset), of the rotation through all directions
  /// (default 40, magnetometer; at least 10) and still after it (default 5).
  /// Repetitions and Speed do not apply to task 4.
  vtkSetClampMacro(CalibrationStillBefore, double, 0.0, 600.0);
  vtkGetMacro(CalibrationStillBefore, double);
  vtkSetClampMacro(CalibrationRotation, double, 10.0, 600.0);
  vtkGetMacro(CalibrationRotation, double);
  vtkSetClampMacro(CalibrationStillAfter, double, 0.0, 600.0);
  vtkGetMacro(CalibrationStillAfter, double);
  ///@}

  ///@{
  /// Number of repetitions (task C: in total, alternating legs). Default 10.
  vtkSetClampMacro(Repetitions, int, 0, 1000);
  vtkGetMacro(Repetitions, int);
  ///@}

  ///@{
  /// Speed factor; 1 means about 4 s per repetition. Default 1.
  vtkSetClampMacro(Speed, double, 0.1, 10.0);
  vtkGetMacro(Speed, double);
  ///@}

  ///@{
  /// Seed of every random choice (timing, amplitude, sway, errors, noise). Default 1.
  vtkSetMacro(RandomSeed, int);
  vtkGetMacro(RandomSeed, int);
  ///@}

  ///@{
  /// IMU sampling rate in Hz. Default 60 (the thesis's system).
  vtkSetClampMacro(SamplingRate, double, 1.0, 10000.0);
  vtkGetMacro(SamplingRate, double);
  ///@}

  ///@{
  /// Direction the subject faces, degrees clockwise from North. Default 0.
  vtkSetMacro(HeadingDeg, double);
  vtkGetMacro(HeadingDeg, double);
  ///@}

  ///@{
  /// Adds the optional 17th sensor on the head. Default off.
  vtkSetMacro(IncludeHead, bool);
  vtkGetMacro(IncludeHead, bool);
  vtkBooleanMacro(IncludeHead, bool);
  ///@}

  ///@{
  /// Relative standard deviations of repetition amplitude and duration.
  /// Defaults 0.03 and 0.05.
  vtkSetClampMacro(AmplitudeVariation, double, 0.0, 0.5);
  vtkGetMacro(AmplitudeVariation, double);
  vtkSetClampMacro(TimingVariation, double, 0.0, 0.5);
  vtkGetMacro(TimingVariation, double);
  ///@}

  ///@{
  /// Slight motion of the joints not involved in the task. Default on.
  vtkSetMacro(NaturalMotion, bool);
  vtkGetMacro(NaturalMotion, bool);
  vtkBooleanMacro(NaturalMotion, bool);
  ///@}

  ///@{
  /// Body height in m (default 1.75) and segment lengths in m; a length of 0
  /// (the default) takes Winter's fraction of the height.
  vtkSetClampMacro(BodyHeight, double, 0.5, 2.5);
  vtkGetMacro(BodyHeight, double);
  vtkSetClampMacro(PelvisWidth, double, 0.0, 2.0);
  vtkGetMacro(PelvisWidth, double);
  vtkSetClampMacro(TrunkLength, double, 0.0, 2.0);
  vtkGetMacro(TrunkLength, double);
  vtkSetClampMacro(ShoulderLength, double, 0.0, 2.0);
  vtkGetMacro(ShoulderLength, double);
  vtkSetClampMacro(UpperArmLength, double, 0.0, 2.0);
  vtkGetMacro(UpperArmLength, double);
  vtkSetClampMacro(ForearmLength, double, 0.0, 2.0);
  vtkGetMacro(ForearmLength, double);
  vtkSetClampMacro(HandLength, double, 0.0, 2.0);
  vtkGetMacro(HandLength, double);
  vtkSetClampMacro(ThighLength, double, 0.0, 2.0);
  vtkGetMacro(ThighLength, double);
  vtkSetClampMacro(ShankLength, double, 0.0, 2.0);
  vtkGetMacro(ShankLength, double);
  vtkSetClampMacro(FootLength, double, 0.0, 2.0);
  vtkGetMacro(FootLength, double);
  vtkSetClampMacro(HeadLength, double, 0.0, 2.0);
  vtkGetMacro(HeadLength, double);
  ///@}

  ///@{
  /// True: noiseless, unbiased, unclipped, unquantised signals. Default off.
  vtkSetMacro(IdealSensors, bool);
  vtkGetMacro(IdealSensors, bool);
  vtkBooleanMacro(IdealSensors, bool);
  ///@}

  ///@{
  /// Standard deviation (deg) of the random sensor mounting error. Default 0.
  vtkSetClampMacro(MountingMisalignment, double, 0.0, 45.0);
  vtkGetMacro(MountingMisalignment, double);
  ///@}

  ///@{
  /// Where the sensors sit on their segments: 0 Thesis (the nominal
  /// mounting, default), 1 Front (upper arm, forearm, thigh and shank
  /// sensors on the anterior surface, z = segment +X), 2 Lateral (z =
  /// lateral), 3 Posterior (z = segment -X), 4 Random (anywhere around the
  /// limb, any orientation on the surface). Trunk, scapula, hand, foot and
  /// head sensors keep their surface. With 1-3 each sensor is turned on the
  /// surface by a random quarter turn, with 4 (also the trunk, hand, foot and
  /// head sensors) by a random angle (RandomSeed).
  vtkSetClampMacro(Placement, int, 0, 4);
  vtkGetMacro(Placement, int);
  ///@}

  ///@{
  /// Largest tilt (deg) of a sensor off its surface: uniform in [0,
  /// PlacementTilt] about a random axis in the surface plane. Default 0.
  vtkSetClampMacro(PlacementTilt, double, 0.0, 30.0);
  vtkGetMacro(PlacementTilt, double);
  ///@}

  ///@{
  /// Amplitude (deg) of the soft-tissue wobble of the limb sensors at each
  /// heel strike (walking) or repetition start and end: a damped 14-19 Hz
  /// rotation about the segment's long axis (arms 0.3 of it) and a 0.3 times
  /// smaller rocking; the segments do not move. Default 0 (off).
  vtkSetClampMacro(SoftTissue, double, 0.0, 20.0);
  vtkGetMacro(SoftTissue, double);
  ///@}

  ///@{
  /// Walking only: the still start is a T-pose (2 s), the arms then lowered over 1 s and
  /// 1 s still in the anatomical pose before the strides. Default off.
  vtkSetMacro(TPose, bool);
  vtkGetMacro(TPose, bool);
  vtkBooleanMacro(TPose, bool);
  ///@}

  ///@{
  /// Gyroscope: white noise density (rad/s/sqrt(Hz)), constant bias std
  /// (rad/s), bias random walk (rad/s/sqrt(s)), full scale (rad/s) and LSB
  /// (rad/s); 0 disables each.
  vtkSetClampMacro(GyroNoiseDensity, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(GyroNoiseDensity, double);
  vtkSetClampMacro(GyroBiasStd, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(GyroBiasStd, double);
  vtkSetClampMacro(GyroBiasRandomWalk, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(GyroBiasRandomWalk, double);
  vtkSetClampMacro(GyroFullScale, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(GyroFullScale, double);
  vtkSetClampMacro(GyroLSB, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(GyroLSB, double);
  ///@}

  ///@{
  /// Accelerometer: noise density (m/s^2/sqrt(Hz)), bias std (m/s^2), full
  /// scale (m/s^2) and LSB (m/s^2); 0 disables each.
  vtkSetClampMacro(AccelNoiseDensity, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(AccelNoiseDensity, double);
  vtkSetClampMacro(AccelBiasStd, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(AccelBiasStd, double);
  vtkSetClampMacro(AccelFullScale, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(AccelFullScale, double);
  vtkSetClampMacro(AccelLSB, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(AccelLSB, double);
  ///@}

  ///@{
  /// Magnetometer: hard-iron std (uT), soft-iron std (dimensionless entries
  /// of the symmetric E in S = I + E), per-sample noise std (uT), full scale
  /// (uT) and LSB (uT); 0 disables each.
  vtkSetClampMacro(MagHardIronStd, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MagHardIronStd, double);
  vtkSetClampMacro(MagSoftIronStd, double, 0.0, 0.3);
  vtkGetMacro(MagSoftIronStd, double);
  vtkSetClampMacro(MagNoiseStd, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MagNoiseStd, double);
  vtkSetClampMacro(MagFullScale, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MagFullScale, double);
  vtkSetClampMacro(MagLSB, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MagLSB, double);
  ///@}

  ///@{
  /// Earth's field: horizontal intensity (uT, default 22), inclination (deg
  /// below the horizon, default 62.35, giving (0, 22, -42) uT) and
  /// declination (deg east of North, default 0).
  vtkSetClampMacro(MagneticFieldHorizontal, double, 0.0, 1000.0);
  vtkGetMacro(MagneticFieldHorizontal, double);
  vtkSetClampMacro(MagneticInclination, double, -89.0, 89.0);
  vtkGetMacro(MagneticInclination, double);
  vtkSetMacro(MagneticDeclination, double);
  vtkGetMacro(MagneticDeclination, double);
  ///@}

  ///@{
  /// Local magnetic disturbance: a field (uT, earth frame) added for sensors
  /// closer than MagDisturbanceRadius (m; 0 = all sensors) to
  /// MagDisturbanceCenter (m) while MagDisturbanceStart <= t <
  /// MagDisturbanceEnd (s; End <= Start = the whole trial). Default none.
  vtkSetVector3Macro(MagDisturbance, double);
  vtkGetVector3Macro(MagDisturbance, double);
  vtkSetVector3Macro(MagDisturbanceCenter, double);
  vtkGetVector3Macro(MagDisturbanceCenter, double);
  vtkSetClampMacro(MagDisturbanceRadius, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MagDisturbanceRadius, double);
  vtkSetMacro(MagDisturbanceStart, double);
  vtkGetMacro(MagDisturbanceStart, double);
  vtkSetMacro(MagDisturbanceEnd, double);
  vtkGetMacro(MagDisturbanceEnd, double);
  ///@}

  ///@{
  /// Disturbance near the floor: MagFloorDisturbance (uT, earth frame, its
  /// value at z = 0; default 0 = off) seen at height z as
  /// MagFloorDisturbance / (1 + (z / MagFloorDisturbanceHeight)^3)
  /// (MagFloorDisturbanceHeight in m, default 0.2: the feet see nearly all
  /// of it, the shanks about a quarter, the pelvis and sternum about 1 % and 0.3 %).
  vtkSetVector3Macro(MagFloorDisturbance, double);
  vtkGetVector3Macro(MagFloorDisturbance, double);
  vtkSetClampMacro(MagFloorDisturbanceHeight, double, 0.01, 10.0);
  vtkGetMacro(MagFloorDisturbanceHeight, double);
  ///@}

  ///@{
  /// Optical markers: rate (Hz, default 100), noise std per coordinate (m,
  /// default 0.0002), gaps started per marker and second (default 0) and mean
  /// gap length (s, default 0.2).
  vtkSetClampMacro(MarkerRate, double, 1.0, 10000.0);
  vtkGetMacro(MarkerRate, double);
  vtkSetClampMacro(MarkerNoiseStd, double, 0.0, 1.0);
  vtkGetMacro(MarkerNoiseStd, double);
  vtkSetClampMacro(MarkerGapRate, double, 0.0, 100.0);
  vtkGetMacro(MarkerGapRate, double);
  vtkSetClampMacro(MarkerGapMeanLength, double, 0.001, 100.0);
  vtkGetMacro(MarkerGapMeanLength, double);
  ///@}

protected:
  vtkIMUVirtualSubject();
  ~vtkIMUVirtualSubject() override = default;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Task = 1;
  int Repetitions = 10;
  double Speed = 1.0;
  int RandomSeed = 1;
  double SamplingRate = 60.0;
  double HeadingDeg = 0.0;
  bool IncludeHead = false;
  double AmplitudeVariation = 0.03;
  double TimingVariation = 0.05;
  bool NaturalMotion = true;
  double CalibrationStillBefore = 10.0;
  double CalibrationRotation = 40.0;
  double CalibrationStillAfter = 5.0;

  double BodyHeight = 1.75;
  double PelvisWidth = 0.0;
  double TrunkLength = 0.0;
  double ShoulderLength = 0.0;
  double UpperArmLength = 0.0;
  double ForearmLength = 0.0;
  double HandLength = 0.0;
  double ThighLength = 0.0;
  double ShankLength = 0.0;
  double FootLength = 0.0;
  double HeadLength = 0.0;

  bool IdealSensors = false;
  double MountingMisalignment = 0.0;
  int Placement = 0;
  double PlacementTilt = 0.0;
  double SoftTissue = 0.0;
  bool TPose = false;
  double GyroNoiseDensity = 1.75e-4;
  double GyroBiasStd = 8.7e-3;
  double GyroBiasRandomWalk = 3.0e-5;
  double GyroFullScale = 34.906585039886593; // 2000 deg/s
  double GyroLSB = 1.0652644360316952e-3;    // 2000 deg/s / 32768
  double AccelNoiseDensity = 2.0e-3;
  double AccelBiasStd = 0.05;
  double AccelFullScale = 156.9064;       // 16 g
  double AccelLSB = 4.788403320312500e-3; // 16 g / 32768
  double MagHardIronStd = 10.0;
  double MagSoftIronStd = 0.02;
  double MagNoiseStd = 0.3;
  double MagFullScale = 4900.0;
  double MagLSB = 0.15;
  double MagneticFieldHorizontal = 22.0;
  double MagneticInclination = 62.35;
  double MagneticDeclination = 0.0;
  double MagDisturbance[3] = { 0.0, 0.0, 0.0 };
  double MagDisturbanceCenter[3] = { 0.0, 0.0, 1.0 };
  double MagDisturbanceRadius = 0.0;
  double MagDisturbanceStart = 0.0;
  double MagDisturbanceEnd = 0.0;
  double MagFloorDisturbance[3] = { 0.0, 0.0, 0.0 };
  double MagFloorDisturbanceHeight = 0.2;

  double MarkerRate = 100.0;
  double MarkerNoiseStd = 0.0002;
  double MarkerGapRate = 0.0;
  double MarkerGapMeanLength = 0.2;

private:
  vtkIMUVirtualSubject(const vtkIMUVirtualSubject&) = delete;
  void operator=(const vtkIMUVirtualSubject&) = delete;
};

#endif
