// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUTableWriter.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/SignalTable.h"

#include "vtkErrorCode.h"
#include "vtkInformation.h"
#include "vtkTable.h"

vtkIMUTableWriter::vtkIMUTableWriter() = default;

vtkIMUTableWriter::~vtkIMUTableWriter()
{
  this->SetFileName(nullptr);
}

void vtkIMUTableWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
}

vtkTable* vtkIMUTableWriter::GetInput()
{
  return vtkTable::SafeDownCast(this->Superclass::GetInput());
}

int vtkIMUTableWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

void vtkIMUTableWriter::WriteData()
{
  this->SetErrorCode(vtkErrorCode::NoError);
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro(<< "no FileName set");
    this->SetErrorCode(vtkErrorCode::NoFileNameError);
    return;
  }
  imu::SignalTable table;
  std::string error;
  if (!vtkIMUTableConversion::FromVTK(this->GetInput(), table, error))
  {
    vtkErrorMacro(<< this->FileName << ": " << error);
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  try
  {
    this->UpdateProgress(0.0);
    this->WriteTable(table, this->FileName);
    this->UpdateProgress(1.0);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< vtkIMUTableConversion::ErrorMessage(e, this->FileName));
    this->SetErrorCode(vtkErrorCode::CannotOpenFileError);
  }
}
