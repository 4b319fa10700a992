# The IMUMotionCapture ParaView plugin: the VTK modules built at the top level plus
# one server-manager XML per stage, kept beside the classes they describe.
set(imu_sm_xmls)
foreach (_dir IN LISTS IMU_MODULE_DIRS)
  file(GLOB _xml "${PROJECT_SOURCE_DIR}/${_dir}/IMU*.xml")
  list(APPEND imu_sm_xmls ${_xml})
endforeach ()

paraview_add_plugin(IMUMotionCapture
  VERSION "${PROJECT_VERSION}"
  MODULES ${imu_vtk_modules}
  SERVER_MANAGER_XML ${imu_sm_xmls}
  XML_DOCUMENTATION OFF)
