// SPDX-License-Identifier: BSD-3-Clause
// The live window (the data contract of a live stream between stages) and
// the bookkeeping that lets a pipeline stage process only the samples that
// are new since its last update. The stages' own streams build on it:
// imu/fusion/OrientationStream.h, imu/body/SkeletonStream.h.
//
// The live table contract (README, issue #6): a live source's output is a
// window of the session, row k being session sample `firstSample + k`; the
// window only moves forward and consecutive windows overlap. A stage that
// carries state (causal filter, online fusion) keeps the session sample index
// of the next row it has not processed yet. On each update:
//   - rows of the window with index < next were computed before: their output
//     is copied from the previous output (the cache, bounded by the window);
//   - rows with index >= next are computed now, continuing the state;
//   - it starts afresh (reset) from row 0 of the window when the session id
//     changed, the configuration changed (parameters, channel set), the window
//     moved backwards (its first sample or its end before what was seen), the
//     window skipped samples that were never processed (a gap beyond the
//     window), or the time stamp of the last processed sample differs in the
//     new window (the input is not the same stream).
// Because the state is carried sample by sample, the output of every row is
// what processing the whole session at once would give (from the first
// sample of the session, or of the window where a reset happened).
#ifndef imu_LiveWindow_h
#define imu_LiveWindow_h

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace imu
{
namespace stream
{

/// Where the current live window lies in its session.
struct LiveWindow
{
  std::string sessionId;     ///< unique per session (LiveSessionId)
  long long firstSample = 0; ///< session index of row 0 (LiveFirstSample)
  std::size_t rows = 0;      ///< rows in the window
  /// Rows [0, finalRows) hold final input; the rest an upstream stage has not
  /// computed yet (field LiveFinalSamples, see applyFinalSamples). = rows
  /// unless told otherwise.
  std::size_t finalRows = 0;
};

/**
 * Parses a session sample index (LiveFirstSample, LiveSessionSamples):
 * decimal digits only, optional surrounding spaces, no sign, at most 18
 * digits. False (value untouched) otherwise.
 */
bool parseSampleIndex(const std::string& text, long long& value);

/**
 * True for the table of a live station without a session (imu::live::
 * LiveSession::window before the first start, or after a start that failed):
 * LiveStream "1", no LiveSessionId and no rows. Every stage passes it on
 * unchanged and quietly: there is nothing to compute and nothing is wrong.
 */
bool isIdleLiveTable(const std::string& liveStream, const std::string& sessionId, std::size_t rows);

/**
 * The live window of a table from its field-data strings (the live contract:
 * LiveStream, LiveSessionId, LiveFirstSample, LiveSessionSamples; empty
 * strings for absent ones) and its number of rows. Returns false when the
 * table is not a live window: LiveStream is not "1", or it is but none of the
 * three window fields is there (a table only flagged live, with no place in a
 * session: it can only be processed as a whole). Throws std::invalid_argument
 * naming the field and its value when a live table's fields are malformed:
 * empty session id, an index that is not a decimal number, or a window that
 * ends after the samples the session has produced.
 */
bool liveWindowFromFields(const std::string& liveStream, const std::string& sessionId,
  const std::string& firstSample, const std::string& sessionSamples, std::size_t rows,
  LiveWindow& window);

/**
 * An incremental stage that could not compute every row of its window yet
 * (online VQF before its first step) says so in its output's field-data
 * string LiveFinalSamples: the session index of its first row that is not
 * final (its window's first sample + final rows). A stage downstream must not
 * carry state over such rows: it computes rows [0, finalRows) only, gives NaN
 * for the rest and passes the bound on. This applies that field (empty: no
 * limit) to `window` (finalRows = clamp(value - firstSample, 0, rows)).
 * Throws std::invalid_argument naming the field and value when malformed.
 */
void applyFinalSamples(const std::string& liveFinalSamples, LiveWindow& window);

/// What one update of an incremental stage has to do.
struct UpdatePlan
{
  bool reset = false;         ///< the state starts afresh; nothing is copied
  std::string reason;         ///< why it was reset (empty when it continues)
  std::size_t cachedRows = 0; ///< rows [0, cachedRows) come from the previous output
  std::size_t cacheOffset =
    0;                     ///< row r of the window is row r + cacheOffset of the previous output
  std::size_t newRows = 0; ///< rows [cachedRows, cachedRows + newRows) are computed now
  /// Rows after those (the input is not final there: NaN, computed later).
  std::size_t pendingRows = 0;
};

/**
 * The bookkeeping of one incremental stage (see the header comment): plan()
 * before the update, commit() after it. Not thread-safe (one per algorithm).
 */
class IncrementalTracker
{
public:
  /**
   * Decides for `window` (its time column `time`, window.rows values, may be
   * nullptr to skip the time check) and the stage's configuration key (any
   * string that changes when parameters or the channel set change).
   */
  UpdatePlan plan(const LiveWindow& window, const std::string& configKey, const double* time) const;

  /**
   * Records that rows [0, finalRows) of `window` now hold their final output
   * (the cached rows plus the new rows that were computed; a stage that had
   * to hold back the last rows gives fewer) and the time of the last of them.
   */
  void commit(const LiveWindow& window, const std::string& configKey, std::size_t finalRows,
    const double* time);

  /// Forgets everything (the next plan() is a reset).
  void clear();

  /// True after a commit (until clear()).
  bool active() const { return this->Active; }
  /// Session index of the next sample to process (valid while active()).
  long long nextSample() const { return this->Next; }
  const std::string& sessionId() const { return this->Session; }
  /// Updates committed since the last reset (1 right after a reset).
  std::size_t updates() const { return this->Updates; }

private:
  bool Active = false;
  std::string Session;
  std::string Config;
  long long PreviousFirst = 0;
  long long PreviousEnd = 0; ///< first + rows of the previous window
  long long Next = 0;
  double LastTime = 0.0;
  bool HaveLastTime = false;
  std::size_t Updates = 0;
};

} // namespace stream
} // namespace imu

#endif
