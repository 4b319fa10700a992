// SPDX-License-Identifier: BSD-3-Clause
// IMU against optical joint angles (imu/optical/Comparison.h).
#include "imu/optical/Comparison.h"

#include "imu/base/Error.h"
#include "imu/base/Text.h"
#include "imu/conditioning/Butterworth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace imu
{
namespace optical
{

namespace
{
const double kNaN = std::numeric_limits<double>::quiet_NaN();
/// deg: the smallest spike (summed over the arm angles) taken as a clap
constexpr double kMinClapDeg = 20.0;

double medianOf(std::vector<double> v)
{
  if (v.empty())
  {
    return kNaN;
  }
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double medianStep(const std::vector<double>& t)
{
  std::vector<double> d;
  for (std::size_t i = 1; i < t.size(); ++i)
  {
    d.push_back(t[i] - t[i - 1]);
  }
  return medianOf(d);
}

std::string jointOf(const Signal& s)
{
  return s.point;
}

/// Linear interpolation of column c of s at time x (NaN outside or next to NaN).
double sampleAt(const std::vector<double>& t, const Signal& s, int c, double x)
{
  if (t.empty() || x < t.front() || x > t.back())
  {
    return kNaN;
  }
  std::size_t i = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin());
  if (i == 0)
  {
    return s.at(0, c);
  }
  if (i >= t.size())
  {
    return s.at(t.size() - 1, c);
  }
  const double a = s.at(i - 1, c), b = s.at(i, c);
  const double f = (x - t[i - 1]) / (t[i] - t[i - 1]);
  if (f <= 0.0)
  {
    return a;
  }
  return a + f * (b - a);
}

double wrap180(double d)
{
  return std::remainder(d, 360.0);
}

const Signal* angleSignal(const SignalTable& t, const std::string& joint)
{
  for (const Signal& s : t.signals)
  {
    if (s.type == "JNTANG" && s.point == joint)
    {
      return &s;
    }
  }
  return nullptr;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y)
{
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    if (std::isfinite(x[i]) && std::isfinite(y[i]))
    {
      sx += x[i];
      sy += y[i];
      sxx += x[i] * x[i];
      syy += y[i] * y[i];
      sxy += x[i] * y[i];
      ++n;
    }
  }
  if (n < 3)
  {
    return kNaN;
  }
  const double nn = double(n);
  const double cxy = sxy - sx * sy / nn, cxx = sxx - sx * sx / nn, cyy = syy - sy * sy / nn;
  return cxx > 0 && cyy > 0 ? cxy / std::sqrt(cxx * cyy) : kNaN;
}

/// Zero-phase low-pass of every finite run of one component (runs too short for the
/// filter's padding stay as they are).
void lowPass(Signal& s, int c, const SosMatrix& sos)
{
  const std::size_t rows = s.values.size() / static_cast<std::size_t>(s.components());
  const std::size_t pad = sosfiltfiltDefaultPadding(sos);
  std::size_t r = 0;
  while (r < rows)
  {
    if (!std::isfinite(s.at(r, c)))
    {
      ++r;
      continue;
    }
    std::size_t e = r;
    while (e < rows && std::isfinite(s.at(e, c)))
    {
      ++e;
    }
    if (e - r > pad)
    {
      std::vector<double> v(e - r);
      for (std::size_t i = r; i < e; ++i)
      {
        v[i - r] = s.at(i, c);
      }
      sosfiltfilt(sos, v.data(), v.data(), v.size());
      for (std::size_t i = r; i < e; ++i)
      {
        s.at(i, c) = v[i - r];
      }
    }
    r = e;
  }
}
} // namespace

namespace
{
/// The clap signal of a joint-angle table (the header, Claps): the summed arm-angle
/// excursion minus its median over the 2 s around; empty without arm angles.
std::vector<double> clapSignal(const SignalTable& angles)
{
  const std::size_t n = angles.rows();
  std::vector<double> sum(n, 0.0);
  bool any = false;
  const std::pair<const char*, int> parts[] = { { "elbow_left", 0 }, { "elbow_right", 0 },
    { "shoulder_left", 1 }, { "shoulder_right", 1 } };
  for (const auto& p : parts)
  {
    const Signal* s = angleSignal(angles, p.first);
    if (!s || s->components() <= p.second)
    {
      continue;
    }
    std::vector<double> v;
    for (std::size_t i = 0; i < n; ++i)
    {
      if (std::isfinite(s->at(i, p.second)))
      {
        v.push_back(s->at(i, p.second));
      }
    }
    const double med = medianOf(v);
    if (!std::isfinite(med))
    {
      continue;
    }
    any = true;
    for (std::size_t i = 0; i < n; ++i)
    {
      const double x = s->at(i, p.second);
      sum[i] += std::isfinite(x) ? std::abs(x - med) : 0.0;
    }
  }
  if (!any || n < 3)
  {
    return {};
  }
  // A clap is a spike: brief against the 2 s around it (the moving median removes the
  // slower task movements).
  const double dt = medianStep(angles.time);
  const std::size_t half =
    std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(1.0 / dt)));
  std::vector<double> spike(n);
  std::vector<double> w;
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::size_t a = i > half ? i - half : 0, b = std::min(n, i + half + 1);
    w.assign(sum.begin() + static_cast<long>(a), sum.begin() + static_cast<long>(b));
    spike[i] = sum[i] - medianOf(w);
  }
  return spike;
}

/// Pearson correlation of signal b (times tb) shifted by L against a (times ta) over the
/// samples of a within [from, to].
double shiftedCorrelation(const std::vector<double>& ta, const std::vector<double>& a,
  const std::vector<double>& tb, const std::vector<double>& b, double L, double from, double to)
{
  std::vector<double> x, y;
  for (std::size_t i = 0; i < ta.size(); ++i)
  {
    if (ta[i] < from || ta[i] > to)
    {
      continue;
    }
    const double t = ta[i] - L;
    if (t < tb.front() || t > tb.back())
    {
      continue;
    }
    const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(tb.begin(), tb.end(), t) - tb.begin());
    const std::size_t j = std::min(std::max<std::size_t>(k, 1), tb.size() - 1);
    const double f = (t - tb[j - 1]) / (tb[j] - tb[j - 1]);
    x.push_back(a[i]);
    y.push_back(b[j - 1] + f * (b[j] - b[j - 1]));
  }
  return pearson(x, y);
}

/// The clap peaks of a clap signal (times from `time`).
std::vector<double> clapPeaks(const std::vector<double>& time, const std::vector<double>& spike)
{
  std::vector<double> out;
  const std::size_t n = spike.size();
  if (n == 0)
  {
    return out;
  }
  const double top = *std::max_element(spike.begin(), spike.end());
  if (!(top >= kMinClapDeg))
  {
    return out; // no excursion a clap makes (elbows flex by tens of degrees)
  }
  const double th = 0.5 * top;
  std::size_t i = 0;
  while (i < n)
  {
    if (spike[i] <= th)
    {
      ++i;
      continue;
    }
    std::size_t best = i;
    while (i < n && spike[i] > th)
    {
      if (spike[i] > spike[best])
      {
        best = i;
      }
      ++i;
    }
    out.push_back(time[best]);
  }
  return out;
}
} // namespace

std::vector<double> clapTimes(const SignalTable& angles)
{
  return clapPeaks(angles.time, clapSignal(angles));
}

ComparisonResult compare(const SignalTable& imu, const SignalTable& opt, const ComparisonOptions& o)
{
  if (imu.rows() < 2 || opt.rows() < 2)
  {
    throw Error("comparison: the " + std::string(imu.rows() < 2 ? "IMU" : "optical") +
      " table has fewer than 2 rows");
  }
  ComparisonResult res;
  const double dtImu = medianStep(imu.time), dtOpt = medianStep(opt.time);
  res.rate = o.rate > 0.0 ? o.rate : 1.0 / std::max(dtImu, dtOpt);
  const double step = 1.0 / res.rate;

  // The IMU angles, low-passed on their own grid when asked.
  SignalTable a = imu;
  if (o.imuLowPassHz > 0.0)
  {
    const double fs = 1.0 / dtImu;
    if (!(o.imuLowPassHz < 0.5 * fs))
    {
      throw Error("comparison: the IMU low-pass " + text::number(o.imuLowPassHz) +
        " Hz is not below half the IMU rate " + text::number(fs) + " Hz");
    }
    const auto sos =
      butterworthSos(o.imuLowPassOrder, FilterBand::LowPass, o.imuLowPassHz, 0.0, fs);
    for (Signal& s : a.signals)
    {
      if (s.type == "JNTANG")
      {
        for (int c = 0; c < s.components(); ++c)
        {
          lowPass(s, c, sos);
        }
      }
    }
  }

  // 1. the lag
  double lag = 0.0;
  switch (o.sync)
  {
    case Sync::HardwareTrigger:
      res.syncNote = "hardware trigger: a shared start, lag 0";
      break;
    case Sync::Manual:
      lag = o.manualOffsetSeconds;
      res.syncNote = "manual offset " + text::number(lag, 6) + " s";
      break;
    case Sync::Claps:
    {
      const std::vector<double> si = clapSignal(imu), so = clapSignal(opt);
      const std::vector<double> ci = clapPeaks(imu.time, si), co = clapPeaks(opt.time, so);
      if (ci.empty() || co.empty())
      {
        throw Error(std::string("comparison: no clap found in the ") +
          (ci.empty() ? "IMU" : "optical") +
          " angles (a spike of the elbows' flexion or the shoulders' elevation); synchronise by "
          "cross-correlation or a manual offset");
      }
      std::vector<std::pair<double, double>> pairs = { { ci.front(), co.front() } };
      if (ci.size() > 1 && co.size() > 1)
      {
        pairs.push_back({ ci.back(), co.back() });
      }
      // Each clap's lag: first from the peaks, then refined by the correlation of the two
      // clap signals over the 2 s around it (the peaks of two systems' spikes can sit tens
      // of ms apart when their arm angles differ by offsets or shape; the correlation of
      // the whole spike does not depend on them), shifts within +-0.3 s of the peaks' lag
      // on a grid of a quarter of the faster system's sample, a parabola through the best.
      const double fine = 0.25 * std::min(dtImu, dtOpt);
      std::string how;
      std::vector<std::pair<double, double>> found; // (lag, spike correlation) per clap
      for (const auto& pr : pairs)
      {
        const double L0 = pr.second - pr.first;
        double bestR = -2.0, bestL = L0;
        std::vector<double> rs, Ls;
        for (double L = L0 - 0.3; L <= L0 + 0.3 + 1e-12; L += fine)
        {
          const double r =
            shiftedCorrelation(opt.time, so, imu.time, si, L, pr.second - 1.0, pr.second + 1.0);
          rs.push_back(std::isfinite(r) ? r : -2.0);
          Ls.push_back(L);
          if (std::isfinite(r) && r > bestR)
          {
            bestR = r;
            bestL = L;
          }
        }
        const std::size_t bi =
          static_cast<std::size_t>(std::find(Ls.begin(), Ls.end(), bestL) - Ls.begin());
        if (bi > 0 && bi + 1 < rs.size() && rs[bi - 1] > -2.0 && rs[bi + 1] > -2.0)
        {
          const double den = rs[bi - 1] - 2.0 * rs[bi] + rs[bi + 1];
          if (den < 0.0)
          {
            bestL += fine * 0.5 * (rs[bi - 1] - rs[bi + 1]) / den;
          }
        }
        found.push_back({ bestR > -2.0 ? bestL : L0, bestR });
        how += (how.empty() ? "" : "; ") + std::string("clap at ") + text::number(pr.first, 6) +
          " s (IMU) / " + text::number(pr.second, 6) + " s (optical), lag " +
          text::number(found.back().first, 6) + " s (spike correlation " + text::number(bestR, 4) +
          ")";
      }
      // A clap whose two spikes do not correlate (r < 0.9: e.g. the markers occluded in it)
      // is not the same event seen twice: the others decide; with none left, the best one.
      double sumLag = 0.0, bestR = -2.0, bestLag = found.front().first;
      std::size_t used = 0;
      for (const auto& f : found)
      {
        if (f.second >= 0.9)
        {
          sumLag += f.first;
          ++used;
        }
        if (f.second > bestR)
        {
          bestR = f.second;
          bestLag = f.first;
        }
      }
      lag = (used > 0 ? sumLag / double(used) : bestLag) + o.manualOffsetSeconds;
      if (used < found.size())
      {
        how += used > 0 ? "; claps with spike correlation below 0.9 left out"
                        : "; no clap correlates by 0.9: the best one used";
      }
      res.syncNote = "claps: " + how + "; lag " + text::number(lag, 6) + " s";
      break;
    }
    case Sync::CrossCorrelation:
    {
      const Signal* si = angleSignal(a, o.syncJoint);
      const Signal* so = angleSignal(opt, o.syncJoint);
      if (!si || !so || o.syncComponent < 0 || si->components() <= o.syncComponent ||
        so->components() <= o.syncComponent)
      {
        throw Error("comparison: the joint '" + text::printable(o.syncJoint) + "' component " +
          std::to_string(o.syncComponent) + " to correlate is not in " +
          (!si ? "the IMU table" : "the optical table"));
      }
      std::vector<double> grid, ref;
      for (double t = opt.time.front(); t <= opt.time.back() + 1e-12; t += step)
      {
        grid.push_back(t);
        ref.push_back(sampleAt(opt.time, *so, o.syncComponent, t));
      }
      const long maxK = static_cast<long>(std::ceil(o.maxLagSeconds / step));
      std::vector<double> rs;
      double bestR = -2.0;
      long bestK = 0;
      std::vector<double> x(grid.size());
      for (long k = -maxK; k <= maxK; ++k)
      {
        const double L = double(k) * step;
        for (std::size_t i = 0; i < grid.size(); ++i)
        {
          x[i] = sampleAt(a.time, *si, o.syncComponent, grid[i] - L);
        }
        const double r = pearson(x, ref);
        rs.push_back(std::isfinite(r) ? r : -2.0);
        if (std::isfinite(r) && r > bestR)
        {
          bestR = r;
          bestK = k;
        }
      }
      if (bestR <= -2.0)
      {
        throw Error("comparison: the tables do not overlap within the maximum lag of " +
          text::number(o.maxLagSeconds) + " s; nothing to correlate");
      }
      double frac = 0.0;
      const std::size_t bi = static_cast<std::size_t>(bestK + maxK);
      if (bi > 0 && bi + 1 < rs.size() && rs[bi - 1] > -2.0 && rs[bi + 1] > -2.0)
      {
        const double den = rs[bi - 1] - 2.0 * rs[bi] + rs[bi + 1];
        if (den < 0.0)
        {
          frac = 0.5 * (rs[bi - 1] - rs[bi + 1]) / den;
        }
      }
      lag = (double(bestK) + frac) * step + o.manualOffsetSeconds;
      res.syncNote = "cross-correlation of " + o.syncJoint + "[" + std::to_string(o.syncComponent) +
        "]: r " + text::number(bestR, 4) + " at lag " + text::number(lag, 6) + " s";
      break;
    }
  }
  res.lagSeconds = lag;

  // 2. the common grid over the overlap (optical time)
  const double t0 = std::max(opt.time.front(), a.time.front() + lag);
  const double t1 = std::min(opt.time.back(), a.time.back() + lag);
  if (!(t1 > t0))
  {
    throw Error("comparison: the IMU (" + text::number(a.time.front() + lag, 6) + " to " +
      text::number(a.time.back() + lag, 6) + " s after the lag) and optical (" +
      text::number(opt.time.front(), 6) + " to " + text::number(opt.time.back(), 6) +
      " s) tables do not overlap in time: they cannot be compared");
  }
  SignalTable& al = res.aligned;
  for (double t = t0; t <= t1 + 1e-9 * step; t += step)
  {
    al.time.push_back(t);
  }
  al.samplingFrequency = res.rate;
  const std::size_t n = al.time.size();
  for (const Signal& si : a.signals)
  {
    if (si.type != "JNTANG")
    {
      continue;
    }
    const Signal* so = angleSignal(opt, jointOf(si));
    if (!so)
    {
      continue;
    }
    const int nc = std::min(si.components(), so->components());
    std::vector<std::string> names(si.componentNames.begin(), si.componentNames.begin() + nc);
    Signal& ai = al.addSignal(jointOf(si) + "_imu", "JNTANG", "deg", names);
    Signal& ao = al.addSignal(jointOf(si) + "_optical", "JNTANG", "deg", names);
    for (int c = 0; c < nc; ++c)
    {
      std::vector<double> x(n), y(n);
      for (std::size_t i = 0; i < n; ++i)
      {
        x[i] = sampleAt(a.time, si, c, al.time[i] - lag);
        y[i] = sampleAt(opt.time, *so, c, al.time[i]);
      }
      if (o.meanMatching)
      {
        double mx = 0, my = 0;
        std::size_t m = 0;
        for (std::size_t i = 0; i < n; ++i)
        {
          if (std::isfinite(x[i]) && std::isfinite(y[i]))
          {
            mx += x[i];
            my += y[i];
            ++m;
          }
        }
        if (m > 0)
        {
          for (double& v : x)
          {
            v += (my - mx) / double(m);
          }
        }
      }
      ComponentComparison row;
      row.joint = jointOf(si);
      row.component = c;
      row.name = names[static_cast<std::size_t>(c)];
      double s2 = 0, sd = 0, sdd = 0, loI = 1e300, hiI = -1e300, loO = 1e300, hiO = -1e300;
      for (std::size_t i = 0; i < n; ++i)
      {
        ai.at(i, c) = x[i];
        ao.at(i, c) = y[i];
        if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
        {
          continue;
        }
        const double d = wrap180(x[i] - y[i]);
        s2 += d * d;
        sd += d;
        sdd += d * d;
        loI = std::min(loI, x[i]);
        hiI = std::max(hiI, x[i]);
        loO = std::min(loO, y[i]);
        hiO = std::max(hiO, y[i]);
        ++row.samples;
      }
      if (row.samples < 3)
      {
        continue;
      }
      const double m = double(row.samples);
      row.meanOffset = sd / m;
      row.rmse = std::sqrt(s2 / m);
      const double var = std::max(0.0, sdd / m - row.meanOffset * row.meanOffset);
      row.rmseOffsetRemoved = std::sqrt(var);
      row.r = pearson(x, y);
      row.romImu = hiI - loI;
      row.romOptical = hiO - loO;
      const double sdSample = std::sqrt(var * m / std::max(1.0, m - 1.0));
      row.baBias = row.meanOffset;
      row.baLower = row.baBias - 1.96 * sdSample;
      row.baUpper = row.baBias + 1.96 * sdSample;
      res.rows.push_back(row);
    }
  }
  if (res.rows.empty())
  {
    throw Error("comparison: no joint angle is in both tables (<joint>_JNTANG with the same "
                "joint name) over their overlap");
  }
  res.optionsNote = "common rate " + text::number(res.rate, 6) + " Hz; mean matching " +
    (o.meanMatching ? "on" : "off") + "; IMU low-pass " +
    (o.imuLowPassHz > 0.0 ? std::to_string(o.imuLowPassOrder) + "th-order " +
          text::number(o.imuLowPassHz, 4) + " Hz zero-phase"
                          : std::string("off"));
  al.metadata["ComparisonLag"] = text::shortest(lag);
  al.metadata["ComparisonSync"] = res.syncNote;
  al.metadata["ComparisonOptions"] = res.optionsNote;
  return res;
}

} // namespace optical
} // namespace imu
