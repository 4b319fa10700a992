// SPDX-License-Identifier: BSD-3-Clause
// Butterworth design and second-order-section filtering; see Butterworth.h for
// the mathematics and how each step corresponds to scipy.signal.
#include "imu/conditioning/Butterworth.h"

#include "imu/base/Text.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace imu
{

namespace
{
using Complex = std::complex<double>;
using ComplexVector = std::vector<Complex>;

constexpr double Pi = 3.14159265358979323846;

/// Complex division by Smith's method, the rounding numpy uses (so that
/// exactly symmetric designs tie, and break ties, the way scipy's do).
Complex divide(const Complex& a, const Complex& b)
{
  const double ar = a.real(), ai = a.imag(), br = b.real(), bi = b.imag();
  if (std::abs(br) >= std::abs(bi))
  {
    if (br == 0.0 && bi == 0.0)
    {
      return { ar / std::abs(br), ai / std::abs(bi) };
    }
    const double rat = bi / br;
    const double scl = 1.0 / (br + bi * rat);
    return { (ar + ai * rat) * scl, (ai - ar * rat) * scl };
  }
  const double rat = br / bi;
  const double scl = 1.0 / (bi + br * rat);
  return { (ar * rat + ai) * scl, (ai * rat - ar) * scl };
}

std::string formatNumber(double v)
{
  return text::number(v, 10);
}

void checkCutoff(double f, const char* what, double fs)
{
  if (!(f > 0.0) || !(f < 0.5 * fs))
  {
    throw std::invalid_argument(std::string(what) + " " + formatNumber(f) + " Hz is outside (0, " +
      formatNumber(0.5 * fs) +
      ") Hz: it must be above 0 and below the Nyquist frequency, half the sampling rate of " +
      formatNumber(fs) + " Hz");
  }
}

// --- Frequency transformations of the analog prototype (zeros, poles, gain) ---
// Each is the substitution of s named in the header; `degree` is the number of
// zeros at infinity (poles minus zeros), which the substitution moves.

void lowpassToLowpass(ComplexVector& z, ComplexVector& p, double& k, double w0)
{
  const int degree = static_cast<int>(p.size() - z.size());
  for (auto& v : z)
  {
    v *= w0;
  }
  for (auto& v : p)
  {
    v *= w0;
  }
  k *= std::pow(w0, degree);
}

Complex productOfNegated(const ComplexVector& v)
{
  Complex prod(1.0, 0.0);
  for (const auto& x : v)
  {
    prod *= -x;
  }
  return prod;
}

void lowpassToHighpass(ComplexVector& z, ComplexVector& p, double& k, double w0)
{
  const std::size_t degree = p.size() - z.size();
  k *= divide(productOfNegated(z), productOfNegated(p)).real();
  for (auto& v : z)
  {
    v = divide(w0, v);
  }
  for (auto& v : p)
  {
    v = divide(w0, v);
  }
  z.insert(z.end(), degree, Complex(0.0, 0.0)); // zeros at infinity -> s = 0
}

/// Each root r of the low-pass becomes the two roots of s^2 - r*bw*s + w0^2.
ComplexVector splitRoots(const ComplexVector& scaled, double w0)
{
  ComplexVector out;
  out.reserve(2 * scaled.size());
  for (const auto& r : scaled)
  {
    out.push_back(r + std::sqrt(r * r - w0 * w0));
  }
  for (const auto& r : scaled)
  {
    out.push_back(r - std::sqrt(r * r - w0 * w0));
  }
  return out;
}

void lowpassToBandpass(ComplexVector& z, ComplexVector& p, double& k, double w0, double bw)
{
  const std::size_t degree = p.size() - z.size();
  for (auto& v : z)
  {
    v = v * bw / 2.0;
  }
  for (auto& v : p)
  {
    v = v * bw / 2.0;
  }
  z = splitRoots(z, w0);
  p = splitRoots(p, w0);
  z.insert(z.end(), degree, Complex(0.0, 0.0));
  k *= std::pow(bw, static_cast<int>(degree));
}

void lowpassToBandstop(ComplexVector& z, ComplexVector& p, double& k, double w0, double bw)
{
  const std::size_t degree = p.size() - z.size();
  k *= divide(productOfNegated(z), productOfNegated(p)).real();
  for (auto& v : z)
  {
    v = divide(bw / 2.0, v);
  }
  for (auto& v : p)
  {
    v = divide(bw / 2.0, v);
  }
  z = splitRoots(z, w0);
  p = splitRoots(p, w0);
  z.insert(z.end(), degree, Complex(0.0, w0)); // zeros at infinity -> s = +-j w0
  z.insert(z.end(), degree, Complex(0.0, -w0));
}

/// Bilinear transform s -> 4 (z - 1)/(z + 1) (sampling interval normalised to 2).
void bilinear(ComplexVector& z, ComplexVector& p, double& k)
{
  const std::size_t degree = p.size() - z.size();
  const double fs2 = 4.0;
  Complex num(1.0, 0.0);
  Complex den(1.0, 0.0);
  for (const auto& v : z)
  {
    num *= fs2 - v;
  }
  for (const auto& v : p)
  {
    den *= fs2 - v;
  }
  k *= divide(num, den).real();
  for (auto& v : z)
  {
    v = divide(fs2 + v, fs2 - v);
  }
  for (auto& v : p)
  {
    v = divide(fs2 + v, fs2 - v);
  }
  z.insert(z.end(), degree, Complex(-1.0, 0.0)); // zeros at infinity -> z = -1
}

// --- zpk -> sos, following the "nearest" pairing rule scipy documents -------

bool isReal(const Complex& v)
{
  return v.imag() == 0.0;
}

/// Splits roots into one representative (imag > 0) per conjugate pair, sorted
/// by real part then |imag|, followed by the real roots (imag forced to 0)
/// sorted by value. Roots count as real within 100 eps relative.
ComplexVector conjugateRepresentatives(ComplexVector z)
{
  if (z.empty())
  {
    return z;
  }
  const double tol = 100.0 * std::numeric_limits<double>::epsilon();
  std::stable_sort(z.begin(), z.end(),
    [](const Complex& a, const Complex& b)
    {
      if (a.real() != b.real())
      {
        return a.real() < b.real();
      }
      return std::abs(a.imag()) < std::abs(b.imag());
    });
  ComplexVector reals;
  ComplexVector positive;
  ComplexVector negative;
  for (const auto& v : z)
  {
    if (std::abs(v.imag()) <= tol * std::abs(v))
    {
      reals.emplace_back(v.real(), 0.0);
    }
    else if (v.imag() > 0.0)
    {
      positive.push_back(v);
    }
    else
    {
      negative.push_back(v);
    }
  }
  if (positive.size() != negative.size())
  {
    throw std::logic_error("zpkToSos: a complex root has no conjugate");
  }
  // Runs of (nearly) equal real part are ordered by |imag| so that the two
  // halves line up pair by pair.
  const std::size_t m = positive.size();
  const auto byImag = [](const Complex& a, const Complex& b)
  { return std::abs(a.imag()) < std::abs(b.imag()); };
  std::size_t start = 0;
  while (start < m)
  {
    std::size_t stop = start + 1;
    while (stop < m &&
      positive[stop].real() - positive[stop - 1].real() <= tol * std::abs(positive[stop - 1]))
    {
      ++stop;
    }
    if (stop - start > 1)
    {
      std::stable_sort(positive.begin() + start, positive.begin() + stop, byImag);
      std::stable_sort(negative.begin() + start, negative.begin() + stop, byImag);
    }
    start = stop;
  }
  ComplexVector out;
  out.reserve(m + reals.size());
  for (std::size_t i = 0; i < m; ++i)
  {
    if (std::abs(positive[i] - std::conj(negative[i])) > tol * std::abs(negative[i]))
    {
      throw std::logic_error("zpkToSos: a complex root has no conjugate");
    }
    out.push_back((positive[i] + std::conj(negative[i])) / 2.0);
  }
  out.insert(out.end(), reals.begin(), reals.end());
  return out;
}

/// Index of the root closest to the unit circle (first of equals).
std::size_t closestToUnitCircle(const ComplexVector& p, bool realOnly = false)
{
  std::size_t best = p.size();
  double bestDistance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
  {
    if (realOnly && !isReal(p[i]))
    {
      continue;
    }
    const double d = std::abs(1.0 - std::abs(p[i]));
    if (best == p.size() || d < bestDistance)
    {
      best = i;
      bestDistance = d;
    }
  }
  return best;
}

enum class Which
{
  Real,
  Complex,
  Any
};

/// Index of the element of `from` nearest to `to` among the kind asked for
/// (stable: the lowest index among equal distances).
std::size_t nearest(const ComplexVector& from, const Complex& to, Which which)
{
  std::vector<std::size_t> order(from.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(),
    [&](std::size_t a, std::size_t b) { return std::abs(from[a] - to) < std::abs(from[b] - to); });
  for (const std::size_t i : order)
  {
    if (which == Which::Any || (which == Which::Real) == isReal(from[i]))
    {
      return i;
    }
  }
  throw std::logic_error("zpkToSos: no root of the requested kind left to pair");
}

Complex take(ComplexVector& v, std::size_t i)
{
  const Complex value = v[i];
  v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
  return value;
}

/// Coefficients of (x - r1)(x - r2), real parts.
std::array<double, 3> quadratic(const Complex& r1, const Complex& r2)
{
  const Complex c1 = -r2 + -r1;
  const Complex c2 = (-r1) * (-r2);
  return { 1.0, c1.real(), c2.real() };
}

SosSection section(const Complex& z1, const Complex& z2, const Complex& p1, const Complex& p2)
{
  const auto b = quadratic(z1, z2);
  const auto a = quadratic(p1, p2);
  return { b[0], b[1], b[2], a[0], a[1], a[2] };
}

std::size_t countReal(const ComplexVector& v)
{
  return static_cast<std::size_t>(std::count_if(v.begin(), v.end(), isReal));
}

// --- the filtering kernel ---------------------------------------------------

/// One pass of NS sections over K channels in lockstep (independent
/// recurrences interleave, hiding the latency of each one). Coefficients and
/// state are local arrays the compiler keeps in registers (or spills to L1).
/// `state` is laid out [k][section][2].
template <int NS, int K>
void passLanes(
  const SosMatrix& sos, double* const* lanes, std::size_t n, bool backward, double* state)
{
  double b0[NS], b1[NS], b2[NS], a1[NS], a2[NS];
  for (int s = 0; s < NS; ++s)
  {
    b0[s] = sos[s][0];
    b1[s] = sos[s][1];
    b2[s] = sos[s][2];
    a1[s] = sos[s][4];
    a2[s] = sos[s][5];
  }
  double s0[K][NS], s1[K][NS];
  double* ptr[K];
  for (int k = 0; k < K; ++k)
  {
    ptr[k] = lanes[k];
    for (int s = 0; s < NS; ++s)
    {
      s0[k][s] = state[(k * NS + s) * 2];
      s1[k][s] = state[(k * NS + s) * 2 + 1];
    }
  }
  const std::ptrdiff_t step = backward ? -1 : 1;
  std::ptrdiff_t i = backward ? static_cast<std::ptrdiff_t>(n) - 1 : 0;
  for (std::size_t count = 0; count < n; ++count, i += step)
  {
    for (int k = 0; k < K; ++k)
    {
      double x = ptr[k][i];
      for (int s = 0; s < NS; ++s)
      {
        // The transposed direct form II step of scipy's sosfilt, same
        // operation order.
        const double y = b0[s] * x + s0[k][s];
        s0[k][s] = b1[s] * x - a1[s] * y + s1[k][s];
        s1[k][s] = b2[s] * x - a2[s] * y;
        x = y;
      }
      ptr[k][i] = x;
    }
  }
  for (int k = 0; k < K; ++k)
  {
    for (int s = 0; s < NS; ++s)
    {
      state[(k * NS + s) * 2] = s0[k][s];
      state[(k * NS + s) * 2 + 1] = s1[k][s];
    }
  }
}

template <int NS>
void passLanesK(const SosMatrix& sos, double* const* lanes, std::size_t k, std::size_t n,
  bool backward, double* state)
{
  switch (k)
  {
    case 1:
      passLanes<NS, 1>(sos, lanes, n, backward, state);
      break;
    case 2:
      passLanes<NS, 2>(sos, lanes, n, backward, state);
      break;
    case 3:
      passLanes<NS, 3>(sos, lanes, n, backward, state);
      break;
    case 4:
      passLanes<NS, 4>(sos, lanes, n, backward, state);
      break;
    default:
      throw std::logic_error("passLanes: 1 to 4 lanes");
  }
}

constexpr std::size_t MaxLanes = 4;

/// One sosfilt pass over k <= 4 channels of n samples in place.
void pass(const SosMatrix& sos, double* const* lanes, std::size_t k, std::size_t n, bool backward,
  double* state)
{
  switch (sos.size())
  {
    case 1:
      passLanesK<1>(sos, lanes, k, n, backward, state);
      break;
    case 2:
      passLanesK<2>(sos, lanes, k, n, backward, state);
      break;
    case 3:
      passLanesK<3>(sos, lanes, k, n, backward, state);
      break;
    case 4:
      passLanesK<4>(sos, lanes, k, n, backward, state);
      break;
    case 5:
      passLanesK<5>(sos, lanes, k, n, backward, state);
      break;
    case 6:
      passLanesK<6>(sos, lanes, k, n, backward, state);
      break;
    case 7:
      passLanesK<7>(sos, lanes, k, n, backward, state);
      break;
    case 8:
      passLanesK<8>(sos, lanes, k, n, backward, state);
      break;
    default:
      // Any other length (e.g. a hand-made cascade): the generic loop.
      for (std::size_t lane = 0; lane < k; ++lane)
      {
        double* x = lanes[lane];
        double* st = state + lane * sos.size() * 2;
        for (std::size_t c = 0; c < n; ++c)
        {
          const std::size_t i = backward ? n - 1 - c : c;
          double v = x[i];
          for (std::size_t s = 0; s < sos.size(); ++s)
          {
            const double y = sos[s][0] * v + st[2 * s];
            st[2 * s] = sos[s][1] * v - sos[s][4] * y + st[2 * s + 1];
            st[2 * s + 1] = sos[s][2] * v - sos[s][5] * y;
            v = y;
          }
          x[i] = v;
        }
      }
  }
}

void checkSos(const SosMatrix& sos)
{
  if (sos.empty())
  {
    throw std::invalid_argument("second-order sections: none given");
  }
  for (const auto& s : sos)
  {
    if (s[3] != 1.0)
    {
      throw std::invalid_argument("second-order sections: a0 must be 1 in every section");
    }
  }
}

/// Zero-phase filtering of k <= 4 equal-length channels with padding edge
/// (scratch: k buffers of n + 2 edge samples).
void filtfiltLanes(const SosMatrix& sos, const std::vector<std::array<double, 2>>& zi,
  const double* const* in, double* const* out, std::size_t k, std::size_t n, std::size_t edge,
  std::vector<double>& scratch, std::size_t inStride = 1, std::size_t outStride = 1)
{
  const std::size_t len = n + 2 * edge;
  if (scratch.size() < k * len)
  {
    scratch.resize(k * len);
  }
  double* lanes[MaxLanes] = {};
  std::vector<double> state(k * sos.size() * 2);
  for (std::size_t lane = 0; lane < k; ++lane)
  {
    double* ext = scratch.data() + lane * len;
    lanes[lane] = ext;
    const double* x = in[lane];
    // Odd extension: point reflection of the signal about its end samples.
    const std::size_t st = inStride;
    for (std::size_t j = 0; j < edge; ++j)
    {
      ext[j] = 2.0 * x[0] - x[(edge - j) * st];
      ext[edge + n + j] = 2.0 * x[(n - 1) * st] - x[(n - 2 - j) * st];
    }
    for (std::size_t i = 0; i < n; ++i)
    {
      ext[edge + i] = x[i * st];
    }
    for (std::size_t s = 0; s < sos.size(); ++s)
    {
      state[(lane * sos.size() + s) * 2] = zi[s][0] * ext[0];
      state[(lane * sos.size() + s) * 2 + 1] = zi[s][1] * ext[0];
    }
  }
  pass(sos, lanes, k, len, false, state.data());
  for (std::size_t lane = 0; lane < k; ++lane)
  {
    const double last = lanes[lane][len - 1];
    for (std::size_t s = 0; s < sos.size(); ++s)
    {
      state[(lane * sos.size() + s) * 2] = zi[s][0] * last;
      state[(lane * sos.size() + s) * 2 + 1] = zi[s][1] * last;
    }
  }
  pass(sos, lanes, k, len, true, state.data());
  for (std::size_t lane = 0; lane < k; ++lane)
  {
    const double* src = lanes[lane] + edge;
    double* dst = out[lane];
    for (std::size_t i = 0; i < n; ++i)
    {
      dst[i * outStride] = src[i];
    }
  }
}
} // namespace

std::string filterBandName(FilterBand band)
{
  switch (band)
  {
    case FilterBand::LowPass:
      return "lowpass";
    case FilterBand::HighPass:
      return "highpass";
    case FilterBand::BandPass:
      return "bandpass";
    case FilterBand::BandStop:
      return "bandstop";
  }
  return "unknown";
}

ZpkFilter butterworthZpk(
  int order, FilterBand band, double cutoffHz, double cutoff2Hz, double samplingFrequencyHz)
{
  const double fs = samplingFrequencyHz;
  if (!std::isfinite(fs) || !(fs > 0.0))
  {
    throw std::invalid_argument(
      "Butterworth filter: the sampling rate " + formatNumber(fs) + " Hz is not a positive number");
  }
  if (order < 1 || order > MaxButterworthOrder)
  {
    throw std::invalid_argument("Butterworth filter: order " + std::to_string(order) +
      " is outside 1.." + std::to_string(MaxButterworthOrder));
  }
  const bool twoEdges = band == FilterBand::BandPass || band == FilterBand::BandStop;
  checkCutoff(
    cutoffHz, twoEdges ? "Butterworth filter: lower cutoff" : "Butterworth filter: cutoff", fs);
  if (twoEdges)
  {
    checkCutoff(cutoff2Hz, "Butterworth filter: upper cutoff", fs);
    if (!(cutoffHz < cutoff2Hz))
    {
      throw std::invalid_argument("Butterworth filter: the lower cutoff " + formatNumber(cutoffHz) +
        " Hz must be below the upper cutoff " + formatNumber(cutoff2Hz) + " Hz (sampling rate " +
        formatNumber(fs) + " Hz)");
    }
  }

  // Analog prototype: poles on the left half of the unit circle.
  ZpkFilter f;
  for (int m = -order + 1; m < order; m += 2)
  {
    // (pi m) * (1 / 2N): the rounding of numpy's complex division by 2N.
    f.poles.push_back(-std::exp(Complex(0.0, (Pi * m) * (1.0 / (2.0 * order)))));
  }
  f.gain = 1.0;

  // Pre-warped analog edge frequencies (normalised as scipy: fs = 2).
  const auto warp = [fs](double hz) { return 4.0 * std::tan(Pi * (2.0 * hz / fs) / 2.0); };
  const double w1 = warp(cutoffHz);
  switch (band)
  {
    case FilterBand::LowPass:
      lowpassToLowpass(f.zeros, f.poles, f.gain, w1);
      break;
    case FilterBand::HighPass:
      lowpassToHighpass(f.zeros, f.poles, f.gain, w1);
      break;
    case FilterBand::BandPass:
    case FilterBand::BandStop:
    {
      const double w2 = warp(cutoff2Hz);
      const double bw = w2 - w1;
      const double w0 = std::sqrt(w1 * w2);
      if (band == FilterBand::BandPass)
      {
        lowpassToBandpass(f.zeros, f.poles, f.gain, w0, bw);
      }
      else
      {
        lowpassToBandstop(f.zeros, f.poles, f.gain, w0, bw);
      }
      break;
    }
  }
  bilinear(f.zeros, f.poles, f.gain);
  return f;
}

SosMatrix zpkToSos(const ZpkFilter& zpk)
{
  ComplexVector z = zpk.zeros;
  ComplexVector p = zpk.poles;
  if (z.empty() && p.empty())
  {
    return { SosSection{ zpk.gain, 0.0, 0.0, 1.0, 0.0, 0.0 } };
  }
  // As many zeros as poles (extra ones at the origin); an odd count gets one
  // more pole and zero at the origin so every section is second order.
  const std::size_t count = std::max(z.size(), p.size());
  z.resize(count, Complex(0.0, 0.0));
  p.resize(count, Complex(0.0, 0.0));
  const std::size_t sections = (count + 1) / 2;
  if (count % 2 == 1)
  {
    z.emplace_back(0.0, 0.0);
    p.emplace_back(0.0, 0.0);
  }
  z = conjugateRepresentatives(z);
  p = conjugateRepresentatives(p);

  SosMatrix sos(sections);
  // Built from the last section backwards: the poles closest to the unit
  // circle (the most resonant) go into the last sections.
  for (std::size_t si = sections; si-- > 0;)
  {
    const Complex p1 = take(p, closestToUnitCircle(p));
    if (isReal(p1) && countReal(p) == 0)
    {
      // The last real pole: first-order section (with the origin as 2nd root).
      const Complex z1 = take(z, nearest(z, p1, Which::Real));
      sos[si] = section(z1, 0.0, p1, 0.0);
    }
    else if (p.size() + 1 == z.size() && !isReal(p1) && countReal(p) == 1 && countReal(z) == 1)
    {
      // Keep the single real zero for the single real pole still to come.
      const Complex z1 = take(z, nearest(z, p1, Which::Complex));
      sos[si] = section(z1, std::conj(z1), p1, std::conj(p1));
    }
    else
    {
      Complex p2;
      if (isReal(p1))
      {
        // Pair two real poles: the next real one closest to the unit circle.
        ComplexVector reals;
        std::vector<std::size_t> index;
        for (std::size_t i = 0; i < p.size(); ++i)
        {
          if (isReal(p[i]))
          {
            reals.push_back(p[i]);
            index.push_back(i);
          }
        }
        p2 = take(p, index[closestToUnitCircle(reals)]);
      }
      else
      {
        p2 = std::conj(p1);
      }
      const Complex z1 = take(z, nearest(z, p1, Which::Any));
      if (!isReal(z1))
      {
        sos[si] = section(z1, std::conj(z1), p1, p2);
      }
      else
      {
        const Complex z2 = take(z, nearest(z, p1, Which::Real));
        sos[si] = section(z1, z2, p1, p2);
      }
    }
  }
  for (int c = 0; c < 3; ++c)
  {
    sos[0][c] *= zpk.gain;
  }
  return sos;
}

SosMatrix butterworthSos(
  int order, FilterBand band, double cutoffHz, double cutoff2Hz, double samplingFrequencyHz)
{
  return zpkToSos(butterworthZpk(order, band, cutoffHz, cutoff2Hz, samplingFrequencyHz));
}

std::complex<double> sosFrequencyResponse(
  const SosMatrix& sos, double frequencyHz, double samplingFrequencyHz)
{
  const Complex zinv = std::exp(Complex(0.0, -2.0 * Pi * frequencyHz / samplingFrequencyHz));
  Complex h(1.0, 0.0);
  for (const auto& s : sos)
  {
    h *= (s[0] + zinv * (s[1] + zinv * s[2])) / (s[3] + zinv * (s[4] + zinv * s[5]));
  }
  return h;
}

std::vector<std::array<double, 2>> sosInitialConditions(const SosMatrix& sos)
{
  checkSos(sos);
  std::vector<std::array<double, 2>> zi(sos.size());
  double scale = 1.0;
  for (std::size_t i = 0; i < sos.size(); ++i)
  {
    const auto& s = sos[i];
    // Steady state of one section for a constant input 1 (output H(1)): the
    // fixed point of the state recurrence, s0 = H(1) - b0,
    // s0 (1 + a1 + a2) = (b1 - a1 b0) + (b2 - a2 b0), s1 = (b2 - a2 b0) - a2 s0.
    const double c0 = s[1] - s[4] * s[0];
    const double c1 = s[2] - s[5] * s[0];
    const double s0 = (c0 + c1) / (1.0 + s[4] + s[5]);
    const double s1 = c1 - s[5] * s0;
    zi[i] = { scale * s0, scale * s1 };
    scale *= (s[0] + s[1] + s[2]) / (s[3] + s[4] + s[5]);
  }
  return zi;
}

std::size_t sosfiltfiltDefaultPadding(const SosMatrix& sos)
{
  std::size_t zeroB2 = 0;
  std::size_t zeroA2 = 0;
  for (const auto& s : sos)
  {
    zeroB2 += s[2] == 0.0 ? 1 : 0;
    zeroA2 += s[5] == 0.0 ? 1 : 0;
  }
  return 3 * (2 * sos.size() + 1 - std::min(zeroB2, zeroA2));
}

CausalSosFilter::CausalSosFilter(SosMatrix sos, InitialState initial)
  : Sos(std::move(sos))
  , Initial(initial)
{
  this->Zi = sosInitialConditions(this->Sos);
  this->State.assign(this->Sos.size(), { 0.0, 0.0 });
}

void CausalSosFilter::reset()
{
  this->Running = false;
}

void CausalSosFilter::process(
  const double* in, double* out, std::size_t n, std::size_t inStride, std::size_t outStride)
{
  const std::size_t ns = this->Sos.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    double x = in[i * inStride];
    if (!std::isfinite(x))
    {
      out[i * outStride] = x;
      this->Running = false;
      ++this->GapSamples;
      continue;
    }
    if (!this->Running)
    {
      const double scale = this->Initial == InitialState::SteadyState ? x : 0.0;
      for (std::size_t s = 0; s < ns; ++s)
      {
        this->State[s] = { this->Zi[s][0] * scale, this->Zi[s][1] * scale };
      }
      this->Running = true;
      ++this->Runs;
    }
    for (std::size_t s = 0; s < ns; ++s)
    {
      const SosSection& c = this->Sos[s];
      auto& st = this->State[s];
      const double y = c[0] * x + st[0];
      st[0] = c[1] * x - c[4] * y + st[1];
      st[1] = c[2] * x - c[5] * y;
      x = y;
    }
    out[i * outStride] = x;
  }
}

void sosfiltInPlace(const SosMatrix& sos, double* x, std::size_t n, std::array<double, 2>* state)
{
  checkSos(sos);
  std::vector<double> st(sos.size() * 2);
  for (std::size_t s = 0; s < sos.size(); ++s)
  {
    st[2 * s] = state[s][0];
    st[2 * s + 1] = state[s][1];
  }
  double* lanes[1] = { x };
  pass(sos, lanes, 1, n, false, st.data());
  for (std::size_t s = 0; s < sos.size(); ++s)
  {
    state[s] = { st[2 * s], st[2 * s + 1] };
  }
}

void sosfiltfilt(const SosMatrix& sos, const double* x, double* y, std::size_t n, long padlen)
{
  checkSos(sos);
  const std::size_t edge =
    padlen < 0 ? sosfiltfiltDefaultPadding(sos) : static_cast<std::size_t>(padlen);
  if (n == 0 || n <= edge)
  {
    throw std::invalid_argument("sosfiltfilt: the signal length " + std::to_string(n) +
      " must be greater than the padding length " + std::to_string(edge));
  }
  const auto zi = sosInitialConditions(sos);
  std::vector<double> scratch;
  const double* in[1] = { x };
  double* out[1] = { y };
  filtfiltLanes(sos, zi, in, out, 1, n, edge, scratch);
}

void sosfiltfiltChannels(const SosMatrix& sos, const double* const* in, double* const* out,
  std::size_t count, std::size_t n, std::size_t inStride, std::size_t outStride)
{
  checkSos(sos);
  const std::size_t edge = sosfiltfiltDefaultPadding(sos);
  if (count == 0)
  {
    return;
  }
  if (n == 0 || n <= edge)
  {
    throw std::invalid_argument("sosfiltfilt: the signal length " + std::to_string(n) +
      " must be greater than the padding length " + std::to_string(edge));
  }
  const auto zi = sosInitialConditions(sos);
  // Kept between calls: fresh pages for every call cost more than the filter.
  static thread_local std::vector<double> scratch;
  // Channels per lockstep group: enough independent recurrences to hide the
  // latency of one, few enough that their state stays in registers.
  const std::size_t group = sos.size() == 1 ? 4 : sos.size() == 2 ? 2 : 1;
  for (std::size_t c = 0; c < count; c += group)
  {
    const std::size_t k = std::min(group, count - c);
    filtfiltLanes(sos, zi, in + c, out + c, k, n, edge, scratch, inStride, outStride);
  }
  if (scratch.size() > (std::size_t(1) << 24))
  {
    std::vector<double>().swap(scratch); // do not hold more than 128 MB
  }
}

GapSummary filterWithGaps(const SosMatrix& sos, FilterMode mode, InitialState initial,
  const double* in, double* out, std::size_t n, std::size_t inStride, std::size_t outStride)
{
  checkSos(sos);
  GapSummary summary;
  const std::size_t defaultEdge = sosfiltfiltDefaultPadding(sos);
  const auto zi = sosInitialConditions(sos);
  std::vector<double> run;
  std::vector<double> scratch;
  std::vector<std::array<double, 2>> state(sos.size());
  std::size_t i = 0;
  while (i < n)
  {
    const double v = in[i * inStride];
    if (!std::isfinite(v))
    {
      out[i * outStride] = v;
      ++summary.gapSamples;
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < n && std::isfinite(in[end * inStride]))
    {
      ++end;
    }
    const std::size_t len = end - i;
    run.resize(len);
    for (std::size_t j = 0; j < len; ++j)
    {
      run[j] = in[(i + j) * inStride];
    }
    ++summary.runs;
    if (mode == FilterMode::Causal)
    {
      const double scale = initial == InitialState::SteadyState ? run[0] : 0.0;
      for (std::size_t s = 0; s < sos.size(); ++s)
      {
        state[s] = { zi[s][0] * scale, zi[s][1] * scale };
      }
      sosfiltInPlace(sos, run.data(), len, state.data());
    }
    else
    {
      std::size_t edge = defaultEdge;
      if (len <= edge)
      {
        edge = len - 1;
        ++summary.shortRuns;
      }
      const double* src[1] = { run.data() };
      double* dst[1] = { run.data() };
      filtfiltLanes(sos, zi, src, dst, 1, len, edge, scratch);
    }
    for (std::size_t j = 0; j < len; ++j)
    {
      out[(i + j) * outStride] = run[j];
    }
    i = end;
  }
  return summary;
}

PrefilterSettings thesisPrefilter()
{
  PrefilterSettings thesis;
  thesis.band = FilterBand::LowPass;
  thesis.order = 3;
  thesis.cutoffHz = 5.0;
  thesis.mode = FilterMode::Causal;
  thesis.types = { "ACCEL", "GYRO", "MAGN" };
  return thesis;
}

} // namespace imu
