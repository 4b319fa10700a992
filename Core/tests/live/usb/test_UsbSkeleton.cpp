// SPDX-License-Identifier: BSD-3-Clause
// End to end through the unchanged libusb path, up to the skeleton:
// 16 emulated MTi devices stream the virtual subject's sensors (ideal
// sensors, true orientations, float32 as on the wire) -> UsbXBusDriver
// (quaternion output, device id -> the thesis's 16 tracked points) ->
// LiveSession windows collected poll by poll -> imu::skeleton::Skeleton
// (Thesis mounting) -> joint angles, compared row by row with the virtual
// subject's ground-truth joint angles.
//
// ALIGNMENT. The Assembler places each device's first sample by its arrival
// time (imu/live/Live.h), which no emulator can predict, and the devices start
// streaming one after the other. A subject whose samples were indexed by each
// device's own frame number would therefore be seen a few rows apart by
// different devices, and no ground-truth row would match. The test plays the
// subject like a synchronised station instead: every device sends the
// subject's initial (standing) sample until the test has seen, in the
// session's windows, the row each device's frame 0 landed in (o_d); then, at
// a start row M that no device has generated a frame for yet (M = max_d(o_d +
// newest frame number of d) + 1, taken under the same lock as the emulator's
// callback, so there is no race), frame n of device d carries the subject's
// sample o_d + n - M. Session row r therefore holds subject sample
// max(0, r - M) for every device. A wrong o_d would show as a mismatch of the
// decoded values during the motion (checked exactly).
//
// BOUND (derived, not measured). The emulator rounds each quaternion
// component to float32: |dq_i| <= u |q_i| with u = 2^-24, so |dq| <= u; after
// normalisation (Skeleton does it) the rotation changes by 2 |dq_perp| <= 2u
// rad. A segment's orientation is its sensor's times a constant (Thesis
// mounting), a joint's relative rotation R_p^T R_c therefore changes by an
// angle eps <= 4u = 2.4e-7 rad (1.4e-5 deg). For R = R1(a) R2(b) R3(c)
// (ISB Cardan Z-X-Y, or the shoulder's Euler Y-X-Y), a small rotation eps
// moves the middle angle by at most eps and the outer ones by at most
// eps / |cos b| (Cardan: the first and third axes make an angle of 90 deg - b)
// or eps / |sin b| (Euler: they make the angle b); derivation: the rates
// (a', b', c') solve omega = a' u1 + b' u2 + c' u3 with u2 orthogonal to u1
// and u3, and the dual basis vectors of u1, u3 in their plane have norm
// 1 / sin(angle between them). The outer angles are checked where that factor
// is at most 1000 (bound <= 0.014 deg; at the shoulder's singularity with the
// arm hanging they are not defined separately); the middle angle everywhere.
// The primary joints of task B (elbow flexion, component 0, an outer angle
// with |cos b| near 1) must be checkable on every row. Float64 arithmetic of
// truth and skeleton adds ~1e-15 rad; 1e-10 rad is allowed on top.
#include "XBusEmulator.h"

#include "imu/base/Constants.h"
#include "imu/body/BodyModel.h"
#include "imu/live/LiveSession.h"
#include "imu/body/Skeleton.h"
#include "imu/base/TrackedPoints.h"
#include "imu/live/usb/UsbXBus.h"
#include "imu/sim/VirtualSubject.h"

#include <gtest/gtest.h>
#include <umockdev.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

using imu::usbemu::EmulatedValues;
using imu::usbemu::XBusEmulator;

namespace
{
constexpr int kDevices = 16;

/// The subject's timeline shared by the emulator's callback (umockdev's
/// thread) and the test (see ALIGNMENT at the top).
struct Timeline
{
  std::mutex mutex;
  std::vector<std::vector<EmulatedValues>> samples; ///< per emulated device, per subject row
  std::vector<std::int64_t> offset;      ///< o_d: session row of frame 0 (-1: not seen yet)
  std::vector<std::int64_t> newestFrame; ///< newest frame number generated (-1: none)
  std::int64_t start = -1;               ///< M (-1: not yet: the standing sample)
  std::uint64_t calls = 0;

  EmulatedValues at(int device, std::uint64_t n)
  {
    std::lock_guard<std::mutex> lock(this->mutex);
    ++this->calls;
    const auto d = static_cast<std::size_t>(device);
    const auto& s = this->samples.at(d);
    this->newestFrame[d] = std::max(this->newestFrame[d], static_cast<std::int64_t>(n));
    if (this->start < 0)
    {
      return s.front();
    }
    const std::int64_t row = this->offset[d] + static_cast<std::int64_t>(n);
    return s[subjectRow(row, this->start, s.size())];
  }

  /// The subject's row shown in session row r once the start row is M.
  static std::size_t subjectRow(std::int64_t r, std::int64_t M, std::size_t rows)
  {
    const std::int64_t k = std::max<std::int64_t>(0, r - M);
    return static_cast<std::size_t>(std::min<std::int64_t>(k, static_cast<std::int64_t>(rows) - 1));
  }
};

/// A subject sample of one sensor as the emulator puts it on the wire:
/// float32, magnetic field in XBus's arbitrary units (1 = earth's field),
/// quaternion with w >= 0.
EmulatedValues wireValues(
  const imu::sim::Result& r, const std::string& point, std::size_t row, double fieldNorm)
{
  const imu::Signal& acc = *r.imu.find(point + "_ACCEL");
  const imu::Signal& gyr = *r.imu.find(point + "_GYRO");
  const imu::Signal& mag = *r.imu.find(point + "_MAGN");
  const imu::Signal& q = *r.orientation.find(point + "_ORNT");
  EmulatedValues v;
  for (int c = 0; c < 3; ++c)
  {
    v.acc[c] = static_cast<float>(acc.at(row, c));
    v.gyr[c] = static_cast<float>(gyr.at(row, c));
    v.mag[c] = static_cast<float>(mag.at(row, c) / fieldNorm);
  }
  // An MTi sends its quaternion with a non-negative scalar part (the same
  // rotation as its negative; the decoder keeps that convention too).
  const double sign = q.at(row, 0) < 0.0 ? -1.0 : 1.0;
  for (int c = 0; c < 4; ++c)
  {
    v.quat[c] = static_cast<float>(sign * q.at(row, c));
  }
  return v;
}

bool sameCell(double a, double b)
{
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

/// Appends the window's rows not collected yet to `all` (session index =
/// row of `all`); rows already collected must be unchanged (NaN = NaN).
/// Columns may appear as devices join (ORNT once a quaternion came): a new
/// column is added with NaN for the rows before. Returns false when the
/// window starts after the next row to collect (a row was missed).
bool collect(const imu::SignalTable& w, imu::SignalTable& all, std::size_t& changedCells)
{
  const std::int64_t first = std::stoll(w.metadata.at("LiveFirstSample"));
  if (first > static_cast<std::int64_t>(all.rows()))
  {
    return false;
  }
  for (const auto& s : w.signals)
  {
    if (!all.find(s.name()))
    {
      all.addSignal(s.point, s.type, s.unit, s.componentNames, std::nan(""));
    }
  }
  for (std::size_t k = 0; k < w.rows(); ++k)
  {
    const std::size_t row = static_cast<std::size_t>(first) + k;
    const bool fresh = row == all.rows();
    if (fresh)
    {
      all.time.push_back(w.time[k]);
    }
    for (auto& s : all.signals)
    {
      const imu::Signal* ws = w.find(s.name());
      for (int c = 0; c < s.components(); ++c)
      {
        const double v = ws ? ws->at(k, c) : std::nan("");
        if (fresh)
        {
          s.values.push_back(v);
        }
        else if (!sameCell(s.at(row, c), v))
        {
          ++changedCells;
        }
      }
    }
  }
  return true;
}

bool hasData(const imu::SignalTable& t, const std::string& point, std::size_t row)
{
  const imu::Signal* acc = t.find(point + "_ACCEL");
  return acc && row < t.rows() && !std::isnan(acc->at(row, 0));
}

} // namespace

TEST(UsbSkeleton, SixteenEmulatedMTisGiveTheVirtualSubjectsJointAngles)
{
  // The virtual subject: task B (elbow flexion), ideal sensors, true
  // orientations, nominal mounting (no misalignment) at 100 Hz.
  imu::sim::Options so;
  so.task = imu::sim::Task::ElbowFlexion;
  so.repetitions = 1;
  so.speed = 2.0;
  so.samplingRate = 100.0;
  so.headingDeg = 30.0;
  so.errors.ideal = true;
  so.misalignmentDeg = 0.0;
  const imu::sim::Result subject = imu::sim::simulate(so);
  const std::size_t N = subject.imu.rows();
  ASSERT_GT(N, 500u);
  ASSERT_EQ(subject.jointAngles.rows(), N);
  const double fieldNorm = subject.earthField.norm();
  const std::vector<std::string>& points = imu::trackedPointNames();
  ASSERT_EQ(points.size(), static_cast<std::size_t>(kDevices));

  // Emulated device k wears the sensor of point pointOf[k] (a permutation,
  // so the order of the devices on the bus does not give the mapping away).
  std::vector<std::string> pointOf(kDevices);
  for (int k = 0; k < kDevices; ++k)
  {
    pointOf[k] = points[static_cast<std::size_t>((5 * k + 3) % kDevices)];
  }
  Timeline timeline;
  timeline.samples.resize(kDevices);
  timeline.offset.assign(kDevices, -1);
  timeline.newestFrame.assign(kDevices, -1);
  for (int k = 0; k < kDevices; ++k)
  {
    for (std::size_t i = 0; i < N; ++i)
    {
      timeline.samples[static_cast<std::size_t>(k)].push_back(
        wireValues(subject, pointOf[k], i, fieldNorm));
    }
  }

  UMockdevTestbed* testbed = umockdev_testbed_new();
  ASSERT_TRUE(umockdev_in_mock_environment());
  imu::SignalTable all;   // every session row, collected poll by poll
  std::vector<int> emuOf; // session device -> emulated device
  std::vector<imu::live::DeviceInfo> devices;
  imu::live::SessionStats stats;
  std::int64_t M = -1;
  std::size_t changedCells = 0, polls = 0;
  bool missedRows = false;
  {
    imu::usbemu::XBusEmulatorOptions eo;
    eo.timeScale = 2.0; // 100 Hz emulated, 200 frames per wall-clock second
    eo.source = [&timeline](int device, std::uint64_t n) { return timeline.at(device, n); };
    XBusEmulator emu(testbed, kDevices, eo);
    emu.start();
    imu::live::UsbXBusOptions opt;
    opt.rate = so.samplingRate;
    opt.quaternion = true;
    for (int k = 0; k < kDevices; ++k)
    {
      opt.mapping.emplace_back(emu.deviceIdHex(k), pointOf[k]);
    }
    imu::live::SessionOptions sopt;
    sopt.windowLength = 4.0;
    // Rows wait for every device even on a loaded machine (with 1 s, one
    // start-up sample came late once while CI built and tested at -j 2).
    sopt.maxLag = 3.0;
    imu::live::LiveSession session(sopt);
    session.start(std::make_unique<imu::live::UsbXBusDriver>(opt));
    devices = session.devices();
    ASSERT_EQ(devices.size(), static_cast<std::size_t>(kDevices));
    for (const auto& d : devices)
    {
      int k = -1;
      for (int j = 0; j < kDevices; ++j)
      {
        k = emu.deviceIdHex(j) == d.id ? j : k;
      }
      ASSERT_GE(k, 0) << d.id;
      EXPECT_EQ(d.point, pointOf[k]) << "mapping of device " << d.id;
      emuOf.push_back(k);
    }

    // Poll like the live source does until the whole subject has been shown.
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(18);
    while (std::chrono::steady_clock::now() < end)
    {
      session.poll();
      imu::SignalTable w;
      session.window(w);
      ++polls;
      if (!collect(w, all, changedCells))
      {
        missedRows = true;
        break;
      }
      if (M < 0)
      {
        // Where did each device's frame 0 land? Then the start row.
        bool known = true;
        for (std::size_t i = 0; i < devices.size(); ++i)
        {
          std::int64_t first = -1;
          for (std::size_t r = 0; r < all.rows() && first < 0; ++r)
          {
            first = hasData(all, devices[i].point, r) ? static_cast<std::int64_t>(r) : -1;
          }
          known = known && first >= 0;
          std::lock_guard<std::mutex> lock(timeline.mutex);
          timeline.offset[static_cast<std::size_t>(emuOf[i])] = first;
        }
        if (known)
        {
          std::lock_guard<std::mutex> lock(timeline.mutex);
          std::int64_t m = 0;
          for (int k = 0; k < kDevices; ++k)
          {
            m = std::max(m,
              timeline.offset[static_cast<std::size_t>(k)] +
                timeline.newestFrame[static_cast<std::size_t>(k)] + 1);
          }
          timeline.start = M = m;
        }
      }
      if (M >= 0 && static_cast<std::int64_t>(all.rows()) >= M + static_cast<std::int64_t>(N))
      {
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    session.stop();
    imu::SignalTable w;
    session.window(w);
    if (!missedRows && !collect(w, all, changedCells))
    {
      missedRows = true;
    }
    stats = session.stats();
    emu.stop();
  }
  g_object_unref(testbed);

  EXPECT_FALSE(missedRows) << "a window started after the rows collected so far (" << polls
                           << " polls)";
  EXPECT_EQ(changedCells, 0u) << "rows changed between consecutive windows";
  ASSERT_GE(M, 0) << "the devices' first rows were never seen";
  const std::size_t end = static_cast<std::size_t>(M) + N; // rows [0, end) show the whole subject
  ASSERT_GE(all.rows(), end) << "the session did not show the whole subject";
  EXPECT_EQ(stats.driver.counterGaps, 0u);
  EXPECT_EQ(stats.driver.packetErrors, 0u);
  EXPECT_EQ(stats.samplesDropped, 0u);
  EXPECT_EQ(stats.lateSamples, 0u);
  EXPECT_EQ(stats.gapSamples, 0u);
  for (std::size_t r = 0; r < all.rows(); ++r)
  {
    ASSERT_NEAR(all.time[r], static_cast<double>(r) / so.samplingRate, 1e-9) << "row " << r;
  }

  // Decoded values equal what the emulator sent, every row of every device
  // from its frame 0 to the end of the subject, no hole.
  std::size_t firstComplete = 0; // first row every device has filled
  for (std::size_t i = 0; i < devices.size(); ++i)
  {
    const std::string& p = devices[i].point;
    const auto o = static_cast<std::size_t>(timeline.offset[static_cast<std::size_t>(emuOf[i])]);
    firstComplete = std::max(firstComplete, o);
    const imu::Signal* acc = all.find(p + "_ACCEL");
    const imu::Signal* gyr = all.find(p + "_GYRO");
    const imu::Signal* mag = all.find(p + "_MAGN");
    const imu::Signal* q = all.find(p + "_ORNT");
    ASSERT_TRUE(acc && gyr && mag && q) << "columns of " << p;
    const auto& sent = timeline.samples[static_cast<std::size_t>(emuOf[i])];
    std::size_t bad = 0;
    for (std::size_t r = o; r < end; ++r)
    {
      const EmulatedValues& v = sent[Timeline::subjectRow(static_cast<std::int64_t>(r), M, N)];
      bool same = true;
      for (int c = 0; c < 3; ++c)
      {
        same = same && acc->at(r, c) == v.acc[c] && gyr->at(r, c) == v.gyr[c] &&
          mag->at(r, c) == v.mag[c];
      }
      for (int c = 0; c < 4; ++c)
      {
        same = same && q->at(r, c) == v.quat[c];
      }
      if (!same && bad++ == 0)
      {
        std::string cells;
        for (int c = 0; c < 3; ++c)
        {
          cells += " acc " + std::to_string(acc->at(r, c)) + "/" + std::to_string(v.acc[c]) +
            " gyr " + std::to_string(gyr->at(r, c)) + "/" + std::to_string(v.gyr[c]) + " mag " +
            std::to_string(mag->at(r, c)) + "/" + std::to_string(v.mag[c]);
        }
        for (int c = 0; c < 4; ++c)
        {
          cells += " q " + std::to_string(q->at(r, c)) + "/" + std::to_string(v.quat[c]);
        }
        ADD_FAILURE() << p << " row " << r << " is not subject row "
                      << Timeline::subjectRow(static_cast<std::int64_t>(r), M, N)
                      << " (decoded/sent:" << cells << ")";
      }
    }
    EXPECT_EQ(bad, 0u) << p;
  }
  // The devices were set streaming one after the other within the handshake
  // (well under a second on a quiet machine, seconds when the CI machine is
  // busy: 1.25 s was seen under a parallel build), and the test's start row
  // follows. Loose sanity bounds (10 s), not timing checks: the row-by-row
  // comparison above is what this test is about.
  EXPECT_LT(firstComplete, 1000u);
  EXPECT_LT(static_cast<std::size_t>(M), firstComplete + 1000u);

  // The skeleton: Thesis mounting (the emulated quaternions are the sensors'
  // true orientations, mounted nominally), points mapped by name.
  imu::skeleton::Options ko;
  ko.lengths = imu::sim::resolveLengths(so.body);
  std::vector<std::string> have;
  for (const auto& d : devices)
  {
    have.push_back(d.point);
  }
  ko.mapping = imu::skeleton::defaultMapping(have, false);
  ko.mounting = imu::skeleton::Mounting::Thesis;
  const imu::skeleton::Skeleton sk(ko, all);
  const imu::SignalTable angles = sk.jointAngles();
  ASSERT_EQ(angles.rows(), all.rows());

  const double u = std::ldexp(1.0, -24);
  const double eps = 4.0 * u * (1.0 + 1e-6) + 1e-10; // rad, relative rotation of a joint
  const double maxFactor = 1000.0;
  std::size_t checkedRows = 0, checkedValues = 0, singularSkipped = 0, cardanSkipped = 0,
              worstRow = 0;
  double worstRatio = 0.0; // largest |error| / bound
  std::string worstWhat;
  ASSERT_EQ(subject.jointAngles.signals.size(), imu::body::jointDefinitions(false).size());
  for (std::size_t r = firstComplete; r < end; ++r)
  {
    const std::size_t t = Timeline::subjectRow(static_cast<std::int64_t>(r), M, N);
    bool rowOk = true;
    for (const auto& truth : subject.jointAngles.signals)
    {
      const imu::Signal* got = angles.find(truth.name());
      ASSERT_NE(got, nullptr) << truth.name();
      const imu::body::JointDefinition& j = imu::body::jointDefinition(truth.point);
      const double b = truth.at(t, 1) * imu::kDeg;
      const double s = j.sequence == imu::body::JointSequence::CardanZXY ? std::abs(std::cos(b))
                                                                         : std::abs(std::sin(b));
      const bool primary = j.name.rfind("elbow_", 0) == 0;
      for (int c = 0; c < 3; ++c)
      {
        const bool outer = c != 1;
        if (outer && s * maxFactor < 1.0)
        {
          ++singularSkipped;
          cardanSkipped += j.sequence == imu::body::JointSequence::CardanZXY ? 1 : 0;
          EXPECT_FALSE(primary && c == 0) << truth.name() << " flexion not checkable at row " << r;
          continue;
        }
        const double bound = (outer ? eps / s : eps) / imu::kDeg;
        double d = std::abs(got->at(r, c) - truth.at(t, c));
        d = std::min(d, std::abs(360.0 - d)); // a +-180 wrap is the same angle
        if (!(d <= bound))
        {
          rowOk = false;
        }
        const double ratio = std::isfinite(d) ? d / bound : 1e300;
        if (ratio > worstRatio)
        {
          worstRatio = ratio;
          worstRow = r;
          worstWhat = truth.name() + "[" + std::to_string(c) + "] " +
            std::to_string(got->at(r, c)) + " vs " + std::to_string(truth.at(t, c)) + " (bound " +
            std::to_string(bound) + " deg)";
        }
        ++checkedValues;
      }
    }
    checkedRows += rowOk ? 1 : 0;
  }
  EXPECT_LE(worstRatio, 1.0) << "worst at row " << worstRow << ": " << worstWhat;
  EXPECT_EQ(checkedRows, end - firstComplete) << "rows with a joint angle outside its bound";
  // Every component of every Cardan joint on every row; of the shoulders'
  // Euler angles the outer ones are left out only at the singularity (arm
  // hanging: plane and axial rotation not defined separately).
  EXPECT_EQ(cardanSkipped, 0u);
  // The subject did flex the elbows (the primary angle went through its range).
  const imu::Signal* elbow = angles.find("elbow_right_JNTANG");
  ASSERT_NE(elbow, nullptr);
  double maxFlexion = 0.0;
  for (std::size_t r = firstComplete; r < end; ++r)
  {
    maxFlexion = std::max(maxFlexion, elbow->at(r, 0));
  }
  EXPECT_GT(maxFlexion, 80.0);
  std::printf(
    "rows %zu (M %lld, first complete %zu), values checked %zu, singular skipped %zu, worst "
    "error / bound %.3g (%s), emulator callbacks %llu\n",
    end - firstComplete, static_cast<long long>(M), firstComplete, checkedValues, singularSkipped,
    worstRatio, worstWhat.c_str(), static_cast<unsigned long long>(timeline.calls));
}
