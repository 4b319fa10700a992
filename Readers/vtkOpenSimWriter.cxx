// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOpenSimWriter.h"

#include "vtkIMUTableConversion.h"

#include "imu/io/OpenSim.h"

#include "vtkErrorCode.h"
#include "vtkInformation.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <string>

vtkStandardNewMacro(vtkOpenSimWriter);

vtkOpenSimWriter::vtkOpenSimWriter() = default;

vtkOpenSimWriter::~vtkOpenSimWriter()
{
  this->SetFileName(nullptr);
}

void vtkOpenSimWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "Content: " << (this->Content == Quaternions ? "Quaternions" : "Motion") << "\n";
  os << indent << "OpenSenseNames: " << this->OpenSenseNames << "\n";
  os << indent << "SignificantDigits: " << this->SignificantDigits << "\n";
}

vtkTable* vtkOpenSimWriter::GetInput()
{
  return vtkTable::SafeDownCast(this->Superclass::GetInput());
}

int vtkOpenSimWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

void vtkOpenSimWriter::WriteData()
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
  imu::opensim::WriteOptions options;
  options.significantDigits = this->SignificantDigits;
  options.openSenseNames = this->OpenSenseNames;
  try
  {
    this->UpdateProgress(0.0);
    if (this->Content == Quaternions)
    {
      imu::opensim::writeQuaternions(this->FileName, table, options);
    }
    else
    {
      imu::opensim::writeMotion(this->FileName, table, options);
    }
    this->UpdateProgress(1.0);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< vtkIMUTableConversion::ErrorMessage(e, this->FileName));
    this->SetErrorCode(vtkErrorCode::CannotOpenFileError);
  }
}
