# IMU::Sources: thin VTK adapters over Core's simulation (imu::sim) and live
# streaming (imu::live).
set(classes
  vtkIMUBaseStation
  vtkIMUVirtualSubject)
vtk_module_add_module(IMU::Sources
  CLASSES ${classes})
vtk_module_link(IMU::Sources PRIVATE imu_core)
# The base station's USB XBus driver when the Core built it (libusb-1.0
# found); without it Driver USBXBus reports that this build has no USB support.
if (TARGET imu_live_usb)
  vtk_module_link(IMU::Sources PRIVATE imu_live_usb)
  vtk_module_definitions(IMU::Sources PRIVATE IMU_HAVE_USB)
endif ()
