# IMU::Sources: thin VTK adapters over Core's simulation (imu::sim).
set(classes
  vtkIMUVirtualSubject)
vtk_module_add_module(IMU::Sources
  CLASSES ${classes})
vtk_module_link(IMU::Sources PRIVATE imu_core)
