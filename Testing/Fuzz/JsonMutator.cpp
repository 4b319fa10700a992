// SPDX-License-Identifier: BSD-3-Clause
// Testing/Fuzz/JsonMutator.h: a JSON tree that keeps literals as written, its
// parser and writer, and the structure-aware edits.
#include "JsonMutator.h"

#include <algorithm>
#include <cstring>
#include <utility>

namespace imu
{
namespace fuzz
{

namespace
{

class TreeParser
{
public:
  explicit TreeParser(const std::string& text)
    : Text(text)
  {
  }

  bool document(JsonNode& out)
  {
    this->skipSpace();
    if (!this->value(out, 0))
    {
      return false;
    }
    this->skipSpace();
    return this->Pos == this->Text.size();
  }

private:
  const std::string& Text;
  std::size_t Pos = 0;

  void skipSpace()
  {
    while (this->Pos < this->Text.size() &&
      std::strchr(" \t\r\n", this->Text[this->Pos]) != nullptr && this->Text[this->Pos] != '\0')
    {
      ++this->Pos;
    }
  }

  bool literal(const char* word)
  {
    const std::size_t n = std::strlen(word);
    if (this->Text.compare(this->Pos, n, word) == 0)
    {
      this->Pos += n;
      return true;
    }
    return false;
  }

  /// The characters of a string after its opening quote, escapes as written.
  bool stringBody(std::string& out)
  {
    const std::size_t begin = this->Pos;
    while (this->Pos < this->Text.size())
    {
      const char c = this->Text[this->Pos];
      if (c == '\\')
      {
        this->Pos += 2;
        continue;
      }
      if (c == '"')
      {
        out = this->Text.substr(begin, this->Pos - begin);
        ++this->Pos;
        return true;
      }
      ++this->Pos;
    }
    return false;
  }

  /// A value nested deeper than the tree keeps: its text up to the matching
  /// bracket (strings skipped), kept verbatim.
  bool raw(JsonNode& out)
  {
    const std::size_t begin = this->Pos;
    std::size_t depth = 0;
    while (this->Pos < this->Text.size())
    {
      const char c = this->Text[this->Pos++];
      if (c == '"')
      {
        std::string ignored;
        if (!this->stringBody(ignored))
        {
          return false;
        }
      }
      else if (c == '[' || c == '{')
      {
        ++depth;
      }
      else if (c == ']' || c == '}')
      {
        if (depth == 0)
        {
          return false;
        }
        if (--depth == 0)
        {
          out.kind = JsonNode::Kind::Raw;
          out.text = this->Text.substr(begin, this->Pos - begin);
          return true;
        }
      }
    }
    return false;
  }

  bool value(JsonNode& out, std::size_t depth)
  {
    if (this->Pos >= this->Text.size())
    {
      return false;
    }
    const char c = this->Text[this->Pos];
    if ((c == '[' || c == '{') && depth >= ParseDepth)
    {
      return this->raw(out);
    }
    if (c == '{')
    {
      ++this->Pos;
      out.kind = JsonNode::Kind::Object;
      this->skipSpace();
      if (this->Pos < this->Text.size() && this->Text[this->Pos] == '}')
      {
        ++this->Pos;
        return true;
      }
      while (true)
      {
        this->skipSpace();
        if (this->Pos >= this->Text.size() || this->Text[this->Pos] != '"')
        {
          return false;
        }
        ++this->Pos;
        std::string key;
        if (!this->stringBody(key))
        {
          return false;
        }
        this->skipSpace();
        if (this->Pos >= this->Text.size() || this->Text[this->Pos] != ':')
        {
          return false;
        }
        ++this->Pos;
        this->skipSpace();
        JsonNode v;
        if (!this->value(v, depth + 1))
        {
          return false;
        }
        out.keys.push_back(std::move(key));
        out.items.push_back(std::move(v));
        this->skipSpace();
        if (this->Pos < this->Text.size() && this->Text[this->Pos] == ',')
        {
          ++this->Pos;
          continue;
        }
        if (this->Pos < this->Text.size() && this->Text[this->Pos] == '}')
        {
          ++this->Pos;
          return true;
        }
        return false;
      }
    }
    if (c == '[')
    {
      ++this->Pos;
      out.kind = JsonNode::Kind::Array;
      this->skipSpace();
      if (this->Pos < this->Text.size() && this->Text[this->Pos] == ']')
      {
        ++this->Pos;
        return true;
      }
      while (true)
      {
        this->skipSpace();
        JsonNode v;
        if (!this->value(v, depth + 1))
        {
          return false;
        }
        out.items.push_back(std::move(v));
        this->skipSpace();
        if (this->Pos < this->Text.size() && this->Text[this->Pos] == ',')
        {
          ++this->Pos;
          continue;
        }
        if (this->Pos < this->Text.size() && this->Text[this->Pos] == ']')
        {
          ++this->Pos;
          return true;
        }
        return false;
      }
    }
    if (c == '"')
    {
      ++this->Pos;
      out.kind = JsonNode::Kind::String;
      return this->stringBody(out.text);
    }
    if (this->literal("true"))
    {
      out.kind = JsonNode::Kind::Bool;
      out.text = "true";
      return true;
    }
    if (this->literal("false"))
    {
      out.kind = JsonNode::Kind::Bool;
      out.text = "false";
      return true;
    }
    if (this->literal("null"))
    {
      out.kind = JsonNode::Kind::Null;
      return true;
    }
    // A number: any run of number-like characters (kept verbatim).
    const std::size_t begin = this->Pos;
    while (this->Pos < this->Text.size() &&
      std::strchr("0123456789+-.eEinfatyINFATY", this->Text[this->Pos]) != nullptr &&
      this->Text[this->Pos] != '\0')
    {
      ++this->Pos;
    }
    if (this->Pos == begin)
    {
      return false;
    }
    out.kind = JsonNode::Kind::Number;
    out.text = this->Text.substr(begin, this->Pos - begin);
    return true;
  }
};

void indent(std::string& out, bool pretty, std::size_t level)
{
  if (pretty)
  {
    out += '\n';
    out.append(2 * level, ' ');
  }
}

void write(const JsonNode& n, bool pretty, std::size_t level, std::string& out)
{
  // Wrapping levels are written flat (no recursion: they may be very deep).
  for (std::size_t i = 0; i < n.wrap; ++i)
  {
    out += n.wrapObject ? "{\"k\":" : "[";
  }
  switch (n.kind)
  {
    case JsonNode::Kind::Null:
      out += "null";
      break;
    case JsonNode::Kind::Bool:
    case JsonNode::Kind::Number:
    case JsonNode::Kind::Raw:
      out += n.text;
      break;
    case JsonNode::Kind::String:
      out += '"';
      out += n.text;
      out += '"';
      break;
    case JsonNode::Kind::Array:
      out += '[';
      for (std::size_t i = 0; i < n.items.size(); ++i)
      {
        out += i ? "," : "";
        indent(out, pretty, level + 1);
        write(n.items[i], pretty, level + 1, out);
      }
      if (!n.items.empty())
      {
        indent(out, pretty, level);
      }
      out += ']';
      break;
    case JsonNode::Kind::Object:
      out += '{';
      for (std::size_t i = 0; i < n.items.size(); ++i)
      {
        out += i ? "," : "";
        indent(out, pretty, level + 1);
        out += '"';
        out += n.keys[i];
        out += pretty ? "\": " : "\":";
        write(n.items[i], pretty, level + 1, out);
      }
      if (!n.items.empty())
      {
        indent(out, pretty, level);
      }
      out += '}';
      break;
  }
  for (std::size_t i = 0; i < n.wrap; ++i)
  {
    out += n.wrapObject ? "}" : "]";
  }
}

/// Every node of the tree (pre-order) with its parent (nullptr for the root).
void collect(JsonNode& n, JsonNode* parent, std::vector<std::pair<JsonNode*, JsonNode*>>& out)
{
  out.emplace_back(&n, parent);
  for (auto& c : n.items)
  {
    collect(c, &n, out);
  }
}

std::size_t countNodes(const JsonNode& n)
{
  std::size_t k = 1;
  for (const auto& c : n.items)
  {
    k += countNodes(c);
  }
  return k;
}

const std::vector<std::string>& stringEdges()
{
  static const std::vector<std::string> v = { "", " ", "n/a", "N/A", "\\u0000", "a\\u0000b",
    "\\ud800", "\\udc00x", "\\ud83d\\ude00", "\\x41", "\\", "\\\\", "\\\"", "\\/",
    "\\b\\f\\n\\r\\t", "\\u00e9", "\xc3\xa9", "\xff\xfe", "\xed\xa0\x80", "\x7f", "\t", "~", "/",
    "~0~1", "0", "1e400", "-0", "true", "null", "a=b", "a,b", "a;b", "#", "tracksys-imu",
    "sub-01" };
  return v;
}

} // namespace

bool parseJsonTree(const std::string& text, JsonNode& out)
{
  out = JsonNode();
  TreeParser p(text);
  return p.document(out);
}

std::string writeJsonTree(const JsonNode& node, bool pretty)
{
  std::string out;
  write(node, pretty, 0, out);
  if (pretty)
  {
    out += '\n';
  }
  return out;
}

JsonMutator::JsonMutator(std::vector<std::string> keys, std::vector<std::string> strings,
  std::vector<std::string> snippets)
  : Keys(std::move(keys))
  , Strings(std::move(strings))
  , Snippets(std::move(snippets))
{
  if (this->Keys.empty())
  {
    this->Keys.push_back("k");
  }
  if (this->Strings.empty())
  {
    this->Strings.push_back("s");
  }
}

JsonNode JsonMutator::randomValue(Rng& rng) const
{
  JsonNode v;
  switch (rng.below(8))
  {
    case 0:
      v.kind = JsonNode::Kind::Null;
      break;
    case 1:
      v.kind = JsonNode::Kind::Bool;
      v.text = rng.oneIn(2) ? "true" : "false";
      break;
    case 2:
    case 3:
      v.kind = JsonNode::Kind::Number;
      v.text = rng.pick(edgeNumbers());
      if (v.text.empty())
      {
        v.text = "0";
      }
      break;
    case 4:
      v.kind = JsonNode::Kind::String;
      v.text = rng.oneIn(2) ? rng.pick(this->Strings) : rng.pick(stringEdges());
      break;
    case 5:
      v.kind = JsonNode::Kind::Array;
      for (std::size_t i = rng.below(4); i > 0; --i)
      {
        JsonNode e;
        e.kind = JsonNode::Kind::Number;
        e.text = rng.pick(edgeNumbers());
        if (e.text.empty())
        {
          e.text = "1";
        }
        v.items.push_back(e);
      }
      break;
    case 6:
      if (!this->Snippets.empty() && parseJsonTree(rng.pick(this->Snippets), v))
      {
        break;
      }
      v.kind = JsonNode::Kind::Object;
      break;
    default:
      v.kind = JsonNode::Kind::Object;
      if (!rng.oneIn(3))
      {
        v.keys.push_back(rng.pick(this->Keys));
        JsonNode e;
        e.kind = JsonNode::Kind::Number;
        e.text = "1";
        v.items.push_back(e);
      }
      break;
  }
  return v;
}

void JsonMutator::mutateTree(JsonNode& root, Rng& rng) const
{
  std::vector<std::pair<JsonNode*, JsonNode*>> nodes;
  collect(root, nullptr, nodes);
  auto& chosen = nodes[rng.below(nodes.size())];
  JsonNode& n = *chosen.first;
  JsonNode* parent = chosen.second;
  static const std::size_t depths[] = { 1, 2, 3, 8, 64, 100, 200, 255, 256, 257, 500, 512, 1000,
    1024, 5000, 20000 };
  static const std::size_t counts[] = { 0, 1, 2, 3, 4, 5, 6, 9, 10, 16, 17, 100, 1000 };

  switch (rng.below(14))
  {
    case 0: // a number at the edges, or any scalar replaced by one
    {
      std::string t = rng.pick(edgeNumbers());
      if (t.empty())
      {
        t = "0";
      }
      if (n.kind == JsonNode::Kind::Number || rng.oneIn(3))
      {
        n = JsonNode();
        n.kind = JsonNode::Kind::Number;
        n.text = t;
      }
      else
      {
        // Prefer numbers: find one.
        std::vector<JsonNode*> numbers;
        for (auto& p : nodes)
        {
          if (p.first->kind == JsonNode::Kind::Number)
          {
            numbers.push_back(p.first);
          }
        }
        JsonNode* target = numbers.empty() ? &n : numbers[rng.below(numbers.size())];
        *target = JsonNode();
        target->kind = JsonNode::Kind::Number;
        target->text = t;
      }
      break;
    }
    case 1: // tweak a number literal
    {
      std::vector<JsonNode*> numbers;
      for (auto& p : nodes)
      {
        if (p.first->kind == JsonNode::Kind::Number)
        {
          numbers.push_back(p.first);
        }
      }
      if (numbers.empty())
      {
        n = this->randomValue(rng);
        break;
      }
      std::string& t = numbers[rng.below(numbers.size())]->text;
      switch (rng.below(7))
      {
        case 0:
          t = (!t.empty() && t[0] == '-') ? t.substr(1) : "-" + t;
          break;
        case 1:
          t += "0";
          break;
        case 2:
          t += rng.pick(
            std::vector<std::string>{ "e308", "e309", "e-308", "e-324", "e400", "e+1", "e-1" });
          break;
        case 3:
          t += ".5";
          break;
        case 4:
          t = t + t.substr(0, std::min<std::size_t>(t.size(), 8));
          break;
        case 5:
          if (!t.empty())
          {
            char& d = t[rng.below(t.size())];
            if (d >= '0' && d <= '8')
            {
              ++d;
            }
            else if (d == '9')
            {
              d = '0';
            }
          }
          break;
        default:
          t = std::string(1 + rng.below(400), '9');
          break;
      }
      if (t.empty())
      {
        t = "0";
      }
      break;
    }
    case 2: // another kind of value
      n = this->randomValue(rng);
      break;
    case 3: // duplicate a member (same key) or an element
      if (parent && parent->kind == JsonNode::Kind::Object)
      {
        const std::size_t i = static_cast<std::size_t>(&n - parent->items.data());
        JsonNode copy = rng.oneIn(2) ? n : this->randomValue(rng);
        const std::string key = parent->keys[i];
        const std::size_t at = rng.below(parent->items.size() + 1);
        parent->items.insert(
          parent->items.begin() + static_cast<std::ptrdiff_t>(at), std::move(copy));
        parent->keys.insert(parent->keys.begin() + static_cast<std::ptrdiff_t>(at), key);
      }
      else if (parent && parent->kind == JsonNode::Kind::Array)
      {
        JsonNode copy = n;
        parent->items.insert(
          parent->items.begin() + static_cast<std::ptrdiff_t>(rng.below(parent->items.size() + 1)),
          std::move(copy));
      }
      else if (n.kind == JsonNode::Kind::Object && !n.items.empty())
      {
        const std::size_t i = rng.below(n.items.size());
        JsonNode copy = n.items[i];
        const std::string key = n.keys[i];
        n.items.push_back(std::move(copy));
        n.keys.push_back(key);
      }
      break;
    case 4: // rename a member, or add one with a dictionary key
    {
      std::vector<JsonNode*> objects;
      for (auto& p : nodes)
      {
        if (p.first->kind == JsonNode::Kind::Object)
        {
          objects.push_back(p.first);
        }
      }
      if (objects.empty())
      {
        n = this->randomValue(rng);
        break;
      }
      JsonNode& o = *objects[rng.below(objects.size())];
      if (!o.items.empty() && rng.oneIn(2))
      {
        std::string& k = o.keys[rng.below(o.keys.size())];
        k = rng.oneIn(4) ? rng.pick(stringEdges()) : rng.pick(this->Keys);
      }
      else
      {
        o.keys.push_back(rng.pick(this->Keys));
        o.items.push_back(this->randomValue(rng));
      }
      break;
    }
    case 5: // delete
      if (parent)
      {
        const std::size_t i = static_cast<std::size_t>(&n - parent->items.data());
        parent->items.erase(parent->items.begin() + static_cast<std::ptrdiff_t>(i));
        if (parent->kind == JsonNode::Kind::Object)
        {
          parent->keys.erase(parent->keys.begin() + static_cast<std::ptrdiff_t>(i));
        }
      }
      else
      {
        n.items.clear();
        n.keys.clear();
      }
      break;
    case 6: // copy a subtree somewhere else
    {
      std::vector<JsonNode*> containers;
      for (auto& p : nodes)
      {
        if (p.first->kind == JsonNode::Kind::Array || p.first->kind == JsonNode::Kind::Object)
        {
          containers.push_back(p.first);
        }
      }
      if (containers.empty() || countNodes(n) > 2000)
      {
        break;
      }
      JsonNode copy = n;
      JsonNode& c = *containers[rng.below(containers.size())];
      c.items.push_back(std::move(copy));
      if (c.kind == JsonNode::Kind::Object)
      {
        c.keys.push_back(rng.pick(this->Keys));
      }
      break;
    }
    case 7: // repeat an array's element to a count at the edges
    {
      std::vector<JsonNode*> arrays;
      for (auto& p : nodes)
      {
        if (p.first->kind == JsonNode::Kind::Array)
        {
          arrays.push_back(p.first);
        }
      }
      if (arrays.empty())
      {
        n = this->randomValue(rng);
        break;
      }
      JsonNode& a = *arrays[rng.below(arrays.size())];
      const std::size_t want = counts[rng.below(sizeof(counts) / sizeof(counts[0]))];
      if (a.items.empty())
      {
        JsonNode e;
        e.kind = JsonNode::Kind::Number;
        e.text = "0";
        a.items.push_back(e);
      }
      const JsonNode model = a.items[rng.below(a.items.size())];
      if (countNodes(model) * want > 20000)
      {
        break;
      }
      a.items.resize(want, model);
      break;
    }
    case 8: // deep nesting
      n.wrap = depths[rng.below(sizeof(depths) / sizeof(depths[0]))];
      n.wrapObject = rng.oneIn(3);
      break;
    case 9: // strings
    {
      std::vector<JsonNode*> strings;
      for (auto& p : nodes)
      {
        if (p.first->kind == JsonNode::Kind::String)
        {
          strings.push_back(p.first);
        }
      }
      JsonNode* s = strings.empty() ? &n : strings[rng.below(strings.size())];
      if (s->kind != JsonNode::Kind::String)
      {
        *s = JsonNode();
        s->kind = JsonNode::Kind::String;
      }
      switch (rng.below(4))
      {
        case 0:
          s->text = rng.pick(this->Strings);
          break;
        case 1:
          s->text = rng.pick(stringEdges());
          break;
        case 2:
          s->text.insert(rng.below(s->text.size() + 1), rng.pick(stringEdges()));
          break;
        default:
        {
          std::string unit = s->text.empty() ? std::string("x") : s->text;
          std::string longer;
          const std::size_t times = 1 + rng.below(2000);
          while (longer.size() < times && longer.size() < 8192)
          {
            longer += unit;
          }
          s->text = longer;
          break;
        }
      }
      break;
    }
    case 10: // swap two members or elements
      if (n.items.size() >= 2)
      {
        const std::size_t a = rng.below(n.items.size()), b = rng.below(n.items.size());
        std::swap(n.items[a], n.items[b]);
        if (n.kind == JsonNode::Kind::Object)
        {
          std::swap(n.keys[a], n.keys[b]);
        }
      }
      break;
    case 11: // a snippet of the format
      if (!this->Snippets.empty())
      {
        JsonNode s;
        if (parseJsonTree(rng.pick(this->Snippets), s))
        {
          n = std::move(s);
        }
      }
      break;
    case 12: // byte edits inside a raw (very deep) value or a literal
    {
      if (n.kind == JsonNode::Kind::Raw || n.kind == JsonNode::Kind::Number ||
        n.kind == JsonNode::Kind::String)
      {
        n.text = mutateBytes(n.text, n.text.size() + 16, rng);
        if (n.kind == JsonNode::Kind::Number && n.text.empty())
        {
          n.text = "0";
        }
      }
      break;
    }
    default: // unwrap one level of nesting (the opposite of case 8)
      if (n.wrap > 0)
      {
        n.wrap = n.wrap / 2;
      }
      else if ((n.kind == JsonNode::Kind::Array || n.kind == JsonNode::Kind::Object) &&
        !n.items.empty())
      {
        JsonNode inner = n.items[rng.below(n.items.size())];
        n = std::move(inner);
      }
      break;
  }
}

std::string JsonMutator::mutate(const std::string& text, std::size_t maxSize, Rng& rng) const
{
  JsonNode root;
  if (rng.oneIn(5) || !parseJsonTree(text, root))
  {
    return mutateBytes(text, maxSize, rng);
  }
  const std::size_t edits = 1 + (rng.oneIn(3) ? rng.below(4) : 0);
  for (std::size_t i = 0; i < edits; ++i)
  {
    this->mutateTree(root, rng);
  }
  std::string out = writeJsonTree(root, rng.oneIn(2));
  if (out.size() > maxSize)
  {
    return mutateBytes(text, maxSize, rng);
  }
  return out;
}

std::string JsonMutator::crossOver(
  const std::string& into, const std::string& from, std::size_t maxSize, Rng& rng) const
{
  JsonNode a, b;
  if (!parseJsonTree(into, a) || !parseJsonTree(from, b))
  {
    return into.substr(0, maxSize);
  }
  std::vector<std::pair<JsonNode*, JsonNode*>> na, nb;
  collect(a, nullptr, na);
  collect(b, nullptr, nb);
  *na[rng.below(na.size())].first = *nb[rng.below(nb.size())].first;
  std::string out = writeJsonTree(a, rng.oneIn(2));
  return out.size() <= maxSize ? out : into.substr(0, maxSize);
}

} // namespace fuzz
} // namespace imu
