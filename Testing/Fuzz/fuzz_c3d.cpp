// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the C3D reader (imu/io/C3D.h, parse), the project's hand-written binary
// parser. Checks what the header promises:
//   - bad bytes throw imu::c3d::Error, nothing else, its message starting with the name;
//   - a file read has frames x points x 3 point values (finite or NaN), one residual per
//     point and frame, unique labels, (frames x analog samples per frame) x channels analog
//     values, and its marker and analog tables have one row per frame / analog sample with
//     strictly increasing times.
// Mutations: the bytes (libFuzzer's), and more often the header and parameter blocks,
// where a byte set to an edge value (0, 1, 0x7F, 0x80, 0xFF) moves counts, offsets,
// dimensions and the processor type.
#include "FuzzTarget.h"

#include "imu/io/C3D.h"

#include <cmath>
#include <exception>
#include <set>
#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;
namespace c3d = imu::c3d;

void checkFile(const c3d::File& f)
{
  const std::size_t np = f.labels.size();
  IMU_FUZZ_CHECK(f.points.size() == f.frames * np * 3,
    "points: " + std::to_string(f.points.size()) + " values for " + std::to_string(f.frames) +
      " frames x " + std::to_string(np) + " points");
  IMU_FUZZ_CHECK(f.residuals.size() == f.frames * np, "residuals: wrong count");
  for (double v : f.points)
  {
    IMU_FUZZ_CHECK(std::isfinite(v) || std::isnan(v), "an infinite point coordinate");
  }
  std::set<std::string> labels(f.labels.begin(), f.labels.end());
  IMU_FUZZ_CHECK(labels.size() == np, "labels are not unique");
  IMU_FUZZ_CHECK(f.pointRate > 0.0 && std::isfinite(f.pointRate), "a non-positive point rate");
  const std::size_t ch = f.analogLabels.size();
  IMU_FUZZ_CHECK(f.analog.size() == f.frames * f.analogPerFrame * ch, "analog: wrong count");
  const imu::SignalTable m = c3d::markerTable(f);
  IMU_FUZZ_CHECK(m.rows() == f.frames && m.signals.size() == np, "marker table: wrong shape");
  for (std::size_t i = 1; i < m.rows(); ++i)
  {
    IMU_FUZZ_CHECK(
      m.time[i] > m.time[i - 1], "marker times do not increase at row " + std::to_string(i));
  }
  const imu::SignalTable a = c3d::analogTable(f);
  if (ch > 0 && f.analogRate > 0.0)
  {
    IMU_FUZZ_CHECK(a.rows() == f.frames * f.analogPerFrame && a.signals.size() == ch,
      "analog table: wrong shape");
    for (std::size_t i = 1; i < a.rows(); ++i)
    {
      IMU_FUZZ_CHECK(
        a.time[i] > a.time[i - 1], "analog times do not increase at row " + std::to_string(i));
    }
  }
}
} // namespace

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  const std::string in(reinterpret_cast<const char*>(data), size);
  if (size < 16 || rng.oneIn(3))
  {
    return emit(mutateBytes(in, maxSize, rng), data, maxSize);
  }
  std::string out = in;
  const std::size_t span = std::min<std::size_t>(out.size(), 1536); // header and parameters
  const int edits = 1 + static_cast<int>(rng.below(3));
  for (int k = 0; k < edits; ++k)
  {
    static const unsigned char edge[] = { 0, 1, 0x7F, 0x80, 0xFF, 0x50, 84, 85, 86 };
    out[rng.below(span)] = static_cast<char>(edge[rng.below(sizeof(edge))]);
  }
  if (rng.oneIn(6) && out.size() > 600)
  {
    out.resize(512 + rng.below(out.size() - 512)); // a cut
  }
  const std::size_t n = emit(out, data, maxSize);
  return n ? n : emit(mutateBytes(in, maxSize, rng), data, maxSize);
}

IMU_FUZZ_TARGET(32 * 1024, imu::fuzz::spliceCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::vector<unsigned char> bytes(data, data + size);
  c3d::File f;
  try
  {
    f = c3d::parse(bytes, "fuzz.c3d");
  }
  catch (const c3d::Error& e)
  {
    const std::string what = e.what();
    note(what);
    IMU_FUZZ_CHECK(
      what.rfind("fuzz.c3d: ", 0) == 0, "the error does not start with the file: " + what);
    return 0;
  }
  catch (const std::exception& e)
  {
    fail(std::string("parse threw an exception that is not imu::c3d::Error: ") + e.what());
  }
  note("read " + std::to_string(f.frames) + " frames of " + std::to_string(f.labels.size()) +
    " points");
  checkFile(f);
  return 0;
}
