// SPDX-License-Identifier: BSD-3-Clause
// Tests of the virtual subject against independent references: strapdown
// integration of its own gyroscope/accelerometer, analytic derivatives of the
// motion profile, geometry of the joint centres (the thesis's Eq. 3 angle
// between segment vectors), the frame definitions written out by hand, and
// the sensor error model against the reported truth.
#include "imu/base/Constants.h"
#include "imu/body/BodyModel.h"
#include "imu/body/BodyRotation.h"
#include "imu/base/TrackedPoints.h"
#include "imu/sim/VirtualSubject.h"
#include "sim/SimTestSupport.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>

using namespace imu;
using namespace imu::sim;
using namespace imu::sim::testsupport;

namespace
{

} // namespace

TEST(VirtualSubject, SmoothStepIsC3)
{
  EXPECT_EQ(smoothStep7(0.0), 0.0);
  EXPECT_EQ(smoothStep7(1.0), 1.0);
  EXPECT_NEAR(smoothStep7(0.5), 0.5, 1e-15);
  // Derivatives at the ends vanish: S(u) ~ 35 u^4 near 0.
  const double u = 1e-3;
  EXPECT_NEAR(smoothStep7(u) / std::pow(u, 4), 35.0, 0.1);
  EXPECT_NEAR((1.0 - smoothStep7(1.0 - u)) / std::pow(u, 4), 35.0, 0.1);
}

TEST(VirtualSubject, FramesAndMountingInAnatomicalPose)
{
  for (double heading : { 0.0, 90.0 })
  {
    Options o = ideal(Task::ShoulderAbduction, 1, 60);
    o.headingDeg = heading;
    VirtualSubject vs(o);
    const auto kin = vs.sensors(0.5);
    // Written out by hand from the spec: facing North, right = East; facing
    // East (heading 90), right = South.
    const Eigen::Vector3d fwd =
      heading == 0.0 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(1, 0, 0);
    const Eigen::Vector3d right =
      heading == 0.0 ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(0, -1, 0);
    const Eigen::Vector3d up(0, 0, 1), ex(1, 0, 0), ez(0, 0, 1);
    auto R = [&](const std::string& name)
    {
      for (int i = 0; i < vs.sensorCount(); ++i)
      {
        if (vs.sensorName(i) == name)
        {
          return kin[i].R;
        }
      }
      throw std::runtime_error("no sensor " + name);
    };
    const double tol = 1e-12;
    EXPECT_LT((R("pelvis") * ex - right).norm(), tol);
    EXPECT_LT((R("pelvis") * ez + fwd).norm(), tol);
    EXPECT_LT((R("sternum") * ex - up).norm(), tol);
    EXPECT_LT((R("sternum") * ez - fwd).norm(), tol);
    EXPECT_LT((R("shoulder_left") * ex + right).norm(), tol);
    EXPECT_LT((R("shoulder_right") * ex - right).norm(), tol);
    EXPECT_LT((R("shoulder_right") * ez + fwd).norm(), tol);
    for (const char* seg : { "upper_arm", "forearm", "upper_leg", "lower_leg" })
    {
      EXPECT_LT((R(std::string(seg) + "_left") * ex + up).norm(), tol) << seg;
      EXPECT_LT((R(std::string(seg) + "_left") * ez + right).norm(), tol) << seg;
      EXPECT_LT((R(std::string(seg) + "_right") * ez - right).norm(), tol) << seg;
    }
    EXPECT_LT((R("hand_right") * ex + up).norm(), tol);
    EXPECT_LT((R("hand_right") * ez + fwd).norm(), tol);
    EXPECT_LT((R("foot_left") * ex - fwd).norm(), tol);
    EXPECT_LT((R("foot_left") * ez - up).norm(), tol);
    for (const auto& k : kin)
    {
      EXPECT_NEAR(k.R.determinant(), 1.0, 1e-12);
    }
    // Winter: hip at 0.530 H, shoulders at 0.818 H, finger tips at 0.377 H.
    const body::Pose P = vs.pose(0.5);
    EXPECT_NEAR(P.landmark[body::LmHipLeft].z(), 0.530 * 1.75, 1e-9);
    EXPECT_NEAR(P.landmark[body::LmShoulderRight].z(), 0.818 * 1.75, 1e-9);
    EXPECT_NEAR(P.landmark[body::LmFingerRight].z(), 0.377 * 1.75,
      0.002 * 1.75); // Winter's fractions sum to 0.378
    EXPECT_NEAR(P.landmark[body::LmAnkleRight].z(), 0.039 * 1.75, 1e-9);
    EXPECT_NEAR((P.landmark[body::LmShoulderRight] - P.landmark[body::LmShoulderLeft]).norm(),
      0.259 * 1.75, 1e-9);
    EXPECT_GT(
      (P.landmark[body::LmShoulderRight] - P.landmark[body::LmShoulderLeft]).dot(right), 0.0);
    EXPECT_GT((P.landmark[body::LmToeLeft] - P.landmark[body::LmAnkleLeft]).dot(fwd), 0.0);
  }
}

TEST(VirtualSubject, ClinicalSignConventionsByGeometry)
{
  // Each clinical motion of +30 deg checked against what it means anatomically.
  body::SegmentLengths L = body::winterSegmentLengths(1.75);
  const Eigen::Matrix3d RB = body::bodyFrame(0.0);
  const Eigen::Vector3d X = RB.col(0), Z = RB.col(2); // anterior, right
  for (int k = 0; k < 2; ++k)
  {
    const double side = k == 0 ? -1.0 : 1.0;
    const std::string s = k == 0 ? "_left" : "_right";
    auto posed = [&](body::Segment seg, const std::string& joint, const Eigen::Vector3d& a)
    {
      body::BodyState st;
      st.pelvisPosition = Eigen::Vector3d(0, 0, 0.93);
      st.joint[seg] = body::jointRotation(body::jointDefinition(joint + s), a);
      return body::forwardKinematics(L, st, RB);
    };
    const body::Pose rest = body::forwardKinematics(
      L,
      []
      {
        body::BodyState st;
        st.pelvisPosition = Eigen::Vector3d(0, 0, 0.93);
        return st;
      }(),
      RB);
    const int K = body::LmKneeLeft + k, A = body::LmAnkleLeft + k, E = body::LmElbowLeft + k,
              W = body::LmWristLeft + k, T = body::LmToeLeft + k;
    const body::Segment thigh = k == 0 ? body::ThighLeft : body::ThighRight;
    const body::Segment shank = k == 0 ? body::ShankLeft : body::ShankRight;
    const body::Segment foot = k == 0 ? body::FootLeft : body::FootRight;
    const body::Segment arm = k == 0 ? body::UpperArmLeft : body::UpperArmRight;
    const body::Segment fore = k == 0 ? body::ForearmLeft : body::ForearmRight;
    // Hip flexion: knee moves anterior; abduction: lateral; internal rotation: toes medial.
    EXPECT_GT((posed(thigh, "hip", { 30, 0, 0 }).landmark[K] - rest.landmark[K]).dot(X), 0.1) << s;
    EXPECT_GT(side * (posed(thigh, "hip", { 0, 30, 0 }).landmark[K] - rest.landmark[K]).dot(Z), 0.1)
      << s;
    EXPECT_LT(
      side * (posed(thigh, "hip", { 0, 0, 30 }).landmark[T] - rest.landmark[T]).dot(Z), -0.05)
      << s;
    // Knee flexion: ankle moves posterior.
    EXPECT_LT((posed(shank, "knee", { 30, 0, 0 }).landmark[A] - rest.landmark[A]).dot(X), -0.1)
      << s;
    // Ankle dorsiflexion: toes up.
    EXPECT_GT((posed(foot, "ankle", { 30, 0, 0 }).landmark[T] - rest.landmark[T]).z(), 0.05) << s;
    // Elbow flexion: wrist anterior.
    EXPECT_GT((posed(fore, "elbow", { 30, 0, 0 }).landmark[W] - rest.landmark[W]).dot(X), 0.1) << s;
    // Shoulder: plane 0 elevation 30 = abduction (elbow lateral); plane 90 = flexion (anterior).
    EXPECT_GT(
      side * (posed(arm, "shoulder", { 0, 30, 0 }).landmark[E] - rest.landmark[E]).dot(Z), 0.1)
      << s;
    EXPECT_GT((posed(arm, "shoulder", { 90, 30, -90 }).landmark[E] - rest.landmark[E]).dot(X), 0.1)
      << s;
    // Shoulder internal rotation with the elbow flexed: the hand swings medially.
    body::BodyState st;
    st.pelvisPosition = Eigen::Vector3d(0, 0, 0.93);
    st.joint[fore] = body::jointRotation(body::jointDefinition("elbow" + s), { 90, 0, 0 });
    const Eigen::Vector3d w0 = body::forwardKinematics(L, st, RB).landmark[W];
    st.joint[arm] = body::jointRotation(body::jointDefinition("shoulder" + s), { 0, 0, 30 });
    const Eigen::Vector3d w1 = body::forwardKinematics(L, st, RB).landmark[W];
    EXPECT_LT(side * (w1 - w0).dot(Z), -0.05) << s;
  }
  // Trunk flexion: neck moves anterior.
  body::BodyState st;
  st.joint[body::Thorax] = body::jointRotation(body::jointDefinition("trunk"), { 30, 0, 0 });
  EXPECT_GT(body::forwardKinematics(L, st, RB).landmark[body::LmNeck].dot(X), 0.1);
}

TEST(VirtualSubject, JointAngleDecompositionRoundTrip)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& j : body::jointDefinitions(true))
  {
    for (int n = 0; n < 200; ++n)
    {
      Eigen::Vector3d a(170 * u(rng), 80 * u(rng), 170 * u(rng));
      if (j.sequence == body::JointSequence::EulerYXY)
      {
        a[1] = 90.0 + 85.0 * u(rng); // elevation in (5, 175)
      }
      const Eigen::Matrix3d rel = body::jointRotation(j, a);
      const Eigen::Matrix3d parent = body::bodyFrame(33.0);
      const Eigen::Vector3d back = body::jointAnglesDeg(j, parent, parent * rel);
      EXPECT_LT((back - a).norm(), 1e-8) << j.name;
    }
  }
  // Elevation 0: plane reported 0, the turn in the axial rotation.
  const auto& sh = body::jointDefinition("shoulder_right");
  const Eigen::Vector3d a =
    body::jointAnglesDeg(sh, Eigen::Matrix3d::Identity(), body::jointRotation(sh, { 40, 0, 10 }));
  EXPECT_NEAR(a[0], 0.0, 1e-9);
  EXPECT_NEAR(a[1], 0.0, 1e-9);
  EXPECT_NEAR(a[2], 50.0, 1e-9);
}

// Regression: with R(1,1) one ulp below 1 (arm hanging, elevation 0) acos
// gives sin b = 1.5e-8 and the regular branch used to split the rounding
// noise in R(0,1), R(2,1), R(1,0), R(1,2) into arbitrary plane and axial
// angles. Expected values by hand: R = rotY(c) has a = 0, b = 0 and the turn c;
// R = rotX(pi) rotY(c) has a = 0, b = pi and c.
TEST(VirtualSubject, EulerYXYOneUlpFromSingularity)
{
  const double below1 = std::nextafter(1.0, 0.0);
  for (double c : { 0.0, 0.7, -2.5 })
  {
    for (double sign : { 1.0, -1.0 })
    {
      Eigen::Matrix3d R = body::rotY(c);
      R(1, 1) = below1;
      // Rounding noise of the size a product of rotations leaves.
      R(0, 1) = 1e-17;
      R(2, 1) = -3e-17;
      R(1, 0) = 2e-17;
      R(1, 2) = 1e-17;
      const Eigen::Vector3d e = body::toEulerYXY(R, sign);
      EXPECT_NEAR(e[0], 0.0, 1e-12) << "c " << c << " sign " << sign;
      EXPECT_NEAR(e[1], 0.0, 1e-7) << "c " << c << " sign " << sign;
      EXPECT_NEAR(e[2], c, 1e-12) << "c " << c << " sign " << sign;
      EXPECT_LT((body::fromEulerYXY(e) - R).norm(), 1e-7);
    }
    // The other singularity, b = pi, with R(1,1) one ulp above -1.
    Eigen::Matrix3d F = body::rotX(M_PI) * body::rotY(c);
    F(1, 1) = std::nextafter(-1.0, 0.0);
    F(0, 1) = -2e-17;
    F(2, 1) = 1e-17;
    F(1, 0) = 1e-17;
    F(1, 2) = 3e-17;
    const Eigen::Vector3d f = body::toEulerYXY(F, 1.0);
    EXPECT_NEAR(f[0], 0.0, 1e-12) << "c " << c;
    EXPECT_NEAR(f[1], M_PI, 1e-7) << "c " << c;
    EXPECT_NEAR(f[2], c, 1e-12) << "c " << c;
  }
  // Through the shoulder's clinical angles: identity one ulp off reads zero.
  const auto& sh = body::jointDefinition("shoulder_left");
  Eigen::Matrix3d child = Eigen::Matrix3d::Identity();
  child(1, 1) = below1;
  child(0, 1) = 1e-17;
  child(2, 1) = -1e-17;
  child(1, 0) = -1e-17;
  child(1, 2) = 2e-17;
  const Eigen::Vector3d a = body::jointAnglesDeg(sh, Eigen::Matrix3d::Identity(), child);
  EXPECT_LT(a.norm(), 1e-5) << a.transpose();
  // Just outside the threshold (b = 1e-6 rad) the regular branch still
  // recovers a known plane and axial rotation.
  const Eigen::Vector3d abc(0.4, 1e-6, -0.9);
  const Eigen::Vector3d back = body::toEulerYXY(body::fromEulerYXY(abc), 1.0);
  EXPECT_NEAR(back[0], abc[0], 1e-8);
  EXPECT_NEAR(back[1], abc[1], 1e-9);
  EXPECT_NEAR(back[2], abc[2], 1e-8);
}

TEST(VirtualSubject, AnatomicalPoseGivesZeroAngles)
{
  for (Task task : { Task::ShoulderAbduction, Task::ElbowFlexion, Task::HipFlexion })
  {
    const Result r = simulate(ideal(task, 2, 50));
    for (const auto& s : r.jointAngles.signals)
    {
      for (std::size_t k : { std::size_t(0), r.jointAngles.rows() - 1 })
      {
        EXPECT_LT(row3(s, k).norm(), 1e-9) << s.name() << " row " << k;
      }
    }
  }
}

TEST(VirtualSubject, GyroscopeIntegratesToGroundTruth)
{
  // Task C at 1000 Hz: all 16 sensors.
  const Result fast = simulate(ideal(Task::HipFlexion, 2, 1000));
  const Result slow = simulate(ideal(Task::HipFlexion, 2, 100));
  for (const auto& pt : trackedPointNames())
  {
    const double eFast = gyroIntegrationError(fast, pt);
    const double eSlow = gyroIntegrationError(slow, pt);
    EXPECT_LT(eFast, 0.05) << pt;
    if (eSlow > 1e-6) // sensors that move at all
    {
      EXPECT_LT(eFast, 0.1 * eSlow) << pt << " error must shrink with the rate";
    }
  }
  // The same for the arm tasks on the moving sensors.
  for (Task task : { Task::ShoulderAbduction, Task::ElbowFlexion })
  {
    const Result r = simulate(ideal(task, 2, 1000));
    for (const char* pt : { "upper_arm_left", "forearm_right", "hand_left", "shoulder_right" })
    {
      EXPECT_LT(gyroIntegrationError(r, pt), 0.05) << pt;
    }
  }
}

TEST(VirtualSubject, GyroscopeMatchesAnalyticElbowRate)
{
  // Task B without natural motion: the upper arm is still and the forearm turns
  // about the elbow's Z axis only, at rate d/dt [90 a S(u)]; the right forearm
  // sensor's z is +Z, the left's -Z.
  Options o = ideal(Task::ElbowFlexion, 2, 200);
  o.naturalMotion = false;
  const VirtualSubject vs(o);
  const Result r = simulate(o);
  const Signal& gl = sig(r.imu, "forearm_left_GYRO");
  const Signal& gr = sig(r.imu, "forearm_right_GYRO");
  const Phase& ph = vs.phases()[1];
  ASSERT_EQ(ph.kind, Phase::Repetition);
  auto dS = [](double u)
  {
    return u <= 0.0 || u >= 1.0
      ? 0.0
      : 140 * std::pow(u, 3) - 420 * std::pow(u, 4) + 420 * std::pow(u, 5) - 140 * std::pow(u, 6);
  };
  double peak = 0.0;
  for (std::size_t k = 0; k < r.imu.rows(); ++k)
  {
    const double t = r.imu.time[k];
    if (t < ph.start - 0.5 || t > ph.end())
    {
      continue; // the clap and the other repetitions are not modelled here
    }
    const double amp = 90.0 * kDeg * ph.amplitude;
    const double rate = amp * dS((t - ph.start) / ph.up) / ph.up -
      amp * dS((t - ph.start - ph.up - ph.hold) / ph.down) / ph.down;
    peak = std::max(peak, rate);
    EXPECT_NEAR(gr.at(k, 2), rate, 1e-6) << t;
    EXPECT_NEAR(gl.at(k, 2), -rate, 1e-6) << t;
    EXPECT_NEAR(gr.at(k, 0), 0.0, 1e-6);
    EXPECT_NEAR(gr.at(k, 1), 0.0, 1e-6);
  }
  EXPECT_GT(peak, 1.0);
}

TEST(VirtualSubject, AccelerometerMatchesAnalyticCircularMotion)
{
  // Task B without natural motion: a forearm point at r from the elbow moves on
  // a circle about the elbow's Z axis (earth +x at heading 0) with angular
  // rate w and acceleration al: a = al x r + w x (w x r).
  Options o = ideal(Task::ElbowFlexion, 2, 100);
  o.naturalMotion = false;
  const VirtualSubject vs(o);
  const Phase& ph = vs.phases()[1];
  auto dS = [](double u)
  {
    return u <= 0.0 || u >= 1.0
      ? 0.0
      : 140 * std::pow(u, 3) - 420 * std::pow(u, 4) + 420 * std::pow(u, 5) - 140 * std::pow(u, 6);
  };
  auto d2S = [](double u)
  {
    return u <= 0.0 || u >= 1.0
      ? 0.0
      : 420 * std::pow(u, 2) - 1680 * std::pow(u, 3) + 2100 * std::pow(u, 4) - 840 * std::pow(u, 5);
  };
  const int forearmRight = 7;
  ASSERT_EQ(vs.sensorName(forearmRight), "forearm_right");
  double peak = 0.0;
  for (double t = ph.start; t < ph.end(); t += 0.01)
  {
    const auto s = vs.sensors(t)[forearmRight];
    const Eigen::Vector3d r = s.position - vs.pose(t).landmark[body::LmElbowRight];
    const double amp = 90.0 * kDeg * ph.amplitude;
    const double u = (t - ph.start) / ph.up, v = (t - ph.start - ph.up - ph.hold) / ph.down;
    const Eigen::Vector3d w(amp * dS(u) / ph.up - amp * dS(v) / ph.down, 0, 0);
    const Eigen::Vector3d al(
      amp * d2S(u) / (ph.up * ph.up) - amp * d2S(v) / (ph.down * ph.down), 0, 0);
    const Eigen::Vector3d a = al.cross(r) + w.cross(w.cross(r));
    EXPECT_LT((s.acceleration - a).norm(), 1e-5) << t;
    EXPECT_LT(
      (s.specificForce - s.R.transpose() * (a + Eigen::Vector3d(0, 0, kGravity))).norm(), 1e-5)
      << t;
    peak = std::max(peak, a.norm());
  }
  EXPECT_GT(peak, 0.5);
}

TEST(VirtualSubject, AtRestAccelerometerAndMagnetometer)
{
  Options o = ideal(Task::HipFlexion, 1, 100);
  o.headingDeg = 25.0;
  const Result r = simulate(o);
  const Eigen::Vector3d up(0, 0, kGravity);
  const Eigen::Vector3d m = r.earthField;
  EXPECT_NEAR(m.x(), 0.0, 1e-12);
  EXPECT_NEAR(m.y(), 22.0, 1e-12);
  EXPECT_NEAR(m.z(), -42.0, 0.02);
  for (const auto& pt : trackedPointNames())
  {
    const Signal& a = sig(r.imu, pt + "_ACCEL");
    const Signal& g = sig(r.imu, pt + "_GYRO");
    const Signal& b = sig(r.imu, pt + "_MAGN");
    const Signal& q = sig(r.orientation, pt + "_ORNT");
    for (std::size_t k = 0; k < 150; ++k) // first 1.5 s: standing still
    {
      const Eigen::Matrix3d R = quat(q, k).toRotationMatrix();
      EXPECT_LT((row3(a, k) - R.transpose() * up).norm(), 1e-6) << pt;
      EXPECT_LT((row3(b, k) - R.transpose() * m).norm(), 1e-9) << pt;
      EXPECT_LT(row3(g, k).norm(), 1e-9) << pt;
    }
  }
}

TEST(VirtualSubject, AccelerometerDoubleIntegratesToPosition)
{
  Options o = ideal(Task::HipFlexion, 1, 1000);
  const VirtualSubject vs(o);
  const Result r = simulate(o);
  const double dt = 1e-3;
  // Window: from rest 0.2 s before the repetition, 1.5 s into it.
  const std::size_t k0 = static_cast<std::size_t>(std::lround((vs.repetitionsBegin() - 0.2) / dt));
  const std::size_t k1 = k0 + 1700;
  for (const char* pt : { "lower_leg_right", "foot_right", "upper_leg_right", "hand_left" })
  {
    int idx = -1;
    for (int i = 0; i < vs.sensorCount(); ++i)
    {
      idx = vs.sensorName(i) == pt ? i : idx;
    }
    ASSERT_GE(idx, 0);
    const Signal& f = sig(r.imu, std::string(pt) + "_ACCEL");
    const Signal& q = sig(r.orientation, std::string(pt) + "_ORNT");
    auto accel = [&](std::size_t k)
    {
      return Eigen::Vector3d(
        quat(q, k).toRotationMatrix() * row3(f, k) + Eigen::Vector3d(0, 0, -kGravity));
    };
    Eigen::Vector3d p = vs.sensors(r.imu.time[k0])[idx].position;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    double travelled = 0.0;
    for (std::size_t k = k0; k < k1; ++k)
    {
      const Eigen::Vector3d vn = v + 0.5 * (accel(k) + accel(k + 1)) * dt;
      p += 0.5 * (v + vn) * dt;
      v = vn;
    }
    const Eigen::Vector3d truth = vs.sensors(r.imu.time[k1])[idx].position;
    travelled = (truth - vs.sensors(r.imu.time[k0])[idx].position).norm();
    EXPECT_LT((p - truth).norm(), 1e-3) << pt;
    if (std::string(pt) != "hand_left")
    {
      EXPECT_GT(travelled, 0.1) << pt << " should have moved";
    }
  }
}

TEST(VirtualSubject, TaskPeaksAndGeometricAngles)
{
  struct Case
  {
    Task task;
    const char* joint;
    int component;
  };
  for (const Case& c :
    { Case{ Task::ShoulderAbduction, "shoulder", 1 }, Case{ Task::ElbowFlexion, "elbow", 0 },
      Case{ Task::HipFlexion, "hip", 0 }, Case{ Task::HipFlexion, "knee", 0 } })
  {
    Options o = ideal(c.task, 4, 100);
    o.speed = 2.0;
    const VirtualSubject vs(o);
    const Result r = simulate(o);
    for (const char* side : { "_left", "_right" })
    {
      const std::string sfx = side;
      const Signal& ang = sig(r.jointAngles, std::string(c.joint) + sfx + "_JNTANG");
      auto P = [&](const std::string& n, std::size_t k)
      { return row3(sig(r.jointCentres, n + "_POS"), k); };
      double peak = 0.0;
      for (std::size_t k = 0; k < r.jointAngles.rows(); ++k)
      {
        const double t = r.jointAngles.time[k];
        if (t < vs.repetitionsBegin() || t > vs.repetitionsEnd())
        {
          continue;
        }
        const double a = ang.at(k, c.component);
        peak = std::max(peak, a);
        // The same angle from the joint centres alone (thesis Eq. 3).
        double geo = 0.0;
        if (c.task == Task::ShoulderAbduction)
        {
          geo = angleBetween(
            P("elbow" + sfx, k) - P("shoulder" + sfx, k), P("pelvis", k) - P("neck", k));
        }
        else if (c.task == Task::ElbowFlexion)
        {
          geo = 180.0 -
            angleBetween(P("shoulder" + sfx, k) - P("elbow" + sfx, k),
              P("wrist" + sfx, k) - P("elbow" + sfx, k));
        }
        else if (std::string(c.joint) == "hip")
        {
          geo = angleBetween(P("knee" + sfx, k) - P("hip" + sfx, k), Eigen::Vector3d(0, 0, -1));
        }
        else
        {
          geo = 180.0 -
            angleBetween(
              P("hip" + sfx, k) - P("knee" + sfx, k), P("ankle" + sfx, k) - P("knee" + sfx, k));
        }
        ASSERT_NEAR(a, geo, 1e-6) << c.joint << sfx << " t=" << t;
      }
      EXPECT_GT(peak, 90.0 * 0.85) << c.joint << sfx;
      EXPECT_LT(peak, 90.0 * 1.15) << c.joint << sfx;
      EXPECT_NEAR(peak, 90.0, 10.0) << c.joint << sfx;
    }
  }
}

TEST(VirtualSubject, ClapSpikesElbowAndShoulder)
{
  const Options o = ideal(Task::HipFlexion, 2, 100);
  const Result r = simulate(o);
  const std::size_t k = 240; // t = 2.4 s, the first clap's peak
  for (const char* side : { "_left", "_right" })
  {
    EXPECT_NEAR(sig(r.jointAngles, std::string("elbow") + side + "_JNTANG").at(k, 0), 90.0, 1e-6);
    EXPECT_NEAR(
      sig(r.jointAngles, std::string("shoulder") + side + "_JNTANG").at(k, 1), 40.0, 1e-6);
  }
  const Eigen::Vector3d l = row3(sig(r.jointCentres, "finger_left_POS"), k);
  const Eigen::Vector3d rr = row3(sig(r.jointCentres, "finger_right_POS"), k);
  EXPECT_LT((l - rr).norm(), 0.15) << "hands come together";
}

TEST(VirtualSubject, MarkersAreRigidOnTheirSegments)
{
  Options o = ideal(Task::HipFlexion, 2, 100);
  o.speed = 2.0;
  const Result r = simulate(o);
  const auto defs = body::markerSet(body::winterSegmentLengths(1.75));
  ASSERT_EQ(defs.size(), 30u);
  ASSERT_EQ(r.markers.signals.size(), 30u);
  std::set<std::string> names;
  for (const auto& d : defs)
  {
    names.insert(d.name);
  }
  EXPECT_EQ(names.size(), 30u);
  for (const char* n : { "toe_left", "heel_right", "malleolus_lateral_left",
         "malleolus_medial_right", "condyle_lateral_left", "condyle_medial_right",
         "trochanter_left", "asis_right", "psis_left", "acromion_right", "epicondyle_lateral_left",
         "epicondyle_medial_right", "styloid_ulnar_left", "styloid_radial_right", "c7", "t10" })
  {
    EXPECT_TRUE(names.count(n)) << n;
  }
  auto anchors = [](body::Segment s) -> std::pair<std::string, std::string>
  {
    const std::string sfx = body::segmentSide(s) < 0 ? "_left" : "_right";
    switch (s)
    {
      case body::FootLeft:
      case body::FootRight:
        return { "ankle" + sfx, "toe" + sfx };
      case body::ShankLeft:
      case body::ShankRight:
        return { "knee" + sfx, "ankle" + sfx };
      case body::ThighLeft:
      case body::ThighRight:
        return { "hip" + sfx, "knee" + sfx };
      case body::Pelvis:
        return { "hip_left", "hip_right" };
      case body::Thorax:
        return { "pelvis", "neck" };
      case body::ScapulaLeft:
      case body::ScapulaRight:
        return { "neck", "shoulder" + sfx };
      case body::UpperArmLeft:
      case body::UpperArmRight:
        return { "shoulder" + sfx, "elbow" + sfx };
      default:
        return { "elbow" + sfx, "wrist" + sfx };
    }
  };
  for (const auto& d : defs)
  {
    const Signal& m = sig(r.markers, d.name + "_POS");
    const auto [a, b] = anchors(d.segment);
    const Signal& A = sig(r.jointCentres, a + "_POS");
    const Signal& B = sig(r.jointCentres, b + "_POS");
    const double da0 = (row3(m, 0) - row3(A, 0)).norm(), db0 = (row3(m, 0) - row3(B, 0)).norm();
    double moved = 0.0;
    for (std::size_t k = 0; k < r.markers.rows(); ++k)
    {
      EXPECT_NEAR((row3(m, k) - row3(A, k)).norm(), da0, 1e-9) << d.name;
      EXPECT_NEAR((row3(m, k) - row3(B, k)).norm(), db0, 1e-9) << d.name;
      moved = std::max(moved, (row3(m, k) - row3(m, 0)).norm());
    }
    if (d.name.find("toe_right") == 0 || d.name.find("heel_right") == 0)
    {
      EXPECT_GT(moved, 0.3) << d.name << " lifts with the leg";
    }
    // On the body surface: within 16 cm of the line through the segment's joint centres.
    const Eigen::Vector3d axis = (row3(B, 0) - row3(A, 0)).normalized();
    const Eigen::Vector3d rel = row3(m, 0) - row3(A, 0);
    EXPECT_LT((rel - rel.dot(axis) * axis).norm(), 0.16) << d.name;
    EXPECT_LT(std::min(da0, db0), 0.30) << d.name;
  }
  // Markers sit on the body: heels and toes just above the floor.
  EXPECT_NEAR(sig(r.markers, "heel_left_POS").at(0, 2), 0.03, 1e-9);
  EXPECT_NEAR(sig(r.markers, "toe_left_POS").at(0, 2), 0.02, 1e-9);
}

TEST(VirtualSubject, MarkerNoiseAndGaps)
{
  Options o = ideal(Task::ElbowFlexion, 2, 100);
  o.markers.noiseStd = 0.001;
  o.markers.gapRate = 0.5;
  o.markers.gapMeanLength = 0.3;
  const Result r = simulate(o);
  Options clean = o;
  clean.markers.noiseStd = 0.0;
  clean.markers.gapRate = 0.0;
  const Result c = simulate(clean);
  double sum2 = 0.0;
  long long n = 0, nan = 0;
  for (std::size_t m = 0; m < r.markers.signals.size(); ++m)
  {
    long long nanHere = 0;
    for (std::size_t k = 0; k < r.markers.rows(); ++k)
    {
      const double v = r.markers.signals[m].at(k, 0);
      if (std::isnan(v))
      {
        ++nanHere;
        EXPECT_TRUE(std::isnan(r.markers.signals[m].at(k, 2)));
        continue;
      }
      const double d = v - c.markers.signals[m].at(k, 0);
      sum2 += d * d;
      ++n;
    }
    nan += nanHere;
    const auto it = r.markers.missingPerChannel.find(r.markers.signals[m].name());
    EXPECT_EQ(it == r.markers.missingPerChannel.end() ? 0 : it->second, nanHere);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.001, 0.0001);
  // Expected missing fraction about rate * mean length = 0.15.
  const double frac = double(nan) / double(r.markers.rows() * r.markers.signals.size());
  EXPECT_GT(frac, 0.05);
  EXPECT_LT(frac, 0.3);
}

TEST(VirtualSubject, MagnetometerHardAndSoftIron)
{
  Options o;
  o.task = Task::ShoulderAbduction;
  o.repetitions = 2;
  o.samplingRate = 100;
  o.errors.magNoiseStd = 0.0;
  o.errors.magLSB = 0.0;
  o.errors.magHardIronStd = 15.0;
  o.errors.magSoftIronStd = 0.05;
  o.misalignmentDeg = 3.0;
  const Result r = simulate(o);
  double maxH = 0.0, maxE = 0.0;
  for (const auto& tr : r.truth)
  {
    EXPECT_LT((tr.magSoftIron - tr.magSoftIron.transpose()).norm(), 1e-15);
    maxH = std::max(maxH, tr.magHardIron.cwiseAbs().maxCoeff());
    maxE = std::max(maxE, (tr.magSoftIron - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
    const Signal& b = sig(r.imu, tr.point + "_MAGN");
    const Signal& q = sig(r.orientation, tr.point + "_ORNT");
    for (std::size_t k = 0; k < r.imu.rows(); k += 7)
    {
      const Eigen::Vector3d expect =
        tr.magSoftIron * (quat(q, k).toRotationMatrix().transpose() * r.earthField) +
        tr.magHardIron;
      EXPECT_LT((row3(b, k) - expect).norm(), 1e-9) << tr.point;
    }
  }
  EXPECT_GT(maxH, 5.0);
  EXPECT_GT(maxE, 0.01);
}

TEST(VirtualSubject, MagneticDisturbanceInSpaceAndTime)
{
  Options o = ideal(Task::ShoulderAbduction, 1, 100);
  o.magnetic.disturbance = Eigen::Vector3d(30, 0, 0);
  o.magnetic.disturbanceCentre = Eigen::Vector3d(0, 0, 0.0);
  o.magnetic.disturbanceRadius = 0.5; // around the feet
  o.magnetic.disturbanceStart = 1.0;
  o.magnetic.disturbanceEnd = 1.5;
  const Result r = simulate(o);
  const Eigen::Vector3d m = r.earthField;
  for (const char* pt : { "foot_left", "sternum" })
  {
    const Signal& b = sig(r.imu, std::string(pt) + "_MAGN");
    const Signal& q = sig(r.orientation, std::string(pt) + "_ORNT");
    for (std::size_t k : { 50, 120, 170 })
    {
      const bool on = std::string(pt) == "foot_left" && k == 120;
      const Eigen::Vector3d field = on ? Eigen::Vector3d(m + o.magnetic.disturbance) : m;
      EXPECT_LT((row3(b, k) - quat(q, k).toRotationMatrix().transpose() * field).norm(), 1e-9)
        << pt << k;
    }
  }
}

TEST(VirtualSubject, GyroBiasNoiseAndDrift)
{
  Options o;
  o.task = Task::HipFlexion;
  o.repetitions = 0;
  o.samplingRate = 200;
  o.errors.gyroLSB = 0.0;
  o.errors.gyroBiasRandomWalk = 0.0;
  o.errors.accelLSB = 0.0;
  const Result r = simulate(o);
  // 0..1.9 s still: mean = bias, std = density * sqrt(fs).
  const std::size_t n = 380;
  const double expectStd = o.errors.gyroNoiseDensity * std::sqrt(o.samplingRate);
  for (const auto& tr : r.truth)
  {
    const Signal& g = sig(r.imu, tr.point + "_GYRO");
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k)
    {
      mean += row3(g, k) / n;
    }
    double var = 0.0;
    for (std::size_t k = 0; k < n; ++k)
    {
      var += (row3(g, k) - mean).squaredNorm() / (3.0 * n - 3.0);
    }
    EXPECT_LT((mean - tr.gyroBias).cwiseAbs().maxCoeff(), 5.0 * expectStd / std::sqrt(n))
      << tr.point;
    EXPECT_NEAR(std::sqrt(var), expectStd, 0.15 * expectStd) << tr.point;
    EXPECT_GT(tr.gyroBias.norm(), 0.0);
  }
  // Random walk: the bias wanders (noise-free otherwise) with std rw*sqrt(t).
  Options w = ideal(Task::HipFlexion, 0, 100);
  w.errors.ideal = false;
  w.errors.gyroNoiseDensity = w.errors.gyroBiasStd = 0.0;
  w.errors.gyroLSB = 0.0;
  w.errors.gyroBiasRandomWalk = 0.01;
  const Result rw = simulate(w);
  double sum2 = 0.0;
  int count = 0;
  for (const auto& tr : rw.truth)
  {
    const Signal& g = sig(rw.imu, tr.point + "_GYRO");
    // The last sample is still: it carries the pure bias.
    const Eigen::Vector3d b = row3(g, rw.imu.rows() - 1);
    sum2 += b.squaredNorm();
    count += 3;
  }
  const double expect = 0.01 * std::sqrt(rw.imu.time.back());
  EXPECT_NEAR(std::sqrt(sum2 / count), expect, 0.35 * expect);
}

TEST(VirtualSubject, SaturationAndQuantisation)
{
  Options o;
  o.task = Task::ShoulderAbduction;
  o.repetitions = 2;
  o.samplingRate = 100;
  o.errors.gyroFullScale = 1.0;  // rad/s; the arms exceed 2 rad/s
  o.errors.accelFullScale = 5.0; // m/s^2; gravity alone exceeds it
  o.errors.magFullScale = 30.0;  // uT
  o.errors.gyroLSB = 0.01;
  const Result r = simulate(o);
  double gmax = 0.0, amax = 0.0, mmax = 0.0;
  for (const auto& s : r.imu.signals)
  {
    for (std::size_t k = 0; k < r.imu.rows(); ++k)
    {
      for (int c = 0; c < 3; ++c)
      {
        const double v = std::abs(s.at(k, c));
        if (s.type == "GYRO")
        {
          gmax = std::max(gmax, v);
          EXPECT_NEAR(std::remainder(s.at(k, c), 0.01), 0.0, 1e-12);
        }
        else if (s.type == "ACCEL")
        {
          amax = std::max(amax, v);
        }
        else
        {
          mmax = std::max(mmax, v);
        }
      }
    }
  }
  EXPECT_NEAR(gmax, 1.0, 1e-12);
  EXPECT_NEAR(amax, 5.0, o.errors.accelLSB);
  EXPECT_NEAR(mmax, 30.0, o.errors.magLSB);
}

TEST(VirtualSubject, DeterministicBySeed)
{
  Options o;
  o.task = Task::HipFlexion;
  o.repetitions = 2;
  o.markers.gapRate = 0.2;
  const Result a = simulate(o);
  const Result b = simulate(o);
  ASSERT_EQ(a.imu.rows(), b.imu.rows());
  for (std::size_t i = 0; i < a.imu.signals.size(); ++i)
  {
    EXPECT_EQ(a.imu.signals[i].values, b.imu.signals[i].values);
  }
  for (std::size_t i = 0; i < a.markers.signals.size(); ++i)
  {
    const auto& x = a.markers.signals[i].values;
    const auto& y = b.markers.signals[i].values;
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t k = 0; k < x.size(); ++k)
    {
      EXPECT_TRUE(x[k] == y[k] || (std::isnan(x[k]) && std::isnan(y[k])));
    }
  }
  o.seed = 2;
  const Result c = simulate(o);
  EXPECT_NE(a.imu.signals[0].values, c.imu.signals[0].values);
  EXPECT_NE(a.duration, c.duration) << "repetition timing varies with the seed";
}

TEST(VirtualSubject, RowsDurationAndHead)
{
  Options o;
  o.task = Task::ElbowFlexion;
  o.repetitions = 3;
  o.timingVariation = 0.0;
  const Result r = simulate(o);
  // 2 + 0.8 + 1 + 3 x 4 + 1 + 0.8 + 2 s.
  EXPECT_NEAR(r.duration, 19.6, 1e-12);
  EXPECT_EQ(r.imu.rows(), 1176u);
  EXPECT_EQ(r.markers.rows(), 1960u);
  EXPECT_EQ(r.imu.signals.size(), 48u);
  EXPECT_EQ(r.jointAngles.signals.size(), 13u);
  EXPECT_EQ(r.jointCentres.signals.size(), 19u);
  EXPECT_EQ(r.imu.find("head_GYRO"), nullptr);
  EXPECT_EQ(r.imu.metadata.at("TrackingSystemName"), "IMUVirtualSubject");
  EXPECT_EQ(r.markers.metadata.at("TrackingSystemName"), "optical");
  o.includeHead = true;
  const Result h = simulate(o);
  EXPECT_EQ(h.imu.signals.size(), 51u);
  EXPECT_EQ(h.truth.size(), 17u);
  EXPECT_NE(h.imu.find("head_MAGN"), nullptr);
  EXPECT_NE(h.orientation.find("head_ORNT"), nullptr);
  EXPECT_NE(h.jointAngles.find("neck_JNTANG"), nullptr);
}

TEST(VirtualSubject, QuietStandingSwaysWithFeetFlat)
{
  Options o = ideal(Task::QuietStanding, 3, 50);
  const Result r = simulate(o);
  const Signal& ankle = sig(r.jointCentres, "ankle_left_POS");
  const Signal& pelvis = sig(r.jointCentres, "pelvis_POS");
  const Signal& foot = sig(r.orientation, "foot_right_ORNT");
  const Signal& pq = sig(r.orientation, "pelvis_ORNT");
  double pelvisMove = 0.0, tilt = 0.0;
  for (std::size_t k = 0; k < r.jointCentres.rows(); ++k)
  {
    EXPECT_LT((row3(ankle, k) - row3(ankle, 0)).norm(), 1e-12);
    EXPECT_LT(body::rotationAngle(quat(foot, k), quat(foot, 0)), 1e-12);
    pelvisMove = std::max(pelvisMove, (row3(pelvis, k) - row3(pelvis, 0)).norm());
    tilt = std::max(tilt, body::rotationAngle(quat(pq, k), quat(pq, 0)) / kDeg);
  }
  EXPECT_GT(pelvisMove, 0.003);
  EXPECT_LT(pelvisMove, 0.05);
  EXPECT_GT(tilt, 0.2);
  EXPECT_LT(tilt, 3.0);
  EXPECT_LT(gyroIntegrationError(simulate(ideal(Task::QuietStanding, 1, 1000)), "pelvis"), 0.01);
}

TEST(VirtualSubject, RejectsBadOptions)
{
  auto bad = [](auto mutate)
  {
    Options o;
    mutate(o);
    EXPECT_THROW(VirtualSubject{ o }, std::invalid_argument);
  };
  bad([](Options& o) { o.samplingRate = 0.0; });
  bad([](Options& o) { o.samplingRate = std::nan(""); });
  bad([](Options& o) { o.repetitions = -1; });
  bad([](Options& o) { o.speed = 0.0; });
  bad([](Options& o) { o.task = static_cast<Task>(7); });
  bad([](Options& o) { o.body.height = 5.0; });
  bad([](Options& o) { o.body.thigh = INFINITY; });
  bad([](Options& o) { o.errors.gyroBiasStd = -1.0; });
  bad([](Options& o) { o.markers.gapMeanLength = 0.0; });
  bad([](Options& o) { o.magnetic.inclinationDeg = 90.0; });
  Options huge;
  huge.repetitions = 1000;
  huge.samplingRate = 10000;
  EXPECT_THROW(simulate(huge), std::invalid_argument);
}

TEST(VirtualSubject, BodyLengthOverrides)
{
  Options o = ideal(Task::ShoulderAbduction, 0, 50);
  o.body.height = 1.60;
  o.body.thigh = 0.50;
  const VirtualSubject vs(o);
  const body::Pose P = vs.pose(0.0);
  EXPECT_NEAR((P.landmark[body::LmKneeLeft] - P.landmark[body::LmHipLeft]).norm(), 0.50, 1e-12);
  EXPECT_NEAR(
    (P.landmark[body::LmAnkleLeft] - P.landmark[body::LmKneeLeft]).norm(), 0.246 * 1.60, 1e-12);
  EXPECT_NEAR(P.landmark[body::LmAnkleLeft].z(), 0.039 * 1.60, 1e-12);
}

// ---------------------------------------------------------------------------
// Task 4: sensor calibration off the body (thesis ch. V).
namespace
{
Options calibration(double before, double rotation, double after, double rate)
{
  Options o = ideal(Task::SensorCalibration, 10, rate);
  o.calibration.stillBefore = before;
  o.calibration.rotation = rotation;
  o.calibration.stillAfter = after;
  return o;
}

// Cells of the equal-area 8 x 16 partition of the sphere (8 bands of equal
// height in z, which by Archimedes have equal area, times 16 azimuth sectors)
// that the unit vectors visit, as a fraction of 128.
double sphereCoverage(const std::vector<Eigen::Vector3d>& dirs)
{
  std::set<int> cells;
  for (const auto& d : dirs)
  {
    const Eigen::Vector3d v = d.normalized();
    const int band = std::min(7, static_cast<int>((v.z() + 1.0) * 4.0));
    const int sector =
      std::min(15, static_cast<int>((std::atan2(v.y(), v.x()) + M_PI) / (2.0 * M_PI) * 16.0));
    cells.insert(band * 16 + sector);
  }
  return cells.size() / 128.0;
}
} // namespace

TEST(VirtualSubjectCalibration, TimelineTableAndStillSubject)
{
  Options o = calibration(10.0, 40.0, 5.0, 60.0);
  const VirtualSubject vs(o);
  EXPECT_TRUE(vs.phases().empty()) << "no claps, no repetitions";
  EXPECT_DOUBLE_EQ(vs.duration(), 55.0);
  EXPECT_DOUBLE_EQ(vs.repetitionsBegin(), 10.0);
  EXPECT_DOUBLE_EQ(vs.repetitionsEnd(), 50.0);
  const Result r = simulate(o);
  EXPECT_EQ(r.imu.rows(), 3300u);
  EXPECT_EQ(r.imu.metadata.at("TaskName"), "SensorCalibration");
  EXPECT_EQ(r.imu.metadata.at("TaskNumber"), "4");
  EXPECT_EQ(r.imu.metadata.at("CalibrationRotation"), "40");
  // The subject stands still in the anatomical pose: zero angles, fixed stick figure.
  for (const auto& s : r.jointAngles.signals)
  {
    for (std::size_t k = 0; k < r.jointAngles.rows(); k += 11)
    {
      ASSERT_LT(row3(s, k).norm(), 1e-9) << s.name();
    }
  }
  for (const auto& s : r.jointCentres.signals)
  {
    for (std::size_t k = 0; k < r.jointCentres.rows(); k += 11)
    {
      ASSERT_EQ(row3(s, k), row3(s, 0)) << s.name();
    }
  }
  // Table layout written out by hand for heading 0 (anterior = North = +y,
  // right = East = +x): a 4 x 4 grid 8 cm apart centred at (0, 1, 0.75).
  const auto k0 = vs.sensors(0.0);
  EXPECT_LT((k0[0].position - Eigen::Vector3d(-0.12, 0.88, 0.75)).norm(), 1e-12);
  EXPECT_LT((k0[3].position - Eigen::Vector3d(0.12, 0.88, 0.75)).norm(), 1e-12);
  EXPECT_LT((k0[4].position - Eigen::Vector3d(-0.12, 0.96, 0.75)).norm(), 1e-12);
  EXPECT_LT((k0[15].position - Eigen::Vector3d(0.12, 1.12, 0.75)).norm(), 1e-12);
  // Flat on a face with the axes along the table edges before; after the
  // rotation back on its place as it was.
  const auto k1 = vs.sensors(vs.duration() - 0.5);
  for (int i = 0; i < vs.sensorCount(); ++i)
  {
    const Eigen::Vector3d upBefore = k0[i].R.transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d upAfter = k1[i].R.transpose() * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(upBefore.cwiseAbs().maxCoeff(), 1.0, 1e-12) << i;
    EXPECT_LT((k1[i].R - k0[i].R).norm(), 1e-9) << i << " ends as it started";
    EXPECT_LT((upAfter - upBefore).norm(), 1e-9) << i;
    EXPECT_NEAR((k0[i].R * Eigen::Vector3d::UnitX()).cwiseAbs().maxCoeff(), 1.0, 1e-12) << i;
    EXPECT_LT((k1[i].position - k0[i].position).norm(), 1e-12) << i;
    EXPECT_LT(k0[i].angularVelocity.norm() + k1[i].angularVelocity.norm(), 1e-9);
    // Lifted off the table while rotated.
    EXPECT_GT(vs.sensors(30.0)[i].position.z() - 0.75, 0.1) << i;
  }
  // Heading 90: the table is 1 m East of the subject.
  o.headingDeg = 90.0;
  o.includeHead = true;
  const VirtualSubject east(o);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const auto ke = east.sensors(1.0);
  ASSERT_EQ(ke.size(), 17u);
  for (const auto& k : ke)
  {
    mean += k.position / 16.0;
  }
  mean -= ke[16].position / 16.0; // the 17th starts a fifth row
  EXPECT_LT((mean - Eigen::Vector3d(0.96, 0.0, 0.75)).norm(), 1e-12)
    << mean.transpose(); // rows centred over 5
}

TEST(VirtualSubjectCalibration, GyroscopeIntegratesToGroundTruth)
{
  const Result fast = simulate(calibration(1.0, 12.0, 1.0, 1000.0));
  const Result slow = simulate(calibration(1.0, 12.0, 1.0, 100.0));
  double peak = 0.0;
  for (const auto& tr : fast.truth)
  {
    const double eFast = gyroIntegrationError(fast, tr.point);
    const double eSlow = gyroIntegrationError(slow, tr.point);
    EXPECT_LT(eFast, 0.05) << tr.point;
    EXPECT_LT(eFast, 0.1 * eSlow) << tr.point << " error must shrink with the rate";
    const Signal& g = sig(fast.imu, tr.point + "_GYRO");
    double mine = 0.0;
    for (std::size_t k = 0; k < fast.imu.rows(); ++k)
    {
      mine = std::max(mine, row3(g, k).norm());
    }
    EXPECT_LE(mine, 3.0) << tr.point << " hand rotation rates";
    EXPECT_GT(mine, 1.5) << tr.point;
    peak = std::max(peak, mine);
  }
  EXPECT_GT(peak, 2.0);
}

TEST(VirtualSubjectCalibration, MotionStartsAndStopsSmoothly)
{
  // C2 in time: at 1000 Hz the rate and the specific force change by little
  // per sample everywhere, including where the rotation starts and stops.
  const Options o = calibration(1.0, 12.0, 1.0, 1000.0);
  const Result r = simulate(o);
  for (const auto& tr : r.truth)
  {
    const Signal& g = sig(r.imu, tr.point + "_GYRO");
    const Signal& f = sig(r.imu, tr.point + "_ACCEL");
    double dg = 0.0, df = 0.0;
    for (std::size_t k = 0; k + 1 < r.imu.rows(); ++k)
    {
      dg = std::max(dg, (row3(g, k + 1) - row3(g, k)).norm());
      df = std::max(df, (row3(f, k + 1) - row3(f, k)).norm());
    }
    EXPECT_LT(dg, 0.01) << tr.point << " rad/s per ms";
    EXPECT_LT(df, 0.05) << tr.point << " m/s^2 per ms";
    // Just after the start the rate is still tiny (smooth-step ramp ~ t^5).
    const std::size_t k = 1000 + 50; // 50 ms into the rotation
    EXPECT_LT(row3(g, k).norm(), 1e-3) << tr.point;
    EXPECT_LT(row3(g, 990).norm(), 1e-12) << tr.point << " still before";
  }
}

TEST(VirtualSubjectCalibration, AccelerometerDoubleIntegratesToPosition)
{
  // The lift off the table: from rest, 3 s of the hand-held motion.
  const Options o = calibration(0.5, 12.0, 0.5, 1000.0);
  const VirtualSubject vs(o);
  const Result r = simulate(o);
  const double dt = 1e-3;
  const std::size_t k0 = 400, k1 = 3400;
  for (int idx : { 0, 5, 15 })
  {
    const std::string pt = vs.sensorName(idx);
    const Signal& f = sig(r.imu, pt + "_ACCEL");
    const Signal& q = sig(r.orientation, pt + "_ORNT");
    auto accel = [&](std::size_t k)
    {
      return Eigen::Vector3d(
        quat(q, k).toRotationMatrix() * row3(f, k) + Eigen::Vector3d(0, 0, -kGravity));
    };
    Eigen::Vector3d p = vs.sensors(r.imu.time[k0])[idx].position;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (std::size_t k = k0; k < k1; ++k)
    {
      const Eigen::Vector3d vn = v + 0.5 * (accel(k) + accel(k + 1)) * dt;
      p += 0.5 * (v + vn) * dt;
      v = vn;
    }
    const Eigen::Vector3d truth = vs.sensors(r.imu.time[k1])[idx].position;
    EXPECT_LT((p - truth).norm(), 1e-3) << pt;
    EXPECT_GT((truth - vs.sensors(r.imu.time[k0])[idx].position).norm(), 0.1) << pt << " lifted";
  }
}

TEST(VirtualSubjectCalibration, OrientationsCoverTheSphere)
{
  double worst = 1.0;
  for (unsigned int seed : { 1u, 2u, 3u })
  {
    Options o = calibration(10.0, 40.0, 5.0, 60.0);
    o.seed = seed;
    o.includeHead = true;
    o.headingDeg = 20.0 * seed;
    const Result r = simulate(o);
    ASSERT_EQ(r.truth.size(), 17u);
    for (const auto& tr : r.truth)
    {
      const Signal& q = sig(r.orientation, tr.point + "_ORNT");
      const Signal& b = sig(r.imu, tr.point + "_MAGN");
      std::vector<Eigen::Vector3d> field, up;
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
      for (std::size_t k = 0; k < r.orientation.rows(); ++k)
      {
        const Eigen::Matrix3d R = quat(q, k).toRotationMatrix();
        field.push_back(R.transpose() * r.earthField);
        up.push_back(R.transpose() * Eigen::Vector3d::UnitZ());
        lo = lo.cwiseMin(row3(b, k));
        hi = hi.cwiseMax(row3(b, k));
      }
      const double cf = sphereCoverage(field), cu = sphereCoverage(up);
      EXPECT_GE(cf, 0.8) << tr.point << " seed " << seed;
      EXPECT_GE(cu, 0.8) << tr.point << " seed " << seed;
      worst = std::min(worst, std::min(cf, cu));
      // "All axes can read all directions": every magnetometer axis comes
      // within 5 % of +-|m| (ideal sensors: the readings are R^T m).
      const double m = r.earthField.norm();
      for (int c = 0; c < 3; ++c)
      {
        EXPECT_GT(hi[c], 0.95 * m) << tr.point << " axis " << c;
        EXPECT_LT(lo[c], -0.95 * m) << tr.point << " axis " << c;
      }
    }
  }
  std::printf("worst coverage of the field / gravity directions: %.3f\n", worst);
}

TEST(VirtualSubjectCalibration, StillPhasesReadGravityAndBias)
{
  Options o; // realistic errors
  o.task = Task::SensorCalibration;
  o.seed = 11;
  const Result r = simulate(o);
  const double fs = o.samplingRate;
  const std::size_t n1 = static_cast<std::size_t>(o.calibration.stillBefore * fs) - 1;
  const std::size_t a2 =
    static_cast<std::size_t>((o.calibration.stillBefore + o.calibration.rotation) * fs) + 2;
  const std::size_t n2 = r.imu.rows() - a2;
  auto mean = [&](const Signal& s, std::size_t from, std::size_t count)
  {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (std::size_t k = from; k < from + count; ++k)
    {
      m += row3(s, k) / static_cast<double>(count);
    }
    return m;
  };
  for (const auto& tr : r.truth)
  {
    const Signal& g = sig(r.imu, tr.point + "_GYRO");
    const Signal& f = sig(r.imu, tr.point + "_ACCEL");
    // Gyroscope zero offset = mean of the still sensor (thesis ch. V); the
    // bias random walk (3e-5 rad/s/sqrt(s)) moves it by about 1e-4 in 10 s.
    EXPECT_LT((mean(g, 0, n1) - tr.gyroBias).cwiseAbs().maxCoeff(), 5e-4) << tr.point;
    EXPECT_LT((mean(g, a2, n2) - tr.gyroBias).cwiseAbs().maxCoeff(), 1.5e-3) << tr.point;
    // Flat on a face: one axis reads +-g, the others nothing, plus the bias.
    const Eigen::Vector3d before = mean(f, 0, n1) - tr.accelBias;
    const Eigen::Vector3d after = mean(f, a2, n2) - tr.accelBias;
    int axis = 0;
    before.cwiseAbs().maxCoeff(&axis);
    const double sign = before[axis] > 0 ? 1.0 : -1.0;
    const Eigen::Vector3d expect = sign * kGravity * Eigen::Vector3d::Unit(axis);
    EXPECT_LT((before - expect).cwiseAbs().maxCoeff(), 0.01) << tr.point;
    EXPECT_LT((after - expect).cwiseAbs().maxCoeff(), 0.01) << tr.point << " the same face after";
  }
  // The sensors lie on all six faces somewhere across seeds: sixteen sensors of one seed
  // use at least three different up axes.
  std::set<int> ups;
  for (const auto& tr : r.truth)
  {
    const Eigen::Vector3d m = mean(sig(r.imu, tr.point + "_ACCEL"), 0, n1);
    int axis = 0;
    m.cwiseAbs().maxCoeff(&axis);
    ups.insert(axis * 2 + (m[axis] > 0 ? 1 : 0));
  }
  EXPECT_GE(ups.size(), 3u);
}

TEST(VirtualSubjectCalibration, MinMaxCalibrationRecoversHardIron)
{
  // The thesis's magnetometer calibration (centre = mean of the maximum and
  // minimum readings per axis) on the rotation recovers the true hard-iron
  // offset: with S symmetric the extremes of (S m)_k over all directions are
  // +-|m| |row k of S|, so their midpoint is exactly h.
  Options o;
  o.task = Task::SensorCalibration;
  o.seed = 4;
  o.errors.magHardIronStd = 20.0;
  o.errors.magSoftIronStd = 0.05;
  const Result r = simulate(o);
  double worst = 0.0, largest = 0.0;
  for (const auto& tr : r.truth)
  {
    const Signal& b = sig(r.imu, tr.point + "_MAGN");
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (std::size_t k = 0; k < r.imu.rows(); ++k)
    {
      lo = lo.cwiseMin(row3(b, k));
      hi = hi.cwiseMax(row3(b, k));
    }
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    EXPECT_LT((centre - tr.magHardIron).cwiseAbs().maxCoeff(), 1.5)
      << tr.point << " " << centre.transpose() << " vs " << tr.magHardIron.transpose();
    worst = std::max(worst, (centre - tr.magHardIron).cwiseAbs().maxCoeff());
    largest = std::max(largest, tr.magHardIron.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(largest, 20.0) << "offsets much larger than the recovery error";
  std::printf(
    "min/max hard-iron recovery: worst error %.3f uT, largest offset %.1f uT\n", worst, largest);
}

TEST(VirtualSubjectCalibration, SameTruthAsTheOtherTasks)
{
  for (unsigned int seed : { 1u, 7u })
  {
    for (bool head : { false, true })
    {
      Options o;
      o.seed = seed;
      o.includeHead = head;
      o.misalignmentDeg = 2.0;
      o.repetitions = 1;
      o.task = Task::SensorCalibration;
      const VirtualSubject calib(o);
      for (Task other :
        { Task::QuietStanding, Task::ShoulderAbduction, Task::ElbowFlexion, Task::HipFlexion })
      {
        o.task = other;
        const VirtualSubject vs(o);
        ASSERT_EQ(vs.truth().size(), calib.truth().size());
        for (std::size_t i = 0; i < vs.truth().size(); ++i)
        {
          const SensorTruth& a = calib.truth()[i];
          const SensorTruth& b = vs.truth()[i];
          EXPECT_EQ(a.point, b.point);
          EXPECT_EQ(a.gyroBias, b.gyroBias) << a.point;
          EXPECT_EQ(a.accelBias, b.accelBias) << a.point;
          EXPECT_EQ(a.magHardIron, b.magHardIron) << a.point;
          EXPECT_EQ(a.magSoftIron, b.magSoftIron) << a.point;
          EXPECT_EQ(a.misalignment.coeffs(), b.misalignment.coeffs()) << a.point;
        }
      }
      // And the simulated result reports the same truth as task A's.
      o.task = Task::SensorCalibration;
      o.calibration.rotation = 10.0;
      const Result rc = simulate(o);
      o.task = Task::ShoulderAbduction;
      const Result ra = simulate(o);
      ASSERT_EQ(rc.truth.size(), head ? 17u : 16u);
      for (std::size_t i = 0; i < rc.truth.size(); ++i)
      {
        EXPECT_EQ(rc.truth[i].gyroBias, ra.truth[i].gyroBias);
        EXPECT_EQ(rc.truth[i].magHardIron, ra.truth[i].magHardIron);
        EXPECT_NE(rc.truth[i].gyroBias, Eigen::Vector3d::Zero());
      }
    }
  }
}

TEST(VirtualSubjectCalibration, MagneticDisturbanceByPosition)
{
  // A disturbance around sensor 3's place on the table (hand-computed above):
  // it sees it while lying there, not while lifted; its neighbour 8 cm away never.
  Options o = calibration(2.0, 10.0, 2.0, 100.0);
  o.magnetic.disturbance = Eigen::Vector3d(0, 0, 25.0);
  o.magnetic.disturbanceCentre = Eigen::Vector3d(0.12, 0.88, 0.75);
  o.magnetic.disturbanceRadius = 0.04;
  const Result r = simulate(o);
  const Eigen::Vector3d m = r.earthField;
  for (int i : { 2, 3 })
  {
    const std::string pt = r.truth[i].point;
    const Signal& b = sig(r.imu, pt + "_MAGN");
    const Signal& q = sig(r.orientation, pt + "_ORNT");
    for (std::size_t k : { 50, 700, 1350 })
    {
      const bool on = i == 3 && k != 700;
      const Eigen::Vector3d field = on ? Eigen::Vector3d(m + o.magnetic.disturbance) : m;
      EXPECT_LT((row3(b, k) - quat(q, k).toRotationMatrix().transpose() * field).norm(), 1e-9)
        << pt << " " << k;
    }
  }
}

TEST(VirtualSubjectCalibration, RejectsBadOptions)
{
  auto bad = [](auto mutate)
  {
    Options o;
    o.task = Task::SensorCalibration;
    mutate(o);
    EXPECT_THROW(VirtualSubject{ o }, std::invalid_argument);
  };
  bad([](Options& o) { o.calibration.rotation = 5.0; });
  bad([](Options& o) { o.calibration.rotation = std::nan(""); });
  bad([](Options& o) { o.calibration.stillBefore = -1.0; });
  bad([](Options& o) { o.calibration.stillAfter = 601.0; });
  bad([](Options& o) { o.task = static_cast<Task>(6); });
  Options fine;
  fine.task = Task::SensorCalibration;
  fine.calibration = { 0.0, 10.0, 0.0 };
  EXPECT_NO_THROW(VirtualSubject{ fine });
}
