// SPDX-License-Identifier: BSD-3-Clause
#include "vtkIMUBodyCamera.h"

#include "imu/body/Camera.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"

#include <algorithm>
#include <limits>

vtkStandardNewMacro(vtkIMUBodyCamera);

void vtkIMUBodyCamera::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Preset: " << this->Preset << "\n";
  os << indent << "Distance: " << this->Distance << "\n";
}

bool vtkIMUBodyCamera::Compute(vtkPolyData* figure)
{
  imu::body::CameraPreset preset;
  if (!imu::body::parseCameraPreset(this->Preset, preset))
  {
    vtkErrorMacro(
      "Unknown camera preset '" << this->Preset << "' (front, back, left, right, top or default).");
    return false;
  }
  if (!figure || figure->GetNumberOfPoints() == 0)
  {
    vtkErrorMacro("The figure has no points (update IMUSkeleton's port 0 first).");
    return false;
  }
  double b[6];
  figure->GetBounds(b);
  const Eigen::Vector3d centre(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]));
  const double extent = std::max({ b[1] - b[0], b[3] - b[2], b[5] - b[4], 0.1 });
  // The pelvis's anterior axis (ISB X) from the figure's cells.
  Eigen::Vector3d facing = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  auto* names =
    vtkStringArray::SafeDownCast(figure->GetCellData()->GetAbstractArray("segment_name"));
  vtkDataArray* axisX = figure->GetCellData()->GetArray("axis_x");
  if (names && axisX && axisX->GetNumberOfComponents() == 3)
  {
    for (vtkIdType c = 0; c < names->GetNumberOfValues() && c < axisX->GetNumberOfTuples(); ++c)
    {
      if (names->GetValue(c) == "pelvis")
      {
        axisX->GetTuple(c, facing.data());
        break;
      }
    }
  }
  const imu::body::CameraPose pose = imu::body::cameraPreset(
    preset, centre, facing, this->Distance > 0.0 ? this->Distance : 2.2 * extent);
  for (int i = 0; i < 3; ++i)
  {
    this->Position[i] = pose.position[i];
    this->FocalPoint[i] = pose.focalPoint[i];
    this->ViewUp[i] = pose.viewUp[i];
  }
  this->Modified();
  return true;
}
