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
#include <fstream>
#include <string>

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
  os << indent << "HipRegression: " << this->HipRegression << "\n";
  os << indent << "Mapping: " << this->Mapping << "\n";
  os << indent << "MappingFile: " << this->MappingFile << "\n";
  os << indent << "LegLength: " << this->LegLength[0] << " " << this->LegLength[1] << "\n";
  os << indent << "KneeWidth: " << this->KneeWidth[0] << " " << this->KneeWidth[1] << "\n";
  os << indent << "AnkleWidth: " << this->AnkleWidth[0] << " " << this->AnkleWidth[1] << "\n";
  os << indent << "ElbowWidth: " << this->ElbowWidth[0] << " " << this->ElbowWidth[1] << "\n";
  os << indent << "MarkerDiameter: " << this->MarkerDiameter << "\n";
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
  o.hip = static_cast<imu::optical::HipRegression>(this->HipRegression);
  for (int k = 0; k < 2; ++k)
  {
    o.subject.legLength[k] = this->LegLength[k];
    o.subject.kneeWidth[k] = this->KneeWidth[k];
    o.subject.ankleWidth[k] = this->AnkleWidth[k];
    o.subject.elbowWidth[k] = this->ElbowWidth[k];
  }
  o.subject.markerDiameter = this->MarkerDiameter;
  if (!this->MappingFile.empty())
  {
    std::ifstream in(this->MappingFile);
    if (!in)
    {
      vtkErrorMacro(<< "Cannot open the mapping file " << this->MappingFile);
      return 0;
    }
    std::string line;
    for (int number = 1; std::getline(in, line); ++number)
    {
      const auto hash = line.find('#');
      if (hash != std::string::npos)
      {
        line.erase(hash);
      }
      for (const auto& e : imu::text::parseEntries(line))
      {
        if (!e.assignment || e.key.empty() || e.value.empty())
        {
          vtkErrorMacro(<< this->MappingFile << ":" << number << ": '" << e.text
                        << "' is not 'set name=file label'");
          return 0;
        }
        o.mapping[e.key] = e.value;
      }
    }
  }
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
