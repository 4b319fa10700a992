// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUTableReader.h"

#include "vtkIMUTableConversion.h"

#include "vtkInformationVector.h"
#include "vtkTable.h"

#include <exception>

vtkIMUTableReader::vtkIMUTableReader()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(1);
}

vtkIMUTableReader::~vtkIMUTableReader()
{
  this->SetFileName(nullptr);
}

void vtkIMUTableReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "LastError: " << (this->LastError.empty() ? "(none)" : this->LastError) << "\n";
}

int vtkIMUTableReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkTable* output = vtkTable::GetData(outputVector, 0);
  output->Initialize();
  this->LastError.clear();
  if (!this->FileName || !*this->FileName)
  {
    this->LastError = "no FileName set";
    vtkErrorMacro(<< this->LastError);
    return 0;
  }
  try
  {
    this->ReadFile(this->FileName, output);
    this->UpdateProgress(1.0);
  }
  catch (const std::exception& e)
  {
    output->Initialize(); // never a partial table
    this->LastError = vtkIMUTableConversion::ErrorMessage(e, this->FileName);
    vtkErrorMacro(<< this->LastError);
    return 0;
  }
  return 1;
}
