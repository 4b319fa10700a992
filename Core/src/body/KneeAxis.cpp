// SPDX-License-Identifier: BSD-3-Clause
#include "imu/body/KneeAxis.h"

#include "imu/body/BodyRotation.h"
#include "imu/conditioning/Butterworth.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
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

namespace
{
/// Indices of the rate pairs that carry axis information: both finite, either at least
/// minRate.
std::vector<std::size_t> usablePairs(const std::vector<Eigen::Vector3d>& gyro1,
  const std::vector<Eigen::Vector3d>& gyro2, double minRate)
{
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
  return use;
}
} // namespace

HingeAxisFit fitHingeAxes(const std::vector<Eigen::Vector3d>& gyro1,
  const std::vector<Eigen::Vector3d>& gyro2, double minRate, std::size_t maxSamples)
{
  HingeAxisFit out;
  const std::vector<std::size_t> use = usablePairs(gyro1, gyro2, minRate);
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

PlanarHingeFit fitPlanarHingeAxes(const std::vector<Eigen::Vector3d>& gyro1,
  const std::vector<Eigen::Vector3d>& gyro2, const Eigen::Vector3d& u1, const Eigen::Vector3d& u2,
  double minRate, std::size_t maxSamples, double maxSigmaDeg, double correlationSamples)
{
  PlanarHingeFit out;
  const std::vector<std::size_t> use = usablePairs(gyro1, gyro2, minRate);
  const std::size_t m = std::min(use.size(), std::max<std::size_t>(maxSamples, 1));
  out.samples = m;
  if (m < 20 || !(u1.norm() > 0.0) || !(u2.norm() > 0.0))
  {
    return out;
  }
  // Plane bases: a_i, b_i perpendicular to u_i.
  auto basis = [](const Eigen::Vector3d& u, Eigen::Vector3d& a, Eigen::Vector3d& b)
  {
    const Eigen::Vector3d un = u.normalized();
    const Eigen::Vector3d t =
      std::abs(un.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    a = (t - t.dot(un) * un).normalized();
    b = un.cross(a);
  };
  Eigen::Vector3d a1, b1, a2, b2;
  basis(u1, a1, b1);
  basis(u2, a2, b2);
  // |w x j|^2 = |w|^2 - (w.j)^2, with w.j = cos(t) (w.a) + sin(t) (w.b): per sample
  // only |w|^2, w.a and w.b are needed.
  std::vector<Eigen::Vector3d> p1(m), p2(m);
  double rate2 = 0.0;
  for (std::size_t i = 0; i < m; ++i)
  {
    const std::size_t k = use[(i * use.size()) / m];
    const Eigen::Vector3d& w1 = gyro1[k];
    const Eigen::Vector3d& w2 = gyro2[k];
    p1[i] = { w1.squaredNorm(), w1.dot(a1), w1.dot(b1) };
    p2[i] = { w2.squaredNorm(), w2.dot(a2), w2.dot(b2) };
    rate2 += 0.5 * (p1[i][0] + p2[i][0]);
  }
  auto cost = [&](double t1, double t2)
  {
    const double c1 = std::cos(t1), s1 = std::sin(t1), c2 = std::cos(t2), s2 = std::sin(t2);
    double c = 0.0;
    for (std::size_t i = 0; i < m; ++i)
    {
      const double d1 = c1 * p1[i][1] + s1 * p1[i][2], d2 = c2 * p2[i][1] + s2 * p2[i][2];
      const double e =
        std::sqrt(std::max(0.0, p1[i][0] - d1 * d1)) - std::sqrt(std::max(0.0, p2[i][0] - d2 * d2));
      c += e * e;
    }
    return c;
  };
  double best = std::numeric_limits<double>::infinity(), bt1 = 0.0, bt2 = 0.0;
  const double deg = M_PI / 180.0;
  std::array<std::array<double, 36>, 36> grid;
  for (int i = 0; i < 36; ++i)
  {
    for (int k = 0; k < 36; ++k)
    {
      const double c = cost(i * 5.0 * deg, k * 5.0 * deg);
      grid[i][k] = c;
      if (c < best)
      {
        best = c;
        bt1 = i * 5.0 * deg;
        bt2 = k * 5.0 * deg;
      }
    }
  }
  for (double step : { 0.5, 0.05 })
  {
    const double c1 = bt1, c2 = bt2;
    for (int i = -10; i <= 10; ++i)
    {
      for (int k = -10; k <= 10; ++k)
      {
        const double t1 = c1 + i * step * deg, t2 = c2 + k * step * deg;
        const double c = cost(t1, t2);
        if (c < best)
        {
          best = c;
          bt1 = t1;
          bt2 = t2;
        }
      }
    }
  }
  const double md = static_cast<double>(m);
  const double s2 = std::max(best / md, 0.005 * 0.005);
  // Independent samples: the used ones, thinned by `step` input samples each, count once
  // per correlationSamples.
  const double step = static_cast<double>(use.size()) / md;
  const double independent = md * std::min(1.0, step / std::max(1.0, correlationSamples));
  auto sigma = [&](double c45)
  {
    const double k = (c45 - best) / md / (M_PI / 4.0 * M_PI / 4.0);
    return k > 0.0 ? std::sqrt(s2 / (independent * k)) / deg
                   : std::numeric_limits<double>::infinity();
  };
  out.sigma1Deg = sigma(std::min(cost(bt1 + 45.0 * deg, bt2), cost(bt1 - 45.0 * deg, bt2)));
  out.sigma2Deg = sigma(std::min(cost(bt1, bt2 + 45.0 * deg), cost(bt1, bt2 - 45.0 * deg)));
  // A second valley: a parent turning about one axis a only fixes the angle between a
  // and j1, a cone that cuts the plane twice; then the data cannot tell the two apart.
  // Profiles of the coarse grid (the best over the other angle) with a local minimum
  // 15 deg or more from the best one and within twice its cost (plus the noise floor).
  // The second valley's grid point (t1, t2), for the caller's tie-break.
  int altI = -1, altK = -1;
  double altCost = std::numeric_limits<double>::infinity();
  auto secondValley = [&](bool first)
  {
    std::array<double, 36> prof;
    for (int i = 0; i < 36; ++i)
    {
      prof[i] = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 36; ++k)
      {
        prof[i] = std::min(prof[i], first ? grid[i][k] : grid[k][i]);
      }
    }
    int argmin = 0;
    for (int i = 1; i < 36; ++i)
    {
      argmin = prof[i] < prof[argmin] ? i : argmin;
    }
    const double limit = 2.0 * prof[argmin] + md * 0.005 * 0.005;
    for (int i = 0; i < 36; ++i)
    {
      const int d = std::abs(i - argmin), circ = std::min(d, 36 - d);
      const double l = prof[(i + 35) % 36], r = prof[(i + 1) % 36];
      if (circ >= 3 && prof[i] <= l && prof[i] <= r && prof[i] <= limit)
      {
        if (prof[i] < altCost)
        {
          altCost = prof[i];
          // The other angle at that valley: its argmin over the grid.
          int other = 0;
          for (int k = 1; k < 36; ++k)
          {
            const double c = first ? grid[i][k] : grid[k][i];
            const double b = first ? grid[i][other] : grid[other][i];
            other = c < b ? k : other;
          }
          altI = first ? i : other;
          altK = first ? other : i;
        }
        return true;
      }
    }
    return false;
  };
  out.ambiguous1 = secondValley(true);
  out.ambiguous2 = secondValley(false);
  out.determined1 = out.sigma1Deg <= maxSigmaDeg && !out.ambiguous1;
  out.determined2 = out.sigma2Deg <= maxSigmaDeg && !out.ambiguous2;
  out.j1 = std::cos(bt1) * a1 + std::sin(bt1) * b1;
  out.j2 = std::cos(bt2) * a2 + std::sin(bt2) * b2;
  if (altI >= 0)
  {
    const double t1 = altI * 5.0 * deg, t2 = altK * 5.0 * deg;
    out.alt1 = std::cos(t1) * a1 + std::sin(t1) * b1;
    out.alt2 = std::cos(t2) * a2 + std::sin(t2) * b2;
  }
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
