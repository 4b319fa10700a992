// SPDX-License-Identifier: BSD-3-Clause
#include "vtkXsensMTReader.h"

#include "vtkIMUTableConversion.h"

#include "imu/io/XsensMT.h"

#include "vtkFieldData.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

vtkStandardNewMacro(vtkXsensMTReader);

vtkXsensMTReader::vtkXsensMTReader() = default;

int vtkXsensMTReader::CanReadFile(const char* fname)
{
  return fname && imu::xsens::isExport(fname) ? 1 : 0;
}

void vtkXsensMTReader::ReadFile(const std::string& fileName, vtkTable* output)
{
  imu::xsens::ReadOptions options;
  options.samplingRate = this->SamplingRate;
  if (this->MappingFile && *this->MappingFile)
  {
    options.mapping = imu::xsens::readMapping(this->MappingFile);
  }
  const std::vector<std::string> files = imu::xsens::trialFiles(fileName);
  this->UpdateProgress(0.05);
  const imu::xsens::Trial trial = imu::xsens::readTrial(files, options);
  this->UpdateProgress(0.8);
  vtkIMUTableConversion::ToVTK(trial.table, output);
  vtkNew<vtkStringArray> names;
  names->SetName("XsensTrialFiles");
  for (const auto& f : trial.files)
  {
    names->InsertNextValue(f);
  }
  output->GetFieldData()->AddArray(names);
  this->ReportUnknownColumns(output, fileName, "XsensUnknownColumns", trial.unknownColumns);
}
