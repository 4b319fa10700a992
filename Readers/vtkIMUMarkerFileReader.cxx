// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUMarkerFileReader.h"

#include "vtkIMUPointsFromTable.h"
#include "vtkIMUTableConversion.h"

#include "imu/base/TimeSeries.h"

#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTable.h"

#include <exception>
#include <filesystem>
#include <vector>

namespace
{
const vtkIdType kMaximumTimeSteps = 3000; // as IMUPointsFromTable's default

long long FileTime(const std::string& name)
{
  std::error_code ec;
  const auto t = std::filesystem::last_write_time(name, ec);
  return ec ? 0 : static_cast<long long>(t.time_since_epoch().count());
}
} // namespace

vtkIMUMarkerFileReader::vtkIMUMarkerFileReader(int tablePorts)
{
  this->PointsPort = tablePorts;
  this->SetNumberOfOutputPorts(tablePorts + 1);
}

vtkIMUMarkerFileReader::~vtkIMUMarkerFileReader() = default;

int vtkIMUMarkerFileReader::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == this->PointsPort ? "vtkPolyData" : "vtkTable");
  return 1;
}

int vtkIMUMarkerFileReader::EnsureRead()
{
  const std::string name = this->FileName ? this->FileName : "";
  const long long ft = name.empty() ? 0 : FileTime(name);
  if (this->CacheValid && name == this->CachedName && ft == this->CachedFileTime &&
    this->GetMTime() == this->CachedMTime)
  {
    return 1;
  }
  this->CacheValid = false;
  this->Markers->Initialize();
  this->ClearExtra();
  this->LastError.clear();
  if (name.empty())
  {
    this->LastError = "no FileName set";
    vtkErrorMacro(<< this->LastError);
    return 0;
  }
  try
  {
    this->ReadFile(name, this->Markers);
  }
  catch (const std::exception& e)
  {
    this->Markers->Initialize(); // never a partial table
    this->ClearExtra();
    this->LastError = vtkIMUTableConversion::ErrorMessage(e, name);
    vtkErrorMacro(<< this->LastError);
    return 0;
  }
  this->CachedName = name;
  this->CachedFileTime = ft;
  this->CachedMTime = this->GetMTime();
  this->CacheValid = true;
  return 1;
}

int vtkIMUMarkerFileReader::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  for (int p = 0; p < this->GetNumberOfOutputPorts(); ++p)
  {
    vtkInformation* info = outputVector->GetInformationObject(p);
    info->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
    info->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
  }
  if (!this->EnsureRead())
  {
    return 1; // RequestData reports it again and empties the outputs
  }
  auto* time = vtkDataArray::SafeDownCast(this->Markers->GetColumnByName("time"));
  if (!time || time->GetNumberOfTuples() == 0)
  {
    return 1;
  }
  std::vector<double> t(static_cast<std::size_t>(time->GetNumberOfTuples()));
  for (std::size_t i = 0; i < t.size(); ++i)
  {
    t[i] = time->GetComponent(static_cast<vtkIdType>(i), 0);
  }
  if (!imu::checkTimeColumn(t).empty())
  {
    return 1;
  }
  // On every port: ParaView's animation takes a source's times from its first port;
  // the tables do not change with time (the cache makes a time change cheap).
  for (int p = 0; p < this->GetNumberOfOutputPorts(); ++p)
  {
    vtkIMUTableConversion::SetTimeInformation(outputVector->GetInformationObject(p), t.data(),
      static_cast<vtkIdType>(t.size()), kMaximumTimeSteps);
  }
  return 1;
}

int vtkIMUMarkerFileReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  for (int p = 0; p < this->GetNumberOfOutputPorts(); ++p)
  {
    if (vtkDataObject* d = outputVector->GetInformationObject(p)->Get(vtkDataObject::DATA_OBJECT()))
    {
      d->Initialize();
    }
  }
  if (!this->EnsureRead())
  {
    return 0;
  }
  this->UpdateProgress(0.8);
  vtkTable::GetData(outputVector, 0)->ShallowCopy(this->Markers);
  vtkInformation* info = outputVector->GetInformationObject(this->PointsPort);
  vtkPolyData* points = vtkPolyData::GetData(info);
  vtkNew<vtkIMUPointsFromTable> sampler;
  sampler->SetInputData(this->Markers);
  // The time asked of the points port, else of any port: one execution serves every port,
  // and ParaView asks port 0 first (the points port then finds its data at that time).
  vtkInformation* timed = nullptr;
  for (int p : { this->PointsPort, 0 })
  {
    vtkInformation* pi = outputVector->GetInformationObject(p);
    if (!timed && pi->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
    {
      timed = pi;
    }
  }
  for (int p = 1; !timed && p < this->GetNumberOfOutputPorts(); ++p)
  {
    vtkInformation* pi = outputVector->GetInformationObject(p);
    if (pi->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
    {
      timed = pi;
    }
  }
  if (timed)
  {
    const double when = timed->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
    sampler->UpdateTimeStep(when);
    points->ShallowCopy(sampler->GetOutput());
    points->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), when);
  }
  else
  {
    sampler->Update();
    points->ShallowCopy(sampler->GetOutput());
  }
  this->UpdateProgress(1.0);
  return 1;
}
