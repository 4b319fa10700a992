// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUBaseStation.h"
#include "imu/base/LiveFields.h"

#include "vtkIMUTableConversion.h"

#include "imu/live/LiveDrivers.h"
#include "imu/live/LiveSession.h"
#ifdef IMU_HAVE_USB
#include "imu/live/usb/UsbXBus.h"
#endif
#include "imu/live/trigno/Trigno.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <exception>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkIMUBaseStation);

vtkIMUBaseStation::vtkIMUBaseStation()
  : Live(new imu::live::LiveSession())
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(1);
}

vtkIMUBaseStation::~vtkIMUBaseStation()
{
  // Joins the driver's and the recorder's threads and finalises the recording.
  try
  {
    this->Live->stop();
  }
  catch (const std::exception& ex)
  {
    vtkErrorMacro(<< "Stopping the stream: " << ex.what());
  }
}

void vtkIMUBaseStation::StartSession()
{
  imu::live::SessionOptions so;
  so.windowLength = this->WindowLength;
  so.maxLag = this->MaxLag;
  so.mapping = this->Mapping;
  so.recordingDirectory = this->RecordingDirectory;
  so.subject = this->Subject;
  so.session = this->Session;
  so.task = this->Task;
  so.run = this->Run;
  so.trackingSystem = this->TrackingSystem;
  so.rawCapture = this->RawCapture;

  std::unique_ptr<imu::live::Driver> driver;
  switch (this->Driver)
  {
    case Simulated:
    {
      imu::live::SimulatedOptions o;
      o.simulation.task = static_cast<imu::sim::Task>(this->SimulatedTask);
      o.simulation.repetitions = this->SimulatedRepetitions;
      o.simulation.samplingRate = this->Rate;
      o.speed = this->SimulatedSpeed;
      o.loop = this->SimulatedLoop;
      o.progress = [this](double f)
      {
        this->UpdateProgress(f); // the trial is simulated when streaming starts
        return true;
      };
      driver = std::make_unique<imu::live::SimulatedDriver>(o);
      break;
    }
    case UsbXBus:
    {
#ifdef IMU_HAVE_USB
      imu::live::UsbXBusOptions o;
      o.rate = this->Rate;
      o.quaternion = this->UsbOrientation;
      // The mapping is applied by the session (one syntax for every driver).
      driver = std::make_unique<imu::live::UsbXBusDriver>(o);
#else
      throw imu::live::DriverError(
        "this build of the plugin has no USB support (libusb-1.0 was not "
        "found when it was built): choose another Driver");
#endif
      break;
    }
    case DelsysTrigno:
    {
      imu::live::TrignoOptions o;
      o.host = this->TrignoHost;
      o.commandPort = this->TrignoCommandPort;
      o.layout = this->TrignoIMU ? imu::live::TrignoAuxLayout::IMU
                                 : imu::live::TrignoAuxLayout::Accelerometer;
      o.auxPort = this->TrignoDataPort; // 0: the layout's SDK default
      driver = std::make_unique<imu::live::TrignoDriver>(o);
      break;
    }
    case Replay:
    default:
    {
      imu::live::ReplayOptions o;
      o.path = this->ReplayFileName;
      o.speed = this->ReplaySpeed;
      o.loop = this->ReplayLoop;
      driver = std::make_unique<imu::live::ReplayDriver>(o);
      break;
    }
  }
  this->Live->setOptions(so);
  this->Live->start(std::move(driver));
  this->RecordingFile = this->Live->motionPath();
}

void vtkIMUBaseStation::SyncStreaming()
{
  if (this->Streaming && !this->Live->streaming())
  {
    try
    {
      this->StartFailure.clear();
      this->StartSession();
    }
    catch (const std::exception& ex)
    {
      // Streaming stays requested, as the panel shows it: the next Apply
      // (with the settings corrected) tries again.
      this->StartFailure = ex.what();
      vtkErrorMacro(<< "Cannot start streaming: " << ex.what());
    }
  }
  else if (!this->Streaming && this->Live->streaming())
  {
    this->Live->stop();
  }
}

void vtkIMUBaseStation::StopStreaming()
{
  if (this->Live->streaming())
  {
    this->Live->stop();
    this->Modified();
  }
  this->Streaming = false;
}

bool vtkIMUBaseStation::GetNeedsUpdate()
{
  if (!this->Live->streaming())
  {
    return false;
  }
  const bool rows = this->Live->poll();
  if (rows || this->Live->pendingEvents() > 0)
  {
    this->Modified();
    return true;
  }
  return false;
}

int vtkIMUBaseStation::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkTable* output = vtkTable::GetData(outputVector, 0);
  if (!output)
  {
    vtkErrorMacro(<< "The output is not a vtkTable.");
    return 0;
  }
  this->SyncStreaming();
  if (this->Live->streaming())
  {
    this->Live->poll();
  }
  imu::SignalTable window;
  std::vector<imu::live::Event> events;
  this->Live->window(window, &events);
  bool failed = false;
  for (const auto& e : events)
  {
    const std::string where =
      e.device >= 0 ? " (device " + std::to_string(e.device) + ")" : std::string();
    switch (e.kind)
    {
      case imu::live::Event::Kind::Error:
        vtkErrorMacro(<< "Streaming stopped" << where << ": " << e.message);
        failed = true;
        break;
      case imu::live::Event::Kind::Info:
        break; // kept in the LiveEvents field data
      default:
        vtkWarningMacro(<< imu::live::eventKindName(e.kind) << where << ": " << e.message);
        break;
    }
  }
  if (failed && this->Live->streaming())
  {
    // The last window stays; Streaming stays requested, so the next Apply
    // starts a new session.
    this->Live->stop();
    this->Live->window(window);
  }
  vtkIMUTableConversion::ToVTK(window, output);
  this->ReportIdle(output);
  return 1;
}

void vtkIMUBaseStation::ReportIdle(vtkTable* output)
{
  if (!vtkIMUTableConversion::IsIdleLiveTable(output))
  {
    this->IdleNotice.clear();
    return;
  }
  // One line each time the station becomes idle, not at every update: the
  // stages after it pass the empty table on without a word.
  const std::string notice = !this->StartFailure.empty()
    ? "IMU Base Station: not streaming (the start failed: " + this->StartFailure +
      "). Correct that setting and press Apply to try again (Streaming stays ticked); until then "
      "the "
      "stages after it pass an empty table on."
    : "IMU Base Station: not streaming (Streaming is off; a loaded state always comes back "
      "stopped). "
      "Tick Streaming and press Apply to start; until then the stages after it pass an empty table "
      "on.";
  vtkNew<vtkStringArray> status;
  status->SetName(imu::livefield::Status);
  status->InsertNextValue(notice);
  output->GetFieldData()->AddArray(status);
  if (notice != this->IdleNotice)
  {
    this->IdleNotice = notice;
    vtkOutputWindowDisplayText((notice + "\n").c_str());
  }
}

bool vtkIMUBaseStation::IsStreaming() const
{
  return this->Live->streaming();
}

std::string vtkIMUBaseStation::GetSessionId() const
{
  return this->Live->sessionId();
}

long long vtkIMUBaseStation::GetSessionSamples() const
{
  return static_cast<long long>(this->Live->sessionSamples());
}

std::string vtkIMUBaseStation::GetRecordingFile() const
{
  return this->RecordingFile;
}

void vtkIMUBaseStation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Driver: " << this->Driver << "\n";
  os << indent << "Streaming: " << this->Streaming << "\n";
  os << indent << "WindowLength: " << this->WindowLength << "\n";
  os << indent << "Rate: " << this->Rate << "\n";
  os << indent << "MaxLag: " << this->MaxLag << "\n";
  os << indent << "Mapping: " << this->Mapping << "\n";
  os << indent << "SimulatedTask: " << this->SimulatedTask << "\n";
  os << indent << "SimulatedRepetitions: " << this->SimulatedRepetitions << "\n";
  os << indent << "SimulatedSpeed: " << this->SimulatedSpeed << "\n";
  os << indent << "SimulatedLoop: " << this->SimulatedLoop << "\n";
  os << indent << "ReplayFileName: " << this->ReplayFileName << "\n";
  os << indent << "ReplaySpeed: " << this->ReplaySpeed << "\n";
  os << indent << "ReplayLoop: " << this->ReplayLoop << "\n";
  os << indent << "TrignoHost: " << this->TrignoHost << "\n";
  os << indent << "TrignoCommandPort: " << this->TrignoCommandPort << "\n";
  os << indent << "TrignoDataPort: " << this->TrignoDataPort << "\n";
  os << indent << "TrignoIMU: " << this->TrignoIMU << "\n";
  os << indent << "UsbOrientation: " << this->UsbOrientation << "\n";
  os << indent << "RecordingDirectory: " << this->RecordingDirectory << "\n";
  os << indent << "Subject: " << this->Subject << "\n";
  os << indent << "Session: " << this->Session << "\n";
  os << indent << "Task: " << this->Task << "\n";
  os << indent << "Run: " << this->Run << "\n";
  os << indent << "TrackingSystem: " << this->TrackingSystem << "\n";
  os << indent << "RawCapture: " << this->RawCapture << "\n";
  os << indent << "Session state: " << (this->Live->streaming() ? "streaming" : "stopped") << ", "
     << this->Live->sessionSamples() << " samples\n";
}
