// SPDX-License-Identifier: BSD-3-Clause
// Unit conversion of Motion-BIDS channels to the units of the data contract.
//
// A Motion-BIDS channels.tsv gives every channel a `units` string (free text in
// practice: "m/s^2", "m s-2", "g", "deg/s", "°/s", "µT", "mG", ...). The pipeline
// works in SI (see SignalTable.h), so every channel is converted on reading by a
// single factor to the contract unit of its type:
//   ACCEL    -> m/s^2      GYRO   -> rad/s     ANGACCEL -> rad/s^2
//   POS      -> m          VEL    -> m/s       JNTANG   -> deg
//   LATENCY  -> s          MAGN   -> uT (or unitless "a.u." kept as it is)
//   ORNT     -> quaternion components unitless ("n/a"), Euler components (x,y,z) -> rad
// Any other type keeps its unit unchanged (factor 1).
//
// The unit strings are parsed by a small hand-written grammar (no packaged library
// parses the informal unit spellings found in BIDS exports): a product of symbols
// with optional integer exponents, separated by spaces, '*', '.', U+00B7 or '/'
// ('/' divides by the factor that follows it), e.g. "m/s^2", "m/s2", "m s-2",
// "m*s**-2", "m·s⁻²", "deg/s", "dps", "1/s". Symbols are case-sensitive
// ("g" is standard gravity, "G" is gauss, "mG" milligauss, "mg" milli-g), with
// case-insensitive long names (deg, degree(s), rad, radian(s), sec, gauss, tesla).
#ifndef imu_Units_h
#define imu_Units_h

#include "imu/base/Constants.h"
#include <optional>
#include <string>

namespace imu
{
namespace bids
{

/// Standard gravity in m/s^2 (CGPM 1901), used for the unit "g".
using imu::kStandardGravity; // imu/base/Constants.h

/// How the values of one channel map onto the contract unit.
struct UnitConversion
{
  /// contract value = file value * factor (exactly 1 when no conversion is needed).
  double factor = 1.0;
  /// Unit of the converted values ("m/s^2", "rad/s", ...; for unitless channels
  /// the file's own spelling, e.g. "a.u." or "n/a").
  std::string unit;
  /// True when the channel has no physical unit (quaternions, MAGN in a.u.).
  bool unitless = false;
};

/// Contract unit of a Motion-BIDS type and component ("m/s^2" for ACCEL, "rad"
/// for an Euler ORNT component, "n/a" for a quaternion component); empty when
/// the type has no fixed unit (MISC and non-standard types).
std::string contractUnit(const std::string& type, const std::string& component);

/// True for spellings of "no unit": "", "n/a", "1", "a.u.", "au", "arbitrary",
/// "arbitrary units", "unitless", "none" (case-insensitive, trimmed).
bool isUnitlessSpelling(const std::string& unit);

/**
 * Conversion of a channel with the given type, component and unit to the contract
 * unit. Returns std::nullopt when the unit is not understood for that type (the
 * caller reports the channel and its position in channels.tsv).
 */
std::optional<UnitConversion> findConversion(
  const std::string& type, const std::string& component, const std::string& unit);

/// Scale factor of a unit to coherent SI (rad for angles, T for flux density):
/// e.g. 1e-3 for "mm", pi/180 for "deg/s", 9.80665 for "g". Returns std::nullopt
/// when the string does not parse. `dimension` receives a canonical description
/// of the SI dimension (e.g. "L1T-2"), useful to compare two units.
std::optional<double> siScale(const std::string& unit, std::string* dimension = nullptr);

} // namespace bids
} // namespace imu

#endif
