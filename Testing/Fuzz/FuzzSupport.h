// SPDX-License-Identifier: BSD-3-Clause
// Shared pieces of the fuzz targets (Testing/Fuzz/README.md): the container
// of multi-file inputs, a private scratch folder for parsers that read files,
// the property check that turns a broken promise into a crash libFuzzer
// reports, and a small deterministic random source for the mutators.
//
// None of this depends on libFuzzer: the same target sources build as
// libFuzzer binaries (clang, Scripts/fuzz.sh) and as plain replay programs
// (any compiler, ReplayMain.cpp) that run corpus and regression files once.
#ifndef imu_FuzzSupport_h
#define imu_FuzzSupport_h

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

/// libFuzzer's entry point, defined by every target.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace imu
{
namespace fuzz
{

/// A broken promise of the code under test: prints the message (and the
/// input's size) to stderr and aborts, so libFuzzer keeps the input as a
/// crash and the replay driver exits non-zero.
[[noreturn]] void fail(const std::string& message);

/// IMU_FUZZ_CHECK(condition, message-expression): fail() unless it holds.
#define IMU_FUZZ_CHECK(cond, msg)                                                                  \
  do                                                                                               \
  {                                                                                                \
    if (!(cond))                                                                                   \
    {                                                                                              \
      ::imu::fuzz::fail(std::string(__FILE__ ":") + std::to_string(__LINE__) + ": " #cond ": " +   \
        std::string(msg));                                                                         \
    }                                                                                              \
  } while (false)

/// With IMU_FUZZ_VERBOSE set, targets print each input's outcome (the error
/// it was refused with, or what was read) on stderr: to see how deep seeds go.
bool verbose();
void note(const std::string& text);

/// A property that a reported, still open finding breaks (README.md,
/// "Findings"): it fails like IMU_FUZZ_CHECK, naming the finding's id, unless
/// the id is listed in IMU_FUZZ_ALLOW (comma-separated), which long runs use
/// to look for new bugs past the known ones. The regression tests never set it.
bool allowed(const char* id);
#define IMU_FUZZ_CHECK_KNOWN(id, cond, msg)                                                        \
  do                                                                                               \
  {                                                                                                \
    if (!(cond))                                                                                   \
    {                                                                                              \
      if (::imu::fuzz::allowed(id))                                                                \
      {                                                                                            \
        ::imu::fuzz::note(std::string("known finding ") + (id) + ": " + std::string(msg));         \
      }                                                                                            \
      else                                                                                         \
      {                                                                                            \
        ::imu::fuzz::fail(std::string(__FILE__ ":") + std::to_string(__LINE__) + ": [finding " +   \
          (id) + "] " #cond ": " + std::string(msg));                                              \
      }                                                                                            \
    }                                                                                              \
  } while (false)

// ---------------------------------------------------------------------------
// Multi-part inputs. A target whose parser reads several files (motion.tsv,
// channels.tsv, motion.json) or several streams (command port and data port)
// takes them as one input: the parts joined by PartSeparator. An input with
// fewer parts than a target expects simply lacks the later ones (the target
// decides what a missing part means, usually "no such file").

/// A line nothing in the project's formats contains.
extern const std::string PartSeparator;

std::vector<std::string> splitParts(const std::uint8_t* data, std::size_t size);
std::vector<std::string> splitParts(const std::string& text);
std::string joinParts(const std::vector<std::string>& parts);

// ---------------------------------------------------------------------------
// Files. Parsers that take a path read from a scratch folder of this process
// (under $TMPDIR, or /dev/shm when it exists: no disk traffic), removed at exit.

/// The process's scratch folder (created on first use), without a trailing '/'.
const std::string& scratchDir();
/// Writes `bytes` to scratchDir()/relative (parent folders created); returns the full path.
std::string writeScratchFile(const std::string& relative, const std::string& bytes);
/// Removes everything inside scratchDir() (the folder itself stays).
void clearScratch();

// ---------------------------------------------------------------------------
// Randomness for the mutators: splitmix64, seeded by libFuzzer's seed, so a
// mutation is reproducible from (input, seed).
class Rng
{
public:
  explicit Rng(std::uint64_t seed)
    : State(seed)
  {
  }
  std::uint64_t next();
  /// Uniform in [0, n) (0 when n == 0).
  std::size_t below(std::size_t n)
  {
    return n == 0 ? 0 : static_cast<std::size_t>(this->next() % n);
  }
  /// True with probability 1 / n.
  bool oneIn(std::size_t n) { return this->below(n) == 0; }
  template <class T>
  const T& pick(const std::vector<T>& v)
  {
    return v[this->below(v.size())];
  }

private:
  std::uint64_t State;
};

/// Numbers at the edges, as text: what parsers of decimal numbers must survive
/// (zero signs, denormals, the double range and beyond it, integer limits,
/// forms from_chars / JSON / istream disagree on).
const std::vector<std::string>& edgeNumbers();

/// Byte-level mutation of a string, through the callback libFuzzer offers
/// (LLVMFuzzerMutate) when the target is linked with it, else a small one of
/// our own (bit flips, byte insertion and erasure): the mutators stay usable
/// in tests without libFuzzer.
using ByteMutator = std::size_t (*)(std::uint8_t* data, std::size_t size, std::size_t maxSize);
void setByteMutator(ByteMutator m);
std::string mutateBytes(const std::string& in, std::size_t maxSize, Rng& rng);

/// Copies `out` into libFuzzer's buffer when it fits; returns the new size, or
/// 0 when it does not fit (the caller then falls back to a byte mutation).
std::size_t emit(const std::string& out, std::uint8_t* data, std::size_t maxSize);

} // namespace fuzz
} // namespace imu

#endif
