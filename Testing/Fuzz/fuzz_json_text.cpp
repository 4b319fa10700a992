// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the strict JSON layer under every JSON reader of the project
// (imu/base/JsonText.h: Motion-BIDS sidecars, calibration and subject files), as
// a differential test against nlohmann_json itself. The first byte chooses
// the depth limit (the default 64, or 0..15); the rest is the text.
// Checks what the header promises:
//   - only ParseError is thrown, with a line and column inside the text (or 0);
//   - a text is refused exactly when nlohmann refuses it, or it nests deeper
//     than the limit, or an object repeats a key, or a number is beyond a
//     double (all decided here by a SAX handler of this file's own);
//   - a text accepted gives the value nlohmann gives, and every object
//     member's position points at its key's opening quote in the text;
//   - describe() and quote() stay short and printable for any value.
// Mutations: JSON trees (JsonMutator.h).
#include "FuzzTarget.h"
#include "JsonMutator.h"

#include "imu/base/JsonText.h"

#include <exception>
#include <set>
#include <string>
#include <vector>

namespace
{
using namespace imu::fuzz;
namespace jt = imu::jsontext;
using nlohmann::json;

/// Depth, repeated keys and out-of-range numbers, independently of JsonText.
class Census : public nlohmann::json_sax<json>
{
public:
  std::size_t depth = 0, maxDepth = 0;
  bool repeatedKey = false, syntaxError = false, outOfRange = false;
  std::vector<std::set<std::string>> names;

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override
  {
    this->open();
    this->names.emplace_back();
    return true;
  }
  bool start_array(std::size_t) override
  {
    this->open();
    this->names.emplace_back();
    return true;
  }
  bool end_object() override
  {
    this->close();
    return true;
  }
  bool end_array() override
  {
    this->close();
    return true;
  }
  bool key(string_t& k) override
  {
    this->repeatedKey = this->repeatedKey || !this->names.back().insert(k).second;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override
  {
    (e.id == 406 ? this->outOfRange : this->syntaxError) = true;
    return false;
  }

private:
  void open()
  {
    ++this->depth;
    this->maxDepth = std::max(this->maxDepth, this->depth);
  }
  void close()
  {
    --this->depth;
    this->names.pop_back();
  }
};

const JsonMutator& jsonMutator()
{
  static const JsonMutator m({ "a", "SamplingFrequency", "sensors", "~", "/", "a/b", "a~b", "" },
    { "x", "\\u0000", "\\ud800" }, { "{\"a\": [1, 2, {\"b\": null}]}", "[[[[]]]]" });
  return m;
}

std::vector<std::size_t> lineLengths(const std::string& text)
{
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
  return lengths;
}

/// Byte offset of a 1-based line and column (npos when outside).
std::size_t offsetOf(const std::string& text, std::size_t line, std::size_t column)
{
  std::size_t l = 1, start = 0;
  for (std::size_t i = 0; i < text.size() && l < line; ++i)
  {
    if (text[i] == '\n')
    {
      ++l;
      start = i + 1;
    }
  }
  if (l != line || column == 0)
  {
    return std::string::npos;
  }
  return start + column - 1;
}

bool printableAscii(const std::string& s)
{
  for (char c : s)
  {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F)
    {
      return false;
    }
  }
  return true;
}

} // namespace

std::size_t imuFuzzMutate(std::uint8_t* data, std::size_t size, std::size_t maxSize, unsigned seed)
{
  Rng rng(seed);
  std::string in(reinterpret_cast<const char*>(data), size);
  if (in.empty())
  {
    in.push_back('\0');
  }
  std::string out;
  if (rng.oneIn(16))
  {
    out = in;
    out[0] = static_cast<char>(rng.below(256));
  }
  else
  {
    out = in.substr(0, 1) + jsonMutator().mutate(in.substr(1), maxSize - 1, rng);
  }
  const std::size_t n = emit(out, data, maxSize);
  return n ? n : emit(mutateBytes(in, maxSize, rng), data, maxSize);
}

IMU_FUZZ_TARGET(64 * 1024, imu::fuzz::spliceCrossOver)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size == 0)
  {
    return 0;
  }
  const std::size_t limit = data[0] < 128 ? jt::DefaultMaxDepth : data[0] % 16;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);

  Census census;
  const bool saxOk = json::sax_parse(text, &census, json::input_format_t::json, true);
  const bool shouldRefuse = !saxOk || census.syntaxError || census.outOfRange ||
    census.repeatedKey || census.maxDepth > limit;

  jt::Document doc;
  try
  {
    doc = jt::parse(text, limit);
  }
  catch (const jt::ParseError& e)
  {
    note(e.what());
    IMU_FUZZ_CHECK(shouldRefuse,
      std::string("a valid text (depth ") + std::to_string(census.maxDepth) + ", limit " +
        std::to_string(limit) + ") was refused: " + e.what());
    const std::vector<std::size_t> lengths = lineLengths(text);
    IMU_FUZZ_CHECK(e.line() <= lengths.size(),
      "error line " + std::to_string(e.line()) + " of " + std::to_string(lengths.size()) + ": " +
        e.what());
    IMU_FUZZ_CHECK(e.line() == 0 || e.column() <= lengths[e.line() - 1] + 1,
      "error column " + std::to_string(e.column()) + " on a line of " +
        std::to_string(lengths[e.line() - 1]) + " characters: " + e.what());
    // The project's rule for untrusted text in messages: bounded and printable.
    IMU_FUZZ_CHECK_KNOWN("F1", e.message().size() < 400,
      "an error message of " + std::to_string(e.message().size()) + " bytes");
    return 0;
  }
  catch (const std::exception& e)
  {
    fail(std::string("jsontext::parse threw an exception that is not ParseError: ") + e.what());
  }
  IMU_FUZZ_CHECK(!shouldRefuse,
    std::string("accepted a text that ") +
      (census.repeatedKey           ? "repeats a key"
          : census.maxDepth > limit ? "nests too deep"
                                    : "nlohmann refuses"));
  IMU_FUZZ_CHECK(doc.value == json::parse(text), "the value differs from nlohmann's");
  for (const auto& k : doc.keys)
  {
    const std::size_t at = offsetOf(text, k.second.line, k.second.column);
    IMU_FUZZ_CHECK(at != std::string::npos && at < text.size() && text[at] == '"',
      "the position " + std::to_string(k.second.line) + ":" + std::to_string(k.second.column) +
        " of " + k.first + " is not at a key");
    IMU_FUZZ_CHECK(doc.value.contains(json::json_pointer(k.first)),
      "a position for a member that is not there: " + k.first);
  }
  const std::string d = jt::describe(doc.value), q = imu::text::quote(text);
  IMU_FUZZ_CHECK(d.size() < 200 && q.size() < 200, "describe/quote are not bounded");
  IMU_FUZZ_CHECK(printableAscii(q), "quote() is not printable");
  return 0;
}
