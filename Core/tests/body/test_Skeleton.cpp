// SPDX-License-Identifier: BSD-3-Clause
// Tests of the skeleton stage against independent references: the virtual
// subject's ground truth (joint angles, joint centres, mounting), positions
// written out by hand for the anatomical pose, segment lengths, and the
// thesis's eq. 3 recomputed from joint-centre differences.
#include "imu/base/Constants.h"
#include "imu/body/BodyModel.h"
#include "imu/body/BodyRotation.h"
#include "imu/body/Skeleton.h"
#include "imu/base/TrackedPoints.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <future>
#include <functional>
#include <filesystem>
#include <chrono>

#include <cmath>
#include <fstream>
#include <random>

using namespace imu;
using namespace imu::body;
using namespace imu::skeleton;

namespace
{
const std::string kData = std::string(IMU_SOURCE_DIR) + "/Testing/Data/skeleton/";

sim::Options subject(sim::Task task, int reps, double misalignment = 0.0)
{
  sim::Options o;
  o.task = task;
  o.repetitions = reps;
  o.samplingRate = 50.0;
  o.errors.ideal = true;
  o.misalignmentDeg = misalignment;
  return o;
}

Options skeletonOptions(const sim::Result& r, const sim::Options& so)
{
  Options o;
  o.lengths = sim::resolveLengths(so.body);
  std::vector<std::string> pts;
  for (const auto& s : r.orientation.signals)
  {
    pts.push_back(s.point);
  }
  o.mapping = defaultMapping(pts, so.includeHead);
  o.includeHead = so.includeHead;
  return o;
}

Eigen::Vector3d row3(const Signal& s, std::size_t k)
{
  return { s.at(k, 0), s.at(k, 1), s.at(k, 2) };
}

/// Largest difference of the three-axis angles (deg). At the ISB shoulder
/// singularity (true elevation below 1e-4 deg, arm hanging) plane and axial
/// rotation are not defined separately, and the ground truth's values there
/// are not reliable either: when rounding puts R(1,1) one ulp below 1,
/// body::toEulerYXY sees an elevation of 1.5e-8 rad and splits noise into
/// plane and axial rotation. There only the elevation is compared (to 1e-5
/// deg: acos resolves no better near elevation 0); the
/// segment orientations themselves are compared with the subject's pose in
/// TrueOrientationsGiveGroundTruthAnglesAndCentres.
double maxAngleError(const SignalTable& got, const SignalTable& truth)
{
  double worst = 0.0;
  for (const auto& t : truth.signals)
  {
    const Signal* g = got.find(t.name());
    EXPECT_NE(g, nullptr) << t.name();
    if (!g)
    {
      return 1e9;
    }
    EXPECT_EQ(g->componentNames, t.componentNames) << t.name();
    const JointDefinition& j = jointDefinition(t.point);
    for (std::size_t k = 0; k < truth.rows(); ++k)
    {
      const Eigen::Vector3d a = row3(*g, k), b = row3(t, k);
      if (j.sequence == JointSequence::EulerYXY && std::abs(b[1]) < 1e-4)
      {
        // acos near 1 resolves sqrt(2 ulp) = 2.1e-8 rad = 1.2e-6 deg: scaled
        // by 0.1 so that this branch is held to 1e-5 deg.
        worst = std::max(worst, 0.1 * std::abs(a[1] - b[1]));
        continue;
      }
      for (int c = 0; c < 3; ++c)
      {
        double d = std::abs(a[c] - b[c]);
        d = std::min(d, std::abs(360.0 - d)); // a +-180 wrap is the same angle
        worst = std::max(worst, d);
      }
    }
  }
  return worst;
}

std::string writeTemp(const std::string& name, const std::string& text)
{
  const std::string path = std::string(testing::TempDir()) + name;
  std::ofstream(path) << text;
  return path;
}
}

TEST(Skeleton, LengthsDefaultsAndErrors)
{
  SegmentLengths in;
  in.height = 1.80;
  in.ankleHeight = in.pelvisWidth = in.trunk = in.shoulder = in.upperArm = in.forearm = 0.0;
  in.hand = in.thigh = in.shank = in.foot = in.head = 0.0;
  in.thigh = 0.5;
  const SegmentLengths L = resolveLengths(in);
  EXPECT_DOUBLE_EQ(L.thigh, 0.5);
  EXPECT_DOUBLE_EQ(L.shank, 0.246 * 1.80); // Winter, Fig. 4.1: 0.285 H - 0.039 H
  EXPECT_DOUBLE_EQ(L.upperArm, 0.186 * 1.80);
  in.forearm = -0.1;
  EXPECT_THROW(resolveLengths(in), SkeletonError);
  in.forearm = 0.0;
  in.height = 0.0;
  EXPECT_THROW(resolveLengths(in), SkeletonError);
}

TEST(Skeleton, SubjectFile)
{
  SegmentLengths base;
  base.height = 1.75;
  const SegmentLengths L = resolveLengths(loadSubjectFile(kData + "subject.json", base));
  EXPECT_DOUBLE_EQ(L.height, 1.68);
  EXPECT_DOUBLE_EQ(L.thigh, 0.41);
  EXPECT_DOUBLE_EQ(L.upperArm, 0.30);
  EXPECT_DOUBLE_EQ(L.shank, 0.246 * 1.68);
  try
  {
    loadSubjectFile(kData + "bad_length.json", base);
    FAIL() << "no error for a zero length";
  }
  catch (const SkeletonError& e)
  {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_length.json:3:3"), std::string::npos) << m;
    EXPECT_NE(m.find("forearm"), std::string::npos) << m;
  }
  try
  {
    loadSubjectFile(kData + "malformed.json", base);
    FAIL() << "no error for malformed JSON";
  }
  catch (const SkeletonError& e)
  {
    EXPECT_NE(std::string(e.what()).find("malformed.json:4:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadSubjectFile(writeTemp("unknown.json", "{\"tibia\": 0.4}"), base), SkeletonError);
  EXPECT_THROW(loadSubjectFile(kData + "does-not-exist.json", base), SkeletonError);
}

TEST(Skeleton, HostileSubjectAndMappingFiles)
{
  auto errorOf = [](const std::function<void()>& f)
  {
    try
    {
      f();
    }
    catch (const SkeletonError& e)
    {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const SegmentLengths base;
  // A body 1e308 m tall drew a skeleton 1e307 m wide.
  std::string m =
    errorOf([&] { loadSubjectFile(writeTemp("tall.json", "{\n \"height\": 1e308\n}"), base); });
  EXPECT_NE(m.find("tall.json:2:2: 'height' must be in [0.3, 3] m, got 1e+308"), std::string::npos)
    << m;
  m = errorOf([&] { loadSubjectFile(writeTemp("thigh.json", "{\"thigh\": 2}"), base); });
  EXPECT_NE(m.find("'thigh' must be in (0, 1.5] m"), std::string::npos) << m;
  m = errorOf(
    [&] { loadSubjectFile(writeTemp("twice.json", "{\"height\": 1.7,\n\"height\": 1.8}"), base); });
  EXPECT_NE(m.find("twice.json:2:1:"), std::string::npos) << m;
  EXPECT_NE(m.find("appears twice"), std::string::npos) << m;
  m = errorOf([&] { loadSubjectFile(writeTemp("big.json", "{\"height\": 1e400}"), base); });
  EXPECT_NE(m.find("out of the range of a double"), std::string::npos) << m;
  // Special files: refused before any read.
  const std::string dir = writeTemp("d.json", "{}") + ".dir";
  std::filesystem::create_directories(dir);
  m = errorOf([&] { loadMappingFile(dir, defaultMapping({}, false)); });
  EXPECT_NE(m.find("is a directory, not a file"), std::string::npos) << m;
  const std::string fifo = dir + "/mapping.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto f =
    std::async(std::launch::async, [&] { return errorOf([&] { loadSubjectFile(fifo, base); }); });
  ASSERT_EQ(f.wait_for(std::chrono::seconds(10)), std::future_status::ready)
    << "a FIFO subject file hung";
  EXPECT_NE(f.get().find("is a FIFO (named pipe), not a file"), std::string::npos);
  const std::string zero = dir + "/zero.txt";
  std::filesystem::create_symlink("/dev/zero", zero);
  m = errorOf([&] { loadMappingFile(zero, defaultMapping({}, false)); });
  EXPECT_NE(m.find("is a character device"), std::string::npos) << m;
  std::filesystem::remove_all(dir);
  // A point name with a NUL byte (it would cut the array name short in VTK).
  m = errorOf(
    [&]
    {
      parseMapping(
        std::string("pelvis=hip\nthigh_left=a") + '\0' + "b", defaultMapping({}, false), "map");
    });
  EXPECT_NE(m.find("map:2:1: bad point name \"a\\x00b\""), std::string::npos) << m;
  // Line and column far into a long file are still exact.
  std::string many;
  for (int i = 0; i < 20000; ++i)
  {
    many += "pelvis=p" + std::to_string(i) + "\n";
  }
  m = errorOf([&] { parseMapping(many + "  femur=x\n", defaultMapping({}, false), "long"); });
  EXPECT_NE(m.find("long:20001:3: unknown segment"), std::string::npos) << m;
}

TEST(Skeleton, WithoutOrientationsOneErrorSaysWhatIsMissing)
{
  // A recording of raw signals given straight to the skeleton (fusion forgotten).
  SignalTable t;
  t.time = { 0.0, 0.01, 0.02 };
  t.addSignal("pelvis", "ACCEL", "m/s^2", { "x", "y", "z" }).values.assign(9, 0.0);
  t.addSignal("pelvis", "GYRO", "rad/s", { "x", "y", "z" }).values.assign(9, 0.0);
  Options o;
  o.mapping = defaultMapping({ "pelvis" }, false);
  try
  {
    Skeleton sk(o, t);
    FAIL() << "built a skeleton without orientations";
  }
  catch (const SkeletonError& e)
  {
    EXPECT_NE(std::string(e.what()).find("no <point>_ORNT arrays"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("IMU Orientation Fusion"), std::string::npos) << e.what();
  }
}

TEST(Skeleton, Mapping)
{
  // The qmt recording's names: "pelvis" beside "lower_back", no scapula sensors.
  const std::vector<std::string> qmt = { "pelvis", "lower_back", "sternum", "head",
    "upper_arm_left", "forearm_left", "hand_left", "upper_arm_right", "forearm_right", "hand_right",
    "upper_leg_left", "lower_leg_left", "foot_left", "upper_leg_right", "lower_leg_right",
    "foot_right" };
  Mapping m = defaultMapping(qmt, false);
  EXPECT_EQ(m[Pelvis], "pelvis");
  EXPECT_EQ(m[Thorax], "sternum");
  EXPECT_EQ(m[ScapulaLeft], "sternum");
  EXPECT_EQ(m[ThighLeft], "upper_leg_left");
  EXPECT_EQ(m[Head], "");
  EXPECT_EQ(defaultMapping({ "hip", "l_thigh", "upper_back" }, false)[ThighLeft], "l_thigh");
  EXPECT_EQ(defaultMapping({ "hip", "l_thigh", "upper_back" }, false)[Pelvis], "hip");
  m =
    parseMapping("pelvis=lower_back, thigh_left = upper_leg_right;upper_leg_right=upper_leg_left\n"
                 "# a comment, with commas\nforearm_left=",
      m, "prop");
  EXPECT_EQ(m[Pelvis], "lower_back");
  EXPECT_EQ(m[ThighLeft], "upper_leg_right");
  EXPECT_EQ(m[ThighRight], "upper_leg_left");
  EXPECT_EQ(m[ForearmLeft], "");
  try
  {
    parseMapping("pelvis=hip,\n  femur_left=x", m, "map.txt");
    FAIL();
  }
  catch (const SkeletonError& e)
  {
    EXPECT_NE(
      std::string(e.what()).find("map.txt:2:3: unknown segment 'femur_left'"), std::string::npos)
      << e.what();
  }
  EXPECT_THROW(parseMapping("pelvis", m, "p"), SkeletonError);
  const Mapping f = loadMappingFile(kData + "mapping.txt", defaultMapping(qmt, false));
  EXPECT_EQ(f[Pelvis], "lower_back");
  EXPECT_EQ(f[ScapulaRight], "sternum");
}

TEST(Skeleton, AnatomicalPoseStandingFigure)
{
  const SegmentLengths L = winterSegmentLengths(1.75);
  std::array<Eigen::Matrix3d, SegmentCount> R;
  R.fill(bodyFrame(0.0)); // facing North: anterior +y, superior +z, right +x
  std::array<bool, SegmentCount> ok;
  ok.fill(true);
  const Figure f = assemble(L, R, ok, Root::PelvisFixed);
  const double hip = L.ankleHeight + L.shank + L.thigh;
  const double neck = hip + L.trunk;
  auto expectAt = [&](Landmark l, double x, double y, double z)
  {
    EXPECT_TRUE(f.landmarkValid[l]) << landmarkName(l);
    EXPECT_NEAR((f.landmark[l] - Eigen::Vector3d(x, y, z)).norm(), 0.0, 1e-12) << landmarkName(l);
  };
  expectAt(LmPelvis, 0, 0, hip);
  expectAt(LmHipLeft, -L.pelvisWidth / 2, 0, hip);
  expectAt(LmHipRight, L.pelvisWidth / 2, 0, hip);
  expectAt(LmKneeRight, L.pelvisWidth / 2, 0, hip - L.thigh);
  expectAt(LmAnkleLeft, -L.pelvisWidth / 2, 0, L.ankleHeight);
  expectAt(LmToeLeft, -L.pelvisWidth / 2, L.foot, L.ankleHeight);
  expectAt(LmNeck, 0, 0, neck);
  expectAt(LmShoulderLeft, -L.shoulder, 0, neck);
  expectAt(LmElbowRight, L.shoulder, 0, neck - L.upperArm);
  expectAt(LmWristRight, L.shoulder, 0, neck - L.upperArm - L.forearm);
  expectAt(LmFingerLeft, -L.shoulder, 0, neck - L.upperArm - L.forearm - L.hand);
  expectAt(LmHeadTop, 0, 0, neck + L.head);
  EXPECT_NEAR(f.landmark[LmHeadTop].z(), 1.75, 1e-12); // Winter: the head top at the body height
  // Lowest point on the ground: the toes and ankles at ankle height come down to 0.
  const Figure g = assemble(L, R, ok, Root::LowestPointOnGround);
  EXPECT_NEAR(g.landmark[LmAnkleLeft].z(), 0.0, 1e-12);
  EXPECT_NEAR(g.landmark[LmNeck].z(), neck - L.ankleHeight, 1e-12);
}

TEST(Skeleton, ChainLengthsPreservedForAnyOrientations)
{
  const SegmentLengths L = winterSegmentLengths(1.62);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial)
  {
    std::array<Eigen::Matrix3d, SegmentCount> R;
    for (auto& r : R)
    {
      r = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
    }
    std::array<bool, SegmentCount> ok;
    ok.fill(true);
    const Figure f = assemble(L, R, ok, trial % 2 ? Root::LowestPointOnGround : Root::PelvisFixed);
    const double lengthOf[SegmentCount] = { L.pelvisWidth / 2, L.trunk, L.shoulder, L.shoulder,
      L.upperArm, L.upperArm, L.forearm, L.forearm, L.hand, L.hand, L.thigh, L.thigh, L.shank,
      L.shank, L.foot, L.foot, L.head };
    for (int s = 0; s < SegmentCount; ++s)
    {
      const auto e = segmentEnds(static_cast<Segment>(s));
      if (s == Pelvis)
      {
        EXPECT_NEAR((f.landmark[e.first] - f.landmark[LmPelvis]).norm(), lengthOf[s], 1e-12);
        EXPECT_NEAR((f.landmark[e.second] - f.landmark[LmPelvis]).norm(), lengthOf[s], 1e-12);
        continue;
      }
      EXPECT_NEAR((f.landmark[e.second] - f.landmark[e.first]).norm(), lengthOf[s], 1e-12)
        << segmentName(static_cast<Segment>(s));
    }
    if (trial % 2)
    {
      double zmin = 1e9;
      for (const auto& p : f.landmark)
      {
        zmin = std::min(zmin, p.z());
      }
      EXPECT_NEAR(zmin, 0.0, 1e-12);
    }
  }
}

TEST(Skeleton, TrueOrientationsGiveGroundTruthAnglesAndCentres)
{
  for (sim::Task task :
    { sim::Task::ShoulderAbduction, sim::Task::ElbowFlexion, sim::Task::HipFlexion })
  {
    sim::Options so = subject(task, 2);
    so.includeHead = task == sim::Task::HipFlexion;
    so.headingDeg = 30.0;
    const sim::Result r = sim::simulate(so);
    const Skeleton sk(skeletonOptions(r, so), r.orientation);
    EXPECT_TRUE(sk.warnings().empty());
    const SignalTable angles = sk.jointAngles();
    EXPECT_LT(maxAngleError(angles, r.jointAngles), 1e-6) << sim::taskName(task);
    // Joint centres, row by row.
    double worst = 0.0;
    for (std::size_t k = 0; k < r.jointCentres.rows(); k += 3)
    {
      const Figure f = sk.figureAtRow(k);
      for (int l = 0; l < LandmarkCount; ++l)
      {
        if (l == LmHeadTop && !so.includeHead)
        {
          EXPECT_FALSE(f.landmarkValid[l]);
          continue;
        }
        EXPECT_TRUE(f.landmarkValid[l]);
        worst = std::max(worst, (f.landmark[l] - row3(r.jointCentres.signals[l], k)).norm());
      }
    }
    EXPECT_LT(worst, 1e-9) << sim::taskName(task);
    // Segment orientations against the subject's analytic pose.
    const sim::VirtualSubject vs(so);
    double worstR = 0.0;
    for (std::size_t k = 0; k < r.orientation.rows(); k += 7)
    {
      const Pose P = vs.pose(r.orientation.time[k]);
      const Figure f = sk.figureAtRow(k);
      for (int s = 0; s < SegmentCount; ++s)
      {
        if (s != Head || so.includeHead)
        {
          worstR = std::max(worstR, (f.R[s] - P.R[s]).norm());
        }
      }
    }
    EXPECT_LT(worstR, 1e-12) << sim::taskName(task);
    // Interpolated time between two rows lies between the rows' figures.
    const double t = 0.5 * (r.orientation.time[100] + r.orientation.time[101]);
    const Figure mid = sk.figureAt(t), a = sk.figureAtRow(100), b = sk.figureAtRow(101);
    const Eigen::Vector3d e =
      mid.landmark[LmWristLeft] - 0.5 * (a.landmark[LmWristLeft] + b.landmark[LmWristLeft]);
    EXPECT_LT(e.norm(), 1e-4);
    EXPECT_EQ((sk.figureAt(r.orientation.time[57]).landmark[LmToeRight] -
                sk.figureAtRow(57).landmark[LmToeRight])
                .norm(),
      0.0);
  }
}

TEST(Skeleton, IncludedAngleIsTheAngleBetweenJointCentreVectors)
{
  const sim::Options so = subject(sim::Task::HipFlexion, 2);
  const sim::Result r = sim::simulate(so);
  const Skeleton sk(skeletonOptions(r, so), r.orientation);
  const SignalTable a = sk.jointAngles();
  // (joint, A from, A to, B from, B to) in landmarks; A for the shoulder is neck -> mid-hip.
  struct Case
  {
    const char* joint;
    Landmark a0, a1, b0, b1;
  };
  const Case cases[] = {
    { "shoulder_left", LmNeck, LmPelvis, LmShoulderLeft, LmElbowLeft },
    { "elbow_right", LmShoulderRight, LmElbowRight, LmElbowRight, LmWristRight },
    { "wrist_left", LmElbowLeft, LmWristLeft, LmWristLeft, LmFingerLeft },
    { "knee_left", LmHipLeft, LmKneeLeft, LmKneeLeft, LmAnkleLeft },
    { "knee_right", LmHipRight, LmKneeRight, LmKneeRight, LmAnkleRight },
    { "ankle_right", LmKneeRight, LmAnkleRight, LmAnkleRight, LmToeRight },
  };
  double worst = 0.0, range = 0.0;
  for (const auto& c : cases)
  {
    const Signal& g = *a.find(std::string(c.joint) + "_included_JNTANG");
    double lo = 1e9, hi = -1e9;
    for (std::size_t k = 0; k < a.rows(); k += 2)
    {
      auto lm = [&](Landmark l) { return row3(r.jointCentres.signals[l], k); };
      const Eigen::Vector3d A = lm(c.a1) - lm(c.a0), B = lm(c.b1) - lm(c.b0);
      // Kahan's stable angle between vectors (exact near 0 and 180, unlike acos).
      const Eigen::Vector3d a1 = A.normalized(), b1 = B.normalized();
      const double ref = 2.0 * std::atan2((a1 - b1).norm(), (a1 + b1).norm()) / kDeg;
      worst = std::max(worst, std::abs(g.at(k, 0) - ref));
      lo = std::min(lo, ref);
      hi = std::max(hi, ref);
    }
    range = std::max(range, hi - lo);
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(range, 60.0); // the knees flex to about 90 deg in task C
  // Standing: gamma 0 except the ankle (90).
  EXPECT_NEAR(a.find("knee_left_included_JNTANG")->at(0, 0), 0.0, 1e-6);
  EXPECT_NEAR(a.find("ankle_left_included_JNTANG")->at(0, 0), 90.0, 1e-6);
}

TEST(Skeleton, ShoulderXZY)
{
  // Inverse of the composition written out.
  const Eigen::Vector3d abc(0.3, -0.7, 1.1);
  EXPECT_LT((toCardanXZY(fromCardanXZY(abc)) - abc).norm(), 1e-12);
  // Hand-built humeri relative to an identity thorax.
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Left arm out sideways by 90 deg: the humerus -Y turns to -Z (left), rotation +90 about X.
  Eigen::Vector3d s = shoulderXZYDeg(-1, I, rotX(90 * kDeg));
  EXPECT_NEAR(s[0], 90.0, 1e-9);
  EXPECT_NEAR(s[1], 0.0, 1e-9);
  s = shoulderXZYDeg(+1, I, rotX(-60 * kDeg)); // right arm out to +Z
  EXPECT_NEAR(s[0], 60.0, 1e-9);
  // Forward flexion 40 deg: -Y turns toward +X, rotation +40 about Z, both sides.
  EXPECT_NEAR(shoulderXZYDeg(-1, I, rotZ(40 * kDeg))[1], 40.0, 1e-9);
  EXPECT_NEAR(shoulderXZYDeg(+1, I, rotZ(40 * kDeg))[1], 40.0, 1e-9);
  // Internal rotation of the right arm is +Y (ISB, as the Y-X-Y table).
  EXPECT_NEAR(shoulderXZYDeg(+1, I, rotY(25 * kDeg))[2], 25.0, 1e-9);
  EXPECT_NEAR(shoulderXZYDeg(-1, I, rotY(-25 * kDeg))[2], 25.0, 1e-9);
  // On the virtual subject's abduction: XZY abduction equals the ISB elevation (plane 0).
  const sim::Options so = subject(sim::Task::ShoulderAbduction, 1);
  const sim::Result r = sim::simulate(so);
  Options o = skeletonOptions(r, so);
  o.shoulder = ShoulderSequence::XZY;
  const SignalTable a = Skeleton(o, r.orientation).jointAngles();
  const Signal& x = *a.find("shoulder_right_JNTANG");
  EXPECT_EQ(x.componentNames[0], "abduction");
  const Signal& t = *r.jointAngles.find("shoulder_right_JNTANG");
  double peak = 0.0;
  for (std::size_t k = 0; k < a.rows(); ++k)
  {
    if (std::abs(t.at(k, 0)) < 1e-9 && t.at(k, 1) > 10.0) // in the frontal plane
    {
      EXPECT_NEAR(x.at(k, 0), t.at(k, 1), 1e-6);
      peak = std::max(peak, x.at(k, 0));
    }
  }
  EXPECT_GT(peak, 80.0);
}

TEST(Skeleton, NPoseRecoversMountingMisalignment)
{
  sim::Options so = subject(sim::Task::ElbowFlexion, 2, 8.0);
  so.headingDeg = -20.0;
  const sim::Result r = sim::simulate(so);
  const sim::VirtualSubject vs(so);
  Options o = skeletonOptions(r, so);
  // The thesis's nominal mounting is now wrong by several degrees.
  const double thesisError = maxAngleError(Skeleton(o, r.orientation).jointAngles(), r.jointAngles);
  EXPECT_GT(thesisError, 3.0);

  o.mounting = Mounting::NPose;
  o.referenceStart = 0.0;
  o.referenceEnd = 1.5; // the still start (2 s before the clap)
  o.referenceHeadingDeg = -20.0;
  const Skeleton known(o, r.orientation);
  EXPECT_TRUE(known.warnings().empty());
  for (const auto& c : known.calibration())
  {
    int i = 0;
    while (vs.sensorName(i) != c.point)
    {
      ++i;
    }
    EXPECT_LT((c.sensorToSegment - vs.sensorAxes(i)).norm(), 1e-9) << c.point;
  }
  EXPECT_LT(maxAngleError(known.jointAngles(), r.jointAngles), 1e-6);

  // Estimated facing: one common rotation about the vertical separates the
  // recovered mountings from the truth, and it is small.
  o.referenceHeadingDeg = std::numeric_limits<double>::quiet_NaN();
  const Skeleton est(o, r.orientation);
  EXPECT_NEAR(est.referenceHeadingDeg(), -20.0, 3.0);
  const Eigen::Matrix3d D = est.calibration()[0].sensorToSegment * vs.sensorAxes(0).transpose();
  const double delta = Eigen::AngleAxisd(D).angle() / kDeg;
  EXPECT_NEAR(delta, std::abs(est.referenceHeadingDeg() + 20.0), 1e-6);
  for (const auto& c : est.calibration())
  {
    int i = 0;
    while (vs.sensorName(i) != c.point)
    {
      ++i;
    }
    EXPECT_LT((c.sensorToSegment * vs.sensorAxes(i).transpose() - D).norm(), 1e-9) << c.point;
  }
  EXPECT_LT(
    (D * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY()).norm(), 1e-9); // about segment Y (up)
}

TEST(Skeleton, NPosePerSensorHeadingUndoesArbitraryEarthFrames)
{
  // Each sensor's orientation in its own earth frame (heading turned by a
  // random angle), as with 6D fusion; gravity from the ideal accelerometer.
  const sim::Options so = subject(sim::Task::HipFlexion, 2);
  const sim::Result r = sim::simulate(so);
  SignalTable in = r.orientation;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (auto& s : in.signals)
  {
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ()));
    for (std::size_t k = 0; k < in.rows(); ++k)
    {
      const Eigen::Quaterniond q =
        turn * Eigen::Quaterniond(s.at(k, 0), s.at(k, 1), s.at(k, 2), s.at(k, 3));
      s.at(k, 0) = q.w();
      s.at(k, 1) = q.x();
      s.at(k, 2) = q.y();
      s.at(k, 3) = q.z();
    }
  }
  for (const auto& s : r.imu.signals)
  {
    if (s.type == "ACCEL")
    {
      in.signals.push_back(s);
    }
  }
  Options o = skeletonOptions(r, so);
  o.mounting = Mounting::Thesis;
  EXPECT_GT(maxAngleError(Skeleton(o, in).jointAngles(), r.jointAngles), 10.0);
  o.mounting = Mounting::NPosePerSensorHeading;
  o.referenceEnd = 1.5;
  const Skeleton sk(o, in);
  EXPECT_LT(maxAngleError(sk.jointAngles(), r.jointAngles), 1e-6);
  // Facing North (heading 0) in the reference pose: the toes point to +y.
  const Figure f = sk.figureAtRow(0);
  const Eigen::Vector3d foot = f.landmark[LmToeLeft] - f.landmark[LmAnkleLeft];
  EXPECT_NEAR(foot.normalized().y(), 1.0, 1e-9);
}

TEST(Skeleton, MovingReferenceWindowWarns)
{
  const sim::Options so = subject(sim::Task::ShoulderAbduction, 2);
  const sim::Result r = sim::simulate(so);
  const sim::VirtualSubject vs(so);
  Options o = skeletonOptions(r, so);
  o.mounting = Mounting::NPose;
  o.referenceStart = vs.repetitionsBegin();
  o.referenceEnd = vs.repetitionsBegin() + 1.0;
  const Skeleton sk(o, r.orientation);
  bool found = false;
  for (const auto& w : sk.warnings())
  {
    if (w.find("upper_arm_left") != std::string::npos && w.find("rotates by") != std::string::npos)
    {
      found = true;
      // The arm rises tens of degrees in that second.
      const double deg = std::stod(w.substr(w.find("rotates by") + 11));
      EXPECT_GT(deg, 10.0) << w;
    }
  }
  EXPECT_TRUE(found);
  o.referenceStart = 1000.0;
  o.referenceEnd = 1001.0;
  EXPECT_THROW(Skeleton(o, r.orientation), SkeletonError);
}

TEST(Skeleton, UnmappedSegmentStopsItsChain)
{
  const sim::Options so = subject(sim::Task::ElbowFlexion, 1);
  const sim::Result r = sim::simulate(so);
  Options o = skeletonOptions(r, so);
  o.mapping[ForearmLeft].clear();
  const Skeleton sk(o, r.orientation);
  ASSERT_EQ(sk.warnings().size(), 1u);
  EXPECT_NE(sk.warnings()[0].find("forearm_left"), std::string::npos);
  const Figure f = sk.figureAtRow(10);
  EXPECT_TRUE(f.landmarkValid[LmElbowLeft]);
  EXPECT_FALSE(f.landmarkValid[LmWristLeft]);
  EXPECT_FALSE(f.landmarkValid[LmFingerLeft]);
  EXPECT_TRUE(f.landmarkValid[LmFingerRight]);
  EXPECT_TRUE(f.landmarkValid[LmToeLeft]);
  const SignalTable a = sk.jointAngles();
  EXPECT_TRUE(std::isnan(a.find("elbow_left_JNTANG")->at(10, 0)));
  EXPECT_TRUE(std::isnan(a.find("wrist_left_included_JNTANG")->at(10, 0)));
  EXPECT_FALSE(std::isnan(a.find("elbow_right_JNTANG")->at(10, 0)));
  // A mapped point without ORNT, and a negative length, are errors.
  o.mapping[ForearmLeft] = "no_such_sensor";
  EXPECT_THROW(Skeleton(o, r.orientation), SkeletonError);
  o.mapping[ForearmLeft] = "forearm_left";
  o.lengths.thigh = -0.4;
  EXPECT_THROW(Skeleton(o, r.orientation), SkeletonError);
}

// The default series of a joint-angle chart: one primary angle at each main joint of either
// side (hips, knees, ankles, shoulders, elbows), none at wrists, trunk or neck; the shoulder's
// is elevation in the ISB Y-X-Y sequence and abduction in the X-Z-Y one.
TEST(MainPrimaryAngle, OnePerMainJoint)
{
  for (const auto& j : jointDefinitions(true))
  {
    int primaries = 0;
    for (const auto& c : j.components)
    {
      primaries += isMainPrimaryAngle(j.name, c) ? 1 : 0;
    }
    const bool main = j.name.rfind("wrist", 0) != 0 && j.name != "trunk" && j.name != "neck";
    EXPECT_EQ(primaries, main ? 1 : 0) << j.name;
  }
  EXPECT_TRUE(isMainPrimaryAngle("knee_right", "flexion"));
  EXPECT_TRUE(isMainPrimaryAngle("ankle_left", "dorsiflexion"));
  EXPECT_TRUE(isMainPrimaryAngle("shoulder_left", "elevation"));
  EXPECT_TRUE(isMainPrimaryAngle("shoulder_right", "abduction")); // X-Z-Y sequence
  EXPECT_FALSE(isMainPrimaryAngle("shoulder_left", "plane_of_elevation"));
  EXPECT_FALSE(isMainPrimaryAngle("hip_left", "abduction"));
  EXPECT_FALSE(isMainPrimaryAngle("wrist_left", "flexion"));
  EXPECT_FALSE(isMainPrimaryAngle("knee", "flexion")); // no side: not a joint column
}
