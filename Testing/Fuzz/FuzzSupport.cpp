// SPDX-License-Identifier: BSD-3-Clause
// Testing/Fuzz/FuzzSupport.h: parts, scratch files, checks, randomness.
#include "FuzzSupport.h"
#include "FuzzTarget.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <unistd.h>

namespace fs = std::filesystem;

namespace imu
{
namespace fuzz
{

[[noreturn]] void fail(const std::string& message)
{
  std::fprintf(stderr, "\n==imu-fuzz== PROPERTY FAILED: %s\n", message.c_str());
  std::fflush(stderr);
  std::abort();
}

bool verbose()
{
  static const bool on = std::getenv("IMU_FUZZ_VERBOSE") != nullptr;
  return on;
}

void note(const std::string& text)
{
  if (verbose())
  {
    std::fprintf(stderr, "  -> %s\n", text.c_str());
  }
}

bool allowed(const char* id)
{
  static const std::string list = []
  {
    const char* v = std::getenv("IMU_FUZZ_ALLOW");
    return "," + std::string(v ? v : "") + ",";
  }();
  return list.find("," + std::string(id) + ",") != std::string::npos;
}

const std::string PartSeparator = "\n@@imu-part@@\n";

std::vector<std::string> splitParts(const std::string& text)
{
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true)
  {
    const std::size_t at = text.find(PartSeparator, start);
    if (at == std::string::npos)
    {
      parts.push_back(text.substr(start));
      break;
    }
    parts.push_back(text.substr(start, at - start));
    start = at + PartSeparator.size();
  }
  return parts;
}

std::vector<std::string> splitParts(const std::uint8_t* data, std::size_t size)
{
  return splitParts(std::string(reinterpret_cast<const char*>(data), size));
}

std::string joinParts(const std::vector<std::string>& parts)
{
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i)
  {
    if (i > 0)
    {
      out += PartSeparator;
    }
    out += parts[i];
  }
  return out;
}

namespace
{
struct Scratch
{
  std::string Dir;
  Scratch()
  {
    std::error_code ec;
    fs::path base =
      fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path(ec);
    if (const char* t = std::getenv("IMU_FUZZ_SCRATCH"))
    {
      base = t;
    }
    const fs::path dir = base / ("imu-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(dir, ec);
    fs::create_directories(dir, ec);
    if (ec)
    {
      fail("cannot create the scratch folder " + dir.string() + ": " + ec.message());
    }
    this->Dir = dir.string();
  }
  ~Scratch()
  {
    std::error_code ec;
    fs::remove_all(this->Dir, ec);
  }
};

Scratch& scratch()
{
  static Scratch s;
  return s;
}

ByteMutator TheByteMutator = nullptr;
}

const std::string& scratchDir()
{
  return scratch().Dir;
}

std::string writeScratchFile(const std::string& relative, const std::string& bytes)
{
  const fs::path p = fs::path(scratchDir()) / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out)
  {
    fail("cannot write the scratch file " + p.string());
  }
  return p.string();
}

void clearScratch()
{
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(scratchDir(), ec))
  {
    fs::remove_all(entry.path(), ec);
  }
}

std::uint64_t Rng::next()
{
  std::uint64_t z = (this->State += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

const std::vector<std::string>& edgeNumbers()
{
  static const std::vector<std::string> v = { "0", "-0", "0.0", "-0.0", "1", "-1", "2", "3", "16",
    "17", "255", "256", "65535", "65536", "2147483647", "2147483648", "-2147483649", "4294967295",
    "4294967296", "9007199254740993", "9223372036854775807", "9223372036854775808",
    "-9223372036854775809", "18446744073709551615", "18446744073709551616",
    "340282366920938463463374607431768211456", "1e308", "1.7976931348623157e308",
    "1.7976931348623159e308", "1e309", "1e400", "-1e400", "1e-400", "4.9e-324", "5e-324",
    "2.2250738585072014e-308", "2.2250738585072011e-308", "1e-320", "0.1", "1e-9", "1E3", "1e+3",
    "+1", "-", "+", ".", "1.", ".5", "1e", "1e+", "0x10", "010", "1_000", "1,5", "nan", "NaN",
    "-nan", "inf", "-inf", "Infinity", "-Infinity", "n/a", "N/A", "", " 1", "1 ", "64",
    "64.0000001", "-64.0000001", "0.0135", "10", "10.0000001", "1000", "1001", "0.000001",
    "148.148148148148", "1e6", "1e12", "1e18", "9e18", "1e19",
    "100000000000000000000000000000000000000000000000000" };
  return v;
}

void setByteMutator(ByteMutator m)
{
  TheByteMutator = m;
}

std::string mutateBytes(const std::string& in, std::size_t maxSize, Rng& rng)
{
  if (maxSize == 0)
  {
    return std::string();
  }
  if (TheByteMutator)
  {
    std::string buf = in.substr(0, maxSize);
    const std::size_t size = buf.size();
    buf.resize(maxSize);
    const std::size_t n = TheByteMutator(reinterpret_cast<std::uint8_t*>(&buf[0]), size, maxSize);
    buf.resize(std::min(n, maxSize));
    return buf;
  }
  // Without libFuzzer: a few simple edits.
  std::string out = in.substr(0, maxSize);
  const int edits = 1 + static_cast<int>(rng.below(4));
  for (int e = 0; e < edits; ++e)
  {
    switch (rng.below(5))
    {
      case 0:
        if (!out.empty())
        {
          out[rng.below(out.size())] ^= static_cast<char>(1u << rng.below(8));
        }
        break;
      case 1:
        if (out.size() < maxSize)
        {
          out.insert(out.begin() + static_cast<std::ptrdiff_t>(rng.below(out.size() + 1)),
            static_cast<char>(rng.below(256)));
        }
        break;
      case 2:
        if (!out.empty())
        {
          const std::size_t at = rng.below(out.size());
          out.erase(at, 1 + rng.below(std::min<std::size_t>(16, out.size() - at)));
        }
        break;
      case 3:
        if (!out.empty())
        {
          out[rng.below(out.size())] = "\t\n\r ,;=\"{}[]:0-.eE\xFA\xFF\x00"[rng.below(22)];
        }
        break;
      default:
        if (!out.empty() && out.size() < maxSize)
        {
          // Duplicate a slice.
          const std::size_t at = rng.below(out.size());
          const std::size_t len =
            std::min(1 + rng.below(32), std::min(out.size() - at, maxSize - out.size()));
          out.insert(rng.below(out.size() + 1), out.substr(at, len));
        }
        break;
    }
  }
  return out;
}

std::size_t emit(const std::string& out, std::uint8_t* data, std::size_t maxSize)
{
  if (out.size() > maxSize || out.empty())
  {
    return 0;
  }
  std::memcpy(data, out.data(), out.size());
  return out.size();
}

std::size_t spliceCrossOver(const std::uint8_t* a, std::size_t na, const std::uint8_t* b,
  std::size_t nb, std::uint8_t* out, std::size_t maxOut, unsigned seed)
{
  Rng rng(seed);
  const std::size_t fromA = std::min(rng.below(na + 1), maxOut);
  const std::size_t startB = rng.below(nb + 1);
  const std::size_t fromB = std::min(nb - startB, maxOut - fromA);
  std::memcpy(out, a, fromA);
  std::memcpy(out + fromA, b + startB, fromB);
  return fromA + fromB;
}

std::size_t partsCrossOver(const std::uint8_t* a, std::size_t na, const std::uint8_t* b,
  std::size_t nb, std::uint8_t* out, std::size_t maxOut, unsigned seed)
{
  Rng rng(seed);
  const std::vector<std::string> pa = splitParts(a, na), pb = splitParts(b, nb);
  std::vector<std::string> parts(std::max(pa.size(), pb.size()));
  for (std::size_t i = 0; i < parts.size(); ++i)
  {
    const bool takeB = i >= pa.size() || (i < pb.size() && rng.oneIn(2));
    parts[i] = takeB ? pb[i] : pa[i];
  }
  // Drop trailing parts that only one input has, now and then.
  if (rng.oneIn(3) && parts.size() > std::min(pa.size(), pb.size()))
  {
    parts.resize(std::min(pa.size(), pb.size()));
  }
  const std::string joined = joinParts(parts);
  if (joined.size() > maxOut)
  {
    return spliceCrossOver(a, na, b, nb, out, maxOut, seed);
  }
  std::memcpy(out, joined.data(), joined.size());
  return joined.size();
}

} // namespace fuzz
} // namespace imu
