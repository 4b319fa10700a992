// SPDX-License-Identifier: BSD-3-Clause
#include "vtkMotionBIDSWriter.h"

#include "imu/io/MotionBIDS.h"

#include "vtkObjectFactory.h"

#include <string>

vtkStandardNewMacro(vtkMotionBIDSWriter);

vtkMotionBIDSWriter::vtkMotionBIDSWriter() = default;

vtkMotionBIDSWriter::~vtkMotionBIDSWriter()
{
  this->SetTrackingSystemName(nullptr);
}

void vtkMotionBIDSWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent
     << "TrackingSystemName: " << (this->TrackingSystemName ? this->TrackingSystemName : "(none)")
     << "\n";
  os << indent << "WriteDatasetDescription: " << this->WriteDatasetDescription << "\n";
  os << indent << "SignificantDigits: " << this->SignificantDigits << "\n";
}

void vtkMotionBIDSWriter::WriteTable(const imu::SignalTable& table, const std::string& fileName)
{
  imu::bids::WriteOptions options;
  options.trackingSystemName = this->TrackingSystemName ? this->TrackingSystemName : "";
  options.writeDatasetDescription = this->WriteDatasetDescription;
  options.significantDigits = this->SignificantDigits;
  imu::bids::write(fileName, table, options);
}
