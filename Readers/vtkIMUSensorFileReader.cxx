// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUSensorFileReader.h"

#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

vtkIMUSensorFileReader::vtkIMUSensorFileReader() = default;

vtkIMUSensorFileReader::~vtkIMUSensorFileReader()
{
  this->SetMappingFile(nullptr);
}

void vtkIMUSensorFileReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SamplingRate: " << this->SamplingRate << "\n";
  os << indent << "MappingFile: " << (this->MappingFile ? this->MappingFile : "(none)") << "\n";
}

void vtkIMUSensorFileReader::ReportUnknownColumns(vtkTable* output, const std::string& fileName,
  const char* arrayName, const std::vector<std::string>& unknown)
{
  vtkNew<vtkStringArray> names;
  names->SetName(arrayName);
  std::string text;
  for (const auto& u : unknown)
  {
    names->InsertNextValue(u);
    text += "\n  " + u;
  }
  output->GetFieldData()->AddArray(names);
  if (!unknown.empty())
  {
    vtkWarningMacro(<< fileName << ": columns not read (not known to the reader):" << text);
  }
}
