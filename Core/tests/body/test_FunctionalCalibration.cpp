// SPDX-License-Identifier: BSD-3-Clause
// The placement-agnostic calibration (Mounting::Functional, imu/body/Skeleton.h)
// on the virtual subject with sensors re-worn anywhere around their segments,
// against the subject's true joint angles. The tests feed the true orientations (the
// fusion's part is measured by Benchmarks/bench_placement.py through the pipeline), so
// their accelerometers are bias-free, as IMUCalibration leaves them: the calibration takes
// the pose's vertical from the accelerometer, which a perfect fusion agrees with only then.
#include "imu/base/Constants.h"
#include "imu/body/BodyRotation.h"
#include "imu/body/Skeleton.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

using namespace imu;
using namespace imu::body;
using namespace imu::skeleton;

namespace
{
void putQuat(Signal& q, std::size_t k, const Eigen::Matrix3d& R)
{
  const Eigen::Quaterniond v(R);
  q.values[k * 4 + 0] = v.w();
  q.values[k * 4 + 1] = v.x();
  q.values[k * 4 + 2] = v.y();
  q.values[k * 4 + 3] = v.z();
}
void put3(Signal& s, std::size_t k, const Eigen::Vector3d& v)
{
  for (int c = 0; c < 3; ++c)
  {
    s.values[k * 3 + c] = v[c];
  }
}
Eigen::Vector3d get3(const Signal& s, std::size_t k)
{
  return { s.at(k, 0), s.at(k, 1), s.at(k, 2) };
}

/// The trial's signals and true orientations with every sensor re-worn: turned about
/// the segment's long axis by a random angle, then tilted by up to `tiltDeg` about a
/// random horizontal axis of the segment (sensor axes M: R' = R M, w' = M^T w,
/// f' = M^T f, m' = M^T m; the accelerometer's lever-arm change is ignored). With
/// `ownHeading` each sensor's orientation is also given in its own earth frame, turned
/// about the vertical by a random angle (orientations without a shared heading, as a
/// 6D filter gives).
SignalTable rewear(const sim::Result& r, unsigned seed, double tiltDeg, bool ownHeading,
  std::vector<double>* turnsDeg = nullptr,
  std::map<std::string, Eigen::Matrix3d>* wornOut = nullptr)
{
  SignalTable in = r.imu;
  for (const auto& s : r.orientation.signals)
  {
    in.signals.push_back(s);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& s : r.orientation.signals)
  {
    Segment seg;
    if (!parseSegment(s.point, seg))
    {
      ADD_FAILURE() << "unknown point " << s.point;
      continue;
    }
    const Eigen::Matrix3d A = sensorMounting(seg);
    const double turn = 2.0 * M_PI * u(rng);
    const double tiltAxis = 2.0 * M_PI * u(rng), tilt = tiltDeg * kDeg * u(rng);
    const Eigen::Vector3d axis(std::cos(tiltAxis), 0.0, std::sin(tiltAxis));
    // Worn axes in segment coordinates: A' = T rotY(turn) A.
    const Eigen::Matrix3d worn = Eigen::AngleAxisd(tilt, axis).toRotationMatrix() * rotY(turn) * A;
    const Eigen::Matrix3d M = A.transpose() * worn; // R_seg = R A^T = R' worn^T: R' = R M
    const Eigen::Matrix3d H = rotZ(ownHeading ? 2.0 * M_PI * u(rng) : 0.0);
    if (turnsDeg)
    {
      turnsDeg->push_back(turn / kDeg);
    }
    if (wornOut)
    {
      (*wornOut)[s.point] = worn;
    }
    Signal* q = in.find(s.point + "_ORNT");
    Signal* g = in.find(s.point + "_GYRO");
    Signal* f = in.find(s.point + "_ACCEL");
    Signal* m = in.find(s.point + "_MAGN");
    for (std::size_t k = 0; k < in.rows(); ++k)
    {
      const Eigen::Quaterniond qk(q->at(k, 0), q->at(k, 1), q->at(k, 2), q->at(k, 3));
      putQuat(*q, k, H * qk.toRotationMatrix() * M);
      put3(*g, k, M.transpose() * get3(*g, k));
      put3(*f, k, M.transpose() * get3(*f, k));
      if (m)
      {
        put3(*m, k, M.transpose() * get3(*m, k));
      }
    }
  }
  return in;
}

struct JointError
{
  std::string name;
  double rmse = 0.0; ///< deg, worst component
  double r = 1.0;    ///< Pearson r of the main (largest-range) component
};

/// Per joint: worst-component RMSE and the main component's correlation.
std::vector<JointError> compare(const Skeleton& sk, const sim::Result& r)
{
  std::vector<JointError> out;
  const SignalTable a = sk.jointAngles();
  for (const auto& j : jointDefinitions(false))
  {
    const Signal* got = a.find(j.name + "_JNTANG");
    const Signal* truth = r.jointAngles.find(j.name + "_JNTANG");
    if (!got || !truth)
    {
      continue;
    }
    JointError e;
    e.name = j.name;
    double bestRange = -1.0;
    for (int c = 0; c < 3; ++c)
    {
      double s = 0.0, lo = 1e9, hi = -1e9;
      double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
      std::size_t n = 0;
      for (std::size_t k = 0; k < a.rows(); ++k)
      {
        const double x = got->at(k, c), y = truth->at(k, c);
        if (!std::isfinite(x) || !std::isfinite(y))
        {
          continue;
        }
        // Shoulder plane of elevation is undefined at zero elevation (ISB): skip it there.
        if (j.name.rfind("shoulder", 0) == 0 && c != 1 && std::abs(truth->at(k, 1)) < 20.0)
        {
          continue;
        }
        const double d = std::remainder(x - y, 360.0);
        s += d * d;
        lo = std::min(lo, y);
        hi = std::max(hi, y);
        sx += x;
        sy += y;
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
        ++n;
      }
      if (n == 0)
      {
        continue;
      }
      if (std::getenv("IMU_TEST_VERBOSE"))
      {
        std::printf("    %s[%d] %.2f\n", j.name.c_str(), c, std::sqrt(s / static_cast<double>(n)));
      }
      e.rmse = std::max(e.rmse, std::sqrt(s / static_cast<double>(n)));
      if (hi - lo > bestRange)
      {
        bestRange = hi - lo;
        const double nn = static_cast<double>(n);
        const double cxy = sxy - sx * sy / nn, cxx = sxx - sx * sx / nn, cyy = syy - sy * sy / nn;
        e.r = hi - lo > 10.0 && cxx > 0 && cyy > 0 ? cxy / std::sqrt(cxx * cyy) : 1.0;
      }
    }
    out.push_back(e);
  }
  return out;
}

Options functionalOptions(const sim::Result& r, const sim::Options& so)
{
  Options o;
  std::vector<std::string> pts;
  for (const auto& s : r.orientation.signals)
  {
    pts.push_back(s.point);
  }
  o.mapping = defaultMapping(pts, false);
  o.lengths = sim::resolveLengths(so.body);
  o.mounting = Mounting::Functional;
  o.referenceStart = std::numeric_limits<double>::quiet_NaN(); // detect the still pose
  o.referenceEnd = std::numeric_limits<double>::quiet_NaN();
  return o;
}
} // namespace

/// Tasks B (elbows) and C (hips and knees), sensors anywhere around their segments and
/// tilted up to 30 deg. With one earth frame every joint within 2 deg RMSE (measured at
/// most 1.50 deg) and r >= 0.995 where it moves. With each sensor's own heading a segment
/// these tasks do not move enough to calibrate stays open: then every joint that is off by
/// more than 2 deg has one of its sensors named in a warning (nothing wrong goes unsaid).
TEST(FunctionalCalibration, AnyPlacementTasksBAndC)
{
  for (sim::Task task : { sim::Task::ElbowFlexion, sim::Task::HipFlexion })
  {
    for (unsigned seed = 1; seed <= 3; ++seed)
    {
      sim::Options so;
      so.errors.accelBiasStd = 0.0; // calibrated, as the true orientations fed assume
      so.task = task;
      so.repetitions = 4;
      so.seed = seed;
      const sim::Result r = sim::simulate(so);
      for (bool own : { false, true })
      {
        std::map<std::string, Eigen::Matrix3d> worn;
        const SignalTable in = rewear(r, 100 + seed, 30.0, own, nullptr, &worn);
        const Skeleton sk(functionalOptions(r, so), in);
        if (std::getenv("IMU_TEST_VERBOSE"))
        {
          for (const auto& c : sk.calibration())
          {
            std::printf("  mounting error %s: %.2f deg\n", c.point.c_str(),
              Eigen::AngleAxisd(c.sensorToSegment * worn[c.point].transpose()).angle() / kDeg);
          }
          for (const auto& h : sk.hinges())
          {
            const JointDefinition& jd = jointDefinition(h.joint);
            const Eigen::Vector3d t1 = worn[sk.options().mapping[jd.parent]].transpose().col(2);
            const Eigen::Vector3d t2 = worn[sk.options().mapping[jd.child]].transpose().col(2);
            std::printf(
              "  hinge %s applied %d: parent axis %.2f deg, child axis %.2f deg from the truth\n",
              h.joint.c_str(), h.applied ? 1 : 0,
              std::acos(std::min(1.0, h.parentAxis.dot(t1))) / kDeg,
              std::acos(std::min(1.0, h.childAxis.dot(t2))) / kDeg);
          }
        }
        std::string warnings;
        for (const auto& w : sk.warnings())
        {
          warnings += w + "\n";
        }
        double worst = 0.0;
        std::string worstJoint;
        for (const auto& e : compare(sk, r))
        {
          if (e.rmse > worst)
          {
            worst = e.rmse;
            worstJoint = e.name;
          }
          const JointDefinition& jd = jointDefinition(e.name);
          const std::string& p1 = sk.options().mapping[jd.parent];
          const std::string& p2 = sk.options().mapping[jd.child];
          if (!own)
          {
            EXPECT_LT(e.rmse, 2.0) << sim::taskName(task) << " seed " << seed << " " << e.name;
            EXPECT_GE(e.r, 0.995) << sim::taskName(task) << " seed " << seed << " " << e.name;
          }
          else if (e.rmse > 2.0)
          {
            EXPECT_TRUE(warnings.find("'" + p1 + "'") != std::string::npos ||
              warnings.find("'" + p2 + "'") != std::string::npos)
              << sim::taskName(task) << " seed " << seed << ": " << e.name << " is off by "
              << e.rmse << " deg but neither '" << p1 << "' nor '" << p2
              << "' is named in a warning:\n"
              << warnings;
          }
        }
        std::printf("%s seed %u %s: worst joint %s %.2f deg\n", sim::taskName(task).c_str(), seed,
          own ? "own heading" : "shared frame", worstJoint.c_str(), worst);
        if (std::getenv("IMU_TEST_VERBOSE"))
        {
          std::printf("%s", warnings.c_str());
          for (const auto& w : sk.notes())
          {
            std::printf("  note: %s\n", w.c_str());
          }
        }
      }
    }
  }
}

namespace
{
/// The true sensor orientations of a trial with every orientation in its own earth
/// frame (turned about the vertical by a random angle), as a 6D filter gives them.
SignalTable withOwnHeadings(const sim::Result& r, unsigned seed)
{
  SignalTable in = r.imu;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 2.0 * M_PI);
  for (const auto& s : r.orientation.signals)
  {
    Signal& q = in.signals.emplace_back(s);
    const Eigen::Matrix3d H = rotZ(u(rng));
    for (std::size_t k = 0; k < in.rows(); ++k)
    {
      const Eigen::Quaterniond qk(q.at(k, 0), q.at(k, 1), q.at(k, 2), q.at(k, 3));
      putQuat(q, k, H * qk.toRotationMatrix());
    }
  }
  return in;
}
} // namespace

/// The walking task with the virtual subject's own random placements (anywhere around
/// each segment, tilted up to 30 deg) and soft-tissue wobble, 10 seeds: with one earth frame
/// every joint within 1.5 deg RMSE (measured at most 0.66), r >= 0.995; with each sensor's
/// own heading within 2 deg (measured at most 1.68: the pelvis' and upper arms' turns are
/// the least observable), r >= 0.995.
TEST(FunctionalCalibration, WalkingRandomPlacementTenSeeds)
{
  for (unsigned seed = 1; seed <= 10; ++seed)
  {
    sim::Options so;
    so.errors.accelBiasStd = 0.0; // calibrated, as the true orientations fed assume
    so.task = sim::Task::Walking;
    so.repetitions = 12;
    so.seed = seed;
    so.placement = sim::Placement::Random;
    so.placementTiltDeg = 30.0;
    so.softTissueDeg = 2.0;
    const sim::Result r = sim::simulate(so);
    for (bool own : { false, true })
    {
      SignalTable in = r.imu;
      if (own)
      {
        in = withOwnHeadings(r, 200 + seed);
      }
      else
      {
        for (const auto& s : r.orientation.signals)
        {
          in.signals.push_back(s);
        }
      }
      const Skeleton sk(functionalOptions(r, so), in);
      double worst = 0.0, worstR = 1.0;
      std::string worstJoint;
      for (const auto& e : compare(sk, r))
      {
        if (e.rmse > worst)
        {
          worst = e.rmse;
          worstJoint = e.name;
        }
        worstR = std::min(worstR, e.r);
        EXPECT_LT(e.rmse, own ? 2.0 : 1.5)
          << "seed " << seed << (own ? " own heading " : " shared ") << e.name;
        EXPECT_GE(e.r, 0.995) << "seed " << seed << (own ? " own heading " : " shared ") << e.name;
      }
      std::printf("walking seed %u %s: worst joint %s %.2f deg, lowest r %.4f\n", seed,
        own ? "own heading" : "shared frame", worstJoint.c_str(), worst, worstR);
      if (std::getenv("IMU_TEST_VERBOSE"))
      {
        for (const auto& w : sk.warnings())
        {
          std::printf("  warning: %s\n", w.c_str());
        }
        for (const auto& w : sk.notes())
        {
          std::printf("  note: %s\n", w.c_str());
        }
      }
    }
  }
}

namespace
{
sim::Result walking(unsigned seed, sim::Placement placement)
{
  sim::Options so;
  so.errors.accelBiasStd = 0.0; // calibrated, as the true orientations fed assume
  so.task = sim::Task::Walking;
  so.repetitions = 8;
  so.seed = seed;
  so.placement = placement;
  so.placementTiltDeg = placement == sim::Placement::Thesis ? 0.0 : 20.0;
  return sim::simulate(so);
}
SignalTable withTrueOrientations(const sim::Result& r)
{
  SignalTable in = r.imu;
  for (const auto& s : r.orientation.signals)
  {
    in.signals.push_back(s);
  }
  return in;
}
std::string allWarnings(const Skeleton& sk)
{
  std::string w;
  for (const auto& x : sk.warnings())
  {
    w += x + "\n";
  }
  return w;
}
} // namespace

/// Files with orientations and accelerations but no gyroscopes (Xsens exports of matrices,
/// OpenSense's example): the hinge fits take each sensor's rate from its orientations and
/// reach the accuracy they have with gyroscopes (the shared-frame bound of the ten-seed
/// test above), on other seeds than it.
TEST(FunctionalCalibration, WithoutGyroscopesTheRateComesFromTheOrientations)
{
  for (unsigned seed : { 31u, 32u, 33u })
  {
    sim::Options so;
    so.errors.accelBiasStd = 0.0;
    so.task = sim::Task::Walking;
    so.repetitions = 8;
    so.seed = seed;
    so.placement = sim::Placement::Random;
    so.placementTiltDeg = 30.0;
    const sim::Result r = sim::simulate(so);
    SignalTable in = withTrueOrientations(r);
    in.signals.erase(std::remove_if(in.signals.begin(), in.signals.end(),
                       [](const Signal& x) { return x.type == "GYRO"; }),
      in.signals.end());
    const Skeleton sk(functionalOptions(r, so), in);
    std::string notes;
    for (const auto& n : sk.notes())
    {
      notes += n + "\n";
    }
    EXPECT_NE(notes.find("angular velocity is taken from its orientations"), std::string::npos)
      << notes;
    for (const auto& e : compare(sk, r))
    {
      EXPECT_LT(e.rmse, 1.5) << "seed " << seed << " " << e.name;
      EXPECT_GE(e.r, 0.995) << "seed " << seed << " " << e.name;
    }
  }
}

/// The still start is found: the walking task stands still for its first 2 s.
TEST(FunctionalCalibration, DetectsTheStillStart)
{
  const sim::Result r = walking(1, sim::Placement::Random);
  sim::Options so;
  so.errors.accelBiasStd = 0.0; // calibrated, as the true orientations fed assume
  const Skeleton sk(functionalOptions(r, so), withTrueOrientations(r));
  EXPECT_NEAR(sk.referenceStart(), 0.1, 0.05);
  EXPECT_GT(sk.referenceEnd(), 1.5);
  EXPECT_LE(sk.referenceEnd(), 2.2); // the walk blends in from 2 s, slower than 0.3 rad/s at first
  EXPECT_TRUE(sk.sharedEarthFrame());
}

/// A reference window in which a sensor moves is refused, naming the sensor and its rate.
TEST(FunctionalCalibration, MovingSensorInTheReferenceWindowIsRefused)
{
  const sim::Result r = walking(2, sim::Placement::Thesis);
  sim::Options so;
  so.errors.accelBiasStd = 0.0; // calibrated, as the true orientations fed assume
  Options o = functionalOptions(r, so);
  o.referenceStart = 0.5;
  o.referenceEnd = 4.0; // into the walk
  try
  {
    const Skeleton sk(o, withTrueOrientations(r));
    FAIL() << "accepted a reference window with walking in it";
  }
  catch (const SkeletonError& e)
  {
    const std::string m = e.what();
    EXPECT_NE(m.find("moved during the reference window"), std::string::npos) << m;
    EXPECT_NE(m.find("deg/s"), std::string::npos) << m;
    EXPECT_NE(m.find("sensor '"), std::string::npos) << m;
  }
}

/// Quiet standing has no joint motion: the warning names the joints whose axes stay open,
/// and (one earth frame, nominal placement) the mountings come from the pose.
TEST(FunctionalCalibration, TooLittleMotionIsAWarningNamingTheJoints)
{
  sim::Options so;
  so.errors.accelBiasStd = 0.0; // calibrated, as the true orientations fed assume
  so.task = sim::Task::QuietStanding;
  so.repetitions = 2;
  const sim::Result r = sim::simulate(so);
  const Skeleton sk(functionalOptions(r, so), withTrueOrientations(r));
  const std::string w = allWarnings(sk);
  for (const char* joint : { "knee_left", "knee_right", "elbow_left", "hip_right" })
  {
    EXPECT_NE(w.find(joint), std::string::npos) << joint << " not named in:\n" << w;
  }
  EXPECT_NE(w.find("pose-only estimate"), std::string::npos) << w;
  for (const auto& e : compare(sk, r))
  {
    EXPECT_LT(e.rmse, 1.0) << e.name;
  }
}

/// No still pose at all: the default falls back to the thesis's mounting and says so.
TEST(FunctionalCalibration, NoStillPoseFallsBackToTheThesisMountingWithAWarning)
{
  const sim::Result r = walking(3, sim::Placement::Thesis);
  SignalTable in = withTrueOrientations(r);
  // Keep only the walk (from 3 s to 10 s).
  SignalTable cut;
  cut.time.clear();
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < in.rows(); ++i)
  {
    if (in.time[i] >= 3.0 && in.time[i] <= 10.0)
    {
      keep.push_back(i);
      cut.time.push_back(in.time[i]);
    }
  }
  for (const auto& s : in.signals)
  {
    Signal c = s;
    const std::size_t k = s.components();
    c.values.clear();
    for (std::size_t i : keep)
    {
      for (std::size_t j = 0; j < k; ++j)
      {
        c.values.push_back(s.values[i * k + j]);
      }
    }
    cut.signals.push_back(c);
  }
  sim::Options so;
  so.errors.accelBiasStd = 0.0; // calibrated, as the true orientations fed assume
  const Skeleton sk(functionalOptions(r, so), cut);
  EXPECT_EQ(sk.options().mounting, Mounting::Thesis);
  EXPECT_NE(allWarnings(sk).find("no still pose found"), std::string::npos) << allWarnings(sk);
}

/// The thesis's mounting on sensors worn otherwise warns, naming them.
TEST(FunctionalCalibration, ThesisMountingWarnsWhereGravityContradictsIt)
{
  const sim::Result r = walking(4, sim::Placement::Front); // thighs and shanks on the front
  sim::Options so;
  so.errors.accelBiasStd = 0.0; // calibrated, as the true orientations fed assume
  Options o = functionalOptions(r, so);
  o.mounting = Mounting::Thesis;
  const Skeleton sk(o, withTrueOrientations(r));
  const std::string w = allWarnings(sk);
  EXPECT_NE(w.find("nominal mounting does not fit"), std::string::npos) << w;
  const Skeleton nominal(o, withTrueOrientations(walking(4, sim::Placement::Thesis)));
  EXPECT_EQ(allWarnings(nominal).find("nominal mounting does not fit"), std::string::npos)
    << allWarnings(nominal);
}

/// A T-pose instead of the N-pose as the reference (the virtual subject holds one for its
/// first 2 s, then lowers the arms and walks), sensors anywhere and tilted up to 30 deg.
/// With one earth frame and ReferencePose TPose every joint is within 1.5 deg, r >= 0.995,
/// the pose itself reading as 90 deg of shoulder abduction; taken as an N-pose the same
/// data puts the shoulders tens of degrees off. With each sensor's own heading the arms'
/// turn about the vertical is not determined by a T-pose (the elbow axis is along
/// gravity there): a warning names their sensors.
TEST(FunctionalCalibration, TPoseReference)
{
  for (unsigned seed = 1; seed <= 3; ++seed)
  {
    sim::Options so;
    so.errors.accelBiasStd = 0.0; // calibrated, as the true orientations fed assume
    so.task = sim::Task::Walking;
    so.repetitions = 10;
    so.seed = seed;
    so.tPose = true;
    so.placement = sim::Placement::Random;
    so.placementTiltDeg = 30.0;
    const sim::Result r = sim::simulate(so);
    const SignalTable in = withTrueOrientations(r);
    Options o = functionalOptions(r, so);
    o.referencePose = ReferencePose::TPose;
    const Skeleton sk(o, in);
    EXPECT_LT(sk.referenceEnd(), 2.05) << "the T-pose's still window";
    double worst = 0.0;
    for (const auto& e : compare(sk, r))
    {
      worst = std::max(worst, e.rmse);
      EXPECT_LT(e.rmse, 1.5) << "seed " << seed << " " << e.name;
      EXPECT_GE(e.r, 0.995) << "seed " << seed << " " << e.name;
    }
    // the pose: shoulder elevation (ISB YXY, component 1) about 90 deg
    const Signal* sh = sk.jointAngles().find("shoulder_right_JNTANG");
    ASSERT_NE(sh, nullptr);
    EXPECT_NEAR(std::abs(sh->at(static_cast<std::size_t>(1.0 * so.samplingRate), 1)), 90.0, 2.0);

    o.referencePose = ReferencePose::NPose;
    const Skeleton asN(o, in);
    double worstShoulder = 0.0;
    for (const auto& e : compare(asN, r))
    {
      if (e.name.rfind("shoulder", 0) == 0)
      {
        worstShoulder = std::max(worstShoulder, e.rmse);
      }
    }
    EXPECT_GT(worstShoulder, 20.0) << "seed " << seed;
    std::printf("T-pose seed %u: worst joint %.2f deg; read as an N-pose, shoulders %.1f deg\n",
      seed, worst, worstShoulder);

    o.referencePose = ReferencePose::TPose;
    const Skeleton own(o, withOwnHeadings(r, 300 + seed));
    const std::string w = allWarnings(own);
    EXPECT_NE(w.find("upper_arm_left"), std::string::npos) << w;
    EXPECT_NE(w.find("forearm_right"), std::string::npos) << w;
  }
}
