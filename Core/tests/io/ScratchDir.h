// SPDX-License-Identifier: BSD-3-Clause
// Helpers of the io tests: a scratch folder of their own files, removed with the object, and
// the message of the imu::Error a call throws.
#ifndef imu_tests_ScratchDir_h
#define imu_tests_ScratchDir_h

#include "imu/base/Error.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace imu
{
namespace testing
{

struct ScratchDir
{
  std::filesystem::path dir;
  explicit ScratchDir(const std::string& name)
  {
    dir =
      std::filesystem::temp_directory_path() / ("imu_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~ScratchDir() { std::filesystem::remove_all(dir); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  /// Writes `text` to dir/name; returns the path.
  std::string write(const std::string& name, const std::string& text) const
  {
    const std::string p = (dir / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};

/// What `f()` throws as an imu::Error (what()), or "(no error)".
template <class F>
std::string errorOf(F&& f)
{
  try
  {
    f();
  }
  catch (const imu::Error& e)
  {
    return e.what();
  }
  return "(no error)";
}

} // namespace testing
} // namespace imu

#endif
