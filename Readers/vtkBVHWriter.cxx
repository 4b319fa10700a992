// SPDX-License-Identifier: BSD-3-Clause
#include "vtkBVHWriter.h"

#include "vtkIMUTableConversion.h"

#include "imu/body/BVH.h"

#include "vtkErrorCode.h"
#include "vtkInformation.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <string>

vtkStandardNewMacro(vtkBVHWriter);

vtkBVHWriter::vtkBVHWriter() = default;

vtkBVHWriter::~vtkBVHWriter()
{
  this->SetFileName(nullptr);
}

void vtkBVHWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "UnitsPerMetre: " << this->UnitsPerMetre << "\n";
}

vtkTable* vtkBVHWriter::GetInput()
{
  return vtkTable::SafeDownCast(this->Superclass::GetInput());
}

int vtkBVHWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

void vtkBVHWriter::WriteData()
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
  imu::bvh::WriteOptions options;
  options.unitsPerMetre = this->UnitsPerMetre;
  try
  {
    this->UpdateProgress(0.0);
    const imu::bvh::WriteReport report = imu::bvh::write(this->FileName, table, options);
    this->UpdateProgress(1.0);
    if (report.heldFrames > 0)
    {
      vtkWarningMacro(<< this->FileName << ": " << report.heldFrames << " of " << report.frames
                      << " frames had a segment missing and repeat the previous frame");
    }
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< vtkIMUTableConversion::ErrorMessage(e, this->FileName));
    this->SetErrorCode(vtkErrorCode::CannotOpenFileError);
  }
}
