// SPDX-License-Identifier: BSD-3-Clause
// The IMU-optical comparison on the virtual subject's true joint angles, sampled by two
// "systems" at 60 Hz and 100 Hz with a known offset between their clocks: the sync must
// recover the offset to within one sample of the slower system; the metrics are checked
// against analytic cases (a constant offset, a known ripple).
#include "imu/base/Error.h"
#include "imu/optical/Comparison.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace imu;
using namespace imu::optical;

namespace
{
SignalTable angles(sim::Task task, double rate, unsigned seed = 4)
{
  sim::Options o;
  o.task = task;
  o.repetitions = 4;
  o.seed = seed;
  o.samplingRate = rate;
  return sim::simulate(o).jointAngles;
}

/// The optical system's clock: its time = IMU time + lag, starting `cut` s into the trial.
SignalTable shifted(const SignalTable& t, double lag, double cut)
{
  SignalTable out;
  out.samplingFrequency = t.samplingFrequency;
  std::size_t first = 0;
  while (first < t.rows() && t.time[first] < cut)
  {
    ++first;
  }
  for (std::size_t i = first; i < t.rows(); ++i)
  {
    out.time.push_back(t.time[i] + lag);
  }
  for (const Signal& s : t.signals)
  {
    Signal c = s;
    c.values.assign(
      s.values.begin() + static_cast<long>(first * s.componentNames.size()), s.values.end());
    out.signals.push_back(c);
  }
  return out;
}

const ComponentComparison* row(const ComparisonResult& r, const std::string& joint, int c)
{
  for (const auto& x : r.rows)
  {
    if (x.joint == joint && x.component == c)
    {
      return &x;
    }
  }
  return nullptr;
}
} // namespace

TEST(Comparison, ClapsAndCorrelationRecoverAKnownOffset)
{
  for (sim::Task task :
    { sim::Task::ShoulderAbduction, sim::Task::ElbowFlexion, sim::Task::HipFlexion })
  {
    const SignalTable imu = angles(task, 60.0);
    const double lag = 7.3; // the optics started 7.3 s later
    const SignalTable opt = shifted(angles(task, 100.0), lag, 0.5); // and cut 0.5 s
    ComparisonOptions o;
    const ComparisonResult claps = compare(imu, opt, o);
    EXPECT_NEAR(claps.lagSeconds, lag, 1.0 / 60.0) << claps.syncNote;
    o.sync = Sync::CrossCorrelation;
    o.syncJoint = task == sim::Task::HipFlexion ? "knee_right" : "elbow_right";
    o.maxLagSeconds = 10.0;
    const ComparisonResult xc = compare(imu, opt, o);
    EXPECT_NEAR(xc.lagSeconds, lag, 1.0 / 60.0) << xc.syncNote;
    std::printf("task %d: claps lag %.4f s, correlation %.4f s (truth %.4f)\n", int(task),
      claps.lagSeconds, xc.lagSeconds, lag);
    // with the clocks aligned the two samplings of one motion agree
    const ComponentComparison* e = row(claps, o.syncJoint, 0);
    ASSERT_NE(e, nullptr);
    EXPECT_GT(e->r, 0.999);
    EXPECT_LT(e->rmse, 1.0);
    EXPECT_NEAR(claps.rate, 60.0, 1e-9) << "the slower system's rate";
  }
}

TEST(Comparison, AnOccludedClapIsLeftOut)
{
  // The optical arm angles missing over part of the last clap (markers occluded, the
  // rest of the trial seen): that clap's spikes do not correlate, the first clap decides.
  const SignalTable imu = angles(sim::Task::ElbowFlexion, 60.0);
  const double lag = 3.1;
  SignalTable opt = shifted(angles(sim::Task::ElbowFlexion, 100.0), lag, 0.0);
  const std::vector<double> claps = clapTimes(opt);
  ASSERT_GE(claps.size(), 2u);
  for (Signal& s : opt.signals)
  {
    if (s.point.rfind("elbow", 0) == 0 || s.point.rfind("shoulder", 0) == 0)
    {
      for (std::size_t i = 0; i < opt.rows(); ++i)
      {
        if (opt.time[i] > claps.back() - 0.05 && opt.time[i] < claps.back() + 0.5)
        {
          for (int c = 0; c < s.components(); ++c)
          {
            s.at(i, c) = std::nan("");
          }
        }
      }
    }
  }
  const ComparisonResult r = compare(imu, opt, ComparisonOptions());
  EXPECT_NEAR(r.lagSeconds, lag, 1.0 / 60.0) << r.syncNote;
  std::printf(
    "occluded last clap: lag %.4f s (truth %.4f); %s\n", r.lagSeconds, lag, r.syncNote.c_str());
}

TEST(Comparison, MetricsOfAConstantOffsetAndARipple)
{
  const SignalTable imu = angles(sim::Task::HipFlexion, 100.0);
  SignalTable opt = imu;
  for (Signal& s : opt.signals)
  {
    if (s.point == "knee_left")
    {
      for (std::size_t i = 0; i < opt.rows(); ++i)
      {
        s.at(i, 0) -= 3.0; // the IMU reads 3 deg more
      }
    }
  }
  ComparisonOptions o;
  o.sync = Sync::HardwareTrigger;
  const ComparisonResult r = compare(imu, opt, o);
  const ComponentComparison* k = row(r, "knee_left", 0);
  ASSERT_NE(k, nullptr);
  EXPECT_NEAR(k->meanOffset, 3.0, 1e-9);
  EXPECT_NEAR(k->rmse, 3.0, 1e-9);
  EXPECT_NEAR(k->rmseOffsetRemoved, 0.0, 1e-6);
  EXPECT_NEAR(k->r, 1.0, 1e-12);
  EXPECT_NEAR(k->baBias, 3.0, 1e-9);
  EXPECT_NEAR(k->baUpper - k->baLower, 0.0, 1e-5);
  EXPECT_NEAR(k->romImu, k->romOptical, 1e-9);
  o.meanMatching = true;
  const ComparisonResult mm = compare(imu, opt, o);
  EXPECT_NEAR(row(mm, "knee_left", 0)->rmse, 0.0, 1e-6);

  // A 5 Hz ripple of amplitude 2 deg on the IMU: RMSE 2 / sqrt(2); the thesis's 1 Hz
  // 4th-order zero-phase post-filter removes it (5 Hz is attenuated by 1 / (1 + 5^8)).
  SignalTable rip = imu;
  for (Signal& s : rip.signals)
  {
    if (s.point == "knee_right")
    {
      for (std::size_t i = 0; i < rip.rows(); ++i)
      {
        s.at(i, 0) += 2.0 * std::sin(2.0 * M_PI * 5.0 * rip.time[i]);
      }
    }
  }
  ComparisonOptions p;
  p.sync = Sync::HardwareTrigger;
  const ComparisonResult n = compare(rip, imu, p);
  const double noisy = row(n, "knee_right", 0)->rmse;
  EXPECT_NEAR(noisy, 2.0 / std::sqrt(2.0), 0.01);
  p.imuLowPassHz = 1.0;
  const ComparisonResult f = compare(rip, imu, p);
  // the filter also smooths the knee's own motion a little; with the ripple it reads the
  // same as without it
  const ComparisonResult f0 = compare(imu, imu, p);
  EXPECT_NEAR(row(f, "knee_right", 0)->rmse, row(f0, "knee_right", 0)->rmse, 0.01);
  EXPECT_LT(row(f, "knee_right", 0)->rmse, 0.3 * noisy);
  EXPECT_NE(f.optionsNote.find("4th-order 1 Hz"), std::string::npos) << f.optionsNote;
}

TEST(Comparison, BadInputSaysWhy)
{
  const SignalTable imu = angles(sim::Task::ElbowFlexion, 60.0);
  ComparisonOptions o;
  o.sync = Sync::Manual;
  o.manualOffsetSeconds = 1000.0;
  try
  {
    compare(imu, imu, o);
    FAIL();
  }
  catch (const Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("do not overlap"), std::string::npos) << e.what();
  }
  // without the arms' angles there is nothing a clap shows in
  SignalTable quiet = angles(sim::Task::HipFlexion, 60.0);
  quiet.signals.erase(
    std::remove_if(quiet.signals.begin(), quiet.signals.end(),
      [](const Signal& x)
      { return x.point.rfind("elbow", 0) == 0 || x.point.rfind("shoulder", 0) == 0; }),
    quiet.signals.end());
  ComparisonOptions c;
  try
  {
    compare(quiet, quiet, c);
    FAIL();
  }
  catch (const Error& e)
  {
    EXPECT_NE(std::string(e.what()).find("no clap"), std::string::npos) << e.what();
  }
}
