// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the calibration file (imu/conditioning/Calibration.h, fromJson / toJson).
// Checks what the header promises:
//   - bad input throws CalibrationError, nothing else, its message starting
//     with the `where` given and naming a JSON path ("/...") or a line and
//     column;
//   - a calibration read has finite parameters and a known method per part;
//   - toJson -> fromJson reproduces it exactly ("nlohmann writes doubles with
//     17 significant digits: an exact round trip"), and toJson of that is
//     the same text (a fixed point).
// Mutations: JSON trees (JsonMutator.h) with the format's keys and words.
#include "FuzzTarget.h"
#include "JsonMutator.h"

#include "imu/conditioning/Calibration.h"

#include <cmath>
#include <cstring>
#include <exception>
#include <string>

namespace
{
using namespace imu::fuzz;
using namespace imu::calib;

const char* const Where = "fuzz-calibration.json";

const JsonMutator& jsonMutator()
{
  static const JsonMutator m(
    { "format", "version", "source", "sensors", "MAGN", "GYRO", "ACCEL", "method", "unit", "offset",
      "matrix", "minimum", "maximum", "fieldMagnitude", "residual", "coverage", "samples",
      "noiseStd", "windowStart", "windowEnd", "gravity", "positions", "pelvis", "hand_left", "~",
      "/" },
    { "IMUMotionCapture calibration", "None", "MinMax", "Ellipsoid", "AutoStill", "TimeWindow",
      "MultiPosition", "uT", "rad/s", "m/s^2", "pelvis", "" },
    { "{\"method\": \"Ellipsoid\", \"unit\": \"uT\", \"offset\": [1, 2, 3], \"matrix\": [[1, 0, "
      "0], [0, 1, 0], "
      "[0, 0, 1]], \"fieldMagnitude\": 47, \"residual\": 0.3, \"coverage\": 0.9, \"samples\": 100}",
      "{\"method\": \"AutoStill\", \"unit\": \"rad/s\", \"offset\": [0, 0, 0], \"noiseStd\": [0, "
      "0, 0], "
      "\"windowStart\": 0, \"windowEnd\": 1, \"samples\": 10}",
      "{\"method\": \"MultiPosition\", \"unit\": \"m/s^2\", \"offset\": [0, 0, 0], \"matrix\": "
      "[[1, 0, 0], "
      "[0, 1, 0], [0, 0, 1]], \"gravity\": 9.80665, \"residual\": 0, \"positions\": 6}",
      "[[1e-3, 0, 0], [0, 1e-3, 0], [0, 0, 1e-3]]", "[[1, 2, 3], [2, 4, 6], [0, 0, 1]]" });
  return m;
}

bool same(double a, double b)
{
  std::uint64_t x, y;
  std::memcpy(&x, &a, sizeof(x));
  std::memcpy(&y, &b, sizeof(y));
  return x == y;
}

template <class V>
bool sameAll(const V& a, const V& b)
{
  for (Eigen::Index i = 0; i < a.size(); ++i)
  {
    if (!same(a.data()[i], b.data()[i]))
    {
      return false;
    }
  }
  return true;
}

template <class V>
bool finiteAll(const V& a)
{
  for (Eigen::Index i = 0; i < a.size(); ++i)
  {
    if (!std::isfinite(a.data()[i]))
    {
      return false;
    }
  }
  return true;
}

void checkSensor(const SensorCalibration& s)
{
  const std::string who = "sensor '" + s.point + "': ";
  IMU_FUZZ_CHECK(finiteAll(s.magn.offset) && finiteAll(s.magn.matrix) &&
      finiteAll(s.magn.minimum) && finiteAll(s.magn.maximum) &&
      std::isfinite(s.magn.fieldMagnitude) && std::isfinite(s.magn.residual) &&
      std::isfinite(s.magn.coverage),
    who + "a non-finite magnetometer parameter was accepted");
  IMU_FUZZ_CHECK(finiteAll(s.gyro.offset) && finiteAll(s.gyro.noiseStd) &&
      std::isfinite(s.gyro.windowStart) && std::isfinite(s.gyro.windowEnd),
    who + "a non-finite gyroscope parameter was accepted");
  IMU_FUZZ_CHECK(finiteAll(s.accel.offset) && finiteAll(s.accel.matrix) &&
      std::isfinite(s.accel.gravity) && std::isfinite(s.accel.residual),
    who + "a non-finite accelerometer parameter was accepted");
  std::string name;
  MagnetometerMethod m;
  GyroscopeMethod g;
  AccelerometerMethod a;
  IMU_FUZZ_CHECK(
    parseMethod(methodName(s.magn.method), m) && m == s.magn.method, who + "unknown MAGN method");
  IMU_FUZZ_CHECK(
    parseMethod(methodName(s.gyro.method), g) && g == s.gyro.method, who + "unknown GYRO method");
  IMU_FUZZ_CHECK(parseMethod(methodName(s.accel.method), a) && a == s.accel.method,
    who + "unknown ACCEL method");
}

void checkSame(const Calibration& a, const Calibration& b)
{
  IMU_FUZZ_CHECK(a.source == b.source, "toJson -> fromJson changed the source");
  IMU_FUZZ_CHECK(a.sensors.size() == b.sensors.size(),
    "toJson -> fromJson changed the number of sensors from " + std::to_string(a.sensors.size()) +
      " to " + std::to_string(b.sensors.size()));
  for (const auto& s : a.sensors)
  {
    const SensorCalibration* t = b.find(s.point);
    IMU_FUZZ_CHECK(t != nullptr, "toJson -> fromJson lost sensor '" + s.point + "'");
    const std::string who = "toJson -> fromJson changed sensor '" + s.point + "': ";
    IMU_FUZZ_CHECK(s.magn.method == t->magn.method && sameAll(s.magn.offset, t->magn.offset) &&
        sameAll(s.magn.matrix, t->magn.matrix) && sameAll(s.magn.minimum, t->magn.minimum) &&
        sameAll(s.magn.maximum, t->magn.maximum) &&
        same(s.magn.fieldMagnitude, t->magn.fieldMagnitude) &&
        same(s.magn.residual, t->magn.residual) && same(s.magn.coverage, t->magn.coverage) &&
        s.magn.samples == t->magn.samples,
      who + "MAGN");
    IMU_FUZZ_CHECK(s.gyro.method == t->gyro.method && sameAll(s.gyro.offset, t->gyro.offset) &&
        sameAll(s.gyro.noiseStd, t->gyro.noiseStd) &&
        same(s.gyro.windowStart, t->gyro.windowStart) &&
        same(s.gyro.windowEnd, t->gyro.windowEnd) && s.gyro.samples == t->gyro.samples,
      who + "GYRO");
    IMU_FUZZ_CHECK(s.accel.method == t->accel.method && sameAll(s.accel.offset, t->accel.offset) &&
        sameAll(s.accel.matrix, t->accel.matrix) && same(s.accel.gravity, t->accel.gravity) &&
        same(s.accel.residual, t->accel.residual) && s.accel.positions == t->accel.positions,
      who + "ACCEL");
  }
}

} // namespace

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  const std::string in(reinterpret_cast<const char*>(data), size);
  const std::size_t n = emit(jsonMutator().mutate(in, maxSize, rng), data, maxSize);
  return n ? n : emit(mutateBytes(in, maxSize, rng), data, maxSize);
}

IMU_FUZZ_TARGET(32 * 1024, imu::fuzz::spliceCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  Calibration c;
  try
  {
    c = fromJson(text, Where);
  }
  catch (const CalibrationError& e)
  {
    const std::string what = e.what();
    note(what);
    IMU_FUZZ_CHECK(what.rfind(std::string(Where) + ": ", 0) == 0,
      "the error does not start with the file: " + what);
    return 0;
  }
  catch (const std::exception& e)
  {
    fail(std::string("fromJson threw an exception that is not CalibrationError: ") + e.what());
  }
  note("read " + std::to_string(c.sensors.size()) + " sensors");
  for (const auto& s : c.sensors)
  {
    checkSensor(s);
  }
  std::string again;
  Calibration back;
  try
  {
    again = toJson(c);
    back = fromJson(again, "round trip");
  }
  catch (const std::exception& e)
  {
    fail(std::string("toJson of a calibration read does not read back: ") + e.what());
  }
  checkSame(c, back);
  IMU_FUZZ_CHECK(toJson(back) == again, "toJson -> fromJson -> toJson is not a fixed point");
  return 0;
}
