// SPDX-License-Identifier: BSD-3-Clause
#include "vtkAPDMReader.h"

#include "vtkIMUTableConversion.h"

#include "imu/io/APDM.h"

#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

vtkStandardNewMacro(vtkAPDMReader);

vtkAPDMReader::vtkAPDMReader() = default;

vtkAPDMReader::~vtkAPDMReader()
{
  this->SetMappingFile(nullptr);
}

void vtkAPDMReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SamplingRate: " << this->SamplingRate << "\n";
  os << indent << "MappingFile: " << (this->MappingFile ? this->MappingFile : "(none)") << "\n";
}

int vtkAPDMReader::CanReadFile(const char* fname)
{
  return fname && imu::apdm::isExport(fname) ? 1 : 0;
}

void vtkAPDMReader::ReadFile(const std::string& fileName, vtkTable* output)
{
  imu::apdm::ReadOptions options;
  options.samplingRate = this->SamplingRate;
  if (this->MappingFile && *this->MappingFile)
  {
    options.mapping = imu::io::readSensorMapping(this->MappingFile);
  }
  this->UpdateProgress(0.05);
  const imu::apdm::Trial trial = imu::apdm::read(fileName, options);
  this->UpdateProgress(0.8);
  vtkIMUTableConversion::ToVTK(trial.table, output);
  vtkNew<vtkStringArray> unknown;
  unknown->SetName("APDMUnknownColumns");
  std::string text;
  for (const auto& u : trial.unknownColumns)
  {
    unknown->InsertNextValue(u);
    text += (text.empty() ? " " : ", ") + u;
  }
  output->GetFieldData()->AddArray(unknown);
  if (!trial.unknownColumns.empty())
  {
    vtkWarningMacro(<< fileName << ": columns not read (not known to the APDM reader):" << text);
  }
}
