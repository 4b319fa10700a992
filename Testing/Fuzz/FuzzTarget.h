// SPDX-License-Identifier: BSD-3-Clause
// Glue between a target's structure-aware mutator and libFuzzer. A target
// defines
//   std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned
//   seed);
// (its mutation of one input, a plain C++ function that the replay driver
// also calls) and states IMU_FUZZ_TARGET(maxLen, crossOver). Built with
// libFuzzer (IMU_FUZZ_LIBFUZZER defined by Testing/Fuzz/CMakeLists.txt) this
// defines LLVMFuzzerCustomMutator and LLVMFuzzerCustomCrossOver, and hands
// libFuzzer's own byte mutator (LLVMFuzzerMutate) to the mutators for the
// byte-level part of their work.
#ifndef imu_FuzzTarget_h
#define imu_FuzzTarget_h

#include "FuzzSupport.h"

#include <cstddef>
#include <cstdint>

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed);

/// A cross-over that keeps a target's structure (e.g. swaps whole parts);
/// the default below splices the first half of one input with the second of
/// the other.
using ImuFuzzCrossOver = std::size_t (*)(const std::uint8_t* a, std::size_t na,
  const std::uint8_t* b, std::size_t nb, std::uint8_t* out, std::size_t maxOut, unsigned seed);

namespace imu
{
namespace fuzz
{
std::size_t spliceCrossOver(const std::uint8_t* a, std::size_t na, const std::uint8_t* b,
  std::size_t nb, std::uint8_t* out, std::size_t maxOut, unsigned seed);
/// Swaps whole parts (multi-part inputs): each part of the result comes from
/// one of the two inputs.
std::size_t partsCrossOver(const std::uint8_t* a, std::size_t na, const std::uint8_t* b,
  std::size_t nb, std::uint8_t* out, std::size_t maxOut, unsigned seed);
}
}

#if defined(IMU_FUZZ_LIBFUZZER)
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize);
#define IMU_FUZZ_TARGET(maxLen, crossOver)                                                         \
  extern const std::size_t imuFuzzMaxLen;                                                          \
  const std::size_t imuFuzzMaxLen = (maxLen);                                                      \
  extern "C" std::size_t LLVMFuzzerCustomMutator(                                                  \
    std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned int seed)                  \
  {                                                                                                \
    ::imu::fuzz::setByteMutator(&LLVMFuzzerMutate);                                                \
    return imuFuzzMutate(data, size, maxSize, seed);                                               \
  }                                                                                                \
  extern "C" std::size_t LLVMFuzzerCustomCrossOver(const std::uint8_t* a, std::size_t na,          \
    const std::uint8_t* b, std::size_t nb, std::uint8_t* out, std::size_t maxOut,                  \
    unsigned int seed)                                                                             \
  {                                                                                                \
    return (crossOver)(a, na, b, nb, out, maxOut, seed);                                           \
  }
#else
#define IMU_FUZZ_TARGET(maxLen, crossOver)                                                         \
  extern const std::size_t imuFuzzMaxLen;                                                          \
  const std::size_t imuFuzzMaxLen = (maxLen);
#endif

#endif
