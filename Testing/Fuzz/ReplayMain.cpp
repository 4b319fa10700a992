// SPDX-License-Identifier: BSD-3-Clause
// The plain replay driver of a fuzz target: a main() that runs every file
// given (or every regular file in the folders given) through the target's
// LLVMFuzzerTestOneInput once, without libFuzzer, so corpus and regression
// inputs run in any build (g++, with or without sanitizers) as ordinary tests.
//
//   imu_fuzz_replay_<target> [--mutate N] [--seed S] FILE|DIR...
//
// A broken property aborts (non-zero exit, the file named on stderr first);
// otherwise it prints how many inputs ran and exits 0. An empty list of
// inputs is an error (a test over an empty folder must not pass silently).
// --mutate N additionally runs N mutations of every input through the
// target's own structure-aware mutator (without coverage feedback): the
// mutators are exercised in builds without libFuzzer, and a sanitizer build
// gets a short random walk around each regression.
#include "FuzzSupport.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

/// The target's mutator (every target defines it, see FuzzTarget.h).
std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed);
/// The largest input the target is fuzzed with (its -max_len).
extern const std::size_t imuFuzzMaxLen;

namespace
{
bool readFile(const fs::path& p, std::string& out)
{
  std::ifstream in(p, std::ios::binary);
  if (!in)
  {
    return false;
  }
  out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

int usage(const char* self)
{
  std::fprintf(stderr, "usage: %s [--mutate N] [--seed S] FILE|DIR...\n", self);
  return 2;
}
}

int main(int argc, char** argv)
{
  unsigned long mutations = 0;
  unsigned long seed = 1;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if ((a == "--mutate" || a == "--seed") && i + 1 < argc)
    {
      char* end = nullptr;
      const unsigned long v = std::strtoul(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0')
      {
        return usage(argv[0]);
      }
      if (a == "--mutate")
      {
        mutations = v;
      }
      else
      {
        seed = v;
      }
      continue;
    }
    if (!a.empty() && a[0] == '-')
    {
      return usage(argv[0]);
    }
    std::error_code ec;
    if (fs::is_directory(a, ec))
    {
      std::vector<fs::path> inDir;
      for (const auto& e : fs::recursive_directory_iterator(a, ec))
      {
        if (e.is_regular_file(ec) && e.path().filename().string().rfind("README", 0) != 0)
        {
          inDir.push_back(e.path());
        }
      }
      std::sort(inDir.begin(), inDir.end());
      files.insert(files.end(), inDir.begin(), inDir.end());
    }
    else if (fs::is_regular_file(a, ec))
    {
      files.emplace_back(a);
    }
    else
    {
      std::fprintf(stderr, "%s: no such file or folder: %s\n", argv[0], a.c_str());
      return 2;
    }
  }
  if (files.empty())
  {
    std::fprintf(stderr, "%s: no inputs (give files or non-empty folders)\n", argv[0]);
    return 2;
  }
  std::size_t runs = 0;
  for (const auto& f : files)
  {
    std::string bytes;
    if (!readFile(f, bytes))
    {
      std::fprintf(stderr, "%s: cannot read %s\n", argv[0], f.string().c_str());
      return 2;
    }
    // Named first, so that a crash below is attributed to its file.
    std::fprintf(stderr, "replay %s (%zu bytes)\n", f.string().c_str(), bytes.size());
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ++runs;
    std::vector<std::uint8_t> buf(std::max(imuFuzzMaxLen, bytes.size()));
    std::copy(bytes.begin(), bytes.end(), buf.begin());
    std::size_t size = bytes.size();
    for (unsigned long m = 0; m < mutations; ++m)
    {
      const unsigned s = static_cast<unsigned>(seed * 1000003ul + runs * 7919ul + m);
      const std::size_t n = imuFuzzMutate(buf.data(), size, buf.size(), s);
      if (n > buf.size())
      {
        std::fprintf(stderr, "%s: the mutator returned %zu bytes for a buffer of %zu\n", argv[0], n,
          buf.size());
        return 3;
      }
      size = n;
      LLVMFuzzerTestOneInput(buf.data(), size);
      ++runs;
      if (m % 64 == 63)
      {
        // Restart from the original now and then (a walk drifts far away).
        std::copy(bytes.begin(), bytes.end(), buf.begin());
        size = bytes.size();
      }
    }
  }
  std::printf("%zu inputs from %zu files ran without a failure\n", runs, files.size());
  return 0;
}
