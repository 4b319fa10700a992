# The IMUMotionCapture ParaView plugin: the VTK modules built at the top level plus
# one server-manager XML per stage, kept beside the classes they describe.
set(imu_sm_xmls
  "${PROJECT_SOURCE_DIR}/Readers/IMUReaders.xml"
  "${PROJECT_SOURCE_DIR}/Filters/IMUFilters.xml"
  "${PROJECT_SOURCE_DIR}/Sources/IMUSources.xml")
set(imu_existing_xmls)
foreach (_xml IN LISTS imu_sm_xmls)
  if (EXISTS "${_xml}")
    list(APPEND imu_existing_xmls "${_xml}")
  endif ()
endforeach ()

paraview_add_plugin(IMUMotionCapture
  VERSION "${PROJECT_VERSION}"
  MODULES ${imu_vtk_modules}
  SERVER_MANAGER_XML ${imu_existing_xmls}
  XML_DOCUMENTATION OFF)
