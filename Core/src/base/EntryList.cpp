// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/EntryList.h"

namespace imu
{
namespace text
{

std::vector<Entry> parseEntries(std::string_view list)
{
  std::vector<Entry> out;
  LineCounter lines(list);
  std::size_t i = 0;
  while (i <= list.size())
  {
    std::size_t end = list.find_first_of(",;\n#", i);
    if (end == std::string_view::npos)
    {
      end = list.size();
    }
    const std::string_view raw = list.substr(i, end - i);
    const std::string_view t = trim(raw);
    if (!t.empty())
    {
      Entry e;
      e.text = std::string(t);
      e.at = lines.at(i + static_cast<std::size_t>(t.data() - raw.data()));
      e.index = out.size() + 1;
      const std::size_t eq = t.find('=');
      if (eq != std::string_view::npos)
      {
        e.assignment = true;
        e.key = std::string(trim(t.substr(0, eq)));
        e.value = std::string(trim(t.substr(eq + 1)));
      }
      out.push_back(std::move(e));
    }
    if (end < list.size() && list[end] == '#')
    {
      end = list.find('\n', end);
      if (end == std::string_view::npos)
      {
        break;
      }
    }
    i = end + 1;
  }
  return out;
}

} // namespace text
} // namespace imu
