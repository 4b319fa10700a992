// SPDX-License-Identifier: BSD-3-Clause
// The skeleton's placement-agnostic calibration (Mounting::Functional, see the
// FUNCTIONAL MOUNTING paragraph of imu/body/Skeleton.h) and the still-pose
// detection that finds the reference window when none is given.
#include "imu/body/Skeleton.h"
#include "SkeletonDetail.h"

#include "imu/base/Constants.h"
#include "imu/base/Text.h"
#include "imu/body/BodyRotation.h"
#include "imu/body/KneeAxis.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace imu
{
namespace skeleton
{
using namespace imu::body;
using namespace imu::skeleton::detail;

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();
using imu::text::number;

/// A segment's per-row vectors over the functional window (nullptr: the segment has none).
using VectorsPtr = std::shared_ptr<const std::vector<Eigen::Vector3d>>;

/// At most a few segments' window vectors at a time (each is nearly a whole trial of
/// 3-vectors: 12.8 MB for an hour at 148 Hz): inserting more drops the oldest, which a
/// later request computes again, the same way. Holders of a dropped entry keep it alive.
class BoundedCache
{
public:
  const VectorsPtr* find(int key) const
  {
    for (const auto& e : this->Entries)
    {
      if (e.first == key)
      {
        return &e.second;
      }
    }
    return nullptr;
  }
  VectorsPtr insert(int key, std::vector<Eigen::Vector3d>&& v)
  {
    VectorsPtr p =
      v.empty() ? nullptr : std::make_shared<const std::vector<Eigen::Vector3d>>(std::move(v));
    if (this->Entries.size() >= kKept)
    {
      this->Entries.erase(this->Entries.begin());
    }
    this->Entries.emplace_back(key, p);
    return p;
  }

private:
  static constexpr std::size_t kKept = 4;
  std::vector<std::pair<int, VectorsPtr>> Entries;
};

std::string axisText(const Eigen::Vector3d& v)
{
  return "(" + number(v.x()) + ", " + number(v.y()) + ", " + number(v.z()) + ")";
}

/// A hinge-like joint of the functional calibration, in the order they are fitted: the
/// true hinges first (their flexion has one sign, which fixes the axes' direction), then
/// the joints whose axis is anchored on a segment a hinge already fixed.
struct HingeJoint
{
  const char* name;
  Segment parent, child;
  double rangeFactor; ///< times kneeAxisMinRangeDeg: the flexion range needed
  bool flexionPrior;  ///< flexion is mostly positive (not so at the ankle)
};
const HingeJoint kHinges[] = {
  { "knee_left", ThighLeft, ShankLeft, 1.0, true },
  { "knee_right", ThighRight, ShankRight, 1.0, true },
  { "elbow_left", UpperArmLeft, ForearmLeft, 1.0, true },
  { "elbow_right", UpperArmRight, ForearmRight, 1.0, true },
  { "hip_left", Pelvis, ThighLeft, 0.5, true },
  { "hip_right", Pelvis, ThighRight, 0.5, true },
  { "ankle_left", ShankLeft, FootLeft, 0.5, false },
  { "ankle_right", ShankRight, FootRight, 0.5, false },
};
/// The circular mean of the largest group of angles (rad) within `tolerance` of one of
/// them; `count` its size (0 for none).
double agreeingGroup(const std::vector<double>& angles, double tolerance, std::size_t& count)
{
  count = 0;
  double mean = 0.0;
  for (double h : angles)
  {
    double sx = 0.0, sy = 0.0;
    std::size_t n = 0;
    for (double g : angles)
    {
      if (std::abs(std::remainder(g - h, 2.0 * M_PI)) <= tolerance)
      {
        sx += std::cos(g);
        sy += std::sin(g);
        ++n;
      }
    }
    if (n > count)
    {
      count = n;
      mean = std::atan2(sy, sx);
    }
  }
  return mean;
}

/// Adjacent segments of the chain (the joints plus the scapulae's two links).
const std::pair<Segment, Segment> kLinks[] = {
  { Pelvis, Thorax },
  { Thorax, Head },
  { Thorax, ScapulaLeft },
  { Thorax, ScapulaRight },
  { ScapulaLeft, UpperArmLeft },
  { ScapulaRight, UpperArmRight },
  { Thorax, UpperArmLeft },
  { Thorax, UpperArmRight },
  { UpperArmLeft, ForearmLeft },
  { UpperArmRight, ForearmRight },
  { ForearmLeft, HandLeft },
  { ForearmRight, HandRight },
  { Pelvis, ThighLeft },
  { Pelvis, ThighRight },
  { ThighLeft, ShankLeft },
  { ThighRight, ShankRight },
  { ShankLeft, FootLeft },
  { ShankRight, FootRight },
};
} // namespace

bool Skeleton::detectStillWindow(const SignalTable& table, std::size_t& r0, std::size_t& r1) const
{
  const std::size_t rows = Time.size();
  std::vector<const Signal*> gyros;
  for (int s = 0; s < SegmentCount; ++s)
  {
    if (Have[s])
    {
      if (const Signal* g = vector3(table, Opt.mapping[s] + "_GYRO"))
      {
        gyros.push_back(g);
      }
    }
  }
  // Per row the largest rate of any sensor; without gyroscopes the rate between
  // consecutive orientations.
  std::vector<double> rate(rows, kNaN);
  for (std::size_t i = 0; i < rows; ++i)
  {
    double worst = 0.0;
    bool any = false;
    for (const Signal* g : gyros)
    {
      const Eigen::Vector3d w = row3(*g, i);
      if (w.allFinite())
      {
        worst = std::max(worst, w.norm());
        any = true;
      }
    }
    if (gyros.empty() && i > 0)
    {
      for (int s = 0; s < SegmentCount; ++s)
      {
        const Signal* q = Have[s] ? table.find(Opt.mapping[s] + "_ORNT") : nullptr;
        Eigen::Matrix3d Ra, Rb;
        if (q && sensorRotation(*q, i - 1, Ra) && sensorRotation(*q, i, Rb) &&
          Time[i] > Time[i - 1])
        {
          const double angle = Eigen::AngleAxisd(Ra.transpose() * Rb).angle();
          worst = std::max(worst, angle / (Time[i] - Time[i - 1]));
          any = true;
        }
      }
    }
    rate[i] = any ? worst : kNaN;
  }
  // The first run of still rows lasting at least 1 s; 0.1 s trimmed at both ends, at most
  // 3 s used (a long quiet start adds nothing but drift).
  std::size_t runStart = 0;
  bool inRun = false;
  for (std::size_t i = 0; i <= rows; ++i)
  {
    const bool still = i < rows && std::isfinite(rate[i]) && rate[i] < Opt.stillRate;
    if (still && !inRun)
    {
      runStart = i;
      inRun = true;
    }
    if (!still && inRun)
    {
      inRun = false;
      const double t0 = Time[runStart], t1 = Time[i - 1];
      if (t1 - t0 >= 1.0)
      {
        const double a = t0 + 0.1, b = std::min(t1 - 0.1, a + 3.0);
        r0 = rows;
        r1 = 0;
        for (std::size_t k = runStart; k < i; ++k)
        {
          if (Time[k] >= a && Time[k] <= b)
          {
            r0 = std::min(r0, k);
            r1 = k + 1;
          }
        }
        if (r0 < r1)
        {
          return true;
        }
      }
    }
  }
  return false;
}

void Skeleton::checkNominalMounting(
  const SignalTable& table, const std::array<const Signal*, SegmentCount>& ornt)
{
  std::size_t r0 = 0, r1 = 0;
  if (!detectStillWindow(table, r0, r1))
  {
    return; // no still pose: nothing to compare with
  }
  std::string list;
  for (int s = 0; s < SegmentCount; ++s)
  {
    if (!Have[s])
    {
      continue;
    }
    // Up in sensor axes: the mean specific force, else from the orientations.
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    if (const Signal* acc = vector3(table, Opt.mapping[s] + "_ACCEL"))
    {
      for (std::size_t i = r0; i < r1; ++i)
      {
        const Eigen::Vector3d a = row3(*acc, i);
        if (a.allFinite())
        {
          u += a;
        }
      }
    }
    if (u.norm() < 1e-6)
    {
      for (std::size_t i = r0; i < r1; ++i)
      {
        Eigen::Matrix3d R;
        if (sensorRotation(*ornt[s], i, R))
        {
          u += R.transpose().col(2);
        }
      }
    }
    if (u.norm() < 1e-6)
    {
      continue;
    }
    const int home = homeSegment(Opt.mapping[s]);
    const Eigen::Matrix3d nominal = sensorMounting(static_cast<Segment>(home >= 0 ? home : s));
    // up in the pose, in segment axes: Y, or P^T Y for the arms in a T-pose
    const Eigen::Vector3d longAxis = nominal.transpose() *
      (poseRotation(Opt.referencePose, s).transpose() * Eigen::Vector3d::UnitY());
    const double angle = std::acos(std::clamp(u.normalized().dot(longAxis), -1.0, 1.0)) / kDeg;
    if (angle > 30.0)
    {
      list += (list.empty() ? "'" : ", '") + Opt.mapping[s] + "' (" + number(angle) + " deg)";
    }
  }
  if (!list.empty())
  {
    Warnings.push_back("the thesis's nominal mounting does not fit these sensors: in the still "
                       "pose from " +
      number(Time[r0]) + " to " + number(Time[r1 - 1]) +
      " s gravity is far from the long axis it assumes for " + list +
      "; they are not worn the thesis's way: use Mounting = N-pose + functional");
  }
}

void Skeleton::calibrateFunctional(const SignalTable& table,
  const std::array<const Signal*, SegmentCount>& ornt,
  const std::array<Eigen::Matrix3d, SegmentCount>& R0,
  const std::array<Eigen::Vector3d, SegmentCount>& up,
  const std::array<Eigen::Matrix3d, SegmentCount>& nominal, std::size_t r0, std::size_t r1)
{
  const std::size_t rows = Time.size();
  const bool hasStart = std::isfinite(Opt.kneeAxisStart), hasEnd = std::isfinite(Opt.kneeAxisEnd);
  if (hasStart != hasEnd || (hasStart && !(Opt.kneeAxisEnd > Opt.kneeAxisStart)))
  {
    throw SkeletonError("FunctionalWindow [" + number(Opt.kneeAxisStart) + ", " +
      number(Opt.kneeAxisEnd) +
      "] s: give both ends, end after start (or neither: every row outside the reference window)");
  }
  std::vector<std::size_t> win, check;
  functionalWindowRows(
    Time, hasStart, Opt.kneeAxisStart, Opt.kneeAxisEnd, r0, r1, 5000, win, check);
  const std::string windowText = hasStart
    ? "[" + number(Opt.kneeAxisStart) + ", " + number(Opt.kneeAxisEnd) + "] s"
    : std::string("the trial outside the reference window");
  const double fs = rows > 1 ? static_cast<double>(rows - 1) / (Time.back() - Time.front()) : 0.0;

  // Pose-only estimate: the long axis from gravity, the turn about it nominal.
  std::array<Eigen::Matrix3d, SegmentCount> A;
  std::array<bool, SegmentCount> fixed{};
  std::array<std::string, SegmentCount> how;
  std::array<double, SegmentCount> residual;
  residual.fill(kNaN);
  // How reliable each fixed segment's turn is, for the facing: 1 a knee's hinge (the
  // body's best hinge, one axis, large range), 2 another hinge, 3 any other source.
  std::array<int, SegmentCount> tier;
  tier.fill(3);
  std::array<double, SegmentCount> sigma; // deg, standard error of a hinge-fitted turn
  sigma.fill(kNaN);
  const Eigen::Matrix3d B0 = bodyFrame(0.0);
  for (int s = 0; s < SegmentCount; ++s)
  {
    A[s] = Have[s] ? inclinationMounting(nominal[s], up[s]) : Eigen::Matrix3d::Identity();
  }
  auto frameOf = [&](int s, const Eigen::Matrix3d& As) -> Eigen::Matrix3d
  { return B0 * As * R0[s].transpose(); };

  // Low-passed gyroscopes (whole trial, then the window's rows), per segment on demand. The
  // window is nearly the whole trial, so only a few are kept at once (BoundedCache): one
  // asked for again after that is computed again, the same way.
  BoundedCache gyroCache; // key: segment, + SegmentCount raw
  auto gyroOf = [&](int s, bool raw = false) -> VectorsPtr
  {
    const int key = s + (raw ? SegmentCount : 0);
    if (const VectorsPtr* hit = gyroCache.find(key))
    {
      return *hit;
    }
    std::vector<Eigen::Vector3d> w;
    const Signal* g = vector3(table, Opt.mapping[s] + "_GYRO");
    const Signal* q = g ? nullptr : table.find(Opt.mapping[s] + "_ORNT");
    if (g || (q && q->components() == 4))
    {
      std::vector<Eigen::Vector3d> all(rows);
      for (std::size_t i = 0; i < rows; ++i)
      {
        all[i] = g ? row3(*g, i) : Eigen::Vector3d::Constant(kNaN);
      }
      if (!g)
      {
        // No gyroscope (a file with orientations only, e.g. an Xsens export of matrices):
        // the sensor-frame rate of its orientations, R_a^T R_b over the rows around each.
        for (std::size_t i = 0; i < rows; ++i)
        {
          const std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < rows ? i + 1 : i;
          Eigen::Matrix3d Ra, Rb;
          if (b > a && Time[b] > Time[a] && sensorRotation(*q, a, Ra) && sensorRotation(*q, b, Rb))
          {
            const Eigen::AngleAxisd d(Ra.transpose() * Rb);
            all[i] = d.axis() * (d.angle() / (Time[b] - Time[a]));
          }
        }
        if (!raw && s < SegmentCount)
        {
          Notes.push_back(Opt.mapping[s] +
            ": no _GYRO array: its angular velocity is taken from its orientations");
        }
      }
      if (!raw)
      {
        all = lowPassVectors(all, fs, Opt.kneeAxisLowPassHz);
      }
      w.reserve(win.size());
      for (std::size_t i : win)
      {
        w.push_back(all[i]);
      }
    }
    return gyroCache.insert(key, std::move(w));
  };

  std::vector<std::string> tooLittle; // joints whose motion fixed no axis
  for (const HingeJoint& hj : kHinges)
  {
    const int p = hj.parent, c = hj.child;
    if (!Have[p] || !Have[c] || (fixed[p] && fixed[c]))
    {
      continue; // no sensor on one side, or nothing left to calibrate
    }
    if (!poseRotation(Opt.referencePose, c).isIdentity())
    {
      Notes.push_back(std::string(hj.name) +
        ": not fitted: in the T-pose its flexion axis is vertical, along gravity, so it "
        "adds nothing to the pose");
      continue;
    }
    HingeCalibration hc;
    hc.joint = hj.name;
    auto finish = [&](bool problem, const std::string& text)
    {
      hc.message = std::string(hj.name) + ": " + text;
      if (problem)
      {
        tooLittle.push_back(hj.name);
      }
      Notes.push_back(hc.message);
      Hinges.push_back(hc);
    };
    const VectorsPtr w1 = gyroOf(p);
    const VectorsPtr w2 = gyroOf(c);
    if (!w1 || !w2)
    {
      finish(true,
        "no 3-component '" + Opt.mapping[w1 ? c : p] +
          "_GYRO' array: the flexion axis is not fitted, keeping the pose-only estimate");
      continue;
    }
    // The flexion axis is across the segments: in the plane perpendicular to their long
    // axes, which are vertical in the pose (imu/body/KneeAxis.h, fitPlanarHingeAxes).
    const double corr = Opt.kneeAxisLowPassHz > 0.0 ? fs / (2.0 * Opt.kneeAxisLowPassHz) : 1.0;
    PlanarHingeFit fit = fitPlanarHingeAxes(*w1, *w2, up[p], up[c], 0.2, 3000, 5.0, corr);
    // Two valleys (a parent swinging about one axis fixes its hinge axis only up to a
    // cone): the one whose joint cross-talks less, i.e. with the smaller variance of the
    // ab/adduction it reads (over the sign combinations), by a factor of 2.
    std::string valleyNote;
    if ((fit.ambiguous1 || fit.ambiguous2) && fit.alt1.allFinite() && fit.alt2.allFinite())
    {
      const JointDefinition& jd = jointDefinition(hj.name);
      auto crossTalk = [&](const Eigen::Vector3d& j1, const Eigen::Vector3d& j2)
      {
        double best = std::numeric_limits<double>::infinity();
        for (double s1 : { 1.0, -1.0 })
        {
          for (double s2 : { 1.0, -1.0 })
          {
            const Eigen::Matrix3d A1 =
              fixed[p] ? A[p] : Eigen::Matrix3d(rotationAboutYOntoZ(A[p] * (s1 * j1)) * A[p]);
            const Eigen::Matrix3d A2 =
              fixed[c] ? A[c] : Eigen::Matrix3d(rotationAboutYOntoZ(A[c] * (s2 * j2)) * A[c]);
            const Eigen::Matrix3d G1 = frameOf(p, A1), G2 = frameOf(c, A2);
            double sum = 0.0, sum2 = 0.0;
            std::size_t n = 0;
            for (std::size_t i : check)
            {
              Eigen::Matrix3d Rs1, Rs2;
              if (sensorRotation(*ornt[p], i, Rs1) && sensorRotation(*ornt[c], i, Rs2))
              {
                const double ab =
                  jointAnglesDeg(jd, G1 * Rs1 * A1.transpose(), G2 * Rs2 * A2.transpose())[1];
                sum += ab;
                sum2 += ab * ab;
                ++n;
              }
            }
            if (n > 0)
            {
              const double mean = sum / static_cast<double>(n);
              best = std::min(best, sum2 / static_cast<double>(n) - mean * mean);
            }
          }
        }
        return best;
      };
      const double here = crossTalk(fit.j1, fit.j2), there = crossTalk(fit.alt1, fit.alt2);
      valleyNote = "; two valleys, ab/adduction RMS " + number(std::sqrt(std::max(0.0, here))) +
        " vs " + number(std::sqrt(std::max(0.0, there))) + " deg";
      if (there <= 0.5 * here || here <= 0.5 * there)
      {
        if (there < here)
        {
          fit.j1 = fit.alt1;
          fit.j2 = fit.alt2;
          valleyNote += ": the second, less cross-talking one";
        }
        else
        {
          valleyNote += ": the best-fitting one cross-talks less";
        }
        fit.ambiguous1 = fit.ambiguous2 = false;
        fit.determined1 = fit.sigma1Deg <= 5.0;
        fit.determined2 = fit.sigma2Deg <= 5.0;
      }
    }
    // The low-pass removes tissue wobble but bends fast motions (a clap); the same fit on
    // the raw rates tells how much the axes depend on it, an error the residual cannot
    // show: a larger disagreement counts as the axis' uncertainty.
    double spread1 = 0.0, spread2 = 0.0;
    if (Opt.kneeAxisLowPassHz > 0.0)
    {
      const PlanarHingeFit rawFit =
        fitPlanarHingeAxes(*gyroOf(p, true), *gyroOf(c, true), up[p], up[c], 0.2, 3000, 5.0);
      // Only where the raw rates fit a hinge about as well (no tissue wobble in them;
      // with wobble the raw fit is the worse one and says nothing about the filtered).
      if (rawFit.ok && rawFit.rmsResidual / rawFit.rmsRate <= 2.0 * fit.rmsResidual / fit.rmsRate)
      {
        spread1 = std::acos(std::min(1.0, std::abs(rawFit.j1.dot(fit.j1)))) / kDeg;
        spread2 = std::acos(std::min(1.0, std::abs(rawFit.j2.dot(fit.j2)))) / kDeg;
      }
    }
    hc.samples = fit.samples;
    hc.rmsResidualRadS = fit.rmsResidual;
    hc.rmsRateRadS = fit.rmsRate;
    const bool move1 = fit.ok && fit.determined1 && !fixed[p];
    const bool move2 = fit.ok && fit.determined2 && !fixed[c];
    // At least 3 s of motion (a clap's second of shoulder flexion fixes an upper arm's
    // axis only up to a cone: 42 deg off in a test, unseen by the residual).
    const std::size_t needSamples = std::max<std::size_t>(100, static_cast<std::size_t>(3.0 * fs));
    if (!fit.ok || fit.samples < needSamples || (!move1 && !move2))
    {
      finish(true,
        "too little motion in " + windowText + " to fix the flexion axis (" +
          std::to_string(fit.samples) + " samples with an angular rate of at least 0.2 rad/s, " +
          std::to_string(needSamples) + " (3 s) needed" +
          (fit.ok && fit.samples >= needSamples ? "; the axis is not determined by them: +-" +
                number(fit.sigma1Deg) + " / +-" + number(fit.sigma2Deg) + " deg" +
                (fit.ambiguous1 || fit.ambiguous2 ? ", a second valley" + valleyNote : "") +
                ", residual " + number(fit.rmsResidual) + " of RMS rate " + number(fit.rmsRate) +
                " rad/s"
                                                : "") +
          "): keeping the pose-only estimate");
      continue;
    }
    if (fit.rmsResidual > 0.5 * fit.rmsRate)
    {
      finish(true,
        "the motion is not a hinge's (residual " + number(fit.rmsResidual) + " of RMS rate " +
          number(fit.rmsRate) + " rad/s): keeping the pose-only estimate");
      continue;
    }
    // Sign candidates: a side the fit may move takes +j or -j onto its +Z; a side that is
    // fixed already or not determined by this fit keeps its mounting.
    struct Candidate
    {
      double s1, s2;
      Eigen::Matrix3d A1, A2, G1, G2;
      double p1 = kNaN, p5 = kNaN, p50 = kNaN, p99 = kNaN, rho = kNaN, dot = 0.0;
    };
    std::vector<Candidate> cands;
    const double keptS1 = (A[p] * fit.j1).z() >= 0.0 ? 1.0 : -1.0;
    const double keptS2 = (A[c] * fit.j2).z() >= 0.0 ? 1.0 : -1.0;
    for (double s1 : { 1.0, -1.0 })
    {
      for (double s2 : { 1.0, -1.0 })
      {
        if ((!move1 && s1 != keptS1) || (!move2 && s2 != keptS2))
        {
          continue;
        }
        Candidate k;
        k.s1 = s1;
        k.s2 = s2;
        k.A1 = move1 ? Eigen::Matrix3d(rotationAboutYOntoZ(A[p] * (s1 * fit.j1)) * A[p]) : A[p];
        k.A2 = move2 ? Eigen::Matrix3d(rotationAboutYOntoZ(A[c] * (s2 * fit.j2)) * A[c]) : A[c];
        k.G1 = frameOf(p, k.A1);
        k.G2 = frameOf(c, k.A2);
        cands.push_back(k);
      }
    }
    const JointDefinition& jd = jointDefinition(hj.name);
    const Signal* f1 = vector3(table, Opt.mapping[p] + "_ACCEL");
    const Signal* f2 = vector3(table, Opt.mapping[c] + "_ACCEL");
    for (auto& k : cands)
    {
      std::vector<double> flex;
      flex.reserve(check.size());
      Eigen::Vector2d m1 = Eigen::Vector2d::Zero(), m2 = Eigen::Vector2d::Zero();
      double q11 = 0.0, q22 = 0.0, q12 = 0.0;
      std::size_t nAcc = 0, nDot = 0;
      for (std::size_t i : check)
      {
        Eigen::Matrix3d Rs1, Rs2;
        if (!sensorRotation(*ornt[p], i, Rs1) || !sensorRotation(*ornt[c], i, Rs2))
        {
          continue;
        }
        flex.push_back(
          jointAnglesDeg(jd, k.G1 * Rs1 * k.A1.transpose(), k.G2 * Rs2 * k.A2.transpose())[0]);
        k.dot += (Rs1 * (k.s1 * fit.j1)).dot(Rs2 * (k.s2 * fit.j2));
        ++nDot;
        if (f1 && f2)
        {
          const Eigen::Vector3d a1 = row3(*f1, i), a2 = row3(*f2, i);
          if (a1.allFinite() && a2.allFinite())
          {
            const Eigen::Vector2d h1 = (k.G1 * Rs1 * a1).head<2>();
            const Eigen::Vector2d h2 = (k.G2 * Rs2 * a2).head<2>();
            m1 += h1;
            m2 += h2;
            q11 += h1.squaredNorm();
            q22 += h2.squaredNorm();
            q12 += h1.dot(h2);
            ++nAcc;
          }
        }
      }
      k.dot = nDot ? k.dot / static_cast<double>(nDot) : 0.0;
      if (nAcc > 10)
      {
        const double n = static_cast<double>(nAcc);
        const double c11 = q11 - m1.squaredNorm() / n, c22 = q22 - m2.squaredNorm() / n;
        const double c12 = q12 - m1.dot(m2) / n;
        k.rho = c11 > 0.0 && c22 > 0.0 ? c12 / std::sqrt(c11 * c22) : kNaN;
      }
      k.p1 = percentile(flex, 1.0);
      k.p5 = percentile(flex, 5.0);
      k.p50 = percentile(flex, 50.0);
      k.p99 = percentile(flex, 99.0);
    }
    if (cands.empty() || !std::isfinite(cands.front().p50))
    {
      finish(true,
        "no valid orientations of '" + Opt.mapping[p] + "' and '" + Opt.mapping[c] + "' in " +
          windowText + ": keeping the pose-only estimate");
      continue;
    }
    // Per relative sign (s1 s2) the candidate with the most positive flexion: flexion
    // (knee, elbow, hip) is mostly positive, so the both-flipped twin (both segments
    // turned 180 deg about their long axes) reads it negative.
    auto bestOf = [&](double rel) -> const Candidate*
    {
      const Candidate* best = nullptr;
      for (const auto& k : cands)
      {
        if (k.s1 * k.s2 == rel && (!best || k.p50 + k.p99 > best->p50 + best->p99))
        {
          best = &k;
        }
      }
      return best;
    };
    const Candidate* plus = bestOf(1.0);
    const Candidate* minus = bestOf(-1.0);
    const Candidate* chosen = plus ? plus : minus;
    // A side kept because the fit cannot determine it has an arbitrary turn: the relative
    // sign means nothing then, only the flexion's direction does.
    const bool undeterminedSide = (!move1 && !fixed[p]) || (!move2 && !fixed[c]);
    if (plus && minus && undeterminedSide && !hj.flexionPrior)
    {
      finish(true,
        "the axis direction is not determined: '" + Opt.mapping[move1 ? c : p] +
          "' is not calibrated and the joint's flexion has no usual sign; keeping the "
          "pose-only estimate");
      continue;
    }
    if (plus && minus && undeterminedSide)
    {
      chosen = plus->p50 + plus->p99 >= minus->p50 + minus->p99 ? plus : minus;
      hc.signRule = "the most positive flexion";
    }
    else if (plus && minus)
    {
      // The relative sign: the segments' horizontal accelerations move together (the
      // wrong sign turns the child's frame 180 deg about the vertical), else the joint
      // does not hyperextend; the raw axes' agreement (meaningful only for sensors
      // sharing an earth frame, not known yet) decides only when the prior cannot.
      if (std::isfinite(plus->rho) && std::abs(plus->rho) >= 0.3)
      {
        chosen = plus->rho > 0.0 ? plus : minus;
        hc.signRule = "acceleration (rho " + number(chosen->rho) + ")";
      }
      else if (std::abs(plus->p5 - minus->p5) >= 5.0 || std::abs(plus->dot) < 0.95)
      {
        chosen = plus->p5 >= minus->p5 ? plus : minus;
        hc.signRule = "hyperextension prior";
      }
      else
      {
        chosen = plus->dot > 0.0 ? plus : minus;
        hc.signRule = "earth-frame axes (dot " + number(chosen->dot) + ")";
      }
    }
    else
    {
      hc.signRule = "the most positive flexion";
    }
    hc.parentAxis = chosen->s1 * fit.j1;
    hc.childAxis = chosen->s2 * fit.j2;
    hc.flexionP5 = chosen->p1;
    hc.flexionP95 = chosen->p99;
    const std::string facts = "fit over " + windowText + " (" + std::to_string(fit.samples) +
      " samples, residual " + number(fit.rmsResidual) + " of RMS rate " + number(fit.rmsRate) +
      " rad/s): axis " + axisText(hc.parentAxis) + " in '" + Opt.mapping[p] + "' (+-" +
      number(fit.sigma1Deg) + " deg, " + number(spread1) + " deg from the raw-rate fit" +
      (move1 ? "" : ", kept") + "), " + axisText(hc.childAxis) + " in '" + Opt.mapping[c] +
      "' (+-" + number(fit.sigma2Deg) + " deg, " + number(spread2) + " from the raw-rate fit" +
      (move2 ? "" : ", kept") + ") (sensor axes); sign by " + hc.signRule +
      "; flexion 1st-99th percentile " + number(chosen->p1) + " to " + number(chosen->p99) +
      " deg" + valleyNote;
    const double needed = Opt.kneeAxisMinRangeDeg * hj.rangeFactor;
    if (chosen->p99 - chosen->p1 < needed)
    {
      finish(true,
        "too little motion to fix the flexion axis: flexion spans " +
          number(chosen->p99 - chosen->p1) + " deg (" + number(needed) +
          " needed); keeping the pose-only estimate; " + facts);
      continue;
    }
    const int t = std::string(hj.name).rfind("knee", 0) == 0 ? 1 : 2;
    if (move1)
    {
      sigma[p] = std::max(fit.sigma1Deg, spread1);
      tier[p] = t;
      A[p] = chosen->A1;
      fixed[p] = true;
      how[p] = std::string("gravity + ") + hj.name + " flexion axis";
      residual[p] = fit.rmsResidual;
    }
    if (move2)
    {
      sigma[c] = std::max(fit.sigma2Deg, spread2);
      tier[c] = t;
      A[c] = chosen->A2;
      fixed[c] = true;
      how[c] = std::string("gravity + ") + hj.name + " flexion axis";
      residual[c] = fit.rmsResidual;
    }
    hc.applied = true;
    finish(false, facts);
  }
  if (!tooLittle.empty())
  {
    std::string list;
    for (const auto& j : tooLittle)
    {
      list += (list.empty() ? "" : ", ") + j;
    }
    Warnings.push_back("functional calibration: too little motion to fix the flexion axis at " +
      list + " (see the notes); the pose-only estimate is kept there");
  }

  // Spreads a calibration along the chain: for every link with one side marked and the
  // other not, attempt(known, free) may calibrate the free side (true: it is marked);
  // repeated until nothing changes, so a chain passes it on.
  auto spread =
    [&](std::array<bool, SegmentCount>& mark, const std::function<bool(int, int)>& attempt)
  {
    for (bool changed = true; changed;)
    {
      changed = false;
      for (const auto& link : kLinks)
      {
        const int a = link.first, b = link.second;
        if (Have[a] && Have[b] && mark[a] != mark[b])
        {
          const int known = mark[a] ? a : b, free = mark[a] ? b : a;
          if (attempt(known, free))
          {
            mark[free] = true;
            changed = true;
          }
        }
      }
    }
  };

  // Rigid neighbours: a segment without a hinge that moves with a calibrated neighbour
  // (hand with forearm, foot with shank, head or scapula with thorax) takes the direction of
  // that neighbour's flexion axis through their relative sensor rotation C (Kabsch/SVD of
  // the paired rates, w_free = C^T w_fixed); then gravity fixes the rest. Repeated until
  // nothing changes, so a chain passes it on.
  spread(fixed,
    [&](int known, int free) -> bool
    {
      const VectorsPtr wk = gyroOf(known);
      const VectorsPtr wf = gyroOf(free);
      if (!wk || !wf)
      {
        return false;
      }
      Eigen::Matrix3d W = Eigen::Matrix3d::Zero();
      double rate2 = 0.0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < wk->size(); ++i)
      {
        const Eigen::Vector3d& x = (*wk)[i];
        const Eigen::Vector3d& y = (*wf)[i];
        if (x.allFinite() && y.allFinite() && std::max(x.norm(), y.norm()) >= 0.2)
        {
          W += y * x.transpose();
          rate2 += x.squaredNorm();
          ++n;
        }
      }
      if (n < 100)
      {
        return false;
      }
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(W, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
      D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
      const Eigen::Matrix3d Ct = svd.matrixU() * D * svd.matrixV().transpose(); // y = Ct x
      double err2 = 0.0;
      for (std::size_t i = 0; i < wk->size(); ++i)
      {
        const Eigen::Vector3d& x = (*wk)[i];
        const Eigen::Vector3d& y = (*wf)[i];
        if (x.allFinite() && y.allFinite() && std::max(x.norm(), y.norm()) >= 0.2)
        {
          err2 += (y - Ct * x).squaredNorm();
        }
      }
      const double rel = std::sqrt(err2 / rate2);
      const Eigen::Vector3d sv = svd.singularValues();
      const Eigen::Vector3d zKnown = A[known].transpose() * Eigen::Vector3d::UnitZ();
      // One rotation axis (sv2 << sv1) maps only that axis: the known Z must be it.
      const bool determined =
        sv[1] > 0.1 * sv[0] || std::abs(zKnown.dot(svd.matrixV().col(0))) > 0.9;
      if (rel > 0.25 || !determined)
      {
        return false;
      }
      const Eigen::Vector3d zFree = Ct * zKnown;
      const double tilt = std::asin(std::min(1.0, std::abs(zFree.dot(up[free])))) / kDeg;
      if (tilt > 30.0)
      {
        return false;
      }
      A[free] = rotationAboutYOntoZ(A[free] * zFree) * A[free];
      residual[free] = std::sqrt(err2 / static_cast<double>(n));
      how[free] = "gravity + moves with " + segmentName(static_cast<Segment>(known)) +
        " (rate residual " + number(100.0 * rel) + " %)";
      return true;
    });

  // Shared translation: adjacent segments move through space together, so their
  // low-passed horizontal accelerations (earth frame, gravity removed by the orientation)
  // agree. For a sensor whose turn about its segment is still open, its earth frame
  // (aligned in the pose through the pose-only mounting) is off by a rotation about the
  // vertical by the same angle as the mounting; that angle is the rotation that best maps
  // its accelerations onto a calibrated neighbour's (2-D Procrustes,
  //   delta = arg sum z_n conj(z_s),  z = a_x + i a_y, de-meaned),
  // trusted when the aligned accelerations correlate: rho = |sum z_n conj(z_s)| /
  // sqrt(sum |z_n|^2 sum |z_s|^2) >= 0.8. Only for sensors not sharing an earth frame (the
  // shared case takes every mounting from the pose below), spreading from the calibrated
  // segments along the chain.
  BoundedCache accelCache; // see gyroCache
  auto accelOf = [&](int s) -> VectorsPtr
  {
    if (const VectorsPtr* hit = accelCache.find(s))
    {
      return *hit;
    }
    std::vector<Eigen::Vector3d> out;
    if (const Signal* f = vector3(table, Opt.mapping[s] + "_ACCEL"))
    {
      // Earth-frame specific force in the sensor's own (unaligned) frame, low-passed at
      // 4 Hz (the body's steps; impacts and wobble removed), over the window's rows.
      std::vector<Eigen::Vector3d> all(rows, Eigen::Vector3d::Constant(kNaN));
      for (std::size_t i = 0; i < rows; ++i)
      {
        Eigen::Matrix3d R;
        const Eigen::Vector3d fi = row3(*f, i);
        if (fi.allFinite() && sensorRotation(*ornt[s], i, R))
        {
          all[i] = R * fi;
        }
      }
      all = lowPassVectors(all, fs, 4.0);
      out.reserve(win.size());
      for (std::size_t i : win)
      {
        out.push_back(all[i]);
      }
    }
    return accelCache.insert(s, std::move(out));
  };
  auto translationAngle = [&](int known, int free, double& rho) -> double
  {
    rho = 0.0;
    const VectorsPtr ak = accelOf(known);
    const VectorsPtr af = accelOf(free);
    if (!ak || !af)
    {
      return 0.0;
    }
    // Horizontal parts in the pose-aligned frames G = B0 A R0^T (G is a rotation about
    // the vertical, so it acts on the horizontal part alone).
    const Eigen::Matrix3d Gk = frameOf(known, A[known]), Gf = frameOf(free, A[free]);
    std::vector<std::complex<double>> zk, zf;
    std::complex<double> mk = 0.0, mf = 0.0;
    for (std::size_t i = 0; i < ak->size(); ++i)
    {
      if ((*ak)[i].allFinite() && (*af)[i].allFinite())
      {
        const Eigen::Vector3d hk = Gk * (*ak)[i], hf = Gf * (*af)[i];
        zk.emplace_back(hk.x(), hk.y());
        zf.emplace_back(hf.x(), hf.y());
        mk += zk.back();
        mf += zf.back();
      }
    }
    if (zk.size() < 100)
    {
      return 0.0;
    }
    mk /= static_cast<double>(zk.size());
    mf /= static_cast<double>(zf.size());
    std::complex<double> cross = 0.0;
    double nk = 0.0, nf = 0.0;
    for (std::size_t i = 0; i < zk.size(); ++i)
    {
      const std::complex<double> a = zk[i] - mk, b = zf[i] - mf;
      cross += a * std::conj(b);
      nk += std::norm(a);
      nf += std::norm(b);
    }
    rho = nk > 0.0 && nf > 0.0 ? std::abs(cross) / std::sqrt(nk * nf) : 0.0;
    return std::arg(cross);
  };
  // The pelvis, when the hip fits could not turn it (it hardly rotates: its axis is not
  // observable from its gyroscope) and it shares no earth frame with the calibrated
  // thighs: the turn delta of its pose-only mounting that makes the hips' motion least
  // cross-talking, i.e. minimises the summed variance of ab/adduction and axial rotation of
  // both hips over the functional window (a wrong turn leaks flexion into both; functional
  // calibration by cross-talk, as for the knee in Marin et al. 2003), searched over the
  // circle (2 deg, then 0.2 deg). The cost is the same at delta + 180 deg (both angles flip
  // sign); of the two, the one with the more positive hip flexion (hips flex more than
  // they extend). Trusted when the minimum is at most half the cost's median over the
  // circle (the motion decides) and the flexion medians differ by 5 deg.
  if (Have[Pelvis] && !fixed[Pelvis])
  {
    std::vector<int> thighs;
    for (int t : { static_cast<int>(ThighLeft), static_cast<int>(ThighRight) })
    {
      if (Have[t] && fixed[t])
      {
        thighs.push_back(t);
      }
    }
    // Rows with every sensor valid: pelvis and thigh rotations once.
    struct HipRow
    {
      Eigen::Matrix3d Rp;
      std::vector<Eigen::Matrix3d> thigh; // segment-to-earth, aligned
    };
    std::vector<HipRow> hipRows;
    for (std::size_t i : check)
    {
      HipRow r;
      bool ok = !thighs.empty() && sensorRotation(*ornt[Pelvis], i, r.Rp);
      for (int t : thighs)
      {
        Eigen::Matrix3d Rt;
        ok = ok && sensorRotation(*ornt[t], i, Rt);
        if (ok)
        {
          r.thigh.push_back(frameOf(t, A[t]) * Rt * A[t].transpose());
        }
      }
      if (ok)
      {
        hipRows.push_back(std::move(r));
      }
    }
    auto hipAngles = [&](double delta, std::vector<Eigen::Vector3d>* out) -> double
    {
      const Eigen::Matrix3d Ap = rotY(delta) * A[Pelvis];
      const Eigen::Matrix3d Gp = frameOf(Pelvis, Ap);
      double cost = 0.0;
      for (std::size_t k = 0; k < thighs.size(); ++k)
      {
        const JointDefinition& jd =
          jointDefinition(thighs[k] == ThighLeft ? "hip_left" : "hip_right");
        Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
        for (const auto& r : hipRows)
        {
          const Eigen::Vector3d ang = jointAnglesDeg(jd, Gp * r.Rp * Ap.transpose(), r.thigh[k]);
          sum += ang;
          sum2 += ang.cwiseProduct(ang);
          if (out)
          {
            out->push_back(ang);
          }
        }
        const double n = static_cast<double>(hipRows.size());
        const Eigen::Vector3d var = sum2 / n - (sum / n).cwiseProduct(sum / n);
        cost += var[1] + var[2];
      }
      return cost;
    };
    if (hipRows.size() >= 100)
    {
      std::vector<double> costs;
      double bestCost = std::numeric_limits<double>::infinity(), bestDelta = 0.0;
      for (int k = 0; k < 180; ++k)
      {
        const double d = k * 2.0 * kDeg;
        costs.push_back(hipAngles(d, nullptr));
        if (costs.back() < bestCost)
        {
          bestCost = costs.back();
          bestDelta = d;
        }
      }
      for (int k = -10; k <= 10; ++k)
      {
        const double d = bestDelta + k * 0.2 * kDeg;
        const double c = hipAngles(d, nullptr);
        if (c < bestCost)
        {
          bestCost = c;
          bestDelta = d;
        }
      }
      const double medianCost = percentile(costs, 50.0);
      std::vector<Eigen::Vector3d> angA, angB;
      hipAngles(bestDelta, &angA);
      hipAngles(bestDelta + M_PI, &angB);
      std::vector<double> flexA, flexB;
      for (const auto& v : angA)
      {
        flexA.push_back(v[0]);
      }
      for (const auto& v : angB)
      {
        flexB.push_back(v[0]);
      }
      const double mA = percentile(flexA, 50.0), mB = percentile(flexB, 50.0);
      const double delta = mA >= mB ? bestDelta : bestDelta + M_PI;
      const std::string facts = "hip cross-talk " + number(std::sqrt(bestCost)) +
        " deg RMS at the best turn, median over the circle " + number(std::sqrt(medianCost)) +
        " deg; hip flexion median " + number(std::max(mA, mB)) + " deg, " +
        number(std::min(mA, mB)) + " the other way";
      if (bestCost <= 0.5 * medianCost && std::abs(mA - mB) >= 5.0)
      {
        A[Pelvis] = rotY(delta) * A[Pelvis];
        fixed[Pelvis] = true;
        how[Pelvis] = "gravity + the hips' least cross-talk (" + facts + ")";
      }
      else
      {
        Notes.push_back("segment pelvis: the hips' motion does not fix its turn (" + facts + ")");
      }
    }
  }
  // Else the walking direction: the pelvis accelerates mostly forward and back (in gait
  // and sit-to-stand; the real qmt recording's pelvis: 3.5 times the variance across in
  // its walk), so the principal axis of its low-passed specific force in the plane across
  // its long axis (sensor axes, so turns in the room do not matter) is its X; trusted
  // when that variance is at least twice the other's. Of +-X, the one with the more
  // positive hip flexion, by 5 deg.
  if (Have[Pelvis] && !fixed[Pelvis] && (fixed[ThighLeft] || fixed[ThighRight]))
  {
    if (const Signal* f = vector3(table, Opt.mapping[Pelvis] + "_ACCEL"))
    {
      std::vector<Eigen::Vector3d> all(rows);
      for (std::size_t i = 0; i < rows; ++i)
      {
        all[i] = row3(*f, i);
      }
      all = lowPassVectors(all, fs, 4.0);
      const Eigen::Vector3d u = up[Pelvis].normalized();
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      std::vector<Eigen::Vector3d> h;
      for (std::size_t i : win)
      {
        if (all[i].allFinite())
        {
          h.push_back(all[i] - all[i].dot(u) * u);
          mean += h.back();
        }
      }
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      if (!h.empty())
      {
        mean /= static_cast<double>(h.size());
        for (const auto& v : h)
        {
          C += (v - mean) * (v - mean).transpose();
        }
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C); // ascending; [0] ~ 0 along u
      const double ratio =
        eig.eigenvalues()[1] > 0.0 ? eig.eigenvalues()[2] / eig.eigenvalues()[1] : 0.0;
      if (h.size() >= 100 && ratio >= 2.0)
      {
        const Eigen::Vector3d x = eig.eigenvectors().col(2);
        double best = -1e9, other = -1e9;
        Eigen::Matrix3d bestA = A[Pelvis];
        for (double sign : { 1.0, -1.0 })
        {
          // X = sign x, Y = u, so Z = X x Y.
          const Eigen::Vector3d z = (sign * x).cross(u);
          const Eigen::Matrix3d Ap = rotationAboutYOntoZ(A[Pelvis] * z) * A[Pelvis];
          const Eigen::Matrix3d Gp = frameOf(Pelvis, Ap);
          std::vector<double> flex;
          for (int t : { static_cast<int>(ThighLeft), static_cast<int>(ThighRight) })
          {
            if (!Have[t] || !fixed[t])
            {
              continue;
            }
            const JointDefinition& jd = jointDefinition(t == ThighLeft ? "hip_left" : "hip_right");
            const Eigen::Matrix3d Gt = frameOf(t, A[t]);
            for (std::size_t i : check)
            {
              Eigen::Matrix3d Rp, Rt;
              if (sensorRotation(*ornt[Pelvis], i, Rp) && sensorRotation(*ornt[t], i, Rt))
              {
                flex.push_back(
                  jointAnglesDeg(jd, Gp * Rp * Ap.transpose(), Gt * Rt * A[t].transpose())[0]);
              }
            }
          }
          const double med = percentile(flex, 50.0);
          if (med > best)
          {
            other = best;
            best = med;
            bestA = Ap;
          }
          else
          {
            other = std::max(other, med);
          }
        }
        const std::string facts = "forward-back acceleration variance " + number(ratio) +
          " times the sideways; hip flexion median " + number(best) + " deg, " + number(other) +
          " the other way";
        if (std::isfinite(best) && best - other >= 5.0)
        {
          A[Pelvis] = bestA;
          fixed[Pelvis] = true;
          how[Pelvis] = "gravity + walking direction (" + facts + ")";
        }
        else
        {
          Notes.push_back(
            "segment pelvis: the walking direction leaves the sign open (" + facts + ")");
        }
      }
      else if (h.size() >= 100)
      {
        Notes.push_back("segment pelvis: no walking direction (forward-back acceleration "
                        "variance only " +
          number(ratio) + " times the sideways, 2 needed)");
      }
    }
  }

  spread(fixed,
    [&](int known, int free) -> bool
    {
      double rho = 0.0;
      const double delta = translationAngle(known, free, rho);
      if (rho < 0.8)
      {
        if (rho > 0.0)
        {
          Notes.push_back("segment " + segmentName(static_cast<Segment>(free)) +
            ": its accelerations correlate with " + segmentName(static_cast<Segment>(known)) +
            "'s by rho " + number(rho) + " only (0.8 needed)");
        }
        return false;
      }
      // G' = Rz(delta) G  <=>  A' = rotY(delta) A (B0 maps the segment's Y to earth z).
      A[free] = rotY(delta) * A[free];
      how[free] = "gravity + accelerations shared with " +
        segmentName(static_cast<Segment>(known)) + " (rho " + number(rho) + ", turned " +
        number(delta / kDeg) + " deg)";
      return true;
    });

  // A trunk left open: the thorax (and through it head and scapulae) still turned to
  // translate with the pelvis, so the trunk's segments agree with each other and only
  // their common turn stays open (it shows only as much as the trunk rotates).
  std::array<bool, SegmentCount> relative{};
  if (Have[Pelvis] && !fixed[Pelvis])
  {
    relative[Pelvis] = true;
    spread(relative,
      [&](int known, int free) -> bool
      {
        if (fixed[known] || fixed[free])
        {
          return false;
        }
        double rho = 0.0;
        const double delta = translationAngle(known, free, rho);
        if (rho >= 0.8)
        {
          A[free] = rotY(delta) * A[free];
          how[free] = "gravity + accelerations shared with " +
            segmentName(static_cast<Segment>(known)) + " (rho " + number(rho) + ", turned " +
            number(delta / kDeg) + " deg), whose turn is open";
          return true;
        }
        return false;
      });
  }

  // Shared earth frame? Each fixed segment's frame in the pose, in its sensor's earth
  // frame, has a heading; with magnetometers (one earth frame) they agree.
  std::vector<int> fixedSegs;
  std::vector<double> headings;
  for (int s = 0; s < SegmentCount; ++s)
  {
    const bool own = std::find(Opt.ownHeadingPoints.begin(), Opt.ownHeadingPoints.end(),
                       Opt.mapping[s]) != Opt.ownHeadingPoints.end();
    if (Have[s] && fixed[s] && !own)
    {
      fixedSegs.push_back(s);
      headings.push_back(headingOf(R0[s] * A[s].transpose() * B0.transpose()));
    }
  }
  // The largest group within 10 deg of one of them.
  std::size_t bestCount = 0;
  double bestMean = agreeingGroup(headings, 10.0 * kDeg, bestCount);
  Shared = bestCount >= 2 && 2 * bestCount > headings.size();
  if (Shared)
  {
    // The facing from the most reliable tier present: the mean of its members within
    // 10 deg of their circular median (a knee's axis before an elbow's, whose carrying
    // angle and arm swing turn it by several degrees).
    int bestTier = 3;
    for (int s : fixedSegs)
    {
      bestTier = std::min(bestTier, tier[s]);
    }
    std::vector<double> hs;
    for (std::size_t k = 0; k < fixedSegs.size(); ++k)
    {
      if (tier[fixedSegs[k]] == bestTier)
      {
        hs.push_back(headings[k]);
      }
    }
    // Circular median: the member with the least summed angular distance to the others.
    double median = hs.front(), bestSum = std::numeric_limits<double>::infinity();
    for (double h : hs)
    {
      double sum = 0.0;
      for (double g : hs)
      {
        sum += std::abs(std::remainder(g - h, 2.0 * M_PI));
      }
      if (sum < bestSum)
      {
        bestSum = sum;
        median = h;
      }
    }
    double sx = 0.0, sy = 0.0;
    for (double g : hs)
    {
      if (std::abs(std::remainder(g - median, 2.0 * M_PI)) <= 10.0 * kDeg)
      {
        sx += std::cos(g);
        sy += std::sin(g);
      }
    }
    bestMean = std::atan2(sy, sx);
  }
  bool nominalFacing = false;
  if (fixedSegs.empty())
  {
    // No axis fitted at all (a trial without joint motion): the sensors' pose headings
    // under their nominal placement; when most agree (worn the thesis's way, one earth
    // frame) that is the facing, as the N-pose calibration estimates it.
    std::vector<double> nominalHeadings;
    for (int s = 0; s < SegmentCount; ++s)
    {
      if (Have[s])
      {
        nominalHeadings.push_back(headingOf(R0[s] * A[s].transpose() * B0.transpose()));
      }
    }
    bestMean = agreeingGroup(nominalHeadings, 10.0 * kDeg, bestCount);
    Shared = nominalFacing = bestCount >= 2 && 2 * bestCount > nominalHeadings.size();
    if (nominalFacing)
    {
      Notes.push_back("functional calibration: no axis fitted; " + std::to_string(bestCount) +
        " of " + std::to_string(nominalHeadings.size()) +
        " sensors agree on the facing under the thesis's nominal placement (within 10 deg), "
        "so they are taken to share one earth frame");
    }
  }
  if (std::isfinite(Opt.referenceHeadingDeg))
  {
    HeadingDeg = Opt.referenceHeadingDeg;
  }
  else
  {
    // headingOf is counter-clockwise about up; the facing is clockwise from North.
    HeadingDeg = Shared ? -bestMean / kDeg : 0.0;
  }
  const Eigen::Matrix3d B = bodyFrame(HeadingDeg);
  std::vector<std::string> undetermined;
  for (int s = 0; s < SegmentCount; ++s)
  {
    if (!Have[s])
    {
      continue;
    }
    const double dev = fixed[s]
      ? std::remainder(headingOf(R0[s] * A[s].transpose() * B.transpose()), 2.0 * M_PI) / kDeg
      : 0.0;
    const bool own = std::find(Opt.ownHeadingPoints.begin(), Opt.ownHeadingPoints.end(),
                       Opt.mapping[s]) != Opt.ownHeadingPoints.end();
    if (Shared && own && fixed[s])
    {
      // Declared outside the shared frame (e.g. a foot whose magnetometer the fusion did
      // not use): its fitted mounting stands.
      how[s] += "; own earth frame (its facing is " + number(dev) + " deg from the others')";
      continue;
    }
    if (Shared && !own)
    {
      // One earth frame: in the pose every segment equals the body frame, so the pose
      // gives each mounting exactly, A = B^T R0 (N-pose), once the facing is known; the
      // fitted axes served to find the facing. Their disagreement with it is reported.
      if (fixed[s])
      {
        how[s] += " gave a facing " + number(dev) + " deg from the body's";
      }
      else
      {
        how[s] = "gravity";
      }
      how[s] += "; mounting from the pose in the shared earth frame";
      A[s] = B.transpose() * R0[s];
      continue;
    }
    if (fixed[s])
    {
      continue;
    }
    if (!relative[s] || s == Pelvis)
    {
      how[s] = "gravity only; turn about the long axis assumed nominal";
    }
    // A sensor carrying several segments (the sternum: thorax and both scapulae) is named once.
    if (std::find(undetermined.begin(), undetermined.end(), Opt.mapping[s]) == undetermined.end())
    {
      undetermined.push_back(Opt.mapping[s]);
    }
  }
  // Fitted turns that stand (no shared frame replaced them) but are uncertain.
  std::string uncertain;
  for (int s = 0; s < SegmentCount; ++s)
  {
    const bool replaced = Shared &&
      std::find(Opt.ownHeadingPoints.begin(), Opt.ownHeadingPoints.end(), Opt.mapping[s]) ==
        Opt.ownHeadingPoints.end();
    if (Have[s] && fixed[s] && !replaced && std::isfinite(sigma[s]) && sigma[s] > 2.0)
    {
      uncertain +=
        (uncertain.empty() ? "'" : ", '") + Opt.mapping[s] + "' (+-" + number(sigma[s]) + " deg)";
    }
  }
  if (!uncertain.empty())
  {
    Warnings.push_back("functional calibration: the turn on its segment is uncertain for " +
      uncertain +
      ": the flexion that fixed it was little or noisy (see the notes); more "
      "functional movement (walking, flexing the joint) makes it precise");
  }
  if (!undetermined.empty())
  {
    std::string list;
    for (const auto& u : undetermined)
    {
      list += (list.empty() ? "'" : ", '") + u + "'";
    }
    Warnings.push_back("functional calibration: the turn about the segment's long axis of " + list +
      " is not determined by the data (no flexion of an adjacent hinge in " + windowText +
      (Opt.referencePose == ReferencePose::TPose
          ? std::string(" the T-pose can use (the elbows' axis is vertical in it)")
          : std::string()) +
      (fixedSegs.empty() ? std::string()
                         : std::string(", and the calibrated sensors share no earth frame")) +
      "): the thesis's nominal placement is assumed there" +
      (Opt.referencePose == ReferencePose::TPose
          ? std::string("; an N-pose reference, or magnetometers, determines it")
          : std::string()));
  }
  for (int s = 0; s < SegmentCount; ++s)
  {
    OwnFrame[s] = Have[s] &&
      (!Shared ||
        std::find(Opt.ownHeadingPoints.begin(), Opt.ownHeadingPoints.end(), Opt.mapping[s]) !=
          Opt.ownHeadingPoints.end());
  }
  for (auto& cal : Calibration)
  {
    const int s = cal.segment;
    cal.sensorToSegment = A[s];
    // Every segment equals the body frame in the pose (aligns each sensor's earth frame;
    // a rotation about the vertical, near identity for a shared frame).
    cal.frameCorrection = B * A[s] * R0[s].transpose();
    cal.method = how[s];
    cal.fitResidualRadS = residual[s];
    Notes.push_back("segment " + segmentName(cal.segment) + " ('" + cal.point + "'): " + how[s]);
  }
}

} // namespace skeleton
} // namespace imu

namespace imu
{
namespace skeleton
{
// JOINT HEADING CORRECTION (Options::jointHeadingCorrection). A sensor fused without a
// magnetometer has its own heading, aligned to the body in the pose but drifting after
// it (gyroscope bias about the vertical). At a hinge the flexion axes of the two segments
// coincide, so their earth-frame directions a_p = R_p e_Z, a_c = R_c e_Z agree; a heading
// offset d of the child's frame turns a_c's horizontal part by d. Per row
//   z(t) = (a_p,h . a_c,h, (a_c,h x a_p,h)_z) (complex number, |a_p,h| |a_c,h| weighted),
// averaged over a centred 4 s window (the drift is slow; the joint's own axial rotation
// in gait oscillates within a stride and averages out), gives d(t) = arg(mean z); the
// child's rows are turned by Rz(d(t)) (in the order knee, ankle, elbow, so a foot follows
// its corrected shank). The same idea as the joint-based heading correction for 1-DoF
// joints of Laidig, Lehmann, Begin and Seel (2019), here batch and smoothed, not their
// estimator. Where the axis is vertical for the whole window (no weight) the nearest
// estimate is kept. Only for child segments in their own frame, parent calibrated.
void Skeleton::correctJointHeadings()
{
  const std::size_t rows = Time.size();
  if (rows < 2)
  {
    return;
  }
  const std::pair<Segment, Segment> hinges[] = { { ThighLeft, ShankLeft },
    { ThighRight, ShankRight }, { ShankLeft, FootLeft }, { ShankRight, FootRight },
    { UpperArmLeft, ForearmLeft }, { UpperArmRight, ForearmRight } };
  const double fs = static_cast<double>(rows - 1) / (Time.back() - Time.front());
  const std::size_t half = static_cast<std::size_t>(std::max(1.0, 2.0 * fs));
  for (const auto& h : hinges)
  {
    const int p = h.first, c = h.second;
    if (!Have[p] || !Have[c] || !OwnFrame[c])
    {
      continue;
    }
    std::vector<std::complex<double>> z(rows, 0.0);
    for (std::size_t i = 0; i < rows; ++i)
    {
      Eigen::Quaterniond qp, qc;
      if (rowQuaternion(i, p, qp) && rowQuaternion(i, c, qc))
      {
        const Eigen::Vector3d ap = qp * Eigen::Vector3d::UnitZ();
        const Eigen::Vector3d ac = qc * Eigen::Vector3d::UnitZ();
        z[i] = std::complex<double>(
          ap.x() * ac.x() + ap.y() * ac.y(), ac.x() * ap.y() - ac.y() * ap.x());
      }
    }
    // Centred moving sums (prefix sums).
    std::vector<std::complex<double>> prefix(rows + 1, 0.0);
    for (std::size_t i = 0; i < rows; ++i)
    {
      prefix[i + 1] = prefix[i] + z[i];
    }
    double worst = 0.0, sum = 0.0;
    std::size_t n = 0;
    double last = 0.0;
    std::vector<double> d(rows, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0; i < rows; ++i)
    {
      const std::size_t a = i > half ? i - half : 0, b = std::min(rows, i + half + 1);
      const std::complex<double> m = prefix[b] - prefix[a];
      if (std::abs(m) > 1e-3 * static_cast<double>(b - a))
      {
        last = std::arg(m);
      }
      d[i] = last;
    }
    for (std::size_t i = 0; i < rows; ++i)
    {
      Eigen::Quaterniond qc;
      if (!rowQuaternion(i, c, qc))
      {
        continue;
      }
      worst = std::max(worst, std::abs(d[i]));
      sum += std::abs(d[i]);
      ++n;
    }
    HeadingTurn[c] = std::move(d); // rowQuaternion turns segment c's rows by it from now on
    Notes.push_back("joint heading correction: " + segmentName(static_cast<Segment>(c)) +
      " follows " + segmentName(static_cast<Segment>(p)) + "'s flexion axis, turned by " +
      number(n ? sum / static_cast<double>(n) / kDeg : 0.0) + " deg on average, at most " +
      number(worst / kDeg) + " deg");
  }
}

} // namespace skeleton
} // namespace imu
