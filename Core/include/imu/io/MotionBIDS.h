// SPDX-License-Identifier: BSD-3-Clause
// Reading and writing Motion-BIDS recordings (BIDS 1.9, datatype "motion").
//
// One tracking system of a recording is three files sharing the entities
//   sub-<l>[_ses-<l>]_task-<l>[_acq-<l>][_run-<i>]_tracksys-<label>_
// and the suffixes
//   motion.tsv    numeric samples, tab separated, one column per channel, no
//                 header row (a first row repeating the channel names, as older
//                 exports write it, is accepted and skipped);
//   channels.tsv  one row per channel with a header row; required columns
//                 name, component, type, tracked_point, units; optional
//                 sampling_frequency; other columns are kept;
//   motion.json   sidecar: SamplingFrequency (Hz or "n/a"), TaskName,
//                 TrackingSystemName, Manufacturer, ...
// The json and channels files follow the BIDS inheritance principle: they may
// also sit in parent folders up to the dataset root (the folder holding
// dataset_description.json) with the same entities minus sub/ses. For the json
// every applicable file is merged, nearer files overriding farther ones; for
// channels.tsv the nearest file wins.
//
// Conversion to the data contract (SignalTable.h): channels are grouped by
// (tracked_point, type) into Signals "<point>_<TYPE>", components in contract
// order (quat_w, quat_x, quat_y, quat_z -> w, x, y, z; x, y, z), values converted
// to contract units (Units.h). A LATENCY channel becomes the time column,
// otherwise time = row / SamplingFrequency. "n/a" cells are NaN and counted per
// channel. Tracked-point names are kept as they are in the file.
//
// Every byte of the input is untrusted: malformed input raises imu::bids::Error
// naming the file, the 1-based line and the 1-based column (the TSV field index;
// 0 when no single column is at fault). Numbers are parsed with std::from_chars
// (exact and locale-independent) and written with std::to_chars in the shortest
// form that reads back to the same double, so write -> read is bit-identical.
#ifndef imu_MotionBIDS_h
#define imu_MotionBIDS_h

#include "imu/base/Error.h"
#include "imu/base/SignalTable.h"
#include "imu/io/Units.h"

#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace imu
{
namespace bids
{

/// Sampling rates a recording may have (Hz). A SamplingFrequency or
/// sampling_frequency outside is an error: below, the sample times of a long
/// file overflow or stop moving; above, no motion sensor samples (and a
/// replay of it would never wait between samples).
constexpr double kMinSamplingFrequency = 1e-3;
constexpr double kMaxSamplingFrequency = 1e6;

/// The exception of the Motion-BIDS code (an imu::Error). what() reads
/// "<file name>:<line>:<column>: <message>" (":<column>" omitted when 0,
/// ":<line>" omitted too when the line is 0).
class Error : public imu::Error
{
public:
  Error(const std::string& file, std::size_t line, std::size_t column, const std::string& message);
};

/// One row of channels.tsv together with its column of motion.tsv.
struct Channel
{
  std::string name;
  std::string component;    ///< x, y, z, quat_x, quat_y, quat_z, quat_w or n/a
  std::string type;         ///< ACCEL, GYRO, MAGN, ORNT, POS, LATENCY, ...
  std::string trackedPoint; ///< as in the file ("n/a" allowed)
  std::string units;        ///< as in the file
  /// The optional sampling_frequency cell (NaN when absent or n/a).
  double samplingFrequency = std::numeric_limits<double>::quiet_NaN();
  /// Other columns of channels.tsv (header name -> cell).
  std::map<std::string, std::string> extra;
  std::size_t line = 0;       ///< line of this channel in channels.tsv
  std::vector<double> values; ///< the column of motion.tsv, in the file's units
  long long missing = 0;      ///< number of n/a cells
};

/// The raw content of one tracking system of a recording.
struct Recording
{
  std::string motionPath;   ///< the _motion.tsv file
  std::string channelsPath; ///< the channels.tsv used (may be inherited)
  /// Every motion.json that applies, nearest first (all merged into `sidecar`).
  std::vector<std::string> sidecarPaths;
  /// Top-level sidecar fields (strings and numbers, numbers in shortest
  /// round-trip form; booleans "true"/"false"), nearer files overriding.
  std::map<std::string, std::string> sidecar;
  /// SamplingFrequency of the sidecar (NaN when "n/a" or absent) or, without
  /// one, the common sampling_frequency of channels.tsv.
  double samplingFrequency = std::numeric_limits<double>::quiet_NaN();
  std::vector<Channel> channels;
  /// 1-based column of every header name of channels.tsv.
  std::map<std::string, std::size_t> channelsColumns;
  std::size_t rows = 0;
  bool hadHeaderRow = false; ///< motion.tsv began with a row of channel names
  /// Entities of the file name ("sub" -> "01", "task" -> "walk", ...).
  std::map<std::string, std::string> entities;
};

/// Progress callback, called with a fraction in [0, 1].
using ProgressCallback = std::function<void(double)>;

/// Entities of a BIDS file name: "sub-01_task-walk_tracksys-imu_motion.tsv" gives
/// {sub: 01, task: walk, tracksys: imu}; `suffix` receives "motion" and
/// `extension` ".tsv". Throws Error when the name is not of that form.
std::map<std::string, std::string> parseEntities(
  const std::string& path, std::string* suffix = nullptr, std::string* extension = nullptr);

/// Reads the raw channels and columns. `path` is the _motion.tsv or the
/// _channels.tsv of the recording; the siblings are found by the naming rules.
Recording readRecording(const std::string& path, const ProgressCallback& progress = {});

/// Groups, reorders and converts the channels of a recording (see top of file).
SignalTable toSignalTable(const Recording& recording);

/// readRecording + toSignalTable.
SignalTable read(const std::string& path, const ProgressCallback& progress = {});

/// Where read(path, sink, ...) writes the samples: storage the caller owns (the VTK
/// reader's arrays, read()'s vectors), so each value is parsed straight into its place in
/// the contract table, once, while motion.tsv is read piece by piece.
class SampleSink
{
public:
  virtual ~SampleSink() = default;
  /// The table's layout (its signals, without values), before any reserve().
  virtual void begin(const SignalTable& layout) = 0;
  /// Storage for `rows` rows (more or fewer than before) of the time column and of every
  /// signal of the layout (row-major), its first `kept` rows unchanged: sets `time` and
  /// `signals[k]` (one per signal, in order). Called once with an estimate, again when
  /// the rows outgrow it, and last with the exact number of rows when that differs.
  virtual void reserve(
    std::size_t rows, std::size_t kept, double*& time, std::vector<double*>& signals) = 0;
};

/// read(path), the samples into `sink` instead (memory: the sink's storage and a 4 MiB
/// piece of the file). Returns the table without its values (time and every signal's
/// values empty) and sets `rows`. The same errors as read(path); the rows a failed read
/// left in the sink are not a table.
SignalTable read(const std::string& path, SampleSink& sink, std::size_t& rows,
  const ProgressCallback& progress = {});

struct WriteOptions
{
  /// TrackingSystemName for the json when the table's metadata has none
  /// (default: the tracksys label of the file name).
  std::string trackingSystemName;
  /// Write <root>/dataset_description.json when the file sits in
  /// <root>/sub-<l>/[ses-<l>/]motion/ and the root has none.
  bool writeDatasetDescription = true;
  /// Name of a dataset_description.json written by write().
  std::string datasetName = "IMUMotionCapture export";
  /// Significant digits of the values in motion.tsv: 0 (default) writes the
  /// shortest form that reads back bit-identically; 1..17 round to that many
  /// digits (e.g. 7 for a compact file at float32-like resolution, far finer
  /// than any IMU or marker system resolves). The time column is always exact.
  int significantDigits = 0;
};

/**
 * Writes motion.tsv, channels.tsv and motion.json of one tracking system.
 * `motionTsvPath` must end in "_motion.tsv" and hold the task and tracksys
 * entities. Channel names are "<point>_<TYPE>_<component>" (without the
 * component when it is n/a); a LATENCY channel "latency" (s) carries the time
 * column. Metadata entries that are BIDS motion-sidecar keys go into motion.json
 * (numbers as numbers: the BIDS validator's schema allows no other keys); the
 * others (except SourceFile and the live-window fields) into
 * `<entities>_imumocap.json` beside it, typed (a number's shortest form as a
 * number, space-separated such numbers as a list, else text), which the reader
 * merges back and the dataset's .bidsignore lists. TaskName defaults to the task
 * label, TrackingSystemName to the options/the label. A dataset description
 * written under `<dataset>/derivatives/<pipeline>/` says DatasetType "derivative"
 * with GeneratedBy.
 * Parent folders are created. Throws Error on failure (unwritable path, a unit
 * unknown for its type, a signal whose size does not match the time column).
 */
void write(
  const std::string& motionTsvPath, const SignalTable& table, const WriteOptions& options = {});

/// True for the keys BIDS defines for a motion sidecar (the only ones `*_motion.json` may
/// hold); the others go to the project's `<entities>_imumocap.json` (see write).
bool isBidsMotionSidecarKey(const std::string& key);
/// The project's metadata file beside a `_motion.tsv` or `_motion.json` path.
std::string projectMetadataPath(const std::string& motionPath);

/// Adds `pattern` (e.g. "*_raw.xbuscap") as a line of `<datasetRoot>/.bidsignore` unless
/// the file lists it already: files the project keeps in a dataset that BIDS does not
/// define, which the BIDS validator then leaves alone. Throws Error on failure.
void listInBidsIgnore(const std::string& datasetRoot, const std::string& pattern);

/// Shortest decimal form of `v` that std::from_chars reads back bit-identically
/// ("n/a" for NaN).
std::string formatNumber(double v);

/// `v` rounded to `digits` significant digits (0: formatNumber), "n/a" for NaN.
std::string formatNumber(double v, int digits);

} // namespace bids
} // namespace imu

#endif
