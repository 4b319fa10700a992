// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkIMUBodyCamera
 * @brief   Camera presets relative to the body in an IMUSkeleton figure.
 *
 * The thesis's camera buttons (front, back, left, right, top and the default three-quarter
 * view), relative to the subject's own facing rather than the world axes: Compute() takes
 * the figure (IMUSkeleton port 0) and gives the camera's position, focal point and view-up
 * for Preset. The facing is the pelvis segment's anterior axis (its `axis_x` cell array,
 * ISB X); the focal point is the centre of the figure's bounds; Distance 0 (default) is
 * 2.2 times the figure's largest extent. The geometry is imu::body::cameraPreset (Core).
 *
 * From Python: `imumocap.pipeline.body_camera(view, skeleton, "front")`.
 */
#ifndef vtkIMUBodyCamera_h
#define vtkIMUBodyCamera_h

#include "IMUFiltersModule.h" // for export macro
#include "vtkObject.h"

#include <string>

class vtkPolyData;

class IMUFILTERS_EXPORT vtkIMUBodyCamera : public vtkObject
{
public:
  static vtkIMUBodyCamera* New();
  vtkTypeMacro(vtkIMUBodyCamera, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// "front", "back", "left", "right", "top" or "default" (case-insensitive).
  vtkSetStdStringFromCharMacro(Preset);
  vtkGetCharFromStdStringMacro(Preset);
  /// m from the focal point; 0: 2.2 x the figure's largest extent.
  vtkSetClampMacro(Distance, double, 0.0, 1e6);
  vtkGetMacro(Distance, double);

  /**
   * Computes the camera for `figure`. False (with an error naming why) for an unknown
   * preset or a figure without points; a figure without a pelvis frame faces North.
   */
  bool Compute(vtkPolyData* figure);

  vtkGetVector3Macro(Position, double);
  vtkGetVector3Macro(FocalPoint, double);
  vtkGetVector3Macro(ViewUp, double);

protected:
  vtkIMUBodyCamera() = default;
  ~vtkIMUBodyCamera() override = default;

  std::string Preset = "default";
  double Distance = 0.0;
  double Position[3] = { 0.0, -1.0, 0.0 };
  double FocalPoint[3] = { 0.0, 0.0, 0.0 };
  double ViewUp[3] = { 0.0, 0.0, 1.0 };

private:
  vtkIMUBodyCamera(const vtkIMUBodyCamera&) = delete;
  void operator=(const vtkIMUBodyCamera&) = delete;
};

#endif
