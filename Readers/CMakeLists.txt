set(classes
  vtkIMUTableReader
  vtkIMUSensorFileReader
  vtkIMUMarkerFileReader
  vtkIMUTableWriter
  vtkMotionBIDSReader
  vtkC3DReader
  vtkTRCReader
  vtkXBusCaptureReader
  vtkXsensMTReader
  vtkAPDMReader
  vtkMotionBIDSWriter
  vtkOpenSimWriter
  vtkBVHWriter)
vtk_module_add_module(IMU::Readers
  CLASSES ${classes})
vtk_module_link(IMU::Readers PRIVATE imu_core)
vtk_module_compile_options(IMU::Readers PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
