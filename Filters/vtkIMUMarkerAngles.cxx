// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUMarkerAngles.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/EntryList.h"
#include "imu/base/SignalTable.h"
#include "imu/optical/MarkerAngles.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <exception>

vtkStandardNewMacro(vtkIMUMarkerAngles);

vtkIMUMarkerAngles::vtkIMUMarkerAngles()
{
  this->SetNumberOfOutputPorts(2);
}

vtkIMUMarkerAngles::~vtkIMUMarkerAngles() = default;

void vtkIMUMarkerAngles::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "MarkerSet: " << this->MarkerSet << "\n";
  os << indent << "Mapping: " << this->Mapping << "\n";
}

int vtkIMUMarkerAngles::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkTable* input = vtkTable::GetData(inputVector[0], 0);
  vtkTable* angles = vtkTable::GetData(outputVector, 0);
  vtkTable* centres = vtkTable::GetData(outputVector, 1);
  angles->Initialize();
  centres->Initialize();
  if (!input)
  {
    vtkErrorMacro("No input table.");
    return 0;
  }
  imu::SignalTable in;
  std::string error;
  if (!vtkIMUTableConversion::FromVTK(input, in, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  imu::optical::MarkerAnglesOptions o;
  o.set = static_cast<imu::optical::MarkerSet>(this->MarkerSet);
  for (const auto& e : imu::text::parseEntries(this->Mapping))
  {
    if (!e.assignment || e.key.empty() || e.value.empty())
    {
      vtkErrorMacro(<< "Mapping entry " << e.index << " '" << e.text
                    << "' is not 'set name=file label'");
      return 0;
    }
    o.mapping[e.key] = e.value;
  }
  try
  {
    this->UpdateProgress(0.1);
    const imu::optical::MarkerAnglesResult r = imu::optical::markerJointAngles(in, o);
    this->UpdateProgress(0.8);
    vtkIMUTableConversion::ToVTK(r.angles, angles);
    vtkIMUTableConversion::ToVTK(r.centres, centres);
  }
  catch (const std::exception& e)
  {
    angles->Initialize();
    centres->Initialize();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  return 1;
}
