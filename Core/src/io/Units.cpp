// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/Constants.h"
#include "imu/io/Units.h"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>

namespace imu
{
namespace bids
{
namespace
{

/// SI dimension exponents: length, time, plane angle, magnetic flux density.
struct Dim
{
  int L = 0, T = 0, A = 0, B = 0;
  bool operator==(const Dim& o) const { return L == o.L && T == o.T && A == o.A && B == o.B; }
};

struct Symbol
{
  double scale;
  Dim dim;
};

// Exact (case-sensitive) unit symbols.
const std::map<std::string, Symbol>& symbols()
{
  static const std::map<std::string, Symbol> table = {
    { "m", { 1.0, { 1, 0, 0, 0 } } },
    { "km", { 1e3, { 1, 0, 0, 0 } } },
    { "cm", { 1e-2, { 1, 0, 0, 0 } } },
    { "mm", { 1e-3, { 1, 0, 0, 0 } } },
    { "um", { 1e-6, { 1, 0, 0, 0 } } },
    { "s", { 1.0, { 0, 1, 0, 0 } } },
    { "ms", { 1e-3, { 0, 1, 0, 0 } } },
    { "us", { 1e-6, { 0, 1, 0, 0 } } },
    { "ns", { 1e-9, { 0, 1, 0, 0 } } },
    { "min", { 60.0, { 0, 1, 0, 0 } } },
    { "h", { 3600.0, { 0, 1, 0, 0 } } },
    { "rad", { 1.0, { 0, 0, 1, 0 } } },
    { "mrad", { 1e-3, { 0, 0, 1, 0 } } },
    { "deg", { kDeg, { 0, 0, 1, 0 } } },
    { "dps", { kDeg, { 0, -1, 1, 0 } } }, // degrees per second (IMU datasheets)
    { "g", { kStandardGravity, { 1, -2, 0, 0 } } },
    { "mg", { kStandardGravity * 1e-3, { 1, -2, 0, 0 } } },
    { "T", { 1.0, { 0, 0, 0, 1 } } },
    { "mT", { 1e-3, { 0, 0, 0, 1 } } },
    { "uT", { 1e-6, { 0, 0, 0, 1 } } },
    { "nT", { 1e-9, { 0, 0, 0, 1 } } },
    { "G", { 1e-4, { 0, 0, 0, 1 } } },
    { "Gs", { 1e-4, { 0, 0, 0, 1 } } },
    { "mG", { 1e-7, { 0, 0, 0, 1 } } },
  };
  return table;
}

// Long names, matched case-insensitively, mapped onto a symbol of the table above.
const std::map<std::string, std::string>& longNames()
{
  static const std::map<std::string, std::string> table = { { "deg", "deg" }, { "degree", "deg" },
    { "degrees", "deg" }, { "rad", "rad" }, { "radian", "rad" }, { "radians", "rad" },
    { "sec", "s" }, { "second", "s" }, { "seconds", "s" }, { "msec", "ms" }, { "gauss", "G" },
    { "tesla", "T" }, { "meter", "m" }, { "meters", "m" }, { "metre", "m" }, { "metres", "m" },
    { "dps", "dps" } };
  return table;
}

std::string trim(const std::string& s)
{
  std::size_t b = 0;
  std::size_t e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b])))
  {
    ++b;
  }
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1])))
  {
    --e;
  }
  return s.substr(b, e - b);
}

std::string lower(std::string s)
{
  for (char& c : s)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return s;
}

/// Replaces the few non-ASCII characters seen in unit strings by ASCII
/// equivalents; returns false on any other non-ASCII byte.
bool asciiFold(const std::string& in, std::string& out)
{
  static const std::array<std::pair<const char*, const char*>, 11> repl = { {
    { "\xC2\xB0", "deg" },   // degree sign
    { "\xC2\xBA", "deg" },   // masculine ordinal, often typed for the degree sign
    { "\xC2\xB5", "u" },     // micro sign
    { "\xCE\xBC", "u" },     // Greek small mu
    { "\xC2\xB7", "*" },     // middle dot
    { "\xE2\x8B\x85", "*" }, // dot operator
    { "\xE2\x81\xBB", "-" }, // superscript minus
    { "\xC2\xB9", "1" },     // superscripts one, two, three
    { "\xC2\xB2", "2" },
    { "\xC2\xB3", "3" },
    { "\xE2\x81\xB4", "4" },
  } };
  out.clear();
  std::size_t i = 0;
  while (i < in.size())
  {
    const unsigned char c = static_cast<unsigned char>(in[i]);
    if (c < 0x80)
    {
      out.push_back(static_cast<char>(c));
      ++i;
      continue;
    }
    bool matched = false;
    for (const auto& r : repl)
    {
      const std::string key = r.first;
      if (in.compare(i, key.size(), key) == 0)
      {
        out += r.second;
        i += key.size();
        matched = true;
        break;
      }
    }
    if (!matched)
    {
      return false;
    }
  }
  return true;
}

/// Parses a product of unit symbols with integer exponents (grammar in Units.h).
bool parseUnit(const std::string& raw, double& scale, Dim& dim)
{
  std::string s;
  if (!asciiFold(trim(raw), s) || s.empty())
  {
    return false;
  }
  scale = 1.0;
  dim = Dim();
  std::size_t i = 0;
  bool divide = false;
  bool haveFactor = false;
  auto isSep = [&](std::size_t k)
  {
    return s[k] == ' ' || s[k] == '\t' || s[k] == '.' ||
      (s[k] == '*' && (k + 1 >= s.size() || s[k + 1] != '*'));
  };
  while (i < s.size())
  {
    if (isSep(i))
    {
      ++i;
      continue;
    }
    if (s[i] == '/')
    {
      if (divide || !haveFactor)
      {
        return false; // "//" or a leading '/'
      }
      divide = true;
      ++i;
      continue;
    }
    // One factor: a symbol or the number 1.
    Symbol sym{ 1.0, Dim() };
    if (s[i] == '1' && (i + 1 >= s.size() || !std::isdigit(static_cast<unsigned char>(s[i + 1]))))
    {
      ++i;
    }
    else if (std::isalpha(static_cast<unsigned char>(s[i])))
    {
      std::size_t j = i;
      while (j < s.size() && std::isalpha(static_cast<unsigned char>(s[j])))
      {
        ++j;
      }
      const std::string name = s.substr(i, j - i);
      auto it = symbols().find(name);
      if (it == symbols().end())
      {
        auto ln = longNames().find(lower(name));
        if (ln == longNames().end())
        {
          return false;
        }
        it = symbols().find(ln->second);
      }
      sym = it->second;
      i = j;
    }
    else
    {
      return false;
    }
    // Optional exponent: "^-2", "**2", "2", "-2", "+2".
    int exponent = 1;
    if (i < s.size())
    {
      std::size_t k = i;
      if (s[k] == '^')
      {
        ++k;
      }
      else if (s.compare(k, 2, "**") == 0)
      {
        k += 2;
      }
      const bool marked = k != i;
      int sign = 1;
      if (k < s.size() && (s[k] == '-' || s[k] == '+'))
      {
        sign = s[k] == '-' ? -1 : 1;
        ++k;
      }
      std::size_t d = k;
      while (d < s.size() && std::isdigit(static_cast<unsigned char>(s[d])))
      {
        ++d;
      }
      if (d > k)
      {
        if (d - k > 1)
        {
          return false; // exponents beyond 9 are not units of this domain
        }
        exponent = sign * (s[k] - '0');
        i = d;
      }
      else if (marked || k != i)
      {
        return false; // "^" or a sign without digits
      }
    }
    if (divide)
    {
      exponent = -exponent;
      divide = false;
    }
    for (int e = 0; e < std::abs(exponent); ++e)
    {
      scale = exponent > 0 ? scale * sym.scale : scale / sym.scale;
    }
    dim.L += exponent * sym.dim.L;
    dim.T += exponent * sym.dim.T;
    dim.A += exponent * sym.dim.A;
    dim.B += exponent * sym.dim.B;
    haveFactor = true;
  }
  return haveFactor && !divide;
}

std::string dimString(const Dim& d)
{
  std::string out;
  auto add = [&](const char* n, int e)
  {
    if (e != 0)
    {
      out += n + std::to_string(e);
    }
  };
  add("L", d.L);
  add("T", d.T);
  add("A", d.A);
  add("B", d.B);
  return out.empty() ? "1" : out;
}

bool isQuaternionComponent(const std::string& c)
{
  return c == "quat_w" || c == "quat_x" || c == "quat_y" || c == "quat_z";
}

struct Target
{
  Dim dim;
  double scale;
  const char* unit;
};

const std::map<std::string, Target>& targets()
{
  static const std::map<std::string, Target> table = {
    { "ACCEL", { { 1, -2, 0, 0 }, 1.0, "m/s^2" } },
    { "GYRO", { { 0, -1, 1, 0 }, 1.0, "rad/s" } },
    { "ANGACCEL", { { 0, -2, 1, 0 }, 1.0, "rad/s^2" } },
    { "POS", { { 1, 0, 0, 0 }, 1.0, "m" } },
    { "VEL", { { 1, -1, 0, 0 }, 1.0, "m/s" } },
    { "JNTANG", { { 0, 0, 1, 0 }, kDeg, "deg" } },
    { "LATENCY", { { 0, 1, 0, 0 }, 1.0, "s" } },
    { "MAGN", { { 0, 0, 0, 1 }, 1e-6, "uT" } },
  };
  return table;
}

} // namespace

bool isUnitlessSpelling(const std::string& unit)
{
  const std::string u = lower(trim(unit));
  return u.empty() || u == "n/a" || u == "1" || u == "a.u." || u == "a.u" || u == "au" ||
    u == "arbitrary" || u == "arbitrary units" || u == "arb. units" || u == "unitless" ||
    u == "none";
}

std::string contractUnit(const std::string& type, const std::string& component)
{
  if (type == "ORNT")
  {
    return isQuaternionComponent(component) ? "n/a" : "rad";
  }
  auto it = targets().find(type);
  return it == targets().end() ? std::string() : std::string(it->second.unit);
}

std::optional<double> siScale(const std::string& unit, std::string* dimension)
{
  double scale = 1.0;
  Dim dim;
  if (!parseUnit(unit, scale, dim))
  {
    return std::nullopt;
  }
  if (dimension)
  {
    *dimension = dimString(dim);
  }
  return scale;
}

std::optional<UnitConversion> findConversion(
  const std::string& type, const std::string& component, const std::string& unit)
{
  UnitConversion conv;
  if (type == "ORNT")
  {
    if (isQuaternionComponent(component))
    {
      if (!isUnitlessSpelling(unit))
      {
        return std::nullopt;
      }
      conv.unit = "n/a";
      conv.unitless = true;
      return conv;
    }
    // Euler angles (components x, y, z): any plane angle, converted to rad.
    double scale = 1.0;
    Dim dim;
    if (!parseUnit(unit, scale, dim) || !(dim == Dim{ 0, 0, 1, 0 }))
    {
      return std::nullopt;
    }
    conv.factor = scale;
    conv.unit = "rad";
    return conv;
  }

  auto target = targets().find(type);
  if (target == targets().end())
  {
    conv.unit = unit; // MISC and non-standard types: kept as they are
    return conv;
  }
  if (type == "MAGN" && isUnitlessSpelling(unit))
  {
    const std::string t = trim(unit);
    conv.unit = t.empty() ? "n/a" : t;
    conv.unitless = true;
    return conv;
  }
  double scale = 1.0;
  Dim dim;
  bool ok = parseUnit(unit, scale, dim);
  if (ok && type == "ACCEL" && trim(unit) == "G")
  {
    // Accelerometer exports often write "G" for multiples of gravity; a flux
    // density is meaningless for ACCEL, so read it as standard gravity.
    scale = kStandardGravity;
    dim = target->second.dim;
  }
  if (!ok || !(dim == target->second.dim))
  {
    return std::nullopt;
  }
  conv.factor = scale == target->second.scale ? 1.0 : scale / target->second.scale;
  conv.unit = target->second.unit;
  return conv;
}

} // namespace bids
} // namespace imu
