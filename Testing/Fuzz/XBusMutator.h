// SPDX-License-Identifier: BSD-3-Clause
// Structure-aware mutation of XBus byte streams (the MTi protocol, see
// Core/include/imu/live/xbus/XBus.h) for the XBus and .xbuscap targets.
//
// A flipped byte almost always breaks a frame's checksum, so byte mutations
// test the resynchronisation and little else. This mutator splits a stream
// into frames and the bytes between them, edits frames as frames (MID,
// MTData2 items: data ids with every precision and coordinate bit, item
// sizes, values at the edges of float32, fixed 12.20, fixed 16.32 and
// float64) and writes them back with a correct checksum and length, so the
// decoder behind the framing is reached; some edits break the framing on
// purpose (checksum, declared and extended length, cut frames, stray
// preambles). Frames are written by this file's own encoder, not the
// project's, so the mutator does not share a bug with the code under test.
#ifndef imu_XBusMutator_h
#define imu_XBusMutator_h

#include "FuzzSupport.h"

#include <cstdint>
#include <string>
#include <vector>

namespace imu
{
namespace fuzz
{

struct XBusPiece
{
  bool isFrame = false;
  std::string bytes;       ///< non-frame bytes (isFrame false)
  std::uint8_t bid = 0xFF; ///< frame fields (isFrame true)
  std::uint8_t mid = 0x36;
  std::string payload;
  bool extended = false; ///< written with the 2-byte length even when short
  int checksumDelta = 0; ///< added to the correct checksum (0: valid)
};

/// Splits a stream into frames with a valid checksum and the bytes between.
std::vector<XBusPiece> splitXBus(const std::string& stream);
std::string joinXBus(const std::vector<XBusPiece>& pieces);
/// One frame in this file's own encoding (valid checksum).
std::string encodeXBusFrame(std::uint8_t mid, const std::string& payload, bool extended = false);

/// An MTData2 payload of a few items with random ids, precisions and values.
std::string randomMTData2(Rng& rng);

class XBusMutator
{
public:
  std::string mutate(const std::string& stream, std::size_t maxSize, Rng& rng) const;
  /// One edit of an MTData2 payload (items, sizes, values).
  std::string mutatePayload(const std::string& payload, Rng& rng) const;
};

} // namespace fuzz
} // namespace imu

#endif
