// SPDX-License-Identifier: BSD-3-Clause
// A few lines that walk a raw XBus byte stream for the tests, written apart
// from the codec under test (imu/live/xbus/XBus.h) so the two can check each other.
#ifndef imu_XBusScan_h
#define imu_XBusScan_h

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace
{

/// Walks a raw byte stream of well-formed frames (an independent scan, not
/// the codec under test): the MIDs in order and the packet counters of the
/// MTData2 frames (their first item, 0x1020).
void scanFrames(const std::vector<std::uint8_t>& b, std::vector<std::uint8_t>& mids,
  std::vector<std::uint32_t>& counters)
{
  std::size_t i = 0;
  while (i + 4 < b.size())
  {
    ASSERT_EQ(b[i], 0xFA) << "offset " << i;
    std::size_t len = b[i + 3], header = 4;
    if (len == 0xFF)
    {
      len = (static_cast<std::size_t>(b[i + 4]) << 8) | b[i + 5];
      header = 6;
    }
    ASSERT_LE(i + header + len + 1, b.size()) << "a frame cut off in the raw bytes";
    unsigned sum = 0;
    for (std::size_t k = i + 1; k < i + header + len + 1; ++k)
    {
      sum += b[k];
    }
    ASSERT_EQ(sum & 0xFF, 0u) << "checksum at offset " << i;
    mids.push_back(b[i + 2]);
    if (b[i + 2] == 0x36)
    {
      const std::uint8_t* p = &b[i + header];
      ASSERT_GE(len, 5u);
      ASSERT_EQ((p[0] << 8) | p[1], 0x1020);
      counters.push_back(static_cast<std::uint32_t>((p[3] << 8) | p[4]));
    }
    i += header + len + 1;
  }
  ASSERT_EQ(i, b.size());
}

} // namespace

#endif
