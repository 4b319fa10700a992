// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/TimeSeries.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace imu
{

std::size_t lowerIndex(const std::vector<double>& t, double x)
{
  const std::size_t n = t.size();
  if (n < 2 || std::isnan(x))
  {
    return 0;
  }
  // upper_bound: first entry > x; the one before it is the last entry <= x.
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  std::size_t i = it == t.begin() ? 0 : static_cast<std::size_t>(it - t.begin()) - 1;
  return std::min(i, n - 2);
}

Bracket bracket(const std::vector<double>& t, double x)
{
  Bracket b;
  const std::size_t n = t.size();
  if (n < 2 || std::isnan(x))
  {
    return b; // row 0 alone
  }
  if (x >= t.back()) // first, so that repeated final stamps give the later row
  {
    b.i0 = n - 1;
    b.i1 = n - 1;
    return b; // last row alone
  }
  if (x <= t.front())
  {
    return b;
  }
  b.i0 = lowerIndex(t, x);
  b.i1 = b.i0 + 1;
  const double dt = t[b.i1] - t[b.i0];
  if (dt > 0.0)
  {
    b.weight = std::clamp((x - t[b.i0]) / dt, 0.0, 1.0);
  }
  else
  {
    b.weight = x >= t[b.i1] ? 1.0 : 0.0;
  }
  if (b.weight == 0.0)
  {
    b.i1 = b.i0;
  }
  else if (b.weight == 1.0)
  {
    b.i0 = b.i1;
    b.weight = 0.0;
  }
  return b;
}

bool rowIsFinite(const double* values, int components, std::size_t row)
{
  if (!values || components <= 0)
  {
    return false;
  }
  const std::size_t nc = static_cast<std::size_t>(components);
  for (std::size_t c = 0; c < nc; ++c)
  {
    if (!std::isfinite(values[row * nc + c]))
    {
      return false;
    }
  }
  return true;
}

bool interpolate(
  const std::vector<double>& t, const double* values, int components, double x, double* out)
{
  if (components <= 0)
  {
    return false;
  }
  const std::size_t nc = static_cast<std::size_t>(components);
  std::fill(out, out + nc, std::numeric_limits<double>::quiet_NaN());
  if (t.empty() || !values)
  {
    return false;
  }
  const Bracket b = bracket(t, x);
  if (!rowIsFinite(values, components, b.i0) ||
    (b.weight > 0.0 && !rowIsFinite(values, components, b.i1)))
  {
    return false;
  }
  for (std::size_t c = 0; c < nc; ++c)
  {
    const double v0 = values[b.i0 * nc + c];
    // v0 + w (v1 - v0) is exact at w = 0 and stays within [v0, v1].
    out[c] = b.weight > 0.0 ? v0 + b.weight * (values[b.i1 * nc + c] - v0) : v0;
  }
  return true;
}

bool interpolate(const std::vector<double>& t, const std::vector<double>& values, int components,
  double x, double* out)
{
  if (components > 0 && values.size() < t.size() * static_cast<std::size_t>(components))
  {
    std::fill(out, out + components, std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  return interpolate(t, values.data(), components, x, out);
}

bool nearestFiniteRow(
  const double* values, int components, std::size_t rows, std::size_t from, std::size_t& row)
{
  if (!values || rows == 0 || components <= 0)
  {
    return false;
  }
  const std::size_t start = std::min(from, rows - 1);
  for (std::size_t i = start + 1; i-- > 0;)
  {
    if (rowIsFinite(values, components, i))
    {
      row = i;
      return true;
    }
  }
  for (std::size_t i = start + 1; i < rows; ++i)
  {
    if (rowIsFinite(values, components, i))
    {
      row = i;
      return true;
    }
  }
  return false;
}

std::string checkTimeColumn(const std::vector<double>& t)
{
  for (std::size_t i = 0; i < t.size(); ++i)
  {
    if (!std::isfinite(t[i]))
    {
      std::ostringstream msg;
      msg << "time in row " << i << " is not a finite number";
      return msg.str();
    }
    if (i > 0 && t[i] < t[i - 1])
    {
      std::ostringstream msg;
      msg.precision(17);
      msg << "time decreases at row " << i << " (" << t[i - 1] << " s, then " << t[i] << " s)";
      return msg.str();
    }
  }
  return std::string();
}

std::vector<double> decimateTimes(const std::vector<double>& t, std::size_t maxCount)
{
  const std::size_t n = t.size();
  if (n <= maxCount)
  {
    return t;
  }
  std::vector<double> out;
  if (maxCount == 0)
  {
    return out;
  }
  if (maxCount == 1)
  {
    out.push_back(t.front());
    return out;
  }
  out.reserve(maxCount);
  // Row k of the output is row round(k (n-1) / (maxCount-1)) of the input;
  // integer arithmetic keeps it exact and strictly increasing (n > maxCount).
  const std::size_t last = n - 1;
  const std::size_t steps = maxCount - 1;
  for (std::size_t k = 0; k < maxCount; ++k)
  {
    const std::size_t row = (k * last + steps / 2) / steps;
    out.push_back(t[row]);
  }
  return out;
}

} // namespace imu
