// SPDX-License-Identifier: BSD-3-Clause
// Motion-BIDS reader and writer. The TSV parsing is hand-written (no packaged
// library gives exact, locale-free numbers together with line/column errors);
// the json sidecars go through nlohmann_json under imu/base/JsonText.h (duplicate
// keys, depth, number range). Files are read with imu/base/FileIO.h (special files
// refused before any read, sizes bounded) and written atomically.
#include "imu/io/MotionBIDS.h"
#include "imu/base/LiveFields.h"

#include "imu/base/FileIO.h"
#include "imu/base/JsonText.h"
#include "imu/base/Text.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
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

Error::Error(
  const std::string& file, std::size_t line, std::size_t column, const std::string& message)
  : imu::Error(locationPrefix(file, line, column) + message, file, line, column, message)
{
}

std::string formatNumber(double v)
{
  return std::isnan(v) ? std::string("n/a") : text::shortest(v);
}

std::string formatNumber(double v, int digits)
{
  if (digits <= 0 || std::isnan(v))
  {
    return formatNumber(v);
  }
  char buf[64];
  auto r =
    std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, std::min(digits, 17));
  return std::string(buf, r.ptr);
}

namespace
{

using Parts = std::vector<std::pair<std::string, std::string>>;

/// A printable, bounded rendering of an untrusted cell for error messages.
std::string cellText(std::string_view cell)
{
  return "'" + text::printableAscii(cell) + "'";
}

/// Cells are trimmed of spaces and carriage returns (a tab separates them).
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

// Size bounds of the files of a recording: a sidecar or a channels.tsv is a
// few kilobytes; motion.tsv is bounded by what the machine holds anyway.
constexpr std::uint64_t kMaxSidecarBytes = 16ull << 20;
constexpr std::uint64_t kMaxChannelsBytes = 64ull << 20;
constexpr std::uint64_t kMaxMotionBytes = 1ull << 40;
// Columns of channels.tsv: the specification has a dozen; far more is not one.
constexpr std::size_t kMaxChannelsColumns = 1000;

std::string readWholeFile(const std::string& path, std::uint64_t maxBytes)
{
  try
  {
    return io::readRegularFile(path, maxBytes);
  }
  catch (const io::FileError& e)
  {
    throw Error(path, 0, 0, e.message());
  }
}

/// A name cell (channel name, type, tracked point, component, units) must be
/// printable text: a control character (a NUL byte among them, which would
/// cut the name short in VTK) would merge or corrupt arrays downstream.
void checkPrintable(const std::string& path, std::size_t line, std::size_t column,
  std::string_view cell, const char* what)
{
  for (unsigned char c : cell)
  {
    if (c < 0x20 || c == 0x7F)
    {
      throw Error(path, line, column,
        std::string(what) + " " + cellText(cell) + " holds a control character");
    }
  }
}

/// A sampling rate a recording can have (bounds in MotionBIDS.h).
bool plausibleRate(double hz)
{
  return std::isfinite(hz) && hz >= kMinSamplingFrequency && hz <= kMaxSamplingFrequency;
}

/// Motion-BIDS channel types are upper-case words (ACCEL, GYRO, LATENCY, ...).
bool isTypeName(std::string_view t)
{
  if (t.empty() || !(t[0] >= 'A' && t[0] <= 'Z'))
  {
    return false;
  }
  for (char c : t)
  {
    if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')))
    {
      return false;
    }
  }
  return true;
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

/// True when something is at `p`; a FIFO, a device or a directory where one
/// of the recording's files belongs is an error naming it, never skipped for
/// another (inherited) file.
bool presentFile(const fs::path& p, const std::string& reportAs)
{
  const io::PathKind kind = io::pathKind(p.string());
  if (kind == io::PathKind::Missing)
  {
    return false;
  }
  if (kind != io::PathKind::Regular)
  {
    throw Error(p.string(), 0, 0,
      std::string("is ") + io::pathKindName(kind) + ", not a file (" + reportAs + ")");
  }
  return true;
}

/// The folders searched by the inheritance principle, nearest first: the data
/// file's own folder up to its sub-<label> folder (the one the file name's
/// sub entity names) and, when that folder's parent holds
/// dataset_description.json, that dataset root. A file outside a
/// sub-<label> folder inherits nothing; no unrelated folder further up is
/// ever taken for the root.
std::vector<fs::path> inheritanceFolders(const fs::path& dataDir, const Parts& parts)
{
  fs::path d = dataDir.empty() ? fs::path(".") : dataDir;
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(d, ec);
  if (ec)
  {
    abs = d;
  }
  std::string sub;
  for (const auto& p : parts)
  {
    if (p.first == "sub")
    {
      sub = "sub-" + p.second;
    }
  }
  std::vector<fs::path> up;
  fs::path cur = abs;
  for (int level = 0; level < 3 && !sub.empty(); ++level) // motion/, ses-<l>/, sub-<l>/
  {
    up.push_back(cur);
    if (cur.filename() == sub)
    {
      const fs::path root = cur.parent_path();
      if (presentFile(root / "dataset_description.json", "the dataset description"))
      {
        up.push_back(root);
      }
      return up;
    }
    if (!cur.has_parent_path() || cur.parent_path() == cur)
    {
      break;
    }
    cur = cur.parent_path();
  }
  return { abs };
}

/// Existing files of a given suffix/extension that apply to the data file, nearest first.
std::vector<std::string> inheritedFiles(const fs::path& dataDir, const Parts& parts,
  const std::string& suffix, const std::string& extension)
{
  std::vector<std::string> found;
  std::set<std::string> seen;
  const std::vector<std::set<std::string>> drops = { {}, { "ses" }, { "sub", "ses" } };
  for (const auto& dir : inheritanceFolders(dataDir, parts))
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
      if (presentFile(candidate, "a " + suffix + extension + " of the recording"))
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

/// Parses one sidecar; returns its top-level scalar fields as strings and the
/// sampling frequency when the file has the key (NaN for "n/a").
void readSidecar(
  const std::string& path, std::map<std::string, std::string>& fields, bool& hasFs, double& fsValue)
{
  const std::string text = readWholeFile(path, kMaxSidecarBytes);
  if (trimView(text).empty())
  {
    throw Error(path, 1, 0, "empty file");
  }
  jsontext::Document doc;
  try
  {
    doc = jsontext::parse(text);
  }
  catch (const jsontext::ParseError& e)
  {
    throw Error(path, e.line(), e.column(), "invalid JSON: " + e.message());
  }
  const nlohmann::json& j = doc.value;
  if (!j.is_object())
  {
    throw Error(path, 1, 1, "the sidecar must be a JSON object");
  }
  hasFs = false;
  for (auto it = j.begin(); it != j.end(); ++it)
  {
    const auto& v = it.value();
    for (unsigned char c : it.key())
    {
      if (c < 0x20 || c == 0x7F)
      {
        const jsontext::Position at = doc.where("/" + jsontext::pointerToken(it.key()));
        throw Error(path, at.line, at.column,
          "the key " + text::quote(it.key()) + " holds a control character");
      }
    }
    if (it.key() == "SamplingFrequency")
    {
      hasFs = true;
      if (v.is_number() && plausibleRate(v.get<double>()))
      {
        fsValue = v.get<double>();
      }
      else if (v.is_string() && v.get<std::string>() == "n/a")
      {
        fsValue = std::numeric_limits<double>::quiet_NaN();
      }
      else
      {
        const jsontext::Position at = doc.where("/" + jsontext::pointerToken(it.key()));
        throw Error(path, at.line, at.column,
          "SamplingFrequency must be a number of Hz in [" + formatNumber(kMinSamplingFrequency) +
            ", " + formatNumber(kMaxSamplingFrequency) + "] or \"n/a\", found " +
            jsontext::describe(v));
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
    else if (v.is_array() && !v.empty() &&
      std::all_of(v.begin(), v.end(), [](const nlohmann::json& e) { return e.is_number(); }))
    {
      std::string joined; // a list of numbers, as the writer makes of "1 2 3"
      for (const auto& e : v)
      {
        joined += (joined.empty() ? "" : " ") + formatNumber(e.get<double>());
      }
      fields[it.key()] = joined;
    }
  }
}

/// The project's own per-recording metadata file beside the BIDS files,
/// `<entities>_imumocap.json`: the metadata BIDS has no key for (listed in the dataset's
/// .bidsignore, so the validator leaves it alone).
const char* const kProjectSuffix = "imumocap";

const char* const kRequiredColumns[] = { "name", "component", "type", "tracked_point", "units" };

void readChannels(Recording& rec)
{
  const std::string& path = rec.channelsPath;
  const std::string text = readWholeFile(path, kMaxChannelsBytes);
  const auto lines = splitLines(text);
  if (lines.empty())
  {
    throw Error(path, 1, 0,
      "empty file (expected a header row: name, component, type, tracked_point, units)");
  }
  const std::size_t headerColumns =
    1 + static_cast<std::size_t>(std::count(lines[0].begin(), lines[0].end(), '\t'));
  if (headerColumns > kMaxChannelsColumns)
  {
    throw Error(path, 1, 0,
      "the header row has " + std::to_string(headerColumns) +
        " columns; a channels.tsv has a few (name, "
        "component, type, tracked_point, units, ...), more than " +
        std::to_string(kMaxChannelsColumns) + " is not one");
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
    checkPrintable(path, 1, c + 1, h, "column name");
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
    const std::size_t columns =
      1 + static_cast<std::size_t>(std::count(lines[l].begin(), lines[l].end(), '\t'));
    if (columns != header.size())
    {
      throw Error(path, lineNo, 0,
        "row has " + std::to_string(columns) + " columns, the header row has " +
          std::to_string(header.size()));
    }
    const auto cells = splitTabs(lines[l]);
    for (std::size_t c = 0; c < cells.size(); ++c)
    {
      if (c == cName || c == cComp || c == cType || c == cPoint || c == cUnits)
      {
        checkPrintable(path, lineNo, c + 1, cells[c], "the cell");
      }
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
    if (!isTypeName(ch.type))
    {
      throw Error(path, lineNo, cType + 1,
        "type " + cellText(ch.type) + " of channel " + cellText(ch.name) +
          " is not a Motion-BIDS type (upper-case letters and digits: ACCEL, GYRO, MAGN, ORNT, "
          "POS, VEL, "
          "ANGACCEL, JNTANG, LATENCY, MISC)");
    }
    if (ch.component.empty())
    {
      throw Error(path, lineNo, cComp + 1,
        "channel " + cellText(ch.name) + " has an empty component (use n/a)");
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
          "duplicate (tracked_point, type, component) = (" + ch.trackedPoint + ", " + ch.type +
            ", " + ch.component + ") for channel " + cellText(ch.name) + " (also on line " +
            std::to_string(dup.first->second) + ")");
      }
    }
    if (cFs != std::string::npos && !isNA(cells[cFs]))
    {
      double v = 0;
      if (!parseNumber(cells[cFs], v) || !plausibleRate(v))
      {
        throw Error(path, lineNo, cFs + 1,
          "sampling_frequency " + cellText(cells[cFs]) + " is not a number of Hz in [" +
            formatNumber(kMinSamplingFrequency) + ", " + formatNumber(kMaxSamplingFrequency) +
            "] or n/a");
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
        "unknown unit " + cellText(ch.units) + " for type " + ch.type + " (channel " + ch.name +
          ")");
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
            " differs from SamplingFrequency " + formatNumber(ref) + " in " +
            fileNameOf(sidecarPath));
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

// motion.tsv is parsed as it is read, in pieces of this size (a piece grows for a
// longer line): a recording of any length is never held whole in memory.
constexpr std::size_t kSampleChunkBytes = 4u << 20;

/// True for a space or a carriage return (the characters trimView removes).
inline bool isPad(char c)
{
  return c == ' ' || c == '\r';
}

/// The cells of one data row, parsed at once where the row is well formed: every cell a
/// finite number (a leading '+' allowed) or n/a, padded at most by spaces and carriage
/// returns, exactly `n` of them. False for anything else; parseRowChecked() then finds
/// the fault and names it.
bool parseRowFast(std::string_view line, std::size_t n, double* raw, bool& anyMissing)
{
  const char* p = line.data();
  const char* const e = p + line.size();
  for (std::size_t c = 0; c < n; ++c)
  {
    while (p != e && isPad(*p))
    {
      ++p;
    }
    if (e - p >= 3 && p[0] == 'n' && p[1] == '/' && p[2] == 'a')
    {
      raw[c] = std::numeric_limits<double>::quiet_NaN();
      anyMissing = true;
      p += 3;
    }
    else
    {
      if (p != e && *p == '+')
      {
        ++p;
        if (p != e && (*p == '-' || *p == '+'))
        {
          return false;
        }
      }
      const auto r = std::from_chars(p, e, raw[c], std::chars_format::general);
      if (r.ec != std::errc() || r.ptr == p || !std::isfinite(raw[c]))
      {
        return false;
      }
      p = r.ptr;
    }
    while (p != e && isPad(*p))
    {
      ++p;
    }
    if (c + 1 < n)
    {
      if (p == e || *p != '\t')
      {
        return false;
      }
      ++p;
    }
  }
  return p == e;
}

/// One data row cell by cell, with the error of the first fault: the number of
/// columns, then each cell in order (empty, not a number, not finite).
void parseRowChecked(const Recording& rec, std::size_t lineNo, std::string_view line, double* raw,
  std::vector<long long>& missing)
{
  const std::string& path = rec.motionPath;
  const std::size_t n = rec.channels.size();
  const std::size_t columns =
    1 + static_cast<std::size_t>(std::count(line.begin(), line.end(), '\t'));
  if (columns != n)
  {
    throw Error(path, lineNo, 0,
      "row has " + std::to_string(columns) + " columns, " + fileNameOf(rec.channelsPath) +
        " lists " + std::to_string(n) + " channels");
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
    const Channel& ch = rec.channels[c];
    double v = 0;
    if (isNA(cell))
    {
      raw[c] = std::numeric_limits<double>::quiet_NaN();
      ++missing[c];
    }
    else if (parseNumber(cell, v))
    {
      if (!std::isfinite(v))
      {
        throw Error(path, lineNo, c + 1,
          "non-finite value " + cellText(cell) + " (channel " + ch.name +
            "; a missing value is n/a)");
      }
      raw[c] = v;
    }
    else
    {
      throw Error(path, lineNo, c + 1,
        (cell.empty() ? std::string("empty cell") : "non-numeric value " + cellText(cell)) +
          " (channel " + ch.name + ")");
    }
  }
}

/// True when the first line repeats the channel names (older exports write such a
/// header row); a first cell that names the first channel with other cells wrong is
/// an error.
bool isHeaderRow(const Recording& rec, std::string_view line)
{
  const std::string& path = rec.motionPath;
  const std::size_t n = rec.channels.size();
  const auto cells = splitTabs(line);
  double dummy = 0;
  if (cells.empty() || isNA(cells[0]) || parseNumber(cells[0], dummy) ||
    cells[0] != rec.channels[0].name)
  {
    return false;
  }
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
  return true;
}

/**
 * Parses motion.tsv as it is read (pieces of kSampleChunkBytes). Calls
 * `estimate(rows)` once, before the first row, with an estimate of the number of
 * data rows (exact when the file fits in one piece), then `onRow(raw, row)` for each
 * data row with its cells in the file's units (NaN for n/a). Counts the n/a cells per
 * channel into `missing` and sets rec.hadHeaderRow; returns the number of data rows.
 * Lines that are empty (or spaces) at the end of the file are not rows; elsewhere they
 * are rows, and errors.
 */
template <class Estimate, class OnRow>
std::size_t parseSamples(Recording& rec, std::vector<long long>& missing,
  const ProgressCallback& progress, Estimate&& estimate, OnRow&& onRow)
{
  const std::string& path = rec.motionPath;
  const std::size_t n = rec.channels.size();
  std::unique_ptr<io::RegularFileReader> file;
  try
  {
    file = std::make_unique<io::RegularFileReader>(path, kMaxMotionBytes);
  }
  catch (const io::FileError& e)
  {
    throw Error(path, 0, 0, e.message());
  }
  auto readSome = [&](char* into, std::size_t size)
  {
    try
    {
      return file->read(into, size);
    }
    catch (const io::FileError& e)
    {
      throw Error(path, 0, 0, e.message());
    }
  };
  const double fileBytes = std::max(1.0, static_cast<double>(file->size()));
  missing.assign(n, 0);
  rec.hadHeaderRow = false;
  std::vector<double> raw(n);
  std::vector<char> buf(kSampleChunkBytes);
  std::size_t begin = 0, end = 0; // the unparsed bytes are buf[begin, end)
  std::uint64_t consumed = 0;     // bytes of the file before buf[begin]
  bool atEnd = false, estimated = false;
  std::size_t lineNo = 0, rows = 0;
  std::size_t pendingEmpty = 0; // empty lines not yet known to be trailing

  auto dataRow = [&](std::size_t no, std::string_view line)
  {
    bool anyMissing = false;
    if (parseRowFast(line, n, raw.data(), anyMissing))
    {
      if (anyMissing)
      {
        for (std::size_t c = 0; c < n; ++c)
        {
          missing[c] += std::isnan(raw[c]) ? 1 : 0;
        }
      }
    }
    else
    {
      parseRowChecked(rec, no, line, raw.data(), missing);
    }
    onRow(raw.data(), rows);
    ++rows;
  };
  auto line = [&](std::size_t no, std::string_view text)
  {
    if (no == 1 && isHeaderRow(rec, text))
    {
      rec.hadHeaderRow = true;
      return;
    }
    dataRow(no, text);
  };

  while (true)
  {
    const char* const base = buf.data();
    const void* nl = std::memchr(base + begin, '\n', end - begin);
    std::string_view text;
    if (nl)
    {
      const std::size_t at = static_cast<std::size_t>(static_cast<const char*>(nl) - base);
      text = std::string_view(base + begin, at - begin);
      consumed += at + 1 - begin;
      begin = at + 1;
    }
    else if (!atEnd)
    {
      // Move the partial line to the front (a piece grows for a longer line) and read on.
      if (begin > 0)
      {
        std::memmove(buf.data(), buf.data() + begin, end - begin);
        end -= begin;
        begin = 0;
      }
      if (end == buf.size())
      {
        buf.resize(buf.size() * 2);
      }
      while (end < buf.size())
      {
        const std::size_t got = readSome(buf.data() + end, buf.size() - end);
        if (got == 0)
        {
          atEnd = true;
          break;
        }
        end += got;
      }
      if (!estimated)
      {
        // Rows from the lines of the first piece; a data row has at least 2n - 1 bytes
        // (n cells of one character or more, n - 1 tabs).
        const std::size_t lines =
          static_cast<std::size_t>(std::count(buf.data(), buf.data() + end, '\n'));
        std::size_t guess = lines + 1;
        if (!atEnd)
        {
          guess = static_cast<std::size_t>(fileBytes / static_cast<double>(end) *
                    static_cast<double>(std::max<std::size_t>(lines, 1)) * 1.02) +
            16;
        }
        guess = std::min(guess, static_cast<std::size_t>(fileBytes) / (2 * n - 1) + 2);
        estimate(guess);
        estimated = true;
      }
      continue;
    }
    else if (begin < end)
    {
      text = std::string_view(base + begin, end - begin); // the last line, without '\n'
      consumed += end - begin;
      begin = end;
    }
    else
    {
      break;
    }
    ++lineNo;
    if (trimView(text).empty())
    {
      ++pendingEmpty;
      continue;
    }
    // Empty lines followed by this one were rows after all (and errors).
    for (; pendingEmpty > 0; --pendingEmpty)
    {
      line(lineNo - pendingEmpty, std::string_view());
    }
    line(lineNo, text);
    if (progress && (rows % 4096) == 0)
    {
      progress(static_cast<double>(consumed) / fileBytes);
    }
  }
  if (rows == 0)
  {
    if (rec.hadHeaderRow)
    {
      throw Error(path, 2, 0, "no samples (only a header row)");
    }
    throw Error(path, 1, 0, "empty file");
  }
  return rows;
}

/// The raw columns of motion.tsv into the channels (readRecording).
void readSamples(Recording& rec, const ProgressCallback& progress)
{
  for (auto& ch : rec.channels)
  {
    ch.values.clear();
    ch.missing = 0;
  }
  std::vector<long long> missing;
  rec.rows = parseSamples(
    rec, missing, progress,
    [&](std::size_t rows)
    {
      for (auto& ch : rec.channels)
      {
        ch.values.reserve(rows);
      }
    },
    [&](const double* raw, std::size_t)
    {
      for (std::size_t c = 0; c < rec.channels.size(); ++c)
      {
        rec.channels[c].values.push_back(raw[c]);
      }
    });
  for (std::size_t c = 0; c < rec.channels.size(); ++c)
  {
    rec.channels[c].missing = missing[c];
  }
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

namespace
{

/// A recording's sidecars and channels, without the samples.
Recording readHeader(const std::string& path)
{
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
  if (!presentFile(rec.motionPath, "the motion data file"))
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
  // The project's own metadata beside the BIDS files (see write): its keys come after the
  // sidecar's, which win where both have one. SamplingFrequency there is not a rate.
  {
    const std::string extras = siblingPath(dir, parts, kProjectSuffix, ".json");
    if (presentFile(extras, "the project's metadata file"))
    {
      std::map<std::string, std::string> fields;
      bool hasFs = false;
      double fsValue = 0.0;
      readSidecar(extras, fields, hasFs, fsValue);
      for (auto& kv : fields)
      {
        rec.sidecar.emplace(kv.first, kv.second);
      }
      rec.sidecarPaths.push_back(extras);
    }
  }
  readChannels(rec);
  checkSamplingFrequency(rec, sidecarHasFs, fsSource);
  return rec;
}

} // namespace

Recording readRecording(const std::string& path, const ProgressCallback& progress)
{
  if (progress)
  {
    progress(0.0);
  }
  Recording rec = readHeader(path);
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

namespace
{

/// Where each column of motion.tsv goes in the contract table, worked out from the
/// channels alone (before any sample is read), with the errors of the channels: a unit
/// unknown for its type, two signals meeting in one array name, mixed components.
struct Layout
{
  /// The table without values: signals (point, type, unit, components), sampling
  /// frequency and metadata.
  SignalTable header;
  std::size_t timeChannel = 0; ///< the LATENCY channel used as time; channels.size() if none
  UnitConversion timeConversion;
  struct Target
  {
    std::size_t signal = 0;     ///< index in header.signals
    std::size_t component = 0;  ///< component in that signal
    std::size_t components = 0; ///< the signal's number of components
    UnitConversion conversion;
  };
  std::vector<Target> targets; ///< per channel (the time channel's is unused)
};

Layout layoutOf(const Recording& rec)
{
  Layout layout;
  SignalTable& table = layout.header;
  const std::size_t cUnits =
    rec.channelsColumns.count("units") ? rec.channelsColumns.at("units") : 0;
  const std::size_t cComp =
    rec.channelsColumns.count("component") ? rec.channelsColumns.at("component") : 0;

  auto conversionOf = [&](const Channel& ch)
  {
    auto conv = findConversion(ch.type, ch.component, ch.units);
    if (!conv)
    {
      throw Error(rec.channelsPath, ch.line, cUnits,
        "unknown unit " + cellText(ch.units) + " for type " + ch.type + " (channel " + ch.name +
          ")");
    }
    return *conv;
  };

  // Time: the first LATENCY channel, else row / SamplingFrequency.
  layout.timeChannel = rec.channels.size();
  for (std::size_t c = 0; c < rec.channels.size(); ++c)
  {
    if (rec.channels[c].type == "LATENCY")
    {
      layout.timeChannel = c;
      break;
    }
  }
  if (layout.timeChannel < rec.channels.size())
  {
    layout.timeConversion = conversionOf(rec.channels[layout.timeChannel]);
  }
  else
  {
    const double f = rec.samplingFrequency;
    if (!(std::isfinite(f) && f > 0))
    {
      throw Error(rec.motionPath, 0, 0,
        "no LATENCY channel and no numeric SamplingFrequency: the sample times are unknown");
    }
  }
  table.samplingFrequency = rec.samplingFrequency;

  // Group the other channels by (tracked point, type), in order of appearance.
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, std::vector<std::size_t>> groups;
  for (std::size_t c = 0; c < rec.channels.size(); ++c)
  {
    if (c == layout.timeChannel)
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

  layout.targets.resize(rec.channels.size());
  std::map<std::string, std::size_t> signalLine; // signal name -> first channel line
  for (const auto& key : order)
  {
    const auto& members = groups[key];
    const std::string prefix = key.first.empty() ? key.second : key.first + "_" + key.second;
    // Two groups must not meet in one array name (a point "a" with ACCEL and
    // a point "a_ACCEL"... cannot both be named a_ACCEL), nor take the time
    // column's.
    const Channel& firstOfGroup = rec.channels[members.front()];
    if (prefix == "time")
    {
      throw Error(rec.channelsPath, firstOfGroup.line, 0,
        "channel " + cellText(firstOfGroup.name) +
          " would become the array 'time', the time column's name");
    }
    auto taken = signalLine.emplace(prefix, firstOfGroup.line);
    if (!taken.second)
    {
      throw Error(rec.channelsPath, firstOfGroup.line, 0,
        "channel " + cellText(firstOfGroup.name) + " would become the array " + cellText(prefix) +
          ", which the channels from line " + std::to_string(taken.first->second) + " already are");
    }
    // Contract order: quaternion w, x, y, z; or x, y, z.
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
    // Only a signal whose every component is a quaternion or an x/y/z one is put in the
    // contract order; with any other component the file's order stands (reordering the
    // x/y/z among named ones would not survive a write and a read: the writer keeps a
    // table's order, and a name like 'z' taken from a channel name becomes its component).
    const bool allRanked = std::all_of(ranked.begin(), ranked.end(),
      [](const std::pair<int, std::size_t>& r) { return r.first < 100; });
    if (allRanked)
    {
      std::stable_sort(ranked.begin(), ranked.end());
    }

    Signal s;
    s.point = key.first;
    s.type = key.second;
    std::string unit;
    for (std::size_t k = 0; k < ranked.size(); ++k)
    {
      const Channel& ch = rec.channels[ranked[k].second];
      const UnitConversion conv = conversionOf(ch);
      if (k > 0 && conv.unit != unit)
      {
        throw Error(rec.channelsPath, ch.line, cUnits,
          "channel " + ch.name + " has unit " + cellText(conv.unit) +
            " but other channels of signal " + prefix + " have " + cellText(unit));
      }
      unit = conv.unit;
      std::string name;
      if (quatIndex(ch.component) >= 0)
      {
        name = ch.component.substr(5);
      }
      else if (!isNA(ch.component))
      {
        name = ch.component;
      }
      else if (ch.name.size() > prefix.size() + 1 &&
        ch.name.compare(0, prefix.size() + 1, prefix + "_") == 0)
      {
        name = ch.name.substr(prefix.size() + 1);
      }
      else if (members.size() > 1)
      {
        name = ch.name;
      }
      s.componentNames.push_back(name);
      Layout::Target& t = layout.targets[ranked[k].second];
      t.signal = table.signals.size();
      t.component = k;
      t.components = ranked.size();
      t.conversion = conv;
    }
    s.unit = unit;
    table.signals.push_back(std::move(s));
  }

  table.metadata = rec.sidecar;
  table.metadata.erase("SamplingFrequency");
  // A recording is never a live window, whatever its sidecar says.
  table.metadata.erase(imu::livefield::Stream);
  table.metadata["SourceFile"] = rec.motionPath;
  return layout;
}

/// Puts rows of raw values (the file's units, NaN for n/a) into the contract table,
/// converted, with the checks of the samples: a time column (LATENCY) that is missing,
/// out of range or not increasing, a value out of range in the contract unit.
class RowPlacer
{
public:
  RowPlacer(const Recording& rec, const Layout& layout)
    : Rec(rec)
    , L(layout)
    , HeaderRows(rec.hadHeaderRow ? 1 : 0)
  {
  }

  /// Row `i` into time[i] and signals[k][i * components + component].
  void place(const double* raw, std::size_t i, double* time, double* const* signals)
  {
    const std::size_t n = this->Rec.channels.size();
    const std::size_t tc = this->L.timeChannel;
    if (tc < n)
    {
      const Channel& ch = this->Rec.channels[tc];
      const double v = raw[tc];
      if (std::isnan(v))
      {
        throw Error(this->Rec.motionPath, i + 1 + this->HeaderRows, tc + 1,
          "missing value in the LATENCY channel " + ch.name + " used as time");
      }
      const double factor = this->L.timeConversion.factor;
      const double t = factor == 1.0 ? v : v * factor;
      if (!std::isfinite(t))
      {
        throw Error(this->Rec.motionPath, i + 1 + this->HeaderRows, tc + 1,
          "the LATENCY value " + formatNumber(v) + " " + ch.units +
            " is out of range as a time in seconds");
      }
      if (i > 0 && !(t > this->PreviousTime))
      {
        throw Error(this->Rec.motionPath, i + 1 + this->HeaderRows, tc + 1,
          "the LATENCY channel " + ch.name + " used as time " +
            (t == this->PreviousTime ? "repeats" : "goes back to") + " " + formatNumber(v) +
            " after " + formatNumber(this->PreviousRaw) + " (sample times must increase)");
      }
      time[i] = t;
      this->PreviousTime = t;
      this->PreviousRaw = v;
    }
    else
    {
      // f is within the plausible rates: i / f is finite and increasing.
      time[i] = static_cast<double>(i) / this->Rec.samplingFrequency;
    }
    for (std::size_t c = 0; c < n; ++c)
    {
      if (c == tc)
      {
        continue;
      }
      const Layout::Target& target = this->L.targets[c];
      const double f = target.conversion.factor;
      const double x = f == 1.0 ? raw[c] : raw[c] * f;
      if (std::isinf(x))
      {
        const Channel& ch = this->Rec.channels[c];
        throw Error(this->Rec.motionPath, i + 1 + this->HeaderRows, c + 1,
          "the value " + formatNumber(raw[c]) + " " + ch.units + " of channel " + ch.name +
            " is out of range in " + target.conversion.unit);
      }
      signals[target.signal][i * target.components + target.component] = x;
    }
  }

private:
  const Recording& Rec;
  const Layout& L;
  std::size_t HeaderRows;
  double PreviousTime = 0.0;
  double PreviousRaw = 0.0;
};

/// SampleSink of read(path): the table's own vectors.
class VectorSink : public SampleSink
{
public:
  void begin(const SignalTable& layout) override
  {
    this->Values.assign(layout.signals.size(), {});
    this->Components.clear();
    for (const auto& s : layout.signals)
    {
      this->Components.push_back(static_cast<std::size_t>(s.components()));
    }
  }
  void reserve(std::size_t rows, std::size_t, double*& time, std::vector<double*>& signals) override
  {
    this->Time.resize(rows);
    time = this->Time.data();
    for (std::size_t k = 0; k < this->Values.size(); ++k)
    {
      this->Values[k].resize(rows * this->Components[k]);
      signals[k] = this->Values[k].data();
    }
  }
  std::vector<double> Time;
  std::vector<std::vector<double>> Values;
  std::vector<std::size_t> Components;
};

} // namespace

SignalTable toSignalTable(const Recording& rec)
{
  Layout layout = layoutOf(rec);
  SignalTable table = std::move(layout.header);
  const std::size_t rows = rec.rows;
  table.time.resize(rows);
  std::vector<double*> signals;
  for (auto& s : table.signals)
  {
    s.values.resize(rows * s.componentNames.size());
    signals.push_back(s.values.data());
  }
  RowPlacer placer(rec, layout);
  std::vector<double> raw(rec.channels.size());
  for (std::size_t i = 0; i < rows; ++i)
  {
    for (std::size_t c = 0; c < rec.channels.size(); ++c)
    {
      raw[c] = rec.channels[c].values[i];
    }
    placer.place(raw.data(), i, table.time.data(), signals.data());
  }
  for (const auto& ch : rec.channels)
  {
    if (ch.missing > 0)
    {
      table.missingPerChannel[ch.name] = ch.missing;
    }
  }
  return table;
}

SignalTable read(
  const std::string& path, SampleSink& sink, std::size_t& rows, const ProgressCallback& progress)
{
  if (progress)
  {
    progress(0.0);
  }
  Recording rec = readHeader(path);
  Layout layout = layoutOf(rec);
  sink.begin(layout.header);
  RowPlacer placer(rec, layout);
  double* time = nullptr;
  std::vector<double*> signals(layout.header.signals.size(), nullptr);
  std::size_t capacity = 0;
  std::vector<long long> missing;
  rows = parseSamples(
    rec, missing, progress,
    [&](std::size_t estimate)
    {
      capacity = std::max<std::size_t>(estimate, 1);
      sink.reserve(capacity, 0, time, signals);
    },
    [&](const double* raw, std::size_t i)
    {
      if (i >= capacity)
      {
        capacity += capacity / 2 + 1;
        sink.reserve(capacity, i, time, signals);
      }
      placer.place(raw, i, time, signals.data());
    });
  if (rows != capacity)
  {
    sink.reserve(rows, rows, time, signals);
  }
  SignalTable table = std::move(layout.header);
  for (std::size_t c = 0; c < rec.channels.size(); ++c)
  {
    if (missing[c] > 0)
    {
      table.missingPerChannel[rec.channels[c].name] = missing[c];
    }
  }
  if (progress)
  {
    progress(1.0);
  }
  return table;
}

SignalTable read(const std::string& path, const ProgressCallback& progress)
{
  VectorSink sink;
  std::size_t rows = 0;
  SignalTable table = read(path, sink, rows, progress);
  table.time = std::move(sink.Time);
  for (std::size_t k = 0; k < table.signals.size(); ++k)
  {
    table.signals[k].values = std::move(sink.Values[k]);
  }
  return table;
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

/// The keys BIDS 1.9 defines for a motion sidecar (`*_motion.json`; the validator's schema
/// allows no others) and whether each holds a number.
enum class SidecarKey
{
  None,
  Text,
  Number
};
SidecarKey bidsMotionKey(const std::string& key)
{
  static const std::set<std::string> text = { "TaskName", "TaskDescription", "Instructions",
    "CogAtlasID", "CogPOID", "InstitutionName", "InstitutionAddress", "InstitutionalDepartmentName",
    "SubjectArtefactDescription", "TrackingSystemName", "DeviceSerialNumber", "SoftwareVersions",
    "Manufacturer", "ManufacturersModelName", "MissingValues" };
  static const std::set<std::string> number = { "EpochLength", "MotionChannelCount",
    "TrackedPointsCount", "RecordingDuration", "SamplingFrequencyEffective", "ACCELChannelCount",
    "ANGACCELChannelCount", "GYROChannelCount", "JNTANGChannelCount", "MAGNChannelCount",
    "MISCChannelCount", "ORNTChannelCount", "POSChannelCount", "VELChannelCount",
    "LATENCYChannelCount" };
  return text.count(key) ? SidecarKey::Text
    : number.count(key)  ? SidecarKey::Number
                         : SidecarKey::None;
}

/// A metadata value as typed JSON: a number when the text is a number's shortest form
/// (so it reads back as the same text), a list of numbers for such numbers separated by
/// single spaces, else the text.
nlohmann::ordered_json typedValue(const std::string& text)
{
  auto canonical = [](std::string_view t, double& v)
  { return parseNumber(t, v) && std::isfinite(v) && formatNumber(v) == t; };
  auto number = [](double v) -> nlohmann::ordered_json
  {
    if (v == std::floor(v) && std::abs(v) < 9e15)
    {
      return static_cast<long long>(v); // written as an integer, read back as the same text
    }
    return v;
  };
  double v = 0;
  if (canonical(text, v))
  {
    return number(v);
  }
  if (text.find(' ') != std::string::npos)
  {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    std::size_t at = 0;
    while (at <= text.size())
    {
      const std::size_t end = std::min(text.find(' ', at), text.size());
      if (!canonical(std::string_view(text).substr(at, end - at), v))
      {
        return text;
      }
      list.push_back(number(v));
      at = end + 1;
    }
    return list;
  }
  return text;
}

struct OutChannel
{
  std::string name, component, type, point, units;
  const Signal* signal = nullptr; // nullptr: the time column
  int index = 0;
};

/// True for valid UTF-8 (what JSON files must hold).
bool isUtf8(const std::string& s)
{
  std::size_t i = 0;
  while (i < s.size())
  {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80)
    {
      ++i;
      continue;
    }
    std::size_t n = 0;
    std::uint32_t cp = 0;
    if ((c >> 5) == 6)
    {
      n = 1;
      cp = c & 0x1F;
    }
    else if ((c >> 4) == 14)
    {
      n = 2;
      cp = c & 0x0F;
    }
    else if ((c >> 3) == 30)
    {
      n = 3;
      cp = c & 0x07;
    }
    else
    {
      return false;
    }
    if (i + n >= s.size())
    {
      return false;
    }
    for (std::size_t k = 1; k <= n; ++k)
    {
      const unsigned char cc = static_cast<unsigned char>(s[i + k]);
      if ((cc >> 6) != 2)
      {
        return false;
      }
      cp = (cp << 6) | (cc & 0x3F);
    }
    static const std::uint32_t minimum[] = { 0, 0x80, 0x800, 0x10000 };
    if (cp < minimum[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
    {
      return false; // overlong, out of range or a surrogate
    }
    i += n + 1;
  }
  return true;
}

/// Fields that place a live window in its session (imu/base/LiveWindow.h): they
/// describe the stream of the moment, not the recording, and a file that
/// kept them would be taken for a live window when read back.
bool isLiveWindowField(const std::string& key)
{
  static const std::set<std::string> fields = { imu::livefield::Stream, imu::livefield::FirstSample,
    imu::livefield::FinalSamples, imu::livefield::ProcessedSamples, imu::livefield::Streaming,
    imu::livefield::Status, imu::livefield::Events };
  return fields.count(key) > 0;
}

/// A name the writer puts into a TSV cell or a file: it must read back as it
/// is (the reader trims spaces and splits on tabs and new lines).
void checkWritableName(const std::string& path, const std::string& name, const std::string& what)
{
  for (unsigned char c : name)
  {
    if (c < 0x20 || c == 0x7F)
    {
      throw Error(path, 0, 0,
        what + " " + cellText(name) +
          " holds a control character (a tab or a new line "
          "would split it); it could not be read back");
    }
  }
  if (!name.empty() && (name.front() == ' ' || name.back() == ' '))
  {
    throw Error(path, 0, 0,
      what + " " + cellText(name) + " begins or ends with a space, which reading trims");
  }
}

/// No symbolic link between the dataset root and the files: a link planted
/// in a recording folder could send the export anywhere.
void checkNoLinksBelowRoot(const fs::path& dir, const std::string& reportPath)
{
  fs::path cur = dir;
  for (int level = 0; level < 3 && !cur.empty(); ++level)
  {
    const std::string name = cur.filename().string();
    const bool bidsFolder =
      name == "motion" || name.rfind("ses-", 0) == 0 || name.rfind("sub-", 0) == 0;
    if (!bidsFolder)
    {
      break;
    }
    if (io::isSymbolicLink(cur.string()))
    {
      throw Error(reportPath, 0, 0,
        "the folder " + cur.string() +
          " is a symbolic link; refusing to write through it (it may lead out of "
          "the dataset)");
    }
    cur = cur.parent_path();
  }
}

/// One output file, written under a temporary name (imu/base/FileIO.h).
struct OutFile
{
  explicit OutFile(const std::string& p)
    : file(open(p))
  {
  }
  static std::unique_ptr<io::AtomicFile> open(const std::string& p)
  {
    try
    {
      return std::make_unique<io::AtomicFile>(p);
    }
    catch (const io::FileError& e)
    {
      throw Error(p, 0, 0, e.message());
    }
  }
  void write(const std::string& s)
  {
    try
    {
      this->file->write(s);
    }
    catch (const io::FileError& e)
    {
      throw Error(this->file->path(), 0, 0, e.message());
    }
  }
  std::unique_ptr<io::AtomicFile> file;
};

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
  // Everything is checked before a byte is written: what cannot be read back
  // as it is is refused here, not found out by the next reader.
  for (std::size_t i = 0; i < rows; ++i)
  {
    const double t = table.time[i];
    if (!std::isfinite(t) || (i > 0 && !(t > table.time[i - 1])))
    {
      throw Error(motionTsvPath, 0, 0,
        "row " + std::to_string(i) + " has the time " + formatNumber(t) +
          (std::isfinite(t) ? " after " + formatNumber(table.time[i - 1]) : std::string()) +
          ": sample times must be finite and increase");
    }
  }
  for (const auto& kv : table.metadata)
  {
    if (!isUtf8(kv.first) || !isUtf8(kv.second))
    {
      throw Error(motionTsvPath, 0, 0,
        "the metadata entry " + cellText(kv.first) +
          " is not UTF-8 text (JSON files hold UTF-8; convert it, "
          "e.g. from Latin-1)");
    }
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
    if (!isTypeName(s.type))
    {
      throw Error(motionTsvPath, 0, 0,
        "the column " + cellText(s.name()) +
          " is not named <point>_<TYPE> with a Motion-BIDS type (ACCEL, "
          "GYRO, MAGN, ORNT, POS, VEL, ANGACCEL, JNTANG, MISC, ...): rename it, or leave it out of "
          "the export "
          "(e.g. with Pass Arrays)");
    }
    checkWritableName(motionTsvPath, s.point, "the tracked point");
    checkWritableName(motionTsvPath, s.unit, "the unit of signal " + s.name());
    for (const auto& cn : s.componentNames)
    {
      checkWritableName(motionTsvPath, cn, "the component name of signal " + s.name());
    }
    for (std::size_t i = 0; i < s.values.size(); ++i)
    {
      if (std::isinf(s.values[i]))
      {
        throw Error(motionTsvPath, 0, 0,
          "signal " + s.name() + " is infinite in row " +
            std::to_string(i / static_cast<std::size_t>(nc)) +
            " (only finite values and n/a for missing ones can be written)");
      }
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
          "unit " + cellText(o.units) + " of signal " + s.name() + " is not a unit of type " +
            s.type);
      }
      ++perType[o.type];
      points.insert(o.point);
      channels.push_back(o);
    }
  }

  // The texts of the small files first: an error there (not JSON-able
  // metadata, say) leaves the disk untouched.
  const double fsHz = table.samplingFrequency;
  const bool regular = std::isfinite(fsHz) && fsHz > 0;
  const std::string fsText = regular ? formatNumber(fsHz) : "n/a";
  std::string channelsText = "name\tcomponent\ttype\ttracked_point\tunits\tsampling_frequency\n";
  for (const auto& c : channels)
  {
    channelsText += c.name + '\t' + c.component + '\t' + c.type + '\t' + c.point + '\t' + c.units +
      '\t' + fsText + '\n';
  }
  std::string jsonText;
  nlohmann::ordered_json extras = nlohmann::ordered_json::object();
  {
    nlohmann::ordered_json j;
    auto meta = [&](const std::string& key, const std::string& fallback)
    {
      auto it = table.metadata.find(key);
      return it != table.metadata.end() && !it->second.empty() ? it->second : fallback;
    };
    j["TaskName"] = meta("TaskName", task);
    j["TrackingSystemName"] = meta("TrackingSystemName",
      options.trackingSystemName.empty() ? tracksys : options.trackingSystemName);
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
        kv.first == "TrackingSystemName" || isLiveWindowField(kv.first))
      {
        continue;
      }
      const SidecarKey kind = bidsMotionKey(kv.first);
      double v = 0;
      if (kind == SidecarKey::Number && isNumericSidecarField(kv.first) &&
        parseNumber(kv.second, v) && std::isfinite(v))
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
      else if (kind == SidecarKey::Text)
      {
        j[kv.first] = kv.second;
      }
      else
      {
        extras[kv.first] = typedValue(kv.second); // not a BIDS key: the project's file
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
    jsonText = j.dump(2) + "\n";
  }
  // dataset_description.json for <root>/sub-<l>/[ses-<l>/]motion/ when the root has none.
  std::string descriptionPath, descriptionText, ignorePath, ignoreText;
  const std::string extrasPath = siblingPath(dir, parts, kProjectSuffix, ".json");
  const std::string extrasText = extras.empty() ? std::string() : extras.dump(2) + "\n";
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
      if (!presentFile(dd, "the dataset description"))
      {
        if (!isUtf8(options.datasetName))
        {
          throw Error(dd.string(), 0, 0, "the dataset name is not UTF-8 text");
        }
        nlohmann::ordered_json d;
        d["Name"] = options.datasetName;
        d["BIDSVersion"] = "1.9.0";
        // <dataset>/derivatives/<pipeline>/: a derivative dataset (BIDS: DatasetType and
        // GeneratedBy), else raw
        const bool derivative = !root.empty() && root.parent_path().filename() == "derivatives";
        d["DatasetType"] = derivative ? "derivative" : "raw";
        if (derivative)
        {
          d["GeneratedBy"] = nlohmann::ordered_json::array({ { { "Name", "IMUMotionCapture" },
            { "Description", "ParaView plugin for inertial motion capture" } } });
        }
        descriptionPath = dd.string();
        descriptionText = d.dump(2) + "\n";
      }
      if (!extras.empty())
      {
        // the validator skips what .bidsignore lists: the project's metadata files
        const fs::path ignore = (root.empty() ? fs::path(".") : root) / ".bidsignore";
        const std::string pattern = std::string("*_") + kProjectSuffix + ".json";
        std::string have;
        if (presentFile(ignore, "the .bidsignore file"))
        {
          have = readWholeFile(ignore.string(), kMaxSidecarBytes);
        }
        bool listed = false;
        for (std::string_view line : splitLines(have))
        {
          listed = listed || trimView(line) == pattern;
        }
        if (!listed)
        {
          ignorePath = ignore.string();
          ignoreText = have + (have.empty() || have.back() == '\n' ? "" : "\n") + pattern + "\n";
        }
      }
    }
  }

  checkNoLinksBelowRoot(dir, motionTsvPath);
  try
  {
    if (!dir.empty())
    {
      fs::create_directories(dir);
    }
  }
  catch (const fs::filesystem_error& e)
  {
    throw Error(
      motionTsvPath, 0, 0, std::string("cannot create the folder: ") + e.code().message());
  }
  checkNoLinksBelowRoot(dir, motionTsvPath);

  // Every file under a temporary name, renamed into place together at the end:
  // a failure (disk full, file-size limit) leaves the previous dataset as it was.
  OutFile channelsOut(channelsPath);
  channelsOut.write(channelsText);
  OutFile jsonOut(jsonPath);
  jsonOut.write(jsonText);
  std::unique_ptr<OutFile> descriptionOut, extrasOut, ignoreOut;
  if (!descriptionPath.empty())
  {
    descriptionOut = std::make_unique<OutFile>(descriptionPath);
    descriptionOut->write(descriptionText);
  }
  if (!extrasText.empty())
  {
    extrasOut = std::make_unique<OutFile>(extrasPath);
    extrasOut->write(extrasText);
  }
  if (!ignorePath.empty())
  {
    ignoreOut = std::make_unique<OutFile>(ignorePath);
    ignoreOut->write(ignoreText);
  }
  // motion.tsv (no header row, as the specification requires)
  OutFile motionOut(motionTsvPath);
  {
    std::string line;
    char buf[64];
    const int digits = std::clamp(options.significantDigits, 0, 17);
    auto put = [&](double v, bool exact)
    {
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
      motionOut.write(line);
    }
  }
  std::vector<io::AtomicFile*> all = { motionOut.file.get(), channelsOut.file.get(),
    jsonOut.file.get() };
  for (auto* f : { descriptionOut.get(), extrasOut.get(), ignoreOut.get() })
  {
    if (f)
    {
      all.push_back(f->file.get());
    }
  }
  try
  {
    io::AtomicFile::commitAll(all);
  }
  catch (const io::FileError& e)
  {
    throw Error(e.path(), 0, 0, e.message());
  }
  if (extrasText.empty())
  {
    std::error_code ec; // a recording written over with no project metadata: none left behind
    fs::remove(extrasPath, ec);
  }
}

bool isBidsMotionSidecarKey(const std::string& key)
{
  return key == "SamplingFrequency" || key == "RecordingType" || key == "SoftwareFilters" ||
    bidsMotionKey(key) != SidecarKey::None;
}

std::string projectMetadataPath(const std::string& motionPath)
{
  std::string suffix, extension;
  const Parts parts = splitName(motionPath, suffix, extension);
  return siblingPath(fs::path(motionPath).parent_path(), parts, kProjectSuffix, ".json");
}

void listInBidsIgnore(const std::string& datasetRoot, const std::string& pattern)
{
  const fs::path ignore = fs::path(datasetRoot.empty() ? "." : datasetRoot) / ".bidsignore";
  std::string have;
  if (presentFile(ignore, "the .bidsignore file"))
  {
    have = readWholeFile(ignore.string(), kMaxSidecarBytes);
  }
  for (std::string_view line : splitLines(have))
  {
    if (trimView(line) == pattern)
    {
      return;
    }
  }
  try
  {
    io::AtomicFile out(ignore.string());
    out.write(have + (have.empty() || have.back() == '\n' ? "" : "\n") + pattern + "\n");
    io::AtomicFile::commitAll({ &out });
  }
  catch (const io::FileError& e)
  {
    throw Error(e.path(), 0, 0, e.message());
  }
}

} // namespace bids
} // namespace imu
