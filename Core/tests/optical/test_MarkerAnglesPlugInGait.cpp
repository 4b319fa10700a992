// SPDX-License-Identifier: BSD-3-Clause
// Plug-in-Gait marker sets. 1) Exact: markers placed around known segment rotations the way
// Plug-in-Gait defines them (knee marker on the knee axis at width / 2 + marker radius from
// the joint centre, thigh wand in the thigh's frontal plane, elbow a hinge, hip centre by
// Davis et al.'s regression written out here from the paper) give those rotations' ISB
// angles and the joint centres. 2) Against Vicon's own Plug-in-Gait: C3D.ORG's Vicon
// Workstation file (Data/c3d-samples/sample09) holds Vicon's joint centres and hip and knee
// angles beside the markers; the subject's measurements are not in the file (typical values
// and the leg length from the markers are used), so flexion is compared by correlation and
// RMSE, the centres by distance.
#include "imu/base/Error.h"
#include "imu/body/BodyModel.h"
#include "imu/io/C3D.h"
#include "imu/optical/MarkerAngles.h"
#include "optical/ExpectSegmentAngles.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>

using namespace imu;
using namespace imu::optical;

namespace
{
Eigen::Matrix3d smallRotation(std::mt19937& rng, double scale)
{
  std::normal_distribution<double> g(0.0, scale);
  return Eigen::Matrix3d(Eigen::AngleAxisd(g(rng), Eigen::Vector3d::UnitX()) *
    Eigen::AngleAxisd(g(rng), Eigen::Vector3d::UnitY()) *
    Eigen::AngleAxisd(g(rng), Eigen::Vector3d::UnitZ()));
}
} // namespace

TEST(MarkerAnglesPlugInGait, DavisHipCentreIsThePublishedRegression)
{
  // Davis et al. 1991 for a 0.90 m leg, 0.25 m between the ASIS, 14 mm markers, written out:
  // C = 0.115 * 900 - 15.3 = 88.2 mm; X_dis = 0.1288 * 900 - 48.56 = 67.36 mm; r = 7 mm
  const double C = 88.2, Xd = 67.36 + 7.0;
  const double th = 28.4 * M_PI / 180.0, be = 18.0 * M_PI / 180.0;
  const Eigen::Vector3d want(C * std::cos(th) * std::sin(be) - Xd * std::cos(be),
    -C * std::cos(th) * std::cos(be) - Xd * std::sin(be), 125.0 - C * std::sin(th));
  const Eigen::Vector3d got = 1000.0 * davisHipCentre(0.90, 0.25, 0.007, 1.0);
  EXPECT_NEAR((got - want).norm(), 0.0, 1e-9) << got.transpose();
  // about 47 mm behind, 97 mm below and 83 mm lateral of mid-ASIS
  EXPECT_NEAR(got.x(), -46.75, 0.01);
  EXPECT_NEAR(got.y(), -96.77, 0.01);
  EXPECT_NEAR(got.z(), 83.0, 0.1);
  EXPECT_NEAR(davisHipCentre(0.90, 0.25, 0.007, -1.0).z(), -0.0830, 1e-4);
}

TEST(MarkerAnglesPlugInGait, MarkersPlacedByTheDefinitionsGiveTheRotationsExactly)
{
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> flexion(20.0 * M_PI / 180.0, 140.0 * M_PI / 180.0);
  const std::size_t rows = 200;
  const double leg = 0.92, kneeW = 0.102, ankleW = 0.07, elbowW = 0.065, marker = 0.014;
  const double r = 0.5 * marker;
  SignalTable t;
  for (std::size_t i = 0; i < rows; ++i)
  {
    t.time.push_back(0.01 * double(i));
  }
  std::map<std::string, Signal*> m;
  for (const auto& name : requiredMarkers(MarkerSet::PlugInGaitFull))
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
  std::vector<std::map<std::string, Eigen::Vector3d>> centres(rows);
  for (std::size_t i = 0; i < rows; ++i)
  {
    auto& R = truth[i];
    auto& C = centres[i];
    const Eigen::Matrix3d B = smallRotation(rng, 1.5); // the whole body, anywhere
    R[body::Pelvis] = B * smallRotation(rng, 0.2);
    R[body::Thorax] = B * smallRotation(rng, 0.3);
    const Eigen::Vector3d O(0.3 * g(rng), 0.3 * g(rng), 1.0);
    const Eigen::Matrix3d& Rp = R[body::Pelvis];
    const double aw = 0.25; // inter-ASIS
    put("LASI", i, O - Rp * Eigen::Vector3d(0, 0, 0.5 * aw));
    put("RASI", i, O + Rp * Eigen::Vector3d(0, 0, 0.5 * aw));
    put("LPSI", i, O + Rp * Eigen::Vector3d(-0.16, 0.0, -0.045));
    put("RPSI", i, O + Rp * Eigen::Vector3d(-0.16, 0.0, 0.045));
    const Eigen::Matrix3d& Rt = R[body::Thorax];
    const Eigen::Vector3d T = O + B * Eigen::Vector3d(0, 0.45, 0);
    // the definition: mid(CLAV, C7) above mid(STRN, T10) along Y, mid(CLAV, STRN) in front of
    // mid(C7, T10) along X
    put("T10", i, T + Rt * Eigen::Vector3d(-0.12, 0.0, 0));
    put("STRN", i, T + Rt * Eigen::Vector3d(0.08, 0.0, 0));
    put("C7", i, T + Rt * Eigen::Vector3d(-0.08, 0.3, 0));
    put("CLAV", i, T + Rt * Eigen::Vector3d(0.04, 0.3, 0));
    const double sw = 0.36;
    for (int k = 0; k < 2; ++k)
    {
      const std::string S = k == 0 ? "L" : "R";
      const std::string s = k == 0 ? "_left" : "_right";
      const double sign = k == 0 ? -1.0 : 1.0;
      const auto thigh = k == 0 ? body::ThighLeft : body::ThighRight;
      const auto shank = k == 0 ? body::ShankLeft : body::ShankRight;
      const auto foot = k == 0 ? body::FootLeft : body::FootRight;
      const auto arm = k == 0 ? body::UpperArmLeft : body::UpperArmRight;
      const auto fore = k == 0 ? body::ForearmLeft : body::ForearmRight;
      R[thigh] = Rp * smallRotation(rng, 0.5);
      R[shank] = R[thigh] * smallRotation(rng, 0.5);
      // the foot's Z is the shank's (the set has no medial markers): it turns about Z only
      R[foot] = R[shank] * Eigen::AngleAxisd(0.3 * g(rng), Eigen::Vector3d::UnitZ());
      // the upper arm near the thorax (medial is the thorax's); the elbow a hinge about Z,
      // then pronation about the forearm
      R[arm] = Rt * smallRotation(rng, 0.6);
      // flexion 20-140 deg: a bent elbow (the straight arm falls back on the thorax)
      R[fore] = R[arm] * Eigen::AngleAxisd(flexion(rng), Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(0.5 * g(rng), Eigen::Vector3d::UnitY());
      const Eigen::Vector3d hip = O + Rp * davisHipCentre(leg, aw, r, sign);
      const Eigen::Vector3d knee = hip - 0.42 * R[thigh].col(1);
      const Eigen::Vector3d lat = sign * R[thigh].col(2);
      put(S + "KNE", i, knee + (0.5 * kneeW + r) * lat);
      put(S + "THI", i, knee + 0.2 * R[thigh].col(1) + 0.09 * lat);
      const Eigen::Vector3d ankle = knee - 0.40 * R[shank].col(1);
      const Eigen::Vector3d latS = sign * R[shank].col(2);
      put(S + "ANK", i, ankle + (0.5 * ankleW + r) * latS);
      put(S + "TIB", i, ankle + 0.2 * R[shank].col(1) + 0.07 * latS);
      const Eigen::Vector3d heel = ankle + R[foot] * Eigen::Vector3d(-0.05, -0.06, 0);
      put(S + "HEE", i, heel);
      put(S + "TOE", i, heel + R[foot] * Eigen::Vector3d(0.2, 0.0, 0));
      const Eigen::Vector3d sho = T + Rt * Eigen::Vector3d(0.0, 0.32, sign * 0.5 * sw);
      put(S + "SHO", i, sho);
      const Eigen::Vector3d gh = sho - 0.17 * sw * Rt.col(1);
      const Eigen::Vector3d elbow = gh - 0.30 * R[arm].col(1);
      put(S + "ELB", i, elbow + (0.5 * elbowW + r) * sign * R[arm].col(2));
      const Eigen::Vector3d wrist = elbow - 0.25 * R[fore].col(1);
      put(S + "WRA", i, wrist + 0.03 * sign * R[fore].col(2));
      put(S + "WRB", i, wrist - 0.03 * sign * R[fore].col(2));
      C["hip" + s] = hip;
      C["knee" + s] = knee;
      C["ankle" + s] = ankle;
      C["elbow" + s] = elbow;
      C["wrist" + s] = wrist;
      C["shoulder" + s] = gh;
    }
  }
  MarkerAnglesOptions o;
  o.set = MarkerSet::PlugInGaitFull;
  o.hip = HipRegression::Davis;
  o.subject.markerDiameter = marker;
  for (int k = 0; k < 2; ++k)
  {
    o.subject.legLength[k] = leg;
    o.subject.kneeWidth[k] = kneeW;
    o.subject.ankleWidth[k] = ankleW;
    o.subject.elbowWidth[k] = elbowW;
  }
  const MarkerAnglesResult res = markerJointAngles(t, o);
  const std::size_t compared = imu_test::expectSegmentAngles(res, truth);
  EXPECT_EQ(compared, 11u * rows * 3u);
  for (std::size_t i = 0; i < rows; ++i)
  {
    for (const auto& kv : centres[i])
    {
      const Signal* s = res.centres.find(kv.first + "_POS");
      ASSERT_NE(s, nullptr) << kv.first;
      const Eigen::Vector3d got(s->at(i, 0), s->at(i, 1), s->at(i, 2));
      EXPECT_LT((got - kv.second).norm(), 1e-9) << kv.first << " row " << i;
    }
  }

  // the lower-body set on the same markers: only hips, knees, ankles
  o.set = MarkerSet::PlugInGaitLower;
  const MarkerAnglesResult lower = markerJointAngles(t, o);
  EXPECT_NE(lower.angles.find("knee_left_JNTANG"), nullptr);
  EXPECT_EQ(lower.angles.find("elbow_left_JNTANG"), nullptr);
  EXPECT_EQ(lower.angles.find("trunk_JNTANG"), nullptr);
  EXPECT_EQ(lower.centres.find("elbow_left_POS"), nullptr);
}

TEST(MarkerAnglesPlugInGait, AgreesWithVicons)
{
  const std::string file =
    std::string(IMU_SOURCE_DIR) + "/Data/c3d-samples/sourcedata/sample09/PlugInC3D.c3d";
  const c3d::File f = c3d::read(file);
  const SignalTable t = c3d::markerTable(f);
  MarkerAnglesOptions o;
  o.set = MarkerSet::PlugInGaitLower;
  o.hip = HipRegression::Davis;                           // Plug-in-Gait's
  const MarkerAnglesResult res = markerJointAngles(t, o); // SACR for the PSIS markers
  const char* side[2] = { "left", "right" };
  const char* S[2] = { "L", "R" };
  for (int k = 0; k < 2; ++k)
  {
    // joint centres: Vicon's LFEP (hip), LFEO (knee), LTIO (ankle)
    const std::pair<const char*, const char*> jc[] = { { "hip", "FEP" }, { "knee", "FEO" },
      { "ankle", "TIO" } };
    for (const auto& c : jc)
    {
      const Signal* a = res.centres.find(std::string(c.first) + "_" + side[k] + "_POS");
      const Signal* b = t.find(std::string(S[k]) + c.second + "_POS");
      ASSERT_TRUE(a && b) << c.first;
      double sum = 0.0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < t.rows(); ++i)
      {
        const double d = Eigen::Vector3d(
          a->at(i, 0) - b->at(i, 0), a->at(i, 1) - b->at(i, 1), a->at(i, 2) - b->at(i, 2))
                           .norm();
        if (std::isfinite(d))
        {
          sum += d;
          ++n;
        }
      }
      ASSERT_GT(n, 100u) << c.first;
      std::printf("%s %s centre: %.1f mm from Vicon's (%zu frames)\n", side[k], c.first,
        1000.0 * sum / double(n), n);
      // measured 5-15 mm (knee and ankle widths, leg length not in the file)
      EXPECT_LT(sum / double(n), 0.025) << side[k] << " " << c.first;
    }
    // hip and knee flexion: Vicon stores its angles as points (deg, read as mm -> x 1e-3)
    for (const char* joint : { "hip", "knee" })
    {
      const Signal* a = res.angles.find(std::string(joint) + "_" + side[k] + "_JNTANG");
      const std::string vname = std::string(S[k]) + (joint[0] == 'h' ? "HipAngles" : "KneeAngles");
      const Signal* b = t.find(vname + "_POS");
      ASSERT_TRUE(a && b) << joint;
      double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sdd = 0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < t.rows(); ++i)
      {
        const double x = a->at(i, 0), y = 1000.0 * b->at(i, 0);
        if (!std::isfinite(x) || !std::isfinite(y))
        {
          continue;
        }
        sx += x;
        sy += y;
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
        sdd += (x - y) * (x - y);
        ++n;
      }
      ASSERT_GT(n, 100u) << joint;
      const double m = double(n);
      const double r = (sxy - sx * sy / m) / std::sqrt((sxx - sx * sx / m) * (syy - sy * sy / m));
      const double rmse = std::sqrt(sdd / m);
      std::printf("%s %s flexion vs Vicon's Plug-in-Gait: RMSE %.2f deg, r %.5f (%zu frames)\n",
        side[k], joint, rmse, r, n);
      // measured: RMSE 0.6-2.7 deg (a constant offset), r >= 0.9998
      EXPECT_GT(r, 0.999) << side[k] << " " << joint;
      EXPECT_LT(rmse, 4.0) << side[k] << " " << joint;
    }
  }
}

TEST(MarkerAnglesPlugInGait, AMissingMarkerIsNamed)
{
  SignalTable t;
  t.time = { 0.0, 0.01 };
  for (const auto& name : requiredMarkers(MarkerSet::PlugInGaitLower))
  {
    if (name != "LTHI" && name != "LPSI" && name != "RPSI")
    {
      t.addSignal(name, "POS", "m", { "x", "y", "z" }, 0.0);
    }
  }
  MarkerAnglesOptions o;
  o.set = MarkerSet::PlugInGaitLower;
  o.mapping["RKNE"] = "Matt:RKNE";
  try
  {
    markerJointAngles(t, o);
    FAIL();
  }
  catch (const Error& e)
  {
    const std::string w = e.what();
    EXPECT_NE(w.find("Plug-in-Gait lower body"), std::string::npos) << w;
    EXPECT_NE(w.find("LTHI"), std::string::npos) << w;
    EXPECT_NE(w.find("LPSI (or SACR)"), std::string::npos) << w;
    EXPECT_NE(w.find("Matt:RKNE (for RKNE)"), std::string::npos) << w;
  }
}
