// SPDX-License-Identifier: BSD-3-Clause
#include "vtkMotionBIDSReader.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/FileIO.h"
#include "imu/io/MotionBIDS.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <fstream>
#include <string>

vtkStandardNewMacro(vtkMotionBIDSReader);

vtkMotionBIDSReader::vtkMotionBIDSReader()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(1);
}

vtkMotionBIDSReader::~vtkMotionBIDSReader()
{
  this->SetFileName(nullptr);
}

void vtkMotionBIDSReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "LastError: " << (this->LastError.empty() ? "(none)" : this->LastError) << "\n";
}

int vtkMotionBIDSReader::CanReadFile(const char* fname)
{
  if (!fname)
  {
    return 0;
  }
  const std::string name(fname);
  auto endsWith = [&](const std::string& tail) {
    return name.size() >= tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (!endsWith("_motion.tsv") && !endsWith("_channels.tsv"))
  {
    return 0;
  }
  // Never open a FIFO or a device to find out (File > Open would hang).
  return imu::io::isRegularFile(name) ? 1 : 0;
}

int vtkMotionBIDSReader::RequestData(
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
    const imu::SignalTable table =
      imu::bids::read(this->FileName, [this](double f) { this->UpdateProgress(0.95 * f); });
    vtkIMUTableConversion::ToVTK(table, output);
    this->UpdateProgress(1.0);
  }
  catch (const imu::bids::Error& e)
  {
    output->Initialize();
    this->LastError = e.what();
    vtkErrorMacro(<< this->LastError);
    return 0;
  }
  catch (const std::exception& e)
  {
    // Allocation failures and the like: never a partial table.
    output->Initialize();
    this->LastError = std::string(this->FileName) + ": " + e.what();
    vtkErrorMacro(<< this->LastError);
    return 0;
  }
  return 1;
}
