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

vtkMotionBIDSReader::vtkMotionBIDSReader() = default;

int vtkMotionBIDSReader::CanReadFile(const char* fname)
{
  if (!fname)
  {
    return 0;
  }
  const std::string name(fname);
  auto endsWith = [&](const std::string& tail)
  {
    return name.size() >= tail.size() &&
      name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (!endsWith("_motion.tsv") && !endsWith("_channels.tsv"))
  {
    return 0;
  }
  // Never open a FIFO or a device to find out (File > Open would hang).
  return imu::io::isRegularFile(name) ? 1 : 0;
}

void vtkMotionBIDSReader::ReadFile(const std::string& fileName, vtkTable* output)
{
  const imu::SignalTable table =
    imu::bids::read(fileName, [this](double f) { this->UpdateProgress(0.95 * f); });
  vtkIMUTableConversion::ToVTK(table, output);
}
