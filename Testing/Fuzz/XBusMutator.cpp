// SPDX-License-Identifier: BSD-3-Clause
// Testing/Fuzz/XBusMutator.h: frame splitting, this file's own frame encoder,
// and the frame-, item- and value-level edits.
#include "XBusMutator.h"

#include <cstring>
#include <limits>
#include <utility>

namespace imu
{
namespace fuzz
{

namespace
{
constexpr unsigned char Preamble = 0xFA;

std::uint8_t sumByte(const std::string& s, std::size_t from, std::size_t to)
{
  unsigned sum = 0;
  for (std::size_t i = from; i < to; ++i)
  {
    sum += static_cast<unsigned char>(s[i]);
  }
  return static_cast<std::uint8_t>(sum & 0xFF);
}

void put16(std::string& out, unsigned v)
{
  out += static_cast<char>((v >> 8) & 0xFF);
  out += static_cast<char>(v & 0xFF);
}

void put32(std::string& out, std::uint32_t v)
{
  put16(out, v >> 16);
  put16(out, v & 0xFFFF);
}

/// A value at the edges of one precision, big-endian, as the item's bytes.
std::string edgeValue(unsigned precision, Rng& rng)
{
  std::string out;
  switch (precision & 3)
  {
    case 0: // float32
    {
      static const float v[] = { 0.0f, -0.0f, 1.0f, -1.0f, 9.81f, 1e-45f, 1.17549435e-38f,
        3.40282347e38f, -3.40282347e38f, std::numeric_limits<float>::infinity(),
        -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(), 64.0f,
        64.0000076f, 2048.0f, 1e30f };
      float f = v[rng.below(sizeof(v) / sizeof(v[0]))];
      std::uint32_t bits;
      std::memcpy(&bits, &f, sizeof(bits));
      if (rng.oneIn(6))
      {
        bits = static_cast<std::uint32_t>(rng.next()); // any bit pattern, signalling NaNs included
      }
      put32(out, bits);
      break;
    }
    case 1: // fixed 12.20
    {
      static const std::uint32_t v[] = { 0u, 1u, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFFu, 0x00100000u,
        0xFFF00000u };
      put32(out, v[rng.below(sizeof(v) / sizeof(v[0]))]);
      break;
    }
    case 2: // fixed 16.32: fraction, then the signed whole part
    {
      static const std::uint32_t frac[] = { 0u, 1u, 0x80000000u, 0xFFFFFFFFu };
      static const unsigned whole[] = { 0u, 1u, 0x7FFFu, 0x8000u, 0xFFFFu };
      put32(out, frac[rng.below(4)]);
      put16(out, whole[rng.below(5)]);
      break;
    }
    default: // float64
    {
      static const double v[] = { 0.0, -0.0, 1.0, -1.0, 5e-324, 2.2250738585072014e-308,
        1.7976931348623157e308, -1.7976931348623157e308, std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(), 1e300 };
      double d = v[rng.below(sizeof(v) / sizeof(v[0]))];
      std::uint64_t bits;
      std::memcpy(&bits, &d, sizeof(bits));
      if (rng.oneIn(6))
      {
        bits = rng.next();
      }
      put32(out, static_cast<std::uint32_t>(bits >> 32));
      put32(out, static_cast<std::uint32_t>(bits & 0xFFFFFFFFu));
      break;
    }
  }
  return out;
}

std::size_t valueBytes(unsigned precision)
{
  switch (precision & 3)
  {
    case 2:
      return 6;
    case 3:
      return 8;
    default:
      return 4;
  }
}

struct Item
{
  unsigned id = 0;
  std::string data;
  int sizeDelta = 0; ///< added to the size byte (0: the true size)
};

std::vector<Item> splitItems(const std::string& payload, std::string& tail)
{
  std::vector<Item> items;
  std::size_t pos = 0;
  while (payload.size() - pos >= 3)
  {
    Item it;
    it.id = (static_cast<unsigned char>(payload[pos]) << 8) |
      static_cast<unsigned char>(payload[pos + 1]);
    const std::size_t size = static_cast<unsigned char>(payload[pos + 2]);
    if (size > payload.size() - pos - 3)
    {
      break;
    }
    it.data = payload.substr(pos + 3, size);
    items.push_back(std::move(it));
    pos += 3 + size;
  }
  tail = payload.substr(pos);
  return items;
}

std::string joinItems(const std::vector<Item>& items, const std::string& tail)
{
  std::string out;
  for (const auto& it : items)
  {
    put16(out, it.id);
    out += static_cast<char>((it.data.size() + static_cast<std::size_t>(it.sizeDelta)) & 0xFF);
    out += it.data;
  }
  return out + tail;
}

/// Ids the decoder knows (format bits 0) and their value counts (0: integer items).
struct KnownId
{
  unsigned id;
  int values;
};
const KnownId kKnown[] = { { 0x1020, 0 }, { 0x1060, 0 }, { 0x2010, 4 }, { 0x4020, 3 },
  { 0x8020, 3 }, { 0xC020, 3 } };

Item randomItem(Rng& rng)
{
  Item it;
  const KnownId& k = kKnown[rng.below(sizeof(kKnown) / sizeof(kKnown[0]))];
  if (k.values == 0)
  {
    it.id = k.id;
    const std::size_t n = k.id == 0x1020 ? 2 : 4;
    for (std::size_t i = 0; i < n; ++i)
    {
      it.data += static_cast<char>(rng.below(256));
    }
    return it;
  }
  const unsigned precision = static_cast<unsigned>(rng.below(4));
  const unsigned coordinates = rng.oneIn(3) ? static_cast<unsigned>(rng.below(4)) : 0u;
  it.id = k.id | precision | (coordinates << 2);
  for (int v = 0; v < k.values; ++v)
  {
    it.data += rng.oneIn(2) ? edgeValue(precision, rng) : std::string(valueBytes(precision), '\0');
  }
  return it;
}

} // namespace

std::string encodeXBusFrame(std::uint8_t mid, const std::string& payload, bool extended)
{
  std::string out;
  out += static_cast<char>(Preamble);
  out += static_cast<char>(0xFF);
  out += static_cast<char>(mid);
  if (payload.size() < 0xFF && !extended)
  {
    out += static_cast<char>(payload.size());
  }
  else
  {
    out += static_cast<char>(0xFF);
    put16(out, static_cast<unsigned>(payload.size() & 0xFFFF));
  }
  out += payload;
  out += static_cast<char>((0x100 - sumByte(out, 1, out.size())) & 0xFF);
  return out;
}

std::vector<XBusPiece> splitXBus(const std::string& s)
{
  std::vector<XBusPiece> pieces;
  std::string garbage;
  std::size_t pos = 0;
  auto flushGarbage = [&]()
  {
    if (!garbage.empty())
    {
      XBusPiece g;
      g.bytes = garbage;
      pieces.push_back(std::move(g));
      garbage.clear();
    }
  };
  while (pos < s.size())
  {
    if (static_cast<unsigned char>(s[pos]) == Preamble && s.size() - pos >= 5)
    {
      std::size_t len = static_cast<unsigned char>(s[pos + 3]);
      std::size_t header = 4;
      bool extended = false;
      if (len == 0xFF && s.size() - pos >= 7)
      {
        len =
          (static_cast<unsigned char>(s[pos + 4]) << 8) | static_cast<unsigned char>(s[pos + 5]);
        header = 6;
        extended = true;
      }
      const std::size_t total = header + len + 1;
      if (!(len == 0xFF && header == 4) && s.size() - pos >= total &&
        sumByte(s, pos + 1, pos + total) == 0)
      {
        flushGarbage();
        XBusPiece f;
        f.isFrame = true;
        f.bid = static_cast<std::uint8_t>(s[pos + 1]);
        f.mid = static_cast<std::uint8_t>(s[pos + 2]);
        f.payload = s.substr(pos + header, len);
        f.extended = extended && len < 0xFF;
        pieces.push_back(std::move(f));
        pos += total;
        continue;
      }
    }
    garbage += s[pos++];
  }
  flushGarbage();
  return pieces;
}

std::string joinXBus(const std::vector<XBusPiece>& pieces)
{
  std::string out;
  for (const auto& p : pieces)
  {
    if (!p.isFrame)
    {
      out += p.bytes;
      continue;
    }
    std::string f;
    f += static_cast<char>(Preamble);
    f += static_cast<char>(p.bid);
    f += static_cast<char>(p.mid);
    if (p.payload.size() < 0xFF && !p.extended)
    {
      f += static_cast<char>(p.payload.size());
    }
    else
    {
      f += static_cast<char>(0xFF);
      put16(f, static_cast<unsigned>(p.payload.size() & 0xFFFF));
    }
    f += p.payload;
    f += static_cast<char>((0x100 - sumByte(f, 1, f.size()) + p.checksumDelta) & 0xFF);
    out += f;
  }
  return out;
}

std::string randomMTData2(Rng& rng)
{
  std::vector<Item> items;
  for (std::size_t n = 1 + rng.below(5); n > 0; --n)
  {
    items.push_back(randomItem(rng));
  }
  return joinItems(items, std::string());
}

std::string XBusMutator::mutatePayload(const std::string& payload, Rng& rng) const
{
  std::string tail;
  std::vector<Item> items = splitItems(payload, tail);
  if (items.empty() || rng.oneIn(10))
  {
    items.push_back(randomItem(rng));
    return joinItems(items, tail);
  }
  Item& it = items[rng.below(items.size())];
  const unsigned precision = it.id & 3;
  switch (rng.below(10))
  {
    case 0: // another precision (values re-made to the right size)
    case 1:
    {
      const unsigned type = it.id & 0xFFF0;
      const unsigned p = static_cast<unsigned>(rng.below(4));
      const std::size_t values = it.data.size() / valueBytes(precision);
      it.id = type | (it.id & 0xC) | p;
      it.data.clear();
      for (std::size_t v = 0; v < values; ++v)
      {
        it.data += edgeValue(p, rng);
      }
      break;
    }
    case 2: // coordinate-system bits
      it.id = (it.id & ~0xCu) | (static_cast<unsigned>(rng.below(4)) << 2);
      break;
    case 3: // a value at the edges
    {
      const std::size_t vs = valueBytes(precision);
      if (it.data.size() >= vs)
      {
        const std::size_t k = rng.below(it.data.size() / vs);
        it.data.replace(k * vs, vs, edgeValue(precision, rng));
      }
      break;
    }
    case 4: // a size byte that lies
      it.sizeDelta = rng.oneIn(2) ? (rng.oneIn(2) ? 1 : -1) : static_cast<int>(rng.below(256));
      break;
    case 5: // data of the wrong length
      if (rng.oneIn(2) && !it.data.empty())
      {
        it.data.pop_back();
      }
      else
      {
        it.data += static_cast<char>(rng.below(256));
      }
      break;
    case 6: // duplicate an item (a later one wins or is counted)
      items.push_back(items[rng.below(items.size())]);
      break;
    case 7:
      items.erase(items.begin() + static_cast<std::ptrdiff_t>(rng.below(items.size())));
      break;
    case 8: // an id nobody knows, or a near one
      it.id =
        rng.oneIn(2) ? static_cast<unsigned>(rng.below(65536)) : (it.id ^ (1u << rng.below(16)));
      break;
    default: // stray bytes at the end
      tail = std::string(1 + rng.below(2), static_cast<char>(rng.below(256)));
      break;
  }
  return joinItems(items, tail);
}

std::string XBusMutator::mutate(const std::string& stream, std::size_t maxSize, Rng& rng) const
{
  if (rng.oneIn(6))
  {
    return mutateBytes(stream, maxSize, rng);
  }
  std::vector<XBusPiece> pieces = splitXBus(stream);
  std::vector<std::size_t> frames;
  for (std::size_t i = 0; i < pieces.size(); ++i)
  {
    if (pieces[i].isFrame)
    {
      frames.push_back(i);
    }
  }
  auto newFrame = [&]()
  {
    XBusPiece f;
    f.isFrame = true;
    f.mid = 0x36;
    f.payload = randomMTData2(rng);
    return f;
  };
  if (frames.empty())
  {
    pieces.insert(
      pieces.begin() + static_cast<std::ptrdiff_t>(rng.below(pieces.size() + 1)), newFrame());
  }
  else
  {
    const std::size_t at = frames[rng.below(frames.size())];
    XBusPiece& f = pieces[at];
    switch (rng.below(14))
    {
      case 0:
      case 1:
      case 2:
      case 3:
        if (f.mid == 0x36)
        {
          f.payload = this->mutatePayload(f.payload, rng);
        }
        else
        {
          f.payload = mutateBytes(f.payload, f.payload.size() + 8, rng);
        }
        break;
      case 4: // another MID: acknowledgements, Error (with or without a code), unknown
      {
        static const std::uint8_t mids[] = { 0x36, 0x42, 0x31, 0x11, 0x01, 0x1D, 0x3E, 0x3F, 0x41,
          0xC1, 0x37, 0x00, 0xFF, 0x7B };
        f.mid = mids[rng.below(sizeof(mids) / sizeof(mids[0]))];
        if (f.mid == 0x42 && rng.oneIn(2))
        {
          f.payload =
            rng.oneIn(2) ? std::string() : std::string(1, static_cast<char>(rng.below(256)));
        }
        break;
      }
      case 5: // a broken checksum
        f.checksumDelta = 1 + static_cast<int>(rng.below(255));
        break;
      case 6: // the extended length for a short payload (not allowed), or a long payload
        if (rng.oneIn(2))
        {
          f.extended = true;
        }
        else
        {
          static const std::size_t sizes[] = { 254, 255, 256, 2047, 2048, 2049 };
          f.payload.resize(sizes[rng.below(6)], static_cast<char>(rng.below(256)));
        }
        break;
      case 7: // duplicate (the same counter twice) or add a new frame
        pieces.insert(
          pieces.begin() + static_cast<std::ptrdiff_t>(at), rng.oneIn(2) ? f : newFrame());
        break;
      case 8:
        pieces.erase(pieces.begin() + static_cast<std::ptrdiff_t>(at));
        break;
      case 9: // swap two frames (counters out of order)
        std::swap(pieces[at], pieces[frames[rng.below(frames.size())]]);
        break;
      case 10: // cut a frame (its bytes become garbage before the next)
      {
        XBusPiece g;
        const std::string whole = joinXBus({ f });
        g.bytes = whole.substr(0, rng.below(whole.size()));
        pieces[at] = g;
        break;
      }
      case 11: // stray bytes with preambles between frames
      {
        XBusPiece g;
        const std::size_t n = 1 + rng.below(8);
        for (std::size_t i = 0; i < n; ++i)
        {
          g.bytes += rng.oneIn(3) ? static_cast<char>(Preamble) : static_cast<char>(rng.below(256));
        }
        pieces.insert(pieces.begin() + static_cast<std::ptrdiff_t>(at + rng.below(2)), g);
        break;
      }
      case 12: // a declared length beyond the payload, unfixed (a frame that never completes)
      {
        XBusPiece g;
        g.bytes = joinXBus({ f });
        if (g.bytes.size() > 3)
        {
          g.bytes[3] =
            static_cast<char>(rng.oneIn(2) ? 0xFE : (static_cast<unsigned char>(g.bytes[3]) + 1));
        }
        pieces[at] = g;
        break;
      }
      default: // many copies of a frame (a long stream)
      {
        const std::size_t k = 1 + rng.below(64);
        const XBusPiece copy = f;
        pieces.insert(pieces.begin() + static_cast<std::ptrdiff_t>(at), k, copy);
        break;
      }
    }
  }
  std::string out = joinXBus(pieces);
  if (out.size() > maxSize)
  {
    return mutateBytes(stream, maxSize, rng);
  }
  return out;
}

} // namespace fuzz
} // namespace imu
