// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/Text.h"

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

} // namespace text
} // namespace imu
