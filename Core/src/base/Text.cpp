// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/Text.h"

#include <cctype>
#include <ctime>
#include <algorithm>
#include <charconv>
#include <limits>
#include <sstream>

namespace imu
{
namespace text
{

std::string_view trim(std::string_view s)
{
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && blank(s.front()))
  {
    s.remove_prefix(1);
  }
  while (!s.empty() && blank(s.back()))
  {
    s.remove_suffix(1);
  }
  return s;
}

std::string shortest(double v)
{
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string number(double v, int precision)
{
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

namespace
{

std::string escaped(std::string_view s, std::size_t limit, unsigned char highest)
{
  std::string out;
  const std::size_t n = std::min(s.size(), limit);
  for (std::size_t i = 0; i < n; ++i)
  {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c != 0x7F && c <= highest)
    {
      out.push_back(static_cast<char>(c));
    }
    else
    {
      static const char* hex = "0123456789ABCDEF";
      out += "\\x";
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  if (s.size() > n)
  {
    out += "...";
  }
  return out;
}

} // namespace

std::string utcNow(const char* format)
{
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof(buf), format, &tm);
  return buf;
}

std::string printable(std::string_view s, std::size_t limit)
{
  return escaped(s, limit, 0xFF);
}

std::string printableAscii(std::string_view s, std::size_t limit)
{
  return escaped(s, limit, 0x7E);
}

std::string quote(std::string_view s)
{
  return "\"" + printable(s) + "\"";
}

Position positionOf(std::string_view text, std::size_t offset)
{
  LineCounter counter(text);
  return counter.at(offset);
}

Position LineCounter::at(std::size_t offset)
{
  offset = std::min(offset, this->Text.size());
  if (offset < this->Counted)
  {
    this->Counted = 0;
    this->Line = 1;
    this->LineStart = 0;
  }
  for (; this->Counted < offset; ++this->Counted)
  {
    if (this->Text[this->Counted] == '\n')
    {
      ++this->Line;
      this->LineStart = this->Counted + 1;
    }
  }
  return Position{ this->Line, offset - this->LineStart + 1 };
}

bool parseCell(std::string_view s, double& v)
{
  s = trim(s);
  if (s.empty() || s == "NaN" || s == "nan" || s == "-nan" || s == "N/A")
  {
    v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (s.front() == '+')
  {
    s.remove_prefix(1);
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string withoutNumbers(const std::string& message)
{
  std::string out;
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  for (std::size_t i = 0; i < message.size();)
  {
    const bool sign = (message[i] == '-' || message[i] == '+') && i + 1 < message.size() &&
      digit(message[i + 1]) && (i == 0 || !digit(message[i - 1]));
    if (!digit(message[i]) && !sign)
    {
      out += message[i++];
      continue;
    }
    i += sign ? 1 : 0;
    while (i < message.size() &&
      (digit(message[i]) ||
        (message[i] == '.' && i + 1 < message.size() && digit(message[i + 1])) ||
        ((message[i] == 'e' || message[i] == 'E') && i + 1 < message.size() &&
          (digit(message[i + 1]) || message[i + 1] == '-' || message[i + 1] == '+'))))
    {
      i += (message[i] == 'e' || message[i] == 'E') && !digit(message[i + 1]) ? 2 : 1;
    }
    out += '#';
  }
  return out;
}

std::vector<std::string> summariseBySensor(
  const std::vector<std::pair<std::string, std::string>>& messages)
{
  static const std::string placeholder = "<sensor>";
  struct Kind
  {
    std::string shape;
    std::string first; ///< the first message as it was
    std::vector<std::string> sensors;
  };
  std::vector<Kind> kinds;
  for (const auto& m : messages)
  {
    std::string shape = m.second;
    if (!m.first.empty())
    {
      // Whole words only ("arm" in "forearm" is not the sensor arm); "_" ends a word, so
      // "<sensor>_MAGN" is found.
      auto wordChar = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) != 0; };
      std::size_t at = shape.find(m.first);
      while (at != std::string::npos)
      {
        const std::size_t end = at + m.first.size();
        const bool whole =
          (at == 0 || !wordChar(shape[at - 1])) && (end == shape.size() || !wordChar(shape[end]));
        if (whole)
        {
          shape.replace(at, m.first.size(), placeholder);
          at = shape.find(m.first, at + placeholder.size());
        }
        else
        {
          at = shape.find(m.first, at + 1);
        }
      }
    }
    auto it =
      std::find_if(kinds.begin(), kinds.end(), [&](const Kind& k) { return k.shape == shape; });
    if (it == kinds.end())
    {
      kinds.push_back({ shape, m.second, {} });
      it = kinds.end() - 1;
    }
    if (std::find(it->sensors.begin(), it->sensors.end(), m.first) == it->sensors.end())
    {
      it->sensors.push_back(m.first);
    }
  }
  std::vector<std::string> lines;
  for (const auto& k : kinds)
  {
    if (k.sensors.size() < 2)
    {
      lines.push_back(k.first);
      continue;
    }
    std::string names;
    for (const auto& s : k.sensors)
    {
      names += (names.empty() ? "" : ", ") + s;
    }
    std::string text = k.shape;
    const std::string lead = placeholder + ": ";
    if (text.compare(0, lead.size(), lead) == 0)
    {
      text = text.substr(lead.size());
    }
    lines.push_back(names + " (" + std::to_string(k.sensors.size()) + " sensors): " + text);
  }
  return lines;
}

} // namespace text
} // namespace imu
