// SPDX-License-Identifier: BSD-3-Clause
// Joint angles from the thesis's 30 markers. 1) Exact: markers placed by the frame
// definitions around known segment rotations give those rotations' ISB angles to 1e-9.
// 2) The virtual subject's markers (its anatomical marker positions, not placed to the
// definitions) against its true angles, after removing the mean offset as the thesis did:
// what the marker set itself costs (knee centre from the tibial condyles, shoulder centre
// by regression from the acromion on the moving scapula), measured and bounded.
#include "imu/base/Error.h"
#include "imu/optical/MarkerAngles.h"
#include "optical/ExpectSegmentAngles.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <map>
#include <random>
#include <cstdio>
#include <string>

using namespace imu;
using namespace imu::optical;

namespace
{
struct Fit
{
  double rmseOffsetRemoved = 0, offset = 0, r = 0, range = 0;
};

Fit fit(const Signal& got, const Signal& truth, int c)
{
  double sd = 0, sdd = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, lo = 1e9, hi = -1e9;
  std::size_t n = 0;
  const std::size_t rows = got.values.size() / 3;
  for (std::size_t i = 0; i < rows; ++i)
  {
    const double x = got.at(i, c), y = truth.at(i, c);
    if (!std::isfinite(x) || !std::isfinite(y))
    {
      continue;
    }
    const double d = std::remainder(x - y, 360.0);
    sd += d;
    sdd += d * d;
    sx += x;
    sy += y;
    sxx += x * x;
    syy += y * y;
    sxy += x * y;
    lo = std::min(lo, y);
    hi = std::max(hi, y);
    ++n;
  }
  Fit f;
  const double m = double(n);
  f.offset = sd / m;
  f.rmseOffsetRemoved = std::sqrt(std::max(0.0, sdd / m - f.offset * f.offset));
  const double cxy = sxy - sx * sy / m, cxx = sxx - sx * sx / m, cyy = syy - sy * sy / m;
  f.r = cxy / std::sqrt(cxx * cyy);
  f.range = hi - lo;
  return f;
}
} // namespace

TEST(MarkerAngles, ThesisSetAgainstTheVirtualSubject)
{
  struct Case
  {
    sim::Task task;
    const char* joint;
    int component;
  };
  const Case cases[] = { { sim::Task::ShoulderAbduction, "shoulder_left", 1 },
    { sim::Task::ShoulderAbduction, "shoulder_right", 1 },
    { sim::Task::ElbowFlexion, "elbow_left", 0 }, { sim::Task::ElbowFlexion, "elbow_right", 0 },
    { sim::Task::HipFlexion, "knee_left", 0 }, { sim::Task::HipFlexion, "knee_right", 0 },
    { sim::Task::HipFlexion, "hip_left", 0 }, { sim::Task::HipFlexion, "hip_right", 0 } };
  for (const Case& k : cases)
  {
    sim::Options o;
    o.task = k.task;
    o.repetitions = 4;
    o.seed = 3;
    o.samplingRate = 100.0; // the truth at the markers' rate and times
    const sim::Result r = sim::simulate(o);
    ASSERT_EQ(r.markers.rows(), r.jointAngles.rows());
    const MarkerAnglesResult m = markerJointAngles(r.markers, MarkerAnglesOptions());
    const Signal* got = m.angles.find(std::string(k.joint) + "_JNTANG");
    const Signal* truth = r.jointAngles.find(std::string(k.joint) + "_JNTANG");
    ASSERT_NE(got, nullptr);
    ASSERT_NE(truth, nullptr);
    const Fit f = fit(*got, *truth, k.component);
    std::printf(
      "%-15s [%d] task %d: range %.1f deg, offset %.2f deg, RMSE offset removed %.3f deg, r %.5f\n",
      k.joint, k.component, int(k.task), f.range, f.offset, f.rmseOffsetRemoved, f.r);
    // measured: elbows 0.41 deg, knees and hips 1.9 deg (r 0.99998: a scale error, the
    // condyles ride on the shank), shoulders 5.2 deg (r 0.996: the acromion moves with the
    // scapula during abduction)
    EXPECT_GT(f.range, 40.0) << k.joint;
    EXPECT_LT(f.rmseOffsetRemoved, k.component == 1 ? 6.0 : 2.5) << k.joint;
    EXPECT_GT(f.r, 0.995) << k.joint;
  }
}

TEST(MarkerAngles, MarkersPlacedByTheDefinitionsGiveTheRotationsExactly)
{
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  auto randomRotation = [&]()
  {
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    return Eigen::Matrix3d(q.normalized().toRotationMatrix());
  };
  const double L = 0.4;
  SignalTable t;
  const std::size_t rows = 20;
  for (std::size_t i = 0; i < rows; ++i)
  {
    t.time.push_back(0.01 * double(i));
  }
  std::map<std::string, Signal*> m;
  for (const auto& name : requiredMarkers(MarkerSet::Thesis30))
  {
    m[name] = &t.addSignal(name, "POS", "m", { "x", "y", "z" });
  }
  auto put = [&](const std::string& name, std::size_t i, const Eigen::Vector3d& p)
  {
    for (int c = 0; c < 3; ++c)
    {
      m.at(name)->at(i, c) = p[c];
    }
  };
  std::vector<std::array<Eigen::Matrix3d, body::SegmentCount>> truth(rows);
  for (std::size_t i = 0; i < rows; ++i)
  {
    auto& R = truth[i];
    for (auto& x : R)
    {
      x = randomRotation();
    }
    const Eigen::Vector3d O(0.1 * g(rng), 0.1 * g(rng), 1.0);
    const Eigen::Matrix3d& Rp = R[body::Pelvis];
    put("asis_left", i, O + Rp * Eigen::Vector3d(0.05, 0.1, -0.12));
    put("asis_right", i, O + Rp * Eigen::Vector3d(0.05, 0.1, 0.12));
    put("psis_left", i, O + Rp * Eigen::Vector3d(-0.1, 0.1, -0.045));
    put("psis_right", i, O + Rp * Eigen::Vector3d(-0.1, 0.1, 0.045));
    const double pw = 0.24, pd = 0.15;
    const Eigen::Vector3d midA = O + Rp * Eigen::Vector3d(0.05, 0.1, 0.0);
    const Eigen::Matrix3d& Rt = R[body::Thorax];
    const Eigen::Vector3d T = O + Eigen::Vector3d(0, 0, 0.5);
    put("t10", i, T + Rt * Eigen::Vector3d(-0.1, 0.1, 0));
    put("c7", i, T + Rt * Eigen::Vector3d(-0.1, 0.4, 0));
    const double aw = 0.36;
    for (int k = 0; k < 2; ++k)
    {
      const std::string s = k == 0 ? "_left" : "_right";
      const double sign = k == 0 ? -1.0 : 1.0;
      const auto thigh = k == 0 ? body::ThighLeft : body::ThighRight;
      const auto shank = k == 0 ? body::ShankLeft : body::ShankRight;
      const auto foot = k == 0 ? body::FootLeft : body::FootRight;
      const auto arm = k == 0 ? body::UpperArmLeft : body::UpperArmRight;
      const auto fore = k == 0 ? body::ForearmLeft : body::ForearmRight;
      // the foot turns from the shank about Z only (its Z comes from the malleoli)
      R[foot] =
        R[shank] * Eigen::AngleAxisd(0.3 * g(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Vector3d hip = midA +
        Rp * Eigen::Vector3d(-0.24 * pd - 0.0099, -0.30 * pw - 0.0109, sign * (0.33 * pw + 0.0073));
      // the definition: the trochanter lies in the thigh's frontal plane (Y, Z)
      put("trochanter" + s, i, hip + R[thigh] * Eigen::Vector3d(0.0, 0.02, sign * 0.08));
      const Eigen::Vector3d knee = hip - L * R[thigh].col(1);
      put("condyle_lateral" + s, i, knee + R[shank] * Eigen::Vector3d(0, 0, sign * 0.045));
      put("condyle_medial" + s, i, knee - R[shank] * Eigen::Vector3d(0, 0, sign * 0.045));
      const Eigen::Vector3d ankle = knee - L * R[shank].col(1);
      put("malleolus_lateral" + s, i, ankle + R[shank] * Eigen::Vector3d(0, 0, sign * 0.035));
      put("malleolus_medial" + s, i, ankle - R[shank] * Eigen::Vector3d(0, 0, sign * 0.035));
      const Eigen::Vector3d heel = ankle + R[foot] * Eigen::Vector3d(-0.05, -0.06, 0);
      put("heel" + s, i, heel);
      put("toe" + s, i, heel + R[foot] * Eigen::Vector3d(0.22, 0, 0));
      const Eigen::Vector3d acr = T + Rt * Eigen::Vector3d(-0.05, 0.38, sign * 0.5 * aw);
      put("acromion" + s, i, acr);
      const Eigen::Vector3d gh = acr - 0.17 * aw * Rt.col(1);
      const Eigen::Vector3d elbow = gh - 0.3 * R[arm].col(1);
      put("epicondyle_lateral" + s, i, elbow + R[arm] * Eigen::Vector3d(0, 0, sign * 0.035));
      put("epicondyle_medial" + s, i, elbow - R[arm] * Eigen::Vector3d(0, 0, sign * 0.035));
      const Eigen::Vector3d wrist = elbow - 0.25 * R[fore].col(1);
      put("styloid_radial" + s, i, wrist + R[fore] * Eigen::Vector3d(0, 0, sign * 0.03));
      put("styloid_ulnar" + s, i, wrist - R[fore] * Eigen::Vector3d(0, 0, sign * 0.03));
    }
  }
  const MarkerAnglesResult res = markerJointAngles(t, MarkerAnglesOptions());
  const std::size_t compared = imu_test::expectSegmentAngles(res, truth);
  EXPECT_EQ(compared, 11u * rows * 3u);
}

TEST(MarkerAngles, AMissingMarkerIsNamed)
{
  sim::Options o;
  o.task = sim::Task::ElbowFlexion;
  o.repetitions = 1;
  sim::Result r = sim::simulate(o);
  SignalTable t = r.markers;
  for (auto it = t.signals.begin(); it != t.signals.end(); ++it)
  {
    if (it->point == "psis_left")
    {
      t.signals.erase(it);
      break;
    }
  }
  MarkerAnglesOptions mo;
  mo.mapping["c7"] = "C7";
  try
  {
    markerJointAngles(t, mo);
    FAIL();
  }
  catch (const Error& e)
  {
    const std::string w = e.what();
    EXPECT_NE(w.find("psis_left"), std::string::npos) << w;
    EXPECT_NE(w.find("C7 (for c7)"), std::string::npos) << w;
  }
}
