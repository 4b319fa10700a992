// SPDX-License-Identifier: BSD-3-Clause
#include "vtkAPDMReader.h"

#include "vtkIMUTableConversion.h"

#include "imu/io/APDM.h"

#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

vtkStandardNewMacro(vtkAPDMReader);

vtkAPDMReader::vtkAPDMReader() = default;

int vtkAPDMReader::CanReadFile(const char* fname)
{
  return fname && imu::apdm::isExport(fname) ? 1 : 0;
}

void vtkAPDMReader::ReadFile(const std::string& fileName, vtkTable* output)
{
  imu::apdm::ReadOptions options;
  options.samplingRate = this->SamplingRate;
  if (this->MappingFile && *this->MappingFile)
  {
    options.mapping = imu::io::readSensorMapping(this->MappingFile);
  }
  this->UpdateProgress(0.05);
  const imu::apdm::Trial trial = imu::apdm::read(fileName, options);
  this->UpdateProgress(0.8);
  vtkIMUTableConversion::ToVTK(trial.table, output);
  this->ReportUnknownColumns(output, fileName, "APDMUnknownColumns", trial.unknownColumns);
}
