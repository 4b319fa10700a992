// SPDX-License-Identifier: BSD-3-Clause
// Gap filling of marker trajectories (imu/optical/GapFill.h).
#include "imu/optical/GapFill.h"

#include "imu/base/Error.h"
#include "imu/base/Text.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>

namespace imu
{
namespace optical
{

namespace
{
bool seen(const Signal& s, std::size_t r)
{
  return std::isfinite(s.at(r, 0)) && std::isfinite(s.at(r, 1)) && std::isfinite(s.at(r, 2));
}

std::string markerOf(const Signal& s)
{
  return s.point;
}

/// Polynomial through up to 3 points (Lagrange), at t.
double polynomial(const std::vector<double>& x, const std::vector<double>& y, double t)
{
  double v = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    double l = 1.0;
    for (std::size_t j = 0; j < x.size(); ++j)
    {
      if (j != i)
      {
        l *= (t - x[j]) / (x[i] - x[j]);
      }
    }
    v += l * y[i];
  }
  return v;
}
} // namespace

std::string MarkerGapReport::text() const
{
  std::string t =
    marker + ": " + std::to_string(gaps) + " gaps (" + std::to_string(missingSamples) + " samples)";
  if (gaps == 0)
  {
    return t;
  }
  t += "; rigid body " + std::to_string(rigidGaps) + " (" + std::to_string(rigidSamples) +
    " samples), spline " + std::to_string(splineGaps) + " (" + std::to_string(splineSamples) +
    " samples)";
  const std::size_t left = leftTooLong + leftAtEnds + leftNoMethod;
  if (left > 0)
  {
    t += "; left " + std::to_string(left) + " (" + std::to_string(leftSamples) +
      " samples: " + std::to_string(leftTooLong) + " longer than the maximum, " +
      std::to_string(leftAtEnds) + " at the start or end, " + std::to_string(leftNoMethod) +
      " without a method)";
  }
  return t;
}

std::vector<Gap> findGaps(const Signal& s)
{
  std::vector<Gap> out;
  const std::size_t n =
    s.components() > 0 ? s.values.size() / static_cast<std::size_t>(s.components()) : 0;
  std::size_t r = 0;
  while (r < n)
  {
    if (seen(s, r))
    {
      ++r;
      continue;
    }
    Gap g;
    g.begin = r;
    while (r < n && !seen(s, r))
    {
      ++r;
    }
    g.end = r;
    out.push_back(g);
  }
  return out;
}

std::vector<double> cubicSpline(
  const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& at)
{
  const std::size_t n = x.size();
  std::vector<double> out(at.size(), std::nan(""));
  if (n == 0 || y.size() != n)
  {
    return out;
  }
  if (n < 4)
  {
    for (std::size_t k = 0; k < at.size(); ++k)
    {
      out[k] = polynomial(x, y, at[k]);
    }
    return out;
  }
  // Second derivatives M: continuity of the first derivative at the inner knots, and
  // not-a-knot (a continuous third derivative) at the second and the last but one.
  std::vector<double> h(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i)
  {
    h[i] = x[i + 1] - x[i];
  }
  Eigen::MatrixXd A =
    Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  for (std::size_t i = 1; i + 1 < n; ++i)
  {
    const auto r = static_cast<Eigen::Index>(i);
    A(r, r - 1) = h[i - 1];
    A(r, r) = 2.0 * (h[i - 1] + h[i]);
    A(r, r + 1) = h[i];
    b(r) = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
  }
  // (M1 - M0) / h0 = (M2 - M1) / h1
  A(0, 0) = -1.0 / h[0];
  A(0, 1) = 1.0 / h[0] + 1.0 / h[1];
  A(0, 2) = -1.0 / h[1];
  const auto m = static_cast<Eigen::Index>(n - 1);
  A(m, m - 2) = -1.0 / h[n - 3];
  A(m, m - 1) = 1.0 / h[n - 3] + 1.0 / h[n - 2];
  A(m, m) = -1.0 / h[n - 2];
  const Eigen::VectorXd M = A.fullPivLu().solve(b);
  for (std::size_t k = 0; k < at.size(); ++k)
  {
    const double t = at[k];
    std::size_t i = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), t) - x.begin());
    i = i == 0 ? 0 : std::min(i - 1, n - 2);
    const double a = x[i + 1] - t, c = t - x[i], hi = h[i];
    const auto ii = static_cast<Eigen::Index>(i);
    out[k] = M(ii) * a * a * a / (6.0 * hi) + M(ii + 1) * c * c * c / (6.0 * hi) +
      (y[i] / hi - M(ii) * hi / 6.0) * a + (y[i + 1] / hi - M(ii + 1) * hi / 6.0) * c;
  }
  return out;
}

SignalTable fillGaps(
  const SignalTable& in, const GapFillOptions& o, std::vector<MarkerGapReport>* report)
{
  if (!(o.maxGapSeconds >= 0.0) || !std::isfinite(o.maxGapSeconds))
  {
    throw Error("gap filling: the maximum gap " + text::number(o.maxGapSeconds) + " s is not >= 0");
  }
  if (o.splineSupport < 1)
  {
    throw Error("gap filling: the spline needs at least one sample on each side");
  }
  SignalTable out = in;
  const std::size_t rows = in.rows();
  std::map<std::string, std::size_t> index; // marker -> signal
  for (std::size_t k = 0; k < out.signals.size(); ++k)
  {
    const Signal& s = out.signals[k];
    if (s.type == "POS" && s.components() == 3)
    {
      index[markerOf(s)] = k;
    }
  }
  std::map<std::string, std::vector<std::size_t>> clusterOf; // marker -> the others' signals
  for (const auto& cl : o.clusters)
  {
    std::vector<std::size_t> members;
    for (const auto& m : cl)
    {
      auto it = index.find(m);
      if (it == index.end())
      {
        throw Error("gap filling: cluster marker '" + text::printable(m) +
          "' is not in the table (no " + m + "_POS array)");
      }
      members.push_back(it->second);
    }
    for (std::size_t i = 0; i < cl.size(); ++i)
    {
      auto& others = clusterOf[cl[i]];
      for (std::size_t j = 0; j < cl.size(); ++j)
      {
        if (j != i && std::find(others.begin(), others.end(), members[j]) == others.end())
        {
          others.push_back(members[j]);
        }
      }
    }
  }
  // The period from the time column (median step): the gap length in seconds.
  double dt = 0.0;
  if (rows > 1)
  {
    std::vector<double> d;
    for (std::size_t r = 1; r < rows; ++r)
    {
      d.push_back(in.time[r] - in.time[r - 1]);
    }
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    dt = d[d.size() / 2];
  }
  std::vector<MarkerGapReport> rep;
  for (const auto& kv : index)
  {
    const Signal& orig = in.signals[kv.second]; // decisions from the unfilled data
    Signal& s = out.signals[kv.second];
    MarkerGapReport mr;
    mr.marker = kv.first;
    const std::vector<Gap> gaps = findGaps(orig);
    std::vector<std::size_t> others;
    if (auto c = clusterOf.find(kv.first); c != clusterOf.end())
    {
      others = c->second;
    }
    for (const Gap& g : gaps)
    {
      const std::size_t len = g.end - g.begin;
      ++mr.gaps;
      mr.missingSamples += len;
      if (double(len) * dt > o.maxGapSeconds + 1e-9 * dt)
      {
        ++mr.leftTooLong;
        mr.leftSamples += len;
        continue;
      }
      bool done = false;
      if (o.rigidBody && others.size() >= 3)
      {
        // Cluster markers seen through the whole gap.
        std::vector<std::size_t> through;
        for (std::size_t m : others)
        {
          bool all = true;
          for (std::size_t r = g.begin; r < g.end && all; ++r)
          {
            all = seen(in.signals[m], r);
          }
          if (all)
          {
            through.push_back(m);
          }
        }
        // The nearest reference frame where the marker and at least three of them are seen.
        std::size_t ref = rows;
        std::vector<std::size_t> used;
        for (std::size_t step = 1; step <= rows && ref == rows; ++step)
        {
          for (int side : { -1, 1 })
          {
            const long long r = side < 0
              ? static_cast<long long>(g.begin) - static_cast<long long>(step)
              : static_cast<long long>(g.end) + static_cast<long long>(step) - 1;
            if (r < 0 || r >= static_cast<long long>(rows) || ref != rows)
            {
              continue;
            }
            const auto rr = static_cast<std::size_t>(r);
            if (!seen(orig, rr))
            {
              continue;
            }
            std::vector<std::size_t> u;
            for (std::size_t m : through)
            {
              if (seen(in.signals[m], rr))
              {
                u.push_back(m);
              }
            }
            if (u.size() >= 3)
            {
              ref = rr;
              used = u;
            }
          }
        }
        if (ref != rows)
        {
          const auto nu = static_cast<Eigen::Index>(used.size());
          Eigen::Matrix3Xd P(3, nu);
          for (Eigen::Index j = 0; j < nu; ++j)
          {
            const Signal& m = in.signals[used[static_cast<std::size_t>(j)]];
            P.col(j) = Eigen::Vector3d(m.at(ref, 0), m.at(ref, 1), m.at(ref, 2));
          }
          const Eigen::Vector3d x0(orig.at(ref, 0), orig.at(ref, 1), orig.at(ref, 2));
          for (std::size_t r = g.begin; r < g.end; ++r)
          {
            Eigen::Matrix3Xd Q(3, nu);
            for (Eigen::Index j = 0; j < nu; ++j)
            {
              const Signal& m = in.signals[used[static_cast<std::size_t>(j)]];
              Q.col(j) = Eigen::Vector3d(m.at(r, 0), m.at(r, 1), m.at(r, 2));
            }
            const Eigen::Matrix4d T = Eigen::umeyama(P, Q, false);
            const Eigen::Vector3d x = T.topLeftCorner<3, 3>() * x0 + T.topRightCorner<3, 1>();
            for (int c = 0; c < 3; ++c)
            {
              s.at(r, c) = x[c];
            }
          }
          ++mr.rigidGaps;
          mr.rigidSamples += len;
          done = true;
        }
      }
      if (!done && o.spline)
      {
        if (g.begin == 0 || g.end >= rows)
        {
          ++mr.leftAtEnds;
          mr.leftSamples += len;
          continue;
        }
        std::vector<std::size_t> support;
        for (std::size_t r = g.begin; r-- > 0 && support.size() < o.splineSupport;)
        {
          if (seen(orig, r))
          {
            support.push_back(r);
          }
        }
        std::reverse(support.begin(), support.end());
        std::size_t after = 0;
        for (std::size_t r = g.end; r < rows && after < o.splineSupport; ++r)
        {
          if (seen(orig, r))
          {
            support.push_back(r);
            ++after;
          }
        }
        std::vector<double> x, at;
        for (std::size_t r : support)
        {
          x.push_back(in.time[r]);
        }
        for (std::size_t r = g.begin; r < g.end; ++r)
        {
          at.push_back(in.time[r]);
        }
        for (int c = 0; c < 3; ++c)
        {
          std::vector<double> y;
          for (std::size_t r : support)
          {
            y.push_back(orig.at(r, c));
          }
          const std::vector<double> v = cubicSpline(x, y, at);
          for (std::size_t k = 0; k < at.size(); ++k)
          {
            s.at(g.begin + k, c) = v[k];
          }
        }
        ++mr.splineGaps;
        mr.splineSamples += len;
        done = true;
      }
      if (!done)
      {
        ++mr.leftNoMethod;
        mr.leftSamples += len;
      }
    }
    if (mr.leftSamples > 0)
    {
      out.missingPerChannel[s.name()] = static_cast<long long>(mr.leftSamples);
    }
    else
    {
      out.missingPerChannel.erase(s.name());
    }
    rep.push_back(mr);
  }
  std::string text;
  for (const auto& r : rep)
  {
    if (r.gaps > 0)
    {
      text += (text.empty() ? "" : "\n") + r.text();
    }
  }
  out.metadata["GapFillReport"] = text.empty() ? "no gaps" : text;
  if (report)
  {
    *report = rep;
  }
  return out;
}

} // namespace optical
} // namespace imu
