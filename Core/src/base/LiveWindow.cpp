// SPDX-License-Identifier: BSD-3-Clause
// The live window and the incremental bookkeeping (see imu/base/LiveWindow.h).
#include "imu/base/LiveWindow.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace imu
{
namespace stream
{

bool parseSampleIndex(const std::string& text, long long& value)
{
  std::size_t b = 0, e = text.size();
  while (b < e && text[b] == ' ')
  {
    ++b;
  }
  while (e > b && text[e - 1] == ' ')
  {
    --e;
  }
  if (b == e || e - b > 18)
  {
    return false;
  }
  long long v = 0;
  for (std::size_t i = b; i < e; ++i)
  {
    const char c = text[i];
    if (c < '0' || c > '9')
    {
      return false;
    }
    v = v * 10 + (c - '0'); // at most 18 digits: no overflow
  }
  value = v;
  return true;
}

bool isIdleLiveTable(const std::string& liveStream, const std::string& sessionId, std::size_t rows)
{
  return liveStream == "1" && sessionId.empty() && rows == 0;
}

bool liveWindowFromFields(const std::string& liveStream, const std::string& sessionId,
  const std::string& firstSample, const std::string& sessionSamples, std::size_t rows,
  LiveWindow& window)
{
  if (liveStream != "1" || (sessionId.empty() && firstSample.empty() && sessionSamples.empty()))
  {
    return false;
  }
  if (sessionId.empty())
  {
    throw std::invalid_argument("live table: field LiveSessionId is missing or empty");
  }
  long long first = 0, total = 0;
  if (!parseSampleIndex(firstSample, first))
  {
    throw std::invalid_argument(
      "live table: field LiveFirstSample '" + firstSample + "' is not a decimal sample index");
  }
  if (!parseSampleIndex(sessionSamples, total))
  {
    throw std::invalid_argument("live table: field LiveSessionSamples '" + sessionSamples +
      "' is not a decimal sample count");
  }
  if (static_cast<long long>(rows) > total || first > total - static_cast<long long>(rows))
  {
    throw std::invalid_argument("live table: the window (LiveFirstSample " + firstSample + ", " +
      std::to_string(rows) + " rows) ends after the session's LiveSessionSamples " +
      sessionSamples);
  }
  window.sessionId = sessionId;
  window.firstSample = first;
  window.rows = rows;
  window.finalRows = rows;
  return true;
}

void applyFinalSamples(const std::string& liveFinalSamples, LiveWindow& window)
{
  if (liveFinalSamples.empty())
  {
    return;
  }
  long long v = 0;
  if (!parseSampleIndex(liveFinalSamples, v))
  {
    throw std::invalid_argument("live table: field LiveFinalSamples '" + liveFinalSamples +
      "' is not a decimal sample index");
  }
  const long long rel = v - window.firstSample;
  window.finalRows = rel <= 0 ? 0 : std::min(window.rows, static_cast<std::size_t>(rel));
}

namespace
{
/// Same time stamp (NaN equal to NaN: a row that had none still has none).
bool sameTime(double a, double b)
{
  return a == b || (std::isnan(a) && std::isnan(b));
}
} // namespace

UpdatePlan IncrementalTracker::plan(
  const LiveWindow& window, const std::string& configKey, const double* time) const
{
  UpdatePlan p;
  p.reset = true;
  const std::size_t finalRows = std::min(window.finalRows, window.rows);
  p.newRows = finalRows;
  p.pendingRows = window.rows - finalRows;
  const long long first = window.firstSample;
  const long long end = first + static_cast<long long>(window.rows);
  const long long finalEnd = first + static_cast<long long>(finalRows);
  std::ostringstream why;
  if (!this->Active)
  {
    why << "first update";
  }
  else if (window.sessionId != this->Session)
  {
    why << "new session '" << window.sessionId << "' (was '" << this->Session << "')";
  }
  else if (configKey != this->Config)
  {
    why << "parameters or channels changed";
  }
  else if (first < this->PreviousFirst || end < this->PreviousEnd)
  {
    why << "the window moved backwards (samples " << first << " to " << end << ", before "
        << this->PreviousFirst << " to " << this->PreviousEnd << ")";
  }
  else if (this->Next < first)
  {
    why << "samples " << this->Next << " to " << first - 1
        << " left the window before they were processed (a gap beyond the window)";
  }
  else if (this->Next > end)
  {
    why << "the window ends at sample " << end << ", before the last processed sample "
        << this->Next - 1;
  }
  else if (this->Next > finalEnd)
  {
    why << "the input is final only up to sample " << finalEnd
        << ", before the last processed sample " << this->Next - 1;
  }
  else if (time && this->HaveLastTime && this->Next > first &&
    !sameTime(time[static_cast<std::size_t>(this->Next - 1 - first)], this->LastTime))
  {
    why.precision(17);
    why << "the time of sample " << this->Next - 1 << " changed (" << this->LastTime << " s, now "
        << time[static_cast<std::size_t>(this->Next - 1 - first)] << " s): not the same stream";
  }
  else
  {
    p.reset = false;
    p.cachedRows = static_cast<std::size_t>(this->Next - first);
    p.cacheOffset = static_cast<std::size_t>(first - this->PreviousFirst);
    p.newRows = finalRows - p.cachedRows;
    return p;
  }
  p.reason = why.str();
  return p;
}

void IncrementalTracker::commit(
  const LiveWindow& window, const std::string& configKey, std::size_t finalRows, const double* time)
{
  if (finalRows > window.rows)
  {
    throw std::invalid_argument("IncrementalTracker::commit: more final rows than the window has");
  }
  const bool continued =
    this->Active && window.sessionId == this->Session && configKey == this->Config;
  this->Updates = continued ? this->Updates + 1 : 1;
  this->Active = true;
  this->Session = window.sessionId;
  this->Config = configKey;
  this->PreviousFirst = window.firstSample;
  this->PreviousEnd = window.firstSample + static_cast<long long>(window.rows);
  this->Next = window.firstSample + static_cast<long long>(finalRows);
  this->HaveLastTime = time && finalRows > 0;
  this->LastTime = this->HaveLastTime ? time[finalRows - 1] : 0.0;
}

void IncrementalTracker::clear()
{
  *this = IncrementalTracker();
}

} // namespace stream
} // namespace imu
