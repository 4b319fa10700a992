// SPDX-License-Identifier: BSD-3-Clause
// The offline VQF-type smoother (see imu/fusion/FusionVQF.h, "OFFLINE"): forward and
// backward passes for a bias estimate from past and future, then strapdown
// integration with that bias, zero-phase inclination and heading filtering.
// Our own construction from the filter's building blocks (the VQF paper only
// says that its offline variant also runs backwards in time).
//
// Speed (issue: offline VQF >= 1.2 M samples/s on one core, results unchanged to
// the bit): the passes compute only what is used later (no quaternions; the
// first pass without the magnetometer, which enters only the heading and the
// disturbance flags, the other two without following the heading; the
// backward pass reverses the trial a block at a time, not all of it), the fused
// bias is formed while the second forward pass runs, the smoother's quaternions
// are built in the output array, and the per-sample arrays come from a
// per-thread workspace kept between calls (fresh pages cost as much as the
// arithmetic). Every value is computed by the same operations in the same
// order as before.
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
/// The per-sample arrays of one runVQFOffline call, 104 bytes per sample: an
/// array whose last reader has run lends its memory to the later steps. Kept
/// per thread between calls (up to kMaxKeptBytes), so that a run of trials, or
/// of sensors, reuses the same pages (fresh pages cost as much as the
/// arithmetic); the contents are not cleared: every array is written before it
/// is read (or filled where the algorithm needs a start value).
struct Workspace
{
  /// 6n: the backward pass's bias (3) and variance (3) per sample, read by the
  /// second forward pass; then heading, dip, delta, raw, d2, res (n each)
  std::vector<double> a;
  /// 3n: the fused bias, read by the strapdown; then num, den, fallback (n each)
  std::vector<double> b;
  std::vector<double> c; ///< 3n: the accelerometer in I, channel after channel
  /// 8n: bwdFlags (bit 0 magnetometer disturbed, bit 1 rest, backward order),
  /// valid, magOk, restFwd, headingUse, use, use2, bad
  std::vector<unsigned char> flags;
  std::size_t bytes() const
  {
    return (this->a.capacity() + this->b.capacity() + this->c.capacity()) * sizeof(double) +
      this->flags.capacity();
  }
};
/// Larger workspaces are released after the call (a one-hour trial at 148 Hz
/// needs 55 MB).
constexpr std::size_t kMaxKeptBytes = std::size_t(128) << 20;

/// v with at least n elements (the contents are whatever was there).
template <class T>
T* sized(std::vector<T>& v, std::size_t n)
{
  if (v.size() < n)
  {
    v.resize(n);
  }
  return v.data();
}

// Linear interpolation of the entries of x (stride 1) with use[i] == 0 from
// their usable neighbours; ends held. Returns false when nothing is usable.
// Reads x only where use is set.
bool bridge(double* x, const unsigned char* use, std::size_t n)
{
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
// sample. Returns false when no sample is usable. Where the weight has decayed
// to nothing (den <= 1e-250, far inside a very long excluded stretch) the
// linear bridge of x is used; it is only made when some sample needs it.
// scratch: 3n doubles.
bool smoothWeighted(double* x, const unsigned char* use, std::size_t n, double k, double* scratch)
{
  double* const num = scratch;
  double* const den = num + n;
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
  bool needFallback = false;
  for (std::size_t j = n; j-- > 0;)
  {
    yn += k * (num[j] - yn);
    yd += k * (den[j] - yd);
    num[j] = yn;
    den[j] = yd;
    needFallback = needFallback || !(yd > 1e-250);
  }
  if (!needFallback)
  {
    for (std::size_t i = 0; i < n; ++i)
    {
      x[i] = num[i] / den[i];
    }
    return true;
  }
  double* const fallback = den + n;
  std::copy(x, x + n, fallback);
  bridge(fallback, use, n);
  for (std::size_t i = 0; i < n; ++i)
  {
    x[i] = den[i] > 1e-250 ? num[i] / den[i] : fallback[i];
  }
  return true;
}

// The value of rank v.size() / 2 (v reordered).
double medianInPlace(double* v, std::size_t n)
{
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

// The offline disturbance check (see imu/fusion/FusionVQF.h, OFFLINE d.): each
// sample's dip in E6 (zero-phase inclination; `dip`, set where headingUse is)
// against the trial's dip at rest, with a threshold from the spread at rest
// (magDipRobustK robust standard deviations, 1.4826 x median absolute
// deviation, at least magDipRobustFloor), a rejected sample's neighbours within
// magMinUndisturbedTime on either side rejected with it. Needs 1 s of rest
// (bit 1 of bwdFlags: the backward pass's, reversed); when it would leave no
// sample, the streams' flags stand. Returns the number of usable samples.
// restDip, sorted and bad: scratch of n each.
std::size_t rejectDipOutliers(std::size_t n, const VQFParams& p, const double* dip,
  const unsigned char* headingUse, const unsigned char* restFwd, const unsigned char* bwdFlags,
  double fs, unsigned char* use, std::size_t count, double* restDip, double* sorted,
  unsigned char* bad)
{
  std::size_t nRest = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (headingUse[i] && (restFwd[i] || (bwdFlags[n - 1 - i] & 2)))
    {
      restDip[nRest++] = dip[i];
    }
  }
  if (nRest < static_cast<std::size_t>(fs))
  {
    return count;
  }
  // the median of a copy, so that the deviations below come in the samples' order
  std::copy(restDip, restDip + nRest, sorted);
  const double ref = medianInPlace(sorted, nRest);
  for (std::size_t k = 0; k < nRest; ++k)
  {
    restDip[k] = std::abs(restDip[k] - ref);
  }
  const double th =
    std::max(p.magDipRobustK * 1.4826 * medianInPlace(restDip, nRest), p.magDipRobustFloor * kDeg);
  if (!(th < p.magDipTh * kDeg))
  {
    return count; // no tighter than the streams' test
  }
  const std::size_t w = static_cast<std::size_t>(p.magMinUndisturbedTime * fs);
  std::fill(bad, bad + n, 0);
  // [lo, hi] around each rejected sample; `filled`: bad is set below it from the
  // windows so far (the windows come in order of i, so only their new part is filled)
  std::size_t filled = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (headingUse[i] && !(std::abs(dip[i] - ref) <= th))
    {
      const std::size_t lo = std::max(i > w ? i - w : 0, filled), hi = std::min(n - 1, i + w);
      if (lo <= hi)
      {
        std::fill(bad + lo, bad + hi + 1, 1);
        filled = hi + 1;
      }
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

void runOffline(const Samples& in, const VQFParams& p, double* quatOut, Workspace& ws)
{
  const std::size_t n = in.n;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double dt0 = firstStep(in); // the step of the first sample (NaN: none)

  // a. passes: forward, backward (from the forward's final bias), forward again
  // (from the backward's bias at the start). Of the first pass only the final
  // bias is used, which the magnetometer does not enter (it changes the heading
  // offset and the disturbance state only): it runs 6D.
  alignas(64) VQFStream f1(p);
  {
    Samples in6 = in;
    in6.mag = nullptr;
    StreamCursor cursor{ nan, std::isfinite(dt0) ? dt0 : 0.01 };
    runStreamLoop(f1, in6, cursor, [](std::size_t, const VQFStream&, bool) {});
  }
  // The bias of a backward pass is the negated bias of the sensor.
  alignas(64) VQFStream fb(p);
  fb.setHeadingTracking(false); // of this pass and the next: bias and disturbance flags
  if (f1.initialized())
  {
    double b[3];
    f1.bias(b);
    const double nb[3] = { -b[0], -b[1], -b[2] };
    fb.setBias(nb, f1.biasSigma());
  }
  double* const bwd = sized(ws.a, 6 * n);
  unsigned char* const bwdFlags = sized(ws.flags, 8 * n);
  {
    const double dt0R = firstStepReversed(in);
    StreamCursor cursor{ nan, std::isfinite(dt0R) ? dt0R : 0.01 };
    // The time-reversed trial (times and gyroscope negated, the last row first),
    // made a block at a time: the pass sees exactly the reversed copy of the whole
    // trial, which is not made (and the stream reads its input from memory
    // written well before, not from a store just made, which stalls it).
    constexpr std::size_t kBlock = 256;
    double tR[kBlock], gR[3 * kBlock], aR[3 * kBlock], mR[3 * kBlock];
    for (std::size_t b0 = 0; b0 < n; b0 += kBlock)
    {
      const std::size_t len = std::min(kBlock, n - b0);
      for (std::size_t k = 0; k < len; ++k)
      {
        const std::size_t j = n - 1 - (b0 + k);
        tR[k] = -in.time[j];
        for (int c = 0; c < 3; ++c)
        {
          gR[3 * k + c] = -in.gyr[3 * j + c];
          aR[3 * k + c] = in.acc[3 * j + c];
          if (in.mag)
          {
            mR[3 * k + c] = in.mag[3 * j + c];
          }
        }
      }
      Samples block;
      block.n = len;
      block.time = tR;
      block.gyr = gR;
      block.acc = aR;
      block.mag = in.mag ? mR : nullptr;
      double* const rec = bwd + 6 * b0;
      unsigned char* const recFlags = bwdFlags + b0;
      runStreamLoop(fb, block, cursor,
        [rec, recFlags](std::size_t i, const VQFStream& f, bool ok)
        {
          f.bias(rec + 6 * i);
          f.biasVariance(rec + 6 * i + 3);
          recFlags[i] =
            static_cast<unsigned char>((f.magDisturbed() ? 1 : 0) | (ok && f.rest() ? 2 : 0));
        });
    }
  }

  // b. bias per sample: the two passes weighted by their variances, formed as
  // the second forward pass goes
  alignas(64) VQFStream f2(p);
  f2.setHeadingTracking(false);
  if (fb.initialized())
  {
    double b[3];
    fb.bias(b);
    const double nb[3] = { -b[0], -b[1], -b[2] };
    f2.setBias(nb, fb.biasSigma());
  }
  double* const bias = sized(ws.b, 3 * n);
  unsigned char* const valid = bwdFlags + n;
  unsigned char* const magOk = bwdFlags + 2 * n;
  unsigned char* const restFwd = bwdFlags + 3 * n;
  {
    StreamCursor cursor{ nan, std::isfinite(dt0) ? dt0 : 0.01 };
    runStreamLoop(f2, in, cursor,
      [n, bwd, bwdFlags, bias, valid, magOk, restFwd](std::size_t i, const VQFStream& f, bool ok)
      {
        const std::size_t j = n - 1 - i;
        valid[i] = ok ? 1 : 0;
        double fb3[3], fv3[3];
        f.bias(fb3);
        f.biasVariance(fv3);
        for (int c = 0; c < 3; ++c)
        {
          const double vf = std::max(fv3[c], 1e-30);
          const double vb = std::max(bwd[6 * j + 3 + c], 1e-30);
          const double bf = fb3[c];
          const double bb = -bwd[6 * j + c];
          bias[3 * i + c] = (bf / vf + bb / vb) / (1.0 / vf + 1.0 / vb);
        }
        magOk[i] = ok && !f.magDisturbed() && !(bwdFlags[j] & 1);
        restFwd[i] = ok && f.rest() ? 1 : 0;
      });
  }

  // c. strapdown with the smoothed bias (the stream's step rules) and the
  // accelerometer in I; the orientation qGyr goes into quatOut (valid samples)
  double* const accI = sized(ws.c, 3 * n);
  double* const accCh[3] = { accI, accI + n, accI + 2 * n };
  std::size_t validCount = 0;
  {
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
      ++validCount;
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
      std::copy(q, q + 4, quatOut + 4 * i);
      double ai[3];
      qrotate(q, a, ai);
      for (int c = 0; c < 3; ++c)
      {
        accCh[c][i] = ai[c];
      }
    }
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
      fs = 1.0 / (std::isfinite(dt0) ? dt0 : 0.01);
    }
  }
  const double fc = std::sqrt(2.0) / (2.0 * M_PI * p.tauAcc);
  const bool canFilter = fc < 0.45 * fs;
  for (double* ch : accCh)
  {
    bridge(ch, valid, n); // every invalid entry set (there is a valid one)
  }
  if (canFilter)
  {
    const SosMatrix sos = butterworthSos(2, FilterBand::LowPass, fc, 0.0, fs);
    if (n > sosfiltfiltDefaultPadding(sos))
    {
      // the three channels in lockstep: per channel the operations of sosfiltfilt
      sosfiltfiltChannels(sos, accCh, accCh, 3, n);
    }
    else if (n > 1)
    {
      for (double* ch : accCh)
      {
        sosfiltfilt(sos, ch, ch, n, static_cast<long>(n) - 1);
      }
    }
  }

  // inclination per sample (q6 replaces qGyr in quatOut), then the heading
  // disagreement in E6 and the dip the outlier test needs
  const bool dipTest = in.mag && p.magDistRejectionEnabled && p.magDipRobustK > 0.0;
  // (the backward pass's record is no longer needed: its memory holds these)
  double* const heading = in.mag ? bwd : nullptr;
  double* const dip = dipTest ? bwd + n : nullptr;
  unsigned char* const headingUse = in.mag ? bwdFlags + 4 * n : nullptr;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (headingUse)
    {
      headingUse[i] = 0;
    }
    if (!valid[i])
    {
      continue;
    }
    const double ax = accCh[0][i], ay = accCh[1][i], az = accCh[2][i];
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
    double* const q6 = quatOut + 4 * i;
    {
      const double qg[4] = { q6[0], q6[1], q6[2], q6[3] };
      qmul(qa, qg, q6);
    }
    if (in.mag && finite3(in.mag + 3 * i))
    {
      double mE[3];
      qrotate(q6, in.mag + 3 * i, mE);
      const double h = std::hypot(mE[0], mE[1]);
      if (h > 0.0)
      {
        heading[i] = std::atan2(mE[0], mE[1]);
        headingUse[i] = 1;
        if (dip)
        {
          dip[i] = std::atan2(mE[2], h);
        }
      }
    }
  }
  double* const delta = bwd + 2 * n;
  std::fill(delta, delta + n, 0.0);
  if (in.mag)
  {
    // usable: not flagged as disturbed by either pass (all when none is left)
    unsigned char* use = bwdFlags + 5 * n;
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i)
    {
      use[i] = headingUse[i] && (magOk[i] || !p.magDistRejectionEnabled);
      count += use[i];
    }
    if (dipTest)
    {
      count = rejectDipOutliers(n, p, dip, headingUse, restFwd, bwdFlags, fs, use, count,
        bwd + 5 * n, bias + 2 * n, bwdFlags + 7 * n);
    }
    if (count == 0)
    {
      std::copy(headingUse, headingUse + n, use);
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
    double* const raw = bwd + 3 * n;
    std::copy(delta, delta + n, raw);
    if (!smoothWeighted(delta, use, n, kMag, bias)) // (the fused bias's memory as scratch)
    {
      std::fill(delta, delta + n, 0.0);
    }
    else
    {
      // Robust re-smoothing (offline only): a disturbed field can pass the
      // norm and dip test by chance; such samples disagree with the smooth
      // heading offset. Samples off by more than 3 robust standard deviations
      // (1.4826 x median absolute residual, at least magOutlierFloor) are
      // dropped and the rest smoothed again.
      double* cur = delta;         // the current estimate (delta or d2)
      double* other = bwd + 4 * n; // d2
      unsigned char* use2 = bwdFlags + 6 * n;
      double* const res = bwd + 5 * n;
      for (int iter = 0; iter < 2; ++iter)
      {
        std::size_t nRes = 0;
        for (std::size_t i = 0; i < n; ++i)
        {
          if (use[i])
          {
            res[nRes++] = std::abs(wrapPi(raw[i] - cur[i]));
          }
        }
        if (nRes == 0)
        {
          break;
        }
        const double th =
          std::max(3.0 * 1.4826 * medianInPlace(res, nRes), p.magOutlierFloor * kDeg);
        std::copy(use, use + n, use2);
        std::copy(raw, raw + n, other);
        std::size_t kept = 0;
        for (std::size_t i = 0; i < n; ++i)
        {
          if (use2[i])
          {
            const double r = wrapPi(raw[i] - cur[i]);
            if (std::abs(r) > th)
            {
              use2[i] = 0;
            }
            other[i] = cur[i] + r; // the unwrapped branch of the current estimate
          }
          kept += use2[i];
        }
        if (kept == 0 || !smoothWeighted(other, use2, n, kMag, bias))
        {
          break;
        }
        std::swap(cur, other);
        std::swap(use, use2);
      }
      if (cur != delta)
      {
        std::copy(cur, cur + n, delta);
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
    const double q6[4] = { q[0], q[1], q[2], q[3] };
    qmul(qz, q6, q);
    qnormalize(q);
  }
}
} // namespace

void runVQFOffline(const Samples& in, const VQFParams& p, double* quatOut)
{
  checkSamples(in, quatOut);
  if (in.n == 0)
  {
    return;
  }
  thread_local Workspace ws;
  runOffline(in, p, quatOut, ws);
  if (ws.bytes() > kMaxKeptBytes)
  {
    ws = Workspace();
  }
}

} // namespace fusion
} // namespace imu
