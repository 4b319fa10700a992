// SPDX-License-Identifier: BSD-3-Clause
// The optical stick figure in the IMU frame. 1) A known lab: the virtual subject's joint
// centres moved into a lab frame with y up, turned by a known heading, shifted and on a clock
// running a known offset behind (lag -offset); the overlay must find the vertical, the heading and
// the shift and put every landmark back (1e-9 m). 2) The subject's optical markers through the
// thesis's marker set against its IMU-side joint centres (same earth frame): heading 0 within
// a degree, the landmarks within the marker set's own definitions. 3) Faults said.
#include "imu/base/Error.h"
#include "imu/optical/MarkerAngles.h"
#include "imu/optical/Overlay.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <string>

using namespace imu;
using namespace imu::optical;

namespace
{
sim::Result subject()
{
  sim::Options o;
  o.task = sim::Task::HipFlexion;
  o.repetitions = 2;
  o.seed = 4;
  return sim::simulate(o);
}

/// `t` moved into a lab: p_lab = L (p - shift), times - offset.
SignalTable intoLab(
  const SignalTable& t, const Eigen::Matrix3d& L, const Eigen::Vector3d& shift, double offset)
{
  SignalTable out = t;
  for (double& x : out.time)
  {
    x -= offset;
  }
  for (Signal& s : out.signals)
  {
    for (std::size_t i = 0; i < t.rows(); ++i)
    {
      const Eigen::Vector3d p(s.at(i, 0), s.at(i, 1), s.at(i, 2));
      const Eigen::Vector3d q = L * (p - shift);
      for (int c = 0; c < 3; ++c)
      {
        s.at(i, c) = q[c];
      }
    }
  }
  return out;
}
} // namespace

TEST(Overlay, AKnownLabIsUndone)
{
  const sim::Result r = subject();
  const SignalTable& imuCentres = r.jointCentres;
  // the lab: y up (z_earth -> y_lab), turned 37 deg about the vertical, origin 2 m away
  const double heading = 37.0;
  const Eigen::Matrix3d yUp =
    Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d L =
    yUp * Eigen::AngleAxisd(-heading * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d shift(2.0, -1.5, 0.1);
  const double offset = 0.75;
  const SignalTable lab = intoLab(imuCentres, L, shift, offset);
  for (OverlayAnchor anchor : { OverlayAnchor::Constant, OverlayAnchor::PelvisPerFrame })
  {
    OverlayOptions o;
    o.lagSeconds = -offset;
    o.anchor = anchor;
    const OverlayResult res = overlayOnImu(lab, imuCentres, o);
    EXPECT_EQ(res.verticalUsed, "+Y");
    EXPECT_NEAR(res.headingDeg, heading, 1e-9);
    if (anchor == OverlayAnchor::Constant)
    {
      EXPECT_LT((res.shift - shift).norm(), 1e-9) << res.shift.transpose();
    }
    EXPECT_LT(res.rmsDistance, 1e-9);
    EXPECT_GT(res.pairs, imuCentres.rows());
    // every landmark back where the IMU has it, on the IMU clock
    ASSERT_EQ(res.centres.rows(), imuCentres.rows());
    double worst = 0.0;
    for (const Signal& s : imuCentres.signals)
    {
      const Signal* g = res.centres.find(s.name());
      ASSERT_NE(g, nullptr) << s.name();
      for (std::size_t i = 0; i < imuCentres.rows(); ++i)
      {
        EXPECT_NEAR(res.centres.time[i], imuCentres.time[i], 1e-12);
        for (int c = 0; c < 3; ++c)
        {
          worst = std::max(worst, std::abs(g->at(i, c) - s.at(i, c)));
        }
      }
    }
    EXPECT_LT(worst, 1e-9);
  }
  // a lab with z up (the usual): the vertical found as +Z, no turn needed
  const SignalTable zLab = intoLab(imuCentres, Eigen::Matrix3d::Identity(), shift, 0.0);
  const OverlayResult z = overlayOnImu(zLab, imuCentres);
  EXPECT_EQ(z.verticalUsed, "+Z");
  EXPECT_NEAR(z.headingDeg, 0.0, 1e-9);
}

TEST(Overlay, TheSubjectsMarkersOverlayItsSkeleton)
{
  const sim::Result r = subject();
  const MarkerAnglesResult m = markerJointAngles(r.markers, MarkerAnglesOptions());
  OverlayOptions o;
  o.anchor = OverlayAnchor::PelvisPerFrame;
  const OverlayResult res = overlayOnImu(m.centres, r.jointCentres, o);
  std::printf("markers vs skeleton: heading %.3f deg, RMS %.1f mm over %zu samples\n",
    res.headingDeg, 1000.0 * res.rmsDistance, res.pairs);
  EXPECT_EQ(res.verticalUsed, "+Z");
  EXPECT_LT(std::abs(res.headingDeg), 1.0);
  // the marker set's centres are anatomical definitions (Harrington hip, condyle
  // midpoints), the model's are its joints: centimetres apart, not decimetres
  EXPECT_LT(res.rmsDistance, 0.05);
}

TEST(Overlay, FaultsAreSaid)
{
  const sim::Result r = subject();
  SignalTable other;
  other.time = { 0.0, 1.0 };
  other.addSignal("marker", "POS", "m", { "x", "y", "z" }, 0.0);
  EXPECT_THROW(
    {
      try
      {
        overlayOnImu(other, r.jointCentres);
      }
      catch (const Error& e)
      {
        EXPECT_NE(std::string(e.what()).find("share no landmark"), std::string::npos);
        throw;
      }
    },
    Error);
  OverlayOptions late;
  late.lagSeconds = 1000.0;
  try
  {
    overlayOnImu(r.jointCentres, r.jointCentres, late);
    FAIL() << "no overlap accepted";
  }
  catch (const Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("cannot be overlaid"), std::string::npos) << e.what();
  }
}
