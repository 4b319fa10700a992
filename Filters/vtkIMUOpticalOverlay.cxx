// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUOpticalOverlay.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/SignalTable.h"
#include "imu/optical/Overlay.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <exception>

vtkStandardNewMacro(vtkIMUOpticalOverlay);

vtkIMUOpticalOverlay::vtkIMUOpticalOverlay()
{
  this->SetNumberOfInputPorts(3);
}

vtkIMUOpticalOverlay::~vtkIMUOpticalOverlay() = default;

void vtkIMUOpticalOverlay::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Lag: " << this->Lag << "\n";
  os << indent << "LabVertical: " << this->LabVertical << "\n";
  os << indent << "Anchor: " << this->Anchor << "\n";
}

int vtkIMUOpticalOverlay::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  if (port == 2)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

int vtkIMUOpticalOverlay::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkTable* optIn = vtkTable::GetData(inputVector[0], 0);
  vtkTable* imuIn = vtkTable::GetData(inputVector[1], 0);
  vtkTable* metrics = vtkTable::GetData(inputVector[2], 0);
  vtkTable* output = vtkTable::GetData(outputVector, 0);
  output->Initialize();
  if (!optIn || !imuIn)
  {
    vtkErrorMacro("Two inputs are needed: the optical joint centres (port 0, IMU Marker "
                  "Angles' Centres) and the IMU skeleton's (port 1, IMU Skeleton's JointCentres).");
    return 0;
  }
  imu::SignalTable opt, imuT;
  std::string error;
  if (!vtkIMUTableConversion::FromVTK(optIn, opt, error) ||
    !vtkIMUTableConversion::FromVTK(imuIn, imuT, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  imu::optical::OverlayOptions o;
  o.lagSeconds = this->Lag;
  if (metrics)
  {
    vtkDataArray* lag = vtkDataArray::SafeDownCast(metrics->GetFieldData()
        ? metrics->GetFieldData()->GetAbstractArray("ComparisonLag")
        : nullptr);
    if (!lag || lag->GetNumberOfTuples() < 1)
    {
      vtkErrorMacro("Input 2 has no ComparisonLag field data: connect IMU Optical "
                    "Comparison's Metrics, or leave it unconnected and set Lag.");
      return 0;
    }
    o.lagSeconds = lag->GetTuple1(0);
  }
  o.vertical = static_cast<imu::optical::LabVertical>(this->LabVertical);
  o.anchor = static_cast<imu::optical::OverlayAnchor>(this->Anchor);
  try
  {
    this->UpdateProgress(0.1);
    const imu::optical::OverlayResult r = imu::optical::overlayOnImu(opt, imuT, o);
    this->UpdateProgress(0.9);
    vtkIMUTableConversion::ToVTK(r.centres, output);
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  return 1;
}
