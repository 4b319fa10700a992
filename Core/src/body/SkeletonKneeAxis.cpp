// SPDX-License-Identifier: BSD-3-Clause
// The skeleton's functional knee-axis calibration (Skeleton::calibrateKneeAxes,
// Options::functionalKneeAxis in imu/body/Skeleton.h): per leg the knee's
// hinge axis fitted from the thigh and shank gyroscopes (imu/body/KneeAxis.h)
// over the calibration window, and the shank's mounting turned about its long
// axis so the knee flexes about that axis.
#include "imu/base/Constants.h"
#include "imu/body/Skeleton.h"
#include "SkeletonDetail.h"

#include "imu/base/Text.h"
#include "imu/body/BodyRotation.h"
#include "imu/body/KneeAxis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace imu
{
namespace skeleton
{
using namespace imu::body;

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();

using imu::text::number;
} // namespace

using namespace imu::skeleton::detail;

void Skeleton::calibrateKneeAxes(const SignalTable& table,
  const std::array<const Signal*, SegmentCount>& ornt,
  const std::array<Eigen::Matrix3d, SegmentCount>& R0, const Eigen::Matrix3d& B, std::size_t r0,
  std::size_t r1)
{
  const std::size_t rows = Time.size();
  const bool hasStart = std::isfinite(Opt.kneeAxisStart), hasEnd = std::isfinite(Opt.kneeAxisEnd);
  if (hasStart != hasEnd || (hasStart && !(Opt.kneeAxisEnd > Opt.kneeAxisStart)))
  {
    throw SkeletonError("KneeAxisWindow [" + number(Opt.kneeAxisStart) + ", " +
      number(Opt.kneeAxisEnd) +
      "] s: give both ends, end after start (or neither: every row outside the reference window)");
  }
  if (!(Opt.kneeAxisLowPassHz >= 0.0))
  {
    throw SkeletonError(
      "knee-axis low-pass cutoff must be >= 0 Hz, got " + number(Opt.kneeAxisLowPassHz));
  }
  if (!(Opt.kneeAxisMinRangeDeg >= 0.0))
  {
    throw SkeletonError(
      "knee-axis minimum flexion range must be >= 0 deg, got " + number(Opt.kneeAxisMinRangeDeg));
  }
  // Window rows, thinned evenly to at most 20000 for the sign and range checks.
  std::vector<std::size_t> win, check;
  functionalWindowRows(
    Time, hasStart, Opt.kneeAxisStart, Opt.kneeAxisEnd, r0, r1, 20000, win, check);
  auto calibrationOf = [this](Segment s) -> SegmentCalibration*
  {
    for (auto& c : Calibration)
    {
      if (c.segment == s)
      {
        return &c;
      }
    }
    return nullptr;
  };
  const std::string windowText = hasStart
    ? "[" + number(Opt.kneeAxisStart) + ", " + number(Opt.kneeAxisEnd) + "] s"
    : std::string(Opt.mounting == Mounting::Thesis ? "the whole trial"
                                                   : "the trial outside the ReferenceWindow");

  for (int k = 0; k < 2; ++k)
  {
    const Segment th = static_cast<Segment>(ThighLeft + k),
                  sh = static_cast<Segment>(ShankLeft + k);
    const std::string leg = k == 0 ? "left" : "right";
    KneeAxisCalibration kc;
    kc.side = k == 0 ? -1 : 1;
    auto finish = [&](bool problem, const std::string& text)
    {
      kc.message = "knee axis " + leg + ": " + text;
      (problem ? Warnings : Notes).push_back(kc.message);
      KneeAxes.push_back(kc);
    };
    SegmentCalibration* c1 = Have[th] ? calibrationOf(th) : nullptr;
    SegmentCalibration* c2 = Have[sh] ? calibrationOf(sh) : nullptr;
    if (!c1 || !c2)
    {
      finish(true, "thigh_" + leg + " or shank_" + leg + " has no sensor: not calibrated");
      continue;
    }
    const Signal* g1 = vector3(table, c1->point + "_GYRO");
    const Signal* g2 = vector3(table, c2->point + "_GYRO");
    if (!g1 || !g2)
    {
      finish(
        true, "no 3-component '" + (g1 ? c2->point : c1->point) + "_GYRO' array: mounting kept");
      continue;
    }
    // Low-passed over the whole trial (runs of finite samples), then the window's rows.
    std::vector<Eigen::Vector3d> all1(rows), all2(rows);
    for (std::size_t i = 0; i < rows; ++i)
    {
      all1[i] = row3(*g1, i);
      all2[i] = row3(*g2, i);
    }
    const double fs = rows > 1 ? static_cast<double>(rows - 1) / (Time.back() - Time.front()) : 0.0;
    all1 = lowPassVectors(all1, fs, Opt.kneeAxisLowPassHz);
    all2 = lowPassVectors(all2, fs, Opt.kneeAxisLowPassHz);
    std::vector<Eigen::Vector3d> w1, w2;
    w1.reserve(win.size());
    w2.reserve(win.size());
    for (std::size_t i : win)
    {
      w1.push_back(all1[i]);
      w2.push_back(all2[i]);
    }
    const HingeAxisFit fit = fitHingeAxes(w1, w2);
    kc.samples = fit.samples;
    kc.rmsResidualRadS = fit.rmsResidual;
    kc.rmsRateRadS = fit.rmsRate;
    if (!fit.ok || fit.samples < 100)
    {
      finish(true,
        "too little knee motion in " + windowText + ": " + std::to_string(fit.samples) +
          " samples with an angular rate of at least 0.2 rad/s (100 needed); mounting kept");
      continue;
    }
    // j1 from the thigh's trusted mounting: segment +Z (right on both sides).
    Eigen::Vector3d j1 = fit.j1;
    if ((c1->sensorToSegment * j1).z() < 0.0)
    {
      j1 = -j1;
    }
    const Eigen::Vector3d j2 = fit.j2;
    kc.thighAxis = j1;
    kc.thighAxisInSegment = c1->sensorToSegment * j1;
    // The two candidates: j2 or -j2 onto segment +Z.
    double alpha = 0.0;
    const Eigen::Matrix3d plusA =
      rotationAboutYOntoZ(c2->sensorToSegment * j2, &alpha) * c2->sensorToSegment;
    const Eigen::Matrix3d minusA = rotY(M_PI) * plusA;
    const bool perSensor = Opt.mounting == Mounting::NPosePerSensorHeading;
    auto frameFor = [&](const Eigen::Matrix3d& A) -> Eigen::Matrix3d
    { return perSensor ? Eigen::Matrix3d(B * A * R0[sh].transpose()) : c2->frameCorrection; };
    const Eigen::Matrix3d plusG = frameFor(plusA), minusG = frameFor(minusA);
    const JointDefinition& knee = jointDefinition("knee_" + leg);
    std::vector<double> flexPlus, flexMinus;
    double axisDot = 0.0;
    // Horizontal specific force in the (corrected) common frame, for the
    // per-sensor-heading sign rule: sums for a de-meaned correlation.
    const Signal* f1 = vector3(table, c1->point + "_ACCEL");
    const Signal* f2 = vector3(table, c2->point + "_ACCEL");
    Eigen::Vector2d s1 = Eigen::Vector2d::Zero(), s2 = Eigen::Vector2d::Zero();
    double s11 = 0.0, s22 = 0.0, s12 = 0.0;
    std::size_t nAcc = 0;
    for (std::size_t i : check)
    {
      Eigen::Matrix3d Rs1, Rs2;
      if (!sensorRotation(*ornt[th], i, Rs1) || !sensorRotation(*ornt[sh], i, Rs2))
      {
        continue;
      }
      const Eigen::Matrix3d thigh = c1->frameCorrection * Rs1 * c1->sensorToSegment.transpose();
      flexPlus.push_back(jointAnglesDeg(knee, thigh, plusG * Rs2 * plusA.transpose())[0]);
      flexMinus.push_back(jointAnglesDeg(knee, thigh, minusG * Rs2 * minusA.transpose())[0]);
      axisDot += (Rs1 * j1).dot(Rs2 * j2);
      if (f1 && f2)
      {
        const Eigen::Vector3d a1 = row3(*f1, i), a2 = row3(*f2, i);
        if (a1.allFinite() && a2.allFinite())
        {
          const Eigen::Vector2d h1 = (c1->frameCorrection * Rs1 * a1).head<2>();
          const Eigen::Vector2d h2 = (plusG * Rs2 * a2).head<2>();
          s1 += h1;
          s2 += h2;
          s11 += h1.squaredNorm();
          s22 += h2.squaredNorm();
          s12 += h1.dot(h2);
          ++nAcc;
        }
      }
    }
    if (flexPlus.empty())
    {
      finish(true, "no valid thigh and shank orientations in " + windowText + ": mounting kept");
      continue;
    }
    const double pP5 = percentile(flexPlus, 5.0), pP95 = percentile(flexPlus, 95.0);
    const double mP5 = percentile(flexMinus, 5.0), mP95 = percentile(flexMinus, 95.0);
    bool plus = true;
    if (!perSensor)
    {
      plus = axisDot >= 0.0;
      kc.signRule = "earth-frame axes";
    }
    else
    {
      double rho = kNaN;
      if (nAcc > 10)
      {
        const double n = static_cast<double>(nAcc);
        const double c11 = s11 - s1.squaredNorm() / n, c22 = s22 - s2.squaredNorm() / n;
        const double c12 = s12 - s1.dot(s2) / n;
        rho = c11 > 0.0 && c22 > 0.0 ? c12 / std::sqrt(c11 * c22) : kNaN;
      }
      kc.accelCorrelation = rho;
      if (std::isfinite(rho) && std::abs(rho) >= 0.1)
      {
        plus = rho > 0.0;
        kc.signRule = "acceleration";
      }
      else
      {
        plus = pP5 >= mP5;
        kc.signRule = "hyperextension prior";
      }
    }
    if (!plus)
    {
      kc.accelCorrelation = -kc.accelCorrelation; // of the chosen sign
    }
    kc.shankAxis = plus ? j2 : Eigen::Vector3d(-j2);
    kc.flexionP5 = plus ? pP5 : mP5;
    kc.flexionP95 = plus ? pP95 : mP95;
    kc.otherSignP5 = plus ? mP5 : pP5;
    kc.otherSignP95 = plus ? mP95 : pP95;
    double rot = alpha / kDeg + (plus ? 0.0 : 180.0);
    rot = std::remainder(rot, 360.0);
    kc.rotationDeg = rot;
    auto axisText = [](const Eigen::Vector3d& v)
    { return "(" + number(v.x()) + ", " + number(v.y()) + ", " + number(v.z()) + ")"; };
    const std::string facts = "fit over " + windowText + " (" + std::to_string(fit.samples) +
      " samples, residual " + number(fit.rmsResidual) + " rad/s of RMS rate " +
      number(fit.rmsRate) + " rad/s): thigh axis " + axisText(j1) +
      " in sensor axes = " + axisText(kc.thighAxisInSegment) + " in segment axes, shank axis " +
      axisText(kc.shankAxis) + "; sign by " + kc.signRule +
      (kc.signRule == "acceleration" ? " (rho " + number(kc.accelCorrelation) + ")"
                                     : std::string()) +
      "; flexion 5th-95th percentile " + number(kc.flexionP5) + " to " + number(kc.flexionP95) +
      " deg (other sign " + number(kc.otherSignP5) + " to " + number(kc.otherSignP95) + ")";
    if (kc.flexionP95 - kc.flexionP5 < Opt.kneeAxisMinRangeDeg)
    {
      finish(true,
        "too little knee motion: flexion spans " + number(kc.flexionP95 - kc.flexionP5) + " deg (" +
          number(Opt.kneeAxisMinRangeDeg) + " needed); mounting kept; " + facts);
      continue;
    }
    c2->sensorToSegment = plus ? plusA : minusA;
    c2->frameCorrection = plus ? plusG : minusG;
    kc.applied = true;
    finish(false,
      "shank mounting turned " + number(kc.rotationDeg) + " deg about its long axis; " + facts);
  }
}

} // namespace skeleton
} // namespace imu
