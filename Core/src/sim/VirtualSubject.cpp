// SPDX-License-Identifier: BSD-3-Clause
// The virtual subject: choreography -> body state -> pose -> sensor signals.
// Everything here is hand-written (no packaged library simulates IMUs on a
// body model); see the header for the models and their accuracy.
#include "imu/base/Constants.h"
#include "imu/sim/VirtualSubject.h"

#include "imu/body/BodyRotation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

namespace imu
{
namespace sim
{
namespace
{
constexpr double kStep = 1e-3;        // s, finite-difference step of the analytic pose
constexpr double kMaxSamples = 2.0e7; // rows x sensors guard (memory)

// Phase timing constants (s) of the choreography.
constexpr double kStillStart = 2.0;
constexpr double kClapHalf = 0.4;
constexpr double kStillAroundReps = 1.0;
constexpr double kStillEnd = 2.0;
// T-pose start (walking with Options::tPose): held until kTPoseHold, the arms
// lowered until kTPoseHold + 1 s; the strides start kTPoseExtra later.
constexpr double kTPoseHold = 2.0;
constexpr double kTPoseExtra = 2.0;
constexpr double kRepSeconds = 4.0;

// Sensor calibration (task 4): layout on the table and the hand-held motion
// (model choices; see the header).
constexpr double kTableDistance = 1.0; // m in front of the subject
constexpr double kTableHeight = 0.75;  // m
constexpr double kTableSpacing = 0.08; // m between neighbouring sensors
constexpr int kTableColumns = 4;
constexpr double kCalibRampMax = 2.0;               // s, clock ramp at each end of the rotation
constexpr double kLift = 0.15;                      // m, the hand lifts the sensor off the table
constexpr double kWobble = 0.02;                    // m, largest wander per axis while held
constexpr double kTiltShape = 0.25;                 // theta = 2 pi u + kTiltShape sin(4 pi u)
constexpr double kTiltJitter = 15.0 * M_PI / 180.0; // rad, tipping plane off the field's
constexpr double kSpinRateMin = 2.2, kSpinRateMax = 2.5; // rad/s
constexpr double kRateBound = 3.0;                       // rad/s, bound on |omega|
constexpr double kIrregularRate = 0.2; // rad/s, share of the bound for the harmonics

// Walking (task 5; model choices, see the header's WALKING).
constexpr double kStrideSeconds = 1.1;   // s per stride at Speed 1
constexpr double kWalkingSpeed = 1.2;    // m/s at Speed 1
constexpr int kHeightSamples = 240;      // gait-cycle samples of the pelvis-height fit
constexpr double kPelvisSway = 0.02;     // m, sideways towards the stance leg
constexpr double kPelvisRotation = 4.0;  // deg about the vertical
constexpr double kPelvisObliquity = 3.0; // deg, the swing side drops
constexpr double kPelvisTilt = 1.5;      // deg, anterior tilt twice per stride
constexpr double kPelvisTiltMean = 10.0; // deg, mean anterior tilt while walking
constexpr double kTrunkCounter = 1.6;    // thorax axial rotation / pelvic rotation (opposite)
constexpr double kHipAbduction = 5.0;    // deg, adduction in stance, abduction in swing
constexpr double kHipRotation = 4.0;     // deg, internal in stance
constexpr double kArmSwingMean = 3.0, kArmSwing = 16.0; // deg shoulder flexion
constexpr double kElbowMean = 22.0, kElbowSwing = 7.5;  // deg elbow flexion
// Sagittal gait curves (deg) over the gait cycle c in [0, 1) from heel
// strike: a0 + sum_h a_h cos(2 pi h c) + b_h sin(2 pi h c), six harmonics
// fitted (least squares = the discrete Fourier series of 2000 samples) to the
// piecewise-linear interpolation of key points read off the normative adult
// curves of Winter (1991) and Perry & Burnfield (2010): hip (0 28, 10 26,
// 20 18, 30 9, 40 0, 50 -9, 55 -10, 60 -5, 70 12, 80 26, 87 30, 95 29);
// knee (0 3, 5 10, 13 17, 20 13, 30 7, 40 4, 48 8, 55 20, 60 35, 65 50,
// 71 60, 75 58, 80 50, 85 36, 90 20, 95 8); ankle (0 0, 6 -6, 12 -2, 20 3,
// 30 6, 40 9, 48 10, 55 5, 60 -6, 64 -15, 68 -11, 75 -3, 82 1, 90 1) in
// (% of the cycle, deg). The fits: hip -9.8 (53 %) .. 29.8 (89 %); knee 4.5
// at heel strike, loading-response peak 16.1 (13 %), 4.6 (39 %), swing peak
// 59.2 (72 %); ankle -13.0 (66 %) .. 9.7 (48 %).
struct GaitCurve
{
  double a0;
  double ab[6][2];
};
constexpr GaitCurve kHipCurve = { 13.3950,
  { { 18.4166, -1.8954 }, { -3.3926, -2.2690 }, { 0.0014, 1.2987 }, { -0.4047, -0.2459 },
    { -0.0772, 0.3422 }, { 0.0336, -0.1235 } } };
constexpr GaitCurve kKneeCurve = { 21.8500,
  { { -2.1764, -20.8009 }, { -12.9121, 6.4114 }, { -0.5685, 3.4231 }, { -0.9900, 0.1276 },
    { -0.5674, 0.2615 }, { -0.0843, -0.0193 } } };
constexpr GaitCurve kAnkleCurve = { 0.7100,
  { { -2.4817, 4.7105 }, { 1.6521, -5.3200 }, { -2.9575, -0.1646 }, { 1.6778, 0.2556 },
    { 0.1471, -1.2184 }, { 0.0011, 0.3314 } } };

double gait(const GaitCurve& g, double c)
{
  double v = g.a0;
  for (int h = 0; h < 6; ++h)
  {
    const double w = 2.0 * M_PI * (h + 1) * c;
    v += g.ab[h][0] * std::cos(w) + g.ab[h][1] * std::sin(w);
  }
  return v;
}

// Soft-tissue wobble (model choices, see the header's SOFT TISSUE).
constexpr double kTissueRise = 0.01;   // s, envelope rise constant
constexpr double kTissueDecay = 0.05;  // s, envelope decay constant
constexpr double kTissueHorizon = 1.5; // s; beyond, the envelope is below 1e-13
constexpr double kTissueTilt = 0.3;    // tilt amplitude / axial amplitude
constexpr double kTissueArm = 0.3;     // arm amplitude / leg amplitude

// Envelope (1 - exp(-s / rise))^6 exp(-s / decay) for s > 0, else 0.
double tissueEnvelope(double s)
{
  if (s <= 0.0)
  {
    return 0.0;
  }
  const double r = 1.0 - std::exp(-s / kTissueRise);
  const double r3 = r * r * r;
  return r3 * r3 * std::exp(-s / kTissueDecay);
}

// Tissue frequencies (Hz): thigh, shank, upper arm, forearm.
constexpr double kTissueFrequency[4] = { 16.0, 19.0, 14.0, 17.0 };

// The peak of E(s) |sin(2 pi f s)| for each frequency (on a 10 us grid over
// the first 0.3 s, the peak lies near 30 ms), so that one excitation turns
// the sensor by exactly the amplitude about the long axis.
double tissuePeak(int which)
{
  static const std::array<double, 4> peaks = []
  {
    std::array<double, 4> p{};
    for (int k = 0; k < 4; ++k)
    {
      for (int j = 1; j <= 30000; ++j)
      {
        const double s = 1e-5 * j;
        p[k] = std::max(
          p[k], tissueEnvelope(s) * std::abs(std::sin(2.0 * M_PI * kTissueFrequency[k] * s)));
      }
    }
    return p;
  }();
  return peaks[which];
}

bool isLimb(body::Segment s)
{
  return s == body::UpperArmLeft || s == body::UpperArmRight || s == body::ForearmLeft ||
    s == body::ForearmRight || s == body::ThighLeft || s == body::ThighRight ||
    s == body::ShankLeft || s == body::ShankRight;
}

// Sensor axes from x and z (segment coordinates), y = z x x.
Eigen::Matrix3d axesFrom(const Eigen::Vector3d& x, const Eigen::Vector3d& z)
{
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = z.cross(x);
  m.col(2) = z;
  return m;
}

std::string num(double v)
{
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string vec(const Eigen::Vector3d& v)
{
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

void require(bool ok, const std::string& what)
{
  if (!ok)
  {
    throw std::invalid_argument("IMUVirtualSubject: " + what);
  }
}

bool finite(double v)
{
  return std::isfinite(v);
}

void requireNonNegative(double v, const char* name)
{
  require(finite(v) && v >= 0.0, std::string(name) + " must be a finite value >= 0, got " + num(v));
}

void validate(const Options& o)
{
  const int task = static_cast<int>(o.task);
  require(task >= 0 && task <= 5, "Task must be 0..5, got " + std::to_string(task));
  const int placement = static_cast<int>(o.placement);
  require(
    placement >= 0 && placement <= 4, "Placement must be 0..4, got " + std::to_string(placement));
  require(finite(o.placementTiltDeg) && o.placementTiltDeg >= 0.0 && o.placementTiltDeg <= 30.0,
    "PlacementTilt must be in [0, 30] deg, got " + num(o.placementTiltDeg));
  require(
    !o.tPose || o.task == Task::Walking, "a T-pose start (TPose) is part of the Walking task only");
  require(finite(o.softTissueDeg) && o.softTissueDeg >= 0.0 && o.softTissueDeg <= 20.0,
    "SoftTissue must be in [0, 20] deg, got " + num(o.softTissueDeg));
  require(o.repetitions >= 0 && o.repetitions <= 1000,
    "Repetitions must be in [0, 1000], got " + std::to_string(o.repetitions));
  require(finite(o.speed) && o.speed >= 0.1 && o.speed <= 10.0,
    "Speed must be in [0.1, 10], got " + num(o.speed));
  require(finite(o.samplingRate) && o.samplingRate >= 1.0 && o.samplingRate <= 10000.0,
    "SamplingRate must be in [1, 10000] Hz, got " + num(o.samplingRate));
  require(finite(o.markers.rate) && o.markers.rate >= 1.0 && o.markers.rate <= 10000.0,
    "MarkerRate must be in [1, 10000] Hz, got " + num(o.markers.rate));
  require(finite(o.headingDeg), "HeadingDeg must be finite");
  require(
    finite(o.amplitudeVariation) && o.amplitudeVariation >= 0.0 && o.amplitudeVariation <= 0.5,
    "AmplitudeVariation must be in [0, 0.5], got " + num(o.amplitudeVariation));
  require(finite(o.timingVariation) && o.timingVariation >= 0.0 && o.timingVariation <= 0.5,
    "TimingVariation must be in [0, 0.5], got " + num(o.timingVariation));
  require(finite(o.misalignmentDeg) && o.misalignmentDeg >= 0.0 && o.misalignmentDeg <= 45.0,
    "MountingMisalignment must be in [0, 45] deg, got " + num(o.misalignmentDeg));
  const BodyDimensions& b = o.body;
  require(finite(b.height) && b.height >= 0.5 && b.height <= 2.5,
    "BodyHeight must be in [0.5, 2.5] m, got " + num(b.height));
  for (double l : { b.pelvisWidth, b.trunk, b.shoulder, b.upperArm, b.forearm, b.hand, b.thigh,
         b.shank, b.foot, b.head })
  {
    require(finite(l) && l <= 2.0, "segment lengths must be finite and <= 2 m, got " + num(l));
  }
  const SensorErrors& e = o.errors;
  requireNonNegative(e.gyroNoiseDensity, "GyroNoiseDensity");
  requireNonNegative(e.gyroBiasStd, "GyroBiasStd");
  requireNonNegative(e.gyroBiasRandomWalk, "GyroBiasRandomWalk");
  requireNonNegative(e.accelNoiseDensity, "AccelNoiseDensity");
  requireNonNegative(e.accelBiasStd, "AccelBiasStd");
  requireNonNegative(e.magHardIronStd, "MagHardIronStd");
  requireNonNegative(e.magSoftIronStd, "MagSoftIronStd");
  requireNonNegative(e.magNoiseStd, "MagNoiseStd");
  require(e.magSoftIronStd <= 0.3, "MagSoftIronStd must be <= 0.3, got " + num(e.magSoftIronStd));
  for (double v :
    { e.gyroFullScale, e.gyroLSB, e.accelFullScale, e.accelLSB, e.magFullScale, e.magLSB })
  {
    require(finite(v), "full-scale and LSB values must be finite");
  }
  const MagneticEnvironment& m = o.magnetic;
  requireNonNegative(m.horizontal, "MagneticFieldHorizontal");
  require(finite(m.inclinationDeg) && std::abs(m.inclinationDeg) < 89.9,
    "MagneticInclination must be in (-89.9, 89.9) deg, got " + num(m.inclinationDeg));
  require(finite(m.declinationDeg), "MagneticDeclination must be finite");
  require(m.disturbance.allFinite() && m.disturbanceCentre.allFinite() &&
      finite(m.disturbanceRadius) && finite(m.disturbanceStart) && finite(m.disturbanceEnd),
    "magnetic disturbance parameters must be finite");
  require(m.floorDisturbance.allFinite(), "MagFloorDisturbance must be finite");
  require(finite(m.floorDisturbanceHeight) && m.floorDisturbanceHeight >= 0.01 &&
      m.floorDisturbanceHeight <= 10.0,
    "MagFloorDisturbanceHeight must be in [0.01, 10] m, got " + num(m.floorDisturbanceHeight));
  const CalibrationOptions& c = o.calibration;
  require(finite(c.stillBefore) && c.stillBefore >= 0.0 && c.stillBefore <= 600.0,
    "CalibrationStillBefore must be in [0, 600] s, got " + num(c.stillBefore));
  require(finite(c.rotation) && c.rotation >= 10.0 && c.rotation <= 600.0,
    "CalibrationRotation must be in [10, 600] s, got " + num(c.rotation));
  require(finite(c.stillAfter) && c.stillAfter >= 0.0 && c.stillAfter <= 600.0,
    "CalibrationStillAfter must be in [0, 600] s, got " + num(c.stillAfter));
  requireNonNegative(o.markers.noiseStd, "MarkerNoiseStd");
  requireNonNegative(o.markers.gapRate, "MarkerGapRate");
  require(finite(o.markers.gapMeanLength) && o.markers.gapMeanLength > 0.0,
    "MarkerGapMeanLength must be > 0, got " + num(o.markers.gapMeanLength));
}

double bump(const Phase& ph, double t)
{
  const double u = t - ph.start;
  if (u <= 0.0 || u >= ph.up + ph.hold + ph.down)
  {
    return 0.0;
  }
  if (u < ph.up)
  {
    return smoothStep7(u / ph.up);
  }
  if (u < ph.up + ph.hold)
  {
    return 1.0;
  }
  return 1.0 - smoothStep7((u - ph.up - ph.hold) / ph.down);
}

// Walking blend at tau strides into the walk of n strides: in over the first
// stride, out over the last, S(tau) (1 - S(tau - n + 1)).
double walkBlend(double tau, int n)
{
  return smoothStep7(tau) * (1.0 - smoothStep7(tau - n + 1.0));
}

// Integral of walkBlend over [k, k + u] (u in [0, 1]): a polynomial of
// degree <= 14 there, integrated exactly by the 8-point Gauss-Legendre rule.
double walkBlendIntegral(int k, double u, int n)
{
  static const double x[4] = { 0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
    0.9602898564975363 };
  static const double w[4] = { 0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
    0.1012285362903763 };
  double sum = 0.0;
  for (int j = 0; j < 4; ++j)
  {
    for (double sign : { -1.0, 1.0 })
    {
      sum += w[j] * walkBlend(k + 0.5 * u * (1.0 + sign * x[j]), n);
    }
  }
  return 0.5 * u * sum;
}

// Integral of the smooth step from 0 to u: 7u^5 - 14u^6 + 10u^7 - 2.5u^8
// (0.5 at u = 1).
double smoothStep7Integral(double u)
{
  if (u <= 0.0)
  {
    return 0.0;
  }
  if (u >= 1.0)
  {
    return 0.5;
  }
  const double u5 = u * u * u * u * u;
  return u5 * (7.0 + u * (-14.0 + u * (10.0 - 2.5 * u)));
}

double clampValue(double v, double lo, double hi)
{
  return std::min(hi, std::max(lo, v));
}

double sensorChannel(double v, double fullScale, double lsb)
{
  if (fullScale > 0.0)
  {
    v = clampValue(v, -fullScale, fullScale);
  }
  if (lsb > 0.0)
  {
    v = lsb * std::round(v / lsb);
  }
  return v;
}

std::size_t rowCount(double duration, double rate)
{
  return static_cast<std::size_t>(std::floor(duration * rate + 1e-9));
}

// Joint definitions in the order of jointDefinitions(true).
enum JointIndex
{
  JShoulderL = 0,
  JShoulderR,
  JElbowL,
  JElbowR,
  JWristL,
  JWristR,
  JHipL,
  JHipR,
  JKneeL,
  JKneeR,
  JAnkleL,
  JAnkleR,
  JTrunk,
  JNeck
};
} // namespace

double smoothStep7(double u)
{
  if (u <= 0.0)
  {
    return 0.0;
  }
  if (u >= 1.0)
  {
    return 1.0;
  }
  const double u4 = u * u * u * u;
  return u4 * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u)));
}

std::string taskName(Task t)
{
  switch (t)
  {
    case Task::QuietStanding:
      return "QuietStanding";
    case Task::ShoulderAbduction:
      return "ShoulderAbduction";
    case Task::ElbowFlexion:
      return "ElbowFlexion";
    case Task::HipFlexion:
      return "HipFlexion";
    case Task::SensorCalibration:
      return "SensorCalibration";
    case Task::Walking:
      return "Walking";
  }
  return "Unknown";
}

std::string placementName(Placement p)
{
  switch (p)
  {
    case Placement::Thesis:
      return "Thesis";
    case Placement::Front:
      return "Front";
    case Placement::Lateral:
      return "Lateral";
    case Placement::Posterior:
      return "Posterior";
    case Placement::Random:
      return "Random";
  }
  return "Unknown";
}

body::SegmentLengths resolveLengths(const BodyDimensions& d)
{
  body::SegmentLengths L = body::winterSegmentLengths(d.height);
  auto over = [](double& target, double value)
  {
    if (value > 0.0)
    {
      target = value;
    }
  };
  over(L.pelvisWidth, d.pelvisWidth);
  over(L.trunk, d.trunk);
  over(L.shoulder, d.shoulder);
  over(L.upperArm, d.upperArm);
  over(L.forearm, d.forearm);
  over(L.hand, d.hand);
  over(L.thigh, d.thigh);
  over(L.shank, d.shank);
  over(L.foot, d.foot);
  over(L.head, d.head);
  return L;
}

Eigen::Vector3d MagneticEnvironment::earthField() const
{
  const double inc = this->inclinationDeg * kDeg;
  const double dec = this->declinationDeg * kDeg;
  return { this->horizontal * std::sin(dec), this->horizontal * std::cos(dec),
    -this->horizontal * std::tan(inc) };
}

VirtualSubject::VirtualSubject(const Options& options)
  : Opt(options)
{
  validate(Opt);
  this->Lengths = resolveLengths(Opt.body);
  this->BodyToEarth = body::bodyFrame(Opt.headingDeg);

  // Choreography (RandomSeed stream 1).
  std::seed_seq motionSeed{ Opt.seed, 1u };
  std::mt19937_64 motionRng(motionSeed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 2.0 * M_PI);

  if (this->offBody())
  {
    // Sensor calibration: no choreography, the subject stands still.
    const CalibrationOptions& c = Opt.calibration;
    this->RepBegin = c.stillBefore;
    this->RepEnd = c.stillBefore + c.rotation;
    this->Duration = this->RepEnd + c.stillAfter;
  }
  else if (Opt.task == Task::Walking)
  {
    // Still, Repetitions strides, still; no claps, no random timing.
    this->Stride = kStrideSeconds / Opt.speed;
    this->RepBegin = kStillStart + (Opt.tPose ? kTPoseExtra : 0.0);
    for (int i = 0; i < Opt.repetitions; ++i)
    {
      this->Phases.push_back({ Phase::Repetition, this->RepBegin + i * this->Stride, this->Stride,
        0.0, 0.0, 1.0, 1.0, 0 });
    }
    this->RepEnd = this->RepBegin + Opt.repetitions * this->Stride;
    this->Duration = this->RepEnd + kStillEnd;
  }
  else
  {
    double t = kStillStart;
    this->Phases.push_back({ Phase::Clap, t, kClapHalf, 0.0, kClapHalf, 1.0, 1.0, 0 });
    t += 2.0 * kClapHalf + kStillAroundReps;
    this->RepBegin = t;
    const double rep = kRepSeconds / Opt.speed;
    if (Opt.task == Task::QuietStanding)
    {
      t += Opt.repetitions * rep;
    }
    else
    {
      for (int i = 0; i < Opt.repetitions; ++i)
      {
        const double d = rep * clampValue(1.0 + Opt.timingVariation * normal(motionRng), 0.7, 1.3);
        const double a = clampValue(1.0 + Opt.amplitudeVariation * normal(motionRng), 0.85, 1.15);
        const double a2 = clampValue(1.0 + Opt.amplitudeVariation * normal(motionRng), 0.85, 1.15);
        const int side = Opt.task == Task::HipFlexion ? (i % 2 == 0 ? 1 : -1) : 0;
        this->Phases.push_back({ Phase::Repetition, t, 0.42 * d, 0.08 * d, 0.42 * d, a, a2, side });
        t += d;
      }
    }
    this->RepEnd = t;
    t += kStillAroundReps;
    this->Phases.push_back({ Phase::Clap, t, kClapHalf, 0.0, kClapHalf, 1.0, 1.0, 0 });
    t += 2.0 * kClapHalf + kStillEnd;
    this->Duration = t;
  }

  // Postural sway (quiet standing): three sines per direction, random phases.
  this->SwayFreqF = { 0.11, 0.23, 0.47 };
  this->SwayAmpF = { 0.5, 0.25, 0.12 };
  this->SwayFreqR = { 0.13, 0.29, 0.53 };
  this->SwayAmpR = { 0.25, 0.12, 0.06 };
  for (int k = 0; k < 3; ++k)
  {
    this->SwayPhaseF[k] = uniform(motionRng);
    this->SwayPhaseR[k] = uniform(motionRng);
  }

  // Sensors and their constant errors (RandomSeed stream 2). All numbers are
  // drawn whatever the options so that changing one std keeps the others.
  std::seed_seq sensorSeed{ Opt.seed, 2u };
  std::mt19937_64 sensorRng(sensorSeed);
  // A distribution of its own: std::normal_distribution keeps the second
  // value of each generated pair, so sharing the choreography's would carry
  // a motion number into the truth whenever the repetitions draw an odd count
  // (odd Repetitions), making the truth depend on the task. With its own, the
  // truth depends on the seed (and IncludeHead for the 17th) only, the same
  // for every task (task 4's calibration applies to tasks 0-3).
  std::normal_distribution<double> sensorNormal(0.0, 1.0);
  const SensorErrors& e = Opt.errors;
  const double on = e.ideal ? 0.0 : 1.0;
  const int n = Opt.includeHead ? 17 : 16;
  for (int i = 0; i < n; ++i)
  {
    const auto seg = static_cast<body::Segment>(i);
    SensorTruth tr;
    tr.point = body::segmentPointName(seg);
    Eigen::Vector3d axis(sensorNormal(sensorRng), sensorNormal(sensorRng), sensorNormal(sensorRng));
    const double angle = std::abs(sensorNormal(sensorRng)) * Opt.misalignmentDeg * kDeg;
    if (axis.norm() < 1e-12)
    {
      axis = Eigen::Vector3d::UnitX();
    }
    tr.misalignment = Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
    for (int c = 0; c < 3; ++c)
    {
      tr.gyroBias[c] = on * e.gyroBiasStd * sensorNormal(sensorRng);
    }
    for (int c = 0; c < 3; ++c)
    {
      tr.accelBias[c] = on * e.accelBiasStd * sensorNormal(sensorRng);
    }
    for (int c = 0; c < 3; ++c)
    {
      tr.magHardIron[c] = on * e.magHardIronStd * sensorNormal(sensorRng);
    }
    Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
    for (int r = 0; r < 3; ++r)
    {
      for (int c = r; c < 3; ++c)
      {
        E(r, c) = E(c, r) = on * e.magSoftIronStd * sensorNormal(sensorRng);
      }
    }
    tr.magSoftIron = Eigen::Matrix3d::Identity() + E;
    this->Truth.push_back(tr);
    this->Axes.push_back(body::sensorMounting(seg) * tr.misalignment.toRotationMatrix());
    this->SensorSegment.push_back(seg);
    this->SensorSite.push_back(body::sensorSite(seg, this->Lengths));
    this->SensorNormal.push_back(body::sensorMounting(seg).col(2));
  }
  this->setupPlacement();
  if (this->offBody())
  {
    this->setupCalibration();
  }
  if (Opt.task == Task::Walking)
  {
    this->setupWalking();
  }
  // Soft-tissue excitations.
  if (Opt.task == Task::Walking)
  {
    for (int k = 0; k <= Opt.repetitions; ++k)
    {
      for (int side : { 1, -1 })
      {
        const double t = this->RepBegin + (k + (side > 0 ? 0.0 : 0.5)) * this->Stride;
        double blend = 0.0, distance = 0.0;
        this->walkingProgress(t, blend, distance);
        if (blend > 0.0)
        {
          this->TissueEvents.push_back({ t, side, blend });
        }
      }
    }
  }
  else
  {
    for (const Phase& ph : this->Phases)
    {
      if (ph.kind == Phase::Repetition)
      {
        this->TissueEvents.push_back({ ph.start, 0, 1.0 });
        this->TissueEvents.push_back({ ph.end(), 0, 1.0 });
      }
    }
  }
}

void VirtualSubject::setupPlacement()
{
  // RandomSeed stream 6; five numbers per sensor whatever the options, so
  // that changing the placement or the tilt keeps the other draws.
  std::seed_seq placementSeed{ Opt.seed, 6u };
  std::mt19937_64 rng(placementSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Placement pl = Opt.placement;
  for (int i = 0; i < this->sensorCount(); ++i)
  {
    const int quarter = std::min(3, static_cast<int>(4.0 * unit(rng)));
    const double around = 2.0 * M_PI * unit(rng);  // about the limb's long axis
    const double inPlane = 2.0 * M_PI * unit(rng); // about the surface normal
    const double tilt = Opt.placementTiltDeg * kDeg * unit(rng);
    const double tiltAzimuth = 2.0 * M_PI * unit(rng);
    if (pl == Placement::Thesis && Opt.placementTiltDeg <= 0.0)
    {
      continue; // the nominal mounting, bit for bit as before
    }
    const body::Segment seg = this->SensorSegment[i];
    const Eigen::Matrix3d nominal = body::sensorMounting(seg);
    Eigen::Matrix3d A = nominal;
    Eigen::Vector3d site = this->SensorSite[i];
    Eigen::Vector3d normal = nominal.col(2);
    if (pl != Placement::Thesis)
    {
      if (isLimb(seg))
      {
        // On the surface at the nominal distance from the bone line (the
        // segment's Y axis), at the nominal height.
        const double radius = std::abs(site.z());
        const double side = body::segmentSide(seg);
        switch (pl)
        {
          case Placement::Front:
            normal = Eigen::Vector3d::UnitX();
            break;
          case Placement::Lateral:
            normal = side * Eigen::Vector3d::UnitZ();
            break;
          case Placement::Posterior:
            normal = -Eigen::Vector3d::UnitX();
            break;
          default: // Random
            normal = body::rotY(around) * Eigen::Vector3d::UnitX();
            break;
        }
        site = Eigen::Vector3d(0.0, site.y(), 0.0) + radius * normal;
        A = axesFrom(-Eigen::Vector3d::UnitY(), normal);
      }
      // Turned on the surface: a random quarter turn (Front, Lateral,
      // Posterior) or any angle (Random).
      A = A * body::rotZ(pl == Placement::Random ? inPlane : 0.5 * M_PI * quarter);
    }
    if (tilt > 0.0)
    {
      const Eigen::Vector3d axis =
        std::cos(tiltAzimuth) * A.col(0) + std::sin(tiltAzimuth) * A.col(1);
      A = Eigen::AngleAxisd(tilt, axis.normalized()).toRotationMatrix() * A;
    }
    SensorTruth& tr = this->Truth[i];
    this->Axes[i] = A * tr.misalignment.toRotationMatrix();
    tr.misalignment = Eigen::Quaterniond(nominal.transpose() * this->Axes[i]).normalized();
    this->SensorSite[i] = site;
    this->SensorNormal[i] = normal;
  }
}

void VirtualSubject::setupWalking()
{
  // Distance at each stride's start.
  const double scale = kWalkingSpeed * Opt.speed * this->Stride;
  this->StrideDistance.assign(Opt.repetitions + 1, 0.0);
  for (int k = 0; k < Opt.repetitions; ++k)
  {
    this->StrideDistance[k + 1] =
      this->StrideDistance[k] + scale * walkBlendIntegral(k, 1.0, Opt.repetitions);
  }
  // The pelvis height over the gait cycle (at full amplitude): the lowest
  // sole point of the two feet (heel and toe tip, on the floor when standing)
  // is brought to the floor, approximated by its mean and second harmonic
  // (twice per stride: the two steps are mirror images), fitted by the
  // discrete Fourier series of kHeightSamples samples.
  this->PelvisHeight.fill(0.0);
  const body::SegmentLengths& L = this->Lengths;
  const Eigen::Vector3d heel(-0.038 * L.height, -L.ankleHeight, 0.0);
  const Eigen::Vector3d toe(L.foot, -L.ankleHeight, 0.0);
  std::array<double, 3> fit{};
  for (int j = 0; j < kHeightSamples; ++j)
  {
    const double c = static_cast<double>(j) / kHeightSamples;
    const body::Pose P =
      body::forwardKinematics(L, this->walkingStateAt(c, 1.0, 0.0), this->BodyToEarth);
    double lowest = std::numeric_limits<double>::infinity();
    for (body::Segment foot : { body::FootLeft, body::FootRight })
    {
      lowest = std::min({ lowest, P.toEarth(foot, heel).z(), P.toEarth(foot, toe).z() });
    }
    const double w = 2.0 * M_PI * c;
    fit[0] -= lowest / kHeightSamples;
    fit[1] -= 2.0 * lowest * std::cos(2.0 * w) / kHeightSamples;
    fit[2] -= 2.0 * lowest * std::sin(2.0 * w) / kHeightSamples;
  }
  this->PelvisHeight = fit;
}

void VirtualSubject::walkingProgress(double t, double& blend, double& distance) const
{
  const int n = Opt.repetitions;
  const double tau = (t - this->RepBegin) / this->Stride;
  if (n == 0 || tau <= 0.0)
  {
    blend = 0.0;
    distance = 0.0;
    return;
  }
  if (tau >= n)
  {
    blend = 0.0;
    distance = this->StrideDistance[n];
    return;
  }
  const int k = std::min(n - 1, static_cast<int>(std::floor(tau)));
  blend = walkBlend(tau, n);
  distance = this->StrideDistance[k] +
    kWalkingSpeed * Opt.speed * this->Stride * walkBlendIntegral(k, tau - k, n);
}

body::BodyState VirtualSubject::walkingState(double t) const
{
  double b = 0.0, distance = 0.0;
  this->walkingProgress(t, b, distance);
  // Gait phase of the right leg (0 at its heel strike); the left is half a
  // stride later. Before and after the strides b = 0: the anatomical pose.
  body::BodyState st = this->walkingStateAt((t - this->RepBegin) / this->Stride, b, distance);
  if (Opt.tPose && t < kTPoseHold + 1.0)
  {
    // Abduction about the body's X (the upper arm's parent frame equals it
    // in the still pose): the left arm's distal end to -Z, the right's to +Z.
    const double raise = 90.0 * kDeg * (1.0 - smoothStep7(t - kTPoseHold));
    st.joint[body::UpperArmLeft] = body::rotX(raise) * st.joint[body::UpperArmLeft];
    st.joint[body::UpperArmRight] = body::rotX(-raise) * st.joint[body::UpperArmRight];
  }
  return st;
}

body::BodyState VirtualSubject::walkingStateAt(double c, double b, double distance) const
{
  const auto& J = body::jointDefinitions(true);
  body::BodyState st;
  const double w = 2.0 * M_PI * c;
  const double rot = b * kPelvisRotation * std::cos(w);   // deg, right side forward at c = 0
  const double obl = -b * kPelvisObliquity * std::sin(w); // deg, + right side down
  const double tilt = b * (kPelvisTiltMean + kPelvisTilt * std::cos(2.0 * w)); // deg, + anterior
  st.pelvis = body::rotY(rot * kDeg) * body::rotX(obl * kDeg) * body::rotZ(-tilt * kDeg);
  const std::array<double, 3>& H = this->PelvisHeight;
  const double vertical = b * (H[0] + H[1] * std::cos(2.0 * w) + H[2] * std::sin(2.0 * w));
  const double sideways = b * kPelvisSway * std::sin(w); // + right
  st.pelvisPosition = Eigen::Vector3d(0.0, 0.0,
                        this->Lengths.ankleHeight + this->Lengths.thigh + this->Lengths.shank) +
    distance * this->BodyToEarth.col(0) + sideways * this->BodyToEarth.col(2) +
    vertical * Eigen::Vector3d::UnitZ();
  for (int k = 0; k < 2; ++k)
  {
    const double ck = k == 0 ? c + 0.5 : c; // left, right
    const double wk = 2.0 * M_PI * ck;
    const double hip = b * gait(kHipCurve, ck);
    const double abduction = -b * kHipAbduction * std::cos(wk - 2.0 * M_PI * 0.17);
    const double internal = b * kHipRotation * std::cos(wk - 2.0 * M_PI * 0.2);
    st.joint[body::ThighLeft + k] =
      body::jointRotation(J[JHipL + k], Eigen::Vector3d(hip, abduction, internal));
    st.joint[body::ShankLeft + k] =
      body::jointRotation(J[JKneeL + k], Eigen::Vector3d(b * gait(kKneeCurve, ck), 0, 0));
    st.joint[body::FootLeft + k] =
      body::jointRotation(J[JAnkleL + k], Eigen::Vector3d(b * gait(kAnkleCurve, ck), 0, 0));
    // Arms swing opposite to the leg of their side: forward (flexion about
    // the segment Z, the same sense on both sides) while that leg is behind.
    const double flexion = b * (kArmSwingMean - kArmSwing * std::cos(wk));
    st.joint[body::UpperArmLeft + k] = body::rotZ(flexion * kDeg);
    const double elbow = b * (kElbowMean - kElbowSwing * std::cos(wk));
    st.joint[body::ForearmLeft + k] =
      body::jointRotation(J[JElbowL + k], Eigen::Vector3d(elbow, 0, 0));
  }
  // The thorax counter-rotates (in space opposite to the pelvis) and
  // compensates the obliquity and tilt; the head keeps facing forward.
  st.joint[body::Thorax] = body::rotZ(tilt * kDeg) * body::rotX(-0.8 * obl * kDeg) *
    body::rotY(-kTrunkCounter * rot * kDeg);
  st.joint[body::Head] = body::rotY((kTrunkCounter - 1.0) * rot * kDeg);
  return st;
}

void VirtualSubject::softTissue(int i, double t, Eigen::Matrix3d& W, Eigen::Vector3d& site) const
{
  W = Eigen::Matrix3d::Identity();
  site = this->SensorSite[i];
  const body::Segment seg = this->SensorSegment[i];
  if (Opt.softTissueDeg <= 0.0 || this->offBody() || !isLimb(seg))
  {
    return;
  }
  const bool leg = seg == body::ThighLeft || seg == body::ThighRight || seg == body::ShankLeft ||
    seg == body::ShankRight;
  const bool thigh = seg == body::ThighLeft || seg == body::ThighRight;
  const bool upperArm = seg == body::UpperArmLeft || seg == body::UpperArmRight;
  const int which = leg ? (thigh ? 0 : 1) : (upperArm ? 2 : 3);
  const double frequency = kTissueFrequency[which];
  const int side = body::segmentSide(seg);
  double axial = 0.0, rock = 0.0;
  for (const TissueEvent& e : this->TissueEvents)
  {
    const double s = t - e.time;
    if (s <= 0.0 || s > kTissueHorizon || (leg && e.side != 0 && e.side != side))
    {
      continue;
    }
    const double env = e.amplitude * tissueEnvelope(s);
    axial += env * std::sin(2.0 * M_PI * frequency * s);
    rock += env * std::cos(2.0 * M_PI * frequency * s);
  }
  const double amplitude = Opt.softTissueDeg * kDeg * (leg ? 1.0 : kTissueArm) / tissuePeak(which);
  // About the bone line (the segment's Y axis through its origin) and rocking
  // about the surface tangent around the limb through the sensor.
  const Eigen::Matrix3d Ry = body::rotY(amplitude * axial);
  const Eigen::Vector3d tangent =
    Eigen::Vector3d::UnitY().cross(this->SensorNormal[i]).normalized();
  W = Ry * Eigen::AngleAxisd(kTissueTilt * amplitude * rock, tangent).toRotationMatrix();
  site = Ry * this->SensorSite[i];
}

void VirtualSubject::setupCalibration()
{
  // Hand-held motions (RandomSeed stream 5, drawn only for this task so that
  // the other tasks' streams are untouched).
  std::seed_seq calibSeed{ Opt.seed, 5u };
  std::mt19937_64 rng(calibSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> faceOf(0, 5), quarterOf(0, 3);
  const double T = Opt.calibration.rotation;
  this->CalibRamp = std::min(kCalibRampMax, 0.25 * T);
  this->CalibTauEnd = T - this->CalibRamp; // each ramp runs the clock for half its length
  const double tauEnd = this->CalibTauEnd;

  // Table frame: anterior (horizontal), left, up.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d anterior = this->BodyToEarth.col(0);
  anterior.z() = 0.0;
  anterior.normalize();
  const Eigen::Vector3d right = anterior.cross(up);
  Eigen::Matrix3d table;
  table.col(0) = anterior;
  table.col(1) = up.cross(anterior);
  table.col(2) = up;
  // The six faces a sensor can lie on: sensor axes in table coordinates.
  const std::array<Eigen::Matrix3d, 6> faces = { Eigen::Matrix3d::Identity(), body::rotX(M_PI),
    body::rotX(0.5 * M_PI), body::rotX(-0.5 * M_PI), body::rotY(0.5 * M_PI),
    body::rotY(-0.5 * M_PI) };

  const int n = this->sensorCount();
  const int rows = (n + kTableColumns - 1) / kTableColumns;
  const Eigen::Vector3d centre =
    kTableDistance * anterior + Eigen::Vector3d(0.0, 0.0, kTableHeight);
  // Angle rates that do not depend on the random choices: theta' <= 2 pi (1 + 2 kTiltShape) /
  // tauEnd.
  const double tiltRate = 2.0 * M_PI * (1.0 + 2.0 * kTiltShape) / tauEnd;
  // The tipping plane: the vertical plane of the earth's field, so that the
  // spin axis passes through gravity, the field and their opposites (the
  // tilt axis Rz(psi0) y is horizontal and normal to the field's horizontal part).
  const Eigen::Vector3d field = Opt.magnetic.earthField();
  const bool vertical = std::hypot(field.x(), field.y()) < 1e-9;
  const double fieldAzimuth = vertical ? 0.0 : std::atan2(field.y(), field.x());
  this->Calib.resize(n);
  for (int i = 0; i < n; ++i)
  {
    CalibrationMotion& c = this->Calib[i];
    const int col = i % kTableColumns, row = i / kTableColumns;
    c.site = centre +
      kTableSpacing *
        ((col - 0.5 * (kTableColumns - 1)) * right + (row - 0.5 * (rows - 1)) * anterior);
    const int face = faceOf(rng);
    const int quarter = quarterOf(rng);
    c.rest = table * body::rotZ(0.5 * M_PI * quarter) * faces[face];
    const double jitter = kTiltJitter * (2.0 * unit(rng) - 1.0);
    const double flip = unit(rng) < 0.5 ? 0.0 : M_PI;
    c.tiltAzimuth = vertical ? 2.0 * M_PI * unit(rng) : fieldAzimuth + jitter + flip;
    const double spinRate = kSpinRateMin + (kSpinRateMax - kSpinRateMin) * unit(rng);
    const double sign = unit(rng) < 0.5 ? -1.0 : 1.0;
    // Whole turns, so that the spin ends where it began; fewer if the bound
    // on |omega| would be exceeded (only for short rotations).
    double turns = std::max(1.0, std::round(spinRate * tauEnd / (2.0 * M_PI)));
    while (turns > 1.0 && 2.0 * M_PI * turns / tauEnd + tiltRate > kRateBound - 0.1)
    {
      turns -= 1.0;
    }
    c.spinTurns = sign * turns;
    const double windRate = 2.0 * M_PI * turns / tauEnd + tiltRate;
    const double irregular = std::max(0.0, std::min(kIrregularRate, kRateBound - windRate));
    const double share[3] = { 0.4, 0.3, 0.3 }; // chi, psi, theta
    for (int a = 0; a < 3; ++a)
    {
      // Harmonic k adds at most amplitude x 2 pi k / tauEnd to the angle's rate.
      double weights[3], sum = 0.0;
      for (int j = 0; j < 3; ++j)
      {
        c.angle[a][j].frequency = 3.0 + std::floor(13.0 * unit(rng)); // 3..15 periods
        c.angle[a][j].phase = 2.0 * M_PI * unit(rng);
        weights[j] = 0.5 + 0.5 * unit(rng);
        sum += weights[j] * 2.0 * M_PI * c.angle[a][j].frequency / tauEnd;
      }
      for (int j = 0; j < 3; ++j)
      {
        c.angle[a][j].amplitude = share[a] * irregular * weights[j] / sum;
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      double weights[3], sum = 0.0;
      for (int j = 0; j < 3; ++j)
      {
        c.wobble[a][j].frequency = 0.2 + 0.5 * unit(rng); // Hz of tau
        c.wobble[a][j].phase = 2.0 * M_PI * unit(rng);
        weights[j] = 0.5 + 0.5 * unit(rng);
        sum += weights[j];
      }
      for (int j = 0; j < 3; ++j)
      {
        c.wobble[a][j].amplitude = kWobble * weights[j] / sum;
      }
    }
  }
}

void VirtualSubject::calibrationClock(double t, double& tau, double& rate) const
{
  const double s = t - Opt.calibration.stillBefore;
  const double T = Opt.calibration.rotation;
  const double Tr = this->CalibRamp;
  if (s <= 0.0)
  {
    tau = 0.0;
    rate = 0.0;
  }
  else if (s >= T)
  {
    tau = this->CalibTauEnd;
    rate = 0.0;
  }
  else if (s < Tr)
  {
    tau = Tr * smoothStep7Integral(s / Tr);
    rate = smoothStep7(s / Tr);
  }
  else if (s <= T - Tr)
  {
    tau = 0.5 * Tr + (s - Tr);
    rate = 1.0;
  }
  else
  {
    tau = this->CalibTauEnd - Tr * smoothStep7Integral((T - s) / Tr);
    rate = smoothStep7((T - s) / Tr);
  }
}

void VirtualSubject::calibrationPose(int i, double t, Eigen::Matrix3d& R, Eigen::Vector3d& p) const
{
  const CalibrationMotion& c = this->Calib[i];
  double tau = 0.0, rate = 0.0;
  this->calibrationClock(t, tau, rate);
  const double u = tau / this->CalibTauEnd;
  // Harmonics over whole periods of the rotation: zero at both ends.
  double extra[3] = { 0.0, 0.0, 0.0 };
  for (int a = 0; a < 3; ++a)
  {
    for (const Harmonic& h : c.angle[a])
    {
      extra[a] +=
        h.amplitude * (std::sin(2.0 * M_PI * h.frequency * u + h.phase) - std::sin(h.phase));
    }
  }
  const double chi = 2.0 * M_PI * c.spinTurns * u + extra[0];
  const double psi = extra[1];
  const double theta = 2.0 * M_PI * u + kTiltShape * std::sin(4.0 * M_PI * u) + extra[2];
  R = body::rotZ(c.tiltAzimuth + psi) * body::rotY(theta) * body::rotZ(chi) *
    body::rotZ(-c.tiltAzimuth) * c.rest;
  Eigen::Vector3d held(0.0, 0.0, kLift);
  for (int a = 0; a < 3; ++a)
  {
    for (const Harmonic& h : c.wobble[a])
    {
      held[a] += h.amplitude * std::sin(2.0 * M_PI * h.frequency * tau + h.phase);
    }
  }
  p = c.site + rate * held;
}

body::BodyState VirtualSubject::state(double t) const
{
  if (Opt.task == Task::Walking)
  {
    return this->walkingState(t);
  }
  const auto& J = body::jointDefinitions(true);
  const bool natural = Opt.naturalMotion;
  std::array<double, 2> elev{}, internal{}, elbow{}, hip{}, knee{}, ankle{};
  double trunk = 0.0;

  // The one phase that can be active at t (phases do not overlap).
  auto it = std::upper_bound(this->Phases.begin(), this->Phases.end(), t,
    [](double v, const Phase& ph) { return v < ph.start; });
  if (it != this->Phases.begin())
  {
    const Phase& ph = *(it - 1);
    const double p = bump(ph, t);
    if (p > 0.0)
    {
      if (ph.kind == Phase::Clap)
      {
        for (int k = 0; k < 2; ++k)
        {
          elev[k] += 40.0 * p;
          internal[k] += 30.0 * p;
          elbow[k] += 90.0 * p;
        }
      }
      else
      {
        switch (Opt.task)
        {
          case Task::ShoulderAbduction:
            for (int k = 0; k < 2; ++k)
            {
              elev[k] += 90.0 * ph.amplitude * p;
              elbow[k] += natural ? 6.0 * p : 0.0;
            }
            break;
          case Task::ElbowFlexion:
            for (int k = 0; k < 2; ++k)
            {
              elbow[k] += 90.0 * ph.amplitude * p;
              elev[k] += natural ? 5.0 * p : 0.0;
            }
            break;
          case Task::HipFlexion:
          {
            const int k = ph.side > 0 ? 1 : 0;
            hip[k] += 90.0 * ph.amplitude * p;
            knee[k] += 90.0 * ph.amplitude2 * p;
            ankle[k] += natural ? -15.0 * p : 0.0;
            trunk += natural ? -3.0 * p : 0.0;
            break;
          }
          case Task::QuietStanding:
          case Task::SensorCalibration: // no phases: never reached
          case Task::Walking:           // walkingState: never reached
            break;
        }
      }
    }
  }

  // Plane of elevation: the clap's outside the repetition block, the task's
  // inside. It only switches while the elevation is exactly 0 (in the 1 s
  // still phases), where the humerus does not depend on it (see below).
  double plane = 100.0;
  const bool inReps = t > this->RepBegin - 0.5 && t < this->RepEnd + 0.5;
  if (inReps && Opt.task == Task::ShoulderAbduction)
  {
    plane = 0.0;
  }
  else if (inReps && Opt.task == Task::ElbowFlexion)
  {
    plane = 90.0;
  }

  body::BodyState st;
  // Quiet standing: inverted-pendulum sway about the ankles.
  double swayF = 0.0, swayR = 0.0;
  if (Opt.task == Task::QuietStanding)
  {
    for (int k = 0; k < 3; ++k)
    {
      swayF +=
        this->SwayAmpF[k] * std::sin(2.0 * M_PI * this->SwayFreqF[k] * t + this->SwayPhaseF[k]);
      swayR +=
        this->SwayAmpR[k] * std::sin(2.0 * M_PI * this->SwayFreqR[k] * t + this->SwayPhaseR[k]);
    }
    st.feetOnGround = true;
  }
  // Leaning forward turns the body about -Z, to the right about +X.
  const Eigen::Matrix3d forward = body::rotZ(-swayF * kDeg);
  const Eigen::Matrix3d sideways = body::rotX(swayR * kDeg);
  st.pelvis = forward;
  st.pelvisPosition = Eigen::Vector3d(0.0, 0.0, this->Lengths.ankleHeight) +
    (this->Lengths.thigh + this->Lengths.shank) *
      (this->BodyToEarth * forward * sideways * Eigen::Vector3d::UnitY());

  for (int k = 0; k < 2; ++k)
  {
    const double side = k == 0 ? -1.0 : 1.0;
    const int o = k; // left = 0, right = 1 within each joint pair
    // Humerus: axial = internal - plane so that at elevation 0 the humerus is
    // rotY(internal) whatever the plane: rotY(p) rotX(0) rotY(i - p) = rotY(i).
    st.joint[body::UpperArmLeft + k] =
      body::jointRotation(J[JShoulderL + o], Eigen::Vector3d(plane, elev[k], internal[k] - plane));
    // Scapular elevation with the arm (the shoulder joint rises).
    st.joint[body::ScapulaLeft + k] = body::rotX(-side * 0.12 * elev[k] * kDeg);
    st.joint[body::ForearmLeft + k] =
      body::jointRotation(J[JElbowL + o], Eigen::Vector3d(elbow[k], 0, 0));
    st.joint[body::HandLeft + k] = Eigen::Matrix3d::Identity();
    st.joint[body::ThighLeft + k] =
      sideways * body::jointRotation(J[JHipL + o], Eigen::Vector3d(hip[k], 0, 0));
    st.joint[body::ShankLeft + k] =
      body::jointRotation(J[JKneeL + o], Eigen::Vector3d(knee[k], 0, 0));
    st.joint[body::FootLeft + k] =
      body::jointRotation(J[JAnkleL + o], Eigen::Vector3d(ankle[k], 0, 0));
  }
  st.joint[body::Thorax] = body::jointRotation(J[JTrunk], Eigen::Vector3d(trunk, 0, 0));
  st.joint[body::Head] = Eigen::Matrix3d::Identity();
  return st;
}

body::Pose VirtualSubject::pose(double t) const
{
  return body::forwardKinematics(this->Lengths, this->state(t), this->BodyToEarth);
}

Eigen::Vector3d VirtualSubject::fieldAt(const Eigen::Vector3d& p, double t) const
{
  const MagneticEnvironment& m = Opt.magnetic;
  Eigen::Vector3d field = m.earthField();
  const bool inSpace =
    m.disturbanceRadius <= 0.0 || (p - m.disturbanceCentre).norm() < m.disturbanceRadius;
  const bool inTime =
    m.disturbanceEnd <= m.disturbanceStart || (t >= m.disturbanceStart && t < m.disturbanceEnd);
  if (inSpace && inTime)
  {
    field += m.disturbance;
  }
  if (!m.floorDisturbance.isZero(0.0))
  {
    const double z = std::max(0.0, p.z()) / m.floorDisturbanceHeight;
    field += m.floorDisturbance / (1.0 + z * z * z);
  }
  return field;
}

std::vector<VirtualSubject::SensorKinematics> VirtualSubject::sensors(double t) const
{
  const Eigen::Vector3d gravity(0.0, 0.0, -kGravity);
  if (this->offBody())
  {
    // The same 5-point differences of the analytic hand-held motion.
    std::vector<SensorKinematics> out(this->Truth.size());
    for (int i = 0; i < this->sensorCount(); ++i)
    {
      std::array<Eigen::Matrix3d, 5> R;
      std::array<Eigen::Vector3d, 5> p;
      for (int j = 0; j < 5; ++j)
      {
        this->calibrationPose(i, t + (j - 2) * kStep, R[j], p[j]);
      }
      const Eigen::Vector3d p0 = p[2];
      for (auto& x : p)
      {
        x -= p0;
      }
      const Eigen::Matrix3d Rdot = (R[0] - 8.0 * R[1] + 8.0 * R[3] - R[4]) / (12.0 * kStep);
      const Eigen::Vector3d acc =
        (-p[4] + 16.0 * p[3] - 30.0 * p[2] + 16.0 * p[1] - p[0]) / (12.0 * kStep * kStep);
      SensorKinematics& k = out[i];
      k.R = R[2];
      k.position = p0;
      k.angularVelocity = body::vee(R[2].transpose() * Rdot);
      k.acceleration = acc;
      k.specificForce = R[2].transpose() * (acc - gravity);
    }
    return out;
  }
  // 5-point central differences of the analytic pose (see the header).
  std::array<body::Pose, 5> P;
  for (int j = 0; j < 5; ++j)
  {
    P[j] = this->pose(t + (j - 2) * kStep);
  }
  std::vector<SensorKinematics> out(this->Truth.size());
  const bool wobble = Opt.softTissueDeg > 0.0;
  for (std::size_t i = 0; i < this->Truth.size(); ++i)
  {
    const body::Segment seg = this->SensorSegment[i];
    std::array<Eigen::Matrix3d, 5> R;
    std::array<Eigen::Vector3d, 5> p;
    Eigen::Vector3d site = this->SensorSite[i];
    if (wobble)
    {
      // The sensor moving on the soft tissue (see SOFT TISSUE).
      std::array<Eigen::Matrix3d, 5> W;
      std::array<Eigen::Vector3d, 5> x;
      for (int j = 0; j < 5; ++j)
      {
        this->softTissue(static_cast<int>(i), t + (j - 2) * kStep, W[j], x[j]);
      }
      site = x[2];
      for (int j = 0; j < 5; ++j)
      {
        R[j] = P[j].R[seg] * W[j] * this->Axes[i];
        p[j] = P[j].toEarth(seg, x[j]) - P[2].toEarth(seg, site);
      }
    }
    else
    {
      for (int j = 0; j < 5; ++j)
      {
        R[j] = P[j].R[seg] * this->Axes[i];
        p[j] = P[j].toEarth(seg, this->SensorSite[i]) - P[2].toEarth(seg, this->SensorSite[i]);
      }
    }
    const Eigen::Matrix3d Rdot = (R[0] - 8.0 * R[1] + 8.0 * R[3] - R[4]) / (12.0 * kStep);
    const Eigen::Vector3d acc =
      (-p[4] + 16.0 * p[3] - 30.0 * p[2] + 16.0 * p[1] - p[0]) / (12.0 * kStep * kStep);
    SensorKinematics& k = out[i];
    k.R = R[2];
    k.position = P[2].toEarth(seg, site);
    k.angularVelocity = body::vee(R[2].transpose() * Rdot);
    k.acceleration = acc;
    k.specificForce = R[2].transpose() * (acc - gravity);
  }
  return out;
}

Result simulate(const Options& opt, const ProgressFunction& progress)
{
  const VirtualSubject subject(opt);
  const auto& L = subject.lengths();
  const double fs = opt.samplingRate;
  const double fm = opt.markers.rate;
  const double T = subject.duration();
  const std::size_t N = rowCount(T, fs);
  const std::size_t M = rowCount(T, fm);
  const int ns = subject.sensorCount();
  require(static_cast<double>(N) * ns <= kMaxSamples && static_cast<double>(M) * 30 <= kMaxSamples,
    "trial too long for the sampling rates (" + num(T) + " s); lower the rate or the repetitions");

  Result r;
  r.duration = T;
  r.truth = subject.truth();
  r.earthField = opt.magnetic.earthField();

  auto initTable = [&](SignalTable& tab, std::size_t rows, double rate)
  {
    tab.samplingFrequency = rate;
    tab.time.resize(rows);
    for (std::size_t k = 0; k < rows; ++k)
    {
      tab.time[k] = static_cast<double>(k) / rate;
    }
  };
  initTable(r.imu, N, fs);
  initTable(r.orientation, N, fs);
  initTable(r.jointAngles, N, fs);
  initTable(r.jointCentres, N, fs);
  initTable(r.markers, M, fm);

  const std::vector<std::string> xyz = { "x", "y", "z" };
  for (int i = 0; i < ns; ++i)
  {
    const std::string& pt = subject.sensorName(i);
    r.imu.addSignal(pt, "ACCEL", "m/s^2", xyz);
    r.imu.addSignal(pt, "GYRO", "rad/s", xyz);
    r.imu.addSignal(pt, "MAGN", "uT", xyz);
    r.orientation.addSignal(pt, "ORNT", "n/a", { "w", "x", "y", "z" });
  }
  const auto& joints = body::jointDefinitions(opt.includeHead);
  for (const auto& j : joints)
  {
    r.jointAngles.addSignal(
      j.name, "JNTANG", "deg", { j.components[0], j.components[1], j.components[2] });
  }
  for (int l = 0; l < body::LandmarkCount; ++l)
  {
    r.jointCentres.addSignal(body::landmarkName(static_cast<body::Landmark>(l)), "POS", "m", xyz);
  }
  const auto markerDefs = body::markerSet(L);
  for (const auto& m : markerDefs)
  {
    r.markers.addSignal(m.name, "POS", "m", xyz);
  }

  // Per-sample noise (RandomSeed stream 3); numbers are drawn whatever the
  // stds so that the stream does not depend on which errors are enabled.
  std::seed_seq noiseSeed{ opt.seed, 3u };
  std::mt19937_64 noiseRng(noiseSeed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const SensorErrors& e = opt.errors;
  const bool ideal = e.ideal;
  const double gyroStd = ideal ? 0.0 : e.gyroNoiseDensity * std::sqrt(fs);
  const double accelStd = ideal ? 0.0 : e.accelNoiseDensity * std::sqrt(fs);
  const double magStd = ideal ? 0.0 : e.magNoiseStd;
  const double walkStd = ideal ? 0.0 : e.gyroBiasRandomWalk * std::sqrt(1.0 / fs);
  const double gyroFS = ideal ? 0.0 : e.gyroFullScale, gyroLSB = ideal ? 0.0 : e.gyroLSB;
  const double accelFS = ideal ? 0.0 : e.accelFullScale, accelLSB = ideal ? 0.0 : e.accelLSB;
  const double magFS = ideal ? 0.0 : e.magFullScale, magLSB = ideal ? 0.0 : e.magLSB;

  std::vector<Eigen::Vector3d> gyroBias(ns);
  std::vector<Eigen::Quaterniond> lastQ(ns, Eigen::Quaterniond::Identity());
  for (int i = 0; i < ns; ++i)
  {
    gyroBias[i] = r.truth[i].gyroBias;
  }
  const std::size_t total = N + M;
  const std::size_t every = std::max<std::size_t>(1, total / 100);
  auto report = [&](std::size_t done)
  {
    if (progress && done % every == 0 &&
      !progress(static_cast<double>(done) / std::max<std::size_t>(1, total)))
    {
      throw std::runtime_error("IMUVirtualSubject: aborted");
    }
  };

  for (std::size_t k = 0; k < N; ++k)
  {
    const double t = r.imu.time[k];
    const auto kin = subject.sensors(t);
    for (int i = 0; i < ns; ++i)
    {
      const auto& s = kin[i];
      const SensorTruth& tr = r.truth[i];
      Signal& acc = r.imu.signals[3 * i];
      Signal& gyr = r.imu.signals[3 * i + 1];
      Signal& mag = r.imu.signals[3 * i + 2];
      const Eigen::Vector3d m =
        tr.magSoftIron * (s.R.transpose() * subject.fieldAt(s.position, t)) + tr.magHardIron;
      for (int c = 0; c < 3; ++c)
      {
        const double ng = normal(noiseRng), na = normal(noiseRng), nm = normal(noiseRng);
        gyr.at(k, c) =
          sensorChannel(s.angularVelocity[c] + gyroBias[i][c] + gyroStd * ng, gyroFS, gyroLSB);
        acc.at(k, c) =
          sensorChannel(s.specificForce[c] + tr.accelBias[c] + accelStd * na, accelFS, accelLSB);
        mag.at(k, c) = sensorChannel(m[c] + magStd * nm, magFS, magLSB);
        gyroBias[i][c] += walkStd * normal(noiseRng);
      }
      const Eigen::Quaterniond q = body::continuousQuaternion(s.R, lastQ[i]);
      lastQ[i] = q;
      Signal& o = r.orientation.signals[i];
      o.at(k, 0) = q.w();
      o.at(k, 1) = q.x();
      o.at(k, 2) = q.y();
      o.at(k, 3) = q.z();
    }
    const body::Pose P = subject.pose(t);
    for (std::size_t j = 0; j < joints.size(); ++j)
    {
      const Eigen::Vector3d a =
        body::jointAnglesDeg(joints[j], P.R[joints[j].parent], P.R[joints[j].child]);
      for (int c = 0; c < 3; ++c)
      {
        r.jointAngles.signals[j].at(k, c) = a[c];
      }
    }
    for (int l = 0; l < body::LandmarkCount; ++l)
    {
      for (int c = 0; c < 3; ++c)
      {
        r.jointCentres.signals[l].at(k, c) = P.landmark[l][c];
      }
    }
    report(k);
  }

  // Optical markers (RandomSeed stream 4): noise and gaps (NaN runs).
  std::seed_seq markerSeed{ opt.seed, 4u };
  std::mt19937_64 markerRng(markerSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::exponential_distribution<double> gapLength(1.0 / opt.markers.gapMeanLength);
  const double gapProbability = opt.markers.gapRate / fm;
  std::vector<long long> gapLeft(markerDefs.size(), 0), missing(markerDefs.size(), 0);
  for (std::size_t k = 0; k < M; ++k)
  {
    const double t = r.markers.time[k];
    const body::Pose P = subject.pose(t);
    for (std::size_t m = 0; m < markerDefs.size(); ++m)
    {
      const Eigen::Vector3d x = P.toEarth(markerDefs[m].segment, markerDefs[m].local);
      Signal& s = r.markers.signals[m];
      for (int c = 0; c < 3; ++c)
      {
        s.at(k, c) = x[c] + opt.markers.noiseStd * normal(markerRng);
      }
      if (gapProbability > 0.0 && gapLeft[m] == 0 && unit(markerRng) < gapProbability)
      {
        gapLeft[m] = std::max<long long>(1, std::llround(gapLength(markerRng) * fm));
      }
      if (gapLeft[m] > 0)
      {
        --gapLeft[m];
        ++missing[m];
        for (int c = 0; c < 3; ++c)
        {
          s.at(k, c) = std::numeric_limits<double>::quiet_NaN();
        }
      }
    }
    report(N + k);
  }
  for (std::size_t m = 0; m < markerDefs.size(); ++m)
  {
    if (missing[m] > 0)
    {
      r.markers.missingPerChannel[r.markers.signals[m].name()] = missing[m];
    }
  }

  // Metadata.
  std::map<std::string, std::string> common = { { "TaskName", taskName(opt.task) },
    { "TaskNumber", std::to_string(static_cast<int>(opt.task)) },
    { "Repetitions", std::to_string(opt.repetitions) }, { "Speed", num(opt.speed) },
    { "RandomSeed", std::to_string(opt.seed) }, { "Duration", num(T) },
    { "RepetitionsBegin", num(subject.repetitionsBegin()) },
    { "RepetitionsEnd", num(subject.repetitionsEnd()) }, { "BodyHeight", num(L.height) },
    { "HeadingDeg", num(opt.headingDeg) }, { "TrackingSystemName", "IMUVirtualSubject" },
    { "Manufacturer", "simulated" } };
  r.imu.metadata = common;
  r.imu.metadata["IdealSensors"] = ideal ? "1" : "0";
  r.imu.metadata["GyroNoiseDensity"] = num(e.gyroNoiseDensity);
  r.imu.metadata["GyroBiasStd"] = num(e.gyroBiasStd);
  r.imu.metadata["GyroBiasRandomWalk"] = num(e.gyroBiasRandomWalk);
  r.imu.metadata["GyroFullScale"] = num(e.gyroFullScale);
  r.imu.metadata["GyroLSB"] = num(e.gyroLSB);
  r.imu.metadata["AccelNoiseDensity"] = num(e.accelNoiseDensity);
  r.imu.metadata["AccelBiasStd"] = num(e.accelBiasStd);
  r.imu.metadata["AccelFullScale"] = num(e.accelFullScale);
  r.imu.metadata["AccelLSB"] = num(e.accelLSB);
  r.imu.metadata["MagHardIronStd"] = num(e.magHardIronStd);
  r.imu.metadata["MagSoftIronStd"] = num(e.magSoftIronStd);
  r.imu.metadata["MagNoiseStd"] = num(e.magNoiseStd);
  r.imu.metadata["MagFullScale"] = num(e.magFullScale);
  r.imu.metadata["MagLSB"] = num(e.magLSB);
  r.imu.metadata["MagneticFieldEarth"] = vec(r.earthField);
  r.imu.metadata["MagneticDisturbance"] = vec(opt.magnetic.disturbance);
  r.imu.metadata["MountingMisalignmentDeg"] = num(opt.misalignmentDeg);
  r.imu.metadata["SensorModel"] = "gyro = omega + b(t) + n; accel = R^T(a - g) + b + n; magn = S "
                                  "R^T m + h + n; then saturation and quantisation";
  r.orientation.metadata = common;
  r.orientation.metadata["TrackingSystemName"] = "IMUVirtualSubject ground truth";
  r.jointAngles.metadata = common;
  r.jointAngles.metadata["TrackingSystemName"] = "IMUVirtualSubject ground truth";
  r.jointAngles.metadata["JointCoordinateSystems"] =
    "ISB: Cardan Z-X-Y (flexion, abduction, internal rotation); shoulder Euler Y-X-Y (plane of "
    "elevation, elevation, axial rotation)";
  r.jointCentres.metadata = common;
  r.jointCentres.metadata["TrackingSystemName"] = "IMUVirtualSubject ground truth";
  r.markers.metadata = common;
  r.markers.metadata["TrackingSystemName"] = "optical";
  r.markers.metadata["Manufacturer"] = "simulated";
  r.markers.metadata["MarkerNoiseStd"] = num(opt.markers.noiseStd);
  if (subject.offBody())
  {
    // Only for task 4, so that the other tasks' metadata stay as they were.
    for (SignalTable* tab : { &r.imu, &r.orientation, &r.jointAngles, &r.jointCentres, &r.markers })
    {
      tab->metadata["CalibrationStillBefore"] = num(opt.calibration.stillBefore);
      tab->metadata["CalibrationRotation"] = num(opt.calibration.rotation);
      tab->metadata["CalibrationStillAfter"] = num(opt.calibration.stillAfter);
    }
    r.imu.metadata["TaskDescription"] =
      "sensors off the body on a table 1 m in front of the subject: still, rotated through all "
      "directions by hand, still (thesis ch. V); the subject stands still in the anatomical pose";
  }
  // The placement, wobble, floor disturbance and walking keys only when used,
  // so that the other trials' metadata stay as they were.
  std::map<std::string, std::string> extra;
  if (opt.placement != Placement::Thesis || opt.placementTiltDeg > 0.0)
  {
    extra["Placement"] = placementName(opt.placement);
    extra["PlacementTiltDeg"] = num(opt.placementTiltDeg);
  }
  if (opt.softTissueDeg > 0.0)
  {
    extra["SoftTissueDeg"] = num(opt.softTissueDeg);
  }
  if (!opt.magnetic.floorDisturbance.isZero(0.0))
  {
    r.imu.metadata["MagneticFloorDisturbance"] = vec(opt.magnetic.floorDisturbance);
    r.imu.metadata["MagneticFloorDisturbanceHeight"] = num(opt.magnetic.floorDisturbanceHeight);
  }
  if (opt.task == Task::Walking)
  {
    extra["StrideDuration"] = num(subject.strideDuration());
    extra["WalkingSpeed"] = num(kWalkingSpeed * opt.speed);
    r.imu.metadata["TaskDescription"] = std::string("level walking in the facing direction: ") +
      (opt.tPose ? "2 s still in a T-pose, the arms lowered over 1 s, 1 s still in the anatomical "
                   "pose"
                 : "2 s still in the anatomical pose") +
      ", Repetitions strides blended in and out over the first and last, 2 s still";
    if (opt.tPose)
    {
      extra["ReferencePose"] = "T-pose";
    }
  }
  for (SignalTable* tab : { &r.imu, &r.orientation, &r.jointAngles, &r.jointCentres, &r.markers })
  {
    for (const auto& kv : extra)
    {
      tab->metadata[kv.first] = kv.second;
    }
  }
  if (progress)
  {
    progress(1.0);
  }
  return r;
}

} // namespace sim
} // namespace imu
