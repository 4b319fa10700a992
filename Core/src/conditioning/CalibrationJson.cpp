// SPDX-License-Identifier: BSD-3-Clause
// The calibration file (JSON, nlohmann_json): format in imu/conditioning/Calibration.h.
// Every value read is validated; errors name the file, the JSON path (RFC
// 6901 pointer) and, where the member is in the text, its line and column.
// The text is parsed by imu/base/JsonText.h (duplicate keys, depth, numbers out of
// range are errors) and read by imu/base/FileIO.h (special files refused, size
// bounded); the file is written atomically.
#include "imu/conditioning/Calibration.h"

#include "imu/base/Constants.h"
#include "imu/base/FileIO.h"
#include "imu/base/JsonText.h"
#include "imu/base/Text.h"

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace imu
{
namespace calib
{

namespace
{
using nlohmann::json;

const char* const kFormat = "IMUMotionCapture calibration";
const int kVersion = 1;

json vec(const Eigen::Vector3d& v)
{
  return json::array({ v[0], v[1], v[2] });
}

json mat(const Eigen::Matrix3d& m)
{
  return json::array({ json::array({ m(0, 0), m(0, 1), m(0, 2) }),
    json::array({ m(1, 0), m(1, 1), m(1, 2) }), json::array({ m(2, 0), m(2, 1), m(2, 2) }) });
}

using imu::jsontext::pointerToken;

/// Reader of one JSON document with error messages
/// "<where>: <path> (line l, column c): <what>".
class Reader
{
public:
  Reader(const std::string& where, const imu::jsontext::Document& doc)
    : Where(where)
    , Doc(doc)
  {
  }

  [[noreturn]] void fail(const std::string& path, const std::string& what) const
  {
    // The member's own key, or the nearest enclosing one that is in the text.
    std::string p = path;
    auto it = this->Doc.keys.find(p);
    while (it == this->Doc.keys.end() && !p.empty())
    {
      p = p.substr(0, p.rfind('/'));
      it = this->Doc.keys.find(p);
    }
    const std::string at = it == this->Doc.keys.end() ? std::string()
                                                      : " (line " +
        std::to_string(it->second.line) + ", column " + std::to_string(it->second.column) + ")";
    // Keys are untrusted: no raw control byte (a NUL would cut the message short).
    const std::string p0 = path.empty() ? std::string("/") : path;
    const std::string shown = imu::text::printable(p0, p0.size());
    throw CalibrationError(this->Where + ": " + shown + ": " + what + at);
  }

  const json& member(const json& obj, const std::string& path, const std::string& key) const
  {
    auto it = obj.find(key);
    if (it == obj.end())
    {
      this->fail(path, "missing member \"" + key + "\"");
    }
    return *it;
  }

  void onlyMembers(
    const json& obj, const std::string& path, std::initializer_list<const char*> allowed) const
  {
    for (auto it = obj.begin(); it != obj.end(); ++it)
    {
      bool ok = false;
      for (const char* a : allowed)
      {
        ok = ok || it.key() == a;
      }
      if (!ok)
      {
        this->fail(path + "/" + pointerToken(it.key()), "unknown member");
      }
    }
  }

  double number(const json& v, const std::string& path) const
  {
    if (!v.is_number())
    {
      this->fail(path, std::string("expected a number, got ") + v.type_name());
    }
    const double d = v.get<double>();
    if (!std::isfinite(d))
    {
      this->fail(path, "expected a finite number");
    }
    return d;
  }

  double number(const json& obj, const std::string& path, const std::string& key, double fallback,
    double lo, double hi) const
  {
    auto it = obj.find(key);
    if (it == obj.end())
    {
      return fallback;
    }
    const std::string p = path + "/" + key;
    const double d = this->number(*it, p);
    if (d < lo || d > hi)
    {
      std::ostringstream os;
      os << "value " << d << " outside [" << lo << ", " << hi << "]";
      this->fail(p, os.str());
    }
    return d;
  }

  std::size_t count(const json& obj, const std::string& path, const std::string& key) const
  {
    auto it = obj.find(key);
    if (it == obj.end())
    {
      return 0;
    }
    if (!it->is_number_integer() || it->get<long long>() < 0)
    {
      this->fail(path + "/" + key, "expected a non-negative integer");
    }
    return static_cast<std::size_t>(it->get<long long>());
  }

  Eigen::Vector3d vector3(const json& v, const std::string& path) const
  {
    if (!v.is_array() || v.size() != 3)
    {
      this->fail(path, "expected an array of 3 numbers");
    }
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i)
    {
      out[i] = this->number(v[i], path + "/" + std::to_string(i));
    }
    return out;
  }

  Eigen::Matrix3d matrix3(const json& v, const std::string& path) const
  {
    if (!v.is_array() || v.size() != 3)
    {
      this->fail(path, "expected an array of 3 rows of 3 numbers");
    }
    Eigen::Matrix3d out;
    for (int r = 0; r < 3; ++r)
    {
      out.row(r) = this->vector3(v[r], path + "/" + std::to_string(r)).transpose();
      for (int c = 0; c < 3; ++c)
      {
        // A correction matrix scales by factors near 1; beyond this it is not one.
        if (!(std::abs(out(r, c)) <= 1e6))
        {
          this->fail(path + "/" + std::to_string(r) + "/" + std::to_string(c),
            "matrix entry " + num(out(r, c)) + " outside [-1e6, 1e6]");
        }
      }
    }
    const double det = out.determinant();
    if (!std::isfinite(det))
    {
      this->fail(path, "the matrix's determinant is not finite");
    }
    if (std::abs(det) <= 1e-9)
    {
      this->fail(path, "the matrix is singular (determinant " + num(det) + ")");
    }
    if (det < 0)
    {
      this->fail(path,
        "the matrix mirrors the axes (determinant " + num(det) +
          "); a calibration matrix keeps their handedness");
    }
    return out;
  }

  std::string string(const json& v, const std::string& path) const
  {
    if (!v.is_string())
    {
      this->fail(path, std::string("expected a string, got ") + v.type_name());
    }
    return v.get<std::string>();
  }

  void unit(const json& obj, const std::string& path, const std::string& expected) const
  {
    const std::string u = this->string(this->member(obj, path, "unit"), path + "/unit");
    if (u != expected)
    {
      this->fail(
        path + "/unit", "unit \"" + u + "\" is not \"" + expected + "\" (the contract unit)");
    }
  }

  static std::string num(double v) { return imu::text::number(v, 6); }

  const std::string Where;
  const imu::jsontext::Document& Doc;
};
}

std::string toJson(const Calibration& calibration)
{
  json sensors = json::object();
  for (const auto& s : calibration.sensors)
  {
    json e = json::object();
    const auto& m = s.magn;
    e["MAGN"] = { { "method", methodName(m.method) }, { "unit", "uT" }, { "offset", vec(m.offset) },
      { "matrix", mat(m.matrix) }, { "minimum", vec(m.minimum) }, { "maximum", vec(m.maximum) },
      { "fieldMagnitude", m.fieldMagnitude }, { "residual", m.residual },
      { "coverage", m.coverage }, { "samples", m.samples } };
    const auto& g = s.gyro;
    e["GYRO"] = { { "method", methodName(g.method) }, { "unit", "rad/s" },
      { "offset", vec(g.offset) }, { "noiseStd", vec(g.noiseStd) },
      { "windowStart", g.windowStart }, { "windowEnd", g.windowEnd }, { "samples", g.samples } };
    const auto& a = s.accel;
    e["ACCEL"] = { { "method", methodName(a.method) }, { "unit", "m/s^2" },
      { "offset", vec(a.offset) }, { "matrix", mat(a.matrix) }, { "gravity", a.gravity },
      { "residual", a.residual }, { "positions", a.positions } };
    sensors[s.point] = e;
  }
  json doc = { { "format", kFormat }, { "version", kVersion }, { "source", calibration.source },
    { "sensors", sensors } };
  // nlohmann writes doubles with 17 significant digits: an exact round trip.
  return doc.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

Calibration fromJson(const std::string& text, const std::string& where)
{
  imu::jsontext::Document parsed;
  try
  {
    parsed = imu::jsontext::parse(text);
  }
  catch (const imu::jsontext::ParseError& e)
  {
    throw CalibrationError(where + ": " + e.what());
  }
  const json& doc = parsed.value;
  Reader rd(where, parsed);
  if (!doc.is_object())
  {
    rd.fail("", std::string("expected an object, got ") + doc.type_name());
  }
  rd.onlyMembers(doc, "", { "format", "version", "source", "sensors" });
  if (rd.string(rd.member(doc, "", "format"), "/format") != kFormat)
  {
    rd.fail("/format", std::string("expected \"") + kFormat + "\"");
  }
  const json& version = rd.member(doc, "", "version");
  if (!version.is_number_integer() || version.get<long long>() != kVersion)
  {
    rd.fail("/version",
      "unsupported version (this build reads version " + std::to_string(kVersion) + ")");
  }
  Calibration cal;
  if (doc.contains("source"))
  {
    cal.source = rd.string(doc["source"], "/source");
  }
  const json& sensors = rd.member(doc, "", "sensors");
  if (!sensors.is_object())
  {
    rd.fail("/sensors",
      std::string("expected an object keyed by tracked point, got ") + sensors.type_name());
  }
  for (auto it = sensors.begin(); it != sensors.end(); ++it)
  {
    const std::string path = "/sensors/" + pointerToken(it.key());
    if (it.key().empty())
    {
      rd.fail(path, "empty tracked-point name");
    }
    for (unsigned char c : it.key())
    {
      if (c < 0x20 || c == 0x7F)
      {
        rd.fail(path, "the tracked-point name holds a control character");
      }
    }
    const json& e = it.value();
    if (!e.is_object())
    {
      rd.fail(path, std::string("expected an object, got ") + e.type_name());
    }
    rd.onlyMembers(e, path, { "MAGN", "GYRO", "ACCEL" });
    SensorCalibration sc;
    sc.point = it.key();
    if (e.contains("MAGN"))
    {
      const std::string p = path + "/MAGN";
      const json& m = e["MAGN"];
      if (!m.is_object())
      {
        rd.fail(p, "expected an object");
      }
      rd.onlyMembers(m, p,
        { "method", "unit", "offset", "matrix", "minimum", "maximum", "fieldMagnitude", "residual",
          "coverage", "samples" });
      if (!parseMethod(rd.string(rd.member(m, p, "method"), p + "/method"), sc.magn.method))
      {
        rd.fail(p + "/method", "unknown method (None, MinMax, Ellipsoid)");
      }
      rd.unit(m, p, "uT");
      sc.magn.offset = rd.vector3(rd.member(m, p, "offset"), p + "/offset");
      sc.magn.matrix = rd.matrix3(rd.member(m, p, "matrix"), p + "/matrix");
      if (m.contains("minimum"))
      {
        sc.magn.minimum = rd.vector3(m["minimum"], p + "/minimum");
      }
      if (m.contains("maximum"))
      {
        sc.magn.maximum = rd.vector3(m["maximum"], p + "/maximum");
      }
      const double inf = std::numeric_limits<double>::infinity();
      sc.magn.fieldMagnitude = rd.number(m, p, "fieldMagnitude", 0.0, 0.0, inf);
      sc.magn.residual = rd.number(m, p, "residual", 0.0, 0.0, inf);
      sc.magn.coverage = rd.number(m, p, "coverage", 0.0, 0.0, 1.0);
      sc.magn.samples = rd.count(m, p, "samples");
    }
    if (e.contains("GYRO"))
    {
      const std::string p = path + "/GYRO";
      const json& g = e["GYRO"];
      if (!g.is_object())
      {
        rd.fail(p, "expected an object");
      }
      rd.onlyMembers(
        g, p, { "method", "unit", "offset", "noiseStd", "windowStart", "windowEnd", "samples" });
      if (!parseMethod(rd.string(rd.member(g, p, "method"), p + "/method"), sc.gyro.method))
      {
        rd.fail(p + "/method", "unknown method (None, AutoStill, TimeWindow)");
      }
      rd.unit(g, p, "rad/s");
      sc.gyro.offset = rd.vector3(rd.member(g, p, "offset"), p + "/offset");
      if (g.contains("noiseStd"))
      {
        sc.gyro.noiseStd = rd.vector3(g["noiseStd"], p + "/noiseStd");
      }
      const double inf = std::numeric_limits<double>::infinity();
      sc.gyro.windowStart = rd.number(g, p, "windowStart", 0.0, -inf, inf);
      sc.gyro.windowEnd = rd.number(g, p, "windowEnd", 0.0, -inf, inf);
      sc.gyro.samples = rd.count(g, p, "samples");
    }
    if (e.contains("ACCEL"))
    {
      const std::string p = path + "/ACCEL";
      const json& a = e["ACCEL"];
      if (!a.is_object())
      {
        rd.fail(p, "expected an object");
      }
      rd.onlyMembers(
        a, p, { "method", "unit", "offset", "matrix", "gravity", "residual", "positions" });
      if (!parseMethod(rd.string(rd.member(a, p, "method"), p + "/method"), sc.accel.method))
      {
        rd.fail(p + "/method", "unknown method (None, MultiPosition)");
      }
      rd.unit(a, p, "m/s^2");
      sc.accel.offset = rd.vector3(rd.member(a, p, "offset"), p + "/offset");
      sc.accel.matrix = rd.matrix3(rd.member(a, p, "matrix"), p + "/matrix");
      const double inf = std::numeric_limits<double>::infinity();
      sc.accel.gravity = rd.number(a, p, "gravity", imu::kStandardGravity, 1e-9, inf);
      sc.accel.residual = rd.number(a, p, "residual", 0.0, 0.0, inf);
      sc.accel.positions =
        static_cast<int>(std::min<std::size_t>(rd.count(a, p, "positions"), 1u << 30));
    }
    cal.sensors.push_back(std::move(sc));
  }
  return cal;
}

void saveJson(const Calibration& calibration, const std::string& fileName)
{
  try
  {
    imu::io::AtomicFile out(fileName);
    out.write(toJson(calibration));
    out.commit();
  }
  catch (const imu::io::FileError& e)
  {
    throw CalibrationError(fileName + ": cannot write the calibration file: " + e.message());
  }
}

Calibration loadJson(const std::string& fileName)
{
  std::string text;
  try
  {
    text = imu::io::readRegularFile(
      fileName, 16u << 20); // a calibration of hundreds of sensors is < 1 MB
  }
  catch (const imu::io::FileError& e)
  {
    throw CalibrationError(fileName + ": cannot read the calibration file: " + e.message());
  }
  return fromJson(text, fileName);
}

} // namespace calib
} // namespace imu
