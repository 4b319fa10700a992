// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the three mapping grammars, on the same text:
//   - imu::skeleton::parseMapping ("segment=point" per entry; ',' ';' or a new
//     line between entries; '#' comments; "segment=" removes a sensor);
//   - imu::live::LiveSession::parseMapping ("deviceId=point", the live station);
//   - imu::live::parseTrignoMapping ("trignoN=point" or "N=point").
// Checks for each: bad input throws the documented type only (SkeletonError
// naming "<source>:<line>:<column>" inside the text; DriverError), and a
// mapping accepted, written back in the grammar, parses to the same mapping
// (and is accepted at all: what the parser accepts, it must accept again).
// Mutations: entry lists (TextMutators.h) with segment, point and device names.
#include "FuzzTarget.h"
#include "TextMutators.h"

#include "imu/live/LiveSession.h"
#include "imu/body/Skeleton.h"
#include "imu/live/trigno/Trigno.h"

#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;
namespace sk = imu::skeleton;

const char* const Source = "fuzz-mapping.txt";

const EntryListMutator& mutator()
{
  static const EntryListMutator m(
    { "pelvis", "thorax", "scapula_left", "scapula_right", "upper_arm_left", "forearm_right",
      "hand_left", "thigh_left", "shank_right", "foot_left", "head", "sternum", "shoulder_left",
      "upper_leg_left", "lower_leg_right", "l_thigh", "trigno1", "trigno16", "trigno17", "trigno0",
      "1", "16", "17", "01", "trigno", "00B40001", "sim0", "" },
    { "pelvis", "lower_back", "sternum", "hip", "upper_back", "foot_left", "p1", "a_b", "x", "" },
    ",;\n");
  return m;
}

/// Where in the text an error points: "<source>:<line>:<column>: ".
void checkLocation(const std::string& what, const std::string& text)
{
  IMU_FUZZ_CHECK(
    what.rfind(std::string(Source) + ":", 0) == 0, "the error does not name the source: " + what);
  const char* p = what.c_str() + std::string(Source).size() + 1;
  char* end = nullptr;
  const unsigned long line = std::strtoul(p, &end, 10);
  IMU_FUZZ_CHECK(end != p && *end == ':', "no line after the source: " + what);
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
  IMU_FUZZ_CHECK(line >= 1 && line <= lengths.size(), "line " + std::to_string(line) + ": " + what);
  IMU_FUZZ_CHECK(column >= 1 && column <= lengths[line - 1],
    "column " + std::to_string(column) + " on a line of " + std::to_string(lengths[line - 1]) +
      " characters: " + what);
}

void skeletonMapping(const std::string& text)
{
  const sk::Mapping base =
    sk::defaultMapping({ "pelvis", "sternum", "hand_left", "foot_right" }, true);
  sk::Mapping m;
  try
  {
    m = sk::parseMapping(text, base, Source);
  }
  catch (const sk::SkeletonError& e)
  {
    checkLocation(e.what(), text);
    return;
  }
  catch (const std::exception& e)
  {
    fail(std::string("skeleton::parseMapping threw an exception that is not SkeletonError: ") +
      e.what());
  }
  // Written back: every segment, by its name, one per line.
  std::string again;
  for (int s = 0; s < imu::body::SegmentCount; ++s)
  {
    const std::string& p = m[static_cast<std::size_t>(s)];
    IMU_FUZZ_CHECK(
      p.find_first_of(" \t=,;\n#") == std::string::npos, "point name '" + p + "' was accepted");
    again += sk::segmentName(static_cast<imu::body::Segment>(s)) + "=" + p + "\n";
  }
  sk::Mapping back;
  try
  {
    back = sk::parseMapping(again, sk::Mapping(), "written back");
  }
  catch (const std::exception& e)
  {
    fail(std::string("skeleton::parseMapping refuses its own result written back: ") + e.what());
  }
  IMU_FUZZ_CHECK(back == m, "skeleton::parseMapping of its result written back differs");
}

void liveMapping(const std::string& text)
{
  std::map<std::string, std::string> m;
  try
  {
    m = imu::live::LiveSession::parseMapping(text);
  }
  catch (const imu::live::DriverError&)
  {
    return;
  }
  catch (const std::exception& e)
  {
    fail(std::string("LiveSession::parseMapping threw an exception that is not DriverError: ") +
      e.what());
  }
  std::string again;
  for (const auto& kv : m)
  {
    IMU_FUZZ_CHECK(!kv.first.empty() && !kv.second.empty(), "an empty id or point was accepted");
    again += kv.first + "=" + kv.second + ";";
  }
  std::map<std::string, std::string> back;
  try
  {
    back = imu::live::LiveSession::parseMapping(again);
  }
  catch (const std::exception& e)
  {
    fail(std::string("LiveSession::parseMapping refuses its own result written back: ") + e.what());
  }
  IMU_FUZZ_CHECK(back == m, "LiveSession::parseMapping of its result written back differs");
}

void trignoMapping(const std::string& text)
{
  std::vector<std::pair<int, std::string>> m;
  try
  {
    m = imu::live::parseTrignoMapping(text);
  }
  catch (const imu::live::DriverError&)
  {
    return;
  }
  catch (const std::exception& e)
  {
    fail(std::string("parseTrignoMapping threw an exception that is not DriverError: ") + e.what());
  }
  std::string again;
  std::vector<bool> seen(imu::live::TrignoSlots + 1, false);
  for (const auto& e : m)
  {
    IMU_FUZZ_CHECK(
      e.first >= 1 && e.first <= imu::live::TrignoSlots, "slot " + std::to_string(e.first));
    IMU_FUZZ_CHECK(
      !seen[static_cast<std::size_t>(e.first)], "slot " + std::to_string(e.first) + " twice");
    seen[static_cast<std::size_t>(e.first)] = true;
    again += "trigno" + std::to_string(e.first) + "=" + e.second + ",";
  }
  std::vector<std::pair<int, std::string>> back;
  try
  {
    back = imu::live::parseTrignoMapping(again);
  }
  catch (const std::exception& e)
  {
    fail(std::string("parseTrignoMapping refuses its own result written back: ") + e.what());
  }
  IMU_FUZZ_CHECK(back == m, "parseTrignoMapping of its result written back differs");
}

} // namespace

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  const std::string in(reinterpret_cast<const char*>(data), size);
  const std::size_t n = emit(mutator().mutate(in, maxSize, rng), data, maxSize);
  return n ? n : emit(mutateBytes(in, maxSize, rng), data, maxSize);
}

IMU_FUZZ_TARGET(4096, imu::fuzz::spliceCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  skeletonMapping(text);
  liveMapping(text);
  trignoMapping(text);
  return 0;
}
