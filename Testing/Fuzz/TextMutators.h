// SPDX-License-Identifier: BSD-3-Clause
// Structure-aware mutation of line-based texts: tab-separated tables
// (Motion-BIDS motion.tsv and channels.tsv) and entry lists (the mapping
// texts "a=b, c=d; ..."). Byte mutations break a table's shape long before
// they reach a cell's number parser or a row-count check; these edit rows,
// columns and cells (numbers at the edges, the format's words) and keep the
// rest of the table intact.
#ifndef imu_TextMutators_h
#define imu_TextMutators_h

#include "FuzzSupport.h"

#include <string>
#include <vector>

namespace imu
{
namespace fuzz
{

/// A table as rows of cells; the line ending and final newline as found.
struct TsvTable
{
  std::vector<std::vector<std::string>> rows;
  bool crlf = false;
  bool finalNewline = true;
};

TsvTable parseTsv(const std::string& text);
std::string writeTsv(const TsvTable& table);

class TsvMutator
{
public:
  /// `words`: cell values the parser distinguishes (types, units, components,
  /// column names).
  explicit TsvMutator(std::vector<std::string> words);
  /// One edit of the table (or a byte mutation by chance); at most maxSize bytes.
  std::string mutate(const std::string& text, std::size_t maxSize, Rng& rng) const;
  void mutateTable(TsvTable& table, Rng& rng) const;
  /// A row of `columns` cells, numbers at the edges or ordinary values.
  std::vector<std::string> numericRow(std::size_t columns, Rng& rng) const;

private:
  std::vector<std::string> Words;
};

/// Entry lists: "key=value" entries separated by the given characters, with
/// comments ('#' to the end of the line) where the grammar has them.
class EntryListMutator
{
public:
  EntryListMutator(
    std::vector<std::string> keys, std::vector<std::string> values, std::string separators);
  std::string mutate(const std::string& text, std::size_t maxSize, Rng& rng) const;

private:
  std::vector<std::string> Keys;
  std::vector<std::string> Values;
  std::string Separators;
};

} // namespace fuzz
} // namespace imu

#endif
