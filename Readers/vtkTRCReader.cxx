// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTRCReader.h"

#include "vtkIMUTableConversion.h"

#include "imu/base/FileIO.h"
#include "imu/io/TRC.h"

#include "vtkObjectFactory.h"
#include "vtkTable.h"

vtkStandardNewMacro(vtkTRCReader);

vtkTRCReader::vtkTRCReader()
  : vtkIMUMarkerFileReader(1)
{
}

int vtkTRCReader::CanReadFile(const char* fname)
{
  if (!fname)
  {
    return 0;
  }
  const std::string name(fname);
  if (name.size() < 4 ||
    (name.compare(name.size() - 4, 4, ".trc") != 0 &&
      name.compare(name.size() - 4, 4, ".TRC") != 0))
  {
    return 0;
  }
  return imu::io::isRegularFile(name) ? 1 : 0; // never open a FIFO or a device
}

void vtkTRCReader::ReadFile(const std::string& fileName, vtkTable* output)
{
  this->UpdateProgress(0.1);
  vtkIMUTableConversion::ToVTK(imu::trc::read(fileName), output);
}
