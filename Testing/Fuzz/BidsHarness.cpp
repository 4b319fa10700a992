// SPDX-License-Identifier: BSD-3-Clause
// Testing/Fuzz/BidsHarness.h: the Motion-BIDS reader's promises, checked.
#include "BidsHarness.h"

#include "FuzzSupport.h"

#include "imu/io/MotionBIDS.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <set>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace imu
{
namespace fuzz
{

namespace
{
std::string joined(const std::vector<std::string>& v)
{
  std::string out;
  for (const auto& x : v)
  {
    out += (out.empty() ? "'" : ", '") + x + "'";
  }
  return out;
}

const char* const DefaultName = "sub-01_task-walk_tracksys-imu_motion.tsv";

/// A usable file name from the fuzzed one (no folders, not too long).
std::string safeName(const std::string& name)
{
  if (name.empty() || name.size() > 120 || name == "." || name == ".." ||
    name.find_first_of(std::string("/\0", 2)) != std::string::npos)
  {
    return DefaultName;
  }
  return name;
}

/// The sibling's name: the motion name up to its last '_' (the suffix), then `suffix`.
std::string siblingName(const std::string& motionName, const std::string& suffix)
{
  const std::size_t us = motionName.rfind('_');
  return (us == std::string::npos ? motionName : motionName.substr(0, us)) + "_" + suffix;
}

/// The entities without sub and ses (the root-level inheritance name).
std::string rootName(const std::string& motionName, const std::string& suffix)
{
  std::string out;
  std::size_t start = 0;
  const std::string stem = motionName.substr(0, std::min(motionName.size(), motionName.rfind('_')));
  while (start <= stem.size())
  {
    std::size_t us = stem.find('_', start);
    if (us == std::string::npos)
    {
      us = stem.size();
    }
    const std::string part = stem.substr(start, us - start);
    if (part.rfind("sub-", 0) != 0 && part.rfind("ses-", 0) != 0 && !part.empty())
    {
      out += part + "_";
    }
    start = us + 1;
  }
  return out + suffix;
}

std::string canonical(const std::string& p)
{
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p : c.string();
}

/// Lines as the reader counts them: split at '\n', the rest after the last one too.
std::vector<std::string> linesOf(const std::string& text)
{
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (true)
  {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos)
    {
      lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  return lines;
}

bool sameDouble(double a, double b)
{
  if (std::isnan(a) || std::isnan(b))
  {
    return std::isnan(a) && std::isnan(b);
  }
  std::uint64_t x, y;
  std::memcpy(&x, &a, sizeof(x));
  std::memcpy(&y, &b, sizeof(y));
  return x == y;
}

void checkError(const bids::Error& e,
  const std::vector<std::pair<std::string, std::string>>& written, const std::string& given)
{
  const std::string file = canonical(e.file());
  const std::string* text = nullptr;
  bool known = file == canonical(given);
  for (const auto& w : written)
  {
    if (canonical(w.first) == file)
    {
      known = true;
      text = &w.second;
    }
  }
  IMU_FUZZ_CHECK(
    known, "the error names a file that is not part of the recording: " + std::string(e.what()));
  IMU_FUZZ_CHECK(!e.message().empty(), "an error without a message");
  if (!text || e.line() == 0)
  {
    IMU_FUZZ_CHECK(
      e.line() != 0 || e.column() == 0, "column without a line: " + std::string(e.what()));
    return;
  }
  const std::vector<std::string> lines = linesOf(*text);
  IMU_FUZZ_CHECK(e.line() <= lines.size() + 1,
    "line " + std::to_string(e.line()) + " beyond the file's " + std::to_string(lines.size()) +
      " lines: " + e.what());
  if (e.column() == 0 || e.line() > lines.size())
  {
    return;
  }
  const std::string& line = lines[e.line() - 1];
  const bool json = file.size() >= 5 && file.compare(file.size() - 5, 5, ".json") == 0;
  const std::size_t limit = json
    ? line.size() + 1
    : 1 + static_cast<std::size_t>(std::count(line.begin(), line.end(), '\t'));
  IMU_FUZZ_CHECK(e.column() <= limit,
    "column " + std::to_string(e.column()) + " beyond the line's " + std::to_string(limit) +
      (json ? " characters + 1: " : " fields: ") + e.what());
}

void checkRecording(const bids::Recording& rec)
{
  IMU_FUZZ_CHECK(rec.rows > 0, "a recording without rows was accepted");
  IMU_FUZZ_CHECK(!rec.channels.empty(), "a recording without channels was accepted");
  for (const auto& ch : rec.channels)
  {
    IMU_FUZZ_CHECK(ch.values.size() == rec.rows,
      "channel " + ch.name + " has " + std::to_string(ch.values.size()) + " values for " +
        std::to_string(rec.rows) + " rows");
    const long long nan = static_cast<long long>(
      std::count_if(ch.values.begin(), ch.values.end(), [](double v) { return std::isnan(v); }));
    IMU_FUZZ_CHECK(ch.missing == nan,
      "channel " + ch.name + " counts " + std::to_string(ch.missing) + " missing cells but holds " +
        std::to_string(nan) + " NaN");
  }
}

void checkTable(const SignalTable& t, std::size_t rows)
{
  IMU_FUZZ_CHECK(t.rows() == rows,
    "the table has " + std::to_string(t.rows()) + " rows, the recording " + std::to_string(rows));
  for (const auto& s : t.signals)
  {
    IMU_FUZZ_CHECK(s.values.size() == t.rows() * s.componentNames.size(),
      "signal " + s.name() + " has " + std::to_string(s.values.size()) + " values for " +
        std::to_string(t.rows()) + " rows x " + std::to_string(s.componentNames.size()) +
        " components");
  }
  for (const auto& m : t.missingPerChannel)
  {
    IMU_FUZZ_CHECK(m.second > 0 && static_cast<std::size_t>(m.second) <= rows,
      "missing count " + std::to_string(m.second) + " of " + m.first + " for " +
        std::to_string(rows) + " rows");
  }
}

/// write -> read is bit-identical.
/// Equal tables, bit for bit (NaN matching NaN).
void checkSameTable(const SignalTable& a, const SignalTable& b)
{
  auto same = [](const std::vector<double>& x, const std::vector<double>& y)
  {
    return x.size() == y.size() &&
      std::equal(x.begin(), x.end(), y.begin(),
        [](double p, double q) { return std::memcmp(&p, &q, sizeof p) == 0; });
  };
  IMU_FUZZ_CHECK(same(a.time, b.time), "the streaming read's time column differs");
  IMU_FUZZ_CHECK(a.signals.size() == b.signals.size(), "the streaming read has other signals");
  for (std::size_t k = 0; k < a.signals.size(); ++k)
  {
    const Signal& s = a.signals[k];
    const Signal& t = b.signals[k];
    IMU_FUZZ_CHECK(s.name() == t.name() && s.unit == t.unit &&
        s.componentNames == t.componentNames && same(s.values, t.values),
      "the streaming read's signal " + s.name() + " differs");
  }
  IMU_FUZZ_CHECK(a.metadata == b.metadata && a.missingPerChannel == b.missingPerChannel &&
      std::memcmp(&a.samplingFrequency, &b.samplingFrequency, sizeof(double)) == 0,
    "the streaming read's metadata differs");
}

void roundTrip(const SignalTable& table)
{
  const std::string out =
    scratchDir() + "/out/sub-01/motion/sub-01_task-walk_tracksys-imu_motion.tsv";
  try
  {
    bids::write(out, table);
  }
  catch (const bids::Error& e)
  {
    note(std::string("write refused: ") + e.what());
    // The writer refuses, before writing a byte, what it could not write so
    // that it reads back the same (non-increasing times, names with control
    // characters, non-UTF-8 metadata...); the reader is more lenient.
    return;
  }
  catch (const std::exception& e)
  {
    fail(std::string("write threw an exception that is not imu::bids::Error: ") + e.what());
  }
  SignalTable back;
  try
  {
    back = bids::read(out);
  }
  catch (const bids::Error& e)
  {
    fail(std::string("the reader refused what the writer wrote from a table it had read: ") +
      e.what());
  }
  note("write -> read: " + std::to_string(back.rows()) + " rows");
  IMU_FUZZ_CHECK(back.rows() == table.rows(),
    "write -> read changed the rows from " + std::to_string(table.rows()) + " to " +
      std::to_string(back.rows()));
  for (std::size_t i = 0; i < table.rows(); ++i)
  {
    IMU_FUZZ_CHECK(sameDouble(back.time[i], table.time[i]),
      "write -> read changed time[" + std::to_string(i) + "] from " +
        bids::formatNumber(table.time[i]) + " to " + bids::formatNumber(back.time[i]));
  }
  IMU_FUZZ_CHECK(back.signals.size() == table.signals.size(),
    "write -> read changed the number of signals from " + std::to_string(table.signals.size()) +
      " to " + std::to_string(back.signals.size()));
  for (const auto& s : table.signals)
  {
    const Signal* b = back.find(s.name());
    IMU_FUZZ_CHECK(b != nullptr, "write -> read lost signal " + s.name());
    IMU_FUZZ_CHECK(b->componentNames == s.componentNames,
      "write -> read changed the components of " + s.name() + " from [" + joined(s.componentNames) +
        "] to [" + joined(b->componentNames) + "]");
    for (std::size_t k = 0; k < s.values.size(); ++k)
    {
      IMU_FUZZ_CHECK(sameDouble(b->values[k], s.values[k]),
        "write -> read changed " + s.name() + " value " + std::to_string(k) + " from " +
          bids::formatNumber(s.values[k]) + " to " + bids::formatNumber(b->values[k]));
    }
  }
}

} // namespace

void runBids(const BidsFiles& files)
{
  clearScratch();
  const std::string name = safeName(files.motionName);
  const std::string root = "in";
  const std::string dir = root + "/sub-01/motion/";
  std::vector<std::pair<std::string, std::string>> written;
  const std::string motionPath = writeScratchFile(dir + name, files.motion);
  written.emplace_back(motionPath, files.motion);
  if (files.hasChannels)
  {
    written.emplace_back(
      writeScratchFile(dir + siblingName(name, "channels.tsv"), files.channels), files.channels);
  }
  if (files.hasSidecar)
  {
    written.emplace_back(
      writeScratchFile(dir + siblingName(name, "motion.json"), files.sidecar), files.sidecar);
  }
  if (files.hasRootSidecar || files.hasRootChannels)
  {
    writeScratchFile(
      root + "/dataset_description.json", "{\"Name\": \"fuzz\", \"BIDSVersion\": \"1.9.0\"}\n");
  }
  if (files.hasRootSidecar)
  {
    written.emplace_back(
      writeScratchFile(root + "/" + rootName(name, "motion.json"), files.rootSidecar),
      files.rootSidecar);
  }
  if (files.hasRootChannels)
  {
    written.emplace_back(
      writeScratchFile(root + "/" + rootName(name, "channels.tsv"), files.rootChannels),
      files.rootChannels);
  }

  // The streaming read (what the VTK reader uses) must agree with the two steps below: an
  // error where they have one (the first fault may differ: it checks the channels before
  // the samples, and the samples row by row), else the same table, bit for bit.
  SignalTable streamed;
  std::string streamError;
  try
  {
    streamed = bids::read(motionPath);
  }
  catch (const bids::Error& e)
  {
    streamError = e.what();
    checkError(e, written, motionPath);
  }
  catch (const std::exception& e)
  {
    fail(std::string("read threw an exception that is not imu::bids::Error: ") + e.what());
  }

  bids::Recording rec;
  try
  {
    rec = bids::readRecording(motionPath);
  }
  catch (const bids::Error& e)
  {
    note(std::string("readRecording: ") + e.what());
    checkError(e, written, motionPath);
    IMU_FUZZ_CHECK(!streamError.empty(),
      std::string("readRecording failed but the streaming read did not: ") + e.what());
    return;
  }
  catch (const std::exception& e)
  {
    fail(std::string("readRecording threw an exception that is not imu::bids::Error: ") + e.what());
  }
  checkRecording(rec);
  SignalTable table;
  try
  {
    table = bids::toSignalTable(rec);
  }
  catch (const bids::Error& e)
  {
    note(std::string("toSignalTable: ") + e.what());
    checkError(e, written, motionPath);
    IMU_FUZZ_CHECK(!streamError.empty(),
      std::string("toSignalTable failed but the streaming read did not: ") + e.what());
    return;
  }
  catch (const std::exception& e)
  {
    fail(std::string("toSignalTable threw an exception that is not imu::bids::Error: ") + e.what());
  }
  checkTable(table, rec.rows);
  IMU_FUZZ_CHECK(streamError.empty(),
    "the streaming read failed on a recording the two steps read: " + streamError);
  checkSameTable(streamed, table);
  note("read " + std::to_string(rec.rows) + " rows of " + std::to_string(rec.channels.size()) +
    " channels, " + std::to_string(table.signals.size()) + " signals");
  roundTrip(table);
}

} // namespace fuzz
} // namespace imu
