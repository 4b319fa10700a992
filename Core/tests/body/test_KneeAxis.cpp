// SPDX-License-Identifier: BSD-3-Clause
// Functional knee-axis calibration (imu/body/KneeAxis.h, Skeleton's
// functionalKneeAxis) against independent references:
// - a synthetic hinge written out here: known segment motion (thigh swinging
//   in 3D, body turning), a known flexion profile f(t) about the thigh's Z,
//   random sensor mountings, gyroscopes from the analytic angular velocity
//   of that rotation, accelerometers from the positions (5-point second
//   differences of the analytic chain), noise; the fit must find the axes
//   the mountings put there, and the corrected skeleton must read f(t);
// - the virtual subject's task C (its own ground-truth joint angles) with
//   both shank sensors worn 115 deg around the shank (true orientations,
//   gyroscopes and accelerometers with the default sensor errors).
#include "imu/base/Constants.h"
#include "imu/body/BodyModel.h"
#include "imu/body/BodyRotation.h"
#include "imu/body/KneeAxis.h"
#include "imu/body/Skeleton.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace imu;
using namespace imu::body;
using namespace imu::skeleton;

namespace
{
const double kG = 9.80665;

/// r(t): 0 before 1 s, smooth step to 1 at 2 s; and its derivative.
double ramp(double t, double* d = nullptr)
{
  const double u = std::min(1.0, std::max(0.0, t - 1.0));
  if (d)
  {
    *d = (t > 1.0 && t < 2.0) ? 6.0 * u * (1.0 - u) : 0.0;
  }
  return u * u * (3.0 - 2.0 * u);
}

/// a(t) = r(t) amp sin(2 pi f t + p) and its derivative.
double wave(double t, double amp, double freq, double phase, double* d)
{
  double dr = 0.0;
  const double r = ramp(t, &dr);
  const double w = 2.0 * M_PI * freq;
  *d = dr * amp * std::sin(w * t + phase) + r * amp * w * std::cos(w * t + phase);
  return r * amp * std::sin(w * t + phase);
}

/// The synthetic leg: pelvis (hip) fixed at 1 m height; the body turns
/// slowly about the vertical (psi), the thigh swings (phi about Z, hip
/// flexion), ab/adducts (beta, X) and rotates (gamma, Y); the knee flexes by
/// f(t) = r(t) kneeAmp (1 - cos(2 pi 0.8 t)) / 2 about the thigh's Z:
///   R_thigh = Rz_earth(psi) B0 rotZ(phi) rotX(beta) rotY(gamma),
///   R_shank = R_thigh rotZ(-f).
struct Leg
{
  double side = 1.0;
  double kneeAmp = 70.0 * kDeg;
  double thigh = 0.43, shank = 0.43;

  struct State
  {
    Eigen::Matrix3d Rt, Rs; // segment-to-earth
    Eigen::Vector3d wt, ws; // segment angular velocity in segment axes (rad/s)
    double flexion = 0.0;   // rad
  };

  State at(double t) const
  {
    double dpsi, dphi, dbeta, dgamma, dr;
    const double psi = wave(t, 40.0 * kDeg, 0.04, 0.0, &dpsi);
    const double phi = wave(t, 30.0 * kDeg, 0.8, 0.0, &dphi);
    const double beta = side * wave(t, 8.0 * kDeg, 0.37, 1.0, &dbeta);
    dbeta *= side;
    const double gamma = side * wave(t, 10.0 * kDeg, 0.53, 2.0, &dgamma);
    dgamma *= side;
    const double r = ramp(t, &dr);
    const double w = 2.0 * M_PI * 0.8;
    const double f = r * kneeAmp * 0.5 * (1.0 - std::cos(w * t - 0.9));
    const double df = dr * kneeAmp * 0.5 * (1.0 - std::cos(w * t - 0.9)) +
      r * kneeAmp * 0.5 * w * std::sin(w * t - 0.9);
    State s;
    const Eigen::Matrix3d Rz = rotZ(phi), Rx = rotX(beta), Ry = rotY(gamma);
    s.Rt = rotZ(psi) * bodyFrame(0.0) * Rz * Rx * Ry;
    s.Rs = s.Rt * rotZ(-f);
    // Body-frame rate of a product of rotations: each factor's rate seen
    // through the factors to its right.
    s.wt = s.Rt.transpose() * Eigen::Vector3d::UnitZ() * dpsi +
      (Rx * Ry).transpose() * Eigen::Vector3d::UnitZ() * dphi +
      Ry.transpose() * Eigen::Vector3d::UnitX() * dbeta + Eigen::Vector3d::UnitY() * dgamma;
    s.ws = rotZ(-f).transpose() * s.wt - Eigen::Vector3d::UnitZ() * df;
    s.flexion = f;
    return s;
  }

  /// Sensor positions (earth): mid-thigh and mid-shank, 7 cm lateral.
  std::pair<Eigen::Vector3d, Eigen::Vector3d> sites(double t) const
  {
    const State s = at(t);
    const Eigen::Vector3d hip(side * 0.09, 0.0, 1.0);
    const Eigen::Vector3d lateral(0.0, 0.0, side * 0.07);
    const Eigen::Vector3d knee = hip + s.Rt * Eigen::Vector3d(0.0, -thigh, 0.0);
    return { hip + s.Rt * (Eigen::Vector3d(0.0, -0.5 * thigh, 0.0) + lateral),
      knee + s.Rs * (Eigen::Vector3d(0.0, -0.5 * shank, 0.0) + lateral) };
  }

  /// Linear accelerations of the two sites (5-point second differences).
  std::pair<Eigen::Vector3d, Eigen::Vector3d> accelerations(double t) const
  {
    const double h = 1e-3;
    std::pair<Eigen::Vector3d, Eigen::Vector3d> a{ Eigen::Vector3d::Zero(),
      Eigen::Vector3d::Zero() };
    const double c[5] = { -1.0, 16.0, -30.0, 16.0, -1.0 };
    for (int k = 0; k < 5; ++k)
    {
      const auto p = sites(t + (k - 2) * h);
      a.first += c[k] * p.first;
      a.second += c[k] * p.second;
    }
    a.first /= 12.0 * h * h;
    a.second /= 12.0 * h * h;
    return a;
  }
};

Eigen::Matrix3d randomRotation(std::mt19937& rng)
{
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

void putQuat(Signal& s, std::size_t k, const Eigen::Matrix3d& R)
{
  const Eigen::Quaterniond q(R);
  s.at(k, 0) = q.w();
  s.at(k, 1) = q.x();
  s.at(k, 2) = q.y();
  s.at(k, 3) = q.z();
}

void put3(Signal& s, std::size_t k, const Eigen::Vector3d& v)
{
  for (int c = 0; c < 3; ++c)
  {
    s.at(k, c) = v[c];
  }
}

double axisErrorDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) / kDeg;
}

/// Both legs of the synthetic subject as a table: per sensor ORNT in its own
/// earth frame (random heading, as 6D fusion gives), GYRO and ACCEL with
/// noise. Mountings: thighs nominal tilted 10 deg about the segment X (the
/// per-sensor-heading N-pose finds that exactly), shanks random.
struct Synthetic
{
  SignalTable table;
  std::array<Eigen::Matrix3d, 2> thighA, shankA;
  std::vector<double> flexionDeg[2];
  std::vector<Eigen::Vector3d> gyro[2][2]; // [leg][thigh, shank]
};

Synthetic makeSynthetic(
  double kneeAmpDeg, unsigned seed, bool withAccel = true, bool commonEarth = false)
{
  Synthetic out;
  std::mt19937 rng(seed);
  std::normal_distribution<double> gyroNoise(0.0, 0.02), accNoise(0.0, 0.05);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI);
  const double fs = 100.0;
  const std::size_t rows = 4000;
  out.table.samplingFrequency = fs;
  for (std::size_t k = 0; k < rows; ++k)
  {
    out.table.time.push_back(static_cast<double>(k) / fs);
  }
  const char* names[2][2] = { { "upper_leg_left", "lower_leg_left" },
    { "upper_leg_right", "lower_leg_right" } };
  for (int leg = 0; leg < 2; ++leg)
  {
    Leg L;
    L.side = leg == 0 ? -1.0 : 1.0;
    L.kneeAmp = kneeAmpDeg * kDeg;
    const Segment th = leg == 0 ? ThighLeft : ThighRight, sh = leg == 0 ? ShankLeft : ShankRight;
    out.thighA[leg] = rotX(10.0 * kDeg) * sensorMounting(th);
    out.shankA[leg] = randomRotation(rng);
    const Eigen::Matrix3d A[2] = { out.thighA[leg], out.shankA[leg] };
    Eigen::Matrix3d earth[2] = { rotZ(heading(rng)), rotZ(heading(rng)) };
    if (commonEarth)
    {
      earth[0] = earth[1] = Eigen::Matrix3d::Identity(); // one shared ENU frame (magnetometer)
    }
    Signal* q[2];
    Signal* g[2];
    Signal* a[2] = { nullptr, nullptr };
    for (int s = 0; s < 2; ++s)
    {
      q[s] = &out.table.addSignal(names[leg][s], "ORNT", "", { "w", "x", "y", "z" });
      g[s] = &out.table.addSignal(names[leg][s], "GYRO", "rad/s", { "x", "y", "z" });
      if (withAccel)
      {
        a[s] = &out.table.addSignal(names[leg][s], "ACCEL", "m/s^2", { "x", "y", "z" });
      }
    }
    for (std::size_t k = 0; k < rows; ++k)
    {
      const double t = out.table.time[k];
      const Leg::State st = L.at(t);
      out.flexionDeg[leg].push_back(st.flexion / kDeg);
      const Eigen::Matrix3d Rseg[2] = { st.Rt, st.Rs };
      const Eigen::Vector3d wseg[2] = { st.wt, st.ws };
      const auto acc = L.accelerations(t);
      const Eigen::Vector3d lin[2] = { acc.first, acc.second };
      for (int s = 0; s < 2; ++s)
      {
        const Eigen::Matrix3d Rs = Rseg[s] * A[s]; // sensor-to-earth
        putQuat(*q[s], k, earth[s] * Rs);
        const Eigen::Vector3d w = A[s].transpose() * wseg[s] +
          Eigen::Vector3d(gyroNoise(rng), gyroNoise(rng), gyroNoise(rng));
        put3(*g[s], k, w);
        out.gyro[leg][s].push_back(w);
        if (a[s])
        {
          const Eigen::Vector3d f = Rs.transpose() * (lin[s] + Eigen::Vector3d(0.0, 0.0, kG)) +
            Eigen::Vector3d(accNoise(rng), accNoise(rng), accNoise(rng));
          put3(*a[s], k, f);
        }
      }
    }
  }
  return out;
}

Options legOptions(bool functional)
{
  Options o;
  o.mapping = defaultMapping(
    { "upper_leg_left", "lower_leg_left", "upper_leg_right", "lower_leg_right" }, false);
  o.mounting = Mounting::NPosePerSensorHeading;
  o.referenceStart = 0.0;
  o.referenceEnd = 0.9;
  o.functionalKneeAxis = functional;
  return o;
}

/// Largest |knee flexion - truth| (deg) after 1 s.
double worstFlexionError(const Skeleton& sk, const Synthetic& syn, int leg)
{
  const SignalTable a = sk.jointAngles();
  const Signal* knee = a.find(leg == 0 ? "knee_left_JNTANG" : "knee_right_JNTANG");
  double worst = 0.0;
  for (std::size_t k = 100; k < a.rows(); ++k)
  {
    worst = std::max(worst, std::abs(knee->at(k, 0) - syn.flexionDeg[leg][k]));
  }
  return worst;
}
}

TEST(KneeAxis, FitRecoversSyntheticHingeAxes)
{
  const Synthetic syn = makeSynthetic(70.0, 11);
  for (int leg = 0; leg < 2; ++leg)
  {
    const HingeAxisFit fit = fitHingeAxes(syn.gyro[leg][0], syn.gyro[leg][1]);
    ASSERT_TRUE(fit.ok);
    // The true axes: segment Z in each sensor's axes.
    const Eigen::Vector3d j1 = syn.thighA[leg].transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d j2 = syn.shankA[leg].transpose() * Eigen::Vector3d::UnitZ();
    EXPECT_LT(axisErrorDeg(fit.j1, j1), 1.0) << "leg " << leg;
    EXPECT_LT(axisErrorDeg(fit.j2, j2), 1.0) << "leg " << leg;
    EXPECT_NEAR(fit.j1.norm(), 1.0, 1e-12);
    // Residual of the order of the gyroscope noise (0.02 rad/s per axis).
    EXPECT_LT(fit.rmsResidual, 0.05);
    EXPECT_GT(fit.samples, 1000u);
  }
}

TEST(KneeAxis, NoMotionGivesNoFit)
{
  std::vector<Eigen::Vector3d> still(500, Eigen::Vector3d(0.01, -0.02, 0.005));
  const HingeAxisFit fit = fitHingeAxes(still, still);
  EXPECT_FALSE(fit.ok);
  EXPECT_EQ(fit.samples, 0u);
}

TEST(KneeAxis, RotationAboutYOntoZ)
{
  double a = 0.0;
  const Eigen::Vector3d v(0.3, 0.5, -0.8);
  const Eigen::Vector3d w = rotationAboutYOntoZ(v, &a) * v;
  EXPECT_NEAR(w.x(), 0.0, 1e-15);
  EXPECT_NEAR(w.y(), 0.5, 1e-15);
  EXPECT_NEAR(w.z(), std::hypot(0.3, 0.8), 1e-15);
  EXPECT_NEAR(a, std::atan2(-0.3, -0.8), 1e-15);
}

TEST(KneeAxis, CorrectedSkeletonReadsTheSyntheticFlexion)
{
  const Synthetic syn = makeSynthetic(70.0, 11);
  const Skeleton without(legOptions(false), syn.table);
  const Skeleton with(legOptions(true), syn.table);
  ASSERT_EQ(with.kneeAxes().size(), 2u);
  for (int leg = 0; leg < 2; ++leg)
  {
    const KneeAxisCalibration& kc = with.kneeAxes()[leg];
    EXPECT_TRUE(kc.applied) << kc.message;
    EXPECT_EQ(kc.signRule, "acceleration") << kc.message;
    EXPECT_GT(kc.accelCorrelation, 0.1) << kc.message;
    // The synthetic flexion is 0..70 deg; the rejected sign reads 2 phi - f.
    EXPECT_LT(kc.otherSignP5, -10.0) << kc.message;
    EXPECT_LT(worstFlexionError(with, syn, leg), 1.0) << kc.message;
    EXPECT_GT(worstFlexionError(without, syn, leg), 10.0);
    // The fitted thigh axis is the thigh's segment Z.
    EXPECT_LT(axisErrorDeg(kc.thighAxisInSegment, Eigen::Vector3d::UnitZ()), 1.0);
    EXPECT_GT(kc.thighAxisInSegment.z(), 0.0);
  }
  // A line per leg in the notes, none in the warnings but the unmapped segments'.
  EXPECT_EQ(with.notes().size(), 2u);
  for (const auto& w : with.warnings())
  {
    EXPECT_EQ(w.find("knee axis"), std::string::npos) << w;
  }
  // The reference pose is kept: both shanks read 0 flexion in the window.
  const SignalTable angles = with.jointAngles();
  const Signal* knee = angles.find("knee_right_JNTANG");
  EXPECT_NEAR(knee->at(50, 0), 0.0, 0.5);
}

TEST(KneeAxis, SharedEarthFrameSignFromTheEarthFrameAxes)
{
  // NPose with one earth frame: the N-pose already gives the true shank
  // mounting, so the functional axis must turn it by about 0 (not 180) deg.
  const Synthetic syn = makeSynthetic(70.0, 14, true, true);
  Options o = legOptions(true);
  o.mounting = Mounting::NPose;
  o.referenceHeadingDeg = 0.0;
  const Skeleton with(o, syn.table);
  for (int leg = 0; leg < 2; ++leg)
  {
    const KneeAxisCalibration& kc = with.kneeAxes()[leg];
    EXPECT_TRUE(kc.applied) << kc.message;
    EXPECT_EQ(kc.signRule, "earth-frame axes");
    EXPECT_LT(std::abs(kc.rotationDeg), 1.0) << kc.message;
    EXPECT_LT(worstFlexionError(with, syn, leg), 1.0) << kc.message;
  }
}

TEST(KneeAxis, WithoutAccelerometersTheHyperextensionPriorDecides)
{
  const Synthetic syn = makeSynthetic(70.0, 12, false);
  const Skeleton with(legOptions(true), syn.table);
  for (int leg = 0; leg < 2; ++leg)
  {
    const KneeAxisCalibration& kc = with.kneeAxes()[leg];
    EXPECT_TRUE(kc.applied) << kc.message;
    EXPECT_EQ(kc.signRule, "hyperextension prior");
    EXPECT_LT(worstFlexionError(with, syn, leg), 1.0) << kc.message;
  }
}

TEST(KneeAxis, TooLittleKneeMotionKeepsTheMountingWithAWarning)
{
  const Synthetic syn = makeSynthetic(3.0, 13); // the thigh swings, the knee hardly flexes
  const Skeleton with(legOptions(true), syn.table);
  const Skeleton without(legOptions(false), syn.table);
  for (int leg = 0; leg < 2; ++leg)
  {
    EXPECT_FALSE(with.kneeAxes()[leg].applied) << with.kneeAxes()[leg].message;
    EXPECT_LT(
      (with.calibration()[2 + leg].sensorToSegment - without.calibration()[2 + leg].sensorToSegment)
        .norm(),
      1e-12);
  }
  int warned = 0;
  for (const auto& w : with.warnings())
  {
    warned += w.find("too little knee motion") != std::string::npos;
  }
  EXPECT_EQ(warned, 2);
}

TEST(KneeAxis, BadWindowIsAnError)
{
  const Synthetic syn = makeSynthetic(70.0, 11);
  Options o = legOptions(true);
  o.kneeAxisStart = 10.0;
  o.kneeAxisEnd = 5.0;
  EXPECT_THROW(Skeleton(o, syn.table), SkeletonError);
  o.kneeAxisEnd = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Skeleton(o, syn.table), SkeletonError);
  // A window of only still samples: a warning, no correction.
  o.kneeAxisStart = 0.0;
  o.kneeAxisEnd = 0.9;
  const Skeleton still(o, syn.table);
  EXPECT_FALSE(still.kneeAxes()[0].applied);
  EXPECT_NE(still.kneeAxes()[0].message.find("too little knee motion"), std::string::npos)
    << still.kneeAxes()[0].message;
}

TEST(KneeAxis, VirtualSubjectTaskCWithShanksTurned115Degrees)
{
  sim::Options so;
  so.task = sim::Task::HipFlexion;
  so.repetitions = 4;
  so.samplingRate = 60.0; // default sensor errors (noise, bias, quantisation)
  const sim::Result r = sim::simulate(so);
  // Both shank sensors worn 115 deg around the shank: actual axes
  // A' = rotY(115 deg) A, so R_s' = R_s M and w' = M^T w, f' = M^T f with
  // M = A^T rotY A (the accelerometer's small lever-arm change on the other
  // side of the shank is ignored).
  SignalTable in = r.imu;
  for (const auto& s : r.orientation.signals)
  {
    in.signals.push_back(s);
  }
  for (const char* point : { "lower_leg_left", "lower_leg_right" })
  {
    const Segment seg = std::string(point) == "lower_leg_left" ? ShankLeft : ShankRight;
    const Eigen::Matrix3d A = sensorMounting(seg);
    const Eigen::Matrix3d M = A.transpose() * rotY(115.0 * kDeg) * A;
    Signal* q = in.find(std::string(point) + "_ORNT");
    Signal* g = in.find(std::string(point) + "_GYRO");
    Signal* f = in.find(std::string(point) + "_ACCEL");
    ASSERT_TRUE(q && g && f);
    for (std::size_t k = 0; k < in.rows(); ++k)
    {
      const Eigen::Quaterniond qk(q->at(k, 0), q->at(k, 1), q->at(k, 2), q->at(k, 3));
      putQuat(*q, k, qk.toRotationMatrix() * M);
      put3(*g, k, M.transpose() * Eigen::Vector3d(g->at(k, 0), g->at(k, 1), g->at(k, 2)));
      put3(*f, k, M.transpose() * Eigen::Vector3d(f->at(k, 0), f->at(k, 1), f->at(k, 2)));
    }
  }
  Options o;
  std::vector<std::string> pts;
  for (const auto& s : r.orientation.signals)
  {
    pts.push_back(s.point);
  }
  o.mapping = defaultMapping(pts, false);
  o.lengths = sim::resolveLengths(so.body);
  o.mounting = Mounting::NPosePerSensorHeading;
  o.referenceStart = 0.2;
  o.referenceEnd = 1.8; // the still start, before the clap
  auto rmse = [&](const Skeleton& sk, const char* joint, int c = 0)
  {
    const SignalTable a = sk.jointAngles();
    const Signal* got = a.find(std::string(joint) + "_JNTANG");
    const Signal* truth = r.jointAngles.find(std::string(joint) + "_JNTANG");
    double s = 0.0;
    for (std::size_t k = 0; k < a.rows(); ++k)
    {
      const double d = got->at(k, c) - truth->at(k, c);
      s += d * d;
    }
    return std::sqrt(s / static_cast<double>(a.rows()));
  };
  const Skeleton without(o, in);
  o.functionalKneeAxis = true;
  const Skeleton with(o, in);
  for (const char* joint : { "knee_left", "knee_right" })
  {
    const double off = rmse(without, joint), on = rmse(with, joint);
    std::printf("%s flexion RMSE: %.2f deg without, %.2f deg with the functional knee axis; "
                "abduction %.2f / %.2f, rotation %.2f / %.2f\n",
      joint, off, on, rmse(without, joint, 1), rmse(with, joint, 1), rmse(without, joint, 2),
      rmse(with, joint, 2));
    // Task C flexes hip and knee together by 90 deg, so the shank stays
    // nearly vertical and its heading error shows only as about 1-1.6 deg
    // of flexion and 0.6-1 deg of ab/adduction RMSE (measured); corrected,
    // both fall by more than ten times.
    EXPECT_GT(off, 0.8) << joint;
    EXPECT_LT(on, 0.1) << joint;
    EXPECT_LT(10.0 * on, off) << joint;
    EXPECT_GT(rmse(without, joint, 1), 0.5) << joint;
    EXPECT_LT(rmse(with, joint, 1), 0.2) << joint;
  }
  for (const auto& kc : with.kneeAxes())
  {
    EXPECT_TRUE(kc.applied) << kc.message;
    std::printf("%s\n", kc.message.c_str());
  }
  // The corrected shank mountings are near the worn ones, rotY(115 deg) A.
  // Task C excites the fit poorly: hip and knee flex together, so the shank
  // hardly rotates (w2 ~ 0 leaves j2 loosely determined; measured 5.2 and
  // 2.6 deg off), and an error about the shank's own long axis cancels in
  // its angles here (the frame correction turns with it while the shank
  // stays vertical). The synthetic hinge above holds the axes to 1 deg.
  for (const auto& c : with.calibration())
  {
    if (c.segment == ShankLeft || c.segment == ShankRight)
    {
      const Eigen::Matrix3d worn = rotY(115.0 * kDeg) * sensorMounting(c.segment);
      const double err = Eigen::AngleAxisd(c.sensorToSegment * worn.transpose()).angle() / kDeg;
      std::printf("%s: corrected mounting %.2f deg from the worn one\n", c.point.c_str(), err);
      EXPECT_LT(err, 8.0) << c.point;
    }
  }
}

TEST(KneeAxis, LowPassRemovesSoftTissueWobbleBeforeTheFit)
{
  // Wobble about the thigh's and shank's long axes (12 Hz, 8 and 4 rad/s),
  // as the qmt recording's sensors show at heel strike.
  const Synthetic syn = makeSynthetic(70.0, 11);
  const int leg = 1;
  std::vector<Eigen::Vector3d> w1 = syn.gyro[leg][0], w2 = syn.gyro[leg][1];
  for (std::size_t k = 0; k < w1.size(); ++k)
  {
    const double t = syn.table.time[k];
    const double s = std::sin(2.0 * M_PI * 12.0 * t) * ramp(t);
    w1[k] += syn.thighA[leg].transpose() * Eigen::Vector3d(0.0, 8.0 * s, 0.0);
    w2[k] += syn.shankA[leg].transpose() * Eigen::Vector3d(0.0, 4.0 * s, 0.0);
  }
  const Eigen::Vector3d j1 = syn.thighA[leg].transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d j2 = syn.shankA[leg].transpose() * Eigen::Vector3d::UnitZ();
  const HingeAxisFit raw = fitHingeAxes(w1, w2);
  const HingeAxisFit filtered =
    fitHingeAxes(lowPassVectors(w1, 100.0, 3.0), lowPassVectors(w2, 100.0, 3.0));
  std::printf("thigh axis error: raw %.1f deg, low-passed %.2f deg\n", axisErrorDeg(raw.j1, j1),
    axisErrorDeg(filtered.j1, j1));
  EXPECT_GT(axisErrorDeg(raw.j1, j1), 5.0);
  EXPECT_LT(axisErrorDeg(filtered.j1, j1), 2.0);
  EXPECT_LT(axisErrorDeg(filtered.j2, j2), 2.0);
  // The filter itself, against the digital Butterworth magnitude (bilinear
  // transform): forward and backward, the gain at f is |H|^2 =
  // 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^4) for order 2, phase zero.
  auto gain = [](double f)
  {
    const double r = std::tan(M_PI * f / 100.0) / std::tan(M_PI * 3.0 / 100.0);
    return 1.0 / (1.0 + std::pow(r, 4));
  };
  std::vector<Eigen::Vector3d> v(2000);
  for (std::size_t k = 0; k < v.size(); ++k)
  {
    const double t = static_cast<double>(k) / 100.0;
    v[k] = Eigen::Vector3d(std::sin(2.0 * M_PI * 0.5 * t), std::sin(2.0 * M_PI * 12.0 * t), 1.0);
  }
  const auto f = lowPassVectors(v, 100.0, 3.0);
  for (std::size_t k = 300; k < 1700; ++k)
  {
    EXPECT_NEAR(f[k].x(), gain(0.5) * v[k].x(), 1e-5);
    EXPECT_NEAR(f[k].y(), gain(12.0) * v[k].y(), 1e-5);
    EXPECT_NEAR(f[k].z(), 1.0, 1e-9);
  }
  // A NaN splits the runs; a run shorter than the padding becomes NaN.
  v[1000] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  v[1005] = v[1000];
  const auto g = lowPassVectors(v, 100.0, 3.0);
  EXPECT_FALSE(g[1000].allFinite());
  EXPECT_FALSE(g[1002].allFinite());
  EXPECT_TRUE(g[999].allFinite());
  EXPECT_TRUE(g[1006].allFinite());
}
