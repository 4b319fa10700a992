// SPDX-License-Identifier: BSD-3-Clause
// The C3D reader (imu/io/C3D.h). Written by hand: no packaged library reads C3D.
#include "imu/io/C3D.h"

#include "imu/base/Text.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>

namespace imu
{
namespace c3d
{

namespace
{
constexpr std::size_t kBlock = 512;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string upper(std::string s)
{
  for (char& c : s)
  {
    if (c >= 'a' && c <= 'z')
    {
      c = static_cast<char>(c - 'a' + 'A');
    }
  }
  return s;
}

std::string trimmed(const std::string& s)
{
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\0' || s[b] == '\t'))
  {
    ++b;
  }
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\0' || s[e - 1] == '\t'))
  {
    --e;
  }
  return s.substr(b, e - b);
}

/// Bounds-checked access to the file's bytes in its processor's number format.
class Bytes
{
public:
  Bytes(const std::vector<unsigned char>& b, const std::string& name)
    : B(b)
    , Name(name)
  {
  }
  Processor processor = Processor::Intel;

  void need(std::size_t at, std::size_t n, const std::string& where) const
  {
    if (at > B.size() || n > B.size() - at)
    {
      throw Error(Name, where,
        "the file ends at byte " + std::to_string(B.size()) + ", " + std::to_string(n) +
          " bytes are needed at byte " + std::to_string(at) + " (truncated file?)");
    }
  }
  unsigned char u8(std::size_t at, const std::string& where) const
  {
    need(at, 1, where);
    return B[at];
  }
  std::int8_t i8(std::size_t at, const std::string& where) const
  {
    return static_cast<std::int8_t>(u8(at, where));
  }
  std::uint16_t u16(std::size_t at, const std::string& where) const
  {
    need(at, 2, where);
    if (processor == Processor::MIPS)
    {
      return static_cast<std::uint16_t>((B[at] << 8) | B[at + 1]);
    }
    return static_cast<std::uint16_t>(B[at] | (B[at + 1] << 8));
  }
  std::int16_t i16(std::size_t at, const std::string& where) const
  {
    return static_cast<std::int16_t>(u16(at, where));
  }
  float f32(std::size_t at, const std::string& where) const
  {
    need(at, 4, where);
    std::uint32_t u = 0;
    if (processor == Processor::MIPS)
    {
      u = (std::uint32_t(B[at]) << 24) | (std::uint32_t(B[at + 1]) << 16) |
        (std::uint32_t(B[at + 2]) << 8) | B[at + 3];
    }
    else if (processor == Processor::DEC)
    {
      // VAX F: the two 16-bit words swapped against IEEE, exponent bias 128 and a
      // hidden bit of 0.5: a factor 4 against the IEEE reading.
      u = (std::uint32_t(B[at + 1]) << 24) | (std::uint32_t(B[at]) << 16) |
        (std::uint32_t(B[at + 3]) << 8) | B[at + 2];
    }
    else
    {
      u = (std::uint32_t(B[at + 3]) << 24) | (std::uint32_t(B[at + 2]) << 16) |
        (std::uint32_t(B[at + 1]) << 8) | B[at];
    }
    float f;
    std::memcpy(&f, &u, 4);
    if (processor == Processor::DEC)
    {
      f = f / 4.0f;
    }
    return f;
  }
  std::string chars(std::size_t at, std::size_t n, const std::string& where) const
  {
    need(at, n, where);
    return std::string(reinterpret_cast<const char*>(B.data() + at), n);
  }
  std::size_t size() const { return B.size(); }

private:
  const std::vector<unsigned char>& B;
  const std::string& Name;
};

// `limit`: where the parameters must end at the latest (the declared section, or the
// data start when that lies further: writers often give too small a block count).
void readParameters(Bytes& in, std::size_t start, std::size_t blocks, std::size_t limit, File& f,
  const std::string& name)
{
  const std::size_t declaredEnd = start + blocks * kBlock;
  in.need(start, blocks * kBlock,
    "parameter section (" + std::to_string(blocks) + " blocks from block " +
      std::to_string(start / kBlock + 1) + ")");
  const std::size_t end = std::max(declaredEnd, std::min(limit, in.size()));
  std::size_t reached = 0; // the furthest byte an entry used
  std::vector<std::string> repaired;
  std::map<int, std::string> groupNames;
  struct Pending
  {
    int group;
    std::string name;
    Parameter p;
    std::size_t at;
  };
  std::vector<Pending> pending;
  std::size_t pos = start + 4;
  while (pos + 2 <= end)
  {
    const int len = std::abs(static_cast<int>(in.i8(pos, "parameter section")));
    if (len == 0)
    {
      break;
    }
    const int id = in.i8(pos + 1, "parameter section");
    const std::string where = "parameter entry at byte " + std::to_string(pos);
    if (pos + 2 + len + 2 > end)
    {
      throw Error(name, where, "its name runs past the end of the parameter section");
    }
    const std::string pname =
      upper(trimmed(in.chars(pos + 2, static_cast<std::size_t>(len), where)));
    const std::size_t offAt = pos + 2 + static_cast<std::size_t>(len);
    const int offset = in.i16(offAt, where);
    std::size_t q = offAt + 2;
    std::size_t natural = 0;
    if (id < 0)
    {
      groupNames[-id] = pname;
    }
    else if (id > 0)
    {
      Pending e;
      e.group = id;
      e.name = pname;
      e.at = pos;
      e.p.type = in.i8(q, where);
      const int nd = in.u8(q + 1, where);
      q += 2;
      std::size_t count = 1;
      for (int d = 0; d < nd; ++d)
      {
        e.p.dimensions.push_back(in.u8(q + static_cast<std::size_t>(d), where));
        count *= static_cast<std::size_t>(e.p.dimensions.back());
      }
      q += static_cast<std::size_t>(nd);
      const int t = e.p.type;
      if (t != -1 && t != 1 && t != 2 && t != 4)
      {
        throw Error(name, "parameter " + pname,
          "data type " + std::to_string(t) +
            " is none of -1 (char), 1 (byte), 2 (int16), 4 (float)");
      }
      const std::size_t bytes = count * static_cast<std::size_t>(std::abs(t));
      if (q + bytes > end)
      {
        throw Error(name, "parameter " + pname,
          "its " + std::to_string(bytes) +
            " bytes of data run past the end of the parameter section (byte " +
            std::to_string(end) + ")");
      }
      if (t == -1)
      {
        const std::size_t width = nd > 0 ? static_cast<std::size_t>(e.p.dimensions[0]) : 1;
        const std::size_t n = width > 0 ? count / width : 0;
        for (std::size_t k = 0; k < n; ++k)
        {
          e.p.strings.push_back(trimmed(in.chars(q + k * width, width, where)));
        }
        if (nd == 0)
        {
          e.p.strings.push_back(trimmed(in.chars(q, 1, where)));
        }
      }
      else
      {
        for (std::size_t k = 0; k < count; ++k)
        {
          const std::size_t a = q + k * static_cast<std::size_t>(std::abs(t));
          e.p.numbers.push_back(t == 1 ? double(in.u8(a, where))
              : t == 2                 ? double(in.i16(a, where))
                                       : double(in.f32(a, where)));
        }
      }
      q += bytes;
      const std::size_t dl = q < end ? in.u8(q, where) : 0;
      if (q + 1 + dl <= end)
      {
        e.p.description = trimmed(in.chars(q + 1, dl, where));
      }
      // where the next entry starts by the definition: right after the description
      natural = q + 1 + dl;
      pending.push_back(std::move(e));
    }
    else
    {
      const std::size_t dl = q < end ? in.u8(q, where) : 0;
      natural = q + 1 + dl;
    }
    reached = std::max(reached, std::min(natural, end));
    if (offset == 0)
    {
      break;
    }
    const long long next = static_cast<long long>(offAt) + offset;
    if (next <= static_cast<long long>(pos) || next >= static_cast<long long>(end))
    {
      if (next == static_cast<long long>(end))
      {
        break;
      }
      // A broken link (seen in files of real writers, e.g. one entry's offset stored
      // byte-swapped): go on where the entry's own content ends, and say so.
      if (natural > pos && natural + 2 <= end)
      {
        repaired.push_back(pname + " (offset " + std::to_string(offset) + ")");
        pos = natural;
        continue;
      }
      throw Error(name, where,
        "its offset to the next entry (" + std::to_string(offset) + ") points " +
          (next <= static_cast<long long>(pos) ? "backwards" : "past the parameter section"));
    }
    pos = static_cast<std::size_t>(next);
  }
  if (reached > declaredEnd)
  {
    f.notes.push_back("the parameters run past the " + std::to_string(blocks) +
      " blocks the section header declares (to byte " + std::to_string(reached) +
      "): read up to the data start");
  }
  for (const auto& r : repaired)
  {
    f.notes.push_back("parameter entry " + r +
      ": its link to the next entry points outside the section; continued after its description");
  }
  for (auto& e : pending)
  {
    auto g = groupNames.find(e.group);
    const std::string group = g != groupNames.end() ? g->second : "GROUP" + std::to_string(e.group);
    f.parameters[group][e.name] = std::move(e.p);
  }
}

double number(const File& f, const std::string& g, const std::string& n, double fallback)
{
  const Parameter* p = f.find(g, n);
  return p && !p->numbers.empty() ? p->numbers.front() : fallback;
}

/// A count or block number: a 16-bit integer read as unsigned (counts above 32767 are
/// stored so), a float or byte as it is; anything negative, fractional, not finite or
/// above `limit` is an error naming the parameter.
std::size_t count(const File& f, const std::string& g, const std::string& n, double fallback,
  const std::string& file, double limit)
{
  const Parameter* p = f.find(g, n);
  double v = p && !p->numbers.empty() ? p->numbers.front() : fallback;
  if (p && p->type == 2 && v < 0)
  {
    v += 65536.0;
  }
  if (!std::isfinite(v) || v < 0.0 || v > limit || std::abs(v - std::round(v)) > 1e-6)
  {
    throw Error(file, "parameter " + g + ":" + n,
      "the value " + text::number(v, 10) + " is not a whole number from 0 to " +
        text::number(limit, 10));
  }
  return static_cast<std::size_t>(std::llround(v));
}

std::vector<std::string> strings(const File& f, const std::string& g, const std::string& base)
{
  std::vector<std::string> out;
  if (const Parameter* p = f.find(g, base))
  {
    out = p->strings;
  }
  for (int k = 2; k < 100; ++k) // LABELS2, LABELS3, ... for more than 255 entries
  {
    const Parameter* p = f.find(g, base + std::to_string(k));
    if (!p)
    {
      break;
    }
    out.insert(out.end(), p->strings.begin(), p->strings.end());
  }
  return out;
}

double unitFactor(const std::string& units, bool& known)
{
  const std::string u = trimmed(units);
  known = true;
  if (u == "mm" || u.empty())
  {
    known = !u.empty();
    return 0.001;
  }
  if (u == "cm")
  {
    return 0.01;
  }
  if (u == "m")
  {
    return 1.0;
  }
  // Spelled out, in either spelling, and cut to the parameter's width (Peak Performance
  // writes "mete"): at least three letters of one of the names.
  std::string l;
  for (char c : u)
  {
    l += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  const std::pair<const char*, double> names[] = { { "meters", 1.0 }, { "metres", 1.0 },
    { "millimeters", 0.001 }, { "millimetres", 0.001 }, { "centimeters", 0.01 },
    { "centimetres", 0.01 } };
  if (l.size() >= 3)
  {
    for (const auto& n : names)
    {
      if (std::string(n.first).compare(0, l.size(), l) == 0)
      {
        return n.second;
      }
    }
  }
  known = false;
  return 0.001;
}
} // namespace

Error::Error(const std::string& file, const std::string& where, const std::string& message)
  : imu::Error(file + ": " + where + ": " + message, file, 0, 0, where + ": " + message)
{
}

const Parameter* File::find(const std::string& group, const std::string& name) const
{
  auto g = parameters.find(group);
  if (g == parameters.end())
  {
    return nullptr;
  }
  auto p = g->second.find(name);
  return p == g->second.end() ? nullptr : &p->second;
}

File read(const std::string& path)
{
  std::ifstream s(path, std::ios::binary);
  if (!s)
  {
    throw Error(path, "file", "cannot be opened");
  }
  std::vector<unsigned char> bytes(
    (std::istreambuf_iterator<char>(s)), std::istreambuf_iterator<char>());
  return parse(bytes, path);
}

File parse(const std::vector<unsigned char>& bytes, const std::string& name)
{
  File f;
  Bytes in(bytes, name);
  if (bytes.size() < kBlock)
  {
    throw Error(name, "header",
      "the file has " + std::to_string(bytes.size()) + " bytes, less than the 512-byte header");
  }
  if (bytes[1] != 0x50)
  {
    throw Error(
      name, "header", "byte 2 is " + std::to_string(bytes[1]) + ", not 80 (0x50): not a C3D file");
  }
  const std::size_t paramBlock = bytes[0];
  if (paramBlock < 2)
  {
    throw Error(name, "header",
      "the parameter section is said to start at block " + std::to_string(paramBlock) +
        " (at least 2)");
  }
  const std::size_t pstart = (paramBlock - 1) * kBlock;
  in.need(pstart, 4, "parameter section header (block " + std::to_string(paramBlock) + ")");
  const int proc = bytes[pstart + 3];
  if (proc != 84 && proc != 85 && proc != 86)
  {
    throw Error(name, "parameter section header",
      "processor type " + std::to_string(proc) + " is none of 84 (Intel), 85 (DEC), 86 (MIPS)");
  }
  f.processor = static_cast<Processor>(proc);
  in.processor = f.processor;
  const std::size_t pblocks = bytes[pstart + 2];
  if (pblocks == 0)
  {
    throw Error(name, "parameter section header", "it says the section has 0 blocks");
  }
  {
    // the data start (header word 9) bounds the parameters when it lies after them
    const std::size_t ds = in.u16(16, "header");
    const std::size_t limit = ds > paramBlock ? (ds - 1) * kBlock : 0;
    readParameters(in, pstart, pblocks, limit, f, name);
  }

  // Header words (1-based word k at byte 2(k - 1)).
  const std::size_t hPoints = in.u16(2, "header");
  const std::size_t hAnalogTotal = in.u16(4, "header");
  const std::size_t hFirst = in.u16(6, "header");
  const std::size_t hLast = in.u16(8, "header");
  const double hScale = in.f32(12, "header");
  const std::size_t hDataStart = in.u16(16, "header");
  const std::size_t hAnalogPerFrame = in.u16(18, "header");
  const double hRate = in.f32(20, "header");

  const std::size_t used = count(f, "POINT", "USED", double(hPoints), name, 65535.0);
  if (used != hPoints)
  {
    throw Error(name, "parameter POINT:USED",
      std::to_string(used) + " points, the header says " + std::to_string(hPoints));
  }
  const double scale = number(f, "POINT", "SCALE", hScale);
  f.floatData = scale < 0.0;
  f.pointScale = std::abs(scale);
  f.pointRate = number(f, "POINT", "RATE", hRate);
  if (!(f.pointRate > 0.0) || !std::isfinite(f.pointRate))
  {
    throw Error(name, "parameter POINT:RATE",
      "the frame rate " + text::number(f.pointRate) + " Hz is not positive");
  }
  f.firstFrame = hFirst;
  // Frame count: the header's range; TRIAL:ACTUAL_*_FIELD (two 16-bit words each) when it
  // overflows 65535; POINT:FRAMES must agree.
  std::size_t frames = hLast >= hFirst ? hLast - hFirst + 1 : 0;
  if (const Parameter* a = f.find("TRIAL", "ACTUAL_START_FIELD"))
  {
    const Parameter* b = f.find("TRIAL", "ACTUAL_END_FIELD");
    // two 16-bit integers each (the definition); other types are not these fields
    if (b && a->type == 2 && b->type == 2 && a->numbers.size() >= 2 && b->numbers.size() >= 2)
    {
      auto word = [](double v)
      { return static_cast<std::size_t>(static_cast<std::uint16_t>(static_cast<int>(v))); };
      const std::size_t s0 = word(a->numbers[0]) | (word(a->numbers[1]) << 16);
      const std::size_t s1 = word(b->numbers[0]) | (word(b->numbers[1]) << 16);
      if (s1 >= s0 && s1 - s0 + 1 > frames)
      {
        f.firstFrame = s0;
        frames = s1 - s0 + 1;
      }
    }
  }
  if (f.find("POINT", "FRAMES") && frames <= 65535)
  {
    const std::size_t v = count(f, "POINT", "FRAMES", 0.0, name, 4294967295.0);
    if (v != frames)
    {
      throw Error(name, "parameter POINT:FRAMES",
        std::to_string(v) + " frames, the header's range " + std::to_string(hFirst) + ".." +
          std::to_string(hLast) + " holds " + std::to_string(frames));
    }
  }

  // Labels.
  f.labels = strings(f, "POINT", "LABELS");
  if (f.labels.size() < used)
  {
    throw Error(name, "parameter POINT:LABELS",
      std::to_string(f.labels.size()) + " labels for " + std::to_string(used) + " points");
  }
  f.labels.resize(used);
  f.descriptions = strings(f, "POINT", "DESCRIPTIONS");
  f.descriptions.resize(used);
  {
    std::set<std::string> seen;
    for (std::size_t p = 0; p < used; ++p)
    {
      std::string& l = f.labels[p];
      if (l.empty())
      {
        l = "point" + std::to_string(p + 1);
        f.notes.push_back("point " + std::to_string(p + 1) + " has no label: named " + l);
      }
      if (!seen.insert(l).second)
      {
        std::string alt;
        for (int k = 2;; ++k)
        {
          alt = l + "_" + std::to_string(k);
          if (seen.insert(alt).second)
          {
            break;
          }
        }
        f.notes.push_back(
          "point " + std::to_string(p + 1) + "'s label " + l + " repeats: named " + alt);
        l = alt;
      }
    }
  }
  const Parameter* units = f.find("POINT", "UNITS");
  f.pointUnits = units && !units->strings.empty() ? units->strings.front() : "mm";
  bool knownUnit = true;
  f.unitToMetre = unitFactor(f.pointUnits, knownUnit);
  if (!knownUnit)
  {
    if (!units || units->strings.empty() || units->strings.front().empty())
    {
      f.notes.push_back("POINT:UNITS missing: millimetres assumed");
    }
    else
    {
      throw Error(name, "parameter POINT:UNITS",
        "unit '" + text::printable(f.pointUnits) + "' is none of mm, cm, m");
    }
  }

  // Analog.
  const std::size_t channels = count(f, "ANALOG", "USED", 0.0, name, 65535.0);
  std::string analogMismatch;
  std::size_t perFrame = 0;
  if (channels > 0)
  {
    const double arate = number(f, "ANALOG", "RATE", f.pointRate * double(hAnalogPerFrame));
    const double ratio = arate / f.pointRate;
    perFrame = std::isfinite(ratio) && ratio >= 0.5 && ratio <= 65535.0
      ? static_cast<std::size_t>(std::lround(ratio))
      : 0;
    if (perFrame == 0 || std::abs(ratio - double(perFrame)) > 1e-6 * ratio)
    {
      throw Error(name, "parameter ANALOG:RATE",
        text::number(arate) + " Hz is not a whole multiple of POINT:RATE " +
          text::number(f.pointRate) + " Hz");
    }
    if (hAnalogTotal != channels * perFrame)
    {
      // Some writers store the channel count here; the parameters decide if the data
      // section holds them (checked with the file size below), else this is the fault.
      analogMismatch = "word 3 says " + std::to_string(hAnalogTotal) +
        " analog samples per frame, ANALOG:USED x RATE ratio gives " + std::to_string(channels) +
        " x " + std::to_string(perFrame);
    }
    f.analogRate = arate;
    f.analogPerFrame = perFrame;
    f.analogLabels = strings(f, "ANALOG", "LABELS");
    if (f.analogLabels.size() < channels)
    {
      throw Error(name, "parameter ANALOG:LABELS",
        std::to_string(f.analogLabels.size()) + " labels for " + std::to_string(channels) +
          " channels");
    }
    f.analogLabels.resize(channels);
    f.analogUnits = strings(f, "ANALOG", "UNITS");
    f.analogUnits.resize(channels);
    f.analogDescriptions = strings(f, "ANALOG", "DESCRIPTIONS");
    f.analogDescriptions.resize(channels);
  }
  else if (hAnalogTotal != 0)
  {
    throw Error(name, "header",
      "word 3 says " + std::to_string(hAnalogTotal) + " analog samples per frame, ANALOG:USED 0");
  }

  // Data.
  std::size_t dataBlock = count(f, "POINT", "DATA_START", double(hDataStart), name, 65535.0);
  if (dataBlock < 2 && hDataStart >= 2)
  {
    f.notes.push_back("POINT:DATA_START is " + std::to_string(dataBlock) +
      ": the header's data start (block " + std::to_string(hDataStart) + ") used");
    dataBlock = hDataStart;
  }
  if (dataBlock < 2)
  {
    throw Error(
      name, "parameter POINT:DATA_START", "block " + std::to_string(dataBlock) + " (at least 2)");
  }
  const std::size_t dstart = (dataBlock - 1) * kBlock;
  const std::size_t word = f.floatData ? 4 : 2;
  const std::size_t frameBytes = (used * 4 + channels * perFrame) * word;
  if (frameBytes == 0 && frames > 0)
  {
    throw Error(name, "header",
      "the file holds neither 3D points nor analog channels (POINT:USED and ANALOG:USED 0)");
  }
  if (frameBytes > 0 && (dstart > bytes.size() || (bytes.size() - dstart) / frameBytes < frames))
  {
    if (!analogMismatch.empty())
    {
      throw Error(name, "header", analogMismatch);
    }
    const std::size_t have = dstart > bytes.size() ? 0 : (bytes.size() - dstart) / frameBytes;
    throw Error(name, "data section",
      "the header's " + std::to_string(frames) + " frames need " +
        std::to_string(frames * frameBytes) + " bytes from block " + std::to_string(dataBlock) +
        ", the file holds " + std::to_string(have) +
        " whole frames (truncated, or the frame counts disagree)");
  }
  if (!analogMismatch.empty())
  {
    f.notes.push_back("header " + analogMismatch + ": the data section holds the latter");
  }
  f.frames = frames;
  f.points.assign(frames * used * 3, kNaN);
  f.residuals.assign(frames * used, kNaN);
  std::vector<double> aScale(channels, 1.0), aOffset(channels, 0.0);
  const double gen = number(f, "ANALOG", "GEN_SCALE", 1.0);
  bool unsignedAnalog = false;
  if (channels > 0)
  {
    if (const Parameter* p = f.find("ANALOG", "SCALE"))
    {
      for (std::size_t c = 0; c < channels && c < p->numbers.size(); ++c)
      {
        aScale[c] = p->numbers[c];
      }
    }
    if (const Parameter* p = f.find("ANALOG", "OFFSET"))
    {
      for (std::size_t c = 0; c < channels && c < p->numbers.size(); ++c)
      {
        aOffset[c] = p->numbers[c];
      }
    }
    if (const Parameter* p = f.find("ANALOG", "FORMAT"))
    {
      unsignedAnalog = !p->strings.empty() && upper(p->strings.front()) == "UNSIGNED";
    }
    f.analog.assign(frames * perFrame * channels, kNaN);
  }
  const double toM = f.unitToMetre;
  std::size_t badPoints = 0, badAnalog = 0;
  for (std::size_t k = 0; k < frames; ++k)
  {
    std::size_t at = dstart + k * frameBytes;
    const std::string where = "frame " + std::to_string(f.firstFrame + k);
    for (std::size_t p = 0; p < used; ++p)
    {
      double xyz[3];
      double fourth;
      if (f.floatData)
      {
        for (int c = 0; c < 3; ++c)
        {
          xyz[c] = in.f32(at + 4 * static_cast<std::size_t>(c), where);
        }
        fourth = in.f32(at + 12, where);
      }
      else
      {
        for (int c = 0; c < 3; ++c)
        {
          xyz[c] = double(in.i16(at + 2 * static_cast<std::size_t>(c), where)) * f.pointScale;
        }
        fourth = in.i16(at + 6, where);
      }
      at += 4 * word;
      // The fourth word as an integer: negative = not seen.
      const double w = std::isfinite(fourth) ? std::trunc(fourth) : -1.0;
      if (w < 0.0)
      {
        continue;
      }
      const int iw = static_cast<int>(std::min(w, 65535.0));
      if (!std::isfinite(xyz[0] * toM) || !std::isfinite(xyz[1] * toM) ||
        !std::isfinite(xyz[2] * toM))
      {
        ++badPoints; // stored as an infinity or NaN, or scaled past the double range
        continue;
      }
      for (int c = 0; c < 3; ++c)
      {
        f.points[(k * used + p) * 3 + static_cast<std::size_t>(c)] = xyz[c] * toM;
      }
      f.residuals[k * used + p] = double(iw & 0xFF) * f.pointScale;
    }
    for (std::size_t s = 0; s < perFrame; ++s)
    {
      for (std::size_t c = 0; c < channels; ++c)
      {
        double raw;
        if (f.floatData)
        {
          raw = in.f32(at, where);
        }
        else
        {
          raw = unsignedAnalog ? double(in.u16(at, where)) : double(in.i16(at, where));
        }
        at += word;
        const double v = (raw - aOffset[c]) * aScale[c] * gen;
        if (std::isfinite(v))
        {
          f.analog[(k * perFrame + s) * channels + c] = v;
        }
        else
        {
          ++badAnalog;
        }
      }
    }
  }

  if (badPoints > 0)
  {
    f.notes.push_back(std::to_string(badPoints) +
      " point samples are not finite numbers in the file (or past the double range after "
      "POINT:SCALE): read as not seen");
  }
  if (badAnalog > 0)
  {
    f.notes.push_back(
      std::to_string(badAnalog) + " analog samples are not finite after scaling: read as missing");
  }
  // Events: the EVENT group, else the header's.
  if (const Parameter* times = f.find("EVENT", "TIMES"))
  {
    const std::size_t n =
      count(f, "EVENT", "USED", double(times->numbers.size() / 2), name, 65535.0);
    if (times->numbers.size() < 2 * n)
    {
      throw Error(name, "parameter EVENT:TIMES",
        std::to_string(times->numbers.size()) + " numbers for " + std::to_string(n) +
          " events (2 each)");
    }
    const std::vector<std::string> ctx = strings(f, "EVENT", "CONTEXTS");
    const std::vector<std::string> lab = strings(f, "EVENT", "LABELS");
    const std::vector<std::string> des = strings(f, "EVENT", "DESCRIPTIONS");
    for (std::size_t e = 0; e < n; ++e)
    {
      Event ev;
      ev.time = times->numbers[2 * e] * 60.0 + times->numbers[2 * e + 1];
      ev.context = e < ctx.size() ? ctx[e] : "";
      ev.label = e < lab.size() ? lab[e] : "";
      ev.description = e < des.size() ? des[e] : "";
      f.events.push_back(ev);
    }
  }
  else if (in.u16(298, "header") == 12345)
  {
    const std::size_t n = std::min<std::size_t>(in.u16(300, "header"), 18);
    for (std::size_t e = 0; e < n; ++e)
    {
      Event ev;
      ev.time = in.f32(304 + 4 * e, "header events");
      ev.label = trimmed(in.chars(396 + 4 * e, 4, "header events"));
      f.events.push_back(ev);
    }
  }
  return f;
}

SignalTable markerTable(const File& f)
{
  SignalTable t;
  t.samplingFrequency = f.pointRate;
  t.time.resize(f.frames);
  for (std::size_t k = 0; k < f.frames; ++k)
  {
    t.time[k] = (double(f.firstFrame) + double(k) - 1.0) / f.pointRate; // frame 1 at 0 s
  }
  const std::size_t n = f.labels.size();
  for (std::size_t p = 0; p < n; ++p)
  {
    Signal& s = t.addSignal(f.labels[p], "POS", "m", { "x", "y", "z" });
    long long missing = 0;
    for (std::size_t k = 0; k < f.frames; ++k)
    {
      for (int c = 0; c < 3; ++c)
      {
        s.at(k, c) = f.point(k, p, c);
      }
      missing += std::isnan(s.at(k, 0)) ? 1 : 0;
    }
    if (missing > 0)
    {
      t.missingPerChannel[s.name()] = missing;
    }
  }
  t.metadata["SamplingFrequency"] = text::shortest(f.pointRate);
  t.metadata["C3DFirstFrame"] = std::to_string(f.firstFrame);
  t.metadata["C3DPointUnits"] = f.pointUnits;
  t.metadata["C3DProcessor"] = f.processor == Processor::Intel ? "Intel"
    : f.processor == Processor::DEC                            ? "DEC"
                                                               : "MIPS";
  t.metadata["C3DStorage"] = f.floatData ? "float" : "integer";
  // the subject measures a model needs (Vicon Nexus: LLEGLENGTH, RKNEEWIDTH, ... in mm)
  if (auto g = f.parameters.find("PROCESSING"); g != f.parameters.end())
  {
    for (const auto& kv : g->second)
    {
      if (kv.second.numbers.size() == 1 && std::isfinite(kv.second.numbers[0]))
      {
        t.metadata["C3D:PROCESSING:" + kv.first] = text::shortest(kv.second.numbers[0]);
      }
    }
  }
  if (f.analogRate > 0.0)
  {
    t.metadata["C3DAnalogRate"] = text::shortest(f.analogRate);
  }
  std::string ev;
  for (const Event& e : f.events)
  {
    ev += (ev.empty() ? "" : ";") + e.context + "|" + e.label + "|" + text::shortest(e.time);
  }
  if (!ev.empty())
  {
    t.metadata["C3DEvents"] = ev;
  }
  std::string notes;
  for (const auto& x : f.notes)
  {
    notes += (notes.empty() ? "" : "; ") + x;
  }
  if (!notes.empty())
  {
    t.metadata["C3DNotes"] = notes;
  }
  return t;
}

SignalTable analogTable(const File& f)
{
  SignalTable t;
  if (f.analogRate <= 0.0 || f.analogLabels.empty())
  {
    return t;
  }
  const std::size_t ch = f.analogLabels.size();
  const std::size_t rows = f.frames * f.analogPerFrame;
  t.samplingFrequency = f.analogRate;
  t.time.resize(rows);
  const double t0 = (double(f.firstFrame) - 1.0) / f.pointRate;
  for (std::size_t i = 0; i < rows; ++i)
  {
    t.time[i] = t0 + double(i) / f.analogRate;
  }
  std::set<std::string> seen;
  for (std::size_t c = 0; c < ch; ++c)
  {
    std::string label =
      f.analogLabels[c].empty() ? "analog" + std::to_string(c + 1) : f.analogLabels[c];
    for (int k = 2; !seen.insert(label).second; ++k)
    {
      label = f.analogLabels[c] + "_" + std::to_string(k);
    }
    Signal& s = t.addSignal(label, "MISC", f.analogUnits[c], { "" });
    for (std::size_t i = 0; i < rows; ++i)
    {
      s.values[i] = f.analog[i * ch + c];
    }
  }
  t.metadata["SamplingFrequency"] = text::shortest(f.analogRate);
  return t;
}

} // namespace c3d
} // namespace imu
