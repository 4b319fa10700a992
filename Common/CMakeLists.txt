set(classes
  vtkIMUTableConversion
  vtkIMUPointsFromTable)
# Helpers of the C++ filters with Core types in their interface: not wrapped
# for Python (there is nothing a script would call on them).
set(nowrap_classes
  vtkIMULiveWindow)
# Header-only helpers.
set(headers
  vtkIMUSensorLoop.h)
vtk_module_add_module(IMU::Common
  CLASSES ${classes}
  NOWRAP_CLASSES ${nowrap_classes}
  HEADERS ${headers})
vtk_module_link(IMU::Common PUBLIC imu_core)
