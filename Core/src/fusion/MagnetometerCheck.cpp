// SPDX-License-Identifier: BSD-3-Clause
// Whether a sensor's magnetometer is usable over a trial (see imu/fusion/MagnetometerCheck.h).
#include "imu/fusion/MagnetometerCheck.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace imu
{
namespace fusion
{
namespace
{
/// Linear-interpolated percentile (numpy's default) of sorted values, q in [0, 1].
double percentile(const std::vector<double>& sorted, double q)
{
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

/// percentile(sorted values, q) for q = 0.05, 0.5, 0.95 of unsorted values
/// (reordered): the order statistics it interpolates are selected (nth_element,
/// each on the part above the one before, and the smallest above that), not the
/// whole trial sorted; the same values, so the same results.
struct Percentiles
{
  double p05, p50, p95;
};
Percentiles percentiles(std::vector<double>& v)
{
  const double qs[3] = { 0.05, 0.5, 0.95 };
  double out[3];
  std::size_t from = 0; // [0, from) holds the `from` smallest values
  for (int k = 0; k < 3; ++k)
  {
    const double pos = qs[k] * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    if (lo >= from)
    {
      std::nth_element(v.begin() + static_cast<std::ptrdiff_t>(from),
        v.begin() + static_cast<std::ptrdiff_t>(lo), v.end());
      from = lo + 1;
    }
    const double atLo = v[lo];
    const double atHi =
      hi == lo ? atLo : *std::min_element(v.begin() + static_cast<std::ptrdiff_t>(hi), v.end());
    out[k] = atLo + (pos - static_cast<double>(lo)) * (atHi - atLo);
  }
  return { out[0], out[1], out[2] };
}

/// The standard deviation of normally distributed values from their 5-95 %
/// range: (P95 - P5) / (2 * 1.6449).
constexpr double kRangeToSigma = 1.0 / (2.0 * 1.6448536269514722);

std::string fixed(double v, int digits)
{
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
} // namespace

std::string MagnetometerCheck::figures() const
{
  std::ostringstream s;
  if (this->samples == 0)
  {
    return "no field samples";
  }
  s << "|m| median " << fixed(this->normMedian, 1) << ", spread "
    << fixed(100.0 * this->normSpread, 1) << " %; ";
  if (std::isfinite(this->dipSpreadDeg))
  {
    s << "dip " << fixed(this->dipMedianDeg, 1) << " deg, spread " << fixed(this->dipSpreadDeg, 1)
      << " deg over " << this->stillSamples << " still samples of " << this->samples;
    if (std::isfinite(this->dipDeviationDeg))
    {
      s << ", " << fixed(this->dipDeviationDeg, 1) << " deg from the sensors' median dip "
        << fixed(this->referenceDipDeg, 1) << " deg";
    }
  }
  else
  {
    s << "dip not judged (" << this->stillSamples << " still samples of " << this->samples << ")";
  }
  return s.str();
}

MagnetometerCheck checkMagnetometer(const Samples& s, const MagnetometerCheckParams& p)
{
  validate(s);
  if (!s.mag)
  {
    throw std::invalid_argument("magnetometer check: the sensor has no magnetometer samples");
  }
  if (!(p.maxNormSpread > 0.0) || !(p.maxDipSpread > 0.0) || !(p.stillGyro > 0.0) ||
    !(p.stillAcc > 0.0) || !(p.maxDipDeviation > 0.0))
  {
    throw std::invalid_argument(
      "magnetometer check: the thresholds (norm spread, dip spread, still rate and "
      "acceleration) must be positive");
  }
  MagnetometerCheck c;
  std::vector<double> norms, dips;
  norms.reserve(s.n);
  dips.reserve(s.n); // pages only for what is stored
  for (std::size_t k = 0; k < s.n; ++k)
  {
    if (!sampleUsable(s, k))
    {
      continue;
    }
    const Eigen::Map<const Eigen::Vector3d> m(s.mag + 3 * k);
    const Eigen::Map<const Eigen::Vector3d> a(s.acc + 3 * k);
    const Eigen::Map<const Eigen::Vector3d> w(s.gyr + 3 * k);
    const double mn = m.norm();
    if (!(mn > 0.0))
    {
      continue;
    }
    norms.push_back(mn);
    const double an = a.norm();
    if (w.norm() <= p.stillGyro && std::abs(an / kGravity - 1.0) <= p.stillAcc)
    {
      const double sine = std::clamp(-m.dot(a) / (mn * an), -1.0, 1.0);
      dips.push_back(std::asin(sine) / kDeg);
    }
  }
  c.samples = norms.size();
  c.stillSamples = dips.size();
  if (norms.empty())
  {
    c.reason = "no usable field samples";
    return c;
  }
  {
    const Percentiles pn = percentiles(norms);
    c.normMedian = pn.p50;
    c.normSpread = (pn.p95 - pn.p05) * kRangeToSigma / c.normMedian;
  }
  if (dips.size() >= std::max<std::size_t>(p.minStillSamples, 1))
  {
    const Percentiles pd = percentiles(dips);
    c.dipMedianDeg = pd.p50;
    c.dipSpreadDeg = (pd.p95 - pd.p05) * kRangeToSigma;
  }
  std::ostringstream why;
  if (c.normSpread > p.maxNormSpread)
  {
    why << "field norm spread " << fixed(100.0 * c.normSpread, 1) << " % > "
        << fixed(100.0 * p.maxNormSpread, 1) << " %";
  }
  if (std::isfinite(c.dipSpreadDeg) && c.dipSpreadDeg > p.maxDipSpread)
  {
    why << (why.tellp() > 0 ? ", " : "") << "dip spread " << fixed(c.dipSpreadDeg, 1) << " deg > "
        << fixed(p.maxDipSpread, 1) << " deg";
  }
  c.reason = why.str();
  c.usable = c.reason.empty();
  return c;
}

std::vector<MagnetometerCheck> checkMagnetometers(
  const std::vector<Samples>& sensors, const MagnetometerCheckParams& p)
{
  std::vector<MagnetometerCheck> checks;
  checks.reserve(sensors.size());
  for (const Samples& s : sensors)
  {
    checks.push_back(checkMagnetometer(s, p));
  }
  compareDips(checks, p);
  return checks;
}

void compareDips(std::vector<MagnetometerCheck>& checks, const MagnetometerCheckParams& p)
{
  std::vector<double> dips;
  for (const MagnetometerCheck& c : checks)
  {
    if (std::isfinite(c.dipSpreadDeg))
    {
      dips.push_back(c.dipMedianDeg);
    }
  }
  if (dips.size() < std::max<std::size_t>(p.minSensorsForComparison, 2))
  {
    return;
  }
  std::sort(dips.begin(), dips.end());
  const double reference = percentile(dips, 0.5);
  for (MagnetometerCheck& c : checks)
  {
    if (!std::isfinite(c.dipSpreadDeg))
    {
      continue;
    }
    c.referenceDipDeg = reference;
    c.dipDeviationDeg = std::abs(c.dipMedianDeg - reference);
    if (c.dipDeviationDeg > p.maxDipDeviation)
    {
      c.reason += (c.reason.empty() ? "" : ", ") + std::string("dip ") + fixed(c.dipMedianDeg, 1) +
        " deg, " + fixed(c.dipDeviationDeg, 1) + " deg from the sensors' median " +
        fixed(reference, 1) + " deg > " + fixed(p.maxDipDeviation, 1) + " deg";
      c.usable = false;
    }
  }
}

} // namespace fusion
} // namespace imu
