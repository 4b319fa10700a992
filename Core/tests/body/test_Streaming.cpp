// SPDX-License-Identifier: BSD-3-Clause
// Tests of incremental (live-stream) processing (imu/base/LiveWindow.h,
// imu/fusion/OrientationStream.h, imu/body/SkeletonStream.h): the decisions of the tracker for
// every reset rule, and that every online fusion method and the causal Butterworth filter fed in
// chunks (of random sizes, including empty and single-sample chunks) give exactly what the batch
// code gives over the concatenated session, and that a rolling window processed with the tracker
// and a cache of the previous output computes each sample once and reproduces the batch run.
#include "imu/conditioning/Butterworth.h"
#include "imu/fusion/Fusion.h"
#include "imu/fusion/FusionClassic.h"
#include "imu/fusion/FusionTrust.h"
#include "imu/fusion/FusionVQF.h"
#include "imu/base/LiveWindow.h"
#include "imu/body/SkeletonStream.h"
#include "imu/fusion/OrientationStream.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace imu;
using namespace imu::fusion;
using imu::stream::IncrementalTracker;
using imu::stream::LiveWindow;
using imu::stream::UpdatePlan;

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A moving sensor: rotation rate a sum of sines, gyroscope with bias and noise,
/// accelerometer gravity plus a linear acceleration, magnetometer the ENU field,
/// all in sensor axes; some rows lost (NaN).
struct Recording
{
  std::vector<double> t, gyr, acc, mag;
  std::size_t n() const { return t.size(); }
  Samples samples(bool withMag, std::size_t from = 0, std::size_t count = ~std::size_t(0)) const
  {
    Samples s;
    s.n = std::min(count, n() - from);
    s.time = t.data() + from;
    s.gyr = gyr.data() + 3 * from;
    s.acc = acc.data() + 3 * from;
    s.mag = withMag ? mag.data() + 3 * from : nullptr;
    return s;
  }
};

Recording makeRecording(std::size_t n, double fs, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  Recording r;
  Eigen::Quaterniond q =
    Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d g(0.0, 0.0, 9.81), field(0.0, 22.0, -42.0), bias(0.01, -0.02, 0.005);
  for (std::size_t k = 0; k < n; ++k)
  {
    const double t = static_cast<double>(k) / fs;
    const Eigen::Vector3d w(
      1.5 * std::sin(0.7 * t), 0.8 * std::sin(1.3 * t + 1.0), 2.0 * std::sin(0.4 * t + 2.0));
    const Eigen::Vector3d lin(0.5 * std::sin(3.0 * t), 0.0, 0.3 * std::cos(2.0 * t));
    const Eigen::Vector3d a =
      q.conjugate() * (g + lin) + 0.05 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const Eigen::Vector3d m =
      q.conjugate() * field + 0.5 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const Eigen::Vector3d wm =
      w + bias + 0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    r.t.push_back(t);
    r.gyr.insert(r.gyr.end(), { wm.x(), wm.y(), wm.z() });
    r.acc.insert(r.acc.end(), { a.x(), a.y(), a.z() });
    r.mag.insert(r.mag.end(), { m.x(), m.y(), m.z() });
    q = (q * quatFromRotationVector(w / fs)).normalized();
  }
  // Lost samples: a single row, a short run, and one channel of one row.
  for (std::size_t k : { std::size_t(37), std::size_t(300), std::size_t(301), std::size_t(302) })
  {
    if (k < n)
    {
      r.gyr[3 * k] = r.gyr[3 * k + 1] = r.gyr[3 * k + 2] = kNaN;
      r.acc[3 * k] = r.acc[3 * k + 1] = r.acc[3 * k + 2] = kNaN;
    }
  }
  if (n > 500)
  {
    r.mag[3 * 500 + 1] = kNaN;
  }
  return r;
}

/// Bitwise equality of two doubles, NaN equal to NaN.
bool same(double a, double b)
{
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

std::size_t countDifferent(const std::vector<double>& a, const std::vector<double>& b)
{
  if (a.size() != b.size())
  {
    return std::max(a.size(), b.size());
  }
  std::size_t d = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    d += same(a[i], b[i]) ? 0 : 1;
  }
  return d;
}

std::vector<double> batch(Method m, const Samples& s, const MethodParams& params)
{
  std::vector<double> q(4 * s.n);
  run(m, s, params, q.data());
  return q;
}

/// The stream fed in random chunk sizes (0 to maxChunk, a few single samples).
std::vector<double> chunked(Method m, const Recording& r, bool withMag, const MethodParams& params,
  std::size_t maxChunk, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> size(0, maxChunk);
  auto stream = makeOrientationStream(m, params);
  std::vector<double> q(4 * r.n(), -7.0);
  std::size_t done = 0;
  std::size_t pending = 0; // samples given but not consumed (VQF before its first step)
  while (done < r.n())
  {
    const std::size_t k = size(rng);
    const std::size_t count = std::min(r.n() - done, pending + k);
    const std::size_t used = stream->process(r.samples(withMag, done, count), q.data() + 4 * done);
    done += used;
    pending = count - used;
  }
  EXPECT_EQ(stream->samples(), r.n());
  return q;
}

MethodParams someParams()
{
  static TrustParams trust;
  static MadgwickParams madgwick;
  static MahonyParams mahony;
  static VQFParams vqf;
  trust.gyroFullScale = 8.0;
  madgwick.beta = 0.2;
  mahony.kp = 1.5;
  mahony.ki = 0.2;
  vqf.tauAcc = 2.0;
  vqf.tauMag = 5.0;
  MethodParams p;
  p.trust = &trust;
  p.madgwick = &madgwick;
  p.mahony = &mahony;
  p.vqf = &vqf;
  return p;
}
} // namespace

TEST(Streaming, ParseSampleIndex)
{
  long long v = -1;
  EXPECT_TRUE(stream::parseSampleIndex("0", v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(stream::parseSampleIndex(" 123456789012345678 ", v));
  EXPECT_EQ(v, 123456789012345678LL);
  v = 5;
  for (const char* bad :
    { "", " ", "-1", "+1", "1.5", "1e3", "12a", "0x10", "1234567890123456789" })
  {
    EXPECT_FALSE(stream::parseSampleIndex(bad, v)) << bad;
    EXPECT_EQ(v, 5) << bad;
  }
}

TEST(Streaming, IdleLiveTable)
{
  EXPECT_TRUE(stream::isIdleLiveTable("1", "", 0));   // a station without a session
  EXPECT_FALSE(stream::isIdleLiveTable("1", "", 3));  // rows: not idle (a malformed live table)
  EXPECT_FALSE(stream::isIdleLiveTable("1", "s", 0)); // a session's empty window is a window
  EXPECT_FALSE(stream::isIdleLiveTable("", "", 0));   // a recorded (empty) table
  EXPECT_FALSE(stream::isIdleLiveTable("0", "", 0));
  // The idle table is not a live window: stages do not mistake it for one.
  LiveWindow w;
  EXPECT_FALSE(stream::liveWindowFromFields("1", "", "", "", 0, w));
}

TEST(Streaming, LiveWindowFromFields)
{
  LiveWindow w;
  EXPECT_FALSE(stream::liveWindowFromFields("", "", "", "", 10, w));
  EXPECT_FALSE(stream::liveWindowFromFields("0", "s", "0", "10", 10, w));
  EXPECT_FALSE(stream::liveWindowFromFields("1", "", "", "", 10, w)); // flagged live, no window
  ASSERT_TRUE(stream::liveWindowFromFields("1", "s-7", "250", "1250", 1000, w));
  EXPECT_EQ(w.sessionId, "s-7");
  EXPECT_EQ(w.firstSample, 250);
  EXPECT_EQ(w.rows, 1000u);
  auto message = [](const char* id, const char* first, const char* total, std::size_t rows)
  {
    LiveWindow x;
    try
    {
      stream::liveWindowFromFields("1", id, first, total, rows, x);
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("", "0", "10", 10).find("LiveSessionId"), std::string::npos);
  EXPECT_NE(message("s", "x1", "10", 10).find("LiveFirstSample 'x1'"), std::string::npos);
  EXPECT_NE(message("s", "0", "-3", 0).find("LiveSessionSamples '-3'"), std::string::npos);
  EXPECT_NE(message("s", "5", "10", 6).find("ends after"), std::string::npos);
  EXPECT_NE(message("s", "999999999999999999", "10", 1).find("ends after"), std::string::npos);
  EXPECT_EQ(message("s", "4", "10", 6), "no error");
  EXPECT_EQ(w.finalRows, 1000u);
  stream::applyFinalSamples("", w);
  EXPECT_EQ(w.finalRows, 1000u);
  stream::applyFinalSamples("1200", w);
  EXPECT_EQ(w.finalRows, 950u);
  stream::applyFinalSamples("9999", w);
  EXPECT_EQ(w.finalRows, 1000u);
  stream::applyFinalSamples("3", w);
  EXPECT_EQ(w.finalRows, 0u);
  EXPECT_THROW(stream::applyFinalSamples("-1", w), std::invalid_argument);
}

TEST(Streaming, TrackerDecisions)
{
  IncrementalTracker tr;
  std::vector<double> time(3000);
  for (std::size_t i = 0; i < time.size(); ++i)
  {
    time[i] = static_cast<double>(i) / 100.0;
  }
  auto at = [&](long long first) { return time.data() + first; }; // time of session sample `first`
  LiveWindow w{ "s1", 0, 100, 100 };
  UpdatePlan p = tr.plan(w, "cfg", at(0));
  EXPECT_TRUE(p.reset);
  EXPECT_EQ(p.reason, "first update");
  EXPECT_EQ(p.newRows, 100u);
  tr.commit(w, "cfg", 100, at(0));
  EXPECT_EQ(tr.nextSample(), 100);

  // The window grows and moves: 50 rows from the cache (offset 50), 30 new.
  w = { "s1", 50, 80, 80 };
  p = tr.plan(w, "cfg", at(50));
  EXPECT_FALSE(p.reset) << p.reason;
  EXPECT_EQ(p.cachedRows, 50u);
  EXPECT_EQ(p.cacheOffset, 50u);
  EXPECT_EQ(p.newRows, 30u);
  tr.commit(w, "cfg", 80, at(50));
  EXPECT_EQ(tr.nextSample(), 130);
  EXPECT_EQ(tr.updates(), 2u);

  // Nothing new: everything cached.
  p = tr.plan(w, "cfg", at(50));
  EXPECT_FALSE(p.reset);
  EXPECT_EQ(p.cachedRows, 80u);
  EXPECT_EQ(p.cacheOffset, 0u);
  EXPECT_EQ(p.newRows, 0u);

  // A stage that held back the last 10 rows: they are computed next time.
  w = { "s1", 60, 100, 100 };
  p = tr.plan(w, "cfg", at(60));
  EXPECT_EQ(p.cachedRows, 70u);
  tr.commit(w, "cfg", 90, at(60));
  EXPECT_EQ(tr.nextSample(), 150);
  p = tr.plan({ "s1", 60, 110, 110 }, "cfg", at(60));
  EXPECT_FALSE(p.reset);
  EXPECT_EQ(p.cachedRows, 90u);
  EXPECT_EQ(p.newRows, 20u);

  // Every reset rule.
  EXPECT_TRUE(tr.plan({ "s2", 60, 110, 110 }, "cfg", at(60)).reset);
  EXPECT_NE(
    tr.plan({ "s2", 60, 110, 110 }, "cfg", at(60)).reason.find("new session"), std::string::npos);
  EXPECT_NE(
    tr.plan({ "s1", 60, 110, 110 }, "cfg2", at(60)).reason.find("parameters"), std::string::npos);
  EXPECT_NE(
    tr.plan({ "s1", 59, 110, 110 }, "cfg", at(59)).reason.find("backwards"), std::string::npos);
  EXPECT_NE(
    tr.plan({ "s1", 60, 90, 90 }, "cfg", at(60)).reason.find("backwards"), std::string::npos);
  const UpdatePlan gap = tr.plan({ "s1", 151, 100, 100 }, "cfg", at(151));
  EXPECT_TRUE(gap.reset);
  EXPECT_NE(gap.reason.find("samples 150 to 150 left the window"), std::string::npos) << gap.reason;
  EXPECT_FALSE(tr.plan({ "s1", 150, 100, 100 }, "cfg", at(150)).reset); // exactly adjacent: no gap
  EXPECT_EQ(tr.plan({ "s1", 150, 100, 100 }, "cfg", at(150)).cachedRows, 0u);
  std::vector<double> shifted(time.begin() + 60, time.begin() + 170);
  shifted[89] += 1e-9; // sample 149 is not what it was
  const UpdatePlan changed = tr.plan({ "s1", 60, 110, 110 }, "cfg", shifted.data());
  EXPECT_TRUE(changed.reset);
  EXPECT_NE(changed.reason.find("time of sample 149 changed"), std::string::npos) << changed.reason;
  EXPECT_FALSE(
    tr.plan({ "s1", 60, 110, 110 }, "cfg", nullptr).reset); // no time column: not checked

  // Input rows not final yet (an upstream stage held them back): not computed.
  LiveWindow partial{ "s1", 60, 110, 100 };
  p = tr.plan(partial, "cfg", at(60));
  EXPECT_FALSE(p.reset);
  EXPECT_EQ(p.cachedRows, 90u);
  EXPECT_EQ(p.newRows, 10u);
  EXPECT_EQ(p.pendingRows, 10u);
  partial.finalRows = 80; // final only before what was already processed
  p = tr.plan(partial, "cfg", at(60));
  EXPECT_TRUE(p.reset);
  EXPECT_NE(p.reason.find("final only up to sample 140"), std::string::npos) << p.reason;
  EXPECT_EQ(p.newRows, 80u);
  EXPECT_EQ(p.pendingRows, 30u);

  EXPECT_THROW(tr.commit({ "s1", 0, 10, 10 }, "cfg", 11, at(0)), std::invalid_argument);
  tr.clear();
  EXPECT_FALSE(tr.active());
  EXPECT_TRUE(tr.plan({ "s1", 60, 110, 110 }, "cfg", at(60)).reset);
}

TEST(Streaming, FusionChunksEqualBatch)
{
  const Recording r = makeRecording(2500, 100.0, 1);
  const MethodParams params = someParams();
  for (Method m : { Method::Trust, Method::Madgwick, Method::Mahony, Method::VQF })
  {
    for (bool withMag : { true, false })
    {
      const std::vector<double> ref = batch(m, r.samples(withMag), params);
      // The reference is a real estimate: unit quaternions, NaN only at the lost rows.
      std::size_t nanRows = 0;
      for (std::size_t k = 0; k < r.n(); ++k)
      {
        if (std::isnan(ref[4 * k]))
        {
          ++nanRows;
          continue;
        }
        const double norm = std::sqrt(ref[4 * k] * ref[4 * k] + ref[4 * k + 1] * ref[4 * k + 1] +
          ref[4 * k + 2] * ref[4 * k + 2] + ref[4 * k + 3] * ref[4 * k + 3]);
        ASSERT_NEAR(norm, 1.0, 1e-9) << methodName(m) << " row " << k;
      }
      EXPECT_GE(nanRows, 4u) << methodName(m);
      EXPECT_LE(nanRows, 5u) << methodName(m);
      for (std::size_t maxChunk :
        { std::size_t(1), std::size_t(7), std::size_t(150), std::size_t(3000) })
      {
        const std::vector<double> q =
          chunked(m, r, withMag, params, maxChunk, 11u + static_cast<unsigned>(maxChunk));
        EXPECT_EQ(countDifferent(q, ref), 0u)
          << methodName(m) << (withMag ? " 9D" : " 6D") << ", chunks up to " << maxChunk;
      }
    }
  }
}

TEST(Streaming, StreamsFollowTheMotion)
{
  // Not only equal to the batch run but a working estimate: after the start
  // every method's 9D estimate stays near the truth of a slowly turning sensor.
  const std::size_t n = 3000;
  const double fs = 100.0;
  Recording r;
  std::vector<Eigen::Quaterniond> truth;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d w(0.0, 0.0, 0.3); // yaw at 0.3 rad/s
  for (std::size_t k = 0; k < n; ++k)
  {
    truth.push_back(q);
    const Eigen::Vector3d a = q.conjugate() * Eigen::Vector3d(0.0, 0.0, 9.81);
    const Eigen::Vector3d m = q.conjugate() * Eigen::Vector3d(0.0, 22.0, -42.0);
    r.t.push_back(static_cast<double>(k) / fs);
    r.gyr.insert(r.gyr.end(), { w.x(), w.y(), w.z() });
    r.acc.insert(r.acc.end(), { a.x(), a.y(), a.z() });
    r.mag.insert(r.mag.end(), { m.x(), m.y(), m.z() });
    q = (q * quatFromRotationVector(w / fs)).normalized();
  }
  for (Method m : { Method::Trust, Method::Madgwick, Method::Mahony, Method::VQF })
  {
    const std::vector<double> est = chunked(m, r, true, MethodParams(), 40, 3);
    double worst = 0.0;
    for (std::size_t k = n / 2; k < n; ++k)
    {
      const Eigen::Quaterniond e(est[4 * k], est[4 * k + 1], est[4 * k + 2], est[4 * k + 3]);
      worst = std::max(worst, angleBetween(e, truth[k]));
    }
    EXPECT_LT(worst * 180.0 / M_PI, 2.0) << methodName(m);
  }
}

TEST(Streaming, VQFWaitsForItsFirstStep)
{
  const Recording r = makeRecording(400, 50.0, 2);
  const std::vector<double> ref = batch(Method::VQF, r.samples(true), MethodParams());
  VQFChunkStream s;
  std::vector<double> q(4 * r.n());
  EXPECT_EQ(s.process(r.samples(true, 0, 1), q.data()), 0u); // one sample: no step yet
  EXPECT_EQ(s.process(r.samples(true, 0, 0), q.data()), 0u);
  EXPECT_EQ(s.process(r.samples(true, 0, 2), q.data()), 2u);
  EXPECT_EQ(s.process(r.samples(true, 2, 398), q.data() + 8), 398u);
  EXPECT_EQ(countDifferent(q, ref), 0u);
}

TEST(Streaming, BadChunks)
{
  const Recording r = makeRecording(200, 100.0, 3);
  EXPECT_THROW(makeOrientationStream(Method::VQFOffline, MethodParams()), std::invalid_argument);
  MadgwickParams badBeta;
  badBeta.beta = -1.0;
  MethodParams bad;
  bad.madgwick = &badBeta;
  EXPECT_THROW(makeOrientationStream(Method::Madgwick, bad), std::invalid_argument);
  for (Method m : { Method::Trust, Method::Madgwick, Method::Mahony })
  {
    auto s = makeOrientationStream(m, MethodParams());
    std::vector<double> q(4 * r.n());
    s->process(r.samples(true, 0, 100), q.data());
    // The next chunk starts before the last one ended: an error naming the
    // sample by its index in the stream.
    try
    {
      s->process(r.samples(true, 99, 50), q.data());
      ADD_FAILURE() << methodName(m) << ": no error for a chunk going back in time";
    }
    catch (const std::invalid_argument& e)
    {
      EXPECT_NE(std::string(e.what()).find(
                  "sample 100 (t = 0.98999999999999999 s) does not come after sample 99"),
        std::string::npos)
        << e.what();
    }
    Recording nanTime = r;
    nanTime.t[120] = kNaN;
    EXPECT_THROW(s->process(nanTime.samples(true, 100, 50), q.data()), std::invalid_argument)
      << methodName(m);
  }
}

TEST(Streaming, CausalButterworthChunksEqualBatch)
{
  // CausalSosFilter (state carried) against filterWithGaps over the whole
  // channel (the batch code of the Butterworth filter), with gaps.
  const double fs = 100.0;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(5000);
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    x[i] = 9.81 + std::sin(2.0 * M_PI * 1.3 * static_cast<double>(i) / fs) + 0.3 * noise(rng);
  }
  x[1000] = kNaN;
  for (std::size_t i = 2000; i < 2040; ++i)
  {
    x[i] = kNaN;
  }
  for (int order : { 1, 3, 8 })
  {
    for (FilterBand band : { FilterBand::LowPass, FilterBand::BandPass })
    {
      const SosMatrix sos = butterworthSos(order, band, 2.0, 10.0, fs);
      for (InitialState init : { InitialState::SteadyState, InitialState::Zero })
      {
        std::vector<double> ref(x.size());
        const GapSummary g =
          filterWithGaps(sos, FilterMode::Causal, init, x.data(), ref.data(), x.size());
        EXPECT_EQ(g.runs, 3u);
        EXPECT_EQ(g.gapSamples, 41u);
        CausalSosFilter f(sos, init);
        std::vector<double> y(x.size());
        std::uniform_int_distribution<std::size_t> size(0, 97);
        std::size_t done = 0;
        while (done < x.size())
        {
          const std::size_t k = std::min(x.size() - done, size(rng));
          f.process(x.data() + done, y.data() + done, k);
          done += k;
        }
        EXPECT_EQ(f.runs(), 3u);
        EXPECT_EQ(f.gapSamples(), 41u);
        double worst = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i)
        {
          if (std::isnan(ref[i]) || std::isnan(y[i]))
          {
            ASSERT_TRUE(std::isnan(ref[i]) && std::isnan(y[i])) << i;
            continue;
          }
          worst = std::max(worst, std::abs(ref[i] - y[i]));
        }
        EXPECT_LE(worst, 1e-12) << "order " << order;
      }
    }
  }
}

TEST(Streaming, RollingWindowComputesEachSampleOnce)
{
  // The scheme the VTK filters follow, in plain C++: a 10 s window moving by
  // uneven hops over a session, the tracker deciding, the previous output as
  // the cache. Every session sample is computed exactly once, the work per
  // update is the number of new rows whatever the session length, and the
  // output of every window equals the batch run over the whole session.
  const double fs = 100.0;
  const std::size_t window = 1000;
  const Recording r = makeRecording(12000, fs, 4);
  const MethodParams params = someParams();
  const std::vector<double> ref = batch(Method::Mahony, r.samples(true), params);
  IncrementalTracker tr;
  std::unique_ptr<OrientationStream> s;
  std::vector<double> previous;
  std::vector<std::size_t> computedPerSample(r.n(), 0);
  std::mt19937 rng(9);
  std::uniform_int_distribution<std::size_t> hop(1, 300);
  std::size_t produced = 0, updates = 0;
  while (produced < r.n())
  {
    const std::size_t before = produced;
    produced = std::min(r.n(), produced + hop(rng));
    const std::size_t first = produced > window ? produced - window : 0;
    const LiveWindow w{ "session-A", static_cast<long long>(first), produced - first,
      produced - first };
    const UpdatePlan p = tr.plan(w, "Mahony", r.t.data() + first);
    ASSERT_EQ(p.reset, updates == 0) << p.reason;
    if (p.reset)
    {
      s = makeOrientationStream(Method::Mahony, params);
    }
    std::vector<double> out(4 * w.rows);
    std::copy(previous.begin() + 4 * p.cacheOffset,
      previous.begin() + 4 * (p.cacheOffset + p.cachedRows), out.begin());
    const std::size_t used =
      s->process(r.samples(true, first + p.cachedRows, p.newRows), out.data() + 4 * p.cachedRows);
    ASSERT_EQ(used, p.newRows);
    EXPECT_EQ(p.newRows, produced - before); // the new rows, not the window, not the session
    for (std::size_t i = 0; i < p.newRows; ++i)
    {
      ++computedPerSample[first + p.cachedRows + i];
    }
    tr.commit(w, "Mahony", p.cachedRows + used, r.t.data() + first);
    std::vector<double> expected(ref.begin() + 4 * first, ref.begin() + 4 * produced);
    ASSERT_EQ(countDifferent(out, expected), 0u) << "update " << updates;
    previous.swap(out);
    ++updates;
  }
  for (std::size_t k = 0; k < r.n(); ++k)
  {
    ASSERT_EQ(computedPerSample[k], 1u) << "sample " << k;
  }
  EXPECT_EQ(s->samples(), r.n());
  EXPECT_GT(updates, 50u);
}

namespace
{
/// Rows [from, from + n) of a table (time and every signal).
SignalTable sliceRows(const SignalTable& t, std::size_t from, std::size_t n)
{
  SignalTable out;
  out.samplingFrequency = t.samplingFrequency;
  out.time.assign(t.time.begin() + from, t.time.begin() + from + n);
  for (const auto& sig : t.signals)
  {
    Signal c = sig;
    const std::size_t w = sig.componentNames.size();
    c.values.assign(sig.values.begin() + from * w, sig.values.begin() + (from + n) * w);
    out.signals.push_back(std::move(c));
  }
  return out;
}
} // namespace

TEST(Streaming, SkeletonChunksEqualBatch)
{
  // The virtual subject's true orientations, with a sensor lost for a while:
  // the skeleton calibrated once from the first 3 s (holding the N-pose
  // reference window 0-1 s), then fed in chunks of live windows, gives the
  // joint angles and figures of Skeleton over the whole session, bit for bit.
  sim::Options so;
  so.task = sim::Task::ElbowFlexion;
  so.repetitions = 2;
  so.samplingRate = 50.0;
  so.errors.ideal = true;
  so.headingDeg = 20.0;
  const sim::Result r = sim::simulate(so);
  SignalTable session = r.orientation;
  const std::size_t n = session.rows();
  ASSERT_GT(n, 300u);
  Signal* lost = session.find(session.signals[3].point + "_ORNT");
  for (std::size_t i = 200; i < 230; ++i)
  {
    for (int c = 0; c < 4; ++c)
    {
      lost->at(i, c) = kNaN;
    }
  }
  for (skeleton::Mounting mounting : { skeleton::Mounting::NPose, skeleton::Mounting::Thesis })
  {
    skeleton::Options o;
    o.lengths = sim::resolveLengths(so.body);
    std::vector<std::string> pts;
    for (const auto& sig : session.signals)
    {
      pts.push_back(sig.point);
    }
    o.mapping = skeleton::defaultMapping(pts, false);
    o.mounting = mounting;
    o.referenceStart = 0.0;
    o.referenceEnd = 1.0;
    const skeleton::Skeleton batchSk(o, session);
    const SignalTable ref = batchSk.jointAngles();

    stream::SkeletonStream live(o, sliceRows(session, 0, 150));
    ASSERT_EQ(live.angleChannels().size(), ref.signals.size());
    for (std::size_t c = 0; c < ref.signals.size(); ++c)
    {
      EXPECT_EQ(live.angleChannels()[c].point, ref.signals[c].point);
      EXPECT_EQ(live.angleChannels()[c].componentNames, ref.signals[c].componentNames);
    }
    for (std::size_t k = 0; k < live.calibrated().calibration().size(); ++k)
    {
      EXPECT_EQ(live.calibrated().calibration()[k].sensorToSegment,
        batchSk.calibration()[k].sensorToSegment);
    }
    const std::size_t width = live.angleWidth();
    std::vector<double> angles(n * width), quats(n * body::SegmentCount * 4);
    std::size_t done = 0, chunk = 1;
    while (done < n)
    {
      // Each chunk processed from the window it arrived in (rows of a table
      // that starts before it), as the VTK filter does.
      const std::size_t count = std::min(n - done, chunk);
      const std::size_t first = done > 400 ? done - 400 : 0;
      const SignalTable window = sliceRows(session, first, done + count - first);
      live.process(window, done - first, count, quats.data() + done * body::SegmentCount * 4,
        angles.data() + done * width);
      done += count;
      chunk = chunk * 3 % 97 + 1;
    }
    EXPECT_EQ(live.samples(), n);
    std::size_t differing = 0, finite = 0;
    for (std::size_t i = 0; i < n; ++i)
    {
      std::size_t col = 0;
      for (const auto& sig : ref.signals)
      {
        for (int c = 0; c < sig.components(); ++c, ++col)
        {
          differing += same(sig.at(i, c), angles[i * width + col]) ? 0 : 1;
          finite += std::isfinite(sig.at(i, c)) ? 1 : 0;
        }
      }
    }
    EXPECT_EQ(differing, 0u);
    EXPECT_GT(finite, n * width / 2); // real angles, not all NaN
    for (std::size_t i : { std::size_t(0), std::size_t(210), n / 2, n - 1 })
    {
      const skeleton::Figure a = batchSk.figureAtRow(i);
      const skeleton::Figure b = live.figure(quats.data() + i * body::SegmentCount * 4);
      for (int l = 0; l < body::LandmarkCount; ++l)
      {
        ASSERT_EQ(a.landmarkValid[l], b.landmarkValid[l]) << "row " << i << " landmark " << l;
        if (a.landmarkValid[l])
        {
          EXPECT_EQ((a.landmark[l] - b.landmark[l]).norm(), 0.0) << "row " << i;
        }
      }
    }
  }
  // A live table without a mapped sensor's ORNT: an error naming it.
  skeleton::Options o;
  std::vector<std::string> pts;
  for (const auto& sig : session.signals)
  {
    pts.push_back(sig.point);
  }
  o.mapping = skeleton::defaultMapping(pts, false);
  stream::SkeletonStream live(o, sliceRows(session, 0, 100));
  SignalTable missing = sliceRows(session, 0, 100);
  const std::string name = missing.signals[0].name();
  missing.signals.pop_front();
  std::vector<double> q(100 * body::SegmentCount * 4), a(100 * live.angleWidth());
  try
  {
    live.process(missing, 0, 100, q.data(), a.data());
    ADD_FAILURE() << "no error for a missing ORNT";
  }
  catch (const skeleton::SkeletonError& e)
  {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}
