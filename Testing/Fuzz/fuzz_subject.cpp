// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the subject file (imu/body/Skeleton.h, loadSubjectFile) and the
// lengths it leads to (resolveLengths). Checks what the header promises:
//   - bad input throws SkeletonError, nothing else, naming the file, a line
//     and a column that exist in it ("<path>:<line>:<column>: ...");
//   - a file read replaces only the members it has, each with a finite
//     length > 0 (the others keep the base's values);
//   - resolveLengths of the result gives finite lengths > 0 or SkeletonError.
// Mutations: JSON trees (JsonMutator.h) with the file's member names.
#include "FuzzTarget.h"
#include "JsonMutator.h"

#include "imu/body/Skeleton.h"

#include <cmath>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;
using imu::body::SegmentLengths;

const JsonMutator& jsonMutator()
{
  static const JsonMutator m(
    { "height", "ankle_height", "pelvis_width", "trunk", "shoulder", "upper_arm", "forearm", "hand",
      "thigh", "shank", "foot", "head", "Height", "weight" },
    { "1.75", "n/a" }, { "{\"height\": 1.8, \"thigh\": 0.45}", "{\"height\": 1e-300}" });
  return m;
}

std::vector<double> fields(const SegmentLengths& L)
{
  return { L.height, L.ankleHeight, L.pelvisWidth, L.trunk, L.shoulder, L.upperArm, L.forearm,
    L.hand, L.thigh, L.shank, L.foot, L.head };
}

/// "<path>:<line>:<column>: " at the start of an error, with a line and column inside the text.
void checkLocation(const std::string& what, const std::string& path, const std::string& text)
{
  IMU_FUZZ_CHECK(what.rfind(path + ":", 0) == 0, "the error does not start with the file: " + what);
  const char* p = what.c_str() + path.size() + 1;
  char* end = nullptr;
  const unsigned long line = std::strtoul(p, &end, 10);
  IMU_FUZZ_CHECK(end != p && *end == ':', "no line number after the file: " + what);
  p = end + 1;
  const unsigned long column = std::strtoul(p, &end, 10);
  IMU_FUZZ_CHECK(end != p && *end == ':', "no column after the line: " + what);
  std::vector<std::size_t> lengths(1, 0);
  for (char c : text)
  {
    if (c == '\n')
    {
      lengths.push_back(0);
    }
    else
    {
      ++lengths.back();
    }
  }
  IMU_FUZZ_CHECK(line >= 1 && line <= lengths.size(),
    "line " + std::to_string(line) + " of " + std::to_string(lengths.size()) + ": " + what);
  IMU_FUZZ_CHECK(column >= 1 && column <= lengths[line - 1] + 1,
    "column " + std::to_string(column) + " on a line of " + std::to_string(lengths[line - 1]) +
      " characters: " + what);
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
  const std::string path = writeScratchFile("subject.json", text);
  SegmentLengths base;
  base.thigh = 0.5; // one member not from the height, to see that it is kept
  SegmentLengths L;
  try
  {
    L = imu::skeleton::loadSubjectFile(path, base);
  }
  catch (const imu::skeleton::SkeletonError& e)
  {
    note(e.what());
    checkLocation(e.what(), path, text);
    return 0;
  }
  catch (const std::exception& e)
  {
    fail(std::string("loadSubjectFile threw an exception that is not SkeletonError: ") + e.what());
  }
  const std::vector<double> got = fields(L), was = fields(base);
  const std::vector<std::string>& keys = imu::skeleton::subjectFileKeys();
  IMU_FUZZ_CHECK(keys.size() == got.size(), "subjectFileKeys() does not list every length");
  for (std::size_t i = 0; i < got.size(); ++i)
  {
    const bool mentioned = text.find("\"" + keys[i] + "\"") != std::string::npos;
    IMU_FUZZ_CHECK(got[i] == was[i] || (mentioned && std::isfinite(got[i]) && got[i] > 0.0),
      "'" + keys[i] + "' became " + std::to_string(got[i]) +
        (mentioned ? "" : " without being in the file"));
  }
  try
  {
    const SegmentLengths R = imu::skeleton::resolveLengths(L);
    for (double v : fields(R))
    {
      IMU_FUZZ_CHECK(
        std::isfinite(v) && v > 0.0, "resolveLengths gave a length " + std::to_string(v));
    }
  }
  catch (const imu::skeleton::SkeletonError&)
  {
  }
  catch (const std::exception& e)
  {
    fail(std::string("resolveLengths threw an exception that is not SkeletonError: ") + e.what());
  }
  return 0;
}
