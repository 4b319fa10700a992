// SPDX-License-Identifier: BSD-3-Clause
// Motion-BIDS reader and writer. The TSV parsing is hand-written (no packaged
// library gives exact, locale-free numbers together with line/column errors);
// the json sidecars go through nlohmann_json.
#include "imu/MotionBIDS.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>

namespace fs = std::filesystem;

namespace imu
{
namespace bids
{

namespace
{

std::string fileNameOf(const std::string& path)
{
  const std::string name = fs::path(path).filename().string();
  return name.empty() ? path : name;
}

std::string locationPrefix(const std::string& file, std::size_t line, std::size_t column)
{
  std::string out = fileNameOf(file);
  if (line > 0)
  {
    out += ":" + std::to_string(line);
    if (column > 0)
    {
      out += ":" + std::to_string(column);
    }
  }
  return out + ": ";
}

} // namespace

Error::Error(const std::string& file, std::size_t line, std::size_t column, const std::string& message)
  : std::runtime_error(locationPrefix(file, line, column) + message)
  , File(file)
  , Line(line)
  , Column(column)
  , Message(message)
{
}

std::string formatNumber(double v)
{
  if (std::isnan(v))
  {
    return "n/a";
  }
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string formatNumber(double v, int digits)
{
  if (digits <= 0 || std::isnan(v))
  {
    return formatNumber(v);
  }
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, std::min(digits, 17));
  return std::string(buf, r.ptr);
}

namespace
{

using Parts = std::vector<std::pair<std::string, std::string>>;

/// A printable, bounded rendering of an untrusted cell for error messages.
std::string cellText(std::string_view cell)
{
  std::string out = "'";
  const std::size_t n = std::min<std::size_t>(cell.size(), 40);
  for (std::size_t i = 0; i < n; ++i)
  {
    const unsigned char c = static_cast<unsigned char>(cell[i]);
    if (c >= 0x20 && c < 0x7F)
    {
      out.push_back(static_cast<char>(c));
    }
    else
    {
      static const char* hex = "0123456789ABCDEF";
      out += "\\x";
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  if (cell.size() > n)
  {
    out += "...";
  }
  return out + "'";
}

std::string_view trimView(std::string_view s)
{
  while (!s.empty() && (s.front() == ' ' || s.front() == '\r'))
  {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r'))
  {
    s.remove_suffix(1);
  }
  return s;
}

bool isNA(std::string_view cell)
{
  return cell == "n/a";
}

/// Exact, locale-independent number parsing of a whole cell (a leading '+' is allowed).
bool parseNumber(std::string_view cell, double& v)
{
  const char* b = cell.data();
  const char* e = b + cell.size();
  if (b != e && *b == '+')
  {
    ++b;
    if (b != e && (*b == '-' || *b == '+'))
    {
      return false;
    }
  }
  if (b == e)
  {
    return false;
  }
  auto r = std::from_chars(b, e, v, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == e;
}

std::string readWholeFile(const std::string& path)
{
  std::error_code ec;
  if (fs::is_directory(path, ec))
  {
    throw Error(path, 0, 0, "is a directory, not a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw Error(path, 0, 0, "cannot open file '" + path + "'");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad())
  {
    throw Error(path, 0, 0, "read error");
  }
  return ss.str();
}

/// The lines of a text, without their '\n' (a trailing '\r' is kept; cells are
/// trimmed). Trailing empty lines are dropped.
std::vector<std::string_view> splitLines(const std::string& text)
{
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start <= text.size())
  {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos)
    {
      if (start < text.size())
      {
        lines.emplace_back(text.data() + start, text.size() - start);
      }
      break;
    }
    lines.emplace_back(text.data() + start, nl - start);
    start = nl + 1;
  }
  while (!lines.empty() && trimView(lines.back()).empty())
  {
    lines.pop_back();
  }
  return lines;
}

std::vector<std::string_view> splitTabs(std::string_view line)
{
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true)
  {
    std::size_t tab = line.find('\t', start);
    if (tab == std::string_view::npos)
    {
      cells.push_back(trimView(line.substr(start)));
      break;
    }
    cells.push_back(trimView(line.substr(start, tab - start)));
    start = tab + 1;
  }
  return cells;
}

/// 1-based line and column of a byte offset.
std::pair<std::size_t, std::size_t> lineColumnOf(const std::string& text, std::size_t offset)
{
  offset = std::min(offset, text.size());
  std::size_t line = 1;
  std::size_t lineStart = 0;
  for (std::size_t i = 0; i < offset; ++i)
  {
    if (text[i] == '\n')
    {
      ++line;
      lineStart = i + 1;
    }
  }
  return { line, offset - lineStart + 1 };
}

/// Splits a BIDS file name into its entity parts, suffix and extension.
Parts splitName(const std::string& path, std::string& suffix, std::string& extension)
{
  const std::string name = fileNameOf(path);
  const std::size_t dot = name.find('.');
  const std::string stem = dot == std::string::npos ? name : name.substr(0, dot);
  extension = dot == std::string::npos ? std::string() : name.substr(dot);
  const std::size_t us = stem.rfind('_');
  if (us == std::string::npos || us == 0 || us + 1 >= stem.size())
  {
    throw Error(path, 0, 0, "not a BIDS file name (expected <key>-<label>_..._<suffix>.<ext>)");
  }
  suffix = stem.substr(us + 1);
  Parts parts;
  std::size_t start = 0;
  while (start < us)
  {
    std::size_t end = stem.find('_', start);
    if (end == std::string::npos || end > us)
    {
      end = us;
    }
    const std::string part = stem.substr(start, end - start);
    const std::size_t dash = part.find('-');
    if (dash == std::string::npos || dash == 0 || dash + 1 >= part.size())
    {
      throw Error(path, 0, 0, "not a BIDS file name: entity '" + part + "' is not <key>-<label>");
    }
    const std::string key = part.substr(0, dash);
    const std::string label = part.substr(dash + 1);
    for (char c : key + label)
    {
      if (!std::isalnum(static_cast<unsigned char>(c)))
      {
        throw Error(path, 0, 0, "not a BIDS file name: entity '" + part + "' is not alphanumeric");
      }
    }
    parts.emplace_back(key, label);
    start = end + 1;
  }
  return parts;
}

std::string joinParts(const Parts& parts, const std::set<std::string>& without)
{
  std::string out;
  for (const auto& p : parts)
  {
    if (without.count(p.first))
    {
      continue;
    }
    if (!out.empty())
    {
      out += "_";
    }
    out += p.first + "-" + p.second;
  }
  return out;
}

bool isFile(const fs::path& p)
{
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

/// The folders searched by the inheritance principle, nearest first: the data
/// file's own folder and, when a dataset root (a folder with
/// dataset_description.json) lies above it, every folder up to that root.
std::vector<fs::path> inheritanceFolders(const fs::path& dataDir)
{
  std::vector<fs::path> chain;
  fs::path d = dataDir.empty() ? fs::path(".") : dataDir;
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(d, ec);
  if (ec)
  {
    abs = d;
  }
  std::vector<fs::path> up;
  fs::path cur = abs;
  for (int level = 0; level < 8; ++level)
  {
    up.push_back(cur);
    if (isFile(cur / "dataset_description.json"))
    {
      return up;
    }
    if (!cur.has_parent_path() || cur.parent_path() == cur)
    {
      break;
    }
    cur = cur.parent_path();
  }
  chain.push_back(abs);
  return chain;
}

/// Existing files of a given suffix/extension that apply to the data file, nearest first.
std::vector<std::string> inheritedFiles(const fs::path& dataDir, const Parts& parts,
  const std::string& suffix, const std::string& extension)
{
  std::vector<std::string> found;
  std::set<std::string> seen;
  const std::vector<std::set<std::string>> drops = { {}, { "ses" }, { "sub", "ses" } };
  for (const auto& dir : inheritanceFolders(dataDir))
  {
    for (const auto& drop : drops)
    {
      const std::string prefix = joinParts(parts, drop);
      const fs::path candidate = dir / ((prefix.empty() ? "" : prefix + "_") + suffix + extension);
      const std::string c = candidate.string();
      if (!seen.insert(c).second)
      {
        continue;
      }
      if (isFile(candidate))
      {
        found.push_back(c);
      }
    }
  }
  return found;
}

std::string siblingPath(const fs::path& dataDir, const Parts& parts, const std::string& suffix,
  const std::string& extension)
{
  return (dataDir / (joinParts(parts, {}) + "_" + suffix + extension)).string();
}

/// Text position of a top-level key in a json text (for error messages).
std::pair<std::size_t, std::size_t> locateKey(const std::string& text, const std::string& key)
{
  const std::size_t pos = text.find("\"" + key + "\"");
  if (pos == std::string::npos)
  {
    return { 0, 0 };
  }
  return lineColumnOf(text, pos);
}

/// Parses one sidecar; returns its top-level scalar fields as strings and the
/// sampling frequency when the file has the key (NaN for "n/a").
void readSidecar(const std::string& path, std::map<std::string, std::string>& fields,
  bool& hasFs, double& fsValue)
{
  const std::string text = readWholeFile(path);
  if (trimView(text).empty())
  {
    throw Error(path, 1, 0, "empty file");
  }
  nlohmann::json j;
  try
  {
    j = nlohmann::json::parse(text);
  }
  catch (const nlohmann::json::parse_error& e)
  {
    auto lc = lineColumnOf(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string what = e.what();
    const std::size_t p = what.find("; last read");
    throw Error(path, lc.first, lc.second,
      "invalid JSON" + (p == std::string::npos ? std::string() : what.substr(p)));
  }
  if (!j.is_object())
  {
    throw Error(path, 1, 1, "the sidecar must be a JSON object");
  }
  hasFs = false;
  for (auto it = j.begin(); it != j.end(); ++it)
  {
    const auto& v = it.value();
    if (it.key() == "SamplingFrequency")
    {
      hasFs = true;
      if (v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() > 0)
      {
        fsValue = v.get<double>();
      }
      else if (v.is_string() && v.get<std::string>() == "n/a")
      {
        fsValue = std::numeric_limits<double>::quiet_NaN();
      }
      else
      {
        auto lc = locateKey(text, it.key());
        throw Error(path, lc.first, lc.second,
          "SamplingFrequency must be a positive number (Hz) or \"n/a\", found " +
            cellText(v.dump()));
      }
    }
    if (v.is_string())
    {
      fields[it.key()] = v.get<std::string>();
    }
    else if (v.is_number_integer())
    {
      fields[it.key()] = v.is_number_unsigned() ? std::to_string(v.get<unsigned long long>())
                                                : std::to_string(v.get<long long>());
    }
    else if (v.is_number_float())
    {
      fields[it.key()] = formatNumber(v.get<double>());
    }
    else if (v.is_boolean())
    {
      fields[it.key()] = v.get<bool>() ? "true" : "false";
    }
  }
}

const char* const kRequiredColumns[] = { "name", "component", "type", "tracked_point", "units" };

void readChannels(Recording& rec)
{
  const std::string& path = rec.channelsPath;
  const std::string text = readWholeFile(path);
  const auto lines = splitLines(text);
  if (lines.empty())
  {
    throw Error(path, 1, 0, "empty file (expected a header row: name, component, type, tracked_point, units)");
  }
  const auto header = splitTabs(lines[0]);
  rec.channelsColumns.clear();
  for (std::size_t c = 0; c < header.size(); ++c)
  {
    const std::string h(header[c]);
    if (h.empty())
    {
      throw Error(path, 1, c + 1, "empty column name in the header row");
    }
    if (!rec.channelsColumns.emplace(h, c + 1).second)
    {
      throw Error(path, 1, c + 1, "duplicate column " + cellText(h) + " in the header row");
    }
  }
  for (const char* req : kRequiredColumns)
  {
    if (!rec.channelsColumns.count(req))
    {
      throw Error(path, 1, 0, std::string("missing required column '") + req + "'");
    }
  }
  auto col = [&](const char* n) { return rec.channelsColumns.at(n) - 1; };
  const std::size_t cName = col("name"), cComp = col("component"), cType = col("type"),
                    cPoint = col("tracked_point"), cUnits = col("units");
  const auto fsIt = rec.channelsColumns.find("sampling_frequency");
  const std::size_t cFs = fsIt == rec.channelsColumns.end() ? std::string::npos : fsIt->second - 1;

  std::map<std::string, std::size_t> nameLine;
  std::map<std::tuple<std::string, std::string, std::string>, std::size_t> keyLine;
  rec.channels.clear();
  for (std::size_t l = 1; l < lines.size(); ++l)
  {
    const std::size_t lineNo = l + 1;
    const auto cells = splitTabs(lines[l]);
    if (cells.size() != header.size())
    {
      throw Error(path, lineNo, 0,
        "row has " + std::to_string(cells.size()) + " columns, the header row has " +
          std::to_string(header.size()));
    }
    Channel ch;
    ch.line = lineNo;
    ch.name = std::string(cells[cName]);
    ch.component = std::string(cells[cComp]);
    ch.type = std::string(cells[cType]);
    ch.trackedPoint = std::string(cells[cPoint]);
    ch.units = std::string(cells[cUnits]);
    if (ch.name.empty() || isNA(ch.name))
    {
      throw Error(path, lineNo, cName + 1, "channel without a name");
    }
    if (ch.type.empty() || isNA(ch.type))
    {
      throw Error(path, lineNo, cType + 1, "channel " + cellText(ch.name) + " has no type");
    }
    if (ch.component.empty())
    {
      throw Error(path, lineNo, cComp + 1, "channel " + cellText(ch.name) + " has an empty component (use n/a)");
    }
    auto dupName = nameLine.emplace(ch.name, lineNo);
    if (!dupName.second)
    {
      throw Error(path, lineNo, cName + 1,
        "duplicate channel name " + cellText(ch.name) + " (also on line " +
          std::to_string(dupName.first->second) + ")");
    }
    if (!isNA(ch.component))
    {
      auto dup = keyLine.emplace(std::make_tuple(ch.trackedPoint, ch.type, ch.component), lineNo);
      if (!dup.second)
      {
        throw Error(path, lineNo, cComp + 1,
          "duplicate (tracked_point, type, component) = (" + ch.trackedPoint + ", " + ch.type + ", " +
            ch.component + ") for channel " + cellText(ch.name) + " (also on line " +
            std::to_string(dup.first->second) + ")");
      }
    }
    if (cFs != std::string::npos && !isNA(cells[cFs]))
    {
      double v = 0;
      if (!parseNumber(cells[cFs], v) || !std::isfinite(v) || v <= 0)
      {
        throw Error(path, lineNo, cFs + 1,
          "sampling_frequency " + cellText(cells[cFs]) + " is not a positive number or n/a");
      }
      ch.samplingFrequency = v;
    }
    for (std::size_t c = 0; c < header.size(); ++c)
    {
      if (c != cName && c != cComp && c != cType && c != cPoint && c != cUnits && c != cFs)
      {
        ch.extra[std::string(header[c])] = std::string(cells[c]);
      }
    }
    if (!findConversion(ch.type, ch.component, ch.units))
    {
      throw Error(path, lineNo, cUnits + 1,
        "unknown unit " + cellText(ch.units) + " for type " + ch.type + " (channel " + ch.name + ")");
    }
    rec.channels.push_back(std::move(ch));
  }
  if (rec.channels.empty())
  {
    throw Error(path, 2, 0, "no channels (only a header row)");
  }
}

void checkSamplingFrequency(Recording& rec, bool sidecarHasFs, const std::string& sidecarPath)
{
  const std::size_t cFs = rec.channelsColumns.count("sampling_frequency")
    ? rec.channelsColumns.at("sampling_frequency")
    : 0;
  const Channel* first = nullptr;
  for (const auto& ch : rec.channels)
  {
    if (std::isnan(ch.samplingFrequency))
    {
      continue;
    }
    if (sidecarHasFs && !std::isnan(rec.samplingFrequency))
    {
      const double ref = rec.samplingFrequency;
      if (std::abs(ch.samplingFrequency - ref) > 1e-9 * ref)
      {
        throw Error(rec.channelsPath, ch.line, cFs,
          "sampling_frequency " + formatNumber(ch.samplingFrequency) + " of channel " + ch.name +
            " differs from SamplingFrequency " + formatNumber(ref) + " in " + fileNameOf(sidecarPath));
      }
    }
    else if (first && ch.samplingFrequency != first->samplingFrequency)
    {
      throw Error(rec.channelsPath, ch.line, cFs,
        "sampling_frequency " + formatNumber(ch.samplingFrequency) + " of channel " + ch.name +
          " differs from " + formatNumber(first->samplingFrequency) + " of channel " + first->name +
          " (line " + std::to_string(first->line) + ")");
    }
    if (!first)
    {
      first = &ch;
    }
  }
  if (!sidecarHasFs && first)
  {
    rec.samplingFrequency = first->samplingFrequency;
  }
}

void readSamples(Recording& rec, const ProgressCallback& progress)
{
  const std::string& path = rec.motionPath;
  const std::string text = readWholeFile(path);
  const auto lines = splitLines(text);
  if (lines.empty())
  {
    throw Error(path, 1, 0, "empty file");
  }
  const std::size_t n = rec.channels.size();
  std::size_t firstData = 0;
  rec.hadHeaderRow = false;
  {
    // Accept a first row that repeats the channel names (older exports).
    const auto cells = splitTabs(lines[0]);
    double dummy = 0;
    if (!cells.empty() && !isNA(cells[0]) && !parseNumber(cells[0], dummy) &&
      cells[0] == rec.channels[0].name)
    {
      if (cells.size() != n)
      {
        throw Error(path, 1, 0,
          "header row has " + std::to_string(cells.size()) + " columns, " +
            fileNameOf(rec.channelsPath) + " lists " + std::to_string(n) + " channels");
      }
      for (std::size_t c = 0; c < n; ++c)
      {
        if (cells[c] != rec.channels[c].name)
        {
          throw Error(path, 1, c + 1,
            "header row names " + cellText(cells[c]) + " where " + fileNameOf(rec.channelsPath) +
              " lists channel " + cellText(rec.channels[c].name));
        }
      }
      rec.hadHeaderRow = true;
      firstData = 1;
    }
  }
  const std::size_t rows = lines.size() - firstData;
  if (rows == 0)
  {
    throw Error(path, 2, 0, "no samples (only a header row)");
  }
  for (auto& ch : rec.channels)
  {
    ch.values.assign(rows, 0.0);
    ch.missing = 0;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t l = firstData; l < lines.size(); ++l)
  {
    const std::size_t lineNo = l + 1;
    const std::size_t row = l - firstData;
    const std::string_view line = lines[l];
    const std::size_t columns = 1 + static_cast<std::size_t>(std::count(line.begin(), line.end(), '\t'));
    if (columns != n)
    {
      throw Error(path, lineNo, 0,
        "row has " + std::to_string(columns) + " columns, " + fileNameOf(rec.channelsPath) + " lists " +
          std::to_string(n) + " channels");
    }
    std::size_t start = 0;
    for (std::size_t c = 0; c < n; ++c)
    {
      std::size_t tab = line.find('\t', start);
      if (tab == std::string_view::npos)
      {
        tab = line.size();
      }
      const std::string_view cell = trimView(line.substr(start, tab - start));
      start = tab + 1;
      Channel& ch = rec.channels[c];
      double v = 0;
      if (isNA(cell))
      {
        ch.values[row] = nan;
        ++ch.missing;
      }
      else if (parseNumber(cell, v))
      {
        ch.values[row] = v;
        if (std::isnan(v))
        {
          ++ch.missing;
        }
      }
      else
      {
        throw Error(path, lineNo, c + 1,
          (cell.empty() ? std::string("empty cell") : "non-numeric value " + cellText(cell)) +
            " (channel " + ch.name + ")");
      }
    }
    if (progress && (row % 4096) == 0)
    {
      progress(static_cast<double>(line.data() - text.data()) / static_cast<double>(text.size()));
    }
  }
  rec.rows = rows;
}

} // namespace

std::map<std::string, std::string> parseEntities(
  const std::string& path, std::string* suffix, std::string* extension)
{
  std::string s, e;
  const Parts parts = splitName(path, s, e);
  if (suffix)
  {
    *suffix = s;
  }
  if (extension)
  {
    *extension = e;
  }
  return std::map<std::string, std::string>(parts.begin(), parts.end());
}

Recording readRecording(const std::string& path, const ProgressCallback& progress)
{
  if (progress)
  {
    progress(0.0);
  }
  std::string suffix, extension;
  const Parts parts = splitName(path, suffix, extension);
  if (extension != ".tsv" || (suffix != "motion" && suffix != "channels"))
  {
    throw Error(path, 0, 0, "expected a Motion-BIDS *_motion.tsv or *_channels.tsv file");
  }
  bool hasTracksys = false;
  for (const auto& p : parts)
  {
    hasTracksys = hasTracksys || p.first == "tracksys";
  }
  if (!hasTracksys)
  {
    throw Error(path, 0, 0, "the file name has no tracksys-<label> entity");
  }
  const fs::path dir = fs::path(path).parent_path();

  Recording rec;
  rec.entities = std::map<std::string, std::string>(parts.begin(), parts.end());
  rec.motionPath = suffix == "motion" ? path : siblingPath(dir, parts, "motion", ".tsv");
  if (!isFile(rec.motionPath))
  {
    throw Error(path, 0, 0, "missing motion data file: expected '" + rec.motionPath + "'");
  }
  const auto channelFiles = inheritedFiles(dir, parts, "channels", ".tsv");
  if (channelFiles.empty())
  {
    throw Error(path, 0, 0,
      "missing channels file: expected '" + siblingPath(dir, parts, "channels", ".tsv") + "'");
  }
  rec.channelsPath = channelFiles.front();
  rec.sidecarPaths = inheritedFiles(dir, parts, "motion", ".json");
  if (rec.sidecarPaths.empty())
  {
    throw Error(path, 0, 0,
      "missing sidecar file: expected '" + siblingPath(dir, parts, "motion", ".json") + "'");
  }
  // Merge farthest first so that nearer files override.
  bool sidecarHasFs = false;
  std::string fsSource;
  for (auto it = rec.sidecarPaths.rbegin(); it != rec.sidecarPaths.rend(); ++it)
  {
    bool hasFs = false;
    double fsValue = std::numeric_limits<double>::quiet_NaN();
    readSidecar(*it, rec.sidecar, hasFs, fsValue);
    if (hasFs)
    {
      sidecarHasFs = true;
      rec.samplingFrequency = fsValue;
      fsSource = *it;
    }
  }
  readChannels(rec);
  checkSamplingFrequency(rec, sidecarHasFs, fsSource);
  readSamples(rec, progress);
  if (progress)
  {
    progress(1.0);
  }
  return rec;
}

namespace
{

bool isXYZ(const std::string& c)
{
  return c == "x" || c == "y" || c == "z";
}

int quatIndex(const std::string& c)
{
  if (c == "quat_w")
  {
    return 0;
  }
  if (c == "quat_x")
  {
    return 1;
  }
  if (c == "quat_y")
  {
    return 2;
  }
  if (c == "quat_z")
  {
    return 3;
  }
  return -1;
}

std::string pointOf(const Channel& ch)
{
  return isNA(ch.trackedPoint) ? std::string() : ch.trackedPoint;
}

} // namespace

SignalTable toSignalTable(const Recording& rec)
{
  SignalTable table;
  const std::size_t rows = rec.rows;
  const std::size_t header = rec.hadHeaderRow ? 1 : 0;
  const std::size_t cUnits = rec.channelsColumns.count("units") ? rec.channelsColumns.at("units") : 0;
  const std::size_t cComp =
    rec.channelsColumns.count("component") ? rec.channelsColumns.at("component") : 0;

  auto conversionOf = [&](const Channel& ch) {
    auto conv = findConversion(ch.type, ch.component, ch.units);
    if (!conv)
    {
      throw Error(rec.channelsPath, ch.line, cUnits,
        "unknown unit " + cellText(ch.units) + " for type " + ch.type + " (channel " + ch.name + ")");
    }
    return *conv;
  };

  // Time: the first LATENCY channel, else row / SamplingFrequency.
  std::size_t timeChannel = rec.channels.size();
  for (std::size_t c = 0; c < rec.channels.size(); ++c)
  {
    if (rec.channels[c].type == "LATENCY")
    {
      timeChannel = c;
      break;
    }
  }
  table.time.resize(rows);
  if (timeChannel < rec.channels.size())
  {
    const Channel& ch = rec.channels[timeChannel];
    const UnitConversion conv = conversionOf(ch);
    for (std::size_t i = 0; i < rows; ++i)
    {
      const double v = ch.values[i];
      if (std::isnan(v))
      {
        throw Error(rec.motionPath, i + 1 + header, timeChannel + 1,
          "missing value in the LATENCY channel " + ch.name + " used as time");
      }
      table.time[i] = conv.factor == 1.0 ? v : v * conv.factor;
    }
  }
  else
  {
    const double f = rec.samplingFrequency;
    if (!(std::isfinite(f) && f > 0))
    {
      throw Error(rec.motionPath, 0, 0,
        "no LATENCY channel and no numeric SamplingFrequency: the sample times are unknown");
    }
    for (std::size_t i = 0; i < rows; ++i)
    {
      table.time[i] = static_cast<double>(i) / f;
    }
  }
  table.samplingFrequency = rec.samplingFrequency;

  // Group the other channels by (tracked point, type), in order of appearance.
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, std::vector<std::size_t>> groups;
  for (std::size_t c = 0; c < rec.channels.size(); ++c)
  {
    if (c == timeChannel)
    {
      continue;
    }
    const auto key = std::make_pair(pointOf(rec.channels[c]), rec.channels[c].type);
    auto& g = groups[key];
    if (g.empty())
    {
      order.push_back(key);
    }
    g.push_back(c);
  }

  for (const auto& key : order)
  {
    const auto& members = groups[key];
    const std::string prefix = key.first.empty() ? key.second : key.first + "_" + key.second;
    // Contract order: quaternion w, x, y, z; or x, y, z; then any other component.
    std::vector<std::pair<int, std::size_t>> ranked; // (rank, channel)
    bool anyQuat = false, anyXYZ = false;
    for (std::size_t m = 0; m < members.size(); ++m)
    {
      const Channel& ch = rec.channels[members[m]];
      const int q = quatIndex(ch.component);
      int rank = 100 + static_cast<int>(m);
      if (q >= 0)
      {
        anyQuat = true;
        rank = q;
      }
      else if (isXYZ(ch.component))
      {
        anyXYZ = true;
        rank = ch.component[0] - 'x';
      }
      if (anyQuat && anyXYZ)
      {
        throw Error(rec.channelsPath, ch.line, cComp,
          "signal " + prefix + " mixes quaternion and x/y/z components (channel " + ch.name + ")");
      }
      ranked.emplace_back(rank, members[m]);
    }
    std::stable_sort(ranked.begin(), ranked.end());

    Signal s;
    s.point = key.first;
    s.type = key.second;
    std::vector<UnitConversion> convs;
    std::vector<const Channel*> chans;
    for (const auto& r : ranked)
    {
      const Channel& ch = rec.channels[r.second];
      const UnitConversion conv = conversionOf(ch);
      if (!convs.empty() && conv.unit != convs.front().unit)
      {
        throw Error(rec.channelsPath, ch.line, cUnits,
          "channel " + ch.name + " has unit " + cellText(conv.unit) + " but other channels of signal " +
            prefix + " have " + cellText(convs.front().unit));
      }
      std::string name;
      if (quatIndex(ch.component) >= 0)
      {
        name = ch.component.substr(5);
      }
      else if (!isNA(ch.component))
      {
        name = ch.component;
      }
      else if (ch.name.size() > prefix.size() + 1 && ch.name.compare(0, prefix.size() + 1, prefix + "_") == 0)
      {
        name = ch.name.substr(prefix.size() + 1);
      }
      else if (members.size() > 1)
      {
        name = ch.name;
      }
      s.componentNames.push_back(name);
      convs.push_back(conv);
      chans.push_back(&ch);
    }
    s.unit = convs.front().unit;
    const std::size_t nc = chans.size();
    s.values.resize(rows * nc);
    for (std::size_t c = 0; c < nc; ++c)
    {
      const double f = convs[c].factor;
      const auto& v = chans[c]->values;
      for (std::size_t i = 0; i < rows; ++i)
      {
        s.values[i * nc + c] = f == 1.0 ? v[i] : v[i] * f;
      }
    }
    table.signals.push_back(std::move(s));
  }

  for (const auto& ch : rec.channels)
  {
    if (ch.missing > 0)
    {
      table.missingPerChannel[ch.name] = ch.missing;
    }
  }
  table.metadata = rec.sidecar;
  table.metadata.erase("SamplingFrequency");
  table.metadata["SourceFile"] = rec.motionPath;
  return table;
}

SignalTable read(const std::string& path, const ProgressCallback& progress)
{
  return toSignalTable(readRecording(path, progress));
}

// ---------------------------------------------------------------------------
// Writing

namespace
{

bool isNumericSidecarField(const std::string& key)
{
  static const std::set<std::string> numeric = { "RecordingDuration", "TrackedPointsCount",
    "SamplingFrequencyEffective", "EpochLength" };
  const std::string tail = "ChannelCount";
  return numeric.count(key) ||
    (key.size() > tail.size() && key.compare(key.size() - tail.size(), tail.size(), tail) == 0);
}

struct OutChannel
{
  std::string name, component, type, point, units;
  const Signal* signal = nullptr; // nullptr: the time column
  int index = 0;
};

std::ofstream openForWriting(const std::string& path)
{
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out)
  {
    throw Error(path, 0, 0, "cannot open '" + path + "' for writing");
  }
  return out;
}

void finish(std::ofstream& out, const std::string& path)
{
  out.flush();
  if (!out)
  {
    throw Error(path, 0, 0, "write error");
  }
}

} // namespace

void write(const std::string& motionTsvPath, const SignalTable& table, const WriteOptions& options)
{
  std::string suffix, extension;
  const Parts parts = splitName(motionTsvPath, suffix, extension);
  if (suffix != "motion" || extension != ".tsv")
  {
    throw Error(motionTsvPath, 0, 0, "a Motion-BIDS data file name must end in _motion.tsv");
  }
  std::string task, tracksys;
  for (const auto& p : parts)
  {
    if (p.first == "task")
    {
      task = p.second;
    }
    else if (p.first == "tracksys")
    {
      tracksys = p.second;
    }
  }
  if (tracksys.empty())
  {
    throw Error(motionTsvPath, 0, 0, "the file name needs a tracksys-<label> entity");
  }
  if (task.empty())
  {
    throw Error(motionTsvPath, 0, 0, "the file name needs a task-<label> entity");
  }
  const std::size_t rows = table.rows();
  if (rows == 0)
  {
    throw Error(motionTsvPath, 0, 0, "the table has no rows");
  }
  const fs::path dir = fs::path(motionTsvPath).parent_path();
  const std::string channelsPath = siblingPath(dir, parts, "channels", ".tsv");
  const std::string jsonPath = siblingPath(dir, parts, "motion", ".json");

  // The channel list: the time column as LATENCY, then every signal component.
  std::vector<OutChannel> channels;
  {
    OutChannel t;
    t.name = "latency";
    t.component = "n/a";
    t.type = "LATENCY";
    t.point = "n/a";
    t.units = "s";
    channels.push_back(t);
  }
  std::set<std::string> names = { "latency" };
  std::map<std::string, int> perType;
  std::set<std::string> points;
  for (const auto& s : table.signals)
  {
    const int nc = s.components();
    if (nc <= 0 || s.values.size() != rows * static_cast<std::size_t>(nc))
    {
      throw Error(motionTsvPath, 0, 0,
        "signal " + s.name() + " has " + std::to_string(s.values.size()) + " values, expected " +
          std::to_string(rows) + " rows x " + std::to_string(nc) + " components");
    }
    if (s.type.empty())
    {
      throw Error(motionTsvPath, 0, 0, "a signal without a type cannot be written");
    }
    const std::string prefix = s.point.empty() ? s.type : s.point + "_" + s.type;
    for (int c = 0; c < nc; ++c)
    {
      const std::string& cn = s.componentNames[c];
      OutChannel o;
      o.signal = &s;
      o.index = c;
      o.type = s.type;
      o.point = s.point.empty() ? "n/a" : s.point;
      o.units = s.unit.empty() ? "n/a" : s.unit;
      if (s.type == "ORNT" && nc == 4 && (cn == "w" || isXYZ(cn)))
      {
        o.component = "quat_" + cn;
      }
      else if (isXYZ(cn))
      {
        o.component = cn;
      }
      else
      {
        o.component = "n/a";
      }
      if (o.component != "n/a")
      {
        o.name = prefix + "_" + o.component;
      }
      else
      {
        o.name = cn.empty() ? prefix : prefix + "_" + cn;
      }
      if (!names.insert(o.name).second)
      {
        throw Error(channelsPath, 0, 0, "two channels would be named " + cellText(o.name));
      }
      if (!findConversion(o.type, o.component, o.units))
      {
        throw Error(channelsPath, 0, 0,
          "unit " + cellText(o.units) + " of signal " + s.name() + " is not a unit of type " + s.type);
      }
      ++perType[o.type];
      points.insert(o.point);
      channels.push_back(o);
    }
  }

  try
  {
    if (!dir.empty())
    {
      fs::create_directories(dir);
    }
  }
  catch (const fs::filesystem_error& e)
  {
    throw Error(motionTsvPath, 0, 0, std::string("cannot create the folder: ") + e.what());
  }

  const double fsHz = table.samplingFrequency;
  const bool regular = std::isfinite(fsHz) && fsHz > 0;
  const std::string fsText = regular ? formatNumber(fsHz) : "n/a";

  // channels.tsv
  {
    auto out = openForWriting(channelsPath);
    out << "name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency\n";
    for (const auto& c : channels)
    {
      out << c.name << '\t' << c.component << '\t' << c.type << '\t' << c.point << '\t' << c.units
          << '\t' << fsText << '\n';
    }
    finish(out, channelsPath);
  }

  // motion.tsv (no header row, as the specification requires)
  {
    auto out = openForWriting(motionTsvPath);
    std::string line;
    char buf[64];
    const int digits = std::clamp(options.significantDigits, 0, 17);
    auto put = [&](double v, bool exact) {
      if (std::isnan(v))
      {
        line += "n/a";
      }
      else
      {
        auto r = (exact || digits == 0)
          ? std::to_chars(buf, buf + sizeof(buf), v)
          : std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, digits);
        line.append(buf, r.ptr);
      }
    };
    for (std::size_t i = 0; i < rows; ++i)
    {
      line.clear();
      for (std::size_t c = 0; c < channels.size(); ++c)
      {
        if (c > 0)
        {
          line.push_back('\t');
        }
        const OutChannel& oc = channels[c];
        if (oc.signal)
        {
          put(oc.signal->values[i * oc.signal->componentNames.size() + oc.index], false);
        }
        else
        {
          put(table.time[i], true);
        }
      }
      line.push_back('\n');
      out << line;
    }
    finish(out, motionTsvPath);
  }

  // motion.json
  {
    nlohmann::ordered_json j;
    auto meta = [&](const std::string& key, const std::string& fallback) {
      auto it = table.metadata.find(key);
      return it != table.metadata.end() && !it->second.empty() ? it->second : fallback;
    };
    j["TaskName"] = meta("TaskName", task);
    j["TrackingSystemName"] =
      meta("TrackingSystemName", options.trackingSystemName.empty() ? tracksys : options.trackingSystemName);
    if (regular)
    {
      j["SamplingFrequency"] = fsHz;
    }
    else
    {
      j["SamplingFrequency"] = "n/a";
    }
    for (const auto& kv : table.metadata)
    {
      if (kv.first == "SourceFile" || kv.first == "SamplingFrequency" || kv.first == "TaskName" ||
        kv.first == "TrackingSystemName")
      {
        continue;
      }
      double v = 0;
      if (isNumericSidecarField(kv.first) && parseNumber(kv.second, v) && std::isfinite(v))
      {
        if (v == std::floor(v) && std::abs(v) < 9e15)
        {
          j[kv.first] = static_cast<long long>(v);
        }
        else
        {
          j[kv.first] = v;
        }
      }
      else
      {
        j[kv.first] = kv.second;
      }
    }
    // Fields the specification recommends, computed from the table itself.
    j["MotionChannelCount"] = channels.size();
    for (const auto& kv : perType)
    {
      j[kv.first + "ChannelCount"] = kv.second;
    }
    j["TrackedPointsCount"] = points.size() - (points.count("n/a") ? 1 : 0);
    // Regular sampling: samples / rate (the BIDS convention); else the time span.
    const double duration =
      regular ? static_cast<double>(rows) / fsHz : table.time.back() - table.time.front();
    if (std::isfinite(duration))
    {
      j["RecordingDuration"] = duration;
    }
    auto out = openForWriting(jsonPath);
    out << j.dump(2) << '\n';
    finish(out, jsonPath);
  }

  // dataset_description.json for <root>/sub-<l>/[ses-<l>/]motion/
  if (options.writeDatasetDescription && dir.filename() == "motion")
  {
    fs::path up = dir.parent_path();
    if (up.filename().string().rfind("ses-", 0) == 0)
    {
      up = up.parent_path();
    }
    if (up.filename().string().rfind("sub-", 0) == 0)
    {
      const fs::path root = up.parent_path();
      const fs::path dd = (root.empty() ? fs::path(".") : root) / "dataset_description.json";
      if (!isFile(dd))
      {
        nlohmann::ordered_json d;
        d["Name"] = options.datasetName;
        d["BIDSVersion"] = "1.9.0";
        d["DatasetType"] = "raw";
        auto out = openForWriting(dd.string());
        out << d.dump(2) << '\n';
        finish(out, dd.string());
      }
    }
  }
}

} // namespace bids
} // namespace imu
