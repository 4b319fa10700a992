// SPDX-License-Identifier: BSD-3-Clause
// The virtual subject: a person wearing the thesis's 16 IMUs (optionally a
// 17th on the head) performing the thesis's tasks (Hahn & Marr 2017, ch. VI),
// with physically consistent sensor signals, ground truth and optical markers.
//
// Frames, segment chain, sensor mounting, default lengths and joint-angle
// conventions are those of imu/body/BodyModel.h (read its header comment); in
// short: earth East-North-Up, gravity (0, 0, -9.80665) m/s^2, segment frames
// ISB (X anterior, Y superior/proximal, Z right), quaternions scalar-first
// sensor-to-earth.
//
// MOTION. Every task but 4 and 5 starts and ends in the anatomical pose with a clap:
//   2 s still, clap (0.8 s), 1 s still, repetitions, 1 s still, clap, 2 s still.
// A clap is a quick bilateral shoulder flexion (plane of elevation 100 deg,
// elevation 40 deg, internal rotation 30 deg) with 90 deg elbow flexion that
// brings the hands together in front of the chest and back; it is the spike in
// the elbow and shoulder angles the thesis synchronises on. Tasks:
//   0 quiet standing: Repetitions x 4 s / Speed of standing (between the
//     claps) with postural sway over the whole trial (inverted pendulum about
//     the ankles, forward and sideways, sums of three sines 0.1-0.55 Hz, about
//     0.5 deg), feet flat on the floor;
//   1 (A) bilateral shoulder abduction/adduction to 90 deg in the frontal plane;
//   2 (B) bilateral elbow flexion/extension to 90 deg;
//   3 (C) hip flexion/extension to 90 deg with knee flexion to 90 deg,
//     alternating legs, right first (Repetitions = total, so 10 = 5 per leg);
//   4 sensor calibration (see SENSOR CALIBRATION below; no claps);
//   5 walking (see WALKING below; no claps).
// One repetition lasts 4 s / Speed (42 % out, 8 % hold, 42 % back, 8 % rest),
// each varied by RandomSeed-driven amplitude (relative std
// `amplitudeVariation`, clamped to +-15 %) and duration (`timingVariation`,
// clamped to +-30 %). Profiles are the 7th-order smooth step
// 35u^4 - 84u^5 + 70u^6 - 20u^7 (zero velocity, acceleration and jerk at both
// ends, so the pose is C3 in time). With `naturalMotion` the other joints move
// slightly with the task (A: 6 deg elbow flexion; B: 5 deg shoulder flexion;
// C: 3 deg trunk extension and 15 deg plantar flexion of the lifted foot). The
// scapulae always elevate with the arm (0.12 deg per deg of humeral
// elevation). The pelvis is fixed in space except in quiet standing; still
// phases are exactly still.
//
// SIGNALS (noiseless parts). For sensor rotation R (sensor-to-earth) and
// sensor position p (earth):
//   gyroscope      omega = vee(R^T dR/dt)         (so dq/dt = 1/2 q (x) (0, omega))
//   accelerometer  f = R^T (d^2p/dt^2 - g)        (specific force)
//   magnetometer   m = R^T (m_earth + disturbance)
// The derivatives are 5-point central differences of the analytic pose at a
// step of h = 1 ms (error O(h^4); measured against the analytic rates of
// task B: below 1e-8 rad/s and 1e-6 m/s^2), not finite differences of the
// output samples, so the signals are exact to well below any sensor noise at
// every sampling rate.
//
// SENSOR ERRORS (per sensor, RandomSeed-driven; IdealSensors disables all):
//   gyro   = omega + b_g(t) + n_g,   b_g(0) ~ N(0, gyroBiasStd) per axis,
//            b_g random walk with gyroBiasRandomWalk (rad/s/sqrt(s)),
//            n_g white with per-sample std gyroNoiseDensity * sqrt(fs);
//   accel  = f + b_a + n_a,          b_a ~ N(0, accelBiasStd), n_a like n_g;
//   magn   = S m + h + n_m,          S = I + E, E symmetric with entries
//            ~ N(0, magSoftIronStd), h ~ N(0, magHardIronStd), n_m per-sample
//            std magNoiseStd (uT);
// then each channel saturates at +-FullScale and is quantised to multiples of
// LSB (a value <= 0 disables either). The truth (b_g(0), b_a, h, S, mounting
// misalignment) is in Result::truth. The local magnetic disturbance (earth
// frame vector, uT) is added to the field seen by sensors within `radius` of
// `centre` (radius <= 0: all sensors) while start <= t < end (end <= start:
// the whole trial); it is part of the environment, so IdealSensors keeps it.
// MountingMisalignmentDeg rotates each sensor on its segment about a random
// axis by |N(0, std)| degrees (also kept with IdealSensors).
//
// SENSOR CALIBRATION (task 4; thesis ch. V: before the sensors are put on
// the body, the magnetometers are calibrated by "rotating all the IMUs ... in
// random motions such that all axes can read all directions", the gyroscope
// zero offset by "the average of the data of the stationary IMUs"). The
// subject stands still in the anatomical pose the whole trial (joint angles
// 0, markers and joint centres constant) while the 16 (17) sensors, off the
// body, lie on a table in front of them: a grid of 4 columns (along the
// subject's right) 8 cm apart, rows 8 cm apart going away from the subject,
// centred 1 m in front of the subject's position at 0.75 m height. Each lies
// flat on a random face with its axes along the grid (RandomSeed stream 5).
// Timeline (Options::calibration): still for stillBefore (default 10 s),
// rotation for `rotation` (default 40 s), still for stillAfter (default 5 s);
// duration = their sum; repetitionsBegin/End() bound the rotation. Repetitions,
// Speed, Amplitude/TimingVariation and NaturalMotion have no effect.
// The rotation of sensor i (sensor-to-earth R = E(t) R_rest) is hand-written:
//   E = Rz(psi0 + psi) Ry(theta) Rz(chi) Rz(-psi0)    (earth-frame axes)
// a spin chi about the sensor axis that was up, n whole turns (n from a
// random rate in [2.2, 2.5] rad/s, random sign), while that spin axis tips
// over through a full turn theta = 2 pi u + 0.25 sin(4 pi u) (slower where it
// is horizontal) about a horizontal axis Rz(psi0) y. The tipping plane is the
// vertical plane of the earth's field, turned by a random +-15 deg, so the
// spin axis passes (nearly) through gravity, the field and their opposites:
// the directions of gravity and of the field in sensor axes each spiral over
// the whole sphere and every axis reads nearly +-|g| and +-|m| (what the
// thesis's min/max magnetometer calibration needs; with 40 s, >= 80 % of the
// cells of an equal-area 8 x 16 partition for every sensor, measured by the
// tests). u = tau / tau_end runs through the rotation on a warped clock tau
// whose rate ramps 0 -> 1 -> 0 with the 7th-order smooth step over
// min(2 s, rotation / 4) at both ends (so the motion is C3 and starts and
// stops at rest). Three random harmonics (whole periods of tau_end) on each of
// chi, psi and theta make the motion irregular and vanish at both ends, so the
// sensor ends exactly as it started, flat on the same face. The bound
// |omega| <= |chi'| + |theta'| + |psi'| is kept <= 3 rad/s (hand rotation). The sensor is lifted 15
// cm off its place with the same ramp and wanders a little (three sines of up to 2 cm per axis)
// while rotating. Sensor errors, drift and noise are as in every task and the truth (Result::truth)
// is the same per seed for every task (a calibration from task 4 applies to tasks 0-3 of the same
// seed); the mounting misalignment has no effect off the body (its truth is still reported). The
// magnetic disturbance acts by the sensors' actual positions on and above the table. Orientation
// output: the sensors' true orientations.
//
// WALKING (task 5). 2 s still in the anatomical pose (the N-pose of a
// sensor-to-segment calibration), Repetitions strides of T = 1.1 s / Speed,
// 2 s still; duration 4 s + Repetitions T; repetitionsBegin/End() bound the
// strides (with Options::tPose the start is 2 s still in a T-pose: both
// upper arms abducted 90 deg in the frontal plane about the body's X, palms
// down, elbows straight; then the arms lowered over 1 s (smoothStep7) and 1 s
// still in the anatomical pose, so everything below starts 2 s later);
// strides; phases() holds one Repetition per stride (start, up = T). The
// gait phase of the right leg is c = (t - 2 s) / T (0 at each right heel
// strike), the left leg's c + 1/2. Every gait quantity is b(t) x its curve,
// b = S(c) (1 - S(c - Repetitions + 1)) with S = smoothStep7: in over the first
// stride, out over the last (C3 in time; b = 0 and the pose exactly
// anatomical outside the strides). Curves (deg, clinical signs of
// body/BodyModel.h):
//   hip flexion, knee flexion, ankle dorsiflexion: six-harmonic Fourier
//     series fitted to normative adult curves (Winter 1991, Perry & Burnfield
//     2010; key points and coefficients in VirtualSubject.cpp): hip -9.8 (53 %
//     of the cycle) .. 29.8 (89 %); knee 4.5 at heel strike, loading-response
//     peak 16.1 (13 %), 4.6 in mid-stance (39 %), swing peak 59.2 (72 %);
//     ankle -13.0 (66 %) .. 9.7 (48 %);
//   hip abduction -5 cos(2 pi (c - 0.17)) (adduction in stance), internal
//     rotation 4 cos(2 pi (c - 0.2));
//   shoulder flexion (about the segment Z, relative to the thorax) 3 - 16
//     cos(2 pi c), elbow flexion 22 - 7.5 cos(2 pi c): each arm swings
//     forward while its leg is behind;
//   pelvis (relative to the body frame) rotY(4 cos(2 pi c)) rotX(-3 sin(2 pi
//     c)) rotZ(-(10 + 1.5 cos(4 pi c))): rotation (right side forward at the
//     right heel strike), obliquity (the swing side drops), anterior tilt
//     (a mean 10 deg: the normative hip angles are relative to the tilted
//     pelvis); thorax relative to the pelvis rotZ(tilt) rotX(-0.8 obliquity)
//     rotY(-1.6 rotation) (upright, counter-rotating), head relative to the
//     thorax rotY(0.6 rotation) (facing forward); scapulae, hands still;
//   pelvis position: forward in the facing direction by the integral of
//     1.2 m/s x Speed x b (exact: Gauss-Legendre on each stride's
//     polynomial), 2 cm x b sin(2 pi c) to the right, and b (h0 + h1 cos(4 pi
//     c) + h2 sin(4 pi c)) vertically, the mean and second harmonic of the
//     height that puts the lowest heel or toe-tip sole point of the two feet
//     on the floor (fitted at construction over 240 samples of a cycle; about
//     2.3 cm peak to peak, lowest at the double supports).
// The feet do not make exact floor contacts: at full amplitude the lower
// foot's lowest sole point stays within 1.2 cm of the floor (measured by the
// tests; it slides a little), the swing toe may graze it, and in the blended
// first and last strides the heel and toe markers reach 2.5 cm below it; no
// ground reaction is modelled. Amplitude/TimingVariation and NaturalMotion
// have no effect.
//
// SENSOR PLACEMENT (Options::placement, placementTiltDeg; RandomSeed stream
// 6, five numbers per sensor whatever the options). Limb segments are the
// upper arms, forearms, thighs and shanks (long axis Y, the bone line the
// segment's Y axis); the others (pelvis, thorax, scapulae, hands, feet, head)
// keep their nominal surface and site in every placement.
//   Thesis:    body::sensorMounting and body::sensorSite (limb sensors lateral).
//   Front:     limb sensor z = +X (anterior), Lateral: z = lateral (-Z left,
//              +Z right), Posterior: z = -X; x = -Y (distal) before the turn
//              below; site (0, y0, 0) + r z with y0 and r = |z0| of the nominal
//              site (the same height and skin depth).
//   Random:    limb sensor z = rotY(phi) X, phi uniform in [0, 2 pi) (anywhere
//              around the limb), site as above.
// Then the sensor turns about its z (the surface normal): Front, Lateral,
// Posterior by a random quarter turn (x distal, across, proximal, across);
// Random by a uniform angle in [0, 2 pi) (every segment). Then it tilts by
// theta uniform in [0, placementTiltDeg] about the axis cos(a) x + sin(a) y
// (a uniform; in the surface plane), so the angle between z and the surface
// normal is theta; then MountingMisalignmentDeg as before (about the sensor's
// axes). sensorAxes(i) is the result, sensorSite(i) the site, sensorNormal(i)
// the normal; SensorTruth::misalignment = sensorMounting^T sensorAxes
// (actual = nominal x misalignment, relative to the thesis's mounting).
// Thesis without tilt keeps the nominal axes bit for bit.
//
// SOFT TISSUE (Options::softTissueDeg = A; 0 = off). Excitations: walking the
// heel strikes (right at c = 0, 1, ..., left at c = 1/2, 3/2, ..., each with
// the factor b at that time), the other tasks 1-3 each repetition's start and
// end (factor 1; none for quiet standing and task 4). Each limb sensor turns
// on its segment by W = rotY(alpha) R(tangent, beta), tangent = Y x normal:
//   alpha = A k sum_e b_e E(t - t_e) sin(2 pi f (t - t_e)) / P_f,
//   beta  = 0.3 A k sum_e b_e E(t - t_e) cos(2 pi f (t - t_e)) / P_f,
//   E(s) = (1 - exp(-s / 10 ms))^6 exp(-s / 50 ms) for s > 0 (0 before: the
//   onset is C5; E peaks at 34 ms), P_f the peak of E(s) |sin(2 pi f s)| (so
//   one excitation turns the sensor by exactly A k about the long axis);
// thigh f = 16 Hz, shank 19 Hz (k = 1, excited by the heel strikes of their
// side), upper arm 14 Hz, forearm 17 Hz (k = 0.3, by every heel strike).
// The sensor's rotation is R_segment W sensorAxes and its position the
// segment point W sensorSite (it slides around the bone line and rocks about
// itself); the segments, joint angles, joint centres and markers are
// unchanged, the gyroscope, accelerometer, magnetometer and orientation
// include it. At h = 1 ms the 5-point differences are exact to 3e-4 of the
// wobble's acceleration (measured by the tests).
//
// FLOOR DISTURBANCE. MagneticEnvironment::floorDisturbance d (uT, earth frame)
// adds d / (1 + (max(z, 0) / floorDisturbanceHeight)^3) at height z (any
// task, always on; with the default height 0.2 m the feet see about 96 % of
// d, the shanks 25 %, the thighs 2 %, the pelvis 1 %, the sternum 0.3 %).
//
// Same options and seed give identical output.
#ifndef imu_VirtualSubject_h
#define imu_VirtualSubject_h

#include "imu/base/Constants.h"
#include "imu/body/BodyModel.h"
#include "imu/base/SignalTable.h"

#include <Eigen/Geometry>

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace imu
{
namespace sim
{

/// The thesis's tasks (ch. VI) plus quiet standing.
enum class Task : int
{
  QuietStanding = 0,
  ShoulderAbduction = 1, ///< task A
  ElbowFlexion = 2,      ///< task B
  HipFlexion = 3,        ///< task C
  SensorCalibration = 4, ///< off the body: still, rotated, still (thesis ch. V)
  Walking = 5            ///< level walking, Repetitions strides (see WALKING)
};
/// "QuietStanding", "ShoulderAbduction", "ElbowFlexion", "HipFlexion",
/// "SensorCalibration", "Walking".
std::string taskName(Task t);

/// Where the sensors sit on their segments (see SENSOR PLACEMENT).
enum class Placement : int
{
  Thesis = 0,    ///< the nominal mounting of body::sensorMounting
  Front = 1,     ///< limb sensors on the anterior surface (z = segment +X)
  Lateral = 2,   ///< limb sensors on the lateral surface (z = lateral)
  Posterior = 3, ///< limb sensors on the back of the limb (z = segment -X)
  Random = 4     ///< anywhere around the limb, any in-plane orientation
};
/// "Thesis", "Front", "Lateral", "Posterior", "Random".
std::string placementName(Placement p);

constexpr double kGravity = kStandardGravity; ///< m/s^2 (imu/base/Constants.h)

/// Body dimensions; a length <= 0 takes Winter's default for the height.
struct BodyDimensions
{
  double height = 1.75;
  double pelvisWidth = 0.0;
  double trunk = 0.0;
  double shoulder = 0.0;
  double upperArm = 0.0;
  double forearm = 0.0;
  double hand = 0.0;
  double thigh = 0.0;
  double shank = 0.0;
  double foot = 0.0;
  double head = 0.0;
};
/// Winter's lengths for the height with the given overrides applied.
body::SegmentLengths resolveLengths(const BodyDimensions& d);

/// Sensor error model. Defaults: a typical consumer 9-axis MEMS IMU
/// (MPU-9250-class: 16-bit, +-2000 deg/s, +-16 g, AK8963-class magnetometer).
struct SensorErrors
{
  bool ideal = false;                               ///< true: no error at all
  double gyroNoiseDensity = 1.75e-4;                ///< rad/s/sqrt(Hz) (0.01 deg/s/sqrt(Hz))
  double gyroBiasStd = 8.7e-3;                      ///< rad/s (0.5 deg/s)
  double gyroBiasRandomWalk = 3.0e-5;               ///< rad/s/sqrt(s)
  double gyroFullScale = 2000.0 * M_PI / 180.0;     ///< rad/s
  double gyroLSB = 2000.0 / 32768.0 * M_PI / 180.0; ///< rad/s
  double accelNoiseDensity = 2.0e-3;                ///< m/s^2/sqrt(Hz) (about 200 ug/sqrt(Hz))
  double accelBiasStd = 0.05;                       ///< m/s^2
  double accelFullScale = 16.0 * kGravity;          ///< m/s^2
  double accelLSB = 16.0 * kGravity / 32768.0;      ///< m/s^2
  double magHardIronStd = 10.0;                     ///< uT
  double magSoftIronStd = 0.02;                     ///< dimensionless
  double magNoiseStd = 0.3;                         ///< uT per sample
  double magFullScale = 4900.0;                     ///< uT
  double magLSB = 0.15;                             ///< uT
};

/// Earth's field and an optional local disturbance.
struct MagneticEnvironment
{
  double horizontal = 22.0; ///< uT
  double inclinationDeg =
    62.35; ///< dip below the horizon (+ down); 22 uT & 62.35 deg -> (0, 22, -42)
  double declinationDeg = 0.0;                           ///< horizontal field east of North
  Eigen::Vector3d disturbance = Eigen::Vector3d::Zero(); ///< uT, earth frame
  Eigen::Vector3d disturbanceCentre = Eigen::Vector3d(0, 0, 1.0); ///< m, earth frame
  double disturbanceRadius = 0.0;                                 ///< m; <= 0: every sensor
  double disturbanceStart = 0.0;                                  ///< s
  double disturbanceEnd = 0.0;                                    ///< s; <= start: the whole trial
  /// Disturbance near the floor (uT, earth frame, its value at z = 0), seen
  /// at height z as floorDisturbance / (1 + (z / floorDisturbanceHeight)^3).
  Eigen::Vector3d floorDisturbance = Eigen::Vector3d::Zero();
  double floorDisturbanceHeight = 0.2; ///< m, in [0.01, 10]
  /// The undisturbed field in the earth frame (ENU, uT).
  Eigen::Vector3d earthField() const;
};

/// The optical system.
struct MarkerOptions
{
  double rate = 100.0;        ///< Hz (the thesis's Qualisys Oqus)
  double noiseStd = 0.0002;   ///< m, per coordinate
  double gapRate = 0.0;       ///< gaps starting per marker and second
  double gapMeanLength = 0.2; ///< s, exponential gap lengths (at least one sample)
};

/// Timeline of the sensor-calibration task (4).
struct CalibrationOptions
{
  double stillBefore = 10.0; ///< s, on the table before the rotation, in [0, 600]
  double rotation = 40.0;    ///< s, rotated through all directions, in [10, 600]
  double stillAfter = 5.0;   ///< s, on the table after the rotation, in [0, 600]
};

struct Options
{
  Task task = Task::ShoulderAbduction;
  int repetitions = 10;
  double speed = 1.0; ///< 1: one repetition takes about 4 s
  unsigned int seed = 1;
  double samplingRate = 60.0;              ///< IMU rate, Hz (the thesis's system)
  double headingDeg = 0.0;                 ///< facing, deg clockwise from North
  bool includeHead = false;                ///< the optional 17th sensor
  double amplitudeVariation = 0.03;        ///< relative std of repetition amplitudes
  double timingVariation = 0.05;           ///< relative std of repetition durations
  bool naturalMotion = true;               ///< slight motion of the other joints
  double misalignmentDeg = 0.0;            ///< std of the sensor mounting error
  Placement placement = Placement::Thesis; ///< where the sensors sit (SENSOR PLACEMENT)
  double placementTiltDeg = 0.0; ///< max tilt off the surface, uniform in [0, this], 0..30
  double softTissueDeg = 0.0;    ///< amplitude of the soft-tissue wobble, 0..20
  /// Walking only: the still start in a T-pose (WALKING), the other tasks refuse it
  bool tPose = false;
  BodyDimensions body;
  SensorErrors errors;
  MagneticEnvironment magnetic;
  MarkerOptions markers;
  CalibrationOptions calibration; ///< task 4 only
};

/// The true per-sensor errors (what a calibration should recover).
struct SensorTruth
{
  std::string point;
  Eigen::Vector3d gyroBias = Eigen::Vector3d::Zero();        ///< rad/s at t = 0 (drifts afterwards)
  Eigen::Vector3d accelBias = Eigen::Vector3d::Zero();       ///< m/s^2
  Eigen::Vector3d magHardIron = Eigen::Vector3d::Zero();     ///< uT
  Eigen::Matrix3d magSoftIron = Eigen::Matrix3d::Identity(); ///< S in S m + h
  Eigen::Quaterniond misalignment = Eigen::Quaterniond::Identity(); ///< actual = nominal * this
};

/// The five outputs.
struct Result
{
  SignalTable imu;          ///< time, <point>_ACCEL, _GYRO, _MAGN at samplingRate
  SignalTable orientation;  ///< time, <point>_ORNT (true sensor-to-earth)
  SignalTable jointAngles;  ///< time, <joint>_JNTANG (3 comp., deg)
  SignalTable markers;      ///< time, <marker>_POS at markers.rate
  SignalTable jointCentres; ///< time, <landmark>_POS at samplingRate
  std::vector<SensorTruth> truth;
  double duration = 0.0;                                ///< s; rows = floor(duration * rate)
  Eigen::Vector3d earthField = Eigen::Vector3d::Zero(); ///< uT, ENU
};

/// Progress in [0, 1]; return false to abort (simulate then throws).
using ProgressFunction = std::function<bool(double)>;

/// One phase of the choreography.
struct Phase
{
  enum Kind
  {
    Clap,
    Repetition
  } kind;
  double start;      ///< s
  double up;         ///< s, duration of the movement out
  double hold;       ///< s
  double down;       ///< s, duration of the movement back
  double amplitude;  ///< factor on the nominal amplitude
  double amplitude2; ///< second factor (task C: knee)
  int side;          ///< task C: +1 right, -1 left; else 0
  double end() const { return start + up + hold + down; }
};

/// The subject: deterministic analytic pose over time and its sensors.
class VirtualSubject
{
public:
  /// Throws std::invalid_argument naming the bad option.
  explicit VirtualSubject(const Options& options);

  const Options& options() const { return Opt; }
  const body::SegmentLengths& lengths() const { return Lengths; }
  double duration() const { return Duration; }
  const std::vector<Phase>& phases() const { return Phases; }
  /// Time of the first and last repetition's start / end (the still phases
  /// around them); for quiet standing the standing interval; for sensor
  /// calibration the rotation interval.
  double repetitionsBegin() const { return RepBegin; }
  double repetitionsEnd() const { return RepEnd; }

  int sensorCount() const { return static_cast<int>(Truth.size()); }
  const std::string& sensorName(int i) const { return Truth[i].point; }
  const std::vector<SensorTruth>& truth() const { return Truth; }
  /// Actual sensor axes in segment coordinates (placement x tilt x
  /// misalignment; without the soft-tissue wobble).
  const Eigen::Matrix3d& sensorAxes(int i) const { return Axes[i]; }
  /// Segment carrying sensor i.
  body::Segment sensorSegment(int i) const { return SensorSegment[i]; }
  /// Where sensor i sits (m, segment coordinates; without the wobble).
  const Eigen::Vector3d& sensorSite(int i) const { return SensorSite[i]; }
  /// The skin's outward normal under sensor i (segment coordinates): the
  /// sensor's z before the tilt and the misalignment.
  const Eigen::Vector3d& sensorNormal(int i) const { return SensorNormal[i]; }
  /// Walking: the duration of one stride (s); 0 for the other tasks.
  double strideDuration() const { return Stride; }
  /// Times of the soft-tissue excitations (s): walking the heel strikes
  /// (side -1 left, +1 right), the other tasks each repetition's start and
  /// end (side 0); empty for task 4.
  struct TissueEvent
  {
    double time;
    int side;
    double amplitude; ///< factor on softTissueDeg (the walking blend at the heel strike)
  };
  const std::vector<TissueEvent>& tissueEvents() const { return TissueEvents; }
  /// Soft-tissue wobble of sensor i at t: the sensor's rotation on its
  /// segment W (segment coordinates; sensor-to-earth is R_segment W axes) and
  /// its site (segment coordinates). Identity and sensorSite(i) when off.
  void softTissue(int i, double t, Eigen::Matrix3d& W, Eigen::Vector3d& site) const;

  body::BodyState state(double t) const;
  body::Pose pose(double t) const;

  /// True kinematics of one sensor at time t.
  struct SensorKinematics
  {
    Eigen::Matrix3d R;               ///< sensor-to-earth
    Eigen::Vector3d position;        ///< m, earth
    Eigen::Vector3d angularVelocity; ///< rad/s, sensor axes
    Eigen::Vector3d acceleration;    ///< m/s^2, earth
    Eigen::Vector3d specificForce;   ///< m/s^2, sensor axes: R^T (a - g)
  };
  /// All sensors at time t (derivatives by finite differences of the pose, see above).
  std::vector<SensorKinematics> sensors(double t) const;

  /// Magnetic field (earth frame, uT) a sensor at p sees at time t.
  Eigen::Vector3d fieldAt(const Eigen::Vector3d& p, double t) const;

  /// True for the sensor-calibration task: the sensors are off the body.
  bool offBody() const { return Opt.task == Task::SensorCalibration; }
  /// Task 4: where sensor i lies on the table (m, earth) and its orientation
  /// there before the rotation (sensor-to-earth).
  const Eigen::Vector3d& tablePosition(int i) const { return Calib[i].site; }
  const Eigen::Matrix3d& tableOrientation(int i) const { return Calib[i].rest; }

private:
  /// Task 4: one sensor's hand-held motion (see SENSOR CALIBRATION).
  struct Harmonic
  {
    double amplitude = 0.0; ///< rad (angles) or m (position)
    double frequency = 0.0; ///< whole periods per tau_end (angles) or Hz of tau (position)
    double phase = 0.0;     ///< rad
  };
  struct CalibrationMotion
  {
    Eigen::Matrix3d rest = Eigen::Matrix3d::Identity(); ///< on the table
    Eigen::Vector3d site = Eigen::Vector3d::Zero();     ///< on the table (m)
    double tiltAzimuth = 0.0;                           ///< psi0 (rad)
    double spinTurns = 0.0;                             ///< n (signed)
    std::array<std::array<Harmonic, 3>, 3> angle{};     ///< on chi, psi, theta
    std::array<std::array<Harmonic, 3>, 3> wobble{};    ///< on earth x, y, z
  };
  /// Warped clock of the rotation: tau (s) and its rate at t.
  void calibrationClock(double t, double& tau, double& rate) const;
  /// Orientation and position of sensor i at t (task 4).
  void calibrationPose(int i, double t, Eigen::Matrix3d& R, Eigen::Vector3d& p) const;
  void setupCalibration();
  void setupPlacement();
  void setupWalking();
  /// Walking: the blend b in [0, 1] (0 in the anatomical pose) and the
  /// distance walked (m) at t.
  void walkingProgress(double t, double& blend, double& distance) const;
  body::BodyState walkingState(double t) const;
  /// Walking at gait phase c (strides from the first right heel strike),
  /// blend b and distance walked.
  body::BodyState walkingStateAt(double c, double b, double distance) const;

  Options Opt;
  body::SegmentLengths Lengths;
  Eigen::Matrix3d BodyToEarth;
  std::vector<Phase> Phases;
  double Duration = 0.0;
  double RepBegin = 0.0;
  double RepEnd = 0.0;
  std::array<double, 3> SwayFreqF{}, SwayAmpF{}, SwayPhaseF{};
  std::array<double, 3> SwayFreqR{}, SwayAmpR{}, SwayPhaseR{};
  std::vector<SensorTruth> Truth;
  std::vector<Eigen::Matrix3d> Axes;
  std::vector<body::Segment> SensorSegment;
  std::vector<Eigen::Vector3d> SensorSite;
  std::vector<Eigen::Vector3d> SensorNormal;
  std::vector<TissueEvent> TissueEvents;
  double Stride = 0.0;                  ///< s, walking
  std::vector<double> StrideDistance;   ///< m walked at each stride's start (walking)
  std::array<double, 3> PelvisHeight{}; ///< walking: mean, cos and sin of harmonic 2 (m)
  std::vector<CalibrationMotion> Calib; ///< task 4 only
  double CalibRamp = 0.0;               ///< s, clock ramp at both ends of the rotation
  double CalibTauEnd = 0.0;             ///< s, tau at the end of the rotation
};

/// Runs the whole trial. Throws std::invalid_argument for bad options and
/// std::runtime_error when aborted through `progress`.
Result simulate(const Options& options, const ProgressFunction& progress = {});

/// The 7th-order smooth step (0 for u <= 0, 1 for u >= 1).
double smoothStep7(double u);

} // namespace sim
} // namespace imu

#endif
