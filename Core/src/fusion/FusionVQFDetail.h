// SPDX-License-Identifier: BSD-3-Clause
// Private helpers of FusionVQF*.cpp (quaternion arithmetic on plain arrays,
// w, x, y, z; the per-sample record of a pass used by the offline smoother).
#ifndef imu_FusionVQFDetail_h
#define imu_FusionVQFDetail_h

#include "imu/base/Constants.h"
#include "imu/fusion/FusionVQF.h"

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace imu
{
namespace fusion
{
namespace vqfdetail
{

inline double sq(double x)
{
  return x * x;
}

inline bool finite3(const double* v)
{
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

inline double wrapPi(double a)
{
  if (a > M_PI || a < -M_PI)
  {
    a = std::remainder(a, 2.0 * M_PI);
  }
  return a;
}

/// c = a (x) b (Hamilton product; c may not alias a or b)
inline void qmul(const double* a, const double* b, double* c)
{
  c[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  c[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  c[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  c[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

inline void qnormalize(double* q)
{
  const double inv = 1.0 / std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  q[0] *= inv;
  q[1] *= inv;
  q[2] *= inv;
  q[3] *= inv;
}

/// out = q v q^-1 for a unit quaternion (out may not alias v)
inline void qrotate(const double* q, const double* v, double* out)
{
  // t = 2 u x v; out = v + w t + u x t
  const double tx = 2.0 * (q[2] * v[2] - q[3] * v[1]);
  const double ty = 2.0 * (q[3] * v[0] - q[1] * v[2]);
  const double tz = 2.0 * (q[1] * v[1] - q[2] * v[0]);
  out[0] = v[0] + q[0] * tx + (q[2] * tz - q[3] * ty);
  out[1] = v[1] + q[0] * ty + (q[3] * tx - q[1] * tz);
  out[2] = v[2] + q[0] * tz + (q[1] * ty - q[2] * tx);
}

/// Rows 0 and 1 of the rotation matrix of unit q (r[0..2] row 0, r[3..5] row 1).
inline void rotationRows01(const double* q, double* r)
{
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  r[0] = 1.0 - 2.0 * (y * y + z * z);
  r[1] = 2.0 * (x * y - w * z);
  r[2] = 2.0 * (x * z + w * y);
  r[3] = 2.0 * (x * y + w * z);
  r[4] = 1.0 - 2.0 * (x * x + z * z);
  r[5] = 2.0 * (y * z - w * x);
}

/// What the offline smoother keeps of a pass, per sample.
struct PassRecord
{
  std::vector<double> bias;                ///< 3n, rad/s
  std::vector<double> biasVar;             ///< 3n, diagonal of the bias covariance
  std::vector<unsigned char> magDisturbed; ///< n
  std::vector<unsigned char> valid;        ///< n
  std::vector<unsigned char> rest;         ///< n, the stream's rest detection
  explicit PassRecord(std::size_t n)
    : bias(3 * n)
    , biasVar(3 * n)
    , magDisturbed(n)
    , valid(n)
    , rest(n)
  {
  }
  void store(std::size_t i, const VQFStream& f, bool ok)
  {
    f.bias(&this->bias[3 * i]);
    f.biasVariance(&this->biasVar[3 * i]);
    this->magDisturbed[i] = f.magDisturbed() ? 1 : 0;
    this->valid[i] = ok ? 1 : 0;
    this->rest[i] = ok && f.rest() ? 1 : 0;
  }
};

double firstStep(const Samples& in);
/// firstStep() of the time-reversed trial (times negated, last row first).
double firstStepReversed(const Samples& in);
void checkSamples(const Samples& in, const double* quatOut);
/// One pass over the trial; quatOut (4n) and rec may be nullptr.
void runStream(VQFStream& f, const Samples& in, double* quatOut, PassRecord* rec);

/// What runStream carries from one sample to the next: the time of the last
/// used sample (NaN at the start and after a gap) and the last step.
struct StreamCursor
{
  double tPrev;
  double dtPrev;
};
/// runStream continuing from `cursor` (updated): runStream is this with the
/// cursor {NaN, firstStep(in) or 0.01}; a live stream calls it chunk by chunk.
/// `rec` indices are chunk-relative; quatOut and rec may be nullptr.
void runStreamFrom(
  VQFStream& f, const Samples& in, double* quatOut, PassRecord* rec, StreamCursor& cursor);

/// The loop of runStreamFrom with what is kept of each sample left to `sink`:
/// sink(i, f, ok) after sample i, ok = the row was used and the stream took it
/// (what runStreamFrom writes a quaternion for). The only state carried from
/// one sample to the next is the cursor's: calls on consecutive blocks of a
/// trial are one call on the trial.
template <class Sink>
void runStreamLoop(VQFStream& f, const Samples& in, StreamCursor& cursor, Sink&& sink)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = in.n;
  double tPrev = cursor.tPrev;
  double dtPrev = cursor.dtPrev;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double t = in.time[i];
    double dt;
    if (std::isfinite(tPrev))
    {
      dt = t - tPrev;
    }
    else
    {
      dt = dtPrev; // first sample (or first after a gap): the last known step
    }
    const double* g = in.gyr + 3 * i;
    const double* a = in.acc + 3 * i;
    const double* m = in.mag ? in.mag + 3 * i : nullptr;
    bool rowValid = std::isfinite(t) && finite3(g) && finite3(a);
    if (rowValid && std::isfinite(tPrev) && !(dt > 0.0))
    {
      rowValid = false; // non-increasing time: the row is not used
    }
    if (rowValid)
    {
      f.update(dt, g, a, m);
      tPrev = t;
      dtPrev = dt;
    }
    else if (!finite3(g) || !finite3(a))
    {
      tPrev = nan; // a gap: the next valid sample integrates over the last step only
    }
    sink(i, f, rowValid && f.lastValid());
  }
  cursor.tPrev = tPrev;
  cursor.dtPrev = dtPrev;
}

} // namespace vqfdetail
} // namespace fusion
} // namespace imu

#endif
