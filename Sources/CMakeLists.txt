# IMU::Sources: thin VTK adapters over Core's simulation (imu::sim) and live
# streaming (imu::live).
set(classes
  vtkIMUBaseStation
  vtkIMUVirtualSubject)
vtk_module_add_module(IMU::Sources
  CLASSES ${classes})
vtk_module_link(IMU::Sources PRIVATE imu_core)
# The base station's USB XBus driver when Core/usb built it (libusb-1.0 found);
# without it Driver 1 reports that this build has no USB support.
if (TARGET imu_usb)
  vtk_module_link(IMU::Sources PRIVATE imu_usb)
  vtk_module_definitions(IMU::Sources PRIVATE IMU_HAVE_USB)
endif ()
# The Delsys Trigno driver lives in imu_core (Core/src/Trigno.cpp) when that
# file is part of this build (IMU_CORE_FILTER).
if (EXISTS "${PROJECT_SOURCE_DIR}/Core/src/Trigno.cpp" AND
    "${PROJECT_SOURCE_DIR}/Core/src/Trigno.cpp" MATCHES "${IMU_CORE_FILTER}")
  vtk_module_definitions(IMU::Sources PRIVATE IMU_HAVE_TRIGNO)
endif ()
