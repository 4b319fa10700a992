// SPDX-License-Identifier: BSD-3-Clause
// Butterworth design and filtering checked against analytic results: the
// Butterworth magnitude |H|^2 = 1 / (1 + (tan(pi f/fs) / tan(pi fc/fs))^(2N))
// of the bilinear design, DC/Nyquist gains, pole radii, steady states of
// constant inputs, the zero-phase response to a sinusoid, scipy's documented
// padding formula, chunked = one-shot streaming, gaps and errors. (The
// comparison with scipy itself is Testing/Python/test_butterworth_scipy.py.)
#include "imu/conditioning/Butterworth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace
{
constexpr double Pi = 3.14159265358979323846;
const double NaN = std::numeric_limits<double>::quiet_NaN();

double power(const imu::SosMatrix& sos, double f, double fs)
{
  return std::norm(imu::sosFrequencyResponse(sos, f, fs));
}

/// |H|^2 of the digital Butterworth low-pass designed by the bilinear
/// transform with pre-warping (textbook formula, independent of the code).
double lowpassPower(int n, double f, double fc, double fs)
{
  const double r = std::tan(Pi * f / fs) / std::tan(Pi * fc / fs);
  return 1.0 / (1.0 + std::pow(r, 2 * n));
}

std::vector<double> noise(std::size_t n, unsigned seed, double offset = 0.0)
{
  std::mt19937 gen(seed);
  std::normal_distribution<double> dist(0.0, 1.0);
  std::vector<double> x(n);
  for (auto& v : x)
  {
    v = offset + dist(gen);
  }
  return x;
}

const imu::FilterBand AllBands[] = { imu::FilterBand::LowPass, imu::FilterBand::HighPass,
  imu::FilterBand::BandPass, imu::FilterBand::BandStop };
}

TEST(Butterworth, MagnitudeFollowsTheButterworthFormula)
{
  const double fs = 148.0;
  for (int n = 1; n <= imu::MaxButterworthOrder; ++n)
  {
    for (double fc : { 1.0, 5.0, 30.0, 70.0 })
    {
      const auto lp = imu::butterworthSos(n, imu::FilterBand::LowPass, fc, 0.0, fs);
      const auto hp = imu::butterworthSos(n, imu::FilterBand::HighPass, fc, 0.0, fs);
      EXPECT_EQ(lp.size(), static_cast<std::size_t>((n + 1) / 2));
      EXPECT_NEAR(power(lp, 0.0, fs), 1.0, 1e-12) << "DC gain, order " << n;
      EXPECT_NEAR(power(lp, fc, fs), 0.5, 1e-12) << "-3 dB at the cutoff, order " << n;
      EXPECT_NEAR(power(hp, fc, fs), 0.5, 1e-12);
      EXPECT_NEAR(power(hp, 0.0, fs), 0.0, 1e-20);
      EXPECT_NEAR(power(hp, fs / 2, fs), 1.0, 1e-12);
      for (double f : { 0.3, 2.0, 7.5, 20.0, 50.0, 73.0 })
      {
        const double expected = lowpassPower(n, f, fc, fs);
        EXPECT_NEAR(power(lp, f, fs), expected, 1e-11 * std::max(expected, 1e-3))
          << "order " << n << " fc " << fc << " f " << f;
        // High-pass = low-pass with f/fc inverted (in the warped domain).
        EXPECT_NEAR(power(hp, f, fs), 1.0 - expected, 1e-11) << "order " << n << " f " << f;
      }
    }
  }
}

TEST(Butterworth, BandEdgesAtMinus3dB)
{
  const double fs = 100.0;
  for (int n = 1; n <= imu::MaxButterworthOrder; ++n)
  {
    const double f1 = 3.0, f2 = 12.0;
    const auto bp = imu::butterworthSos(n, imu::FilterBand::BandPass, f1, f2, fs);
    const auto bs = imu::butterworthSos(n, imu::FilterBand::BandStop, f1, f2, fs);
    EXPECT_EQ(bp.size(), static_cast<std::size_t>(n));
    EXPECT_NEAR(power(bp, f1, fs), 0.5, 1e-10);
    EXPECT_NEAR(power(bp, f2, fs), 0.5, 1e-10);
    EXPECT_NEAR(power(bs, f1, fs), 0.5, 1e-10);
    EXPECT_NEAR(power(bs, f2, fs), 0.5, 1e-10);
    // Centre (geometric, in the warped domain): pass-band gain 1 / notch 0.
    const double wc = std::sqrt(std::tan(Pi * f1 / fs) * std::tan(Pi * f2 / fs));
    const double fc = std::atan(wc) * fs / Pi;
    EXPECT_NEAR(power(bp, fc, fs), 1.0, 1e-10);
    EXPECT_NEAR(power(bs, fc, fs), 0.0, 1e-10);
    EXPECT_NEAR(power(bp, 0.0, fs), 0.0, 1e-20);
    EXPECT_NEAR(power(bs, 0.0, fs), 1.0, 1e-12);
    EXPECT_NEAR(power(bs, fs / 2, fs), 1.0, 1e-12);
  }
}

TEST(Butterworth, PolesInsideTheUnitCircle)
{
  for (int n = 1; n <= imu::MaxButterworthOrder; ++n)
  {
    for (auto band : AllBands)
    {
      const auto zpk = imu::butterworthZpk(n, band, 0.5, 60.0, 148.0);
      const std::size_t expectedPoles =
        (band == imu::FilterBand::BandPass || band == imu::FilterBand::BandStop) ? 2 * n : n;
      ASSERT_EQ(zpk.poles.size(), expectedPoles);
      for (const auto& p : zpk.poles)
      {
        EXPECT_LT(std::abs(p), 1.0);
      }
      // Also the sections' own denominators 1 + a1 z^-1 + a2 z^-2: a stable
      // second-order polynomial has |a2| < 1 and |a1| < 1 + a2.
      for (const auto& s : imu::zpkToSos(zpk))
      {
        EXPECT_EQ(s[3], 1.0);
        EXPECT_LT(std::abs(s[5]), 1.0);
        EXPECT_LT(std::abs(s[4]), 1.0 + s[5]);
      }
    }
  }
}

TEST(Butterworth, OddOrderHasAFirstOrderSectionAndScipysPadding)
{
  const auto sos3 = imu::butterworthSos(3, imu::FilterBand::LowPass, 5.0, 0.0, 148.0);
  ASSERT_EQ(sos3.size(), 2u);
  // "nearest" pairing with an extra pole and zero at the origin: the complex
  // pair (closest to the unit circle, last section) takes the nearest zeros,
  // the origin and -1 (b2 = 0); the first section pairs the real pole with the
  // origin (a2 = 0) and gets the two remaining zeros at -1 (b = k [1, 2, 1]).
  EXPECT_EQ(sos3[1][2], 0.0);
  EXPECT_EQ(sos3[0][5], 0.0);
  EXPECT_NE(sos3[0][2], 0.0);
  EXPECT_DOUBLE_EQ(sos3[0][1], 2.0 * sos3[0][0]);
  EXPECT_DOUBLE_EQ(sos3[0][2], sos3[0][0]);
  // scipy: padlen = 3 * (2 * sections + 1 - min(#b2 == 0, #a2 == 0)).
  EXPECT_EQ(imu::sosfiltfiltDefaultPadding(sos3), 3u * (5 - 1));
  const auto sos4 = imu::butterworthSos(4, imu::FilterBand::LowPass, 5.0, 0.0, 148.0);
  EXPECT_EQ(imu::sosfiltfiltDefaultPadding(sos4), 3u * 5);
  const auto bp2 = imu::butterworthSos(2, imu::FilterBand::BandPass, 1.0, 5.0, 148.0);
  EXPECT_EQ(imu::sosfiltfiltDefaultPadding(bp2), 3u * 5);
}

TEST(Butterworth, ConstantInputStaysConstant)
{
  // A low-pass has DC gain 1: from the steady state a constant comes out
  // unchanged, causal and zero-phase (odd extension of a constant is constant).
  for (int n = 1; n <= imu::MaxButterworthOrder; ++n)
  {
    const auto sos = imu::butterworthSos(n, imu::FilterBand::LowPass, 5.0, 0.0, 148.0);
    std::vector<double> x(200, 9.81);
    std::vector<double> y(x.size());
    imu::CausalSosFilter causal(sos, imu::InitialState::SteadyState);
    causal.process(x.data(), y.data(), x.size());
    for (double v : y)
    {
      ASSERT_NEAR(v, 9.81, 1e-12);
    }
    imu::sosfiltfilt(sos, x.data(), y.data(), x.size());
    for (double v : y)
    {
      ASSERT_NEAR(v, 9.81, 1e-12);
    }
    // From a zero state the step response rises from b0 * 9.81 to 9.81.
    imu::CausalSosFilter fromZero(sos, imu::InitialState::Zero);
    fromZero.process(x.data(), y.data(), x.size());
    double b0 = 1.0;
    for (const auto& s : sos)
    {
      b0 *= s[0];
    }
    EXPECT_NEAR(y[0], 9.81 * b0, 1e-12);
    EXPECT_NEAR(y.back(), 9.81, 1e-3);
  }
}

TEST(Butterworth, ZeroPhaseSinusoidAtTheCutoffIsHalvedWithoutLag)
{
  // Forward-backward: |H|^2 = 1/2 at the cutoff and no phase shift.
  const double fs = 100.0, fc = 5.0;
  for (int n : { 2, 4 })
  {
    const auto sos = imu::butterworthSos(n, imu::FilterBand::LowPass, fc, 0.0, fs);
    const std::size_t len = 4000;
    std::vector<double> x(len), y(len);
    for (std::size_t i = 0; i < len; ++i)
    {
      x[i] = std::sin(2.0 * Pi * fc * static_cast<double>(i) / fs + 0.3);
    }
    imu::sosfiltfilt(sos, x.data(), y.data(), len);
    double worst = 0.0;
    for (std::size_t i = 1000; i < 3000; ++i)
    {
      worst = std::max(worst, std::abs(y[i] - 0.5 * x[i]));
    }
    EXPECT_LT(worst, 1e-9) << "order " << n;
  }
}

TEST(Butterworth, ChunkedCausalEqualsOneShot)
{
  const auto sos = imu::butterworthSos(3, imu::FilterBand::LowPass, 5.0, 0.0, 148.0);
  auto x = noise(5000, 7, 9.81);
  x[1234] = NaN; // a gap inside one chunk
  x[2000] = NaN; // a gap at a chunk boundary
  std::vector<double> whole(x.size()), pieces(x.size());
  imu::CausalSosFilter one(sos);
  one.process(x.data(), whole.data(), x.size());
  imu::CausalSosFilter chunked(sos);
  const std::size_t sizes[] = { 1, 7, 100, 1, 892, 999, 1000, 2000 };
  std::size_t at = 0;
  for (std::size_t k = 0; at < x.size(); ++k)
  {
    const std::size_t len = std::min(sizes[k % 8], x.size() - at);
    chunked.process(x.data() + at, pieces.data() + at, len);
    at += len;
  }
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    if (std::isnan(x[i]))
    {
      EXPECT_TRUE(std::isnan(whole[i]) && std::isnan(pieces[i]));
    }
    else
    {
      ASSERT_EQ(whole[i], pieces[i]) << "sample " << i; // bit for bit
    }
  }
  EXPECT_EQ(one.runs(), 3u);
  EXPECT_EQ(one.gapSamples(), 2u);
  // The streaming object and the block routine compute the same recurrence.
  std::vector<double> block(x.size());
  const auto summary = imu::filterWithGaps(
    sos, imu::FilterMode::Causal, imu::InitialState::SteadyState, x.data(), block.data(), x.size());
  EXPECT_EQ(summary.runs, 3u);
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    if (!std::isnan(x[i]))
    {
      ASSERT_EQ(block[i], whole[i]);
    }
  }
}

TEST(Butterworth, GapsAreKeptAndRunsFilteredSeparately)
{
  const auto sos = imu::butterworthSos(2, imu::FilterBand::LowPass, 1.0, 0.0, 148.0);
  const std::size_t pad = imu::sosfiltfiltDefaultPadding(sos);
  auto x = noise(700, 3);
  // Gaps: [100, 110) inside, a short run of 5 samples at [300, 305), a single
  // sample at 400, an infinite value, and NaN at the very end.
  for (std::size_t i = 100; i < 110; ++i)
  {
    x[i] = NaN;
  }
  for (std::size_t i = 295; i < 300; ++i)
  {
    x[i] = NaN;
  }
  for (std::size_t i = 305; i < 320; ++i)
  {
    x[i] = NaN;
  }
  x[399] = NaN;
  x[401] = std::numeric_limits<double>::infinity();
  x[699] = NaN;
  std::vector<double> y(x.size());
  const auto summary = imu::filterWithGaps(
    sos, imu::FilterMode::ZeroPhase, imu::InitialState::SteadyState, x.data(), y.data(), x.size());
  EXPECT_EQ(summary.gapSamples, 10u + 5u + 15u + 1u + 1u + 1u);
  EXPECT_EQ(summary.runs, 6u);      // [0,100) [110,295) [300,305) [320,399) [400] [402,699)
  EXPECT_EQ(summary.shortRuns, 2u); // the 5-sample run and the single sample
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    if (!std::isfinite(x[i]))
    {
      EXPECT_TRUE(std::isnan(y[i]) == std::isnan(x[i]) && std::isinf(y[i]) == std::isinf(x[i]));
    }
  }
  // Each long run equals sosfiltfilt of that run alone; the short one uses
  // padlen = length - 1.
  const std::pair<std::size_t, std::size_t> runs[] = { { 0, 100 }, { 110, 295 }, { 320, 399 },
    { 402, 699 } };
  for (const auto& r : runs)
  {
    ASSERT_GT(r.second - r.first, pad);
    std::vector<double> ref(r.second - r.first);
    imu::sosfiltfilt(sos, x.data() + r.first, ref.data(), ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i)
    {
      ASSERT_EQ(y[r.first + i], ref[i]);
    }
  }
  std::vector<double> shortRef(5);
  imu::sosfiltfilt(sos, x.data() + 300, shortRef.data(), 5, 4);
  for (std::size_t i = 0; i < 5; ++i)
  {
    EXPECT_EQ(y[300 + i], shortRef[i]);
  }
  // A single sample of a low-pass from the steady state is itself.
  EXPECT_NEAR(y[400], x[400], 1e-12);
  // A constant with gaps stays constant (gaps do not pull it to zero).
  std::vector<double> c(300, -4.5);
  c[50] = NaN;
  c[51] = NaN;
  std::vector<double> cy(c.size());
  imu::filterWithGaps(
    sos, imu::FilterMode::ZeroPhase, imu::InitialState::SteadyState, c.data(), cy.data(), c.size());
  for (std::size_t i = 0; i < c.size(); ++i)
  {
    if (i == 50 || i == 51)
    {
      EXPECT_TRUE(std::isnan(cy[i]));
    }
    else
    {
      // 1 Hz at 148 Hz: poles near z = 1 amplify rounding (1 / A(1) ~ 500).
      EXPECT_NEAR(cy[i], -4.5, 1e-10) << i;
    }
  }
}

TEST(Butterworth, StridedAndMultiChannelAgreeWithSingleChannel)
{
  const auto sos = imu::butterworthSos(4, imu::FilterBand::BandPass, 0.5, 8.0, 148.0);
  const std::size_t n = 1500, channels = 7;
  std::vector<std::vector<double>> x(channels), y(channels), ref(channels);
  std::vector<const double*> in(channels);
  std::vector<double*> out(channels);
  for (std::size_t c = 0; c < channels; ++c)
  {
    x[c] = noise(n, 11 + static_cast<unsigned>(c));
    y[c].resize(n);
    ref[c].resize(n);
    in[c] = x[c].data();
    out[c] = y[c].data();
    imu::sosfiltfilt(sos, x[c].data(), ref[c].data(), n);
  }
  imu::sosfiltfiltChannels(sos, in.data(), out.data(), channels, n);
  for (std::size_t c = 0; c < channels; ++c)
  {
    for (std::size_t i = 0; i < n; ++i)
    {
      ASSERT_EQ(y[c][i], ref[c][i]) << "channel " << c << " sample " << i;
    }
  }
  // Interleaved (3 components) through the strided gap routine.
  std::vector<double> inter(3 * n), interOut(3 * n);
  for (std::size_t i = 0; i < n; ++i)
  {
    for (std::size_t c = 0; c < 3; ++c)
    {
      inter[3 * i + c] = x[c][i];
    }
  }
  for (std::size_t c = 0; c < 3; ++c)
  {
    imu::filterWithGaps(sos, imu::FilterMode::ZeroPhase, imu::InitialState::SteadyState,
      inter.data() + c, interOut.data() + c, n, 3, 3);
    for (std::size_t i = 0; i < n; ++i)
    {
      ASSERT_EQ(interOut[3 * i + c], ref[c][i]);
    }
  }
}

TEST(Butterworth, BadParametersAreErrorsNamingTheSamplingRate)
{
  const auto expectError =
    [](int n, imu::FilterBand band, double f1, double f2, double fs, const std::string& part)
  {
    try
    {
      imu::butterworthSos(n, band, f1, f2, fs);
      ADD_FAILURE() << "no error for order " << n << " f1 " << f1 << " f2 " << f2 << " fs " << fs;
    }
    catch (const std::invalid_argument& e)
    {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expectError(3, imu::FilterBand::LowPass, 74.0, 0.0, 148.0, "148 Hz");  // = Nyquist
  expectError(3, imu::FilterBand::LowPass, 80.0, 0.0, 148.0, "148 Hz");  // above
  expectError(3, imu::FilterBand::LowPass, 0.0, 0.0, 148.0, "148 Hz");   // zero
  expectError(3, imu::FilterBand::HighPass, -1.0, 0.0, 148.0, "148 Hz"); // negative
  expectError(3, imu::FilterBand::LowPass, NaN, 0.0, 148.0, "148 Hz");
  expectError(2, imu::FilterBand::BandPass, 5.0, 74.0, 148.0, "148 Hz");
  expectError(2, imu::FilterBand::BandStop, 5.0, 5.0, 148.0, "148 Hz");
  expectError(2, imu::FilterBand::BandPass, 6.0, 5.0, 148.0, "148 Hz");
  expectError(3, imu::FilterBand::LowPass, 5.0, 0.0, NaN, "sampling rate");
  expectError(3, imu::FilterBand::LowPass, 5.0, 0.0, -100.0, "sampling rate");
  expectError(0, imu::FilterBand::LowPass, 5.0, 0.0, 148.0, "order");
  expectError(9, imu::FilterBand::LowPass, 5.0, 0.0, 148.0, "order");
  // sosfiltfilt refuses signals not longer than the padding, as scipy does.
  const auto sos = imu::butterworthSos(4, imu::FilterBand::LowPass, 5.0, 0.0, 148.0);
  std::vector<double> x(15, 1.0), y(15);
  EXPECT_THROW(imu::sosfiltfilt(sos, x.data(), y.data(), x.size()), std::invalid_argument);
  EXPECT_NO_THROW(imu::sosfiltfilt(sos, x.data(), y.data(), x.size(), 14));
  EXPECT_THROW(imu::sosfiltfilt(sos, x.data(), y.data(), 0, 0), std::invalid_argument);
}

TEST(Butterworth, DefaultPrefilterLeavesTheGyroscopeAndTheThesisPresetFiltersIt)
{
  // Issue 13: the default prefilter must not low-pass the angular rate; the
  // thesis's incoming-data filter stays available as imu::thesisPrefilter().
  const imu::PrefilterSettings def;
  EXPECT_EQ(def.types, (std::vector<std::string>{ "ACCEL", "MAGN" }));
  EXPECT_EQ(def.band, imu::FilterBand::LowPass);
  EXPECT_EQ(def.order, 3);
  EXPECT_DOUBLE_EQ(def.cutoffHz, 15.0);
  EXPECT_EQ(def.mode, imu::FilterMode::Causal);
  const imu::PrefilterSettings thesis = imu::thesisPrefilter();
  EXPECT_EQ(thesis.types, (std::vector<std::string>{ "ACCEL", "GYRO", "MAGN" }));
  EXPECT_EQ(thesis.band, imu::FilterBand::LowPass);
  EXPECT_EQ(thesis.order, 3);
  EXPECT_DOUBLE_EQ(thesis.cutoffHz, 5.0);
  EXPECT_EQ(thesis.mode, imu::FilterMode::Causal);
  // Its design at 100 Hz: the analytic 3rd-order Butterworth magnitude
  // 1 / sqrt(1 + (tan(pi f / fs) / tan(pi fc / fs))^6) (bilinear transform).
  const auto sos =
    imu::butterworthSos(thesis.order, thesis.band, thesis.cutoffHz, thesis.cutoff2Hz, 100.0);
  for (const double f : { 1.0, 5.0, 10.0, 20.0 })
  {
    const double r = std::tan(M_PI * f / 100.0) / std::tan(M_PI * 5.0 / 100.0);
    EXPECT_NEAR(std::abs(imu::sosFrequencyResponse(sos, f, 100.0)),
      1.0 / std::sqrt(1.0 + std::pow(r, 6)), 1e-12)
      << f << " Hz";
  }
}
