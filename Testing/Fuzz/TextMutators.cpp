// SPDX-License-Identifier: BSD-3-Clause
// Testing/Fuzz/TextMutators.h: table and entry-list edits.
#include "TextMutators.h"

#include <algorithm>
#include <utility>

namespace imu
{
namespace fuzz
{

TsvTable parseTsv(const std::string& text)
{
  TsvTable t;
  t.crlf = text.find("\r\n") != std::string::npos;
  t.finalNewline = !text.empty() && text.back() == '\n';
  std::size_t start = 0;
  while (start < text.size())
  {
    std::size_t nl = text.find('\n', start);
    const bool last = nl == std::string::npos;
    if (last)
    {
      nl = text.size();
    }
    std::string line = text.substr(start, nl - start);
    if (t.crlf && !line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    std::vector<std::string> cells;
    std::size_t c = 0;
    while (true)
    {
      const std::size_t tab = line.find('\t', c);
      if (tab == std::string::npos)
      {
        cells.push_back(line.substr(c));
        break;
      }
      cells.push_back(line.substr(c, tab - c));
      c = tab + 1;
    }
    t.rows.push_back(std::move(cells));
    start = nl + 1;
  }
  return t;
}

std::string writeTsv(const TsvTable& table)
{
  std::string out;
  for (std::size_t r = 0; r < table.rows.size(); ++r)
  {
    const auto& row = table.rows[r];
    for (std::size_t c = 0; c < row.size(); ++c)
    {
      if (c)
      {
        out += '\t';
      }
      out += row[c];
    }
    if (r + 1 < table.rows.size() || table.finalNewline)
    {
      out += table.crlf ? "\r\n" : "\n";
    }
  }
  return out;
}

TsvMutator::TsvMutator(std::vector<std::string> words)
  : Words(std::move(words))
{
  if (this->Words.empty())
  {
    this->Words.push_back("x");
  }
}

std::vector<std::string> TsvMutator::numericRow(std::size_t columns, Rng& rng) const
{
  std::vector<std::string> row;
  for (std::size_t c = 0; c < columns; ++c)
  {
    switch (rng.below(4))
    {
      case 0:
        row.push_back(rng.pick(edgeNumbers()));
        break;
      case 1:
        row.push_back("n/a");
        break;
      default:
        row.push_back(std::to_string(static_cast<int>(rng.below(2001)) - 1000) + "." +
          std::to_string(rng.below(1000)));
        break;
    }
  }
  return row;
}

void TsvMutator::mutateTable(TsvTable& t, Rng& rng) const
{
  if (t.rows.empty())
  {
    t.rows.push_back(this->numericRow(1 + rng.below(4), rng));
    return;
  }
  static const std::size_t counts[] = { 0, 1, 2, 3, 10, 100, 1000, 4096, 4097 };
  const std::size_t r = rng.below(t.rows.size());
  auto& row = t.rows[r];
  if (row.empty())
  {
    row.push_back(
      std::string()); // a row emptied by an earlier edit: one empty cell, as an empty line reads
  }
  const std::size_t c = rng.below(row.size());
  switch (rng.below(16))
  {
    case 0:
    case 1:
      row[c] = rng.pick(edgeNumbers());
      break;
    case 2:
      row[c] = rng.pick(this->Words);
      break;
    case 3:
      row[c] = rng.pick(std::vector<std::string>{ "n/a", "", " ", " 1.5 ", "\r", "1\r", "N/A", "na",
        "nan", "-nan", "inf", "+1.5", "++1", "+-1", "1e5000", "\x80", "\"1\"" });
      break;
    case 4: // repeat a row
    {
      const std::size_t k = counts[rng.below(sizeof(counts) / sizeof(counts[0]))];
      const std::vector<std::string> copy = row;
      std::size_t bytes = 0;
      for (const auto& cell : copy)
      {
        bytes += cell.size() + 1;
      }
      if (bytes * k < (1u << 20))
      {
        t.rows.insert(t.rows.begin() + static_cast<std::ptrdiff_t>(r), k, copy);
      }
      break;
    }
    case 5:
      t.rows.erase(t.rows.begin() + static_cast<std::ptrdiff_t>(r));
      break;
    case 6:
      std::swap(t.rows[r], t.rows[rng.below(t.rows.size())]);
      break;
    case 7: // one row longer
      row.insert(row.begin() + static_cast<std::ptrdiff_t>(rng.below(row.size() + 1)),
        rng.pick(edgeNumbers()));
      break;
    case 8: // one row shorter
      row.erase(row.begin() + static_cast<std::ptrdiff_t>(c));
      break;
    case 9: // a column more in every row
    {
      const std::size_t at = rng.below(row.size() + 1);
      const std::string value = rng.oneIn(2) ? rng.pick(this->Words) : rng.pick(edgeNumbers());
      for (auto& each : t.rows)
      {
        each.insert(each.begin() + static_cast<std::ptrdiff_t>(std::min(at, each.size())), value);
      }
      break;
    }
    case 10: // a column less in every row
      for (auto& each : t.rows)
      {
        if (c < each.size())
        {
          each.erase(each.begin() + static_cast<std::ptrdiff_t>(c));
        }
      }
      break;
    case 11: // swap two columns everywhere
    {
      const std::size_t d = rng.below(row.size());
      for (auto& each : t.rows)
      {
        if (c < each.size() && d < each.size())
        {
          std::swap(each[c], each[d]);
        }
      }
      break;
    }
    case 12: // line endings, blank lines
      switch (rng.below(4))
      {
        case 0:
          t.crlf = !t.crlf;
          break;
        case 1:
          t.finalNewline = !t.finalNewline;
          break;
        case 2:
          t.rows.insert(t.rows.begin() + static_cast<std::ptrdiff_t>(rng.below(t.rows.size() + 1)),
            std::vector<std::string>{ "" });
          break;
        default:
          t.rows.push_back({ rng.oneIn(2) ? " " : "\r" });
          break;
      }
      break;
    case 13: // a data row of the right width
    {
      const std::size_t width = t.rows[rng.below(t.rows.size())].size();
      t.rows.insert(t.rows.begin() + static_cast<std::ptrdiff_t>(rng.below(t.rows.size() + 1)),
        this->numericRow(width, rng));
      break;
    }
    case 14: // byte edits inside one cell
      row[c] = mutateBytes(row[c], row[c].size() + 8, rng);
      break;
    default: // a copy of the first row (a header row repeated as data, or not)
      t.rows.insert(
        t.rows.begin() + static_cast<std::ptrdiff_t>(rng.below(t.rows.size() + 1)), t.rows.front());
      break;
  }
}

std::string TsvMutator::mutate(const std::string& text, std::size_t maxSize, Rng& rng) const
{
  if (rng.oneIn(6))
  {
    return mutateBytes(text, maxSize, rng);
  }
  TsvTable t = parseTsv(text);
  const std::size_t edits = 1 + (rng.oneIn(3) ? rng.below(3) : 0);
  for (std::size_t i = 0; i < edits; ++i)
  {
    this->mutateTable(t, rng);
  }
  std::string out = writeTsv(t);
  return out.size() <= maxSize ? out : mutateBytes(text, maxSize, rng);
}

EntryListMutator::EntryListMutator(
  std::vector<std::string> keys, std::vector<std::string> values, std::string separators)
  : Keys(std::move(keys))
  , Values(std::move(values))
  , Separators(std::move(separators))
{
  if (this->Keys.empty())
  {
    this->Keys.push_back("k");
  }
  if (this->Values.empty())
  {
    this->Values.push_back("v");
  }
  if (this->Separators.empty())
  {
    this->Separators = ",";
  }
}

std::string EntryListMutator::mutate(const std::string& text, std::size_t maxSize, Rng& rng) const
{
  if (rng.oneIn(5))
  {
    return mutateBytes(text, maxSize, rng);
  }
  // Split into entries, keeping each entry's separator.
  std::vector<std::pair<std::string, char>> entries;
  std::string cur;
  for (char ch : text)
  {
    if (this->Separators.find(ch) != std::string::npos)
    {
      entries.emplace_back(cur, ch);
      cur.clear();
    }
    else
    {
      cur += ch;
    }
  }
  entries.emplace_back(cur, '\0');
  auto sep = [&]() { return this->Separators[rng.below(this->Separators.size())]; };
  const std::size_t i = rng.below(entries.size());
  std::string& e = entries[i].first;
  const std::size_t eq = e.find('=');
  switch (rng.below(10))
  {
    case 0: // a new entry from the dictionaries
      entries.insert(entries.begin() + static_cast<std::ptrdiff_t>(i),
        { rng.pick(this->Keys) + "=" + rng.pick(this->Values), sep() });
      break;
    case 1: // the key
      e = rng.pick(this->Keys) + (eq == std::string::npos ? std::string("=") : e.substr(eq));
      break;
    case 2: // the value
      e = (eq == std::string::npos ? e : e.substr(0, eq)) + "=" +
        (rng.oneIn(3)
            ? rng.pick(std::vector<std::string>{ "", " ", "a b", "a=b", "\t", "é", "\x01", "#x" })
            : rng.pick(this->Values));
      break;
    case 3: // duplicate an entry
      entries.insert(
        entries.begin() + static_cast<std::ptrdiff_t>(rng.below(entries.size() + 1)), { e, sep() });
      break;
    case 4:
      entries.erase(entries.begin() + static_cast<std::ptrdiff_t>(i));
      break;
    case 5: // whitespace and comments
      e = rng.pick(std::vector<std::string>{ " ", "\t", "\r", "  " }) + e +
        rng.pick(std::vector<std::string>{ " ", "\t", "\r", " # comment", "#", "" });
      break;
    case 6: // the separator
      entries[i].second = rng.oneIn(4) ? '#' : sep();
      break;
    case 7: // drop or double the '='
      if (eq != std::string::npos)
      {
        e.erase(eq, 1);
      }
      else
      {
        e += "==";
      }
      break;
    case 8: // many entries
    {
      const std::size_t k = 1 + rng.below(64);
      for (std::size_t j = 0; j < k; ++j)
      {
        entries.insert(
          entries.begin(), { rng.pick(this->Keys) + "=" + rng.pick(this->Values), sep() });
      }
      break;
    }
    default:
      e = mutateBytes(e, e.size() + 8, rng);
      break;
  }
  std::string out;
  for (const auto& en : entries)
  {
    out += en.first;
    if (en.second != '\0')
    {
      out += en.second;
    }
  }
  return out.size() <= maxSize ? out : mutateBytes(text, maxSize, rng);
}

} // namespace fuzz
} // namespace imu
