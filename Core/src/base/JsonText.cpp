// SPDX-License-Identifier: BSD-3-Clause
#include "imu/base/JsonText.h"

#include <iterator>
#include <set>
#include <vector>

namespace imu
{
namespace jsontext
{

namespace
{
using nlohmann::json;

/// A pointer into the text that counts how far nlohmann's lexer has read.
struct CountingIterator
{
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  const char* at = nullptr;
  std::size_t* read = nullptr;

  reference operator*() const { return *this->at; }
  CountingIterator& operator++()
  {
    ++this->at;
    if (this->read)
    {
      ++*this->read;
    }
    return *this;
  }
  CountingIterator operator++(int)
  {
    CountingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const CountingIterator& o) const { return this->at == o.at; }
  bool operator!=(const CountingIterator& o) const { return this->at != o.at; }
};

/// Builds the value from SAX events; every check that needs a position is here.
class Builder : public nlohmann::json_sax<json>
{
public:
  Builder(const std::string& text, std::size_t maxDepth, const std::size_t* read)
    : Text(text)
    , MaxDepth(maxDepth)
    , Read(read)
  {
  }

  json Root;
  std::map<std::string, Position> Keys;
  bool HasError = false;
  std::size_t ErrLine = 0, ErrColumn = 0;
  std::string ErrMessage;

  bool null() override { return this->put(json(nullptr)); }
  bool boolean(bool v) override { return this->put(json(v)); }
  bool number_integer(number_integer_t v) override { return this->put(json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return this->put(json(v)); }
  bool number_float(number_float_t v, const string_t&) override { return this->put(json(v)); }
  bool string(string_t& v) override { return this->put(json(std::move(v))); }
  bool binary(binary_t&) override { return this->fail(this->here(), "binary values are not JSON"); }

  bool start_object(std::size_t) override { return this->open(json::object()); }
  bool start_array(std::size_t) override { return this->open(json::array()); }
  bool end_object() override { return this->close(); }
  bool end_array() override { return this->close(); }

  bool key(string_t& k) override
  {
    Frame& f = this->Frames.back();
    const std::size_t start = this->keyStart();
    if (!f.names.insert(k).second)
    {
      return this->fail(start,
        "the key \"" + text::printable(k) + "\" appears twice in one object (line " +
          std::to_string(this->Keys[f.pointer + "/" + pointerToken(k)].line) +
          " has it already; which one counts would be a guess)");
    }
    f.key = k;
    this->Keys[f.pointer + "/" + pointerToken(k)] = this->positionAt(start);
    return true;
  }

  bool parse_error(std::size_t position, const std::string& lastToken,
    const nlohmann::detail::exception& ex) override
  {
    const std::size_t at = position > 0 ? position - 1 : 0;
    std::string what;
    if (ex.id == 406)
    {
      what = "the number " + text::printable(lastToken) + " is out of the range of a double";
    }
    else
    {
      // nlohmann's sentence without its prefix and without the token it read
      // (that can be the whole file): the token is shown bounded and printable.
      std::string sentence = ex.what();
      const std::size_t start = sentence.find("syntax error");
      sentence = start == std::string::npos ? std::string("syntax error") : sentence.substr(start);
      const std::size_t tail = sentence.find("; last read");
      if (tail != std::string::npos)
      {
        sentence.resize(tail);
      }
      what = "JSON " + text::printable(sentence, 200) +
        (lastToken.empty() ? std::string() : "; last read " + text::quote(lastToken));
    }
    return this->fail(at, what);
  }

private:
  struct Frame
  {
    json* value = nullptr;
    std::string pointer;
    std::string key;       // objects: the member being read
    std::size_t index = 0; // arrays: the next element
    std::set<std::string> names;
  };

  const std::string& Text;
  const std::size_t MaxDepth;
  const std::size_t* Read;
  std::vector<Frame> Frames;
  // Keys come in text order: positions counted in one pass (from the start
  // each time, 100k keys took a minute).
  text::LineCounter Lines{ this->Text };

  Position positionAt(std::size_t offset) { return this->Lines.at(offset); }

  std::size_t here() const { return *this->Read > 0 ? *this->Read - 1 : 0; }

  /// Where the key just read starts (its opening quote): the lexer has read
  /// up to and including the closing quote.
  std::size_t keyStart() const
  {
    std::size_t close = this->here();
    if (close >= this->Text.size())
    {
      return close;
    }
    for (std::size_t i = close; i-- > 0;)
    {
      if (this->Text[i] == '"')
      {
        std::size_t slashes = 0;
        for (std::size_t j = i; j-- > 0 && this->Text[j] == '\\';)
        {
          ++slashes;
        }
        if (slashes % 2 == 0)
        {
          return i;
        }
      }
    }
    return close;
  }

  bool fail(std::size_t offset, const std::string& message)
  {
    if (!this->HasError)
    {
      const Position p = this->positionAt(offset);
      this->HasError = true;
      this->ErrLine = p.line;
      this->ErrColumn = p.column;
      this->ErrMessage = message;
    }
    return false;
  }

  /// Places a value where the parser is: the root, the next array element or
  /// the current object member. Returns where it went.
  json* place(json&& v)
  {
    if (this->Frames.empty())
    {
      this->Root = std::move(v);
      return &this->Root;
    }
    Frame& f = this->Frames.back();
    if (f.value->is_array())
    {
      f.value->push_back(std::move(v));
      ++f.index;
      return &f.value->back();
    }
    json& slot = (*f.value)[f.key];
    slot = std::move(v);
    return &slot;
  }

  std::string childPointer() const
  {
    if (this->Frames.empty())
    {
      return std::string();
    }
    const Frame& f = this->Frames.back();
    return f.pointer + "/" + (f.value->is_array() ? std::to_string(f.index) : pointerToken(f.key));
  }

  bool put(json&& v)
  {
    this->place(std::move(v));
    return true;
  }

  bool open(json&& container)
  {
    if (this->Frames.size() >= this->MaxDepth)
    {
      return this->fail(this->here(),
        "objects and arrays nested deeper than " + std::to_string(this->MaxDepth) +
          " levels (no file of this kind needs that many)");
    }
    Frame f;
    f.pointer = this->childPointer();
    f.value = this->place(std::move(container));
    this->Frames.push_back(std::move(f));
    return true;
  }

  bool close()
  {
    this->Frames.pop_back();
    return true;
  }
};
} // namespace

ParseError::ParseError(std::size_t line, std::size_t column, const std::string& message)
  : imu::Error(line > 0
        ? "line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + message
        : message,
      std::string(), line, column, message)
{
}

Position Document::where(const std::string& pointer) const
{
  auto it = this->keys.find(pointer);
  if (it != this->keys.end())
  {
    return it->second;
  }
  return Position{ 1, 1 };
}

std::string pointerToken(const std::string& key)
{
  std::string out;
  for (char ch : key)
  {
    if (ch == '~')
    {
      out += "~0";
    }
    else if (ch == '/')
    {
      out += "~1";
    }
    else
    {
      out += ch;
    }
  }
  return out;
}

std::string describe(const json& v)
{
  switch (v.type())
  {
    case json::value_t::object:
      return "an object (" + std::to_string(v.size()) + " members)";
    case json::value_t::array:
      return "an array (" + std::to_string(v.size()) + " values)";
    case json::value_t::string:
      return "the string " + text::quote(v.get_ref<const std::string&>());
    case json::value_t::boolean:
      return v.get<bool>() ? "true" : "false";
    case json::value_t::null:
      return "null";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "the number " + text::printable(v.dump());
    default:
      return "a value that is not JSON";
  }
}

Document parse(const std::string& text, std::size_t maxDepth)
{
  std::size_t read = 0;
  Builder builder(text, maxDepth, &read);
  CountingIterator first{ text.data(), &read };
  CountingIterator last{ text.data() + text.size(), nullptr };
  bool ok = false;
  try
  {
    ok = json::sax_parse(first, last, &builder);
  }
  catch (const json::exception& e)
  {
    throw ParseError(0, 0, std::string("JSON error: ") + e.what());
  }
  if (!ok || builder.HasError)
  {
    if (!builder.HasError)
    {
      throw ParseError(0, 0, "JSON syntax error");
    }
    throw ParseError(builder.ErrLine, builder.ErrColumn, builder.ErrMessage);
  }
  Document d;
  d.value = std::move(builder.Root);
  d.keys = std::move(builder.Keys);
  return d;
}

} // namespace jsontext
} // namespace imu
