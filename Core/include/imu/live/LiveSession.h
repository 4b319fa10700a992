// SPDX-License-Identifier: BSD-3-Clause
// A live session: the Sink a driver (imu/live/Live.h) streams into, and what the
// ParaView live source (Sources/vtkIMUBaseStation) reads its output from.
//
//   driver threads --onSample/onEvent--> bounded queue (mutex, never blocks
//   longer than the push itself; when full the sample is dropped and counted)
//   consumer (poll) --> Assembler (rows by packet counter) --> rolling window
//   (a ring of rows: O(1) append, memory bounded by WindowLength; the session
//   itself is never held in memory) and --> recorder thread (Motion-BIDS).
//
// THE WINDOW is the data contract (imu/base/SignalTable.h): time = index / rate,
// `<point>_ACCEL` (m/s^2), `_GYRO` (rad/s), `_MAGN` (uT or the driver's unit)
// for every device and `<point>_ORNT` (w, x, y, z) for devices that sent an
// orientation; NaN for missing cells; metadata LiveStream "1",
// LiveSessionId (unique per start()), LiveFirstSample (session index of row
// 0), LiveSessionSamples (rows produced so far), the counters (Live*) and
// LiveEvents (the events since the previous window() call, one per line).
// Row k is session sample LiveFirstSample + k; the window only moves forward.
//
// THE RECORDING (when a directory is given) is a Motion-BIDS dataset
//   <dir>/dataset_description.json, participants.tsv,
//   <dir>/sub-<s>/[ses-<e>/]sub-<s>[_ses-<e>]_scans.tsv,
//   <dir>/sub-<s>/[ses-<e>/]motion/sub-<s>[_ses-<e>]_task-<t>_run-<r>_tracksys-<y>_{motion.tsv,
//   channels.tsv, motion.json}
// written by imu::bids::write for the first rows (so names, channels and the
// sidecar are exactly what the reader expects), then rows appended to
// motion.tsv by a recorder thread that writes whole lines with write(2) and
// fdatasync(2)s at least once a second (FlushInterval). A kill therefore
// loses at most the last interval and leaves a dataset imu::bids::read reads.
// While recording, motion.json has no RecordingDuration (it is optional and
// would be stale); stop() adds it and the row count. Without a Run label the
// first run number not yet used is taken.
//
// RECORDING FAULTS (disk full ENOSPC, quota EDQUOT, the file-size limit
// RLIMIT_FSIZE / EFBIG, I/O errors) never stop the stream. motion.tsv stays a
// file imu::bids::read opens, even for a reader (or a kill) at the moment of
// the fault: every write is first checked against the file-size limit and
// its space reserved (fallocate), so it never goes in only in part; on a
// file system that cannot reserve, a part that went in is cut back
// (ftruncate) to the last whole line. Before giving up the recorder puts in
// line by line what still fits, so the file holds every row up to the byte
// the file system refused. The fault is reported once (Event
// RecordingFault); the rows that could not be written are held in memory, up
// to SessionOptions::recordingHoldBytes, and retried every flush interval.
// When space returns (Event RecordingResumed) they are written late, in
// order. Rows beyond the hold are not kept: they are counted
// (rowsNotRecorded, LiveRowsNotRecorded in the sidecar) and the file gets an
// "n/a" row for each (its time cell filled), so row k of the file is always
// session sample k, time = k / rate, as in the window. That is what a
// biomechanist expects of a Motion-BIDS file: one uniform time base with the
// missing samples marked n/a (the reader counts them), never rows silently
// left out and never a time column that jumps. The same holds for rows the
// recorder could not keep up with, and for any row index it never received. If the disk is still
// full at stop(), the held rows are counted as not recorded and the sidecar keeps its streaming
// form if it cannot be replaced. SIGXFSZ, which the kernel sends to a thread writing past
// RLIMIT_FSIZE and whose default action ends the process, is blocked in the recorder's thread (and
// around the raw capture's writes): the write then fails with EFBIG, handled like a full disk. The
// raw capture stops at its first fault (its file is cut back to the last whole record, reported
// once); the Motion-BIDS recording goes on.
//
// THREADS: onSample/onEvent/onRawBytes may be called from any thread; start,
// stop, poll, waitForRows, window and the getters from one consumer thread at
// a time (they are serialised by a mutex anyway; stop() may also come from
// another thread while the consumer sleeps in waitForRows, which it wakes).
// stop() and the destructor join the driver's and the recorder's threads.
//
// CONSUMERS: either poll() on a timer (the GUI's live-source timer), or
// waitForRows() in a loop, which returns as soon as rows complete, so the
// latency from a packet to the window is the consumer's own cost instead of
// up to a timer period. window() rebuilds the whole window table each time
// (two copies per signal out of the ring): the contract table holds each
// signal contiguously from row 0, so moving it forward by m rows moves every
// remaining row anyway (a memmove costs what the copy does); a cheaper
// update needs a shorter window or a consumer that takes only new rows.
#ifndef imu_LiveSession_h
#define imu_LiveSession_h

#include "imu/live/Live.h"
#include "imu/base/SignalTable.h"

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace imu
{
namespace live
{

struct SessionOptions
{
  double windowLength = 10.0; ///< s of rows in window() (> 0)
  /// Rows per second of the session; 0 = the driver's nominal rate.
  double rate = 0.0;
  /// s: a row is given up on (laggards' cells missing) once the newest
  /// device is this far ahead of it.
  double maxLag = 0.25;
  /// "deviceId=point" entries separated by ';', ',' or new lines. Devices
  /// not listed keep the driver's point name, else take the thesis's 16
  /// tracked points (imu/base/TrackedPoints.h) by order, else their id.
  std::string mapping;
  /// Root of the Motion-BIDS dataset to record into; empty = no recording.
  std::string recordingDirectory;
  std::string subject = "01";         ///< BIDS sub label (letters and digits)
  std::string session;                ///< BIDS ses label, may be empty
  std::string task = "live";          ///< BIDS task label
  std::string run;                    ///< BIDS run index (digits); empty = first free
  std::string trackingSystem = "imu"; ///< tracksys label
  /// Also write every device byte with its arrival time beside the recording
  /// (..._raw.xbuscap, the format of imu/live/xbus/XBusCapture.h, flushed like the
  /// recording), so the session can be decoded again later.
  bool rawCapture = false;
  /// Samples the queue holds between two polls; 0 = 2 s of every device at
  /// the rate (at least 65536). When full, samples are dropped and counted.
  std::size_t queueCapacity = 0;
  /// Seconds between two flushes of the recording (<= 1); also the retry
  /// interval while the recording is faulted.
  double flushInterval = 0.25;
  /// Memory for rows waiting to be recorded (the recorder behind, or the disk
  /// full): beyond it rows are counted as not recorded and become n/a rows
  /// (at least 1000 rows are always held). 128 MiB = 80 s of 16 sensors at
  /// 1000 Hz with orientation, 22 min at 60 Hz.
  std::size_t recordingHoldBytes = std::size_t(128) << 20;
};

/// Counters of a session (since start()).
struct SessionStats
{
  std::uint64_t samplesReceived = 0; ///< onSample calls accepted into the queue
  std::uint64_t samplesDropped = 0;  ///< onSample calls refused: queue full
  std::uint64_t eventsDropped = 0;   ///< events refused: event queue full
  std::uint64_t rows = 0;            ///< rows produced (LiveSessionSamples)
  std::uint64_t rowsRecorded = 0;    ///< rows written to motion.tsv so far (with their values)
  /// Rows the recorder could not keep (hold full) or write (disk still full
  /// at stop); in the file they are n/a rows (or missing past its end).
  std::uint64_t rowsNotRecorded = 0;
  std::uint64_t rowsHeld = 0;        ///< rows waiting in memory to be recorded
  std::uint64_t recordingFaults = 0; ///< RecordingFault events (recording and raw capture)
  std::uint64_t missingCells = 0;    ///< Assembler: device cells left missing
  std::uint64_t lateSamples = 0;     ///< Assembler: samples for rows already given up on
  std::uint64_t gapSamples = 0;      ///< Assembler: samples missing by the counters
  std::uint64_t rawBytes = 0;        ///< bytes written to the raw capture
  DriverStats driver;                ///< the driver's own counters
};

struct SessionRecorder;
struct SessionCapture;

class LiveSession : public Sink
{
public:
  explicit LiveSession(const SessionOptions& options = SessionOptions());
  ~LiveSession() override;
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  /// Options for the next start() (the current session keeps its own).
  void setOptions(const SessionOptions& options);
  const SessionOptions& options() const { return this->Options; }

  /// Starts the driver streaming into this session (stopping a previous
  /// session first). Throws DriverError with a user-facing sentence (bad
  /// mapping, unusable recording folder, or the driver's own error); the
  /// session is then stopped.
  void start(std::unique_ptr<Driver> driver);
  /// Stops the driver, takes the last samples in, completes the pending
  /// rows, finalises the recording. Idempotent. The last window stays readable.
  void stop();
  /// True between start() and stop() (also after a finite driver ended:
  /// call stop() to finalise).
  bool streaming() const;
  /// False once a finite driver (e.g. a replay) has delivered everything.
  bool driverRunning() const;

  /// Moves the queued samples through the Assembler into the window and
  /// the recorder; true when new rows arrived.
  bool poll();
  /// The event-driven alternative to polling on a timer: waits (at most
  /// `timeoutSeconds`, clamped to [0, 60]) until a driver thread has queued
  /// samples or events, moves them in as poll() does, and repeats until new
  /// rows are in the window or new events are pending (true) or the time is
  /// up (false). Returns false at once when the session is not streaming,
  /// and promptly (without waiting out the timeout) when stop() is called
  /// from another thread meanwhile. A consumer then calls window() as soon as
  /// rows complete instead of on a timer (latency = the consumer's own cost).
  /// The drivers' side of it is cheap: onSample/onEvent notify the condition
  /// variable only while a consumer is waiting, once per wait.
  /// Not holding the consumer lock while it waits, so the getters, window()
  /// and stop() stay usable from other threads.
  bool waitForRows(double timeoutSeconds);
  /// The contract table of the current window (see top of file). `events`
  /// receives the events since the previous call (also in LiveEvents).
  /// Without a session (never started, or the last start() failed) it is
  /// the idle table: no rows, no signals, metadata LiveStream "1",
  /// LiveStreaming "0" and no LiveSessionId (imu::stream::isIdleLiveTable),
  /// which every stage passes on unchanged.
  void window(SignalTable& out, std::vector<Event>* events = nullptr);
  /// The events since the previous window()/takeEvents() call.
  std::vector<Event> takeEvents();
  /// How many events the next window()/takeEvents() would hand out.
  std::size_t pendingEvents() const;

  std::string sessionId() const;
  /// Session index of the window's first row and number of rows produced.
  std::int64_t firstSample() const;
  std::int64_t sessionSamples() const;
  std::size_t windowRows() const;
  double rate() const;
  /// The devices of the session with their tracked points (after mapping).
  std::vector<DeviceInfo> devices() const;
  SessionStats stats() const;
  /// The _motion.tsv being recorded (empty without recording).
  std::string motionPath() const;
  /// The raw capture file, ..._raw.xbuscap (empty without one).
  std::string capturePath() const;
  /// Latency instrumentation: for the row of session index `index` (still in
  /// the window), the hostTime (imu::live::hostNow) of the arrival that made it
  /// complete (the newest sample it waited for) and the hostTime at which
  /// poll() put it into the window. False when the row is not in the window.
  bool rowTimes(std::int64_t index, double& arrival, double& inWindow) const;

  /// Parses a mapping text; throws DriverError naming the bad entry.
  static std::map<std::string, std::string> parseMapping(const std::string& text);

  // Sink (driver threads)
  void onSample(const Sample& sample) override;
  void onEvent(const Event& event) override;
  void onRawBytes(int device, const std::uint8_t* data, std::size_t n) override;

  /// Cells of a device in a session row: acc 3, gyr 3, mag 3, quat 4.
  static constexpr int Fields = 13;

private:
  SessionOptions Options; ///< for the next start()
  SessionOptions Active;  ///< of the running session

  // --- Queue (driver threads -> consumer), under QueueMutex.
  mutable std::mutex QueueMutex;
  std::vector<Sample> Queue;
  std::vector<std::pair<std::size_t, Event>> QueuedEvents; ///< (position in Queue, event)
  std::size_t QueueCapacity = 65536;
  bool Accepting = false;
  std::uint64_t Received = 0, Dropped = 0, EventsDropped = 0;
  /// waitForRows(): a consumer waits on QueueReady (with QueueMutex) while
  /// ConsumerWaiting; the producers notify once and clear it. StopCount
  /// grows at every stop() so a waiter returns at once.
  std::condition_variable QueueReady;
  bool ConsumerWaiting = false;
  std::uint64_t StopCount = 0;

  // --- Consumer state, under ConsumerMutex.
  mutable std::recursive_mutex ConsumerMutex;
  std::unique_ptr<Driver> TheDriver;
  bool Streaming = false;
  std::string SessionId;
  std::vector<DeviceInfo> Devices;
  std::vector<bool> SentQuat; ///< device has sent an orientation (its ORNT column exists)
  std::string MagUnit = "uT";
  double Rate = 0.0;
  std::unique_ptr<Assembler> TheAssembler;
  std::vector<Sample> Draining; ///< swapped with Queue in poll()
  std::vector<std::pair<std::size_t, Event>> DrainingEvents;
  std::vector<Assembler::Row> Completed;
  std::vector<Event> PendingEvents; ///< for the next window()
  std::size_t MaxPendingEvents = 1000;
  std::uint64_t PendingEventsDropped = 0;
  // Ring of rows: capacity RingRows; row i (session index) at slot i % RingRows.
  std::size_t RingRows = 0;
  /// Per device and signal group (acc, gyr, mag, quat) a block of RingRows x
  /// components, at (device * Fields + 3 * group) * RingRows.
  std::vector<double> Ring;
  std::vector<long long>
    RingMissing; ///< NaN cells in the window per channel (device * Fields + field)
  std::vector<double> RingArrival;  ///< per slot
  std::vector<double> RingInWindow; ///< per slot
  std::int64_t NextIndex = 0;       ///< session index of the next row (= rows produced)
  std::int64_t FirstIndex = 0;      ///< session index of the window's first row
  SessionStats Counters;
  std::unique_ptr<SessionRecorder> Rec;
  std::unique_ptr<SessionCapture> Cap;
  std::string MotionPath;
  std::string CapturePath;

  void addRow(std::int64_t index, const double* cells, double arrival, double now);
  void addMissingRow(std::int64_t index, double now);
  void processDrained();
  void handleEvent(const Event& e);
  void addCompleted(const std::vector<Assembler::Row>& rows, double arrival, double now);
  void finishSession();
  /// A SamplesLost event when samples were dropped or late since the last one (at most 1/s).
  void reportLostSamples();
  std::uint64_t ReportedDropped = 0, ReportedLate = 0;
  double LostReportTime = -1e300;
  /// Back to "no session" (a start() that failed, or before the first one):
  /// no devices, no window, no recording.
  void clearSession();
  /// Moves the recorder's events (RecordingFault / RecordingResumed) into the
  /// pending events and reports a raw-capture fault once.
  void reportRecording(bool stopping);
};

} // namespace live
} // namespace imu

#endif
