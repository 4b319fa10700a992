// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUCalibration.h"
#include "imu/base/LiveFields.h"

#include <exception>

#include "vtkIMUSensorLoop.h"
#include "vtkIMUTableConversion.h"

#include "imu/base/Text.h"
#include "imu/conditioning/Calibration.h"
#include "imu/base/SignalTable.h"

#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <functional>
#include <set>

vtkStandardNewMacro(vtkIMUCalibration);

namespace
{

void AddString(vtkFieldData* fd, const std::string& name, const std::string& value)
{
  vtkNew<vtkStringArray> a;
  a->SetName(name.c_str());
  a->InsertNextValue(value);
  fd->AddArray(a);
}

/// Row-major copy of a 3x3 matrix.
void RowMajor(const Eigen::Matrix3d& m, double out[9])
{
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      out[3 * r + c] = m(r, c);
    }
  }
}

void AddParameters(vtkFieldData* fd, const imu::calib::SensorCalibration& s)
{
  using namespace imu::calib;
  const std::string p = s.point + "_";
  double m9[9];
  AddString(fd, p + "MAGN_METHOD", methodName(s.magn.method));
  if (s.magn.method != MagnetometerMethod::None)
  {
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "MAGN_OFFSET", s.magn.offset.data(), 3);
    RowMajor(s.magn.matrix, m9);
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "MAGN_MATRIX", m9, 9);
    vtkIMUTableConversion::AddFieldDoubles(
      fd, p + "MAGN_FIELD_MAGNITUDE", &s.magn.fieldMagnitude, 1);
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "MAGN_FIT_RESIDUAL", &s.magn.residual, 1);
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "MAGN_COVERAGE", &s.magn.coverage, 1);
  }
  AddString(fd, p + "GYRO_METHOD", methodName(s.gyro.method));
  if (s.gyro.method != GyroscopeMethod::None)
  {
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "GYRO_OFFSET", s.gyro.offset.data(), 3);
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "GYRO_NOISE_STD", s.gyro.noiseStd.data(), 3);
    const double w[2] = { s.gyro.windowStart, s.gyro.windowEnd };
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "GYRO_WINDOW", w, 2);
  }
  AddString(fd, p + "ACCEL_METHOD", methodName(s.accel.method));
  if (s.accel.method != AccelerometerMethod::None)
  {
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "ACCEL_OFFSET", s.accel.offset.data(), 3);
    RowMajor(s.accel.matrix, m9);
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "ACCEL_MATRIX", m9, 9);
    vtkIMUTableConversion::AddFieldDoubles(fd, p + "ACCEL_FIT_RESIDUAL", &s.accel.residual, 1);
  }
}
}

vtkIMUCalibration::vtkIMUCalibration()
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(1);
}

vtkIMUCalibration::~vtkIMUCalibration() = default;

void vtkIMUCalibration::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "MagnetometerMethod: " << this->MagnetometerMethod << "\n";
  os << indent << "FieldMagnitude: " << this->FieldMagnitude << "\n";
  os << indent << "MinimumCoverage: " << this->MinimumCoverage << "\n";
  os << indent << "GyroscopeBias: " << this->GyroscopeBias << "\n";
  os << indent << "GyroscopeWindow: " << this->GyroscopeWindow[0] << ", "
     << this->GyroscopeWindow[1] << "\n";
  os << indent << "Accelerometer: " << this->Accelerometer << "\n";
  os << indent << "StillWindow: " << this->StillWindow << "\n";
  os << indent << "GyroscopeThreshold: " << this->GyroscopeThreshold << "\n";
  os << indent << "AccelerometerThreshold: " << this->AccelerometerThreshold << "\n";
  os << indent << "MinimumStillDuration: " << this->MinimumStillDuration << "\n";
  os << indent << "Gravity: " << this->Gravity << "\n";
  os << indent << "CalibrationFile: " << this->CalibrationFile << "\n";
  os << indent << "SaveCalibrationFile: " << this->SaveCalibrationFile << "\n";
}

int vtkIMUCalibration::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  if (port == 1)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

int vtkIMUCalibration::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkTable* input = vtkTable::GetData(inputVector[0], 0);
  vtkTable* calInput = inputVector[1]->GetNumberOfInformationObjects() > 0
    ? vtkTable::GetData(inputVector[1], 0)
    : nullptr;
  vtkTable* output = vtkTable::GetData(outputVector, 0);
  if (!input || !output)
  {
    vtkErrorMacro("No input table.");
    return 0;
  }
  if (vtkIMUTableConversion::IsIdleLiveTable(input))
  {
    output->ShallowCopy(input); // a station without a session: nothing to correct
    return 1;
  }

  // The signals a calibration corrects (copied: corrected in place below); the other
  // columns pass through untouched.
  const std::set<std::string> sensorTypes = { "ACCEL", "GYRO", "MAGN" };
  imu::SignalTable trial;
  std::string error;
  if (!vtkIMUTableConversion::FromVTK(input, trial, error, sensorTypes))
  {
    vtkErrorMacro("Input (trial): " << error);
    return 0;
  }

  imu::calib::Calibration calibration;
  try
  {
    if (!this->CalibrationFile.empty())
    {
      if (calInput)
      {
        vtkWarningMacro("CalibrationFile is set: the calibration input is ignored.");
      }
      calibration = imu::calib::loadJson(this->CalibrationFile);
      calibration.source = "file " + this->CalibrationFile;
    }
    else
    {
      imu::calib::Options o;
      o.magnetometer = static_cast<imu::calib::MagnetometerMethod>(this->MagnetometerMethod);
      o.gyroscope = static_cast<imu::calib::GyroscopeMethod>(this->GyroscopeBias);
      o.accelerometer = static_cast<imu::calib::AccelerometerMethod>(this->Accelerometer);
      o.windowStart = this->GyroscopeWindow[0];
      o.windowEnd = this->GyroscopeWindow[1];
      o.gravity = this->Gravity;
      o.still.window = this->StillWindow;
      o.still.gyroThreshold = this->GyroscopeThreshold;
      o.still.accelThreshold = this->AccelerometerThreshold;
      o.still.minimumDuration = this->MinimumStillDuration;
      o.magn.fieldMagnitude = this->FieldMagnitude;
      o.magn.minimumCoverage = this->MinimumCoverage;
      imu::SignalTable calTable;
      const imu::SignalTable* rec = &trial;
      std::string source = "the trial itself (input 0)";
      if (calInput)
      {
        if (!vtkIMUTableConversion::FromVTK(calInput, calTable, error, sensorTypes))
        {
          vtkErrorMacro("Calibration input: " << error);
          return 0;
        }
        rec = &calTable;
        source = "the calibration input (input 1)";
      }
      // The sensors side by side on every core (vtkIMUSensorLoop).
      const imu::calib::ParallelFor parallel =
        [](std::size_t n, const std::function<void(std::size_t)>& body)
      {
        vtkIMUSensorLoop::For(0, static_cast<vtkIdType>(n),
          [&](vtkIdType b, vtkIdType e)
          {
            for (vtkIdType i = b; i < e; ++i)
            {
              body(static_cast<std::size_t>(i));
            }
          });
      };
      calibration = imu::calib::calibrate(
        *rec, o, [this](double f) { this->UpdateProgress(0.8 * f); }, parallel);
      calibration.source = source;
      // Live: once the still start has left the rolling window, each sensor keeps the
      // calibration found for it earlier in the session (imu::calib::keepEarlier).
      auto* session = vtkStringArray::SafeDownCast(
        input->GetFieldData()->GetAbstractArray(imu::livefield::SessionId));
      if (session && session->GetNumberOfValues() > 0 && !calInput)
      {
        if (this->LiveCalibration && session->GetValue(0) == this->LiveCalibrationSession)
        {
          imu::calib::keepEarlier(calibration, *this->LiveCalibration);
        }
        this->LiveCalibrationSession = session->GetValue(0);
        this->LiveCalibration = std::make_unique<imu::calib::Calibration>(calibration);
      }
    }
  }
  catch (const std::exception& e)
  {
    // CalibrationError for every bad file or trial; anything else (out of
    // memory, say) is reported the same way rather than ending the process.
    vtkErrorMacro(<< e.what());
    return 0;
  }

  // The sensors' warnings, the same one for many sensors said once (imu::text::summariseBySensor):
  // a recording without magnetometers gives one line, not sixteen.
  std::vector<std::pair<std::string, std::string>> sensorWarnings;
  for (const auto& s : calibration.sensors)
  {
    for (const auto& w : s.warnings)
    {
      sensorWarnings.emplace_back(s.point, w);
    }
  }
  // Trial sensors the calibration does not know.
  std::set<std::string> unknown;
  for (const auto& sig : trial.signals)
  {
    if ((sig.type == "MAGN" || sig.type == "GYRO" || sig.type == "ACCEL") && !sig.point.empty() &&
      !calibration.find(sig.point) && unknown.insert(sig.point).second)
    {
      sensorWarnings.emplace_back(sig.point,
        sig.point + ": no calibration for this sensor; its signals are passed on uncorrected.");
    }
  }
  const std::vector<std::string> summary = imu::text::summariseBySensor(sensorWarnings);
  // A live session shorter than a still period plus the detection window cannot have shown
  // one yet: its warnings (no still period, too few samples) wait for the next ticks.
  const bool liveStart = input->GetFieldData()->GetAbstractArray(imu::livefield::SessionId) &&
    trial.time.size() > 0 &&
    trial.time.back() - trial.time.front() < this->MinimumStillDuration + this->StillWindow;
  if (!summary.empty() && !liveStart)
  {
    std::string text;
    for (const auto& line : summary)
    {
      text += (text.empty() ? "" : "\n") + line;
    }
    // A live stream re-runs the calibration at every tick (20 times a second): each kind of
    // warning is said once per session, whichever sensors it names and whatever its figures.
    auto* session = vtkStringArray::SafeDownCast(
      input->GetFieldData()->GetAbstractArray(imu::livefield::SessionId));
    if (!session || session->GetNumberOfValues() == 0)
    {
      vtkWarningMacro(<< text);
    }
    else
    {
      if (session->GetValue(0) != this->LiveWarningSession)
      {
        this->LiveWarningSession = session->GetValue(0);
        this->LiveWarningsSaid.clear();
      }
      std::string fresh;
      for (const auto& line : summary)
      {
        const auto colon = line.find(": ");
        const std::string kind =
          imu::text::withoutNumbers(colon == std::string::npos ? line : line.substr(colon + 2));
        if (this->LiveWarningsSaid.insert(kind).second)
        {
          fresh += (fresh.empty() ? "" : "\n") + line;
        }
      }
      if (!fresh.empty())
      {
        vtkWarningMacro(<< fresh << "\n(said once for this live session)");
      }
    }
  }

  if (!this->SaveCalibrationFile.empty())
  {
    try
    {
      imu::calib::saveJson(calibration, this->SaveCalibrationFile);
    }
    catch (const std::exception& e)
    {
      vtkErrorMacro(<< e.what());
      return 0;
    }
  }

  const std::vector<std::string> changed = imu::calib::apply(calibration, trial);
  this->UpdateProgress(0.9);

  // Output: the input with the corrected columns replaced in place (same
  // name, same position); own field data so the input's stays untouched.
  output->ShallowCopy(input);
  vtkNew<vtkFieldData> fd;
  fd->ShallowCopy(input->GetFieldData());
  output->SetFieldData(fd);
  const vtkIdType rows = static_cast<vtkIdType>(trial.rows());
  for (const auto& name : changed)
  {
    imu::Signal* s = trial.find(name);
    vtkNew<vtkDoubleArray> a;
    a->SetName(name.c_str());
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(rows);
    for (int c = 0; c < 3; ++c)
    {
      a->SetComponentName(c, s->componentNames[c].c_str());
    }
    std::copy(s->values.begin(), s->values.begin() + 3 * rows, a->GetPointer(0));
    std::vector<double>().swap(s->values); // copied: never two corrected copies at once
    output->GetRowData()->AddArray(a);
  }
  for (const auto& s : calibration.sensors)
  {
    AddParameters(fd, s);
  }
  AddString(fd, "CalibrationSource", calibration.source);
  this->UpdateProgress(1.0);
  return 1;
}
