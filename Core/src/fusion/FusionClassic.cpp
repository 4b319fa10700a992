// SPDX-License-Identifier: BSD-3-Clause
// Madgwick's and Mahony's filters in the ENU convention (see imu/fusion/FusionClassic.h
// for the equations and the papers they come from).
#include "imu/fusion/FusionClassic.h"

#include <stdexcept>

namespace imu
{
namespace fusion
{
namespace
{

bool givenInitial(const std::array<double, 4>& q)
{
  return std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(q[3]) &&
    (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) > 0.0;
}

/// Unit measured field m/|m| and the reference (0, bn, bu) it implies in the
/// ENU frame of q (Madgwick's magnetic distortion compensation: the field
/// measured in the earth frame, its horizontal part put on North). False when
/// the field is zero.
bool referenceField(const Eigen::Quaterniond& q, const Eigen::Vector3d& m, Eigen::Vector3d& mUnit,
  double& bn, double& bu)
{
  const double mn = m.norm();
  if (!(mn > 0.0))
  {
    return false;
  }
  mUnit = m / mn;
  const Eigen::Vector3d h = q * mUnit;
  bn = std::hypot(h.x(), h.y());
  bu = h.z();
  return true;
}

} // namespace

void madgwickGradient(const Eigen::Quaterniond& q, const Eigen::Vector3d& a,
  const Eigen::Vector3d* m, double bn, double bu, double grad[4])
{
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  // Gravity: f_g = R^T (0,0,1) - a, R^T (0,0,1) = third row of R(q).
  const double fg0 = 2.0 * (x * z - w * y) - a.x();
  const double fg1 = 2.0 * (y * z + w * x) - a.y();
  const double fg2 = 1.0 - 2.0 * (x * x + y * y) - a.z();
  // J_g^T f_g; rows of J_g (d/dw, d/dx, d/dy, d/dz):
  //   [-2y, 2z, -2w, 2x], [2x, 2w, 2z, 2y], [0, -4x, -4y, 0].
  grad[0] = -2.0 * y * fg0 + 2.0 * x * fg1;
  grad[1] = 2.0 * z * fg0 + 2.0 * w * fg1 - 4.0 * x * fg2;
  grad[2] = -2.0 * w * fg0 + 2.0 * z * fg1 - 4.0 * y * fg2;
  grad[3] = 2.0 * x * fg0 + 2.0 * y * fg1;
  if (!m)
  {
    return;
  }
  // Field: f_b = R^T (0, bn, bu) - m = bn * (second row of R) + bu * (third row) - m.
  const double fb0 = 2.0 * bn * (x * y + w * z) + 2.0 * bu * (x * z - w * y) - m->x();
  const double fb1 = bn * (1.0 - 2.0 * (x * x + z * z)) + 2.0 * bu * (y * z + w * x) - m->y();
  const double fb2 = 2.0 * bn * (y * z - w * x) + bu * (1.0 - 2.0 * (x * x + y * y)) - m->z();
  // Rows of J_b (derived by hand from the three components above):
  //   d fb0 = [2bn z - 2bu y,  2bn y + 2bu z,      2bn x - 2bu w,       2bn w + 2bu x]
  //   d fb1 = [2bu x,          -4bn x + 2bu w,     2bu z,               -4bn z + 2bu y]
  //   d fb2 = [-2bn x,         -2bn w - 4bu x,     2bn z - 4bu y,       2bn y]
  grad[0] += (2.0 * bn * z - 2.0 * bu * y) * fb0 + 2.0 * bu * x * fb1 - 2.0 * bn * x * fb2;
  grad[1] += (2.0 * bn * y + 2.0 * bu * z) * fb0 + (-4.0 * bn * x + 2.0 * bu * w) * fb1 +
    (-2.0 * bn * w - 4.0 * bu * x) * fb2;
  grad[2] +=
    (2.0 * bn * x - 2.0 * bu * w) * fb0 + 2.0 * bu * z * fb1 + (2.0 * bn * z - 4.0 * bu * y) * fb2;
  grad[3] +=
    (2.0 * bn * w + 2.0 * bu * x) * fb0 + (-4.0 * bn * z + 2.0 * bu * y) * fb1 + 2.0 * bn * y * fb2;
}

namespace
{
/// The sample loop Madgwick and Mahony share: lost samples give NaN rows, the
/// first usable sample (or one after a gap longer than kRestartGap) starts from
/// `initial` or the accelerometer/magnetometer orientation, every other sample
/// calls `step(q, w, a, m, dt)` to advance the estimate. `state` carries the
/// loop's variables from one chunk of a stream to the next (the batch run is
/// one chunk from a fresh state); they are worked on as locals and stored back.
template <typename Step>
void runSampleLoop(const Samples& s, const std::array<double, 4>& initial, ClassicLoopState& state,
  double* quatOut, Step&& step)
{
  const bool useInitial = givenInitial(initial);
  bool started = state.started;
  Eigen::Quaterniond q = state.q;
  double tPrev = state.tPrev;
  for (std::size_t k = 0; k < s.n; ++k)
  {
    double* out = quatOut + 4 * k;
    if (!sampleUsable(s, k))
    {
      storeNaN(out);
      continue;
    }
    const Eigen::Map<const Eigen::Vector3d> w(s.gyr + 3 * k);
    const Eigen::Map<const Eigen::Vector3d> a(s.acc + 3 * k);
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    if (s.mag)
    {
      m = Eigen::Map<const Eigen::Vector3d>(s.mag + 3 * k);
    }
    const double dt = s.time[k] - tPrev;
    if (!started && useInitial)
    {
      q = Eigen::Quaterniond(initial[0], initial[1], initial[2], initial[3]).normalized();
    }
    else if (!started || dt > kRestartGap)
    {
      q = initialOrientation(a, s.mag ? &m : nullptr, q);
    }
    else
    {
      step(q, w, a, m, dt);
    }
    storeQuat(q, out);
    tPrev = s.time[k];
    started = true;
  }
  state.started = started;
  state.q = q;
  state.tPrev = tPrev;
}

void checkMadgwick(const MadgwickParams& p)
{
  if (!(p.beta >= 0.0) || !std::isfinite(p.beta))
  {
    throw std::invalid_argument("Madgwick: beta must be >= 0");
  }
}

void checkMahony(const MahonyParams& p)
{
  if (!(p.kp >= 0.0) || !(p.ki >= 0.0) || !std::isfinite(p.kp) || !std::isfinite(p.ki))
  {
    throw std::invalid_argument("Mahony: Kp and Ki must be >= 0");
  }
  if (!(p.biasClip > 0.0))
  {
    throw std::invalid_argument("Mahony: the bias clip must be > 0 rad/s");
  }
}

/// Madgwick over already validated samples, continuing `state`.
void madgwickChunk(
  const Samples& s, const MadgwickParams& p, ClassicLoopState& state, double* quatOut)
{
  runSampleLoop(s, p.initial, state, quatOut,
    [&](Eigen::Quaterniond& q, const Eigen::Map<const Eigen::Vector3d>& w,
      const Eigen::Map<const Eigen::Vector3d>& a, const Eigen::Vector3d& m, double dt)
    {
      // Rate of change from the gyroscope: 1/2 q (x) (0, w).
      Eigen::Quaterniond dq = q * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z());
      Eigen::Vector4d qdot = 0.5 * dq.coeffs(); // Eigen order x, y, z, w
      const double an = a.norm();
      if (an > 0.0)
      {
        Eigen::Vector3d mUnit;
        double bn = 0.0, bu = 0.0;
        const bool field = s.mag && referenceField(q, m, mUnit, bn, bu);
        double g[4];
        madgwickGradient(q, a / an, field ? &mUnit : nullptr, bn, bu, g);
        const double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2] + g[3] * g[3]);
        if (gn > 0.0)
        {
          const double f = p.beta / gn;
          qdot[3] -= f * g[0];
          qdot[0] -= f * g[1];
          qdot[1] -= f * g[2];
          qdot[2] -= f * g[3];
        }
      }
      q.coeffs() += dt * qdot;
      q.normalize();
    });
}

/// Mahony over already validated samples, continuing `state` and the bias estimate.
void mahonyChunk(const Samples& s, const MahonyParams& p, ClassicLoopState& state,
  Eigen::Vector3d& bias, double* quatOut)
{
  runSampleLoop(s, p.initial, state, quatOut,
    [&](Eigen::Quaterniond& q, const Eigen::Map<const Eigen::Vector3d>& w,
      const Eigen::Map<const Eigen::Vector3d>& a, const Eigen::Vector3d& m, double dt)
    {
      // w_mes = sum of measured x estimated directions (sensor axes).
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      const double an = a.norm();
      const Eigen::Quaterniond qc = q.conjugate();
      const Eigen::Vector3d up = qc * Eigen::Vector3d::UnitZ(); // estimated vertical, sensor axes
      if (an > 0.0)
      {
        e += (a / an).cross(up);
      }
      Eigen::Vector3d mUnit;
      double bn = 0.0, bu = 0.0;
      if (s.mag && referenceField(q, m, mUnit, bn, bu))
      {
        // Heading only: the part of the field's correction about the vertical.
        const Eigen::Vector3d em = mUnit.cross(qc * Eigen::Vector3d(0.0, bn, bu));
        e += em.dot(up) * up;
      }
      if (p.ki > 0.0)
      {
        bias -= p.ki * dt * e; // b' = -Ki w_mes, clipped per axis (anti-windup)
        bias = bias.cwiseMin(p.biasClip).cwiseMax(-p.biasClip);
      }
      const Eigen::Vector3d omega = w - bias + p.kp * e;
      q = (q * quatFromRotationVector(dt * omega)).normalized();
    });
}
} // namespace

void runMadgwick(const Samples& s, const MadgwickParams& p, double* quatOut)
{
  validate(s);
  checkMadgwick(p);
  ClassicLoopState state;
  madgwickChunk(s, p, state, quatOut);
}

void runMahony(const Samples& s, const MahonyParams& p, double* quatOut)
{
  validate(s);
  checkMahony(p);
  ClassicLoopState state;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  mahonyChunk(s, p, state, bias, quatOut);
}

MadgwickStream::MadgwickStream(const MadgwickParams& p)
  : P(p)
{
  checkMadgwick(this->P);
}

void MadgwickStream::process(const Samples& chunk, double* quatOut)
{
  validateContinuation(chunk, this->LastTime, this->Count);
  madgwickChunk(chunk, this->P, this->State, quatOut);
  this->Count += chunk.n;
  if (chunk.n > 0)
  {
    this->LastTime = chunk.time[chunk.n - 1];
  }
}

MahonyStream::MahonyStream(const MahonyParams& p)
  : P(p)
{
  checkMahony(this->P);
}

void MahonyStream::process(const Samples& chunk, double* quatOut)
{
  validateContinuation(chunk, this->LastTime, this->Count);
  mahonyChunk(chunk, this->P, this->State, this->Bias, quatOut);
  this->Count += chunk.n;
  if (chunk.n > 0)
  {
    this->LastTime = chunk.time[chunk.n - 1];
  }
}

} // namespace fusion
} // namespace imu
