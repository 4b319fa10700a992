// SPDX-License-Identifier: BSD-3-Clause
// The names of the live table's metadata (field data in the VTK layer), in
// one place for the producer (imu::live::LiveSession::window, the base
// station) and every consumer (the incremental stages, the Motion-BIDS writer
// that leaves them out, the GUI). What each means: README, "Live streaming",
// and imu/base/LiveWindow.h for the window itself.
#ifndef imu_LiveFields_h
#define imu_LiveFields_h

namespace imu
{
namespace livefield
{

// The window: where the table lies in its session (imu/base/LiveWindow.h).
constexpr const char Stream[] = "LiveStream";                 ///< "1" on a live table
constexpr const char SessionId[] = "LiveSessionId";           ///< unique per session
constexpr const char FirstSample[] = "LiveFirstSample";       ///< session index of row 0
constexpr const char SessionSamples[] = "LiveSessionSamples"; ///< samples the session has produced
// What an incremental stage did (written by each stage on its output).
constexpr const char FinalSamples[] = "LiveFinalSamples"; ///< first session index not final yet
constexpr const char ProcessedSamples[] = "LiveProcessedSamples"; ///< rows computed by this update

// The session's state and counters (the base station's output).
constexpr const char Streaming[] = "LiveStreaming";
constexpr const char Status[] = "LiveStatus";
constexpr const char Events[] = "LiveEvents";
constexpr const char Driver[] = "LiveDriver";
constexpr const char Devices[] = "LiveDevices";
constexpr const char Recording[] = "LiveRecording";
constexpr const char SamplesReceived[] = "LiveSamplesReceived";
constexpr const char SamplesDropped[] = "LiveSamplesDropped";
constexpr const char EventsDropped[] = "LiveEventsDropped";
constexpr const char MissingCells[] = "LiveMissingCells";
constexpr const char LateSamples[] = "LiveLateSamples";
constexpr const char GapSamples[] = "LiveGapSamples";
constexpr const char PacketErrors[] = "LivePacketErrors";
constexpr const char CounterGaps[] = "LiveCounterGaps";
constexpr const char Timeouts[] = "LiveTimeouts";
constexpr const char DeviceLosses[] = "LiveDeviceLosses";
constexpr const char RowsRecorded[] = "LiveRowsRecorded";
constexpr const char RowsNotRecorded[] = "LiveRowsNotRecorded";
constexpr const char RowsHeld[] = "LiveRowsHeld";
constexpr const char RecordingFaults[] = "LiveRecordingFaults";

} // namespace livefield
} // namespace imu

#endif
