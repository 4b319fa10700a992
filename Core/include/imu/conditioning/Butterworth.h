// SPDX-License-Identifier: BSD-3-Clause
// Butterworth filters as second-order sections (design, causal and zero-phase
// filtering), reproducing scipy.signal's butter / sosfilt / sosfiltfilt.
//
// No packaged C++ library on this platform designs Butterworth filters as
// second-order sections the way scipy does (Eigen has no filter design, VTK and
// ParaView have none), so the design is written here from the textbook maths:
//   1. analog prototype: the N poles s_k = -exp(j*pi*m/(2N)), m = -N+1, -N+3,
//      ..., N-1, on the left half of the unit circle, gain 1, no zeros;
//   2. frequency transformation of the prototype (s -> s/w0 low-pass,
//      s -> w0/s high-pass, s -> (s^2 + w0^2)/(s*bw) band-pass and its inverse
//      band-stop) at cutoffs pre-warped with w = 4 tan(pi f / fs) (the bilinear
//      transform with the sampling interval normalised to 2);
//   3. bilinear transform z = (4 + s)/(4 - s), zeros at infinity -> z = -1;
//   4. zeros/poles/gain -> second-order sections with the "nearest" pairing
//      (poles closest to the unit circle first, each paired with its nearest
//      zeros, sections ordered so the poles closest to the unit circle come
//      last; an odd order gets an extra pole and zero at the origin). This is
//      the pairing rule scipy.signal.zpk2sos documents; following it literally
//      makes the coefficient arrays comparable row by row with scipy's.
//
// Section format: {b0, b1, b2, a0, a1, a2} with a0 = 1, i.e. scipy's sos rows:
//   H_s(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
//
// Filtering uses the transposed direct form II per section, the recurrence of
// scipy's sosfilt:
//   y = b0 x + s0;  s0 = b1 x - a1 y + s1;  s1 = b2 x - a2 y.
//
// Zero-phase mode is scipy.signal.sosfiltfilt with its defaults: the signal is
// extended at both ends by an odd extension ("odd" padtype: 2 x[0] - x[k] on
// the left, 2 x[n-1] - x[n-1-k] on the right) of padlen = 3 * ntaps samples,
// ntaps = 2 * sections + 1 - min(#sections with b2 == 0, #sections with a2 == 0);
// the forward pass starts from sosfilt_zi * (first padded sample), the backward
// pass from sosfilt_zi * (last forward output); the padding is cut off again.
//
// What "order" means in zero-phase mode: the design order N is the order of the
// filter applied in each direction. Forward-backward filtering squares the
// magnitude response, so the effective order is 2N and the response at the
// cutoff is |H|^2 = 1/2 (-6.02 dB) instead of -3.01 dB, with zero phase. The
// thesis's "4th-order zero-lag" post-processing filter is, in the convention
// of biomechanics (Winter), a 2nd-order design run forward and backward:
// N = 2 in zero-phase mode (effective 4th order). A reader who meant
// MATLAB's butter(4, ...) + filtfilt gets that with N = 4 (effective 8th).
//
// Gaps: non-finite samples (NaN, inf = lost samples) split a channel into runs
// of finite samples; each run is filtered on its own and the gaps are copied
// through unchanged, so a gap never smears into its neighbours. In zero-phase
// mode a run not longer than the default padlen is filtered with padlen =
// run length - 1 (scipy requires padlen < length), i.e. exactly
// sosfiltfilt(sos, run, padlen=len(run)-1); such runs are counted as "short".
#ifndef imu_Butterworth_h
#define imu_Butterworth_h

#include <array>
#include <complex>
#include <cstddef>
#include <string>
#include <vector>

namespace imu
{

enum class FilterBand
{
  LowPass,
  HighPass,
  BandPass,
  BandStop
};

/// "lowpass", "highpass", "bandpass", "bandstop" (scipy's btype names).
std::string filterBandName(FilterBand band);

/// One second-order section {b0, b1, b2, a0 = 1, a1, a2} (scipy's sos row).
using SosSection = std::array<double, 6>;
using SosMatrix = std::vector<SosSection>;

/// Digital filter as zeros, poles and gain: H(z) = k prod(z - z_i) / prod(z - p_i).
struct ZpkFilter
{
  std::vector<std::complex<double>> zeros;
  std::vector<std::complex<double>> poles;
  double gain = 1.0;
};

/// Highest supported design order.
constexpr int MaxButterworthOrder = 8;

/**
 * Digital Butterworth filter of order `order` (1..8) as zeros/poles/gain,
 * as scipy.signal.butter(order, Wn, btype, fs=fs, output='zpk').
 * `cutoffHz` is the (lower) -3 dB frequency; `cutoff2Hz` the upper one for
 * band-pass and band-stop (ignored otherwise). Throws std::invalid_argument
 * (message names the sampling rate) when fs is not a positive finite number,
 * a cutoff is <= 0 or >= fs/2, or the band edges are not increasing.
 */
ZpkFilter butterworthZpk(
  int order, FilterBand band, double cutoffHz, double cutoff2Hz, double samplingFrequencyHz);

/// Second-order sections with scipy's "nearest" pairing (zpk2sos).
SosMatrix zpkToSos(const ZpkFilter& zpk);

/// butterworthZpk followed by zpkToSos: scipy's butter(..., output='sos').
SosMatrix butterworthSos(
  int order, FilterBand band, double cutoffHz, double cutoff2Hz, double samplingFrequencyHz);

/// Complex frequency response of the cascade at frequency `frequencyHz`.
std::complex<double> sosFrequencyResponse(
  const SosMatrix& sos, double frequencyHz, double samplingFrequencyHz);

/// Steady-state initial conditions for a unit step (scipy's sosfilt_zi);
/// one {s0, s1} pair per section.
std::vector<std::array<double, 2>> sosInitialConditions(const SosMatrix& sos);

/// scipy's default sosfiltfilt padlen: 3 * (2 * sections + 1 - min(#b2 == 0, #a2 == 0)).
std::size_t sosfiltfiltDefaultPadding(const SosMatrix& sos);

/// How a causal filter (or a run after a gap) starts.
enum class InitialState
{
  /// zero state: scipy's sosfilt(sos, x)
  Zero,
  /// steady state for the first sample: sosfilt(sos, x, zi=sosfilt_zi(sos) * x[0])
  SteadyState
};

/**
 * Causal filtering of one channel, state carried between calls so that a
 * stream filtered chunk by chunk equals the whole filtered at once (the
 * recurrence is the same, sample by sample, so the results are identical).
 * A non-finite input sample is passed through and ends the current run; the
 * next finite sample starts a new run from the initial state.
 */
class CausalSosFilter
{
public:
  explicit CausalSosFilter(SosMatrix sos, InitialState initial = InitialState::SteadyState);

  /// Forgets the state: the next finite sample starts a new run.
  void reset();

  /// Filters n samples of `in` (stride `inStride`) into `out` (stride
  /// `outStride`); `in` and `out` may be the same memory.
  void process(const double* in, double* out, std::size_t n, std::size_t inStride = 1,
    std::size_t outStride = 1);
  void process(std::vector<double>& inOut)
  {
    this->process(inOut.data(), inOut.data(), inOut.size());
  }

  const SosMatrix& sos() const { return this->Sos; }
  InitialState initialState() const { return this->Initial; }
  /// Runs of finite samples started so far.
  std::size_t runs() const { return this->Runs; }
  /// Non-finite samples passed through so far.
  std::size_t gapSamples() const { return this->GapSamples; }
  /// True while inside a run (the state is live).
  bool running() const { return this->Running; }

private:
  SosMatrix Sos;
  InitialState Initial;
  std::vector<std::array<double, 2>> Zi; // steady-state response to a unit step
  std::vector<std::array<double, 2>> State;
  bool Running = false;
  std::size_t Runs = 0;
  std::size_t GapSamples = 0;
};

/**
 * One sosfilt pass over x[0..n) in place. `state` holds one {s0, s1} pair per
 * section (in: initial state, out: final state).
 */
void sosfiltInPlace(const SosMatrix& sos, double* x, std::size_t n, std::array<double, 2>* state);

/**
 * scipy.signal.sosfiltfilt(sos, x, padtype='odd', padlen=padlen) of n finite
 * samples into y (may equal x). padlen < 0 selects scipy's default. Throws
 * std::invalid_argument when n <= padlen (scipy's condition) or n == 0.
 */
void sosfiltfilt(const SosMatrix& sos, const double* x, double* y, std::size_t n, long padlen = -1);

/**
 * sosfiltfilt of `count` channels of equal length n with the default padding,
 * channel c read from in[c][i * inStride] and written to out[c][i * outStride]
 * (may be the same memory; strides serve interleaved components), several
 * channels in lockstep for speed. Every channel must be finite (no gaps).
 */
void sosfiltfiltChannels(const SosMatrix& sos, const double* const* in, double* const* out,
  std::size_t count, std::size_t n, std::size_t inStride = 1, std::size_t outStride = 1);

enum class FilterMode
{
  Causal,
  ZeroPhase
};

/// What filterWithGaps found in a channel.
struct GapSummary
{
  std::size_t runs = 0;       ///< runs of finite samples (each filtered alone)
  std::size_t gapSamples = 0; ///< non-finite samples kept as they were
  std::size_t shortRuns = 0;  ///< zero-phase runs filtered with reduced padlen (run length - 1)
};

/**
 * Filters one channel of n samples (stride `inStride` in `in`, `outStride` in
 * `out`) with gaps: each run of finite samples separately (causal: from
 * `initial`; zero-phase: sosfiltfilt with default padding, reduced to run
 * length - 1 for short runs), non-finite samples copied unchanged.
 */
GapSummary filterWithGaps(const SosMatrix& sos, FilterMode mode, InitialState initial,
  const double* in, double* out, std::size_t n, std::size_t inStride = 1,
  std::size_t outStride = 1);

/**
 * A prefilter of a session's signal arrays: the design and the signal types
 * (`<point>_<TYPE>`) it applies to.
 *
 * The default (`PrefilterSettings{}`) is a 3rd-order 15 Hz causal low-pass on
 * ACCEL and MAGN only: the gyroscope is left alone. Fusion integrates the
 * angular rate, which is itself a low-pass (1/s) of its noise, while the rate
 * of human motion reaches well above 5 Hz (the real qmt recording, walking:
 * 36 % of the shank and 75 % of the thigh gyroscopes' energy above 5 Hz, peaks
 * of 27 rad/s at heel strike); a low-pass there removes rotation the sensors
 * really made, and because rotations about changing axes do not commute
 * (coning) what it removes does not average out but turns into orientation
 * error (the recording's right knee at -23 deg causal, -38 deg zero-phase,
 * instead of -2 deg unfiltered; Benchmarks/bench_butterworth_gait.py). The
 * accelerometer and magnetometer give fusion a reference that it low-passes
 * itself; a causal prefilter delays them against the unfiltered gyroscope by
 * its group delay, 2 / (2 pi fc) at low frequencies for order 3: 64 ms at
 * 5 Hz, 21 ms at 15 Hz. 15 Hz keeps the content of segment motion (gait
 * kinematics below about 10 Hz) and still removes the impact peaks (20-30 %
 * of the leg accelerometers' energy in walking lies above 15 Hz); measured,
 * walking knee and hip extremes within 2.4 deg of the unfiltered ones
 * (5 Hz: 6 deg). A sampling rate of 30 Hz or less needs a lower cutoff.
 */
struct PrefilterSettings
{
  FilterBand band = FilterBand::LowPass;
  int order = 3;
  double cutoffHz = 15.0;
  double cutoff2Hz = 20.0; ///< upper band edge (band-pass / band-stop only)
  FilterMode mode = FilterMode::Causal;
  std::vector<std::string> types{ "ACCEL", "MAGN" };
};

/**
 * The thesis's filter on incoming data (Hahn & Marr 2017): 3rd-order 5 Hz
 * causal Butterworth low-pass on ACCEL, GYRO and MAGN, i.e. scipy's
 * sosfilt(butter(3, 5, fs=fs, output='sos'), x) on every channel.
 */
PrefilterSettings thesisPrefilter();

} // namespace imu

#endif
