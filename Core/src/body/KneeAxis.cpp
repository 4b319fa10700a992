// SPDX-License-Identifier: BSD-3-Clause
#include "imu/body/KneeAxis.h"

#include "imu/body/BodyRotation.h"
#include "imu/conditioning/Butterworth.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace imu
{
namespace skeleton
{
namespace
{
Eigen::Vector3d unitFromAngles(double p, double a)
{
  return { std::cos(p) * std::cos(a), std::cos(p) * std::sin(a), std::sin(p) };
}

/// |w x j| and its gradient with respect to j (unconstrained) for unit j.
double crossNorm(const Eigen::Vector3d& w, const Eigen::Vector3d& j, Eigen::Vector3d& grad)
{
  const double ww = w.squaredNorm();
  const double wj = w.dot(j);
  const double n2 = std::max(0.0, ww - wj * wj);
  const double n = std::sqrt(n2);
  // At w parallel to j the norm has a kink: a zero (sub)gradient is valid.
  grad = n > 1e-12 ? Eigen::Vector3d((ww * j - wj * w) / n) : Eigen::Vector3d::Zero();
  return n;
}

/// Residuals e and their Jacobian (rows: samples; columns p1, a1, p2, a2).
double evaluate(const std::vector<Eigen::Vector3d>& w1, const std::vector<Eigen::Vector3d>& w2,
  const Eigen::Vector4d& x, Eigen::VectorXd* e, Eigen::MatrixXd* J)
{
  const Eigen::Vector3d j1 = unitFromAngles(x[0], x[1]);
  const Eigen::Vector3d j2 = unitFromAngles(x[2], x[3]);
  // Derivatives of the unit vectors with respect to their two angles.
  const Eigen::Vector3d dj1p(
    -std::sin(x[0]) * std::cos(x[1]), -std::sin(x[0]) * std::sin(x[1]), std::cos(x[0]));
  const Eigen::Vector3d dj1a(
    -std::cos(x[0]) * std::sin(x[1]), std::cos(x[0]) * std::cos(x[1]), 0.0);
  const Eigen::Vector3d dj2p(
    -std::sin(x[2]) * std::cos(x[3]), -std::sin(x[2]) * std::sin(x[3]), std::cos(x[2]));
  const Eigen::Vector3d dj2a(
    -std::cos(x[2]) * std::sin(x[3]), std::cos(x[2]) * std::cos(x[3]), 0.0);
  double cost = 0.0;
  for (std::size_t k = 0; k < w1.size(); ++k)
  {
    Eigen::Vector3d g1, g2;
    const double r = crossNorm(w1[k], j1, g1) - crossNorm(w2[k], j2, g2);
    cost += r * r;
    if (e)
    {
      (*e)[static_cast<Eigen::Index>(k)] = r;
    }
    if (J)
    {
      const auto row = static_cast<Eigen::Index>(k);
      (*J)(row, 0) = g1.dot(dj1p);
      (*J)(row, 1) = g1.dot(dj1a);
      (*J)(row, 2) = -g2.dot(dj2p);
      (*J)(row, 3) = -g2.dot(dj2a);
    }
  }
  return cost;
}

/// Levenberg-Marquardt from x (Marquardt's scaling by diag(J^T J)).
double levenbergMarquardt(const std::vector<Eigen::Vector3d>& w1,
  const std::vector<Eigen::Vector3d>& w2, Eigen::Vector4d& x)
{
  const auto n = static_cast<Eigen::Index>(w1.size());
  Eigen::VectorXd e(n);
  Eigen::MatrixXd J(n, 4);
  double cost = evaluate(w1, w2, x, &e, &J);
  double lambda = 1e-3;
  for (int it = 0; it < 200; ++it)
  {
    const Eigen::Matrix4d H = J.transpose() * J;
    const Eigen::Vector4d g = J.transpose() * e;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries)
    {
      Eigen::Matrix4d A = H;
      for (int i = 0; i < 4; ++i)
      {
        A(i, i) += lambda * std::max(H(i, i), 1e-12);
      }
      const Eigen::Vector4d step = A.ldlt().solve(-g);
      if (!step.allFinite())
      {
        lambda *= 10.0;
        continue;
      }
      const Eigen::Vector4d xn = x + step;
      const double cn = evaluate(w1, w2, xn, nullptr, nullptr);
      if (cn < cost)
      {
        const double gain = cost - cn;
        x = xn;
        cost = evaluate(w1, w2, x, &e, &J);
        lambda = std::max(lambda / 3.0, 1e-12);
        improved = true;
        if (step.norm() < 1e-10 || gain < 1e-14 * std::max(cost, 1e-300))
        {
          return cost;
        }
      }
      else
      {
        lambda *= 4.0;
      }
    }
    if (!improved)
    {
      break; // no descent direction left: a minimum to working precision
    }
  }
  return cost;
}
}

HingeAxisFit fitHingeAxes(const std::vector<Eigen::Vector3d>& gyro1,
  const std::vector<Eigen::Vector3d>& gyro2, double minRate, std::size_t maxSamples)
{
  HingeAxisFit out;
  std::vector<std::size_t> use;
  const std::size_t n = std::min(gyro1.size(), gyro2.size());
  for (std::size_t k = 0; k < n; ++k)
  {
    if (gyro1[k].allFinite() && gyro2[k].allFinite() &&
      std::max(gyro1[k].norm(), gyro2[k].norm()) >= minRate)
    {
      use.push_back(k);
    }
  }
  const std::size_t m = std::min(use.size(), std::max<std::size_t>(maxSamples, 1));
  if (m < 20)
  {
    out.samples = m;
    return out;
  }
  std::vector<Eigen::Vector3d> w1(m), w2(m);
  double rate2 = 0.0;
  for (std::size_t i = 0; i < m; ++i)
  {
    // Evenly thinned: sample i of m spans the usable list.
    const std::size_t k = use[(i * use.size()) / m];
    w1[i] = gyro1[k];
    w2[i] = gyro2[k];
    rate2 += 0.5 * (w1[i].squaredNorm() + w2[i].squaredNorm());
  }
  // Starts: four directions per sensor (the three axes, tilted off the
  // spherical-coordinate poles, and a diagonal).
  const double tilt = 0.3;
  const std::vector<Eigen::Vector2d> starts = { { 0.0 + tilt, 0.0 }, { tilt, M_PI / 2 },
    { M_PI / 2 - tilt, 0.3 }, { std::asin(1.0 / std::sqrt(3.0)), M_PI / 4 } };
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector4d bestX = Eigen::Vector4d::Zero();
  for (const auto& s1 : starts)
  {
    for (const auto& s2 : starts)
    {
      Eigen::Vector4d x(s1[0], s1[1], s2[0], s2[1]);
      const double c = levenbergMarquardt(w1, w2, x);
      if (c < best)
      {
        best = c;
        bestX = x;
      }
    }
  }
  out.j1 = unitFromAngles(bestX[0], bestX[1]);
  out.j2 = unitFromAngles(bestX[2], bestX[3]);
  out.samples = m;
  out.rmsResidual = std::sqrt(best / static_cast<double>(m));
  out.rmsRate = std::sqrt(rate2 / static_cast<double>(m));
  out.ok = true;
  return out;
}

std::vector<Eigen::Vector3d> lowPassVectors(
  const std::vector<Eigen::Vector3d>& v, double samplingFrequencyHz, double cutoffHz)
{
  if (!(cutoffHz > 0.0) || !(cutoffHz < 0.5 * samplingFrequencyHz))
  {
    return v;
  }
  const SosMatrix sos = butterworthSos(2, FilterBand::LowPass, cutoffHz, 0.0, samplingFrequencyHz);
  const std::size_t pad = sosfiltfiltDefaultPadding(sos);
  std::vector<Eigen::Vector3d> out(
    v.size(), Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  std::vector<double> x, y;
  std::size_t i = 0;
  while (i < v.size())
  {
    if (!v[i].allFinite())
    {
      ++i;
      continue;
    }
    std::size_t e = i;
    while (e < v.size() && v[e].allFinite())
    {
      ++e;
    }
    const std::size_t n = e - i;
    if (n > pad)
    {
      x.resize(n);
      y.resize(n);
      for (int c = 0; c < 3; ++c)
      {
        for (std::size_t k = 0; k < n; ++k)
        {
          x[k] = v[i + k][c];
        }
        sosfiltfilt(sos, x.data(), y.data(), n);
        for (std::size_t k = 0; k < n; ++k)
        {
          out[i + k][c] = y[k];
        }
      }
    }
    i = e;
  }
  return out;
}

Eigen::Matrix3d rotationAboutYOntoZ(const Eigen::Vector3d& v, double* angle)
{
  // rotY(a) maps (x, z) to (x cos a + z sin a, -x sin a + z cos a): x' = 0
  // and z' = hypot(x, z) > 0 for a = atan2(-x, z).
  const double a = std::hypot(v.x(), v.z()) > 1e-12 ? std::atan2(-v.x(), v.z()) : 0.0;
  if (angle)
  {
    *angle = a;
  }
  return body::rotY(a);
}

} // namespace skeleton
} // namespace imu
