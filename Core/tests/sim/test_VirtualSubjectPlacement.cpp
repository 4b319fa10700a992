// SPDX-License-Identifier: BSD-3-Clause
// Tests of the virtual subject's sensor placements, walking task, soft-tissue
// wobble and floor magnetic disturbance against independent references: the
// placement definitions written out by hand, strapdown integration of the
// gyroscope, finite differences of the sensor positions at other steps than
// the simulator's, normative gait values and the field formula.
#include "imu/base/Constants.h"
#include "imu/body/BodyModel.h"
#include "imu/body/BodyRotation.h"
#include "imu/sim/VirtualSubject.h"
#include "sim/SimTestSupport.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <set>

using namespace imu;
using namespace imu::sim;
using namespace imu::sim::testsupport;

namespace
{

int sensorIndex(const VirtualSubject& vs, const std::string& name)
{
  for (int i = 0; i < vs.sensorCount(); ++i)
  {
    if (vs.sensorName(i) == name)
    {
      return i;
    }
  }
  throw std::runtime_error("no sensor " + name);
}

bool isLimb(body::Segment s)
{
  return s == body::UpperArmLeft || s == body::UpperArmRight || s == body::ForearmLeft ||
    s == body::ForearmRight || s == body::ThighLeft || s == body::ThighRight ||
    s == body::ShankLeft || s == body::ShankRight;
}

// Worst difference (m/s^2) between the accelerometer and R^T (a - g) with a
// from 3-point (or 5-point) differences of sensors(t).position at step h,
// over the rows of the IMU table in [t0, t1] every `every` rows.
double accelMismatch(const VirtualSubject& vs, const Result& r, double t0, double t1,
  std::size_t every, double h, bool fivePoint = false)
{
  const Eigen::Vector3d g(0, 0, -kGravity);
  double worst = 0.0;
  for (std::size_t k = 0; k < r.imu.rows(); k += every)
  {
    const double t = r.imu.time[k];
    if (t < t0 || t > t1)
    {
      continue;
    }
    const auto a = vs.sensors(t - h), b = vs.sensors(t), c = vs.sensors(t + h);
    const auto a2 = fivePoint ? vs.sensors(t - 2 * h) : a,
               c2 = fivePoint ? vs.sensors(t + 2 * h) : c;
    for (int i = 0; i < vs.sensorCount(); ++i)
    {
      const Eigen::Vector3d p0 = b[i].position;
      const Eigen::Vector3d acc = fivePoint
        ? Eigen::Vector3d((-(a2[i].position - p0) + 16.0 * (a[i].position - p0) +
                            16.0 * (c[i].position - p0) - (c2[i].position - p0)) /
            (12.0 * h * h))
        : Eigen::Vector3d((a[i].position - 2.0 * p0 + c[i].position) / (h * h));
      const Eigen::Matrix3d R =
        quat(sig(r.orientation, vs.sensorName(i) + "_ORNT"), k).toRotationMatrix();
      const Eigen::Vector3d f = R.transpose() * (acc - g);
      worst = std::max(worst, (f - row3(sig(r.imu, vs.sensorName(i) + "_ACCEL"), k)).norm());
    }
  }
  return worst;
}

} // namespace

TEST(VirtualSubjectPlacement, NamesAndDefaults)
{
  EXPECT_EQ(placementName(Placement::Thesis), "Thesis");
  EXPECT_EQ(placementName(Placement::Front), "Front");
  EXPECT_EQ(placementName(Placement::Lateral), "Lateral");
  EXPECT_EQ(placementName(Placement::Posterior), "Posterior");
  EXPECT_EQ(placementName(Placement::Random), "Random");
  EXPECT_EQ(taskName(Task::Walking), "Walking");
  const Options o;
  EXPECT_EQ(o.placement, Placement::Thesis);
  EXPECT_EQ(o.placementTiltDeg, 0.0);
  EXPECT_EQ(o.softTissueDeg, 0.0);
  EXPECT_TRUE(o.magnetic.floorDisturbance.isZero(0.0));
  // The default is the nominal mounting and site, exactly.
  const VirtualSubject vs(o);
  for (int i = 0; i < vs.sensorCount(); ++i)
  {
    const body::Segment s = vs.sensorSegment(i);
    EXPECT_TRUE(vs.sensorAxes(i) == body::sensorMounting(s)) << vs.sensorName(i);
    EXPECT_TRUE(vs.sensorSite(i) == body::sensorSite(s, vs.lengths())) << vs.sensorName(i);
  }
}

TEST(VirtualSubjectPlacement, SurfaceNormalsSitesAndTilt)
{
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  for (Placement pl : { Placement::Thesis, Placement::Front, Placement::Lateral,
         Placement::Posterior, Placement::Random })
  {
    for (double tiltMax : { 0.0, 20.0 })
    {
      double largestTilt = 0.0;
      std::set<int> quarters; // Front/Lateral/Posterior without tilt: x along -Y, +Y, ...
      for (unsigned seed = 1; seed <= 20; ++seed)
      {
        Options o = ideal(Task::ShoulderAbduction, 1, 60);
        o.seed = seed;
        o.includeHead = true;
        o.placement = pl;
        o.placementTiltDeg = tiltMax;
        const VirtualSubject vs(o);
        for (int i = 0; i < vs.sensorCount(); ++i)
        {
          const body::Segment s = vs.sensorSegment(i);
          const Eigen::Matrix3d nominal = body::sensorMounting(s);
          const Eigen::Vector3d nominalSite = body::sensorSite(s, vs.lengths());
          const double side = body::segmentSide(s);
          const Eigen::Matrix3d& A = vs.sensorAxes(i);
          const std::string what = placementName(pl) + " " + vs.sensorName(i);
          EXPECT_NEAR(A.determinant(), 1.0, 1e-12) << what;
          EXPECT_LT((A.transpose() * A - Eigen::Matrix3d::Identity()).norm(), 1e-12) << what;
          // The reported truth: actual = nominal * misalignment.
          EXPECT_LT((nominal * vs.truth()[i].misalignment.toRotationMatrix() - A).norm(), 1e-12)
            << what;
          // The expected surface normal, written out from the definitions.
          Eigen::Vector3d normal = nominal.col(2);
          if (isLimb(s) && pl == Placement::Front)
          {
            normal = X;
          }
          else if (isLimb(s) && pl == Placement::Posterior)
          {
            normal = -X;
          }
          else if (isLimb(s) && pl == Placement::Lateral)
          {
            normal = side * Z;
          }
          else if (isLimb(s) && pl == Placement::Random)
          {
            normal = vs.sensorNormal(i);
            EXPECT_NEAR(normal.y(), 0.0, 1e-12) << what; // around the long axis
            EXPECT_NEAR(normal.norm(), 1.0, 1e-12) << what;
          }
          EXPECT_LT((vs.sensorNormal(i) - normal).norm(), 1e-12) << what;
          const double tilt = angleBetween(A.col(2), normal);
          EXPECT_LE(tilt, tiltMax + 1e-9) << what;
          largestTilt = std::max(largestTilt, tilt);
          // The site: nominal for the trunk, hand, foot and head; on the limb's
          // surface under the normal at the nominal radius and height.
          if (isLimb(s))
          {
            const Eigen::Vector3d expected =
              Eigen::Vector3d(0, nominalSite.y(), 0) + std::abs(nominalSite.z()) * normal;
            EXPECT_LT((vs.sensorSite(i) - expected).norm(), 1e-12) << what;
          }
          else
          {
            EXPECT_LT((vs.sensorSite(i) - nominalSite).norm(), 1e-15) << what;
          }
          if (tiltMax == 0.0 && pl != Placement::Thesis && pl != Placement::Random && isLimb(s))
          {
            // A quarter turn on the surface: x along -Y (distal), +Y, or across.
            const double d = A.col(0).dot(-Y);
            EXPECT_TRUE(std::abs(d - 1) < 1e-12 || std::abs(d + 1) < 1e-12 || std::abs(d) < 1e-12)
              << what << " x.(-Y) = " << d;
            const Eigen::Vector3d across = normal.cross(-Y);
            quarters.insert(std::abs(d - 1) < 1e-12 ? 0
                : std::abs(d + 1) < 1e-12           ? 2
                : A.col(0).dot(across) > 0          ? 1
                                                    : 3);
          }
        }
      }
      if (tiltMax > 0.0)
      {
        EXPECT_GT(largestTilt, 0.8 * tiltMax) << placementName(pl);
      }
      if (tiltMax == 0.0 && pl != Placement::Thesis && pl != Placement::Random)
      {
        EXPECT_EQ(quarters.size(), 4u) << placementName(pl) << ": all four quarter turns occur";
      }
    }
  }
}

TEST(VirtualSubjectPlacement, RandomSpreadsAroundTheLimbAndInPlane)
{
  // Histograms over 8 octants: where around the limb (the normal's azimuth
  // about Y) and how the sensor is turned on the surface (x against the
  // distal direction, about the normal); every octant must be hit.
  std::array<int, 8> around{}, turned{};
  for (unsigned seed = 1; seed <= 20; ++seed)
  {
    Options o = ideal(Task::ShoulderAbduction, 1, 60);
    o.seed = seed;
    o.placement = Placement::Random;
    const VirtualSubject vs(o);
    for (int i = 0; i < vs.sensorCount(); ++i)
    {
      if (!isLimb(vs.sensorSegment(i)))
      {
        continue;
      }
      const Eigen::Vector3d n = vs.sensorAxes(i).col(2);
      const double az = std::atan2(-n.z(), n.x()); // rotY(a) X = (cos a, 0, -sin a)
      around[static_cast<int>(std::floor((az + M_PI) / (M_PI / 4))) % 8]++;
      const Eigen::Vector3d x = vs.sensorAxes(i).col(0);
      const Eigen::Vector3d distal(0, -1, 0), across = n.cross(distal);
      const double psi = std::atan2(x.dot(across), x.dot(distal));
      turned[static_cast<int>(std::floor((psi + M_PI) / (M_PI / 4))) % 8]++;
    }
  }
  for (int b = 0; b < 8; ++b)
  {
    EXPECT_GT(around[b], 5) << "octant " << b << " around the limb";
    EXPECT_GT(turned[b], 5) << "octant " << b << " in the surface plane";
  }
}

TEST(VirtualSubjectPlacement, OnlyItsOwnRandomStream)
{
  Options a = ideal(Task::ShoulderAbduction, 1, 60);
  a.errors.ideal = false;
  a.misalignmentDeg = 3.0;
  Options b = a;
  b.placement = Placement::Random;
  b.placementTiltDeg = 10.0;
  const VirtualSubject va(a), vb(b), vb2(b);
  for (int i = 0; i < va.sensorCount(); ++i)
  {
    EXPECT_TRUE(va.truth()[i].gyroBias == vb.truth()[i].gyroBias);
    EXPECT_TRUE(va.truth()[i].magHardIron == vb.truth()[i].magHardIron);
    EXPECT_TRUE(vb.sensorAxes(i) == vb2.sensorAxes(i)); // deterministic per seed
    // The misalignment about the sensor's own axes comes on top of the placement.
    EXPECT_GT(angleBetween(vb.sensorAxes(i).col(2), vb.sensorNormal(i)), 0.0);
  }
  ASSERT_EQ(va.phases().size(), vb.phases().size());
  for (std::size_t k = 0; k < va.phases().size(); ++k)
  {
    EXPECT_EQ(va.phases()[k].start, vb.phases()[k].start);
    EXPECT_EQ(va.phases()[k].amplitude, vb.phases()[k].amplitude);
  }
}

TEST(VirtualSubjectPlacement, SignalsConsistentForEveryPlacement)
{
  for (Placement pl : { Placement::Front, Placement::Posterior, Placement::Random })
  {
    Options o = ideal(Task::HipFlexion, 2, 1000);
    o.placement = pl;
    o.placementTiltDeg = 15.0;
    o.seed = 4;
    const VirtualSubject vs(o);
    const Result r = simulate(o);
    for (int i = 0; i < vs.sensorCount(); ++i)
    {
      EXPECT_LT(gyroIntegrationError(r, vs.sensorName(i)), 0.05) << vs.sensorName(i);
    }
    // The accelerometer against 3-point differences of the positions at
    // h = 0.5 ms (the simulator: 5-point at 1 ms).
    EXPECT_LT(accelMismatch(vs, r, vs.repetitionsBegin(), vs.repetitionsEnd(), 97, 5e-4), 2e-3)
      << placementName(pl);
    // The lever arm: the thigh sensor on the front of the thigh is at the
    // site written out by hand, so its position is the pose's point there.
    if (pl == Placement::Front)
    {
      const int i = sensorIndex(vs, "upper_leg_right");
      const double s = vs.lengths().height / 1.75;
      const Eigen::Vector3d site(0.08 * s, -0.5 * vs.lengths().thigh, 0.0);
      const double t = vs.phases()[1].start + 0.7;
      EXPECT_LT(
        (vs.sensors(t)[i].position - vs.pose(t).toEarth(body::ThighRight, site)).norm(), 1e-12);
    }
  }
}

TEST(VirtualSubjectWalking, TimelineAndStillEnds)
{
  Options o = ideal(Task::Walking, 6, 100);
  o.speed = 1.25;
  const VirtualSubject vs(o);
  const double T = 1.1 / 1.25;
  EXPECT_NEAR(vs.strideDuration(), T, 1e-15);
  EXPECT_NEAR(vs.repetitionsBegin(), 2.0, 1e-15);
  EXPECT_NEAR(vs.repetitionsEnd(), 2.0 + 6 * T, 1e-12);
  EXPECT_NEAR(vs.duration(), 4.0 + 6 * T, 1e-12);
  const Result r = simulate(o);
  EXPECT_EQ(r.imu.metadata.at("TaskName"), "Walking");
  const Signal& pelvis = sig(r.jointCentres, "pelvis_POS");
  const Eigen::Vector3d start = row3(pelvis, 0);
  const Eigen::Vector3d end = row3(pelvis, r.jointCentres.rows() - 1);
  for (std::size_t k = 0; k < r.imu.rows(); ++k)
  {
    const double t = r.imu.time[k];
    // (the 5-point stencil reaches 2 ms into the motion)
    const bool still = t < vs.repetitionsBegin() - 0.003 || t > vs.repetitionsEnd() + 0.003;
    if (!still)
    {
      continue;
    }
    for (const auto& s : r.jointAngles.signals)
    {
      EXPECT_LT(row3(s, k).norm(), 1e-12) << s.name() << " at " << t;
    }
    for (int i = 0; i < vs.sensorCount(); ++i)
    {
      EXPECT_LT(row3(sig(r.imu, vs.sensorName(i) + "_GYRO"), k).norm(), 1e-9) << t;
    }
    const Eigen::Vector3d p = row3(pelvis, k);
    EXPECT_LT((p - (t <= vs.repetitionsBegin() ? start : end)).norm(), 1e-12) << t;
  }
  // In the anatomical pose standing (start) and after walking (end).
  EXPECT_NEAR(start.z(), 0.530 * 1.75, 1e-9);
  EXPECT_NEAR(end.z(), 0.530 * 1.75, 1e-9);
}

TEST(VirtualSubjectWalking, PelvisAdvancesAtTheWalkingSpeed)
{
  for (double heading : { 0.0, 30.0 })
  {
    Options o = ideal(Task::Walking, 8, 200);
    o.headingDeg = heading;
    o.speed = 0.8;
    const VirtualSubject vs(o);
    const Result r = simulate(o);
    const Eigen::Vector3d fwd(std::sin(heading * kDeg), std::cos(heading * kDeg), 0.0);
    const Signal& pelvis = sig(r.jointCentres, "pelvis_POS");
    const double T = vs.strideDuration();
    // Strides 1..6 are at full speed: 6 strides of v T.
    const std::size_t k0 = static_cast<std::size_t>(std::lround((2.0 + T) * 200));
    const std::size_t k1 = static_cast<std::size_t>(std::lround((2.0 + 7 * T) * 200));
    const double v =
      (row3(pelvis, k1) - row3(pelvis, k0)).dot(fwd) / (r.imu.time[k1] - r.imu.time[k0]);
    EXPECT_NEAR(v, 1.2 * 0.8, 1e-3) << heading;
    // Total distance: the blended first and last strides each add half a
    // stride (the integral of the 7th-order step over a stride is 1/2).
    const Eigen::Vector3d total = row3(pelvis, r.jointCentres.rows() - 1) - row3(pelvis, 0);
    EXPECT_NEAR(total.dot(fwd), 1.2 * 0.8 * T * 7.0, 1e-9);
    EXPECT_NEAR((total - total.dot(fwd) * fwd).norm(), 0.0, 1e-9);
    // Vertical oscillation: two minima per stride, 2-3 cm peak to peak.
    double lo = 1e9, hi = -1e9;
    int minima = 0;
    for (std::size_t k = k0 + 1; k + 1 < k1; ++k)
    {
      const double z = pelvis.at(k, 2);
      lo = std::min(lo, z);
      hi = std::max(hi, z);
      minima += z < pelvis.at(k - 1, 2) && z <= pelvis.at(k + 1, 2) ? 1 : 0;
    }
    EXPECT_GE(hi - lo, 0.02);
    EXPECT_LE(hi - lo, 0.03);
    EXPECT_EQ(minima, 12);
    std::printf("walking: pelvis height oscillates by %.1f cm peak to peak\n", 100 * (hi - lo));
  }
}

TEST(VirtualSubjectWalking, NormativeJointAnglesHalfAStrideApart)
{
  // 100 Hz and 1.1 s strides: half a stride is 55 samples.
  Options o = ideal(Task::Walking, 6, 100);
  const VirtualSubject vs(o);
  const Result r = simulate(o);
  const Signal& kneeR = sig(r.jointAngles, "knee_right_JNTANG");
  const Signal& kneeL = sig(r.jointAngles, "knee_left_JNTANG");
  const Signal& hipR = sig(r.jointAngles, "hip_right_JNTANG");
  const Signal& hipL = sig(r.jointAngles, "hip_left_JNTANG");
  const Signal& ankleR = sig(r.jointAngles, "ankle_right_JNTANG");
  const Signal& elbowR = sig(r.jointAngles, "elbow_right_JNTANG");
  const Signal& shoulderR = sig(r.jointAngles, "shoulder_right_JNTANG");
  // Stride 2 (full amplitude), 110 samples from the right heel strike.
  const std::size_t s0 = 200 + 2 * 110;
  std::array<double, 110> knee{};
  double hipMin = 1e9, hipMax = -1e9, ankleMin = 1e9, ankleMax = -1e9, elbowMin = 1e9,
         elbowMax = -1e9, elevMax = 0.0;
  for (std::size_t j = 0; j < 110; ++j)
  {
    knee[j] = kneeR.at(s0 + j, 0);
    hipMin = std::min(hipMin, hipR.at(s0 + j, 0));
    hipMax = std::max(hipMax, hipR.at(s0 + j, 0));
    ankleMin = std::min(ankleMin, ankleR.at(s0 + j, 0));
    ankleMax = std::max(ankleMax, ankleR.at(s0 + j, 0));
    elbowMin = std::min(elbowMin, elbowR.at(s0 + j, 0));
    elbowMax = std::max(elbowMax, elbowR.at(s0 + j, 0));
    elevMax = std::max(elevMax, shoulderR.at(s0 + j, 1));
    // The left leg half a stride later: the same curves.
    for (int c = 0; c < 3; ++c)
    {
      EXPECT_NEAR(kneeL.at(s0 + j + 55, c), kneeR.at(s0 + j, c), 1e-9) << j;
      EXPECT_NEAR(hipL.at(s0 + j + 55, c), hipR.at(s0 + j, c), 1e-9) << j;
    }
  }
  // Normative ranges (Winter 1991; Perry & Burnfield 2010).
  const auto peak = std::max_element(knee.begin() + 50, knee.end());
  const double peakAt = (peak - knee.begin()) / 110.0;
  EXPECT_GT(*peak, 55.0);
  EXPECT_LT(*peak, 65.0);
  EXPECT_GT(peakAt, 0.65);
  EXPECT_LT(peakAt, 0.78);
  const auto bump = std::max_element(knee.begin() + 5, knee.begin() + 25);
  const auto dip = std::min_element(knee.begin() + 30, knee.begin() + 50);
  EXPECT_GT(*bump, 12.0); // the loading-response flexion, about 15 deg
  EXPECT_LT(*bump, 20.0);
  EXPECT_LT(*dip, *bump - 8.0);       // extension in mid-stance
  EXPECT_GT(bump - knee.begin(), 8);  // after heel strike ...
  EXPECT_LT(bump - knee.begin(), 22); // ... within the loading response
  EXPECT_LT(knee[0], 8.0);            // nearly straight at heel strike
  EXPECT_LT(hipMin, -5.0);
  EXPECT_GT(hipMin, -15.0);
  EXPECT_GT(hipMax, 25.0);
  EXPECT_LT(hipMax, 35.0);
  EXPECT_LT(ankleMin, -10.0);
  EXPECT_GT(ankleMin, -20.0);
  EXPECT_GT(ankleMax, 5.0);
  EXPECT_LT(ankleMax, 15.0);
  EXPECT_GT(elbowMin, 10.0);
  EXPECT_LT(elbowMax, 35.0);
  EXPECT_GT(elbowMax - elbowMin, 10.0);
  EXPECT_GT(elevMax, 12.0); // arm swing
  EXPECT_LT(elevMax, 22.0);
  std::printf("walking: knee peak %.1f at %.0f %%, loading bump %.1f at %.0f %%, mid-stance %.1f; "
              "hip %.1f..%.1f; ankle %.1f..%.1f; elbow %.1f..%.1f; shoulder elevation <= %.1f\n",
    *peak, 100 * peakAt, *bump, 100.0 * (bump - knee.begin()) / 110.0, *dip, hipMin, hipMax,
    ankleMin, ankleMax, elbowMin, elbowMax, elevMax);
}

TEST(VirtualSubjectWalking, SignalsPhysicallyConsistent)
{
  Options o = ideal(Task::Walking, 3, 1000);
  o.headingDeg = -40.0;
  o.placement = Placement::Random;
  o.placementTiltDeg = 10.0;
  const VirtualSubject vs(o);
  const Result r = simulate(o);
  for (int i = 0; i < vs.sensorCount(); ++i)
  {
    EXPECT_LT(gyroIntegrationError(r, vs.sensorName(i)), 0.05) << vs.sensorName(i);
  }
  EXPECT_LT(accelMismatch(vs, r, 1.0, vs.duration() - 0.01, 53, 5e-4), 2e-3);
  // The accelerometer double-integrates to the foot's path over a stride
  // (from rest; the foot travels about two stride lengths in the walk).
  const int foot = sensorIndex(vs, "foot_right");
  const Signal& f = sig(r.imu, "foot_right_ACCEL");
  const Signal& q = sig(r.orientation, "foot_right_ORNT");
  auto accel = [&](std::size_t k)
  {
    return Eigen::Vector3d(
      quat(q, k).toRotationMatrix() * row3(f, k) - Eigen::Vector3d(0, 0, kGravity));
  };
  const std::size_t k0 = 1500, k1 = r.imu.rows() - 1500;
  Eigen::Vector3d p = vs.sensors(r.imu.time[k0]).at(foot).position, v = Eigen::Vector3d::Zero();
  for (std::size_t k = k0; k < k1; ++k)
  {
    const Eigen::Vector3d vn = v + 0.5 * (accel(k) + accel(k + 1)) * 1e-3;
    p += 0.5 * (v + vn) * 1e-3;
    v = vn;
  }
  const Eigen::Vector3d truth = vs.sensors(r.imu.time[k1]).at(foot).position;
  EXPECT_LT((p - truth).norm(), 5e-3);
  EXPECT_GT((truth - vs.sensors(r.imu.time[k0]).at(foot).position).norm(), 2.0);
  // Feet near the floor: the lowest point of each foot's markers over the
  // walk (no exact floor contact is modelled; see the header).
  double lowest = 1e9;
  const Signal& heel = sig(r.markers, "heel_right_POS");
  const Signal& toe = sig(r.markers, "toe_right_POS");
  for (std::size_t k = 0; k < r.markers.rows(); ++k)
  {
    lowest = std::min({ lowest, heel.at(k, 2), toe.at(k, 2) });
  }
  EXPECT_GT(lowest, -0.05);
  std::printf("walking: lowest right heel/toe marker %.3f m (standing: heel %.3f, toe %.3f)\n",
    lowest, heel.at(0, 2), toe.at(0, 2));
  // The lower of the two feet's sole points (heel, toe tip; on the floor
  // standing) over the full-amplitude stride: near the floor.
  const body::SegmentLengths& L = vs.lengths();
  const Eigen::Vector3d heelSole(-0.038 * L.height, -L.ankleHeight, 0.0),
    toeSole(L.foot, -L.ankleHeight, 0.0);
  double soleLo = 1e9, soleHi = -1e9;
  for (double t = 2.0 + vs.strideDuration(); t < 2.0 + 2.0 * vs.strideDuration(); t += 0.002)
  {
    const body::Pose P = vs.pose(t);
    const double z =
      std::min({ P.toEarth(body::FootLeft, heelSole).z(), P.toEarth(body::FootLeft, toeSole).z(),
        P.toEarth(body::FootRight, heelSole).z(), P.toEarth(body::FootRight, toeSole).z() });
    soleLo = std::min(soleLo, z);
    soleHi = std::max(soleHi, z);
  }
  EXPECT_GT(soleLo, -0.02);
  EXPECT_LT(soleHi, 0.02);
  std::printf(
    "walking: the lower foot's lowest sole point between %.3f and %.3f m\n", soleLo, soleHi);
}

TEST(VirtualSubjectSoftTissue, SensorsWobbleSegmentsDoNot)
{
  Options o = ideal(Task::Walking, 4, 1000);
  Options w = o;
  w.softTissueDeg = 5.0;
  const VirtualSubject vs(w);
  const Result a = simulate(o), b = simulate(w);
  // The true joint angles, joint centres and markers are unchanged, bit for bit.
  for (std::size_t j = 0; j < a.jointAngles.signals.size(); ++j)
  {
    EXPECT_TRUE(a.jointAngles.signals[j].values == b.jointAngles.signals[j].values)
      << a.jointAngles.signals[j].name();
  }
  for (std::size_t j = 0; j < a.markers.signals.size(); ++j)
  {
    EXPECT_TRUE(a.markers.signals[j].values == b.markers.signals[j].values);
  }
  // Off-limb sensors are unchanged; the limb sensors turn on their segment
  // by about the amplitude (legs) or 0.3 of it (arms) and come back.
  auto wobble = [&](const std::string& pt, double& gyroDiff)
  {
    const Signal& qa = sig(a.orientation, pt + "_ORNT");
    const Signal& qb = sig(b.orientation, pt + "_ORNT");
    const Signal& ga = sig(a.imu, pt + "_GYRO");
    const Signal& gb = sig(b.imu, pt + "_GYRO");
    double worst = 0.0;
    gyroDiff = 0.0;
    for (std::size_t k = 0; k < a.imu.rows(); ++k)
    {
      worst = std::max(worst, body::rotationAngle(quat(qa, k), quat(qb, k)) / kDeg);
      gyroDiff = std::max(gyroDiff, (row3(ga, k) - row3(gb, k)).norm());
    }
    return worst;
  };
  double gd = 0.0;
  for (const char* pt : { "pelvis", "sternum", "hand_left", "foot_right", "shoulder_left" })
  {
    EXPECT_EQ(wobble(pt, gd), 0.0) << pt;
    EXPECT_EQ(gd, 0.0) << pt;
  }
  for (const char* pt :
    { "upper_leg_left", "upper_leg_right", "lower_leg_left", "lower_leg_right" })
  {
    const double worst = wobble(pt, gd);
    EXPECT_GT(worst, 5.0 - 1e-3) << pt; // the axial amplitude, plus the rocking
    EXPECT_LT(worst, 5.3) << pt;
    EXPECT_GT(gd, 5.0) << pt << " (rad/s: 5 deg at 16-19 Hz)";
    std::printf("soft tissue 5 deg: %s turns up to %.2f deg on the segment, gyro differs by up to "
                "%.1f rad/s\n",
      pt, worst, gd);
  }
  for (const char* pt : { "upper_arm_left", "forearm_right" })
  {
    const double worst = wobble(pt, gd);
    EXPECT_GT(worst, 1.5 - 1e-3) << pt;
    EXPECT_LT(worst, 1.6) << pt;
  }
  // Still exactly at the start and, 1.5 s after the last excitation, at the end.
  for (std::size_t k : { std::size_t(0), std::size_t(1999), b.imu.rows() - 1 })
  {
    EXPECT_TRUE(
      row3(sig(a.imu, "lower_leg_left_GYRO"), k) == row3(sig(b.imu, "lower_leg_left_GYRO"), k))
      << k;
  }
  // The signals with the wobble stay consistent.
  for (const char* pt : { "upper_leg_right", "lower_leg_left", "forearm_right" })
  {
    EXPECT_LT(gyroIntegrationError(b, pt), 0.05) << pt;
  }
  // (5-point differences at 0.4 ms: the 3-point ones are too coarse for
  // the 16-19 Hz oscillation's onset)
  const double mismatch = accelMismatch(vs, b, 2.0, vs.duration(), 7, 4e-4, true);
  double peak = 0.0; // what the wobble adds to the accelerometer
  for (std::size_t k = 0; k < a.imu.rows(); ++k)
  {
    peak = std::max(peak,
      (row3(sig(a.imu, "lower_leg_left_ACCEL"), k) - row3(sig(b.imu, "lower_leg_left_ACCEL"), k))
        .norm());
  }
  EXPECT_GT(peak, 10.0);
  EXPECT_LT(mismatch, 5e-4 * peak);
  std::printf("soft tissue 5 deg: the wobble adds up to %.1f m/s^2 to the shank's accelerometer; "
              "accelerometer vs 5-point differences (h = 0.4 ms): %.2g m/s^2\n",
    peak, mismatch);
}

TEST(VirtualSubjectSoftTissue, AtRepetitionStartsAndEnds)
{
  Options o = ideal(Task::HipFlexion, 2, 200);
  o.softTissueDeg = 4.0;
  const VirtualSubject vs(o);
  ASSERT_EQ(vs.tissueEvents().size(), 4u);
  const Phase& ph = vs.phases()[1];
  EXPECT_EQ(vs.tissueEvents()[0].time, ph.start);
  EXPECT_EQ(vs.tissueEvents()[1].time, ph.end());
  const int i = sensorIndex(vs, "lower_leg_left");
  Eigen::Matrix3d W;
  Eigen::Vector3d site;
  double largest = 0.0;
  for (double s = 0.0; s < 0.2; s += 5e-4)
  {
    vs.softTissue(i, ph.start + s, W, site);
    largest = std::max(largest, std::acos(std::min(1.0, 0.5 * (W.trace() - 1.0))) / kDeg);
  }
  EXPECT_GT(largest, 4.0 - 1e-3); // one excitation: the amplitude (0.5 ms steps here)
  EXPECT_LT(largest, 4.25);
  vs.softTissue(i, ph.start - 1e-3, W, site);
  EXPECT_TRUE(W == Eigen::Matrix3d::Identity());
  // The sensor slides around the bone line: its distance from it is kept.
  vs.softTissue(i, ph.start + 0.02, W, site);
  EXPECT_NEAR(
    std::hypot(site.x(), site.z()), std::hypot(vs.sensorSite(i).x(), vs.sensorSite(i).z()), 1e-12);
  EXPECT_GT((site - vs.sensorSite(i)).norm(), 1e-3);
}

TEST(VirtualSubjectFloorField, FeetDisturbedTrunkNot)
{
  Options o = ideal(Task::ShoulderAbduction, 1, 50);
  o.magnetic.floorDisturbance = Eigen::Vector3d(0.0, 20.0, -38.0); // along the earth's field
  o.magnetic.floorDisturbanceHeight = 0.2;
  const VirtualSubject vs(o);
  const Result r = simulate(o);
  const Eigen::Vector3d earth = r.earthField;
  const auto kin = vs.sensors(0.5);
  auto deviation = [&](const std::string& pt)
  {
    const int i = sensorIndex(vs, pt);
    const Eigen::Vector3d m = row3(sig(r.imu, pt + "_MAGN"), 25); // t = 0.5 s
    // The formula: d / (1 + (z / h)^3) at the sensor's height.
    const double z = kin[i].position.z() / 0.2;
    const Eigen::Vector3d expected =
      kin[i].R.transpose() * (earth + o.magnetic.floorDisturbance / (1 + z * z * z));
    EXPECT_LT((m - expected).norm(), 1e-9) << pt;
    return std::abs(m.norm() - earth.norm());
  };
  const double foot = deviation("foot_left"), shank = deviation("lower_leg_right"),
               thigh = deviation("upper_leg_left"), thorax = deviation("sternum");
  EXPECT_GT(foot, 35.0);
  EXPECT_LT(shank, 0.35 * foot);
  EXPECT_GT(shank, 1.0);
  EXPECT_LT(thigh, 1.0);
  EXPECT_LT(thorax, 0.2);
  std::printf("floor disturbance (0, 20, -38) uT at h = 0.2 m: |m| deviates by foot %.2f, shank "
              "%.2f, thigh %.2f, sternum %.3f uT\n",
    foot, shank, thigh, thorax);
  Options bad = o;
  bad.magnetic.floorDisturbanceHeight = 0.0;
  EXPECT_THROW(VirtualSubject{ bad }, std::invalid_argument);
}

TEST(VirtualSubjectPlacement, RejectsBadOptions)
{
  auto bad = [](auto mutate)
  {
    Options o;
    mutate(o);
    EXPECT_THROW(VirtualSubject{ o }, std::invalid_argument);
  };
  bad([](Options& o) { o.placement = static_cast<Placement>(5); });
  bad([](Options& o) { o.placementTiltDeg = 31.0; });
  bad([](Options& o) { o.placementTiltDeg = -1.0; });
  bad([](Options& o) { o.softTissueDeg = std::nan(""); });
  bad([](Options& o) { o.softTissueDeg = 21.0; });
  bad([](Options& o) { o.magnetic.floorDisturbance.x() = INFINITY; });
  Options fine;
  fine.task = Task::Walking;
  fine.repetitions = 0;
  EXPECT_NO_THROW(simulate(fine));
}
