// SPDX-License-Identifier: BSD-3-Clause
#include "vtkBVHWriter.h"

#include "imu/body/BVH.h"

#include "vtkObjectFactory.h"

#include <string>

vtkStandardNewMacro(vtkBVHWriter);

vtkBVHWriter::vtkBVHWriter() = default;

vtkBVHWriter::~vtkBVHWriter() {}

void vtkBVHWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "UnitsPerMetre: " << this->UnitsPerMetre << "\n";
}

void vtkBVHWriter::WriteTable(const imu::SignalTable& table, const std::string& fileName)
{
  imu::bvh::WriteOptions options;
  options.unitsPerMetre = this->UnitsPerMetre;
  const imu::bvh::WriteReport report = imu::bvh::write(fileName, table, options);
  if (report.heldFrames > 0)
  {
    vtkWarningMacro(<< fileName << ": " << report.heldFrames << " of " << report.frames
                    << " frames had a segment missing and repeat the previous frame");
  }
}
