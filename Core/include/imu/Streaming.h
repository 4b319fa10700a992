// SPDX-License-Identifier: BSD-3-Clause
// Incremental processing of a live stream: the bookkeeping that lets a
// pipeline stage process only the samples that are new since its last update,
// and the state objects of the orientation-fusion methods fed chunk by chunk.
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
#ifndef imu_Streaming_h
#define imu_Streaming_h

#include "imu/Fusion.h"
#include "imu/FusionVQF.h"
#include "imu/SignalTable.h"
#include "imu/Skeleton.h"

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
  std::string sessionId;    ///< unique per session (LiveSessionId)
  long long firstSample = 0; ///< session index of row 0 (LiveFirstSample)
  std::size_t rows = 0;     ///< rows in the window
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
  const std::string& firstSample, const std::string& sessionSamples, std::size_t rows, LiveWindow& window);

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
  bool reset = false;          ///< the state starts afresh; nothing is copied
  std::string reason;          ///< why it was reset (empty when it continues)
  std::size_t cachedRows = 0;  ///< rows [0, cachedRows) come from the previous output
  std::size_t cacheOffset = 0; ///< row r of the window is row r + cacheOffset of the previous output
  std::size_t newRows = 0;     ///< rows [cachedRows, cachedRows + newRows) are computed now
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

/**
 * The skeleton on a live stream: calibrated once per session, then segment
 * orientations and joint angles computed for the new rows only.
 *
 * The calibration is imu::skeleton::Skeleton's (its constructor, with its
 * rules and errors) on a table of the session that holds the reference
 * window (e.g. the live window once the reference window's end has
 * arrived); the sensor-to-segment and frame-correction matrices it found are
 * then applied to each new row exactly as Skeleton does for every row of a
 * trial: R_segment = G_s R(q / |q|) A_s^T, the quaternion kept on the side of
 * the previous row (body::continuousQuaternion, state carried across chunks),
 * joint angles from those quaternions as Skeleton::jointAngles computes them
 * (ISB three-axis angles or the shoulder's X-Z-Y, and eq. 3), so a session
 * processed in chunks gives what Skeleton over the whole session gives when
 * the calibration is the same (the functional knee-axis fit, when enabled,
 * sees only the rows of the calibration table).
 */
class SkeletonStream
{
public:
  /// One joint-angle channel, in the order of Skeleton::jointAngles().
  struct AngleChannel
  {
    std::string point;                       ///< "<joint>" or "<joint>_included" (type JNTANG)
    std::vector<std::string> componentNames; ///< 3 (ISB) or 1 (eq. 3)
  };

  /// Throws skeleton::SkeletonError as the Skeleton constructor does.
  SkeletonStream(const skeleton::Options& options, const SignalTable& calibrationTable,
    const skeleton::ProgressFunction& progress = {});
  ~SkeletonStream();

  /// The calibrating skeleton (warnings, calibration(), kneeAxes(), heading).
  const skeleton::Skeleton& calibrated() const { return *this->Calibrated; }
  const std::vector<AngleChannel>& angleChannels() const { return this->Channels; }
  /// Values per row of the joint angles: the channels' components in order.
  std::size_t angleWidth() const { return this->Width; }

  /**
   * Rows [from, from + n) of `table` (needs the mapped points' `<point>_ORNT`,
   * 4 components; throws skeleton::SkeletonError naming a missing one): writes
   * segment quaternions (w, x, y, z) to segmentQuat[(row * SegmentCount + s) * 4]
   * and joint angles (deg) to angles[row * angleWidth() + c], row relative to
   * `from`, NaN where a sensor or row is missing.
   */
  void process(const SignalTable& table, std::size_t from, std::size_t n, double* segmentQuat, double* angles);

  /// The stick figure of one row from its segment quaternions (as Skeleton::figureAtRow).
  skeleton::Figure figure(const double* segmentQuatRow) const;

  /// Rows processed so far.
  std::size_t samples() const { return this->Count; }

private:
  std::unique_ptr<skeleton::Skeleton> Calibrated;
  std::vector<AngleChannel> Channels;
  std::size_t Width = 0;
  std::array<Eigen::Quaterniond, body::SegmentCount> Previous; ///< sign continuity per segment
  std::size_t Count = 0;
};

} // namespace stream

namespace fusion
{

/**
 * One sensor's orientation estimate fed chunk by chunk, the state carried:
 * the outputs concatenated equal the batch method over the concatenated
 * samples (Trust, Madgwick, Mahony: runTrust / runMadgwick / runMahony; VQF:
 * runVQF), bit for bit, since the same sample loops run in both.
 */
class OrientationStream
{
public:
  virtual ~OrientationStream() = default;
  /**
   * Processes a prefix of `chunk` (the samples that follow the ones before)
   * and writes its quaternions to quatOut[4 * returned]. The returned count is
   * chunk.n except for VQF before its first step is known (see VQFChunkStream):
   * the samples not consumed must be given again at the start of the next
   * chunk. Throws std::invalid_argument for bad samples.
   */
  virtual std::size_t process(const Samples& chunk, double* quatOut) = 0;
  virtual Method method() const = 0;
  /// Samples consumed so far.
  virtual std::size_t samples() const = 0;
};

/**
 * A new stream for an online method with its parameters (null pointers:
 * defaults). Throws std::invalid_argument for VQFOffline (it needs the
 * future: a caller on a live stream uses VQF instead) and bad parameters.
 */
std::unique_ptr<OrientationStream> makeOrientationStream(Method method, const MethodParams& params);

/**
 * runVQF chunk by chunk. runVQF starts with the step of the first positive
 * time difference of its whole input (vqfdetail::firstStep) as the step of
 * sample 0; a stream knows it as soon as a chunk contains two samples with
 * increasing times. Until then process() consumes nothing (returns 0) so that
 * the result stays identical to runVQF over the session.
 */
class VQFChunkStream : public OrientationStream
{
public:
  explicit VQFChunkStream(const VQFParams& p = {});
  ~VQFChunkStream() override;
  std::size_t process(const Samples& chunk, double* quatOut) override;
  Method method() const override { return Method::VQF; }
  std::size_t samples() const override { return this->Count; }

private:
  struct Impl;
  std::unique_ptr<Impl> P;
  std::size_t Count = 0;
};

} // namespace fusion
} // namespace imu

#endif
