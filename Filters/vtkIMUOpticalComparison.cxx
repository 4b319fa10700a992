// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUOpticalComparison.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/SignalTable.h"
#include "imu/optical/Comparison.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <exception>

vtkStandardNewMacro(vtkIMUOpticalComparison);

vtkIMUOpticalComparison::vtkIMUOpticalComparison()
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(2);
}

vtkIMUOpticalComparison::~vtkIMUOpticalComparison() = default;

void vtkIMUOpticalComparison::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Synchronization: " << this->Synchronization << "\n";
  os << indent << "SyncJoint: " << this->SyncJoint << "\n";
  os << indent << "SyncComponent: " << this->SyncComponent << "\n";
  os << indent << "MaximumLag: " << this->MaximumLag << "\n";
  os << indent << "ManualOffset: " << this->ManualOffset << "\n";
  os << indent << "ResampleRate: " << this->ResampleRate << "\n";
  os << indent << "MeanMatching: " << this->MeanMatching << "\n";
  os << indent << "IMULowPass: " << this->IMULowPass << "\n";
  os << indent << "IMULowPassOrder: " << this->IMULowPassOrder << "\n";
}

int vtkIMUOpticalComparison::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

int vtkIMUOpticalComparison::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkTable* imuIn = vtkTable::GetData(inputVector[0], 0);
  vtkTable* optIn = vtkTable::GetData(inputVector[1], 0);
  vtkTable* metrics = vtkTable::GetData(outputVector, 0);
  vtkTable* aligned = vtkTable::GetData(outputVector, 1);
  metrics->Initialize();
  aligned->Initialize();
  if (!imuIn || !optIn)
  {
    vtkErrorMacro(
      "Two inputs are needed: the IMU joint angles (port 0) and the optical ones (port 1).");
    return 0;
  }
  imu::SignalTable imuT, optT;
  std::string error;
  if (!vtkIMUTableConversion::FromVTK(imuIn, imuT, error) ||
    !vtkIMUTableConversion::FromVTK(optIn, optT, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  imu::optical::ComparisonOptions o;
  o.sync = static_cast<imu::optical::Sync>(this->Synchronization);
  o.syncJoint = this->SyncJoint;
  o.syncComponent = this->SyncComponent;
  o.maxLagSeconds = this->MaximumLag;
  o.manualOffsetSeconds = this->ManualOffset;
  o.rate = this->ResampleRate;
  o.meanMatching = this->MeanMatching;
  o.imuLowPassHz = this->IMULowPass;
  o.imuLowPassOrder = this->IMULowPassOrder;
  imu::optical::ComparisonResult r;
  try
  {
    this->UpdateProgress(0.1);
    r = imu::optical::compare(imuT, optT, o);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< e.what());
    return 0;
  }
  this->UpdateProgress(0.8);
  vtkNew<vtkStringArray> joint, component;
  joint->SetName("joint");
  component->SetName("component");
  vtkNew<vtkIntArray> index, samples;
  index->SetName("component_index");
  samples->SetName("samples");
  const char* names[] = { "rmse", "rmse_offset_removed", "pearson_r", "rom_imu", "rom_optical",
    "mean_offset", "bland_altman_bias", "bland_altman_lower", "bland_altman_upper", "lag" };
  vtkNew<vtkDoubleArray> cols[10];
  for (int k = 0; k < 10; ++k)
  {
    cols[k]->SetName(names[k]);
  }
  for (const auto& row : r.rows)
  {
    joint->InsertNextValue(row.joint);
    component->InsertNextValue(row.name);
    index->InsertNextValue(row.component);
    samples->InsertNextValue(static_cast<int>(row.samples));
    const double v[10] = { row.rmse, row.rmseOffsetRemoved, row.r, row.romImu, row.romOptical,
      row.meanOffset, row.baBias, row.baLower, row.baUpper, r.lagSeconds };
    for (int k = 0; k < 10; ++k)
    {
      cols[k]->InsertNextValue(v[k]);
    }
  }
  metrics->AddColumn(joint);
  metrics->AddColumn(component);
  metrics->AddColumn(index);
  metrics->AddColumn(samples);
  for (int k = 0; k < 10; ++k)
  {
    metrics->AddColumn(cols[k]);
  }
  auto addString = [&](const char* name, const std::string& value)
  {
    vtkNew<vtkStringArray> a;
    a->SetName(name);
    a->InsertNextValue(value);
    metrics->GetFieldData()->AddArray(a);
  };
  vtkIMUTableConversion::AddFieldDoubles(
    metrics->GetFieldData(), "ComparisonLag", &r.lagSeconds, 1);
  addString("ComparisonSync", r.syncNote);
  addString("ComparisonOptions", r.optionsNote);
  vtkIMUTableConversion::ToVTK(r.aligned, aligned);
  return 1;
}
