# IMU::Filters: thin VTK adapters over the algorithms in Core (imu_core).
set(classes
  vtkIMUPointsFromTable)
vtk_module_add_module(IMU::Filters
  CLASSES ${classes})
vtk_module_link(IMU::Filters PRIVATE imu_core)
vtk_module_compile_options(IMU::Filters PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
