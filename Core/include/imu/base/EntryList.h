// SPDX-License-Identifier: BSD-3-Clause
// The one grammar of the project's "key=value" lists: the base station's
// device mapping (deviceId=point), the skeleton's mapping file and property
// (segment=point) and the Trigno sensor list. Entries are separated by ',',
// ';' or new lines; '#' starts a comment that runs to the end of the line;
// blanks around keys and values are trimmed; empty entries are skipped.
// What a key or a value may be is the caller's to check (it knows what they
// name); every entry says where it stands for the caller's messages.
#ifndef imu_EntryList_h
#define imu_EntryList_h

#include "imu/base/Text.h"

#include <string>
#include <string_view>
#include <vector>

namespace imu
{
namespace text
{

struct Entry
{
  std::string text;        ///< the entry as written, trimmed
  std::string key;         ///< before the first '=', trimmed
  std::string value;       ///< after it, trimmed
  bool assignment = false; ///< the entry has a '=' (else key and value are empty)
  Position at;             ///< of its first character that is not blank
  std::size_t index = 0;   ///< 1-based among the entries
};

/// The entries of `list` in order (never throws).
std::vector<Entry> parseEntries(std::string_view list);

} // namespace text
} // namespace imu

#endif
