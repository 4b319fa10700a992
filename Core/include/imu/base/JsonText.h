// SPDX-License-Identifier: BSD-3-Clause
// Strict parsing of the project's JSON files (Motion-BIDS sidecars and
// dataset descriptions, calibration files, subject files) from untrusted
// bytes.
//
// nlohmann_json parses JSON well, but by itself it (1) keeps the last of two
// equal keys without a word ("SamplingFrequency": 0 then 250), (2) throws
// out_of_range for a number such as 1e400, which callers tended to miss,
// (3) accepts any nesting depth (a value nested 80,000 levels deep is a
// 160 KB file whose dump() or destruction recurses once per level) and
// (4) gives no position for anything but syntax errors. This layer drives
// nlohmann's SAX parser over a position-counting input and builds the value
// itself, so that each of those is an error with a line and column, and it
// records where every object member's key stands for the callers' own
// messages. Written by hand because no packaged library offers it.
#ifndef imu_JsonText_h
#define imu_JsonText_h

#include "imu/base/Error.h"
#include "imu/base/Text.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>

namespace imu
{
namespace jsontext
{

/// A JSON text that cannot be taken (an imu::Error): message() says what, at
/// line():column() (1-based; 0 when unknown). The caller knows the file.
class ParseError : public imu::Error
{
public:
  ParseError(std::size_t line, std::size_t column, const std::string& message);
};

using text::Position;

struct Document
{
  nlohmann::json value;
  /// Where each object member's key starts, by RFC 6901 pointer of the member
  /// ("/SamplingFrequency", "/sensors/pelvis/MAGN/offset").
  std::map<std::string, Position> keys;
  /// The position of the member at `pointer`, or of the document's start.
  Position where(const std::string& pointer) const;
};

/// Deepest nesting of objects and arrays accepted by default.
constexpr std::size_t DefaultMaxDepth = 64;

/**
 * Parses `text` as one JSON value. Throws ParseError for a syntax error, a
 * nesting deeper than `maxDepth`, a key repeated within one object, a number
 * out of the range of a double (1e400), or any text after the value.
 */
Document parse(const std::string& text, std::size_t maxDepth = DefaultMaxDepth);

/// RFC 6901 escaping of one pointer token (~ -> ~0, / -> ~1).
std::string pointerToken(const std::string& key);

/// A bounded, printable description of a value for error messages: the type,
/// and for scalars the value itself cut at 40 characters. Never recurses into
/// containers (no dump of untrusted nesting).
std::string describe(const nlohmann::json& value);

} // namespace jsontext
} // namespace imu

#endif
