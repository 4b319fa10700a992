// SPDX-License-Identifier: BSD-3-Clause
#include "vtkMotionBIDSWriter.h"

#include "vtkIMUTableConversion.h"

#include "imu/io/MotionBIDS.h"

#include "vtkErrorCode.h"
#include "vtkInformation.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <string>

vtkStandardNewMacro(vtkMotionBIDSWriter);

vtkMotionBIDSWriter::vtkMotionBIDSWriter() = default;

vtkMotionBIDSWriter::~vtkMotionBIDSWriter()
{
  this->SetFileName(nullptr);
  this->SetTrackingSystemName(nullptr);
}

void vtkMotionBIDSWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent
     << "TrackingSystemName: " << (this->TrackingSystemName ? this->TrackingSystemName : "(none)")
     << "\n";
  os << indent << "WriteDatasetDescription: " << this->WriteDatasetDescription << "\n";
  os << indent << "SignificantDigits: " << this->SignificantDigits << "\n";
}

vtkTable* vtkMotionBIDSWriter::GetInput()
{
  return vtkTable::SafeDownCast(this->Superclass::GetInput());
}

int vtkMotionBIDSWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkTable");
  return 1;
}

void vtkMotionBIDSWriter::WriteData()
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
  imu::bids::WriteOptions options;
  options.trackingSystemName = this->TrackingSystemName ? this->TrackingSystemName : "";
  options.writeDatasetDescription = this->WriteDatasetDescription;
  options.significantDigits = this->SignificantDigits;
  try
  {
    this->UpdateProgress(0.0);
    imu::bids::write(this->FileName, table, options);
    this->UpdateProgress(1.0);
  }
  catch (const imu::bids::Error& e)
  {
    vtkErrorMacro(<< e.what());
    this->SetErrorCode(vtkErrorCode::CannotOpenFileError);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< this->FileName << ": " << e.what());
    this->SetErrorCode(vtkErrorCode::UnknownError);
  }
}
