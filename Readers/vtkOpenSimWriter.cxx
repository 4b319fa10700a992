// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOpenSimWriter.h"

#include "imu/io/OpenSim.h"

#include "vtkObjectFactory.h"

#include <string>

vtkStandardNewMacro(vtkOpenSimWriter);

vtkOpenSimWriter::vtkOpenSimWriter() = default;

vtkOpenSimWriter::~vtkOpenSimWriter() {}

void vtkOpenSimWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Content: " << (this->Content == Quaternions ? "Quaternions" : "Motion") << "\n";
  os << indent << "OpenSenseNames: " << this->OpenSenseNames << "\n";
  os << indent << "SignificantDigits: " << this->SignificantDigits << "\n";
}

void vtkOpenSimWriter::WriteTable(const imu::SignalTable& table, const std::string& fileName)
{
  imu::opensim::WriteOptions options;
  options.significantDigits = this->SignificantDigits;
  options.openSenseNames = this->OpenSenseNames;
  if (this->Content == Quaternions)
  {
    imu::opensim::writeQuaternions(fileName, table, options);
  }
  else
  {
    imu::opensim::writeMotion(fileName, table, options);
  }
}
