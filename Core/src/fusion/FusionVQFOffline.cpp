// SPDX-License-Identifier: BSD-3-Clause
// The offline VQF-type smoother (see imu/fusion/FusionVQF.h, "OFFLINE"): forward and
// backward passes for a bias estimate from past and future, then strapdown
// integration with that bias, zero-phase inclination and heading filtering.
// Our own construction from the filter's building blocks (the VQF paper only
// says that its offline variant also runs backwards in time).
#include "imu/fusion/FusionVQF.h"

#include "FusionVQFDetail.h"
#include "imu/conditioning/Butterworth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace imu
{
namespace fusion
{
using namespace vqfdetail;

namespace
{
// Linear interpolation of the non-finite entries of x (stride 1) from their
// finite neighbours; ends held. Returns false when nothing is finite.
bool bridge(std::vector<double>& x, const std::vector<unsigned char>& use)
{
  const std::size_t n = x.size();
  std::size_t prev = n;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!use[i])
    {
      continue;
    }
    if (prev == n)
    {
      for (std::size_t j = 0; j < i; ++j)
      {
        x[j] = x[i];
      }
    }
    else if (i > prev + 1)
    {
      for (std::size_t j = prev + 1; j < i; ++j)
      {
        const double f = double(j - prev) / double(i - prev);
        x[j] = x[prev] + f * (x[i] - x[prev]);
      }
    }
    prev = i;
  }
  if (prev == n)
  {
    return false;
  }
  for (std::size_t j = prev + 1; j < n; ++j)
  {
    x[j] = x[prev];
  }
  return true;
}

// Zero-phase smoothing of the samples with use[i] set, the others carrying
// no weight (normalised convolution: F(use x) / F(use) with F the zero-phase
// first-order filter), so a long excluded stretch is bridged by the weighted
// neighbourhood on both sides and an isolated sample counts only as one
// sample. Returns false when no sample is usable.
bool smoothWeighted(std::vector<double>& x, const std::vector<unsigned char>& use, double k)
{
  const std::size_t n = x.size();
  std::vector<double> num(n), den(n);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    den[i] = use[i] ? 1.0 : 0.0;
    num[i] = use[i] ? x[i] : 0.0;
    count += use[i];
  }
  if (count == 0)
  {
    return false;
  }
  std::vector<double> fallback(x);
  bridge(fallback, use);
  // both filters start from zero state so that the ratio is a proper weighted mean
  double yn = 0.0, yd = 0.0;
  for (std::size_t i = 0; i < n; ++i)
  {
    yn += k * (num[i] - yn);
    yd += k * (den[i] - yd);
    num[i] = yn;
    den[i] = yd;
  }
  yn = yd = 0.0;
  for (std::size_t j = n; j-- > 0;)
  {
    yn += k * (num[j] - yn);
    yd += k * (den[j] - yd);
    num[j] = yn;
    den[j] = yd;
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    x[i] = den[i] > 1e-250 ? num[i] / den[i] : fallback[i];
  }
  return true;
}

double median(std::vector<double> v)
{
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The offline disturbance check (see imu/fusion/FusionVQF.h, OFFLINE d.): each
// sample's dip in E6 (zero-phase inclination) against the trial's dip at rest,
// with a threshold from the spread at rest (magDipRobustK robust standard
// deviations, 1.4826 x median absolute deviation, at least magDipRobustFloor),
// a rejected sample's neighbours within magMinUndisturbedTime on either side
// rejected with it. Needs 1 s of rest (restBwd: the backward pass, reversed);
// when it would leave no sample, the streams' flags stand. Returns the number
// of usable samples.
std::size_t rejectDipOutliers(const Samples& in, const VQFParams& p, const std::vector<double>& q6,
  const std::vector<unsigned char>& headingUse, const std::vector<unsigned char>& restFwd,
  const std::vector<unsigned char>& restBwd, double fs, std::vector<unsigned char>& use,
  std::size_t count)
{
  const std::size_t n = in.n;
  std::vector<double> dip(n, 0.0);
  std::vector<double> restDip;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!headingUse[i])
    {
      continue;
    }
    double mE[3];
    qrotate(&q6[4 * i], in.mag + 3 * i, mE);
    dip[i] = std::atan2(mE[2], std::hypot(mE[0], mE[1]));
    if (restFwd[i] || restBwd[n - 1 - i])
    {
      restDip.push_back(dip[i]);
    }
  }
  if (restDip.size() < static_cast<std::size_t>(fs))
  {
    return count;
  }
  const double ref = median(restDip);
  for (double& d : restDip)
  {
    d = std::abs(d - ref);
  }
  const double th =
    std::max(p.magDipRobustK * 1.4826 * median(restDip), p.magDipRobustFloor * kDeg);
  if (!(th < p.magDipTh * kDeg))
  {
    return count; // no tighter than the streams' test
  }
  const std::size_t w = static_cast<std::size_t>(p.magMinUndisturbedTime * fs);
  std::vector<unsigned char> bad(n, 0);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (headingUse[i] && !(std::abs(dip[i] - ref) <= th))
    {
      const std::size_t lo = i > w ? i - w : 0, hi = std::min(n - 1, i + w);
      std::fill(bad.begin() + lo, bad.begin() + hi + 1, 1);
    }
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    kept += use[i] && !bad[i];
  }
  if (kept == 0)
  {
    return count;
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    use[i] = use[i] && !bad[i];
  }
  return kept;
}
} // namespace

void runVQFOffline(const Samples& in, const VQFParams& p, double* quatOut)
{
  checkSamples(in, quatOut);
  const std::size_t n = in.n;
  if (n == 0)
  {
    return;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // a. passes: forward, backward (from the forward's final bias), forward again
  // (from the backward's bias at the start)
  std::vector<double> qTmp(4 * n);
  PassRecord fwd1(n);
  VQFStream f1(p);
  runStream(f1, in, qTmp.data(), &fwd1);

  std::vector<double> tR(n), gR(3 * n), aR(3 * n), mR(in.mag ? 3 * n : 0);
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::size_t j = n - 1 - i;
    tR[i] = -in.time[j];
    for (int c = 0; c < 3; ++c)
    {
      gR[3 * i + c] = -in.gyr[3 * j + c];
      aR[3 * i + c] = in.acc[3 * j + c];
      if (in.mag)
      {
        mR[3 * i + c] = in.mag[3 * j + c];
      }
    }
  }
  Samples rev;
  rev.n = n;
  rev.time = tR.data();
  rev.gyr = gR.data();
  rev.acc = aR.data();
  rev.mag = in.mag ? mR.data() : nullptr;
  // The bias of a backward pass is the negated bias of the sensor.
  VQFStream fb(p);
  {
    double b[3];
    f1.bias(b);
    const double nb[3] = { -b[0], -b[1], -b[2] };
    if (f1.initialized())
    {
      fb.setBias(nb, f1.biasSigma());
    }
  }
  PassRecord bwd(n);
  runStream(fb, rev, qTmp.data(), &bwd);

  VQFStream f2(p);
  if (fb.initialized())
  {
    double b[3];
    fb.bias(b);
    const double nb[3] = { -b[0], -b[1], -b[2] };
    f2.setBias(nb, fb.biasSigma());
  }
  PassRecord fwd(n);
  runStream(f2, in, qTmp.data(), &fwd);

  // b. bias per sample: the two passes weighted by their variances
  std::vector<double> bias(3 * n, 0.0);
  std::vector<unsigned char> valid(n), magOk(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::size_t j = n - 1 - i;
    valid[i] = fwd.valid[i];
    for (int c = 0; c < 3; ++c)
    {
      const double vf = std::max(fwd.biasVar[3 * i + c], 1e-30);
      const double vb = std::max(bwd.biasVar[3 * j + c], 1e-30);
      const double bf = fwd.bias[3 * i + c];
      const double bb = -bwd.bias[3 * j + c];
      bias[3 * i + c] = (bf / vf + bb / vb) / (1.0 / vf + 1.0 / vb);
    }
    magOk[i] = fwd.valid[i] && !fwd.magDisturbed[i] && !bwd.magDisturbed[j];
  }

  // c. strapdown with the smoothed bias (the stream's step rules) and the
  // accelerometer in I
  std::vector<double> qGyr(4 * n, nan);
  std::vector<double> accI[3] = { std::vector<double>(n, nan), std::vector<double>(n, nan),
    std::vector<double>(n, nan) };
  {
    const double dt0 = firstStep(in);
    double tPrev = nan;
    double dtPrev = std::isfinite(dt0) ? dt0 : 0.01;
    // Start upright: the first valid sample's accelerometer is I's vertical, as the stream
    // initialises. From identity, a sensor that starts far from upright (worn upside
    // down, an arm in a T-pose) has gravity far from I's z, and the inclination
    // correction below, the shortest rotation onto z, turns the heading with every small
    // change of the low-passed direction (singular at 180 deg).
    double q[4] = { 1, 0, 0, 0 };
    for (std::size_t i = 0; i < n; ++i)
    {
      const double* a = in.acc + 3 * i;
      const double an = valid[i] ? std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) : 0.0;
      if (an > 1e-9)
      {
        if (1.0 + a[2] / an > 1e-9)
        {
          q[0] = 1.0 + a[2] / an;
          q[1] = a[1] / an;
          q[2] = -a[0] / an;
          qnormalize(q);
        }
        else
        {
          q[0] = 0.0; // upside down: half a turn about x
          q[1] = 1.0;
        }
        break;
      }
    }
    for (std::size_t i = 0; i < n; ++i)
    {
      const double* g = in.gyr + 3 * i;
      const double* a = in.acc + 3 * i;
      if (!valid[i])
      {
        if (!finite3(g) || !finite3(a))
        {
          tPrev = nan;
        }
        continue;
      }
      const double dt = std::isfinite(tPrev) ? in.time[i] - tPrev : dtPrev;
      tPrev = in.time[i];
      dtPrev = dt;
      const double w[3] = { g[0] - bias[3 * i], g[1] - bias[3 * i + 1], g[2] - bias[3 * i + 2] };
      const double rate = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
      const double angle = rate * dt;
      if (angle > 1e-300)
      {
        const double s = std::sin(0.5 * angle) / rate;
        const double dq[4] = { std::cos(0.5 * angle), s * w[0], s * w[1], s * w[2] };
        double qn[4];
        qmul(q, dq, qn);
        qnormalize(qn);
        std::copy(qn, qn + 4, q);
      }
      std::copy(q, q + 4, &qGyr[4 * i]);
      double ai[3];
      qrotate(q, a, ai);
      for (int c = 0; c < 3; ++c)
      {
        accI[c][i] = ai[c];
      }
    }
  }
  std::size_t validCount = 0;
  for (unsigned char v : valid)
  {
    validCount += v;
  }
  if (validCount == 0)
  {
    std::fill(quatOut, quatOut + 4 * n, nan);
    return;
  }
  // mean sampling rate over the valid span
  double fs = 0.0;
  {
    std::size_t first = 0, last = n - 1;
    while (!valid[first])
    {
      ++first;
    }
    while (!valid[last])
    {
      --last;
    }
    fs = last > first ? double(last - first) / (in.time[last] - in.time[first]) : 0.0;
    if (!(fs > 0.0) || !std::isfinite(fs))
    {
      fs = 1.0 / (std::isfinite(firstStep(in)) ? firstStep(in) : 0.01);
    }
  }
  const double fc = std::sqrt(2.0) / (2.0 * M_PI * p.tauAcc);
  const bool canFilter = fc < 0.45 * fs;
  for (auto& ch : accI)
  {
    bridge(ch, valid);
    if (canFilter)
    {
      const SosMatrix sos = butterworthSos(2, FilterBand::LowPass, fc, 0.0, fs);
      if (n > sosfiltfiltDefaultPadding(sos))
      {
        sosfiltfilt(sos, ch.data(), ch.data(), n);
      }
      else if (n > 1)
      {
        sosfiltfilt(sos, ch.data(), ch.data(), n, static_cast<long>(n) - 1);
      }
    }
  }

  // inclination per sample, then the heading disagreement in E6
  std::vector<double> q6(4 * n, nan);
  std::vector<double> heading(n, nan);
  std::vector<unsigned char> headingUse(n, 0);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!valid[i])
    {
      continue;
    }
    const double ax = accI[0][i], ay = accI[1][i], az = accI[2][i];
    const double an = std::sqrt(ax * ax + ay * ay + az * az);
    double qa[4] = { 1, 0, 0, 0 };
    if (an > 1e-9)
    {
      qa[0] = 1.0 + az / an;
      qa[1] = ay / an;
      qa[2] = -ax / an;
      qa[3] = 0.0;
      if (qa[0] < 1e-9)
      {
        qa[0] = 0.0;
        qa[1] = 1.0;
        qa[2] = 0.0;
      }
      qnormalize(qa);
    }
    qmul(qa, &qGyr[4 * i], &q6[4 * i]);
    if (in.mag && finite3(in.mag + 3 * i))
    {
      double mE[3];
      qrotate(&q6[4 * i], in.mag + 3 * i, mE);
      if (std::hypot(mE[0], mE[1]) > 0.0)
      {
        heading[i] = std::atan2(mE[0], mE[1]);
        headingUse[i] = 1;
      }
    }
  }
  std::vector<double> delta(n, 0.0);
  if (in.mag)
  {
    // usable: not flagged as disturbed by either pass (all when none is left)
    std::vector<unsigned char> use(n);
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i)
    {
      use[i] = headingUse[i] && (magOk[i] || !p.magDistRejectionEnabled);
      count += use[i];
    }
    if (p.magDistRejectionEnabled && p.magDipRobustK > 0.0)
    {
      count = rejectDipOutliers(in, p, q6, headingUse, fwd.rest, bwd.rest, fs, use, count);
    }
    if (count == 0)
    {
      use = headingUse;
    }
    // unwrap along the usable samples
    double prev = nan, offset = 0.0;
    for (std::size_t i = 0; i < n; ++i)
    {
      if (!use[i])
      {
        continue;
      }
      if (std::isfinite(prev))
      {
        offset += wrapPi(heading[i] - prev) - (heading[i] - prev);
      }
      prev = heading[i];
      delta[i] = heading[i] + offset;
    }
    const double kMag = 1.0 - std::exp(-1.0 / (fs * p.tauMag));
    std::vector<double> raw = delta;
    if (!smoothWeighted(delta, use, kMag))
    {
      std::fill(delta.begin(), delta.end(), 0.0);
    }
    else
    {
      // Robust re-smoothing (offline only): a disturbed field can pass the
      // norm and dip test by chance; such samples disagree with the smooth
      // heading offset. Samples off by more than 3 robust standard deviations
      // (1.4826 x median absolute residual, at least magOutlierFloor) are
      // dropped and the rest smoothed again.
      for (int iter = 0; iter < 2; ++iter)
      {
        std::vector<double> res;
        res.reserve(n);
        for (std::size_t i = 0; i < n; ++i)
        {
          if (use[i])
          {
            res.push_back(std::abs(wrapPi(raw[i] - delta[i])));
          }
        }
        if (res.empty())
        {
          break;
        }
        std::nth_element(res.begin(), res.begin() + res.size() / 2, res.end());
        const double th = std::max(3.0 * 1.4826 * res[res.size() / 2], p.magOutlierFloor * kDeg);
        std::vector<unsigned char> use2(use);
        std::vector<double> d2(raw);
        std::size_t kept = 0;
        for (std::size_t i = 0; i < n; ++i)
        {
          if (use2[i])
          {
            const double r = wrapPi(raw[i] - delta[i]);
            if (std::abs(r) > th)
            {
              use2[i] = 0;
            }
            d2[i] = delta[i] + r; // the unwrapped branch of the current estimate
          }
          kept += use2[i];
        }
        if (kept == 0 || !smoothWeighted(d2, use2, kMag))
        {
          break;
        }
        delta.swap(d2);
        use.swap(use2);
      }
    }
  }

  for (std::size_t i = 0; i < n; ++i)
  {
    double* q = quatOut + 4 * i;
    if (!valid[i])
    {
      q[0] = q[1] = q[2] = q[3] = nan;
      continue;
    }
    const double qz[4] = { std::cos(0.5 * delta[i]), 0.0, 0.0, std::sin(0.5 * delta[i]) };
    qmul(qz, &q6[4 * i], q);
    qnormalize(q);
  }
}

} // namespace fusion
} // namespace imu
