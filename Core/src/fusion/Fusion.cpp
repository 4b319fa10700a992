// SPDX-License-Identifier: BSD-3-Clause
// Shared parts of the orientation-fusion methods: names, input checks, the
// accelerometer/magnetometer orientation, tilt correction, dispatch.
#include "imu/fusion/Fusion.h"

#include "imu/fusion/FusionClassic.h"
#include "imu/fusion/FusionTrust.h"
#include "imu/fusion/FusionVQF.h"

#include <cctype>
#include <sstream>
#include <stdexcept>

namespace imu
{
namespace fusion
{

const char* methodName(Method m)
{
  switch (m)
  {
    case Method::Trust:
      return "Trust";
    case Method::Madgwick:
      return "Madgwick";
    case Method::Mahony:
      return "Mahony";
    case Method::VQF:
      return "VQF";
    case Method::VQFOffline:
      return "VQFOffline";
  }
  return "Unknown";
}

bool parseMethod(const std::string& name, Method& method)
{
  const Method all[] = { Method::Trust, Method::Madgwick, Method::Mahony, Method::VQF,
    Method::VQFOffline };
  for (Method m : all)
  {
    const std::string ref = methodName(m);
    if (ref.size() != name.size())
    {
      continue;
    }
    bool same = true;
    for (std::size_t i = 0; i < ref.size() && same; ++i)
    {
      same = std::tolower(static_cast<unsigned char>(ref[i])) ==
        std::tolower(static_cast<unsigned char>(name[i]));
    }
    if (same)
    {
      method = m;
      return true;
    }
  }
  return false;
}

void validate(const Samples& s)
{
  if (s.n == 0)
  {
    return;
  }
  if (!s.time || !s.gyr || !s.acc)
  {
    throw std::invalid_argument(
      "orientation fusion: time, gyroscope and accelerometer samples are required");
  }
  for (std::size_t k = 0; k < s.n; ++k)
  {
    if (!std::isfinite(s.time[k]))
    {
      std::ostringstream msg;
      msg << "orientation fusion: time stamp " << k << " is not finite";
      throw std::invalid_argument(msg.str());
    }
    if (k > 0 && !(s.time[k] > s.time[k - 1]))
    {
      std::ostringstream msg;
      msg.precision(17);
      msg << "orientation fusion: time stamps must increase, but sample " << k
          << " (t = " << s.time[k] << " s) does not come after sample " << k - 1
          << " (t = " << s.time[k - 1] << " s)";
      throw std::invalid_argument(msg.str());
    }
  }
}

void validateContinuation(const Samples& chunk, double lastTime, std::size_t offset)
{
  if (chunk.n == 0)
  {
    return;
  }
  if (!chunk.time || !chunk.gyr || !chunk.acc)
  {
    throw std::invalid_argument(
      "orientation fusion: time, gyroscope and accelerometer samples are required");
  }
  for (std::size_t k = 0; k < chunk.n; ++k)
  {
    const double previous = k > 0 ? chunk.time[k - 1] : lastTime;
    if (!std::isfinite(chunk.time[k]))
    {
      std::ostringstream msg;
      msg << "orientation fusion: time stamp " << offset + k << " is not finite";
      throw std::invalid_argument(msg.str());
    }
    if ((k > 0 || std::isfinite(lastTime)) && !(chunk.time[k] > previous))
    {
      std::ostringstream msg;
      msg.precision(17);
      msg << "orientation fusion: time stamps must increase, but sample " << offset + k
          << " (t = " << chunk.time[k] << " s) does not come after sample " << offset + k - 1
          << " (t = " << previous << " s)";
      throw std::invalid_argument(msg.str());
    }
  }
}

Eigen::Quaterniond tiltCorrected(const Eigen::Quaterniond& q, const Eigen::Vector3d& acc)
{
  const double an = acc.norm();
  if (!(an > 0.0))
  {
    return q;
  }
  const Eigen::Vector3d upMeasured = q * (acc / an);
  // Shortest rotation taking the measured up onto earth z, about the horizontal
  // axis upMeasured x z (for an upside-down reading Eigen picks some axis
  // orthogonal to both, still a horizontal one).
  const Eigen::Quaterniond c =
    Eigen::Quaterniond::FromTwoVectors(upMeasured, Eigen::Vector3d::UnitZ());
  return (c * q).normalized();
}

Eigen::Quaterniond initialOrientation(
  const Eigen::Vector3d& acc, const Eigen::Vector3d* mag, const Eigen::Quaterniond& previous)
{
  Eigen::Quaterniond q;
  if (mag && orientationFromAccMag(acc, *mag, q))
  {
    return q;
  }
  return tiltCorrected(previous, acc);
}

void run(Method method, const Samples& s, const MethodParams& params, double* quatOut)
{
  switch (method)
  {
    case Method::Trust:
      runTrust(s, params.trust ? *params.trust : TrustParams(), quatOut);
      return;
    case Method::Madgwick:
      runMadgwick(s, params.madgwick ? *params.madgwick : MadgwickParams(), quatOut);
      return;
    case Method::Mahony:
      runMahony(s, params.mahony ? *params.mahony : MahonyParams(), quatOut);
      return;
    case Method::VQF:
      runVQF(s, params.vqf ? *params.vqf : VQFParams(), quatOut);
      return;
    case Method::VQFOffline:
      runVQFOffline(s, params.vqf ? *params.vqf : VQFParams(), quatOut);
      return;
  }
  throw std::invalid_argument("orientation fusion: unknown method");
}

} // namespace fusion
} // namespace imu
