// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the readers of other systems' sensor files, all hand-written text parsers:
//   part 0 byte 0 chooses: 'X' Xsens MT Manager export (imu/io/XsensMT.h), 'A' APDM CSV
//   (imu/io/APDM.h), 'M' a sensor mapping (imu/io/SensorMapping.h, text or OpenSense XML);
//   the rest of part 0 is the file; for 'X' and 'A' an optional part 1 is a mapping file.
// Checks what the headers promise:
//   - bad bytes throw imu::Error only, its message starting with the file's path (the
//     sensor file's or the mapping's);
//   - a table read has one time per row, strictly increasing, every signal rows x
//     components values, and every ORNT row a unit quaternion (w >= 0) or all NaN;
//   - a mapping read names only the project's tracked points, each once.
// Mutations: rows and cells of the tab / comma tables (TextMutators.h) with the formats'
// column names and numbers at the edges, else libFuzzer's bytes.
#include "FuzzTarget.h"
#include "TextMutators.h"

#include "imu/base/Error.h"
#include "imu/base/TrackedPoints.h"
#include "imu/io/APDM.h"
#include "imu/io/SensorMapping.h"
#include "imu/io/XsensMT.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <set>
#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;

void checkTable(const imu::SignalTable& t)
{
  for (std::size_t i = 1; i < t.rows(); ++i)
  {
    IMU_FUZZ_CHECK(t.time[i] > t.time[i - 1], "times do not increase at row " + std::to_string(i));
  }
  for (const auto& s : t.signals)
  {
    IMU_FUZZ_CHECK(s.values.size() == t.rows() * static_cast<std::size_t>(s.components()),
      s.name() + ": wrong number of values");
    if (s.type == "ORNT")
    {
      for (std::size_t r = 0; r < t.rows(); ++r)
      {
        const double w = s.at(r, 0), x = s.at(r, 1), y = s.at(r, 2), z = s.at(r, 3);
        const bool nan = std::isnan(w) && std::isnan(x) && std::isnan(y) && std::isnan(z);
        const double n = std::sqrt(w * w + x * x + y * y + z * z);
        IMU_FUZZ_CHECK(nan || (std::abs(n - 1.0) < 1e-9 && w >= 0.0),
          s.name() + ": not a unit quaternion at row " + std::to_string(r));
      }
    }
  }
}

void checkMapping(const imu::io::SensorMapping& m)
{
  const auto& known = imu::trackedPointNames(true);
  std::set<std::string> seen;
  for (const auto& [id, point] : m.points)
  {
    IMU_FUZZ_CHECK(
      std::find(known.begin(), known.end(), point) != known.end(), "unknown point " + point);
    IMU_FUZZ_CHECK(seen.insert(point).second, "point given twice: " + point);
    IMU_FUZZ_CHECK(m.lines.count(id) == 1, "no line for " + id);
  }
}

template <class F>
void expectOnlyImuErrors(const std::string& paths, F&& f)
{
  try
  {
    f();
  }
  catch (const imu::Error& e)
  {
    const std::string what = e.what();
    note(what);
    bool named = false;
    for (const std::string p :
      { paths.substr(0, paths.find('|')), paths.substr(paths.find('|') + 1) })
    {
      named = named || (!p.empty() && what.rfind(p, 0) == 0);
    }
    IMU_FUZZ_CHECK(
      named || what.rfind("Xsens trial: ", 0) == 0, "the error does not name the file: " + what);
  }
  catch (const std::exception& e)
  {
    fail(std::string("threw an exception that is not imu::Error: ") + e.what());
  }
}

const TsvMutator& tsv()
{
  static const TsvMutator m({ "PacketCounter", "SampleTimeFine", "Acc_X", "Acc_Y", "Acc_Z", "Gyr_X",
    "Quat_q0", "Quat_q1", "Mat[1][1]", "Mat[3][3]", "Roll", "Pitch", "Yaw", "FreeAcc_E", "NaN", "",
    "65535", "0", "Time", "Format=7", "s", "g", "deg/s", "uT", "Lumbar/Acceleration/X",
    "Upper/Orientation/Scalar", "Orientation", "Accelerometer", "S", "X" });
  return m;
}
} // namespace

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  std::vector<std::string> parts = splitParts(data, size);
  if (parts.empty() || parts[0].empty() || rng.oneIn(4))
  {
    return emit(mutateBytes(std::string(reinterpret_cast<const char*>(data), size), maxSize, rng),
      data, maxSize);
  }
  std::string& file = parts[0];
  const char kind = file[0];
  std::string body = file.substr(1);
  if (kind == 'A')
  {
    std::replace(body.begin(), body.end(), ',', '\t'); // the table mutator works on tabs
    body = tsv().mutate(body, maxSize, rng);
    std::replace(body.begin(), body.end(), '\t', ',');
  }
  else
  {
    body = tsv().mutate(body, maxSize, rng);
  }
  if (rng.oneIn(8))
  {
    static const char kinds[] = { 'X', 'A', 'M' };
    file[0] = kinds[rng.below(3)];
  }
  file = file.substr(0, 1) + body;
  const std::size_t n = emit(joinParts(parts), data, maxSize);
  return n ? n : emit(mutateBytes(joinParts(parts), maxSize, rng), data, maxSize);
}

IMU_FUZZ_TARGET(16 * 1024, imu::fuzz::partsCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::vector<std::string> parts = splitParts(data, size);
  if (parts.empty() || parts[0].empty())
  {
    return 0;
  }
  const char kind = parts[0][0];
  clearScratch();
  const std::string file = writeScratchFile(kind == 'A' ? "trial.csv"
      : kind == 'M'                                     ? "mapping.txt"
                                                        : "MT_fuzz_00B40001.txt",
    parts[0].substr(1));
  const std::string mapping = parts.size() > 1 ? writeScratchFile("map.xml", parts[1]) : "";
  if (kind == 'M')
  {
    expectOnlyImuErrors(file + "|", [&] { checkMapping(imu::io::readSensorMapping(file)); });
  }
  else if (kind == 'X')
  {
    expectOnlyImuErrors(file + "|" + mapping,
      [&]
      {
        imu::xsens::ReadOptions o;
        if (!mapping.empty())
        {
          o.mapping = imu::io::readSensorMapping(mapping);
        }
        const auto t = imu::xsens::readTrial({ file }, o);
        checkTable(t.table);
      });
  }
  else if (kind == 'A')
  {
    expectOnlyImuErrors(file + "|" + mapping,
      [&]
      {
        imu::apdm::ReadOptions o;
        if (!mapping.empty())
        {
          o.mapping = imu::io::readSensorMapping(mapping);
        }
        const auto t = imu::apdm::read(file, o);
        checkTable(t.table);
      });
  }
  return 0;
}
