set(classes
  vtkIMUTableConversion)
vtk_module_add_module(IMU::Common
  CLASSES ${classes})
vtk_module_link(IMU::Common PUBLIC imu_core)
