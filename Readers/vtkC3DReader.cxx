// SPDX-License-Identifier: BSD-3-Clause
#include "vtkC3DReader.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/FileIO.h"
#include "imu/io/C3D.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkTable.h"

#include <cctype>

vtkStandardNewMacro(vtkC3DReader);

vtkC3DReader::vtkC3DReader()
  : vtkIMUMarkerFileReader(2)
{
}

vtkC3DReader::~vtkC3DReader() = default;

int vtkC3DReader::CanReadFile(const char* fname)
{
  if (!fname)
  {
    return 0;
  }
  std::string name(fname);
  if (name.size() < 4)
  {
    return 0;
  }
  std::string ext = name.substr(name.size() - 4);
  for (char& c : ext)
  {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (ext != ".c3d")
  {
    return 0;
  }
  return imu::io::isRegularFile(name) ? 1 : 0; // never open a FIFO or a device
}

void vtkC3DReader::ReadFile(const std::string& fileName, vtkTable* output)
{
  this->UpdateProgress(0.05);
  const imu::c3d::File f = imu::c3d::read(fileName);
  this->UpdateProgress(0.6);
  vtkIMUTableConversion::ToVTK(imu::c3d::markerTable(f), output);
  this->UpdateProgress(0.8);
  vtkIMUTableConversion::ToVTK(imu::c3d::analogTable(f), this->Analog);
}

void vtkC3DReader::ClearExtra()
{
  this->Analog->Initialize();
}

int vtkC3DReader::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  const int ok = this->Superclass::RequestData(request, inputVector, outputVector);
  if (ok)
  {
    vtkTable::GetData(outputVector, 1)->ShallowCopy(this->Analog);
  }
  return ok;
}
