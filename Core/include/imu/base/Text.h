// SPDX-License-Identifier: BSD-3-Clause
// Small text helpers shared by every parser and message of the Core: trimming,
// numbers in their shortest exact form, untrusted text made printable and
// bounded for messages, and 1-based line/column positions.
#ifndef imu_Text_h
#define imu_Text_h

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace imu
{
namespace text
{

/// `s` without leading and trailing spaces, tabs and carriage returns.
std::string_view trim(std::string_view s);

/// The shortest decimal form of `v` that std::from_chars reads back
/// bit-identically ("nan", "inf", "-inf" for those).
std::string shortest(double v);

/// A decimal number of a text table's cell: surrounding blanks ignored, a leading '+'
/// allowed; an empty cell, "NaN", "nan", "-nan" or "N/A" is NaN (a missing value). False
/// when the cell is something else.
bool parseCell(std::string_view cell, double& v);

/// `v` with `precision` significant digits, as a stream writes it (for
/// messages: "0.25", "1e+300").
std::string number(double v, int precision = 4);

/// Untrusted text for a message: control bytes as \xNN, cut at `limit`
/// characters with "...".
std::string printable(std::string_view s, std::size_t limit = 40);

/// As printable(), for text that must stay ASCII (protocol replies, table
/// cells shown in messages): every byte outside 0x20..0x7E as \xNN.
std::string printableAscii(std::string_view s, std::size_t limit = 40);

/// printable() in double quotes.
std::string quote(std::string_view s);

/**
 * Messages about sensors, one line per kind, for a stage that would otherwise repeat the
 * same warning for every sensor on every update. Each entry is (sensor, message);
 * messages that read the same once the sensor's name is replaced by "<sensor>" are one
 * kind. A kind of one sensor stays as it was; a kind of several becomes "<a>, <b>, <c>
 * (3 sensors): <message with <sensor> for the name>" (a leading "<sensor>: " dropped).
 * Kinds keep the order of their first message, sensors their order in the list.
 */
std::vector<std::string> summariseBySensor(
  const std::vector<std::pair<std::string, std::string>>& messages);

/// `message` with every number (a run of digits, with its sign, decimal point and exponent)
/// replaced by "#": two warnings that differ only in their figures give the same key (a live
/// stream's stage, re-run at every tick, says such a warning once).
std::string withoutNumbers(const std::string& message);

/// The current UTC time formatted by strftime (`format`, e.g. "%Y%m%dT%H%M%SZ").
std::string utcNow(const char* format);

/// 1-based line and column.
struct Position
{
  std::size_t line = 0;
  std::size_t column = 0;
};

/// The position of a byte offset in `text` (counted from the start).
Position positionOf(std::string_view text, std::size_t offset);

/**
 * Positions of increasing offsets in one text, counted in one pass (a
 * position from the start for every entry of a long file is quadratic).
 * An offset before the last one asked is counted from the start again.
 */
class LineCounter
{
public:
  explicit LineCounter(std::string_view text)
    : Text(text)
  {
  }
  Position at(std::size_t offset);

private:
  std::string_view Text;
  std::size_t Counted = 0;
  std::size_t Line = 1;
  std::size_t LineStart = 0;
};

} // namespace text
} // namespace imu

#endif
