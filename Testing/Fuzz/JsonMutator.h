// SPDX-License-Identifier: BSD-3-Clause
// Structure-aware mutation of JSON texts for the fuzz targets whose parsers
// read JSON (Motion-BIDS sidecars, calibration and subject files, the
// .xbuscap header line).
//
// Byte mutations rarely keep a JSON text valid, so a parser's checks behind
// the syntax (types, ranges, counts, duplicate members, nesting) are seldom
// reached. This mutator parses the text into a tree of its own that keeps
// what nlohmann_json would normalise away (number literals verbatim, so 1e400
// or -0 stay as written; duplicate keys; string escapes as written), edits the
// tree and writes it back:
//   - a number literal becomes a value at the edges (edgeNumbers()) or is
//     tweaked (sign, digits, exponent);
//   - any value becomes another kind (string, number, bool, null, [], {});
//   - a member is duplicated (same key), renamed (to a key of the target's
//     dictionary), deleted, or copied elsewhere; array elements repeated
//     (counts at the edges: 0, 1, 2, 3, 1000 ...);
//   - a value is wrapped in deep nesting (up to tens of thousands of levels,
//     written without recursion) to reach depth limits;
//   - strings take dictionary values, escapes (\u0000, lone surrogates,
//     invalid escapes), or long repetitions.
// Texts that do not parse (or nest deeper than the tree keeps) fall back to
// byte mutations; nesting deeper than ParseDepth is kept as raw text.
#ifndef imu_JsonMutator_h
#define imu_JsonMutator_h

#include "FuzzSupport.h"

#include <string>
#include <vector>

namespace imu
{
namespace fuzz
{

struct JsonNode
{
  enum class Kind
  {
    Null,
    Bool,
    Number,
    String,
    Array,
    Object,
    Raw ///< text kept verbatim (nesting deeper than the tree keeps)
  };
  Kind kind = Kind::Null;
  /// Bool: "true"/"false"; Number: the literal; String: the characters between
  /// the quotes, escapes as written; Raw: the text.
  std::string text;
  std::vector<JsonNode> items;   ///< Array elements, Object values
  std::vector<std::string> keys; ///< Object keys (as written), parallel to items
  /// Levels of nesting written around this value ([[[v]]] or {"k":{"k":v}}).
  std::size_t wrap = 0;
  bool wrapObject = false;
};

/// Nesting the tree keeps; deeper values become Kind::Raw.
constexpr std::size_t ParseDepth = 200;

/// Parses a JSON text (RFC 8259 structure; number literals are any run of
/// number-like characters, so out-of-range and malformed numbers survive).
/// False when the structure is broken.
bool parseJsonTree(const std::string& text, JsonNode& out);
/// Writes the tree; `pretty` indents by two spaces.
std::string writeJsonTree(const JsonNode& node, bool pretty);

class JsonMutator
{
public:
  /// `keys`: member names the parser looks for; `strings`: string values it
  /// distinguishes (method names, units...); `snippets`: whole JSON values
  /// worth splicing in (e.g. a valid sub-object of the format).
  JsonMutator(std::vector<std::string> keys, std::vector<std::string> strings,
    std::vector<std::string> snippets = {});

  /// One structure-aware mutation of `text` (or a byte mutation when it does
  /// not parse, or by chance). The result is at most maxSize bytes.
  std::string mutate(const std::string& text, std::size_t maxSize, Rng& rng) const;
  /// Mutates a tree in place (one edit).
  void mutateTree(JsonNode& root, Rng& rng) const;
  /// Replaces a random value of `into` with a random value of `from`.
  std::string crossOver(
    const std::string& into, const std::string& from, std::size_t maxSize, Rng& rng) const;

private:
  std::vector<std::string> Keys;
  std::vector<std::string> Strings;
  std::vector<std::string> Snippets;
  JsonNode randomValue(Rng& rng) const;
};

} // namespace fuzz
} // namespace imu

#endif
