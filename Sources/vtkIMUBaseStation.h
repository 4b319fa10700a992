// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUBaseStation
 * @brief   Live source: a base station's sensors streaming into the pipeline.
 *
 * A thin adapter over imu::live::LiveSession (Core/include/imu/live/LiveSession.h)
 * and the drivers behind it: 0 Simulated (the virtual subject streamed through
 * the XBus decoder in real time, so anybody can try it), 1 USB XBus (Xsens MTi
 * over libusb, imu/live/usb/UsbXBus.h), 2 Delsys Trigno (TCP, imu/live/trigno/Trigno.h), 3 Replay
 * (a Motion-BIDS recording at real or scaled speed).
 *
 * No input; one vtkTable output in the project's data contract
 * (Common/vtkIMUTableConversion.h) over a rolling window of WindowLength
 * seconds: `time` (s, = session sample index / rate), `<point>_ACCEL`,
 * `_GYRO`, `_MAGN` and `<point>_ORNT` for devices that send an orientation;
 * NaN where a sample is missing. Field data: LiveStream "1", LiveSessionId,
 * LiveFirstSample, LiveSessionSamples, the driver and decoder counters and
 * LiveEvents (see LiveSession.h).
 *
 * Live: ParaView's GUI calls GetNeedsUpdate() on a timer (the
 * `<LiveSource>` hint); it drains the queued samples and calls Modified()
 * when new rows arrived, so the pipeline re-executes and RequestData hands
 * out the window. pvpython does not poll: a script calls GetNeedsUpdate() on
 * the client-side object, then MarkModified() and UpdatePipeline() itself
 * (Examples/live_stream.py).
 *
 * Streaming starts when Streaming is on and the pipeline updates, and stops
 * when it is turned off, when the source is deleted, or on a driver error
 * (reported with vtkErrorMacro). Streaming is the user's request and stays as
 * set: after a failed start or a driver error (IsStreaming() false) the next
 * change of a setting (Apply in the GUI) tries again. The other settings
 * take effect the next time streaming starts.
 *
 * Without a session (not started yet, Streaming off before the first start,
 * or the start failed) the output is the idle live table: no rows, field data
 * LiveStream "1", LiveStreaming "0", LiveStatus (why, in one sentence) and no
 * LiveSessionId; every stage after it passes it on quietly, and the station
 * says why once per change in the output window (a text line, not a
 * warning). A state file brings the station back stopped
 * (Plugin/ServerManager/vtkSMIMUBaseStationProxy). Device losses, rejoins,
 * timeouts and packet errors are reported with vtkWarningMacro. With a
 * RecordingDirectory the session is recorded as a Motion-BIDS dataset while
 * it streams (flushed 4 times a second, so a crash loses at most the last
 * quarter second).
 */
#ifndef vtkIMUBaseStation_h
#define vtkIMUBaseStation_h

#include "IMUSourcesModule.h" // for export macro
#include "vtkTableAlgorithm.h"

#include <memory> // for std::unique_ptr
#include <string> // for std::string

namespace imu
{
namespace live
{
class LiveSession;
}
}

class vtkTable;

class IMUSOURCES_EXPORT vtkIMUBaseStation : public vtkTableAlgorithm
{
public:
  static vtkIMUBaseStation* New();
  vtkTypeMacro(vtkIMUBaseStation, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Values of Driver.
  enum Drivers
  {
    Simulated = 0,
    UsbXBus = 1,
    DelsysTrigno = 2,
    Replay = 3
  };

  ///@{
  /// The base station: 0 Simulated (default), 1 USB XBus, 2 Delsys Trigno, 3 Replay.
  vtkSetClampMacro(Driver, int, 0, 3);
  vtkGetMacro(Driver, int);
  ///@}

  ///@{
  /// Streaming on (start) or off (stop). Default on.
  vtkSetMacro(Streaming, bool);
  vtkGetMacro(Streaming, bool);
  vtkBooleanMacro(Streaming, bool);
  ///@}

  ///@{
  /// Seconds of the rolling window in the output. Default 10.
  vtkSetClampMacro(WindowLength, double, 0.1, 3600.0);
  vtkGetMacro(WindowLength, double);
  ///@}

  ///@{
  /// Sampling rate in Hz the sensors are configured to (Simulated, USB XBus;
  /// Trigno and Replay use their own). Default 60 (the thesis's system).
  vtkSetClampMacro(Rate, double, 1.0, 2000.0);
  vtkGetMacro(Rate, double);
  ///@}

  ///@{
  /// Seconds a row waits for a late device before its cells are left
  /// missing. Default 0.25.
  vtkSetClampMacro(MaxLag, double, 0.0, 60.0);
  vtkGetMacro(MaxLag, double);
  ///@}

  ///@{
  /// "deviceId=point" entries separated by ';', ',' or new lines. Devices
  /// not listed keep the driver's name for them, else take the thesis's 16
  /// tracked points by order, else their id. Default empty.
  vtkSetStdStringFromCharMacro(Mapping);
  vtkGetCharFromStdStringMacro(Mapping);
  ///@}

  ///@{
  /// Simulated driver: the virtual subject's task (0 quiet standing, 1 A
  /// shoulder abduction, 2 B elbow flexion, 3 C hip flexion, 4 sensor
  /// calibration; default 1), its repetitions (default 10), the real-time
  /// factor of the stream (default 1) and whether the trial loops (default on).
  vtkSetClampMacro(SimulatedTask, int, 0, 4);
  vtkGetMacro(SimulatedTask, int);
  vtkSetClampMacro(SimulatedRepetitions, int, 1, 1000);
  vtkGetMacro(SimulatedRepetitions, int);
  vtkSetClampMacro(SimulatedSpeed, double, 0.01, 1000.0);
  vtkGetMacro(SimulatedSpeed, double);
  vtkSetMacro(SimulatedLoop, bool);
  vtkGetMacro(SimulatedLoop, bool);
  vtkBooleanMacro(SimulatedLoop, bool);
  ///@}

  ///@{
  /// Replay driver: the Motion-BIDS recording (_motion.tsv), the real-time
  /// factor (default 1) and looping (default off).
  vtkSetStdStringFromCharMacro(ReplayFileName);
  vtkGetCharFromStdStringMacro(ReplayFileName);
  vtkSetClampMacro(ReplaySpeed, double, 0.01, 1000.0);
  vtkGetMacro(ReplaySpeed, double);
  vtkSetMacro(ReplayLoop, bool);
  vtkGetMacro(ReplayLoop, bool);
  vtkBooleanMacro(ReplayLoop, bool);
  ///@}

  ///@{
  /// Delsys Trigno: host of the Trigno Control Utility (default 127.0.0.1),
  /// its command port (default 50040) and auxiliary data port (0, the default:
  /// the SDK's port of the layout, 50044 for TrignoIMU, else 50042).
  vtkSetStdStringFromCharMacro(TrignoHost);
  vtkGetCharFromStdStringMacro(TrignoHost);
  vtkSetClampMacro(TrignoCommandPort, int, 1, 65535);
  vtkGetMacro(TrignoCommandPort, int);
  vtkSetClampMacro(TrignoDataPort, int, 0, 65535);
  vtkGetMacro(TrignoDataPort, int);
  ///@}

  ///@{
  /// Delsys Trigno: read the IM auxiliary port of Trigno IM and Avanti sensors
  /// (accelerometer, gyroscope, magnetometer; default on) instead of the legacy
  /// accelerometer-only port.
  vtkSetMacro(TrignoIMU, bool);
  vtkGetMacro(TrignoIMU, bool);
  vtkBooleanMacro(TrignoIMU, bool);
  ///@}

  ///@{
  /// USB XBus: also request the devices' orientation estimate (default off).
  vtkSetMacro(UsbOrientation, bool);
  vtkGetMacro(UsbOrientation, bool);
  vtkBooleanMacro(UsbOrientation, bool);
  ///@}

  ///@{
  /// Root of the Motion-BIDS dataset to record into; empty (default) = no
  /// recording. Entities: Subject (default "01"), Session (default empty),
  /// Task (default "live"), Run (default empty = the next free run number),
  /// TrackingSystem (default "imu"). RawCapture also keeps every device byte
  /// beside the recording (default off).
  vtkSetStdStringFromCharMacro(RecordingDirectory);
  vtkGetCharFromStdStringMacro(RecordingDirectory);
  vtkSetStdStringFromCharMacro(Subject);
  vtkGetCharFromStdStringMacro(Subject);
  vtkSetStdStringFromCharMacro(Session);
  vtkGetCharFromStdStringMacro(Session);
  vtkSetStdStringFromCharMacro(Task);
  vtkGetCharFromStdStringMacro(Task);
  vtkSetStdStringFromCharMacro(Run);
  vtkGetCharFromStdStringMacro(Run);
  vtkSetStdStringFromCharMacro(TrackingSystem);
  vtkGetCharFromStdStringMacro(TrackingSystem);
  vtkSetMacro(RawCapture, bool);
  vtkGetMacro(RawCapture, bool);
  vtkBooleanMacro(RawCapture, bool);
  ///@}

  /**
   * Live-source poll (ParaView's `<LiveSource>` hint): takes the queued
   * samples in; true (after calling Modified()) when the output would change.
   */
  bool GetNeedsUpdate();

  ///@{
  /// State of the current (or last) session, for scripts and tests.
  bool IsStreaming() const;
  std::string GetSessionId() const;
  long long GetSessionSamples() const;
  /// The _motion.tsv being (or last) recorded; empty without recording.
  std::string GetRecordingFile() const;
  ///@}

  /// Stops streaming now (finalising the recording); Streaming becomes off.
  void StopStreaming();

protected:
  vtkIMUBaseStation();
  ~vtkIMUBaseStation() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkIMUBaseStation(const vtkIMUBaseStation&) = delete;
  void operator=(const vtkIMUBaseStation&) = delete;

  /// Starts or stops the session to match Streaming.
  void SyncStreaming();
  void StartSession();
  /// On the idle table (no session): adds LiveStatus and says once why.
  void ReportIdle(vtkTable* output);

  int Driver = Simulated;
  bool Streaming = true;
  double WindowLength = 10.0;
  double Rate = 60.0;
  double MaxLag = 0.25;
  std::string Mapping;
  int SimulatedTask = 1;
  int SimulatedRepetitions = 10;
  double SimulatedSpeed = 1.0;
  bool SimulatedLoop = true;
  std::string ReplayFileName;
  double ReplaySpeed = 1.0;
  bool ReplayLoop = false;
  std::string TrignoHost = "127.0.0.1";
  int TrignoCommandPort = 50040;
  int TrignoDataPort = 0;
  bool TrignoIMU = true;
  bool UsbOrientation = false;
  std::string RecordingDirectory;
  std::string Subject = "01";
  std::string Session;
  std::string Task = "live";
  std::string Run;
  std::string TrackingSystem = "imu";
  bool RawCapture = false;

  std::unique_ptr<imu::live::LiveSession> Live;
  std::string RecordingFile;
  std::string StartFailure; ///< why the last start failed (empty: it did not)
  std::string IdleNotice;   ///< the idle line said last (empty: not idle)
};

#endif
