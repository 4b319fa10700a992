// SPDX-License-Identifier: BSD-3-Clause
// Sampling a time series at an arbitrary time: binary search in the time
// column, linear interpolation between the two bracketing samples with
// explicit NaN handling, clamping at the ends, and decimation of a time
// column into a bounded list of time steps (for ParaView's TIME_STEPS).
//
// Time columns are in seconds and must be non-decreasing and NaN-free
// (checkTimeColumn() says where they are not). Values are row-major:
// values[row * components + c], as imu::Signal stores them.
#ifndef imu_TimeSeries_h
#define imu_TimeSeries_h

#include <cstddef>
#include <string>
#include <vector>

namespace imu
{

/**
 * Index i of the sample interval [t[i], t[i+1]] that holds x: the largest i
 * with t[i] <= x, clamped to [0, n-2] so that i+1 is always a valid row when
 * n >= 2 (x before the first sample gives 0, x at or after the last gives
 * n-2). Returns 0 when n < 2 or x is NaN. O(log n); t must be non-decreasing.
 */
std::size_t lowerIndex(const std::vector<double>& t, double x);

/// Two rows and the weight of the second: value = (1 - weight) * v[i0] + weight * v[i1].
struct Bracket
{
  std::size_t i0 = 0;
  std::size_t i1 = 0;
  double weight = 0.0; ///< in [0, 1]; 0 means "exactly row i0"
};

/**
 * The rows and weight for sampling at x with linear interpolation, clamped at
 * the ends (x <= t[0] gives row 0 alone, x >= t[n-1] the last row alone).
 * Zero-length intervals (repeated time stamps) select the later row once x
 * reaches it. Precondition: t non-empty.
 */
Bracket bracket(const std::vector<double>& t, double x);

/**
 * Samples a multi-component series at time x into out[0..components).
 * `values` holds t.size() rows of `components` doubles, row-major. A row takes
 * part only when its weight is non-zero; the result is valid (returns true)
 * when every component of every participating row is finite. So at a sample
 * time only that sample matters, even if its neighbours are NaN; between two
 * samples both must be valid. When invalid, out is filled with NaN. Returns
 * false for an empty series or components < 1. O(log n).
 */
bool interpolate(
  const std::vector<double>& t, const double* values, int components, double x, double* out);

/// The same for a vector of values; false too when it holds fewer than t.size() rows.
bool interpolate(const std::vector<double>& t, const std::vector<double>& values, int components,
  double x, double* out);

/// True when every component of the given row of a row-major block is finite.
bool rowIsFinite(const double* values, int components, std::size_t row);

/**
 * The nearest row at or before `from` (clamped to rows-1) whose components are
 * all finite; if there is none, the nearest one after it. Returns false (and
 * leaves row unchanged) when no row is finite. Used to place a point at a
 * NaN-free fallback position.
 */
bool nearestFiniteRow(
  const double* values, int components, std::size_t rows, std::size_t from, std::size_t& row);

/**
 * Empty when t is usable as a time column (every entry finite, non-decreasing);
 * otherwise a message naming the first offending row (0-based).
 */
std::string checkTimeColumn(const std::vector<double>& t);

/**
 * At most maxCount entries of t, evenly spread over its rows and always
 * including the first and the last (for maxCount >= 2); all of t when it is
 * short enough. maxCount 0 gives an empty list, 1 the first entry.
 */
std::vector<double> decimateTimes(const std::vector<double>& t, std::size_t maxCount);

} // namespace imu

#endif
